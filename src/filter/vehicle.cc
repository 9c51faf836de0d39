#include "memsgins/filter/vehicle.h"

#include <cmath>

#include "memsgins/ins/vehicle_frame.h"

namespace memsgins::filter {

using math::Skew;

ConstraintVelocity VehicleFrameVelocity(const Mat3& R_nb, const Vec3& v_n, const Vec3& omega_eb_b,
                                        const Vec3& omega_ie_n, const Vec3& lever_arm_b,
                                        const Vec3& mounting_rpy) {
  ConstraintVelocity c;
  const Mat3 R_bn = R_nb.transpose();
  const Mat3 R_vb = math::DcmFromEuler(mounting_rpy);
  c.v_v = ins::ConstraintPointVelocityVehicle(R_nb, v_n, omega_eb_b, lever_arm_b, mounting_rpy);
  const Mat3 l_skew = Skew(lever_arm_b);
  c.J_att = R_vb * (R_bn * Skew(v_n) + l_skew * R_bn * Skew(omega_ie_n));
  c.J_vel = R_vb * R_bn;
  c.J_gyro_bias = R_vb * l_skew;
  c.J_mount = -Skew(c.v_v) * math::EulerRateMatrix(mounting_rpy).rightCols<2>();
  return c;
}

}  // namespace memsgins::filter
