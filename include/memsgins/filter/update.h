// The Kalman measurement update (Joseph form) and the GNSS position measurement model.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "memsgins/filter/error_state.h"

namespace memsgins::filter {

// What one linear update produced.
template <int N, int M>
struct UpdateResult {
  StateVec<N> dx = StateVec<N>::Zero();  // K y, the error-state estimate
  Eigen::Matrix<double, M, M> S;         // innovation covariance H P H^T + R
  double nis = 0.0;                      // y^T S^-1 y
  bool ok = false;                       // false if S was not positive definite
};

// Innovation y = z - h(x_est) with measurement matrix H (M x N) and noise covariance R:
//   S = H P H^T + R,   nis = y^T S^-1 y   (no change to P).
template <int N, int M>
UpdateResult<N, M> Innovation(const StateMat<N>& P, const Eigen::Matrix<double, M, N>& H,
                              const Eigen::Matrix<double, M, 1>& y,
                              const Eigen::Matrix<double, M, M>& R) {
  UpdateResult<N, M> out;
  out.S.noalias() = H * P * H.transpose();
  out.S += R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(out.S);
  if (llt.info() != Eigen::Success) return out;
  out.nis = y.dot(llt.solve(y));
  out.ok = std::isfinite(out.nis);
  return out;
}

// The update itself, on the result of Innovation():
//   K = P H^T S^-1,  dx = K y,
//   P <- (I - K H) P (I - K H)^T + K R K^T   (Joseph form, PSD for any gain),
// then P <- (P + P^T) / 2.
template <int N, int M>
void JosephUpdate(const Eigen::Matrix<double, M, N>& H, const Eigen::Matrix<double, M, 1>& y,
                  const Eigen::Matrix<double, M, M>& R, StateMat<N>* P, UpdateResult<N, M>* inno) {
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(inno->S);
  const Eigen::Matrix<double, N, M> PHt = (*P) * H.transpose();
  // K^T = S^-1 (P H^T)^T since S is symmetric.
  const Eigen::Matrix<double, N, M> K = llt.solve(PHt.transpose()).transpose();
  inno->dx.noalias() = K * y;
  StateMat<N> IKH = StateMat<N>::Identity();
  IKH.noalias() -= K * H;
  StateMat<N> tmp;
  tmp.noalias() = IKH * (*P);
  P->noalias() = tmp * IKH.transpose();
  P->noalias() += K * R * K.transpose();
  *P = 0.5 * (*P + P->transpose()).eval();
}

// GNSS antenna position model: r_antenna = r_imu + R_nb lever_b. With the error state of
// error_state.h the innovation y = z_ned - (r_imu_est + R_est l_est) (NED metres at the IMU)
// is, to first order,
//   y = dr_n - [R_est l_est]x phi + R_est dl_b + noise,
// so H = [ -[R l]x | 0 | I | 0 ... | R (lever-arm columns, 24 states) ].
template <int N>
Eigen::Matrix<double, 3, N> GnssPositionJacobian(const Mat3& R_nb, const Vec3& lever_b) {
  Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero();
  H.template block<3, 3>(0, kAtt) = -math::Skew(R_nb * lever_b);
  H.template block<3, 3>(0, kPos).setIdentity();
  if constexpr (N >= kLeverStates) H.template block<3, 3>(0, kLever) = R_nb;
  return H;
}

// GNSS antenna velocity model: v_antenna = v_imu + R_nb (w x l_b), w = omega_eb^b the body's
// rate relative to the Earth (the gyro rate less its bias and the Earth rate). The innovation
// y = z_v - (v_est + R_est (w_est x l_est)) is, to first order,
//   y = dv_n - [R (w x l)]x phi + R [l]x dbg + R [w]x dl_b + noise
// (w_true = w_est - dbg; the scale-factor terms are second order and left out), so
// H = [ -[R (w x l)]x | I | 0 | R [l]x (gyro bias) | 0 ... | R [w]x (lever arm, 24 states) ].
template <int N>
Eigen::Matrix<double, 3, N> GnssVelocityJacobian(const Mat3& R_nb, const Vec3& omega_eb_b,
                                                 const Vec3& lever_b) {
  Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero();
  H.template block<3, 3>(0, kAtt) = -math::Skew(R_nb * omega_eb_b.cross(lever_b));
  H.template block<3, 3>(0, kVel).setIdentity();
  H.template block<3, 3>(0, kGyroBias) = R_nb * math::Skew(lever_b);
  if constexpr (N >= kLeverStates) H.template block<3, 3>(0, kLever) = R_nb * math::Skew(omega_eb_b);
  return H;
}

}  // namespace memsgins::filter
