// SO(3) and attitude-representation helpers. Nothing navigation-specific lives here.
//
// Conventions (docs/CONVENTIONS.md): Hamilton quaternions (Eigen), a quaternion q_ab
// rotates vectors from frame b into frame a (v_a = q_ab * v_b). Euler angles are ZYX
// (yaw about z, then pitch about the new y, then roll about the new x), so
// R_nb = Rz(yaw) * Ry(pitch) * Rx(roll).
//
// Exp maps a rotation vector phi (axis * angle, rad) to a rotation; Log is its inverse on
// angles in [0, pi]. The right Jacobian Jr(phi) satisfies
//   Exp(phi + d) ~= Exp(phi) * Exp(Jr(phi) d)
// and the left Jacobian Jl(phi) = Jr(-phi) satisfies Exp(phi + d) ~= Exp(Jl(phi) d) * Exp(phi).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace memsgins::math {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// [v]x: the matrix with Skew(a) * b == a.cross(b).
Mat3 Skew(const Vec3& v);

// Rotation vector -> rotation. Exact for all angles; series below 1e-8 rad.
Mat3 ExpSO3(const Vec3& phi);
Quat ExpQuat(const Vec3& phi);

// Rotation -> rotation vector with angle in [0, pi]. Near pi the axis is recovered from the
// symmetric part, so Log(Exp(phi)) == phi for |phi| < pi (and up to sign at exactly pi).
Vec3 LogSO3(const Mat3& R);
Vec3 LogQuat(const Quat& q);

// Right Jacobian of SO(3) and its inverse (see the file comment).
Mat3 RightJacobianSO3(const Vec3& phi);
Mat3 RightJacobianInverseSO3(const Vec3& phi);
Mat3 LeftJacobianSO3(const Vec3& phi);
Mat3 LeftJacobianInverseSO3(const Vec3& phi);
// ExpSO3(phi) and RightJacobianSO3(phi) together, sharing one sine and cosine (the
// preintegration's per-sample pair); equal to the two calls to rounding.
void ExpAndRightJacobianSO3(const Vec3& phi, Mat3* R, Mat3* Jr);

// ZYX Euler angles [roll, pitch, yaw] (rad) <-> rotation R_nb. EulerFrom* returns
// roll, yaw in (-pi, pi] and pitch in [-pi/2, pi/2].
Mat3 DcmFromEuler(const Vec3& rpy);
Quat QuatFromEuler(const Vec3& rpy);
Vec3 EulerFromDcm(const Mat3& R_nb);
Vec3 EulerFromQuat(const Quat& q_nb);

// Euler-rate matrix of the ZYX angles a = (roll, pitch, yaw): the angular velocity, in the
// outer frame (n of R_nb), that the angle rates produce, so that with R = DcmFromEuler(a)
//   dR = [E(a) da]x R,     E(a) = [Rz(yaw) Ry(pitch) e_x, Rz(yaw) e_y, e_z]
// (column j is the axis about which angle j turns, expressed in the outer frame). To first
// order R(a + da) x = R(a) x - [R(a) x]x E(a) da for any vector x. Singular at pitch = +-pi/2.
Mat3 EulerRateMatrix(const Vec3& rpy);

// Quaternion with non-negative scalar part, unit norm.
Quat Canonical(const Quat& q);

// Wraps an angle to (-pi, pi].
double WrapPi(double angle_rad);
// Wraps an angle to [0, 2 pi).
double Wrap2Pi(double angle_rad);

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace memsgins::math
