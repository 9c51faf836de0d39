// The constraint-point velocity (vehicle_frame.h): its value against the kinematics written
// out (rigid body, mounting rotation), and its Jacobians against central differences over
// random states.
#include "memsgins/ins/vehicle_frame.h"

#include <gtest/gtest.h>

#include <random>

namespace memsgins::ins {
namespace {

Vec3 Uniform3(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vec3(u(rng), u(rng), u(rng));
}

struct State {
  Mat3 R_nb;
  Vec3 v_n, omega_eb_b, lever_arm_b, mounting_rpy_rad;
};

State RandomState(std::mt19937& rng) {
  State s;
  s.R_nb = math::ExpSO3(Uniform3(rng, 3.0));
  s.v_n = Uniform3(rng, 20.0);
  s.omega_eb_b = Uniform3(rng, 0.5);
  s.lever_arm_b = Uniform3(rng, 2.0);
  s.mounting_rpy_rad = Uniform3(rng, 0.1);
  return s;
}

Vec3 Velocity(const State& s) {
  return ConstraintPointVelocityVehicle(s.R_nb, s.v_n, s.omega_eb_b, s.lever_arm_b,
                                        s.mounting_rpy_rad);
}

TEST(ConstraintPointVelocity, IsTheRigidBodyVelocityInTheVehicleFrame) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const State s = RandomState(rng);
    // The point's velocity in n: v_n + R_nb (w x l); into the body, then the vehicle frame.
    const Vec3 v_point_n = s.v_n + s.R_nb * s.omega_eb_b.cross(s.lever_arm_b);
    const Vec3 expected = math::DcmFromEuler(s.mounting_rpy_rad) * s.R_nb.transpose() * v_point_n;
    EXPECT_LT((Velocity(s) - expected).norm(), 1e-12 * (1.0 + expected.norm())) << trial;
    ConstraintPointVelocityJacobians J;
    const Vec3 with_jacobians = ConstraintPointVelocityVehicle(
        s.R_nb, s.v_n, s.omega_eb_b, s.lever_arm_b, s.mounting_rpy_rad, &J);
    EXPECT_LT((with_jacobians - Velocity(s)).norm(), 1e-14 * (1.0 + expected.norm())) << trial;
  }
}

TEST(ConstraintPointVelocity, JacobiansMatchCentralDifferences) {
  std::mt19937 rng(4);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const State s = RandomState(rng);
    ConstraintPointVelocityJacobians J;
    ConstraintPointVelocityVehicle(s.R_nb, s.v_n, s.omega_eb_b, s.lever_arm_b,
                                   s.mounting_rpy_rad, &J);
    Mat3 num_att, num_vel, num_mount;
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = h * Vec3::Unit(i);
      State p = s, m = s;
      p.R_nb = math::ExpSO3(e) * s.R_nb;
      m.R_nb = math::ExpSO3(-e) * s.R_nb;
      num_att.col(i) = (Velocity(p) - Velocity(m)) / (2.0 * h);
      p = s;
      m = s;
      p.v_n += e;
      m.v_n -= e;
      num_vel.col(i) = (Velocity(p) - Velocity(m)) / (2.0 * h);
      p = s;
      m = s;
      p.mounting_rpy_rad += e;
      m.mounting_rpy_rad -= e;
      num_mount.col(i) = (Velocity(p) - Velocity(m)) / (2.0 * h);
    }
    EXPECT_LT((J.attitude - num_att).norm(), 1e-6 * (1.0 + num_att.norm())) << trial;
    EXPECT_LT((J.velocity - num_vel).norm(), 1e-6 * (1.0 + num_vel.norm())) << trial;
    EXPECT_LT((J.mounting - num_mount).norm(), 1e-6 * (1.0 + num_mount.norm())) << trial;
    const Vec3 v_v = ConstraintPointVelocityVehicle(s.R_nb, s.v_n, s.omega_eb_b, s.lever_arm_b,
                                                    s.mounting_rpy_rad, nullptr);
    EXPECT_EQ(J.mounting, ConstraintPointVelocityMountingJacobian(v_v, s.mounting_rpy_rad));
  }
}

}  // namespace
}  // namespace memsgins::ins
