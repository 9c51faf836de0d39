// The IMU mounted in the vehicle (MotionProfile::imu_mounting_rpy_rad): the trajectory moves
// the vehicle frame, the IMU senses the same motion in its own axes.
//  - at random times the mounted body's attitude is R_nv R_vb, its rates R_bv times those of
//    the unmounted vehicle, the velocity and position unchanged;
//  - the vehicle frame satisfies the non-holonomic constraint: R_vb R_bn v_n has zero
//    lateral and vertical components (the motion has no side slip);
//  - the mounted IMU's exact increments integrate (ins::Integrate) to the mounted truth as
//    closely as the unmounted ones do;
//  - the scenario key imu.mounting_rpy_deg is read (and range-checked), and the shipped car
//    scenarios carry 1 deg pitch and 2 deg yaw.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/ins/strapdown.h"
#include "memsgins/sim/motion.h"
#include "memsgins/sim/scenario.h"
#include "memsgins/sim/trajectory.h"

namespace memsgins::sim {
namespace {

using math::kDegToRad;

MotionProfile Drive(const Vec3& mounting) {
  MotionBuilder b(Vec3(30.5 * kDegToRad, 114.3 * kDegToRad, 25.0), Vec3(0, 0, 20 * kDegToRad),
                  Vec3::Zero());
  b.Hold(5.0);
  b.ChangeSpeed(12.0, 1.0, 1.0);
  b.Turn(90.0 * kDegToRad, 12.0 * kDegToRad, 1.0, true);
  b.PitchExcursion(3.0 * kDegToRad, 15.0, 3.0);
  b.Turn(-60.0 * kDegToRad, 10.0 * kDegToRad, 1.0, false);
  b.ChangeSpeed(0.0, 1.0, 1.0);
  b.Hold(3.0);
  MotionProfile p = b.Build();
  p.imu_mounting_rpy_rad = mounting;
  return p;
}

TEST(ImuMounting, BodyIsTheVehicleTurnedByTheMounting) {
  const Vec3 mounting = Vec3(0.5, 1.0, 2.0) * kDegToRad;
  const ReferenceTrajectory mounted(Drive(mounting)), plain(Drive(Vec3::Zero()));
  const Mat3 R_vb = math::DcmFromEuler(mounting);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> t(0.0, mounted.duration_s());
  double worst_nhc = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const double ti = t(rng);
    const TrueState a = mounted.At(ti), b = plain.At(ti);
    EXPECT_LT((a.R_nb - b.R_nb * R_vb).norm(), 1e-12) << ti;
    EXPECT_LT((a.v_n - b.v_n).norm(), 1e-12);
    EXPECT_LT((a.llh - b.llh).norm(), 1e-12);
    EXPECT_LT((a.omega_ib_b - R_vb.transpose() * b.omega_ib_b).norm(), 1e-12);
    EXPECT_LT((a.omega_nb_b - R_vb.transpose() * b.omega_nb_b).norm(), 1e-12);
    EXPECT_LT((a.f_b - R_vb.transpose() * b.f_b).norm(), 1e-12);
    EXPECT_LT((math::DcmFromEuler(a.rpy_rad) - a.R_nb).norm(), 1e-12);
    const ins::NavState n = mounted.NavAt(ti);
    EXPECT_LT((n.q_nb.toRotationMatrix() - a.R_nb).norm(), 1e-12);
    // The vehicle frame: v_v = R_vb R_bn v_n = (speed, 0, 0).
    const Vec3 v_v = R_vb * a.R_nb.transpose() * a.v_n;
    worst_nhc = std::max(worst_nhc, v_v.tail<2>().norm());
    EXPECT_GE(v_v.x(), -1e-12);
  }
  EXPECT_LT(worst_nhc, 1e-12);
}

TEST(ImuMounting, MountedIncrementsIntegrateToTheMountedTruth) {
  for (const Vec3& mounting : std::vector<Vec3>{Vec3::Zero(), Vec3(0.0, 1.0, 2.0) * kDegToRad}) {
    const ReferenceTrajectory traj(Drive(mounting));
    const imu::ImuSeries imu = IdealImu(traj, 200.0, 100000.0);
    const ins::Trajectory truth = TruthAtRate(traj, 200.0, 100000.0);
    const ins::Trajectory nav = ins::Integrate(truth.front(), imu);
    double worst_pos = 0.0, worst_att = 0.0;
    for (size_t k = 0; k < nav.size(); ++k) {
      worst_pos = std::max(worst_pos, earth::NedOffset(truth[k].llh, nav[k].llh).norm());
      worst_att = std::max(worst_att, math::LogQuat(truth[k].q_nb * nav[k].q_nb.conjugate()).norm());
    }
    std::printf("mounting %.1f/%.1f deg: strapdown vs truth over %.0f s: %.2e m, %.2e deg\n",
                mounting.y() / kDegToRad, mounting.z() / kDegToRad, traj.duration_s(), worst_pos,
                worst_att / kDegToRad);
    EXPECT_LT(worst_pos, 1e-3);
    EXPECT_LT(worst_att, 1e-6);
  }
}

TEST(ImuMounting, ScenarioKey) {
  const std::string base =
      "start: {llh_deg: [30, 114, 20]}\n"
      "trajectory: {segments: [{static: {duration_s: 10}}]}\n"
      "imu: {rate_hz: 100, mounting_rpy_deg: ";
  const Scenario s = ParseScenario(base + "[0.5, 1, -2]}\n", "m.yaml");
  EXPECT_LT((s.motion.imu_mounting_rpy_rad - Vec3(0.5, 1.0, -2.0) * kDegToRad).norm(), 1e-15);
  EXPECT_TRUE(ParseScenario(base + "[0, 0, 0]}\n", "m.yaml").motion.imu_mounting_rpy_rad.isZero());
  EXPECT_THROW(ParseScenario(base + "[0, 70, 0]}\n", "m.yaml"), Error);
  EXPECT_THROW(ParseScenario(base + "[0, 1]}\n", "m.yaml"), Error);
  for (const char* name : {"car_industrial", "car_consumer", "car_nonstop"}) {
    const Scenario c =
        LoadScenario(std::string(MEMSGINS_SOURCE_DIR) + "/data/scenarios/" + name + ".yaml");
    EXPECT_LT((c.motion.imu_mounting_rpy_rad - Vec3(0.0, 1.0, 2.0) * kDegToRad).norm(), 1e-15)
        << name;
    EXPECT_NEAR(c.motion.duration_s, 1200.0, 1e-6) << name;
  }
}

}  // namespace
}  // namespace memsgins::sim
