// Scenario files (YAML, docs/SCENARIOS.md) and the simulation they describe, end to end:
// motion -> reference trajectory -> exact IMU increments -> MEMS error model -> raw IMU;
// GNSS fixes of the antenna with noise, outliers and outages; a processing configuration
// whose initial state is the truth perturbed by realistic initial errors.
//
// One seed drives every random draw, through independent streams (imu::MixSeed): the
// sensor errors (stream 1), the GNSS errors (stream 2), the initial-state errors (stream 3)
// and the odometer noise (stream 4), so a seed reproduces a data set bit for bit and changing, say, the GNSS noise
// leaves the IMU data unchanged.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "memsgins/imu/error_model.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/nav_state.h"
#include "memsgins/io/config.h"
#include "memsgins/io/solution_files.h"
#include "memsgins/sim/gnss.h"
#include "memsgins/sim/motion.h"
#include "memsgins/sim/trajectory.h"

namespace memsgins::sim {

// A wheel-speed sensor (odometer), written as the 8th column of imu.txt. At IMU record k
// (time t_k) it reads the forward speed of the constraint point (the middle of the rear axle)
// in the vehicle frame, v_k = v_v,x of ins/vehicle_frame.h (the truth's R_nb, v_n and
// omega_eb^b = omega_nb^b + R_bn omega_en^n there, the scenario's IMU mounting and this lever
// arm), with the estimators' scale-factor convention (filter/vehicle.h: v = (1 + s) m):
//   m_k = v_k / (1 + scale) + n_k,   n_k ~ N(0, std_mps^2) white,
// and exactly 0 while the constraint point stands still (|v_v| <= kStillSpeedMps: a wheel
// that does not turn gives no pulses, so no noise either). imu_ideal.txt carries v_k (0 when
// still) in the same column.
struct OdometerSimSettings {
  static constexpr double kStillSpeedMps = 1e-3;
  bool enabled = false;
  double std_mps = 0.02;
  double scale = 0.0;        // s, dimensionless (0.01: the wheel reads 1/1.01 of the speed)
  double scale_std = 0.01;   // prior std of s written into config.yaml (0: s held at 0)
  Vec3 constraint_point_b_m = Vec3::Zero();  // IMU centre -> constraint point, body FRD [m]
};

// 1-sigma of the initial-state errors drawn for the processing configuration.
struct InitialErrorSettings {
  Vec3 position_std_ned_m = Vec3(0.5, 0.5, 1.0);
  Vec3 velocity_std_ned_mps = Vec3::Constant(0.05);
  Vec3 attitude_std_ned_rad = Vec3(0.1, 0.1, 0.5) * math::kDegToRad;  // phi along N, E, D
};

struct Scenario {
  std::string name;         // from the file, else the file's stem
  std::string source_path;  // the scenario file
  std::uint64_t seed = 1;
  double start_sow = 0.0;  // GPS seconds of week of the first IMU epoch (t = 0)

  MotionProfile motion;
  double trajectory_step_s = 0.005;  // RK4 step of the position integration

  double imu_rate_hz = 200.0;
  imu::ImuErrorModel imu_model;
  int gauss_points = 3;

  bool gnss_enabled = true;
  GnssSimOptions gnss;
  std::vector<TimeSpan> outage_windows;             // explicit, seconds from the start
  std::optional<PeriodicOutages> periodic_outages;  // seconds from the start

  OdometerSimSettings odometer;

  InitialErrorSettings initial_errors;
  double imu_errors_rate_hz = 1.0;  // rate of truth_imu_errors.txt records
  // Calibration values written into config.yaml (the deterministic part the pipeline
  // compensates before the INS):
  //   kNone: none;
  //   kLab: the true scale factors, misalignment and nonlinearity - the stable errors a
  //         laboratory calibration determines - but not the turn-on biases, which change at
  //         every power-on and are left to the estimators;
  //   kFull: every deterministic error, turn-on biases included (a perfect calibration).
  enum class Calibration { kNone, kLab, kFull };
  Calibration calibration = Calibration::kNone;
};

// Reads and validates a scenario; errors are InputError(path, line, ...) naming the key.
Scenario LoadScenario(const std::string& path);
// The same from YAML text; `path` names it in messages and anchors relative paths.
Scenario ParseScenario(const std::string& yaml_text, const std::string& path);

// Everything a simulation produces, in memory.
struct SimulationData {
  std::uint64_t seed = 0;
  ins::Trajectory truth;                        // at every IMU epoch, GPS time
  imu::ImuSeries ideal_imu;                     // exact increments (odometer_mps: true speed)
  imu::ImuSeries raw_imu;                       // through the error model (odometer measured)
  std::vector<io::ImuErrorRecord> true_errors;  // at imu_errors_rate_hz (and the last epoch)
  SimulatedGnss gnss;
  std::vector<TimeSpan> outages;   // merged windows, seconds from the start
  ins::NavState initial_estimate;  // truth at t = 0 perturbed by the initial errors
  Vec3 initial_position_error_ned_m = Vec3::Zero();
  Vec3 initial_velocity_error_ned_mps = Vec3::Zero();
  Vec3 initial_attitude_error_phi_rad = Vec3::Zero();  // R_true = Exp(phi) R_estimate
};

// Runs the scenario; seed overrides scenario.seed when given.
SimulationData Simulate(const Scenario& scenario, std::optional<std::uint64_t> seed = std::nullopt);

// The processing configuration for a simulated data set written into out_dir (paths to
// imu.txt, gnss.txt, truth.nav, truth_imu_errors.txt and out_dir/output; initial state and
// std; noise from imu::NoiseFromModel; lever arm; outage windows in GPS seconds; the true
// deterministic errors as calibration when scenario.write_calibration; with the odometer:
// imu_columns 8, vehicle.odometer in use with its std and scale prior, and its constraint
// point as vehicle.constraint_point_b_m).
io::ProcessingConfig MakeProcessingConfig(const Scenario& scenario, const SimulationData& data,
                                          const std::string& out_dir);

struct SimulationSummary {
  std::string name;
  std::string out_dir;
  std::uint64_t seed = 0;
  std::string imu_model;  // preset name or "custom"
  double start_sow = 0.0;
  double end_sow = 0.0;
  double duration_s = 0.0;
  size_t imu_records = 0;
  size_t gnss_fixes = 0;
  size_t gnss_dropped_in_outages = 0;
  size_t gnss_outliers = 0;
  std::vector<TimeSpan> outages;  // seconds from the start
  double distance_m = 0.0;        // horizontal path length
  double max_speed_mps = 0.0;
  Vec3 start_llh = Vec3::Zero();
  Vec3 end_llh = Vec3::Zero();
  std::vector<std::string> files;  // written, in order
};

// Loads the scenario, simulates it and writes out_dir/imu.txt (raw), imu_ideal.txt,
// gnss.txt, truth.nav, truth_imu_errors.txt and config.yaml through io's writers.
SimulationSummary SimulateToFolder(const std::string& scenario_yaml_path,
                                   const std::string& out_dir,
                                   std::optional<std::uint64_t> seed = std::nullopt);
SimulationSummary SimulateToFolder(const Scenario& scenario, const std::string& out_dir,
                                   std::optional<std::uint64_t> seed = std::nullopt);

}  // namespace memsgins::sim
