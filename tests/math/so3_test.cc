// Properties of math/so3 over many random rotations: Exp/Log round trips (matrix and
// quaternion) including angles near 0 and near pi, the right and left Jacobians against
// central differences, Jr * Jr^{-1} = I, Euler <-> DCM <-> quaternion round trips including
// near gimbal lock, Skew, and the angle wrappers.
#include "memsgins/math/so3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace memsgins::math {
namespace {

constexpr int kTrials = 2000;

Vec3 RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v(n(rng), n(rng), n(rng));
  while (v.norm() < 1e-6) v = Vec3(n(rng), n(rng), n(rng));
  return v.normalized();
}

// Rotation vectors with angles spread over the three regimes the formulas treat differently:
// tiny (1e-9 .. 1e-4, log-uniform), generic (0 .. pi), and near pi (pi - 1e-6 .. pi).
std::vector<Vec3> RandomRotationVectors(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    double angle;
    switch (i % 3) {
      case 0: angle = std::pow(10.0, -9.0 + 5.0 * u(rng)); break;
      case 1: angle = kPi * u(rng); break;
      default: angle = kPi - 1e-6 * u(rng); break;
    }
    out.push_back(angle * RandomUnit(rng));
  }
  return out;
}

double AngleBetween(const Mat3& a, const Mat3& b) { return LogSO3(a.transpose() * b).norm(); }

// The explicit ZYX product written out element by element (independent of Eigen's AngleAxis).
Mat3 ZyxByHand(double r, double p, double y) {
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(p), sp = std::sin(p);
  const double cy = std::cos(y), sy = std::sin(y);
  Mat3 m;
  m << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return m;
}

TEST(So3, SkewIsCrossProductAndAntisymmetric) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    EXPECT_LT((Skew(a) * b - a.cross(b)).norm(), 1e-12 * (1.0 + a.norm() * b.norm()));
    EXPECT_EQ((Skew(a) + Skew(a).transpose()).norm(), 0.0);
  }
}

TEST(So3, ExpIsOrthonormalAndMatchesRodriguesAndQuaternion) {
  for (const Vec3& phi : RandomRotationVectors(2, kTrials)) {
    const Mat3 R = ExpSO3(phi);
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    // The rotation axis is fixed and the angle is |phi| (Eigen's AngleAxis as a reference).
    const double angle = phi.norm();
    const Mat3 R_ref = Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
    EXPECT_LT((R - R_ref).norm(), 1e-14) << phi.transpose();
    EXPECT_LT((ExpQuat(phi).toRotationMatrix() - R).norm(), 1e-14);
    EXPECT_NEAR(ExpQuat(phi).norm(), 1.0, 1e-15);
  }
}

TEST(So3, LogInvertsExpMatrixAndQuaternion) {
  for (const Vec3& phi : RandomRotationVectors(3, kTrials)) {
    const double angle = phi.norm();
    const Vec3 from_quat = LogQuat(ExpQuat(phi));
    // The quaternion path is relatively exact even for tiny angles.
    EXPECT_LT((from_quat - phi).norm(), 1e-13 * angle + 1e-15) << angle;
    // The matrix path loses relative precision below ~1e-8 rad (R - I ~ angle), so the bound
    // is absolute there; near pi it stays exact because |phi| < pi.
    const Vec3 from_dcm = LogSO3(ExpSO3(phi));
    EXPECT_LT((from_dcm - phi).norm(), 1e-13 * angle + 2e-16) << angle;
    EXPECT_GE(from_dcm.norm(), 0.0);
    EXPECT_LE(from_dcm.norm(), kPi);
    EXPECT_LE(from_quat.norm(), kPi);
  }
}

TEST(So3, LogOfAnyRotationHasAngleInZeroPi) {
  // Exp of angles beyond pi wraps: Log returns the equivalent rotation with angle <= pi.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 4.0 * kPi);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 phi = u(rng) * RandomUnit(rng);
    const Mat3 R = ExpSO3(phi);
    const Vec3 lr = LogSO3(R);
    const Vec3 lq = LogQuat(ExpQuat(phi));
    EXPECT_LE(lr.norm(), kPi + 1e-15);
    EXPECT_LE(lq.norm(), kPi + 1e-15);
    EXPECT_LT(AngleBetween(ExpSO3(lr), R), 1e-12);
    EXPECT_LT(AngleBetween(ExpSO3(lq), R), 1e-12);
  }
}

TEST(So3, LogAtExactlyPiRecoversTheAxisUpToSign) {
  std::mt19937 rng(5);
  for (int i = 0; i < 200; ++i) {
    const Vec3 axis = RandomUnit(rng);
    const Mat3 R = 2.0 * axis * axis.transpose() - Mat3::Identity();  // rotation by pi
    const Vec3 phi = LogSO3(R);
    EXPECT_NEAR(phi.norm(), kPi, 1e-12);
    EXPECT_NEAR(std::abs(phi.normalized().dot(axis)), 1.0, 1e-12);
  }
}

TEST(So3, LogQuatIgnoresSignAndNorm) {
  for (const Vec3& phi : RandomRotationVectors(6, 300)) {
    Quat q = ExpQuat(phi);
    Quat scaled(q.coeffs() * -3.7);
    EXPECT_LT((LogQuat(scaled) - LogQuat(q)).norm(), 1e-13);
  }
}

// Central-difference columns of a function R^3 -> R^3.
template <typename F>
Mat3 NumericJacobian(F f, double eps) {
  Mat3 J;
  for (int i = 0; i < 3; ++i) {
    const Vec3 e = Vec3::Unit(i) * eps;
    J.col(i) = (f(e) - f(-e)) / (2.0 * eps);
  }
  return J;
}

TEST(So3, RightJacobianMatchesCentralDifferences) {
  // Exp(phi + d) = Exp(phi) Exp(Jr d + O(d^2))  =>  Jr = d/dd Log(Exp(phi)^T Exp(phi + d)).
  for (const Vec3& phi : RandomRotationVectors(7, kTrials)) {
    const Mat3 R_t = ExpSO3(phi).transpose();
    const Mat3 J_num =
        NumericJacobian([&](const Vec3& d) { return LogSO3(R_t * ExpSO3(phi + d)); }, 1e-6);
    EXPECT_LT((RightJacobianSO3(phi) - J_num).norm(), 1e-8) << phi.norm();
    const Quat q_c = ExpQuat(phi).conjugate();
    const Mat3 J_num_q =
        NumericJacobian([&](const Vec3& d) { return LogQuat(q_c * ExpQuat(phi + d)); }, 1e-6);
    EXPECT_LT((RightJacobianSO3(phi) - J_num_q).norm(), 1e-8) << phi.norm();
  }
}

TEST(So3, LeftJacobianMatchesCentralDifferences) {
  // Exp(phi + d) = Exp(Jl d) Exp(phi)  =>  Jl = d/dd Log(Exp(phi + d) Exp(phi)^T).
  for (const Vec3& phi : RandomRotationVectors(8, kTrials)) {
    const Mat3 R_t = ExpSO3(phi).transpose();
    const Mat3 J_num =
        NumericJacobian([&](const Vec3& d) { return LogSO3(ExpSO3(phi + d) * R_t); }, 1e-6);
    EXPECT_LT((LeftJacobianSO3(phi) - J_num).norm(), 1e-8) << phi.norm();
    EXPECT_LT((LeftJacobianSO3(phi) - RightJacobianSO3(phi).transpose()).norm(), 1e-14);
  }
}

TEST(So3, FirstOrderPerturbationIsAccurateToSecondOrder) {
  // |Log(Exp(phi + d)^T Exp(phi) Exp(Jr d))| = O(|d|^2): shrinking d by 10 shrinks it ~100x.
  std::mt19937 rng(9);
  for (const Vec3& phi : RandomRotationVectors(9, 300)) {
    const Vec3 d = 1e-3 * RandomUnit(rng);
    auto residual = [&](const Vec3& dd) {
      const double r = LogSO3(ExpSO3(phi + dd).transpose() * ExpSO3(phi) *
                              ExpSO3(RightJacobianSO3(phi) * dd))
                           .norm();
      const double l = LogSO3(ExpSO3(phi + dd).transpose() * ExpSO3(LeftJacobianSO3(phi) * dd) *
                              ExpSO3(phi))
                           .norm();
      return std::max(r, l);
    };
    const double big = residual(d), small = residual(0.1 * d);
    EXPECT_LT(big, 1e-6);
    EXPECT_LT(small, 0.02 * big + 1e-14);
  }
}

TEST(So3, JacobianInversesAreInverses) {
  for (const Vec3& phi : RandomRotationVectors(10, kTrials)) {
    EXPECT_LT((RightJacobianSO3(phi) * RightJacobianInverseSO3(phi) - Mat3::Identity()).norm(),
              1e-12)
        << phi.norm();
    EXPECT_LT((LeftJacobianSO3(phi) * LeftJacobianInverseSO3(phi) - Mat3::Identity()).norm(),
              1e-12);
    EXPECT_LT((RightJacobianInverseSO3(phi) - RightJacobianSO3(phi).inverse()).norm(), 1e-10);
  }
}

TEST(So3, JacobiansOnTheSmallAngleBranchBoundaryAreContinuous) {
  // The series and closed forms must agree where the code switches between them.
  std::mt19937 rng(11);
  for (int i = 0; i < 300; ++i) {
    const Vec3 axis = RandomUnit(rng);
    for (double angle : {1e-8, 1e-5, 1e-4}) {
      // lo and hi straddle the switch and differ by ~1e-15 relative, so any jump between the
      // two branches shows up directly (the functions are Lipschitz with constant ~1).
      const Vec3 lo = angle * (1.0 - 1e-15) * axis, hi = angle * (1.0 + 1e-15) * axis;
      EXPECT_LT((ExpSO3(lo) - ExpSO3(hi)).norm(), 1e-15);
      EXPECT_LT((RightJacobianSO3(lo) - RightJacobianSO3(hi)).norm(), 1e-15);
      EXPECT_LT((RightJacobianInverseSO3(lo) - RightJacobianInverseSO3(hi)).norm(), 1e-15);
      EXPECT_LT((LogQuat(ExpQuat(lo)) - lo).norm(), 1e-20 + 1e-14 * angle);
    }
  }
}

// The shared-trigonometry pair equals the two functions, on every branch and across their
// switches, for angles from 1e-9 rad to pi.
TEST(So3, ExpAndRightJacobianTogetherEqualTheSeparateFunctions) {
  std::vector<Vec3> phis = RandomRotationVectors(23, 400);
  std::mt19937 rng(29);
  for (double angle : {1e-9, 0.99e-8, 1.01e-8, 3e-6, 0.99e-5, 1.01e-5, 1e-3, 0.1, 3.1}) {
    for (int i = 0; i < 20; ++i) phis.push_back(angle * RandomUnit(rng));
  }
  for (const Vec3& phi : phis) {
    Mat3 R, Jr;
    ExpAndRightJacobianSO3(phi, &R, &Jr);
    EXPECT_LT((R - ExpSO3(phi)).cwiseAbs().maxCoeff(), 2e-15) << phi.transpose();
    EXPECT_LT((Jr - RightJacobianSO3(phi)).cwiseAbs().maxCoeff(), 2e-15 + 1e-12 * phi.norm())
        << phi.transpose();
  }
}

TEST(So3, DcmFromEulerIsZyxProduct) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> a(-kPi, kPi), p(-kPi / 2, kPi / 2);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 rpy(a(rng), p(rng), a(rng));
    EXPECT_LT((DcmFromEuler(rpy) - ZyxByHand(rpy.x(), rpy.y(), rpy.z())).norm(), 1e-14);
    EXPECT_LT((QuatFromEuler(rpy).toRotationMatrix() - DcmFromEuler(rpy)).norm(), 1e-14);
    EXPECT_GE(QuatFromEuler(rpy).w(), 0.0);
  }
  // Yaw turns the forward axis from north to east: R_nb e_x = (cos y, sin y, 0).
  const Vec3 fwd = DcmFromEuler(Vec3(0, 0, 0.3)) * Vec3::UnitX();
  EXPECT_LT((fwd - Vec3(std::cos(0.3), std::sin(0.3), 0.0)).norm(), 1e-15);
  // Positive pitch raises the nose: the forward axis gets a negative down component.
  EXPECT_LT((DcmFromEuler(Vec3(0, 0.2, 0)) * Vec3::UnitX()).z(), 0.0);
  // Positive roll lowers the right wing: the right axis gets a positive down component.
  EXPECT_GT((DcmFromEuler(Vec3(0.2, 0, 0)) * Vec3::UnitY()).z(), 0.0);
}

TEST(So3, EulerRateMatrixIsTheDerivativeOfTheRotation) {
  // dR = [E da]x R: the rotation between R(a + d e_j) and R(a - d e_j), divided by 2 d, is
  // column j of E; and R(a + da) x = R(a) x - [R(a) x]x E da to first order. Random angles
  // over the whole range except near gimbal lock.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> a(-kPi, kPi), p(-1.4, 1.4), v(-10.0, 10.0);
  const double eps = 1e-6;
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 rpy(a(rng), p(rng), a(rng));
    const Vec3 x(v(rng), v(rng), v(rng));
    const Mat3 E = EulerRateMatrix(rpy);
    const Mat3 J = -Skew(DcmFromEuler(rpy) * x) * E;
    for (int j = 0; j < 3; ++j) {
      Vec3 d = Vec3::Zero();
      d(j) = eps;
      const Vec3 w =
          LogSO3(DcmFromEuler(rpy + d) * DcmFromEuler(rpy - d).transpose()) / (2.0 * eps);
      EXPECT_LT((w - E.col(j)).norm(), 1e-8) << i << " " << j;
      const Vec3 num = (DcmFromEuler(rpy + d) * x - DcmFromEuler(rpy - d) * x) / (2.0 * eps);
      EXPECT_LT((J.col(j) - num).norm(), 1e-7) << i << " " << j;
    }
  }
  // Closed form at zero: the axes themselves; at yaw = 90 deg the pitch axis points west.
  EXPECT_LT((EulerRateMatrix(Vec3::Zero()) - Mat3::Identity()).norm(), 1e-15);
  EXPECT_LT((EulerRateMatrix(Vec3(0.3, 0.0, kPi / 2)).col(1) - Vec3(-1.0, 0.0, 0.0)).norm(),
            1e-15);
}

TEST(So3, EulerRoundTripAwayFromGimbalLock) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> a(-kPi, kPi), p(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 rpy(a(rng), p(rng), a(rng));
    const Vec3 from_dcm = EulerFromDcm(DcmFromEuler(rpy));
    const Vec3 from_quat = EulerFromQuat(QuatFromEuler(rpy));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(WrapPi(from_dcm[k] - rpy[k]), 0.0, 1e-11) << rpy.transpose();
      EXPECT_NEAR(WrapPi(from_quat[k] - rpy[k]), 0.0, 1e-11) << rpy.transpose();
    }
    // Ranges: roll, yaw in (-pi, pi], pitch in [-pi/2, pi/2].
    EXPECT_GT(from_dcm.x(), -kPi);
    EXPECT_LE(from_dcm.x(), kPi);
    EXPECT_GT(from_dcm.z(), -kPi);
    EXPECT_LE(from_dcm.z(), kPi);
  }
}

TEST(So3, EulerRoundTripNearGimbalLockPreservesTheRotation) {
  // Near pitch = +-pi/2 roll and yaw are ill-conditioned separately; the rotation they
  // describe must still come back, and pitch itself stays well conditioned.
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> a(-kPi, kPi), u(0.0, 1.0);
  for (int i = 0; i < kTrials; ++i) {
    const double sign = (i % 2) ? 1.0 : -1.0;
    const double offset = (i % 5 == 0) ? 0.0 : std::pow(10.0, -10.0 + 7.0 * u(rng));
    const Vec3 rpy(a(rng), sign * (kPi / 2 - offset), a(rng));
    const Mat3 R = DcmFromEuler(rpy);
    const Vec3 back = EulerFromDcm(R);
    EXPECT_LT(AngleBetween(DcmFromEuler(back), R), 1e-12) << rpy.transpose();
    EXPECT_NEAR(back.y(), rpy.y(), 1e-12);
    const Quat q = QuatFromEuler(rpy);
    EXPECT_LT(AngleBetween(QuatFromEuler(EulerFromQuat(q)).toRotationMatrix(), R), 1e-12);
    EXPECT_LE(std::abs(back.y()), kPi / 2);
  }
}

TEST(So3, RandomRotationsRoundTripThroughEuler) {
  // Any rotation (not just ones built from in-range angles) survives DCM -> Euler -> DCM.
  for (const Vec3& phi : RandomRotationVectors(15, kTrials)) {
    const Mat3 R = ExpSO3(phi);
    EXPECT_LT(AngleBetween(DcmFromEuler(EulerFromDcm(R)), R), 1e-12);
    EXPECT_LT(AngleBetween(QuatFromEuler(EulerFromQuat(ExpQuat(phi))).toRotationMatrix(), R),
              1e-12);
  }
}

TEST(So3, CanonicalHasNonNegativeScalarAndSameRotation) {
  for (const Vec3& phi : RandomRotationVectors(16, 500)) {
    const Quat q(ExpQuat(phi).coeffs() * -2.5);
    const Quat c = Canonical(q);
    EXPECT_GE(c.w(), 0.0);
    EXPECT_NEAR(c.norm(), 1.0, 1e-15);
    EXPECT_LT((c.toRotationMatrix() - ExpSO3(phi)).norm(), 1e-13);
  }
}

TEST(So3, WrapPiAndWrap2Pi) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-200.0, 200.0);
  for (int i = 0; i < 20000; ++i) {
    const double a = u(rng);
    const double w = WrapPi(a), w2 = Wrap2Pi(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_GE(w2, 0.0);
    EXPECT_LT(w2, 2.0 * kPi);
    // Both differ from the input by a whole number of turns.
    const double turns = (a - w) / (2.0 * kPi), turns2 = (a - w2) / (2.0 * kPi);
    EXPECT_NEAR(turns, std::round(turns), 1e-12);
    EXPECT_NEAR(turns2, std::round(turns2), 1e-12);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w2), std::sin(a), 1e-12);
  }
  // Boundaries.
  EXPECT_EQ(WrapPi(kPi), kPi);
  EXPECT_EQ(WrapPi(-kPi), kPi);
  EXPECT_EQ(WrapPi(0.0), 0.0);
  EXPECT_NEAR(WrapPi(3.0 * kPi), kPi, 1e-15);
  EXPECT_NEAR(WrapPi(-0.5), -0.5, 0.0);
  EXPECT_EQ(Wrap2Pi(0.0), 0.0);
  EXPECT_EQ(Wrap2Pi(2.0 * kPi), 0.0);
  EXPECT_NEAR(Wrap2Pi(-0.5), 2.0 * kPi - 0.5, 1e-15);
  const double tiny = Wrap2Pi(-1e-300);
  EXPECT_GE(tiny, 0.0);
  EXPECT_LT(tiny, 2.0 * kPi);
  EXPECT_NEAR(Wrap2Pi(kDegToRad * 360.0), 0.0, 1e-15);
}

}  // namespace
}  // namespace memsgins::math
