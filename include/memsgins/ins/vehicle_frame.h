// The velocity of a land vehicle's constraint point in the vehicle frame: the one kinematic
// definition behind the KF's NHC and odometer updates (filter/vehicle.h, which forms its own
// error-state Jacobians), the smoother's NHC and odometer factors (graph/factors.h, in ECEF
// with the Jacobians below) and the simulator's wheel speed (sim/scenario.h).
//
// The vehicle frame v is forward-right-down along the vehicle's own axes; the IMU body b sits
// in it with R_vb = math::DcmFromEuler(a), a = (roll, pitch, yaw) the mounting angles. The
// constraint point (the middle of the rear axle, the odometer wheel) is at lever arm l_b from
// the IMU centre, body FRD. Its velocity relative to the Earth, in the vehicle frame:
//   u = R_bn v_n + w x l_b,   v_v = R_vb(a) u,
// v_n the IMU centre's velocity (NED), w = omega_eb^b the body's rate relative to the Earth
// (omega_ib^b - R_bn omega_ie^n, or equally omega_nb^b + R_bn omega_en^n). The wheel speed
// is v_v,x; NHC constrains v_v,y and v_v,z to zero. The frame n only resolves the velocity
// relative to the Earth: NED (R_nb, v_n) in the KF and the simulator, ECEF (R_eb, v_e) in the
// smoother give the same u.
#pragma once

#include "memsgins/math/so3.h"

namespace memsgins::ins {

using math::Mat3;
using math::Vec3;

// u [m/s], the constraint point's velocity relative to the Earth in the body frame, from the
// rotation n -> body R_bn: either the expression R_nb.transpose() or a matrix formed from it
// (Eigen sums the product R_bn v_n in a different order for the two: results agree to the
// last bit or so).
template <class RotationBn>
Vec3 ConstraintPointVelocityBody(const RotationBn& R_bn, const Vec3& v_n, const Vec3& omega_eb_b,
                                 const Vec3& lever_arm_b) {
  return R_bn * v_n + omega_eb_b.cross(lever_arm_b);
}

// v_v [m/s].
inline Vec3 ConstraintPointVelocityVehicle(const Mat3& R_nb, const Vec3& v_n,
                                           const Vec3& omega_eb_b, const Vec3& lever_arm_b,
                                           const Vec3& mounting_rpy_rad) {
  return math::DcmFromEuler(mounting_rpy_rad) *
         ConstraintPointVelocityBody(R_nb.transpose(), v_n, omega_eb_b, lever_arm_b);
}

// d v_v / d a = -[v_v]x E(a) (below), from v_v [m/s] and the mounting angles a [rad].
inline Mat3 ConstraintPointVelocityMountingJacobian(const Vec3& v_v, const Vec3& mounting_rpy_rad) {
  return -math::Skew(v_v) * math::EulerRateMatrix(mounting_rpy_rad);
}

// The derivatives of v_v with w held constant (R_bn = R_nb^T, R_vb = DcmFromEuler(a)):
//   d v_v / d phi = R_vb R_bn [v_n]x     (attitude perturbed in n: R_nb <- Exp(phi) R_nb),
//   d v_v / d v_n = R_vb R_bn,
//   d v_v / d a   = -[v_v]x E(a),        E = math::EulerRateMatrix(a)
// (d(R_vb x)/d roll = (Rz Ry e_x) x R_vb x, and likewise for pitch and yaw).
struct ConstraintPointVelocityJacobians {
  Mat3 attitude;  // d v_v / d phi [m/s/rad]
  Mat3 velocity;  // d v_v / d v_n [-]
  Mat3 mounting;  // d v_v / d (roll, pitch, yaw) [m/s/rad]
};

// v_v [m/s] with R_bn formed once as a matrix, and its derivatives into *jacobians when that
// is not null (a cost function calls it with and without). The same v_v as the form above
// to rounding (ConstraintPointVelocityBody).
inline Vec3 ConstraintPointVelocityVehicle(const Mat3& R_nb, const Vec3& v_n,
                                           const Vec3& omega_eb_b, const Vec3& lever_arm_b,
                                           const Vec3& mounting_rpy_rad,
                                           ConstraintPointVelocityJacobians* jacobians) {
  const Mat3 R_vb = math::DcmFromEuler(mounting_rpy_rad);
  const Mat3 R_bn = R_nb.transpose();
  const Vec3 v_v = R_vb * ConstraintPointVelocityBody(R_bn, v_n, omega_eb_b, lever_arm_b);
  if (jacobians != nullptr) {
    jacobians->attitude = R_vb * R_bn * math::Skew(v_n);
    jacobians->velocity = R_vb * R_bn;
    jacobians->mounting = ConstraintPointVelocityMountingJacobian(v_v, mounting_rpy_rad);
  }
  return v_v;
}

}  // namespace memsgins::ins
