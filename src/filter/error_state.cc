#include "memsgins/filter/error_state.h"

#include <algorithm>
#include <cmath>

#include "memsgins/earth/earth.h"

namespace memsgins::filter {
namespace {

using math::Skew;

bool IsIsotropic(const Vec3& v) { return v.x() == v.y() && v.y() == v.z(); }

// d(omega_ie^n)/d(dr_n) and d(omega_en^n)/d(dr_n), d(omega_en^n)/d(dv_n) at a nominal state
// (file comment of error_state.h).
struct RateDerivatives {
  Mat3 w_ie_pos, w_en_pos, w_en_vel;
  Vec3 w_ie, w_en;
};

RateDerivatives Derivatives(const ins::NavState& nav, const ins::StrapdownOptions& opt) {
  const double lat = nav.llh.x(), h = nav.llh.z();
  const earth::Radii radii = earth::RadiiOfCurvature(lat);
  const double rm = radii.meridian_m + h, rn = radii.prime_vertical_m + h;
  const double sl = std::sin(lat), cl = std::cos(lat), tl = sl / cl;
  const double om = opt.earth_rotation ? earth::EarthRateRadPerS() : 0.0;
  const double vn = nav.v_n.x(), ve = nav.v_n.y();
  RateDerivatives d;
  d.w_ie = opt.earth_rotation ? earth::EarthRateNed(lat) : Vec3::Zero();
  d.w_en = earth::TransportRateNed(lat, h, nav.v_n);
  d.w_ie_pos.setZero();
  d.w_ie_pos.col(0) = Vec3(-om * sl / rm, 0.0, -om * cl / rm);
  d.w_en_pos << 0.0, 0.0, ve / (rn * rn),  //
      0.0, 0.0, -vn / (rm * rm),           //
      -ve / (rn * rm * cl * cl), 0.0, -ve * tl / (rn * rn);
  d.w_en_vel << 0.0, 1.0 / rn, 0.0,  //
      -1.0 / rm, 0.0, 0.0,           //
      0.0, -tl / rn, 0.0;
  if (!opt.transport_rate) {
    d.w_en.setZero();
    d.w_en_pos.setZero();
    d.w_en_vel.setZero();
  }
  return d;
}

}  // namespace

ProcessNoise ProcessNoiseFromImuNoise(const imu::ImuNoise& noise) {
  ProcessNoise q;
  q.gyro_white = noise.arw.cwiseAbs2();
  q.accel_white = noise.vrw.cwiseAbs2();
  const double tau = noise.corr_time_s;
  q.inv_tau_per_s = std::isfinite(tau) ? 1.0 / tau : 0.0;
  // Gauss-Markov driving density 2 sigma^2 / tau from imu/ (0 for tau = inf, where sigma
  // only sets the initial uncertainty), plus the random-walk densities for the biases.
  q.gyro_bias =
      imu::GaussMarkovDrivingDensity(noise.gyro_bias_std, tau) + noise.gyro_bias_rw.cwiseAbs2();
  q.accel_bias =
      imu::GaussMarkovDrivingDensity(noise.accel_bias_std, tau) + noise.accel_bias_rw.cwiseAbs2();
  q.gyro_scale = imu::GaussMarkovDrivingDensity(noise.gyro_scale_std, tau);
  q.accel_scale = imu::GaussMarkovDrivingDensity(noise.accel_scale_std, tau);
  return q;
}


template <int N>
typename CovarianceAccumulator<N>::NavBlocks CovarianceAccumulator<N>::NavigationBlocks(
    const ins::NavState& nav) {
  const RateDerivatives d = Derivatives(nav, strapdown_);
  const double lat = nav.llh.x(), h = nav.llh.z();
  const earth::Radii radii = earth::RadiiOfCurvature(lat);
  const double rm = radii.meridian_m + h, rn = radii.prime_vertical_m + h;
  const double tl = std::tan(lat);
  const double vn = nav.v_n.x(), ve = nav.v_n.y(), vd = nav.v_n.z();
  // Gravity gradient from the one normal-gravity model, central differences in height and
  // latitude (the latter, ~8e-9 s^-2 at 45 deg, is the e^2-order term of g(lat)); reused
  // while the point stays within 1e-4 rad and 50 m (the gradient changes by < 1e-4 there).
  if (std::abs(lat - gradient_llh_.x()) > 1e-4 || std::abs(h - gradient_llh_.z()) > 50.0) {
    constexpr double kDh = 1.0;
    constexpr double kDlat = 1e-6;
    dg_dh_ = (earth::GravityNed(lat, h + kDh) - earth::GravityNed(lat, h - kDh)) / (2.0 * kDh);
    dg_dlat_ =
        (earth::GravityNed(lat + kDlat, h) - earth::GravityNed(lat - kDlat, h)) / (2.0 * kDlat);
    gradient_llh_ = nav.llh;
  }
  const Vec3& dg_dh = dg_dh_;
  const Vec3& dg_dlat = dg_dlat_;
  NavBlocks b;
  b.phi_phi = -Skew(d.w_ie + d.w_en);
  b.phi_vel = -d.w_en_vel;
  b.phi_pos = -(d.w_ie_pos + d.w_en_pos);
  const Mat3 v_skew = Skew(nav.v_n);
  b.vel_vel = v_skew * d.w_en_vel - Skew(2.0 * d.w_ie + d.w_en);
  b.vel_pos = v_skew * (2.0 * d.w_ie_pos + d.w_en_pos);
  b.vel_pos.col(0) += dg_dlat / rm;                      // dlat = dr_N / (M + h)
  b.vel_pos.col(2) -= dg_dh;                             // dh = -dr_D
  b.pos_pos << -vd / rm, 0.0, vn / rm,                   //
      ve * tl / rm, -(vd / rn + vn * tl / rm), ve / rn,  //
      0.0, 0.0, 0.0;
  return b;
}

template <int N>
CovarianceAccumulator<N>::CovarianceAccumulator(const ProcessNoise& noise, Discretization rule,
                                                const ins::StrapdownOptions& strapdown)
    : noise_(noise), rule_(rule), strapdown_(strapdown) {
  isotropic_white_ = IsIsotropic(noise.gyro_white) && IsIsotropic(noise.accel_white);
}

template <int N>
void CovarianceAccumulator<N>::Begin(const ins::NavState& nav_start) {
  start_blocks_ = NavigationBlocks(nav_start);
  elapsed_s_ = 0.0;
  int_R_.setZero();
  int_R_omega_.setZero();
  int_R_f_.setZero();
  int_f_n_.setZero();
  int_q_gyro_.setZero();
  int_q_accel_.setZero();
}

template <int N>
void CovarianceAccumulator<N>::Add(const PropagationPiece& p) {
  const double dt = p.dt_s;
  if (!(dt > 0.0)) return;
  Mat3 R;
  if (rule_ == Discretization::kRectangular) {
    R = p.R_nb_start;
  } else {
    R = 0.5 * (p.R_nb_start + p.R_nb_end);
  }
  elapsed_s_ += dt;
  int_R_ += R * dt;
  // R diag(omega) dt = R diag(dtheta): scale the columns.
  if constexpr (N >= kScaleStates) {
    int_R_omega_ += R * p.dtheta_scale_rad.asDiagonal();
    int_R_f_ += R * p.dv_scale_mps.asDiagonal();
  }
  int_f_n_ += R * p.dv_mps;
  if (isotropic_white_) {
    int_q_gyro_.diagonal().array() += noise_.gyro_white.x() * dt;
    int_q_accel_.diagonal().array() += noise_.accel_white.x() * dt;
  } else {
    int_q_gyro_.noalias() += R * (noise_.gyro_white * dt).asDiagonal() * R.transpose();
    int_q_accel_.noalias() += R * (noise_.accel_white * dt).asDiagonal() * R.transpose();
  }
}

template <int N>
void CovarianceAccumulator<N>::Close(const ins::NavState& nav_end, StateMat<N>* phi,
                                     StateMat<N>* qi_out, StateMat<N>* dphi) {
  const double T = elapsed_s_;
  const NavBlocks end_blocks = NavigationBlocks(nav_end);
  NavBlocks nb = start_blocks_;
  if (rule_ == Discretization::kTrapezoidal) {
    nb.phi_phi = 0.5 * (start_blocks_.phi_phi + end_blocks.phi_phi);
    nb.phi_vel = 0.5 * (start_blocks_.phi_vel + end_blocks.phi_vel);
    nb.phi_pos = 0.5 * (start_blocks_.phi_pos + end_blocks.phi_pos);
    nb.vel_vel = 0.5 * (start_blocks_.vel_vel + end_blocks.vel_vel);
    nb.vel_pos = 0.5 * (start_blocks_.vel_pos + end_blocks.vel_pos);
    nb.pos_pos = 0.5 * (start_blocks_.pos_pos + end_blocks.pos_pos);
  }

  StateMat<N> d = StateMat<N>::Zero();
  d.template block<3, 3>(kAtt, kAtt) = nb.phi_phi * T;
  d.template block<3, 3>(kAtt, kVel) = nb.phi_vel * T;
  d.template block<3, 3>(kAtt, kPos) = nb.phi_pos * T;
  d.template block<3, 3>(kAtt, kGyroBias) = -int_R_;
  d.template block<3, 3>(kVel, kAtt) = -Skew(int_f_n_);
  d.template block<3, 3>(kVel, kVel) = nb.vel_vel * T;
  d.template block<3, 3>(kVel, kPos) = nb.vel_pos * T;
  d.template block<3, 3>(kVel, kAccelBias) = -int_R_;
  d.template block<3, 3>(kPos, kVel) = Mat3::Identity() * T;
  d.template block<3, 3>(kPos, kPos) = nb.pos_pos * T;
  // Mean reversion of the sensor errors, -(w / tau) T per state (ProcessNoise).
  const double decay = -noise_.inv_tau_per_s * T;
  for (int a = 0; a < 3; ++a) {
    d(kGyroBias + a, kGyroBias + a) = decay * noise_.gyro_bias_share(a);
    d(kAccelBias + a, kAccelBias + a) = decay * noise_.accel_bias_share(a);
  }
  if constexpr (N >= kScaleStates) {
    d.template block<3, 3>(kAtt, kGyroScale) = -int_R_omega_;
    d.template block<3, 3>(kVel, kAccelScale) = -int_R_f_;
    for (int a = 0; a < 3; ++a) {
      d(kGyroScale + a, kGyroScale + a) = decay * noise_.gyro_scale_share(a);
      d(kAccelScale + a, kAccelScale + a) = decay * noise_.accel_scale_share(a);
    }
  }
  // Lever-arm and vehicle rows stay zero: constants (the odometer scale may random-walk).

  if (dphi != nullptr) *dphi = d;
  // Phi = I + d + d^2 / 2; the sensor-error rows of d are diagonal, so are those of d^2.
  phi->setIdentity();
  *phi += d;
  phi->template topRows<kNavStates>().noalias() += 0.5 * d.template topRows<kNavStates>() * d;
  for (int i = kNavStates; i < N; ++i) (*phi)(i, i) += 0.5 * d(i, i) * d(i, i);

  StateMat<N>& qi = *qi_out;
  qi.setZero();
  qi.template block<3, 3>(kAtt, kAtt) = int_q_gyro_;
  qi.template block<3, 3>(kVel, kVel) = int_q_accel_;
  qi.template block<3, 3>(kGyroBias, kGyroBias).diagonal() = noise_.gyro_bias * T;
  qi.template block<3, 3>(kAccelBias, kAccelBias).diagonal() = noise_.accel_bias * T;
  if constexpr (N >= kScaleStates) {
    qi.template block<3, 3>(kGyroScale, kGyroScale).diagonal() = noise_.gyro_scale * T;
    qi.template block<3, 3>(kAccelScale, kAccelScale).diagonal() = noise_.accel_scale * T;
  }
  if constexpr (N >= kVehicleStates) qi(kOdoScale, kOdoScale) = noise_.odometer_scale * T;

  // Begin the next interval at nav_end, reusing its navigation blocks.
  start_blocks_ = end_blocks;
  elapsed_s_ = 0.0;
  int_R_.setZero();
  int_R_omega_.setZero();
  int_R_f_.setZero();
  int_f_n_.setZero();
  int_q_gyro_.setZero();
  int_q_accel_.setZero();
}

template class CovarianceAccumulator<kBaseStates>;
template class CovarianceAccumulator<kScaleStates>;
template class CovarianceAccumulator<kLeverStates>;
template class CovarianceAccumulator<kVehicleStates>;

}  // namespace memsgins::filter
