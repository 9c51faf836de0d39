// The land-vehicle factors (factors.h): analytic tangent Jacobians against central
// differences over random states, residual values against their definitions, and the
// constraint-point velocity against the independent vehicle motion of vehicle_motion.h
// (mounting and lever arm included: forward speed, zero lateral and vertical).
#include <gtest/gtest.h>

#include <random>

#include "graph/jacobian_check.h"
#include "graph/vehicle_motion.h"
#include "memsgins/error.h"
#include "memsgins/graph/factors.h"
#include "memsgins/ins/vehicle_frame.h"

namespace memsgins::graph {
namespace {

using testing::AnalyticTangentJacobians;
using testing::Blocks;
using testing::NumericTangentJacobians;
using testing::RelativeJacobianError;

std::vector<double> ToVec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
std::vector<double> ToVec(const Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }

Vec3 Uniform3(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vec3(u(rng), u(rng), u(rng));
}

void ExpectJacobiansMatch(const ceres::CostFunction& f, const Blocks& blocks,
                          const std::vector<bool>& is_quat, const std::vector<double>& steps,
                          double tol, const char* what, int trial) {
  const auto a = AnalyticTangentJacobians(f, blocks, is_quat);
  const auto n = NumericTangentJacobians(f, blocks, is_quat, steps);
  for (size_t b = 0; b < blocks.size(); ++b) {
    EXPECT_LT(RelativeJacobianError(a[b], n[b]), tol)
        << what << " block " << b << " trial " << trial << "\nanalytic\n"
        << a[b] << "\nnumeric\n"
        << n[b];
  }
}

TEST(ZeroVelocityFactor, ValueAndJacobian) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const double sd = 0.001 + 0.1 * (trial + 1) / 20.0;
    ZeroVelocityFactor f(sd);
    const Vec3 v = Uniform3(rng, 2.0);
    Blocks blocks = {ToVec(v)};
    EXPECT_LT((testing::EvaluateResidual(f, blocks) - v / sd).norm(), 1e-12);
    ExpectJacobiansMatch(f, blocks, {false}, {1e-6}, 1e-8, "ZeroVelocity", trial);
  }
  EXPECT_THROW(ZeroVelocityFactor(0.0), Error);
  EXPECT_THROW(ZeroVelocityFactor(std::nan("")), Error);
}

TEST(ZeroAngularRateFactor, JacobiansAndValue) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const double sd = 1e-4, T = 0.2 + trial * 0.01;
    ZeroAngularRateFactor f(sd, T);
    const Quat q_i = math::ExpQuat(Uniform3(rng, 3.0));
    // Small and large relative rotations.
    const Vec3 rel = Uniform3(rng, trial < 50 ? 1e-3 : 1.5);
    const Quat q_j = q_i * math::ExpQuat(rel);
    Blocks blocks = {ToVec(q_i), ToVec(q_j)};
    // R_i^T R_j = Exp(rel): the residual is rel / (sd T).
    EXPECT_LT((testing::EvaluateResidual(f, blocks) - rel / (sd * T)).norm(),
              1e-9 * rel.norm() / (sd * T));
    ExpectJacobiansMatch(f, blocks, {true, true}, {1e-6, 1e-6}, 1e-6, "ZeroAngularRate", trial);
  }
  EXPECT_THROW(ZeroAngularRateFactor(1e-4, 0.0), Error);
  EXPECT_THROW(ZeroAngularRateFactor(-1.0, 1.0), Error);
}

TEST(NonHolonomicFactor, JacobiansOverRandomStates) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 omega = Uniform3(rng, 0.5), lever = Uniform3(rng, 2.0);
    NonHolonomicFactor f(omega, lever, 0.05 + 0.001 * trial, 0.2);
    const Quat q = math::ExpQuat(Uniform3(rng, 3.0));
    const Vec3 v = Uniform3(rng, 30.0), a = Uniform3(rng, 0.3);
    Blocks blocks = {ToVec(q), ToVec(v), ToVec(a)};
    ExpectJacobiansMatch(f, blocks, {true, false, false}, {1e-6, 1e-5, 1e-6}, 1e-6, "NHC", trial);
    // Value: the vehicle-frame velocity of the constraint point, rows y and z, weighted.
    const Vec3 u = q.toRotationMatrix().transpose() * v + omega.cross(lever);
    const Vec3 v_v = math::DcmFromEuler(a) * u;
    const Eigen::VectorXd r = testing::EvaluateResidual(f, blocks);
    EXPECT_NEAR(r[0], v_v.y() / (0.05 + 0.001 * trial), 1e-9);
    EXPECT_NEAR(r[1], v_v.z() / 0.2, 1e-9);
  }
  EXPECT_THROW(NonHolonomicFactor(Vec3::Zero(), Vec3::Zero(), 0.0, 0.1), Error);
  EXPECT_THROW(NonHolonomicFactor(Vec3::Constant(std::nan("")), Vec3::Zero(), 0.1, 0.1), Error);
}

TEST(OdometerFactor, JacobiansOverRandomStates) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> speed(-3.0, 30.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 omega = Uniform3(rng, 0.5), lever = Uniform3(rng, 2.0);
    const double m = speed(rng);
    OdometerFactor f(m, omega, lever, 0.1);
    const Quat q = math::ExpQuat(Uniform3(rng, 3.0));
    const Vec3 v = Uniform3(rng, 30.0), a = Uniform3(rng, 0.3);
    const std::vector<double> s = {0.05 * (trial % 7 - 3) / 3.0};
    Blocks blocks = {ToVec(q), ToVec(v), ToVec(a), s};
    ExpectJacobiansMatch(f, blocks, {true, false, false, false}, {1e-6, 1e-5, 1e-6, 1e-6}, 1e-6,
                         "Odometer", trial);
    const Vec3 v_v =
        math::DcmFromEuler(a) * (q.toRotationMatrix().transpose() * v + omega.cross(lever));
    EXPECT_NEAR(testing::EvaluateResidual(f, blocks)[0], (v_v.x() - (1.0 + s[0]) * m) / 0.1, 1e-9);
  }
  EXPECT_THROW(OdometerFactor(1.0, Vec3::Zero(), Vec3::Zero(), 0.0), Error);
  EXPECT_THROW(OdometerFactor(std::nan(""), Vec3::Zero(), Vec3::Zero(), 0.1), Error);
}

TEST(ParameterPriorFactor, ValueAndJacobian) {
  Eigen::VectorXd mean(3), sd(3);
  mean << 0.01, -0.02, 0.03;
  sd << 0.1, 0.2, 0.5;
  ParameterPriorFactor f(mean, sd);
  Blocks blocks = {{0.2, 0.1, -0.4}};
  const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(blocks[0].data(), 3);
  EXPECT_LT((testing::EvaluateResidual(f, blocks) - (x - mean).cwiseQuotient(sd)).norm(), 1e-12);
  ExpectJacobiansMatch(f, blocks, {false}, {1e-6}, 1e-8, "ParameterPrior", 0);
  sd[1] = 0.0;
  EXPECT_THROW(ParameterPriorFactor(mean, sd), Error);
  EXPECT_THROW(ParameterPriorFactor(mean, Eigen::VectorXd::Ones(2)), Error);
}

TEST(ConstraintPointVelocity, IsTheForwardSpeedOfTheSimulatedVehicle) {
  // The vehicle motion puts the constraint point on the road with the vehicle's x axis along
  // it; from the IMU's state, mounting and lever arm the velocity there must be (s, 0, 0).
  testing::VehicleParams vp;
  vp.mounting_rpy_rad = Vec3(0.5, 1.0, 2.0) * math::kDegToRad;
  vp.lever_arm_b = Vec3(-1.3, 0.2, 0.6);
  vp.speed_knots = {{0.0, 0.0}, {5.0, 0.0}, {15.0, 14.0}, {40.0, 6.0}, {50.0, 0.0}, {60.0, 0.0}};
  const testing::VehicleMotion motion(vp);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> t(motion.t0_s(), motion.t0_s() + 60.0);
  for (int trial = 0; trial < 200; ++trial) {
    const auto k = motion.At(t(rng));
    const Vec3 v_v = ins::ConstraintPointVelocityVehicle(k.R_eb, k.v_e, k.omega_eb_b,
                                                         vp.lever_arm_b, vp.mounting_rpy_rad);
    EXPECT_LT((v_v - Vec3(k.speed, 0.0, 0.0)).norm(), 1e-9) << trial;
  }
}

}  // namespace
}  // namespace memsgins::graph
