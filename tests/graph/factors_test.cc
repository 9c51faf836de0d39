#include "memsgins/graph/factors.h"

#include <gtest/gtest.h>

#include <random>

#include "graph/exact_motion.h"
#include "graph/jacobian_check.h"
#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/graph/preintegration.h"

namespace memsgins::graph {
namespace {

using testing::AnalyticTangentJacobians;
using testing::Blocks;
using testing::ExactMotion;
using testing::NumericTangentJacobians;
using testing::RelativeJacobianError;

std::vector<double> ToVec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
std::vector<double> ToVec(const Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }
std::vector<double> ToVec(const Vec6& v) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }

Vec3 Uniform3(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vec3(u(rng), u(rng), u(rng));
}

imu::ImuNoise SmallNoise() {
  imu::ImuNoise n;
  n.arw = Vec3(2e-4, 3e-4, 2.5e-4);
  n.vrw = Vec3(2e-3, 1.5e-3, 3e-3);
  return n;
}

// Preintegration of the exact motion over (t_i, t_i + n dt] with a bias linearisation point.
Preintegration MakePreintegration(const ExactMotion& motion, double t_i, double dt, int n,
                                  const Vec3& bg, const Vec3& ba) {
  const imu::ImuSample prev = motion.Increment(t_i - dt, t_i);
  Preintegration pre(SmallNoise(), bg, ba, prev, dt);
  for (int k = 1; k <= n; ++k) pre.Integrate(motion.Increment(t_i + (k - 1) * dt, t_i + k * dt));
  return pre;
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

class ImuFactorJacobians : public ::testing::TestWithParam<bool> {};

TEST_P(ImuFactorJacobians, MatchNumericOverRandomStates) {
  const bool earth_rotation = GetParam();
  std::mt19937 rng(earth_rotation ? 11 : 12);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    testing::MotionParams mp;
    mp.llh0 = Vec3(-1.2 + 2.4 * u01(rng), 3.0 * u01(rng), 2000.0 * u01(rng));
    mp.att0 = Uniform3(rng, 2.0);
    mp.v0_n = Uniform3(rng, 80.0);
    const ExactMotion motion(mp);
    const double dt = 0.005;
    const int n = 40 + static_cast<int>(200 * u01(rng));  // 0.2 .. 1.2 s
    const double t_i = mp.t0_s + 5.0 * u01(rng);
    const double t_j = t_i + n * dt;
    const Vec3 bg_lin = Uniform3(rng, 1e-3), ba_lin = Uniform3(rng, 0.05);
    ImuFactor f(MakePreintegration(motion, t_i, dt, n, bg_lin, ba_lin), earth_rotation);

    // Random states around the truth (large enough that the residual is far from zero).
    Vec6 b_i;
    b_i << bg_lin + Uniform3(rng, 2e-3), ba_lin + Uniform3(rng, 0.1);
    Blocks blocks = {
        ToVec(Vec3(motion.PositionEcef(t_i) + Uniform3(rng, 2.0))),
        ToVec(Quat(math::ExpQuat(Uniform3(rng, 0.1)) * motion.QuatEcef(t_i))),
        ToVec(Vec3(motion.VelocityEcef(t_i) + Uniform3(rng, 0.3))),
        ToVec(b_i),
        ToVec(Vec3(motion.PositionEcef(t_j) + Uniform3(rng, 2.0))),
        ToVec(Quat(math::ExpQuat(Uniform3(rng, 0.1)) * motion.QuatEcef(t_j))),
        ToVec(Vec3(motion.VelocityEcef(t_j) + Uniform3(rng, 0.3))),
    };
    const std::vector<bool> is_quat = {false, true, false, false, false, true, false};
    const std::vector<double> steps = {1e-3, 1e-6, 1e-5, 1e-7, 1e-3, 1e-6, 1e-5};
    ExpectJacobiansMatch(f, blocks, is_quat, steps, 2e-6, "ImuFactor", trial);
  }
}

INSTANTIATE_TEST_SUITE_P(EarthRotation, ImuFactorJacobians, ::testing::Values(true, false));

TEST(ImuFactor, ResidualIsWhitenedRawResidual) {
  const ExactMotion motion;
  const double t_i = motion.t0_s() + 1.0;
  ImuFactor f(MakePreintegration(motion, t_i, 0.005, 200, Vec3::Zero(), Vec3::Zero()), true);
  std::mt19937 rng(3);
  const double t_j = t_i + 1.0;
  Blocks blocks = {ToVec(Vec3(motion.PositionEcef(t_i) + Uniform3(rng, 1.0))),
                   ToVec(motion.QuatEcef(t_i)),
                   ToVec(motion.VelocityEcef(t_i)),
                   ToVec(Vec6::Zero().eval()),
                   ToVec(motion.PositionEcef(t_j)),
                   ToVec(motion.QuatEcef(t_j)),
                   ToVec(motion.VelocityEcef(t_j))};
  std::vector<const double*> ptrs;
  for (const auto& b : blocks) ptrs.push_back(b.data());
  const Eigen::VectorXd r = testing::EvaluateResidual(f, blocks);
  const Eigen::Matrix<double, 9, 1> raw = f.RawResidual(ptrs.data());
  EXPECT_LT((r - f.sqrt_information() * raw).norm(), 1e-9 * r.norm());
  // sqrt_info^T sqrt_info is the inverse covariance.
  const Mat9 info = f.sqrt_information().transpose() * f.sqrt_information();
  EXPECT_LT((info * f.preintegration().Covariance() - Mat9::Identity()).cwiseAbs().maxCoeff(),
            1e-8);
}

TEST(BiasFactor, JacobiansAndValues) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.1, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Vec6 phi, sigma, bi, bj;
    for (int k = 0; k < 6; ++k) {
      phi[k] = u(rng);
      sigma[k] = 1e-4 * u(rng);
    }
    bi.setRandom();
    bj.setRandom();
    BiasFactor f(phi, sigma);
    Blocks blocks = {ToVec(bi), ToVec(bj)};
    const Eigen::VectorXd r = testing::EvaluateResidual(f, blocks);
    EXPECT_LT((r - (bj - phi.cwiseProduct(bi)).cwiseQuotient(sigma)).norm(), 1e-9 * r.norm());
    ExpectJacobiansMatch(f, blocks, {false, false}, {1e-6, 1e-6}, 1e-7, "BiasFactor", trial);
  }
  EXPECT_THROW(BiasFactor(Vec6::Ones(), Vec6::Zero()), Error);
}

TEST(GnssFactor, JacobiansOverRandomStatesAndLeverArms) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    ins::GnssSample fix;
    fix.t_s = trial;
    fix.llh = Vec3(-1.4 + 2.8 * u01(rng), -3.0 + 6.0 * u01(rng), 3000.0 * u01(rng));
    fix.std_ned_m = Vec3(0.02 + u01(rng), 0.02 + u01(rng), 0.05 + 2.0 * u01(rng));
    const Vec3 lever = Uniform3(rng, 2.0);
    GnssFactor f(fix, lever);
    const Quat q = math::ExpQuat(Uniform3(rng, 3.0));
    const Vec3 p = earth::EcefFromGeodetic(fix.llh) + Uniform3(rng, 5.0);
    Blocks blocks = {ToVec(p), ToVec(q)};
    ExpectJacobiansMatch(f, blocks, {false, true}, {1e-3, 1e-6}, 1e-6, "GnssFactor", trial);
    // Value: the NED antenna error divided by the std.
    const Eigen::VectorXd r = testing::EvaluateResidual(f, blocks);
    const Mat3 R_ne = earth::RotationEcefFromNed(fix.llh.x(), fix.llh.y()).transpose();
    const Vec3 err_ned =
        R_ne * (p + q.toRotationMatrix() * lever - earth::EcefFromGeodetic(fix.llh));
    EXPECT_LT((r - err_ned.cwiseQuotient(fix.std_ned_m)).norm(), 1e-6);
  }
}

TEST(GnssFactor, RejectsZeroOrNanStd) {
  ins::GnssSample fix;
  fix.llh = Vec3(0.5, 0.1, 10.0);
  fix.std_ned_m = Vec3(1.0, 0.0, 1.0);
  EXPECT_THROW(GnssFactor(fix, Vec3::Zero()), Error);
  fix.std_ned_m = Vec3(1.0, std::nan(""), 1.0);
  EXPECT_THROW(GnssFactor(fix, Vec3::Zero()), Error);
}

// The antenna velocity factor: Jacobians against central differences, and its value the NED
// antenna velocity error (v + R (w x l) against the fix) over the std.
TEST(GnssVelocityFactor, JacobiansAndValueOverRandomStates) {
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    ins::GnssSample fix;
    fix.t_s = trial;
    fix.llh = Vec3(-1.4 + 2.8 * u01(rng), -3.0 + 6.0 * u01(rng), 3000.0 * u01(rng));
    fix.has_velocity = true;
    fix.v_ned_mps = Uniform3(rng, 30.0);
    fix.vel_std_ned_mps = Vec3(0.01 + u01(rng), 0.02 + u01(rng), 0.05 + u01(rng));
    const Vec3 lever = Uniform3(rng, 2.0);
    const Vec3 omega = Uniform3(rng, 1.0);
    GnssVelocityFactor f(fix, omega, lever, 1e-3);
    const Quat q = math::ExpQuat(Uniform3(rng, 3.0));
    const Mat3 R_en = earth::RotationEcefFromNed(fix.llh.x(), fix.llh.y());
    const Vec3 v = R_en * fix.v_ned_mps + Uniform3(rng, 1.0);
    Blocks blocks = {ToVec(q), ToVec(v)};
    ExpectJacobiansMatch(f, blocks, {true, false}, {1e-6, 1e-5}, 1e-6, "GnssVelocityFactor",
                         trial);
    const Eigen::VectorXd r = testing::EvaluateResidual(f, blocks);
    const Vec3 err_ned =
        R_en.transpose() * (v + q.toRotationMatrix() * omega.cross(lever)) - fix.v_ned_mps;
    EXPECT_LT((r - err_ned.cwiseQuotient(fix.vel_std_ned_mps)).norm(), 1e-9);
  }
}

TEST(GnssVelocityFactor, RejectsAFixWithoutVelocityOrWithABadStd) {
  ins::GnssSample fix;
  fix.llh = Vec3(0.5, 0.1, 10.0);
  EXPECT_THROW(GnssVelocityFactor(fix, Vec3::Zero(), Vec3::Zero(), 1e-3), Error);
  fix.has_velocity = true;
  fix.vel_std_ned_mps = Vec3(0.1, std::nan(""), 0.1);
  EXPECT_THROW(GnssVelocityFactor(fix, Vec3::Zero(), Vec3::Zero(), 1e-3), Error);
  fix.vel_std_ned_mps = Vec3(0.1, 0.0, 0.1);  // floored: accepted
  EXPECT_NO_THROW(GnssVelocityFactor(fix, Vec3::Zero(), Vec3::Zero(), 1e-3));
}

TEST(PriorFactor, JacobiansOverRandomStates) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 llh(-1.4 + 2.8 * u01(rng), -3.0 + 6.0 * u01(rng), 100.0 * u01(rng));
    NodePriorEcef pr;
    pr.p_e = earth::EcefFromGeodetic(llh);
    pr.q_eb = math::ExpQuat(Uniform3(rng, 3.0));
    pr.v_e = Uniform3(rng, 30.0);
    pr.bias.setRandom();
    pr.R_ne = earth::RotationEcefFromNed(llh.x(), llh.y()).transpose();
    pr.pos_std_ned_m = Vec3(1.0 + u01(rng), 2.0, 3.0);
    pr.att_std_ned_rad = Vec3(0.01, 0.02, 0.1 + u01(rng));
    pr.vel_std_ned_mps = Vec3(0.1, 0.2 + u01(rng), 0.3);
    pr.bias_std = Vec6::Constant(1e-3 + u01(rng));
    PriorFactor f(pr);
    Vec6 b = pr.bias + Vec6::Constant(0.01);
    Blocks blocks = {ToVec(Vec3(pr.p_e + Uniform3(rng, 5.0))),
                     ToVec(Quat(math::ExpQuat(Uniform3(rng, 0.5)) * pr.q_eb)),
                     ToVec(Vec3(pr.v_e + Uniform3(rng, 1.0))), ToVec(b)};
    ExpectJacobiansMatch(f, blocks, {false, true, false, false}, {1e-3, 1e-6, 1e-5, 1e-6}, 1e-6,
                         "PriorFactor", trial);
  }
}

TEST(PriorFactor, AttitudeResidualIsTheNedPhiAngle) {
  // With the estimate R = Exp(phi_e) R0, the attitude residual is R_ne phi_e / std.
  const Vec3 llh(0.7, -1.1, 30.0);
  NodePriorEcef pr;
  pr.p_e = earth::EcefFromGeodetic(llh);
  pr.q_eb = math::ExpQuat(Vec3(0.3, -1.0, 2.0));
  pr.R_ne = earth::RotationEcefFromNed(llh.x(), llh.y()).transpose();
  pr.att_std_ned_rad = Vec3(0.01, 0.02, 0.05);
  PriorFactor f(pr);
  const Vec3 phi_n(0.001, -0.002, 0.01);
  const Vec3 phi_e = pr.R_ne.transpose() * phi_n;
  Blocks blocks = {ToVec(pr.p_e), ToVec(Quat(math::ExpQuat(phi_e) * pr.q_eb)), ToVec(pr.v_e),
                   ToVec(pr.bias)};
  const Eigen::VectorXd r = testing::EvaluateResidual(f, blocks);
  EXPECT_LT((r.segment<3>(3) - phi_n.cwiseQuotient(pr.att_std_ned_rad)).norm(), 1e-9);
  EXPECT_LT(r.head<3>().norm() + r.tail<9>().norm(), 1e-9);
  // Infinite std: no weight; non-positive std: an error.
  pr.att_std_ned_rad = Vec3::Constant(std::numeric_limits<double>::infinity());
  PriorFactor g(pr);
  EXPECT_EQ(testing::EvaluateResidual(g, blocks).segment<3>(3).norm(), 0.0);
  pr.att_std_ned_rad = Vec3(0.1, -1.0, 0.1);
  EXPECT_THROW(PriorFactor{pr}, Error);
}

}  // namespace
}  // namespace memsgins::graph
