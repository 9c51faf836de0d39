// GNSS velocity in both estimators on a simulated drive with turns, a 1.3 m lever arm and a
// 30 s outage (the simulator's antenna velocity, 5 cm/s white noise): the smoother and RTS,
// which solve the same problem, agree; both estimate the velocity better than from the
// positions alone; and the smoother's velocity error stays within its std.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "memsgins/eval/metrics.h"
#include "memsgins/pipeline/job.h"
#include "memsgins/sim/scenario.h"

namespace memsgins::pipeline {
namespace {

const char* kScenario = R"(
name: gnss_velocity
seed: 11
start:
  sow: 100000.0
  llh_deg: [30.5, 114.3, 20.0]
  rpy_deg: [0.0, 0.0, 30.0]
trajectory:
  segments:
    - static: {duration_s: 30}
    - accelerate: {speed_mps: 12, accel_mps2: 1.0}
    - cruise: {duration_s: 20}
    - turn: {angle_deg: 90, rate_deg_s: 12}
    - cruise: {duration_s: 20}
    - turn: {angle_deg: -120, rate_deg_s: 10}
    - cruise: {duration_s: 30}
    - turn: {angle_deg: 150, rate_deg_s: 15}
    - cruise: {duration_s: 20}
imu:
  rate_hz: 100
  preset: industrial
gnss:
  rate_hz: 1
  std_ned_m: [0.3, 0.3, 0.5]
  velocity_std_mps: 0.05
  lever_arm_m: [0.5, 0.2, -1.2]
outages:
  windows_s: [[100, 130]]
output:
  calibration: lab
)";

struct VelocityRun {
  double vel_rms_rts = 0.0, vel_rms_fg = 0.0, rts_fg_pos_rms = 0.0, vel_err_over_std_fg = 0.0;
  int kf_velocity_used = 0, fg_velocity_factors = 0;
};

double VelocityRms(const ins::Trajectory& estimate, const ins::Trajectory& truth) {
  double sum = 0.0;
  int n = 0;
  for (const eval::EpochError& e : eval::ComputeErrors(estimate, truth)) {
    sum += e.vel_ned_mps.squaredNorm();
    ++n;
  }
  return std::sqrt(sum / std::max(n, 1));
}

VelocityRun Process(bool use_velocity) {
  const sim::Scenario scenario = sim::ParseScenario(kScenario, "gnss_velocity.yaml");
  const sim::SimulationData sd = sim::Simulate(scenario);
  io::ProcessingConfig cfg = sim::MakeProcessingConfig(scenario, sd, testing::TempDir());
  cfg.gnss_model.use_velocity = use_velocity;
  const JobData data = PrepareJob(cfg, sd.raw_imu, sd.gnss.fixes, sd.truth);
  const FilterOutputs f = RunFilter(data, true);
  const Solution fg = RunSmoother(data, *f.rts);
  VelocityRun r;
  r.vel_rms_rts = VelocityRms(f.rts->trajectory, data.truth);
  r.vel_rms_fg = VelocityRms(fg.trajectory, data.truth);
  r.rts_fg_pos_rms = 0.0;
  const std::vector<eval::EpochError> d = eval::ComputeErrors(fg.trajectory, f.rts->trajectory);
  for (const eval::EpochError& e : d) r.rts_fg_pos_rms += e.pos_ned_m.head<2>().squaredNorm();
  r.rts_fg_pos_rms = std::sqrt(r.rts_fg_pos_rms / std::max<size_t>(d.size(), 1));
  // RMS over the std epochs of the horizontal velocity error over its std, per axis.
  const std::vector<eval::EpochError> e = eval::ComputeErrors(fg.trajectory, data.truth);
  double sum = 0.0;
  int n = 0;
  size_t k = 0;
  for (const eval::EpochStd& sd : fg.std) {
    while (k < e.size() && e[k].t_s < sd.t_s - 1e-6) ++k;
    if (k == e.size() || std::abs(e[k].t_s - sd.t_s) > 1e-6) continue;
    for (int i = 0; i < 2; ++i) {
      const double z = e[k].vel_ned_mps[i] / sd.vel_ned_mps[i];
      sum += z * z;
      ++n;
    }
  }
  r.vel_err_over_std_fg = std::sqrt(sum / std::max(n, 1));
  const KfGnssDiagnostics& g = *f.kf.diagnostics.gnss;
  r.kf_velocity_used = g.velocity ? g.velocity->used : 0;
  r.fg_velocity_factors = fg.diagnostics.solver->gnss_velocity;
  return r;
}

TEST(GnssVelocityPipeline, BothEstimatorsUseItAndAgree) {
  const VelocityRun without = Process(false);
  const VelocityRun with = Process(true);
  std::printf(
      "velocity RMS [m/s]: RTS %.4f -> %.4f, fg %.4f -> %.4f; RTS-fg horizontal %.4f m; fg "
      "velocity error/std %.2f; KF velocity updates %d, fg factors %d\n",
      without.vel_rms_rts, with.vel_rms_rts, without.vel_rms_fg, with.vel_rms_fg,
      with.rts_fg_pos_rms, with.vel_err_over_std_fg, with.kf_velocity_used,
      with.fg_velocity_factors);
  EXPECT_EQ(without.kf_velocity_used, 0);
  EXPECT_EQ(without.fg_velocity_factors, 0);
  EXPECT_GT(with.kf_velocity_used, 120);  // 136 fixes outside the outage
  EXPECT_GT(with.fg_velocity_factors, 120);
  EXPECT_LT(with.vel_rms_rts, 0.9 * without.vel_rms_rts);
  EXPECT_LT(with.vel_rms_fg, 0.9 * without.vel_rms_fg);
  EXPECT_LT(with.rts_fg_pos_rms, 0.02);
  EXPECT_GT(with.vel_err_over_std_fg, 0.3);
  EXPECT_LT(with.vel_err_over_std_fg, 2.0);
}

}  // namespace
}  // namespace memsgins::pipeline
