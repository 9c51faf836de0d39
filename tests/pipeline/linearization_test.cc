// Where linearisation bites (issue 5): the initial yaw 20 deg wrong with a 30 deg prior std,
// an industrial MEMS IMU and a drive with turns. The forward KF linearises its error model at a
// heading 20 deg off until the first acceleration makes the yaw observable, and RTS smooths
// those linearisation errors rather than removing them; the smoother relinearises every factor
// at its own estimate and must reach the right heading once the vehicle has turned, with
// smaller errors than RTS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "memsgins/earth/earth.h"
#include "memsgins/eval/metrics.h"
#include "memsgins/math/so3.h"
#include "memsgins/pipeline/job.h"
#include "memsgins/sim/scenario.h"

namespace memsgins::pipeline {
namespace {

constexpr double kDeg = M_PI / 180.0;

const char* kScenario = R"(
name: yaw20
seed: 7
start:
  sow: 100000.0
  llh_deg: [30.5, 114.3, 20.0]
  rpy_deg: [0.0, 0.0, 30.0]
trajectory:
  segments:
    - static: {duration_s: 60}
    - accelerate: {speed_mps: 12, accel_mps2: 1.0}
    - cruise: {duration_s: 20}
    - turn: {angle_deg: 90, rate_deg_s: 12}
    - cruise: {duration_s: 20}
    - turn: {angle_deg: -60, rate_deg_s: 10}
    - cruise: {duration_s: 30}
    - turn: {angle_deg: 150, rate_deg_s: 15}
    - cruise: {duration_s: 20}
imu:
  rate_hz: 200
  preset: industrial
gnss:
  rate_hz: 1
  std_ned_m: [0.3, 0.3, 0.5]
  lever_arm_m: [0.5, 0.2, -1.2]
outages:
  windows_s: [[145, 175]]
initial_errors:
  position_std_m: [0.5, 0.5, 1.0]
  velocity_std_mps: [0.05, 0.05, 0.05]
  attitude_std_deg: [0.1, 0.1, 0.5]
output:
  calibration: lab
)";

struct YawErrors {
  double max_rad = 0.0, rms_rad = 0.0;
};
// |yaw error| of a solution over the truth epochs after t_after_s.
YawErrors YawErrorAfter(const ins::Trajectory& estimate, const ins::Trajectory& truth,
                        double t_after_s) {
  YawErrors y;
  double sum2 = 0.0;
  int n = 0;
  for (const eval::EpochError& e : eval::ComputeErrors(estimate, truth)) {
    if (e.t_s <= t_after_s) continue;
    y.max_rad = std::max(y.max_rad, std::abs(e.att_phi_rad.z()));
    sum2 += e.att_phi_rad.z() * e.att_phi_rad.z();
    ++n;
  }
  y.rms_rad = std::sqrt(sum2 / std::max(n, 1));
  return y;
}

struct Processed {
  YawErrors yaw_kf, yaw_rts, yaw_fg;
  Score rts, fg;
  ins::Trajectory fg_trajectory;
};

Processed Process(const sim::Scenario& scenario, const sim::SimulationData& sd, double yaw_offset_rad) {
  io::ProcessingConfig cfg = sim::MakeProcessingConfig(scenario, sd, testing::TempDir());
  EXPECT_TRUE(cfg.initial_state && cfg.initial_state->rpy_rad);
  cfg.initial_state->rpy_rad->z() += yaw_offset_rad;
  cfg.initial_std.attitude_ned_rad.z() = 30.0 * kDeg;
  const JobData data = PrepareJob(cfg, sd.raw_imu, sd.gnss.fixes, sd.truth);
  const FilterOutputs f = RunFilter(data, true);
  const Solution fg = RunSmoother(data, *f.rts);
  EXPECT_TRUE(fg.diagnostics.solver->converged);
  // The first turn ends 60 + 12 + 20 + 7.5 s after the start; allow 5 s more.
  const double t_after = data.imu.front().t_s + 104.5;
  Processed r;
  r.yaw_kf = YawErrorAfter(f.kf.trajectory, data.truth, t_after);
  r.yaw_rts = YawErrorAfter(f.rts->trajectory, data.truth, t_after);
  r.yaw_fg = YawErrorAfter(fg.trajectory, data.truth, t_after);
  r.rts = *ScoreSolution(*f.rts, data);
  r.fg = *ScoreSolution(fg, data);
  r.fg_trajectory = fg.trajectory;
  return r;
}

// Over several seeds: the smoother started 20 deg off converges to the solution it reaches
// from the right heading (the same optimum), its yaw error after the first turn is within
// 0.2 deg, and on average it beats RTS, which keeps the forward pass's linearisation
// errors.
TEST(Linearisation, SmootherFindsTheHeadingAfterTheFirstTurnFromA20DegreeError) {
  const sim::Scenario scenario = sim::ParseScenario(kScenario, "yaw20.yaml");
  constexpr int kSeeds = 4;
  double rts_drift = 0.0, fg_drift = 0.0, rts_rms = 0.0, fg_rms = 0.0;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    SCOPED_TRACE(seed);
    const sim::SimulationData sd = sim::Simulate(scenario, seed);
    const Processed off = Process(scenario, sd, 20.0 * kDeg);
    const Processed right = Process(scenario, sd, 0.0);
    std::printf(
        "seed %d: yaw error after the first turn max/RMS [deg]: kf %.3f/%.3f, rts %.3f/%.3f, "
        "fg %.3f/%.3f (from the right yaw: rts %.3f/%.3f, fg %.3f/%.3f); outage drift rts "
        "%.3f, fg %.3f m\n",
        static_cast<int>(seed), off.yaw_kf.max_rad / kDeg, off.yaw_kf.rms_rad / kDeg,
        off.yaw_rts.max_rad / kDeg, off.yaw_rts.rms_rad / kDeg, off.yaw_fg.max_rad / kDeg,
        off.yaw_fg.rms_rad / kDeg, right.yaw_rts.max_rad / kDeg, right.yaw_rts.rms_rad / kDeg,
        right.yaw_fg.max_rad / kDeg, right.yaw_fg.rms_rad / kDeg,
        off.rts.outage_rms_of_max_horizontal_m, off.fg.outage_rms_of_max_horizontal_m);
    // The same optimum from both starts.
    EXPECT_NEAR(off.yaw_fg.max_rad, right.yaw_fg.max_rad, 0.005 * kDeg);
    ASSERT_EQ(off.fg_trajectory.size(), right.fg_trajectory.size());
    double worst_m = 0.0;
    for (size_t k = 0; k < off.fg_trajectory.size(); k += 200) {
      const math::Vec3 d = earth::NedOffset(right.fg_trajectory[k].llh, off.fg_trajectory[k].llh);
      worst_m = std::max(worst_m, d.norm());
    }
    EXPECT_LT(worst_m, 0.01);
    EXPECT_LT(off.yaw_fg.max_rad, 0.2 * kDeg);
    rts_drift += off.rts.outage_rms_of_max_horizontal_m / kSeeds;
    fg_drift += off.fg.outage_rms_of_max_horizontal_m / kSeeds;
    rts_rms += off.rts.stats.pos_m.horizontal_rms / kSeeds;
    fg_rms += off.fg.stats.pos_m.horizontal_rms / kSeeds;
  }
  std::printf("mean over %d seeds: outage drift rts %.3f, fg %.3f m; horizontal RMS rts %.3f, "
              "fg %.3f m\n", kSeeds, rts_drift, fg_drift, rts_rms, fg_rms);
  EXPECT_LT(fg_drift, rts_drift);
  EXPECT_LT(fg_rms, rts_rms);
}

}  // namespace
}  // namespace memsgins::pipeline
