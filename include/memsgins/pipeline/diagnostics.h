// What each estimator reports about its own run, as typed data: the KF's GNSS statistics,
// the smoother's solver outcome, the land-vehicle counts and estimates. Solution carries one;
// DiagnosticsJson is the one writer of its summary.json / comparison.json block, and the
// commands read the fields, never the JSON.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "memsgins/math/so3.h"
#include "memsgins/tune/noise_likelihood.h"

namespace memsgins::pipeline {

struct WhitenessReport {
  std::string axis;  // "north", "east", "down"
  tune::WhitenessTest test;
  bool coloured = false;  // p < 0.001 and lag-1 autocorrelation > 0.2
};

// The whiteness and scale test of each axis (N, E, D) of normalised innovations; coloured
// when p < 0.001 and the lag-1 autocorrelation exceeds 0.2 (both defined in pipeline/tune.cc).
std::vector<WhitenessReport> TestWhitenessPerAxis(const std::vector<Eigen::Vector3d>& normalized);
nlohmann::json WhitenessJson(const std::vector<WhitenessReport>& reports);

// One kind of update: used, rejected by its gate, the mean NIS of the used ones.
struct UpdateCounts {
  int used = 0;
  int rejected = 0;
  double mean_nis = 0.0;
};

// The forward KF's GNSS epochs (filter::GnssStats) and the whiteness of its innovations.
struct KfGnssDiagnostics {
  UpdateCounts positions;
  int in_outage = 0;
  int outside_span = 0;
  double gate_nis = 0.0;                              // +inf: no gate (JSON null)
  std::vector<std::pair<double, double>> rejected;    // (t_s, NIS) of each rejected epoch
  std::vector<WhitenessReport> whiteness;
  std::optional<UpdateCounts> velocity;               // with GNSS velocity in the fixes
};

// The smoother's outcome (graph::SmootherResult). When `failed`, only status, failure and
// report are meaningful.
struct SolverDiagnostics {
  bool failed = false;
  std::string status;
  std::string failure;
  bool converged = false;
  int iterations = 0;
  int solves = 0;
  int repropagated_intervals = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  size_t nodes = 0;
  int gnss_used = 0;
  int gnss_velocity = 0;  // velocity factors (reported when > 0)
  bool covariance_ok = false;
  double preintegration_s = 0.0, solve_s = 0.0, covariance_s = 0.0, output_s = 0.0;
  std::string report;
};

// Land-vehicle constraints of one estimator: the KF's update counts (forward pass only) or the
// smoother's factor counts, and the mounting and odometer-scale estimates.
struct VehicleDiagnostics {
  std::optional<UpdateCounts> zupt, zero_rate, nhc, odometer;  // KF
  std::optional<int> zupt_factors, zero_rate_factors, nhc_factors, odometer_factors;  // fg
  math::Vec3 mounting_rpy_rad = math::Vec3::Zero();
  bool mounting_estimated = false;
  std::optional<math::Vec3> mounting_std_rad;
  std::optional<double> odometer_scale;      // with the odometer in use
  std::optional<double> odometer_scale_std;  // when it was estimated
};

struct Diagnostics {
  std::optional<KfGnssDiagnostics> gnss;  // kf
  std::optional<int> state_size;          // kf
  std::optional<double> rts_storage_mib;  // rts
  std::optional<SolverDiagnostics> solver;  // fg
  std::optional<VehicleDiagnostics> vehicle;
};

nlohmann::json DiagnosticsJson(const Diagnostics& d);
// Three angles [rad] as a JSON array in degrees.
nlohmann::json DegreesJson(const math::Vec3& rad);

}  // namespace memsgins::pipeline
