// The velocity of a land vehicle's constraint point in the vehicle frame: the one kinematic
// definition behind the KF's NHC and odometer updates (filter/vehicle.h, which adds the
// Jacobians) and the simulator's wheel speed (sim/scenario.h).
//
// The vehicle frame v is forward-right-down along the vehicle's own axes; the IMU body b sits
// in it with R_vb = math::DcmFromEuler(a), a = (roll, pitch, yaw) the mounting angles. The
// constraint point (the middle of the rear axle, the odometer wheel) is at lever arm l_b from
// the IMU centre, body FRD. Its velocity relative to the Earth, in the vehicle frame:
//   u = R_bn v_n + w x l_b,   v_v = R_vb(a) u,
// v_n the IMU centre's velocity (NED), w = omega_eb^b the body's rate relative to the Earth
// (omega_ib^b - R_bn omega_ie^n, or equally omega_nb^b + R_bn omega_en^n). The wheel speed
// is v_v,x; NHC constrains v_v,y and v_v,z to zero.
#pragma once

#include "memsgins/math/so3.h"

namespace memsgins::ins {

using math::Mat3;
using math::Vec3;

inline Vec3 ConstraintPointVelocityVehicle(const Mat3& R_nb, const Vec3& v_n,
                                           const Vec3& omega_eb_b, const Vec3& lever_arm_b,
                                           const Vec3& mounting_rpy_rad) {
  const Vec3 u = R_nb.transpose() * v_n + omega_eb_b.cross(lever_arm_b);
  return math::DcmFromEuler(mounting_rpy_rad) * u;
}

}  // namespace memsgins::ins
