#include <algorithm>
#include <cmath>
#include <limits>

#include "memsgins/error.h"
#include "memsgins/graph/smoother.h"
#include "memsgins/pipeline/job.h"
#include "memsgins/pipeline/log.h"

namespace memsgins::pipeline {
namespace {

graph::SmootherOptions MakeOptions(const io::ProcessingConfig& c) {
  graph::SmootherOptions o;
  if (c.smoother.node_interval_s > 0.0) o.max_node_interval_s = c.smoother.node_interval_s;
  o.earth_rotation = c.smoother.earth_rotation;
  o.gnss = c.gnss_model;
  o.max_iterations = c.smoother.max_iterations;
  o.covariance = c.smoother.compute_covariance ? graph::CovarianceMethod::kBlockTridiagonal
                                               : graph::CovarianceMethod::kNone;
  // Land vehicles (graph/smoother.h VehicleConstraints): the still intervals come with the
  // job (JobData::still_intervals), the rest from the configuration.
  static_cast<ins::VehicleModel&>(o.vehicle) = c.vehicle;
  return o;
}

SolverDiagnostics SolverOutcome(const graph::SmootherResult& r) {
  SolverDiagnostics so;
  so.status = graph::ToString(r.status);
  so.converged = r.converged;
  so.iterations = r.iterations;
  so.solves = r.solves;
  so.repropagated_intervals = r.repropagated_intervals;
  so.initial_cost = r.initial_cost;
  so.final_cost = r.final_cost;
  so.nodes = r.nodes.size();
  so.gnss_used = r.num_gnss_used;
  so.gnss_velocity = r.num_gnss_velocity;
  so.covariance_ok = r.covariance_ok;
  so.preintegration_s = r.preintegration_time_s;
  so.solve_s = r.solve_time_s;
  so.covariance_s = r.covariance_time_s;
  so.output_s = r.output_time_s;
  so.report = r.solver_report;
  return so;
}

// The sensor record in force at t (records sorted by time).
const io::ImuErrorRecord* RecordAt(const std::vector<io::ImuErrorRecord>& r, double t,
                                   size_t* hint) {
  if (r.empty()) return nullptr;
  while (*hint + 1 < r.size() && r[*hint + 1].t_s <= t + 1e-9) ++*hint;
  return &r[*hint];
}

}  // namespace

Solution RunSmoother(const JobData& data, const Solution& guess,
                     const std::function<void(const ins::NavState&)>& on_epoch) {
  const io::ProcessingConfig& c = data.config;
  graph::SmootherInput in;
  const std::unique_ptr<imu::ImuSource> imu = OpenImu(data);  // no copy of data.imu
  in.imu_source = imu.get();
  in.gnss = data.gnss;
  in.lever_arm_b = c.lever_arm_b_m;
  in.noise = c.noise;
  in.initial_guess.reserve(guess.trajectory.size());
  size_t hint = 0;
  for (const ins::NavState& s : guess.trajectory) {
    graph::BiasedNavState b;
    b.state = s;
    if (const io::ImuErrorRecord* r = RecordAt(guess.sensor_records, s.t_s, &hint)) {
      b.gyro_bias = r->gyro_bias_rad_per_s;
      b.accel_bias = r->accel_bias_mps2;
    }
    in.initial_guess.push_back(b);
  }
  // Prior on the first node: the configuration's initial state and std (what the KF starts
  // from), so both estimators use the same information.
  in.use_prior = true;
  in.prior.value.state = data.initial;
  in.prior.value.gyro_bias = c.initial_sensor_errors.gyro_bias_rad_per_s;
  in.prior.value.accel_bias = c.initial_sensor_errors.accel_bias_mps2;
  in.prior.pos_std_ned_m = c.initial_std.position_ned_m;
  in.prior.vel_std_ned_mps = c.initial_std.velocity_ned_mps;
  in.prior.att_std_ned_rad = c.initial_std.attitude_ned_rad;
  auto or_inf = [](const math::Vec3& v) {
    math::Vec3 o = v;
    for (int i = 0; i < 3; ++i) if (!(o[i] > 0.0)) o[i] = std::numeric_limits<double>::infinity();
    return o;
  };
  in.prior.gyro_bias_std = or_inf(c.initial_std.gyro_bias_rad_per_s);
  in.prior.accel_bias_std = or_inf(c.initial_std.accel_bias_mps2);

  if (c.vehicle.Still()) in.still_intervals = data.still_intervals;
  graph::SmootherOptions opt = MakeOptions(c);
  if (on_epoch) opt.dense_sink = [&on_epoch](const graph::SmoothedState& d) { on_epoch(d.state); };
  Log& log = Log::Get();
  if (log.ProgressEnabled()) {
    opt.progress = [&log](const std::string& stage, double f) {
      log.Progress("smoother: " + stage, f);
    };
  }
  const graph::SmootherResult r = graph::Smooth(in, opt);
  log.EndProgress();
  Solution s;
  s.name = "fg";
  s.seconds = r.total_time_s;
  if (r.status == graph::SolverStatus::kFailed) {
    s.failure = r.failure;
    SolverDiagnostics so;
    so.failed = true;
    so.status = graph::ToString(r.status);
    so.failure = r.failure;
    so.report = r.solver_report;
    s.diagnostics.solver = so;
    return s;
  }
  s.trajectory.reserve(r.dense.size());
  for (const graph::SmoothedState& d : r.dense) s.trajectory.push_back(d.state);
  // Std and sensor records at the nodes.
  for (const graph::SmoothedState& n : r.nodes) {
    io::ImuErrorRecord e;
    e.t_s = n.state.t_s;
    e.gyro_bias_rad_per_s = n.gyro_bias;
    e.accel_bias_mps2 = n.accel_bias;
    s.sensor_records.push_back(e);
    if (!r.covariance_ok) continue;
    io::StateStdRecord sr;
    sr.t_s = n.state.t_s;
    sr.position_ned_m = n.pos_std_ned_m;
    sr.velocity_ned_mps = n.vel_std_ned_mps;
    sr.attitude_ned_rad = n.att_std_ned_rad;
    sr.gyro_bias_rad_per_s = n.gyro_bias_std;
    sr.accel_bias_mps2 = n.accel_bias_std;
    s.std_records.push_back(sr);
    s.std.push_back(eval::EpochStd{sr.t_s, sr.position_ned_m, sr.velocity_ned_mps,
                                   sr.attitude_ned_rad});
  }
  s.diagnostics.solver = SolverOutcome(r);
  if (c.vehicle.Any()) {
    const graph::VehicleConstraints& vc = opt.vehicle;
    VehicleDiagnostics v;
    v.zupt_factors = r.num_zero_velocity + r.num_zero_velocity_between_nodes;
    v.zero_rate_factors = r.num_zero_angular_rate;
    v.nhc_factors = r.num_nhc + r.num_nhc_between_nodes;
    v.odometer_factors = r.num_odometer + r.num_odometer_between_nodes;
    v.mounting_rpy_rad = r.mounting_rpy_rad;
    v.mounting_estimated = vc.estimate_mounting && r.num_nhc + r.num_odometer > 0;
    if (r.mounting_rpy_std_rad.allFinite()) v.mounting_std_rad = r.mounting_rpy_std_rad;
    if (vc.odometer.use) {
      v.odometer_scale = r.odometer_scale;
      if (std::isfinite(r.odometer_scale_std)) v.odometer_scale_std = r.odometer_scale_std;
    }
    s.diagnostics.vehicle = v;
  }
  Log::Get().Detail("fg: {} nodes, {} iterations, cost {:.4g} -> {:.4g}, {}", r.nodes.size(),
                    r.iterations, r.initial_cost, r.final_cost,
                    r.converged ? "converged" : "NOT converged");
  if (!r.converged) {
    Log::Get().Warn(
        "the smoother did not converge in {} iterations ({}): try smoother.max_iterations "
        "higher{}",
        r.iterations, r.solver_report,
        c.smoother.init_from == io::SmootherInit::kRts
            ? ", a better initial attitude (or its std larger), or smoother.robust_loss: cauchy"
            : ", smoother.init_from: rts, or a better initial attitude");
  }
  return s;
}

}  // namespace memsgins::pipeline
