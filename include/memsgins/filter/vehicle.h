// Land-vehicle updates of the forward KF: zero velocity (ZUPT) and zero angular rate (ZARU)
// inside still intervals, the non-holonomic constraint (NHC) and the odometer while moving.
// The same frames and mounting convention as the smoother's factors (graph/factors.h), so
// one configuration serves both estimators.
//
// Frames. The vehicle frame v is forward-right-down along the vehicle's own axes; the IMU
// body b sits in it with R_vb = math::DcmFromEuler(a), a = (roll, pitch, yaw) the mounting
// angles (v_v = R_vb v_b: a mounting yaw of +2 deg turns the IMU's x axis 2 deg to the right
// of the vehicle's forward axis). The constraint point (where the wheels hold the vehicle,
// e.g. the middle of the rear axle) is at lever arm l_b from the IMU centre, body FRD.
//
// Its velocity relative to the Earth, in the vehicle frame (ins/vehicle_frame.h):
//   u = R_bn v_n + w x l_b,   v_v = R_vb(a) u,   w = omega_eb^b = omega_c - R_bn omega_ie^n,
// omega_c the compensated gyro rate (the mean over the last IMU record). With the error state
// of error_state.h (R_nb = Exp(phi) R_nb_est, v = v_est + dv, bg = bg_est + dbg,
// a = a_est + (0, dpitch, dyaw)), to first order
//   R_bn v      = R_bn_est v_est + R_bn dv + R_bn [v]x phi,
//   w           = w_est - dbg - R_bn [omega_ie]x phi,
//   w x l       = w_est x l + [l]x dbg + [l]x R_bn [omega_ie]x phi,
//   R_vb(a) u   = R_vb u + (E(a) da) x (R_vb u) = R_vb u - [v_v]x E(a) da,
// E(a) = math::EulerRateMatrix(a) = [Rz(yaw) Ry(pitch) e_x, Rz(yaw) e_y, e_z], the
// Euler-rate matrix of the ZYX angles (d R_vb = [(E da)]x R_vb). Hence
//   d v_v / d phi   = R_vb (R_bn [v_n]x + [l]x R_bn [omega_ie]x),
//   d v_v / d dv    = R_vb R_bn,
//   d v_v / d dbg   = R_vb [l]x,
//   d v_v / d da    = -[v_v]x E(a)        (columns pitch, yaw enter; roll is not a state:
//                                          NHC constrains both axes it turns, so it is not
//                                          observable, and it stays at its configured value).
//
// Measurements, all written as z = 0 = h(x_true) + n, innovation y = -h(x_est) = H dx + n:
//   ZUPT:      h = v_n                                   H = [0 | I | 0 ...]
//   ZARU:      h = omega_c,mean - dbg - R_bn omega_ie    (the body does not turn relative to
//              the Earth; omega_c,mean the mean compensated rate since the previous ZARU
//              update, variance zaru_std^2 + arw^2 / T over that span T)
//                                                        H = [-R_bn [omega_ie]x | 0 | 0 | -I]
//   NHC:       h = (v_v,y, v_v,z)                        H = rows y, z of d v_v / dx
//   odometer:  h = v_v,x - (1 + s) m, m the wheel speed (imu::ImuSample::odometer_mps of the
//              record ending at the update), s = s_est + ds_odo
//                                                        H = row x of d v_v / dx, -m at ds_odo
// The mounting and odometer-scale columns exist only in the 27-state layout; with fewer
// states the mounting is held at its configured value and the scale at odometer_scale.
//
// Timing. The updates are made at IMU epochs (after any GNSS update there), each kind at most
// once per its interval, and close the covariance step there like a GNSS epoch. ZUPT and ZARU
// are made inside the still intervals (each shrunk by still_margin_s at both ends: a gentle
// start is seen by the IMU only once the vehicle moves); NHC and odometer outside them when
// ZUPT is on, everywhere otherwise. Every update is gated with the filter's
// gating_probability on its dimension (a skid, a wheel slip); a rejected one is skipped.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "memsgins/filter/error_state.h"
#include "memsgins/ins/models.h"
#include "memsgins/ins/still_detector.h"

namespace memsgins::filter {

// The land-vehicle model (ins/models.h, shared with the smoother and the configuration) and
// the still intervals it applies in. With estimate_mounting the pitch and yaw are states only
// when something measures them (VehicleModel::MountingObserved).
struct VehicleOptions : ins::VehicleModel {
  // Still intervals, sorted by time (e.g. ins::DetectStill(...).intervals; only their times
  // are used).
  std::vector<ins::StillInterval> still_intervals;

  // The mounting or the odometer scale is estimated: the 27-state layout.
  bool NeedsStates() const { return MountingObserved() || odometer.EstimateScale(); }
};

// v_v of the constraint point and its Jacobians (file comment). J_mount has the columns of
// (pitch, yaw).
struct ConstraintVelocity {
  Vec3 v_v = Vec3::Zero();
  Mat3 J_att = Mat3::Zero();
  Mat3 J_vel = Mat3::Zero();
  Mat3 J_gyro_bias = Mat3::Zero();
  Eigen::Matrix<double, 3, 2> J_mount = Eigen::Matrix<double, 3, 2>::Zero();
};
ConstraintVelocity VehicleFrameVelocity(const Mat3& R_nb, const Vec3& v_n, const Vec3& omega_eb_b,
                                        const Vec3& omega_ie_n, const Vec3& lever_arm_b,
                                        const Vec3& mounting_rpy);

// Measurement matrices (file comment) in the layout of N states.
template <int N>
Eigen::Matrix<double, 3, N> ZeroVelocityJacobian() {
  Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero();
  H.template block<3, 3>(0, kVel).setIdentity();
  return H;
}

template <int N>
Eigen::Matrix<double, 3, N> ZeroAngularRateJacobian(const Mat3& R_nb, const Vec3& omega_ie_n) {
  Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero();
  H.template block<3, 3>(0, kAtt) = -R_nb.transpose() * math::Skew(omega_ie_n);
  H.template block<3, 3>(0, kGyroBias) = -Mat3::Identity();
  return H;
}

// Rows `first`, ... of d v_v / dx.
template <int N, int M>
Eigen::Matrix<double, M, N> ConstraintRows(const ConstraintVelocity& c, int first) {
  Eigen::Matrix<double, M, N> H = Eigen::Matrix<double, M, N>::Zero();
  H.template block<M, 3>(0, kAtt) = c.J_att.middleRows(first, M);
  H.template block<M, 3>(0, kVel) = c.J_vel.middleRows(first, M);
  H.template block<M, 3>(0, kGyroBias) = c.J_gyro_bias.middleRows(first, M);
  if constexpr (N >= kVehicleStates) {
    H.template block<M, 2>(0, kMountPitch) = c.J_mount.middleRows(first, M);
  }
  return H;
}

template <int N>
Eigen::Matrix<double, 2, N> NonHolonomicJacobian(const ConstraintVelocity& c) {
  return ConstraintRows<N, 2>(c, 1);
}

template <int N>
Eigen::Matrix<double, 1, N> OdometerJacobian(const ConstraintVelocity& c, double wheel_speed_mps) {
  Eigen::Matrix<double, 1, N> H = ConstraintRows<N, 1>(c, 0);
  if constexpr (N >= kVehicleStates) H(0, kOdoScale) = -wheel_speed_mps;
  return H;
}

}  // namespace memsgins::filter
