#include "memsgins/math/so3.h"

#include <algorithm>
#include <cmath>

namespace memsgins::math {

Mat3 Skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

Mat3 ExpSO3(const Vec3& phi) {
  const double theta2 = phi.squaredNorm();
  const Mat3 K = Skew(phi);
  double a, b;  // R = I + a K + b K^2
  if (theta2 < 1e-16) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    const double s_half = std::sin(0.5 * theta);
    a = std::sin(theta) / theta;
    // 1 - cos(theta) = 2 sin^2(theta/2), without the cancellation at small angles.
    b = 2.0 * s_half * s_half / theta2;
  }
  return Mat3::Identity() + a * K + b * K * K;
}

Quat ExpQuat(const Vec3& phi) {
  const double theta2 = phi.squaredNorm();
  if (theta2 < 1e-16) {
    // sin(t/2)/t ~= 1/2 - t^2/48
    const double k = 0.5 - theta2 / 48.0;
    Quat q(1.0 - theta2 / 8.0, k * phi.x(), k * phi.y(), k * phi.z());
    return q.normalized();
  }
  const double theta = std::sqrt(theta2);
  const double k = std::sin(0.5 * theta) / theta;
  return Quat(std::cos(0.5 * theta), k * phi.x(), k * phi.y(), k * phi.z());
}

Vec3 LogQuat(const Quat& q_in) {
  Quat q = Canonical(q_in);  // w >= 0 -> angle in [0, pi]
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-8) {
    // angle = 2 atan2(s, w) ~= 2 s / w (1 - s^2 / (3 w^2))
    const double w = q.w();
    return (2.0 / w) * (1.0 - s * s / (3.0 * w * w)) * v;
  }
  const double angle = 2.0 * std::atan2(s, q.w());
  return (angle / s) * v;
}

Vec3 LogSO3(const Mat3& R) {
  // Through the quaternion: Eigen's conversion picks the numerically best branch (Shepperd),
  // so this is accurate near 0 and near pi alike.
  return LogQuat(Quat(R));
}

Mat3 RightJacobianSO3(const Vec3& phi) {
  const double theta2 = phi.squaredNorm();
  const Mat3 K = Skew(phi);
  if (theta2 < 1e-10) {
    return Mat3::Identity() - 0.5 * K + K * K / 6.0;
  }
  const double theta = std::sqrt(theta2);
  // a = (1 - cos theta) / theta^2 written as 2 sin^2(theta/2) / theta^2: a multiplies K (first
  // order), so the cancellation in 1 - cos would cost ~1e-11 near theta = 1e-5.
  const double s_half = std::sin(0.5 * theta);
  const double a = 2.0 * s_half * s_half / theta2;
  const double b = (theta - std::sin(theta)) / (theta2 * theta);
  return Mat3::Identity() - a * K + b * K * K;
}

void ExpAndRightJacobianSO3(const Vec3& phi, Mat3* R, Mat3* Jr) {
  const double theta2 = phi.squaredNorm();
  const Mat3 K = Skew(phi);
  const Mat3 K2 = K * K;
  if (theta2 < 1e-10) {
    // The series of both (ExpSO3's below 1e-16, RightJacobianSO3's below 1e-10).
    if (theta2 < 1e-16) {
      *R = Mat3::Identity() + (1.0 - theta2 / 6.0) * K + (0.5 - theta2 / 24.0) * K2;
    } else {
      *R = ExpSO3(phi);
    }
    *Jr = Mat3::Identity() - 0.5 * K + K2 / 6.0;
    return;
  }
  const double theta = std::sqrt(theta2);
  const double s_half = std::sin(0.5 * theta), c_half = std::cos(0.5 * theta);
  const double sin_theta = 2.0 * s_half * c_half;
  const double one_minus_cos = 2.0 * s_half * s_half / theta2;  // (1 - cos theta) / theta^2
  *R = Mat3::Identity() + (sin_theta / theta) * K + one_minus_cos * K2;
  *Jr = Mat3::Identity() - one_minus_cos * K + ((theta - sin_theta) / (theta2 * theta)) * K2;
}

Mat3 RightJacobianInverseSO3(const Vec3& phi) {
  const double theta2 = phi.squaredNorm();
  const Mat3 K = Skew(phi);
  if (theta2 < 1e-10) {
    return Mat3::Identity() + 0.5 * K + K * K / 12.0;
  }
  const double theta = std::sqrt(theta2);
  // (1 + cos theta) / sin theta = cot(theta/2); the half-angle form avoids the 0/0
  // cancellation near theta = pi.
  const double c = 1.0 / theta2 - std::cos(0.5 * theta) / (2.0 * theta * std::sin(0.5 * theta));
  return Mat3::Identity() + 0.5 * K + c * K * K;
}

Mat3 LeftJacobianSO3(const Vec3& phi) { return RightJacobianSO3(-phi); }
Mat3 LeftJacobianInverseSO3(const Vec3& phi) { return RightJacobianInverseSO3(-phi); }

Mat3 DcmFromEuler(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Quat QuatFromEuler(const Vec3& rpy) {
  return Canonical(Quat(Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) *
                        Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                        Eigen::AngleAxisd(rpy.x(), Vec3::UnitX())));
}

Vec3 EulerFromDcm(const Mat3& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = sin r cos p, R(2,2) = cos r cos p.
  // Pitch from atan2(sin p, |cos p|) is well conditioned everywhere (asin is not near +-pi/2).
  const double cp = std::hypot(R(2, 1), R(2, 2));
  const double pitch = std::atan2(-R(2, 0), cp);
  // Roll from the last row; at gimbal lock (cos p ~ 0) only yaw -/+ roll is observable and
  // the roll is put to zero.
  const double roll = cp > 1e-13 ? std::atan2(R(2, 1), R(2, 2)) : 0.0;
  // Yaw from R Rx(roll)^T = Rz(y) Ry(p), whose second column is (-sin y, cos y, 0). Using the
  // roll just found keeps R exactly reproduced even where roll itself is ill conditioned
  // (near lock any roll error is absorbed by yaw).
  const double sr = std::sin(roll), cr = std::cos(roll);
  const double yaw = std::atan2(sr * R(0, 2) - cr * R(0, 1), cr * R(1, 1) - sr * R(1, 2));
  return Vec3(roll, pitch, yaw);
}

Mat3 EulerRateMatrix(const Vec3& rpy) {
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  Mat3 E;
  E.col(0) = Vec3(cy * cp, sy * cp, -sp);  // Rz(yaw) Ry(pitch) e_x
  E.col(1) = Vec3(-sy, cy, 0.0);           // Rz(yaw) e_y
  E.col(2) = Vec3::UnitZ();
  return E;
}

Vec3 EulerFromQuat(const Quat& q) { return EulerFromDcm(q.normalized().toRotationMatrix()); }

Quat Canonical(const Quat& q) {
  Quat n = q.normalized();
  if (n.w() < 0.0) n.coeffs() = -n.coeffs();
  return n;
}

double WrapPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double Wrap2Pi(double a) {
  a = std::fmod(a, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  if (a >= 2.0 * kPi) a = 0.0;
  return a;
}

}  // namespace memsgins::math
