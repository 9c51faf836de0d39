#include "memsgins/graph/preintegration.h"

#include <cmath>
#include <string>

#include "memsgins/error.h"
#include "memsgins/ins/strapdown.h"

namespace memsgins::graph {
namespace {

bool PositiveFinite(const Vec3& v) { return (v.array() > 0.0).all() && v.allFinite(); }

// [a]x M, column by column as cross products.
inline Mat3 SkewTimes(const Vec3& a, const Mat3& M) {
  Mat3 out;
  out.col(0) = a.cross(M.col(0));
  out.col(1) = a.cross(M.col(1));
  out.col(2) = a.cross(M.col(2));
  return out;
}

// M [a]x = -([a]x M^T)^T.
inline Mat3 TimesSkew(const Mat3& M, const Vec3& a) {
  Mat3 out;
  out.row(0) = M.row(0).cross(a);
  out.row(1) = M.row(1).cross(a);
  out.row(2) = M.row(2).cross(a);
  return out;
}

}  // namespace

Preintegration::Preintegration(const imu::ImuNoise& noise, const Vec3& gyro_bias,
                               const Vec3& accel_bias, const imu::ImuSample& prev, double prev_dt_s,
                               const PreintegrationOptions& options)
    : options_(options),
      bias_(imu::MakeImuCorrection(gyro_bias, accel_bias)),
      t_start_s_(prev.t_s) {
  if (!PositiveFinite(noise.arw) || !PositiveFinite(noise.vrw)) {
    throw Error("preintegration: ARW and VRW must be positive and finite on every axis");
  }
  if (!(prev_dt_s >= 0.0) || !std::isfinite(prev_dt_s) || !std::isfinite(prev.t_s)) {
    throw Error("preintegration: invalid start record (time " + std::to_string(prev.t_s) + ")");
  }
  arw_var_ = noise.arw.cwiseAbs2();
  vrw_var_ = noise.vrw.cwiseAbs2();
  isotropic_gyro_ = arw_var_.x() == arw_var_.y() && arw_var_.x() == arw_var_.z();
  isotropic_accel_ = vrw_var_.x() == vrw_var_.y() && vrw_var_.x() == vrw_var_.z();
  samples_.push_back(prev);
  dts_.push_back(prev_dt_s);
  Reset();
}

void Preintegration::Reset() {
  dt_s_ = 0.0;
  dR_.setIdentity();
  dV_.setZero();
  dP_.setZero();
  M1_.setZero();
  M2_.setZero();
  M3_.setZero();
  J_R_bg_.setZero();
  J_V_bg_.setZero();
  J_V_ba_.setZero();
  J_P_bg_.setZero();
  J_P_ba_.setZero();
  P00_.setZero();
  P01_.setZero();
  P02_.setZero();
  P11_.setZero();
  P12_.setZero();
  P22_.setZero();
}

Mat9 Preintegration::Covariance() const {
  Mat9 c;
  c.block<3, 3>(0, 0) = P00_;
  c.block<3, 3>(0, 3) = P01_;
  c.block<3, 3>(0, 6) = P02_;
  c.block<3, 3>(3, 0) = P01_.transpose();
  c.block<3, 3>(3, 3) = P11_;
  c.block<3, 3>(3, 6) = P12_;
  c.block<3, 3>(6, 0) = P02_.transpose();
  c.block<3, 3>(6, 3) = P12_.transpose();
  c.block<3, 3>(6, 6) = P22_;
  return c;
}

void Preintegration::Integrate(const imu::ImuSample& sample) {
  const double dt = sample.t_s - samples_.back().t_s;
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw Error("preintegration: IMU time does not advance at t = " + std::to_string(sample.t_s));
  }
  Step(samples_.back(), dts_.back(), sample, dt);
  ++num_samples_;
  if (options_.keep_records) {
    samples_.push_back(sample);
    dts_.push_back(dt);
  } else {
    samples_.back() = sample;
    dts_.back() = dt;
  }
}

void Preintegration::Repropagate(const Vec3& gyro_bias, const Vec3& accel_bias) {
  if (!options_.keep_records && num_samples_ > 0) {
    throw Error("preintegration: Repropagate needs the records (keep_records)");
  }
  bias_ = imu::MakeImuCorrection(gyro_bias, accel_bias);
  Reset();
  for (size_t k = 1; k < samples_.size(); ++k) {
    Step(samples_[k - 1], dts_[k - 1], samples_[k], dts_[k]);
  }
}

void Preintegration::Step(const imu::ImuSample& prev_raw, double prev_dt,
                          const imu::ImuSample& cur_raw, double dt) {
  // Bias-corrected records at the linearisation point, then the shared increment core.
  const imu::ImuSample prev = imu::CorrectImu(prev_raw, prev_dt, bias_);
  const imu::ImuSample cur = imu::CorrectImu(cur_raw, dt, bias_);
  const ins::BodyIncrement inc =
      ins::CompensateConingSculling(prev, prev_dt, cur, options_.coning_sculling);
  const Vec3& dtheta = inc.dtheta_rad;
  const Vec3& dv = inc.dv_mps;

  const double tau = dt_s_;
  const double h = 0.5 * dt;
  const Mat3 R_k = dR_;
  const Vec3 a = R_k * dv;
  Mat3 exp_dtheta, jr_dtheta;
  math::ExpAndRightJacobianSO3(dtheta, &exp_dtheta, &jr_dtheta);
  const Mat3 R_next = R_k * exp_dtheta;
  const Mat3 B = R_next * jr_dtheta;

  // Bias Jacobians (header comment). dv' depends on the biases through dv - ba dt and
  // the sculling half-turn dtheta x dv / 2.
  const Mat3 R_skew_dv = TimesSkew(R_k, cur.dv_mps);
  const Mat3 dV_bg = -SkewTimes(a, J_R_bg_) + h * R_skew_dv;
  const Mat3 dV_ba = -dt * R_k - h * TimesSkew(R_k, cur.dtheta_rad);
  J_P_bg_ += dt * J_V_bg_ + h * dV_bg;
  J_P_ba_ += dt * J_V_ba_ + h * dV_ba;
  J_V_bg_ += dV_bg;
  J_V_ba_ += dV_ba;
  J_R_bg_ -= dt * B;

  // Covariance: P' = A P A^T + Q with A = [[I,0,0],[-S,I,0],[-h S, dt I, I]], on the six
  // distinct 3 x 3 blocks, with X = S P00, Y = S P01, U = S P02, Z = S X^T (= S P00 S^T):
  //   P01' = P01 - X^T,   P02' = P02 + dt P01 - h X^T,   P11' = P11 - Y - Y^T + Z,
  //   P12' = P12 + dt P11 - h Y^T - U - dt Y + h Z,
  //   P22' = P22 + dt (P12 + P12^T) + dt^2 P11 - h (U + U^T) - h dt (Y + Y^T) + h^2 Z.
  {
    const Mat3 X = SkewTimes(a, P00_);
    const Mat3 Y = SkewTimes(a, P01_);
    const Mat3 U = SkewTimes(a, P02_);
    const Mat3 Xt = X.transpose();
    const Mat3 Z = SkewTimes(a, Xt);
    const Mat3 Y_sym = Y + Y.transpose();
    const Mat3 P12_old = P12_;
    P22_ += dt * (P12_old + P12_old.transpose()) + (dt * dt) * P11_ - h * (U + U.transpose()) -
            (h * dt) * Y_sym + (h * h) * Z;
    P12_ += dt * P11_ - h * Y.transpose() - U - dt * Y + h * Z;
    P11_ += Z - Y_sym;
    P02_ += dt * P01_ - h * Xt;
    P01_ -= Xt;
  }
  // Noise: B diag(arw^2) B^T dt, and R_k diag(vrw^2) R_k^T dt in (dV, dP) with the weights
  // [[1, dt/2], [dt/2, dt^2/3]]. For equal densities on the three axes these are arw^2 dt I
  // (B B^T = Jr Jr^T = I + O(|dtheta|^2)) and vrw^2 dt I (exact).
  if (isotropic_gyro_) {
    P00_.diagonal().array() += arw_var_.x() * dt;
  } else {
    P00_ += B * arw_var_.asDiagonal() * B.transpose() * dt;
  }
  if (isotropic_accel_) {
    const double q = vrw_var_.x() * dt;
    P11_.diagonal().array() += q;
    P12_.diagonal().array() += h * q;
    P22_.diagonal().array() += (dt * dt / 3.0) * q;
  } else {
    const Mat3 q_acc = R_k * vrw_var_.asDiagonal() * R_k.transpose() * dt;
    P11_ += q_acc;
    P12_ += h * q_acc;
    P22_ += (dt * dt / 3.0) * q_acc;
  }

  // Increments and moments.
  dP_ += dt * dV_ + h * a;
  dV_ += a;
  M1_ += (tau + h) * a;
  M2_ += (tau * tau + tau * dt + dt * dt / 3.0) * a;
  M3_ += (tau * tau * tau + 1.5 * tau * tau * dt + tau * dt * dt + 0.25 * dt * dt * dt) * a;
  dR_ = R_next;
  dt_s_ += dt;
}

Mat3 Preintegration::CorrectedDeltaR(const Vec3& gyro_bias) const {
  return math::ExpSO3(J_R_bg_ * (gyro_bias - bias_.gyro_bias_rad_per_s)) * dR_;
}

Vec3 Preintegration::CorrectedDeltaV(const Vec3& gyro_bias, const Vec3& accel_bias) const {
  return dV_ + J_V_bg_ * (gyro_bias - bias_.gyro_bias_rad_per_s) +
         J_V_ba_ * (accel_bias - bias_.accel_bias_mps2);
}

Vec3 Preintegration::CorrectedDeltaP(const Vec3& gyro_bias, const Vec3& accel_bias) const {
  return dP_ + J_P_bg_ * (gyro_bias - bias_.gyro_bias_rad_per_s) +
         J_P_ba_ * (accel_bias - bias_.accel_bias_mps2);
}

}  // namespace memsgins::graph
