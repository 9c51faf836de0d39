// The constraints between nodes (factors.h IntervalPoint): analytic tangent Jacobians of the
// zero-velocity, NHC and odometer interval factors against central differences over random
// points and states (bias away from the linearisation point included); and the predicted
// velocity against the exact vehicle motion of vehicle_motion.h: a Preintegration from a
// node stopped at t_i + tau reproduces the true velocity at that time within 0.1 mm/s over
// 1 s (the Earth-rate terms to first order and the gravity held at the node), and the truth
// satisfies NHC and the odometer there (mounting and lever arm included).
#include <gtest/gtest.h>

#include <random>

#include "graph/jacobian_check.h"
#include "graph/vehicle_motion.h"
#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/graph/factors.h"
#include "memsgins/graph/preintegration.h"

namespace memsgins::graph {
namespace {

using testing::AnalyticTangentJacobians;
using testing::Blocks;
using testing::NumericTangentJacobians;
using testing::RelativeJacobianError;

std::vector<double> ToVec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
std::vector<double> ToVec(const Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }
std::vector<double> ToVec(const Vec6& v) { return std::vector<double>(v.data(), v.data() + 6); }

Vec3 Uniform3(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vec3(u(rng), u(rng), u(rng));
}

Mat3 UniformMat(std::mt19937& rng, double scale) {
  Mat3 m;
  for (int c = 0; c < 3; ++c) m.col(c) = Uniform3(rng, scale);
  return m;
}

// A random point about one second into an interval, with Jacobians of the sizes a real
// preintegration has (J_R_bg ~ -tau I, J_V_ba ~ -tau R, J_V_bg ~ tau^2 g).
IntervalPoint RandomPoint(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.05, 1.5);
  IntervalPoint p;
  p.tau_s = u(rng);
  p.delta_R = math::ExpSO3(Uniform3(rng, 0.5));
  p.delta_v = Uniform3(rng, 15.0);
  p.delta_p = Uniform3(rng, 10.0);
  p.moment1 = Uniform3(rng, 8.0);
  p.J_R_bg = -p.tau_s * Mat3::Identity() + UniformMat(rng, 0.05);
  p.J_V_bg = UniformMat(rng, 5.0 * p.tau_s * p.tau_s);
  p.J_V_ba = -p.tau_s * p.delta_R + UniformMat(rng, 0.05);
  p.gyro_bias_lin = Uniform3(rng, 1e-3);
  p.accel_bias_lin = Uniform3(rng, 0.05);
  p.gravity_e = Vec3(-2.0, 5.5, -7.9);
  p.omega_e = earth::EarthRateEcef();
  p.omega_eb_b = Uniform3(rng, 0.3);
  return p;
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

TEST(IntervalFactors, JacobiansOverRandomPointsAndStates) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 200; ++trial) {
    const IntervalPoint p = RandomPoint(rng);
    const Vec3 lever = Uniform3(rng, 2.0);
    const Quat q = math::ExpQuat(Uniform3(rng, 3.0));
    const Vec3 v = Uniform3(rng, 30.0), a = Uniform3(rng, 0.3);
    Vec6 b;
    // The biases away from the linearisation point (as after a solve).
    b << p.gyro_bias_lin + Uniform3(rng, 2e-3), p.accel_bias_lin + Uniform3(rng, 0.05);
    const std::vector<double> steps = {1e-6, 1e-5, 1e-7, 1e-6};
    {
      ZeroVelocityIntervalFactor f(p, 0.02);
      ExpectJacobiansMatch(f, {ToVec(q), ToVec(v), ToVec(b)}, {true, false, false},
                           {1e-6, 1e-5, 1e-7}, 1e-6, "ZUPT interval", trial);
    }
    {
      NonHolonomicIntervalFactor f(p, lever, 0.1, 0.05 + 0.001 * trial);
      ExpectJacobiansMatch(f, {ToVec(q), ToVec(v), ToVec(b), ToVec(a)},
                           {true, false, false, false}, steps, 1e-6, "NHC interval", trial);
    }
    {
      const std::vector<double> s = {0.05 * (trial % 7 - 3) / 3.0};
      OdometerIntervalFactor f(p, 12.0 + trial * 0.01, lever, 0.1);
      Blocks blocks = {ToVec(q), ToVec(v), ToVec(b), ToVec(a), s};
      ExpectJacobiansMatch(f, blocks, {true, false, false, false, false},
                           {1e-6, 1e-5, 1e-7, 1e-6, 1e-6}, 1e-6, "odometer interval", trial);
    }
  }
}

TEST(IntervalFactors, ValuesFollowTheirDefinitions) {
  std::mt19937 rng(32);
  for (int trial = 0; trial < 50; ++trial) {
    const IntervalPoint p = RandomPoint(rng);
    const Vec3 lever = Uniform3(rng, 2.0);
    const Quat q = math::ExpQuat(Uniform3(rng, 3.0));
    const Mat3 R = q.toRotationMatrix();
    const Vec3 v = Uniform3(rng, 30.0), a = Uniform3(rng, 0.3);
    Vec6 b;
    b << p.gyro_bias_lin + Uniform3(rng, 2e-3), p.accel_bias_lin + Uniform3(rng, 0.05);
    // Written out independently of the factors' code.
    const Vec3 dbg = b.head<3>() - p.gyro_bias_lin, dba = b.tail<3>() - p.accel_bias_lin;
    const Mat3 dR = math::ExpSO3(p.J_R_bg * dbg) * p.delta_R;
    const Vec3 dV = p.delta_v + p.J_V_bg * dbg + p.J_V_ba * dba;
    // Coriolis over p(tau) - p_i = v tau + R dP + g tau^2 / 2, and -Omega x R M1.
    const Vec3 dp = v * p.tau_s + R * p.delta_p + 0.5 * p.gravity_e * p.tau_s * p.tau_s;
    const Vec3 v_tau = v + p.gravity_e * p.tau_s + R * dV - p.omega_e.cross(R * p.moment1) -
                       2.0 * p.omega_e.cross(dp);
    const Mat3 R_tau = math::ExpSO3(-p.omega_e * p.tau_s) * R * dR;
    const Vec3 v_v = math::DcmFromEuler(a) * (R_tau.transpose() * v_tau + p.omega_eb_b.cross(lever));
    EXPECT_LT((IntervalVelocity(p, R, v, b) - v_tau).norm(), 1e-10);
    EXPECT_LT((IntervalConstraintVelocity(p, lever, R, v, b, a) - v_v).norm(), 1e-10);
    ZeroVelocityIntervalFactor z(p, 0.02);
    EXPECT_LT((testing::EvaluateResidual(z, {ToVec(q), ToVec(v), ToVec(b)}) - v_tau / 0.02).norm(),
              1e-8);
    NonHolonomicIntervalFactor n(p, lever, 0.1, 0.2);
    const Eigen::VectorXd r = testing::EvaluateResidual(n, {ToVec(q), ToVec(v), ToVec(b), ToVec(a)});
    EXPECT_NEAR(r[0], v_v.y() / 0.1, 1e-8);
    EXPECT_NEAR(r[1], v_v.z() / 0.2, 1e-8);
    OdometerIntervalFactor o(p, 10.0, lever, 0.1);
    EXPECT_NEAR(
        testing::EvaluateResidual(o, {ToVec(q), ToVec(v), ToVec(b), ToVec(a), {0.01}})[0],
        (v_v.x() - 1.01 * 10.0) / 0.1, 1e-8);
  }
  IntervalPoint bad;
  bad.delta_v.x() = std::nan("");
  EXPECT_THROW(ZeroVelocityIntervalFactor(bad, 0.1), Error);
  EXPECT_THROW(ZeroVelocityIntervalFactor(IntervalPoint{}, 0.0), Error);
  EXPECT_THROW(NonHolonomicIntervalFactor(IntervalPoint{}, Vec3::Zero(), 0.1, -1.0), Error);
  EXPECT_THROW(OdometerIntervalFactor(IntervalPoint{}, std::nan(""), Vec3::Zero(), 0.1), Error);
}

TEST(IntervalFactors, PredictTheTrueVelocityBetweenNodes) {
  // A turning, accelerating, pitching vehicle (road roll too), the IMU mounted with a lever
  // arm; exact increments at 200 Hz. From the true state at t_i the interval velocity after
  // tau must be the true one, and the true constraint point moves along the vehicle's x.
  testing::VehicleParams vp;
  vp.mounting_rpy_rad = Vec3(0.5, 1.0, 2.0) * math::kDegToRad;
  vp.lever_arm_b = Vec3(-1.2, 0.1, 0.5);
  vp.speed_knots = {{0.0, 0.0}, {2.0, 0.0}, {8.0, 12.0}, {20.0, 16.0}, {30.0, 5.0}, {40.0, 9.0}};
  vp.heading_terms = {Vec3(1.0, 60.0, 0.0), Vec3(0.3, 20.0, 1.0)};
  vp.roll_terms = {Vec3(0.1 * math::kDegToRad, 3.0, 0.2)};
  const testing::VehicleMotion motion(vp);
  const double dt = 0.005;
  const imu::ImuSeries imu = motion.Series(dt, static_cast<int>(40.0 / dt));
  imu::ImuNoise noise;
  noise.arw = Vec3::Constant(1e-4);
  noise.vrw = Vec3::Constant(1e-3);
  const Vec3 omega_e = earth::EarthRateEcef();
  double worst_v = 0.0, worst_nhc = 0.0, worst_odo = 0.0;
  for (int node = 1; node < 38; ++node) {
    const size_t i0 = static_cast<size_t>(node / dt);  // record ending at the node
    const auto ki = motion.At(imu[i0].t_s);
    Preintegration pre(noise, Vec3::Zero(), Vec3::Zero(), imu[i0], dt);
    Vec6 b = Vec6::Zero();
    for (size_t k = i0 + 1; k <= i0 + static_cast<size_t>(1.0 / dt); ++k) {
      pre.Integrate(imu[k]);
      if ((k - i0) % 20 != 0) continue;  // every 0.1 s
      const auto kt = motion.At(imu[k].t_s);
      const IntervalPoint p =
          MakeIntervalPoint(pre, earth::GravityEcef(ki.p_e), omega_e, kt.omega_eb_b);
      const Vec3 v = IntervalVelocity(p, ki.R_eb, ki.v_e, b);
      worst_v = std::max(worst_v, (v - kt.v_e).norm());
      const Vec3 v_v = IntervalConstraintVelocity(p, vp.lever_arm_b, ki.R_eb, ki.v_e, b,
                                                  vp.mounting_rpy_rad);
      worst_nhc = std::max(worst_nhc, v_v.tail<2>().norm());
      worst_odo = std::max(worst_odo, std::abs(v_v.x() - kt.speed));
    }
  }
  std::printf("interval velocity vs truth over 1 s: %.2e m/s; NHC %.2e m/s, odometer %.2e m/s\n",
              worst_v, worst_nhc, worst_odo);
  EXPECT_LT(worst_v, 1e-4);
  EXPECT_LT(worst_nhc, 1e-4);
  EXPECT_LT(worst_odo, 1e-4);
}

}  // namespace
}  // namespace memsgins::graph
