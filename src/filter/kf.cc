#include "memsgins/filter/kf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/filter/update.h"
#include "memsgins/math/statistics.h"

namespace memsgins::filter {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool Finite(const Vec3& v) { return v.allFinite(); }

// Two times closer than this are one epoch: max(1 us, 1e-3 of the IMU interval).
double CoincidenceTolerance(double dt_s) { return std::max(1e-6, 1e-3 * dt_s); }

bool InOutage(const std::vector<OutageWindow>& windows, double t) {
  for (const OutageWindow& w : windows) {
    if (w.Contains(t)) return true;
  }
  return false;
}

void CheckVehicleOptions(const VehicleOptions& v) {
  const std::string what = "KF vehicle options";
  ins::ValidateVehicleModel(v, what);
  for (size_t i = 0; i < v.still_intervals.size(); ++i) {
    const ins::StillInterval& w = v.still_intervals[i];
    if (!std::isfinite(w.t_start_s) || !std::isfinite(w.t_end_s) || w.t_end_s < w.t_start_s ||
        (i > 0 && w.t_start_s < v.still_intervals[i - 1].t_start_s)) {
      throw Error(what + ": still intervals must be finite, start <= end, sorted by time");
    }
  }
}

void CheckOptions(const KfOptions& o, const imu::ImuNoise& noise) {
  if (!std::isfinite(o.covariance_interval_s)) {
    throw Error("KF options: covariance_interval_s must be finite");
  }
  ins::ValidateGnssModel(o.gnss, "KF options");
  for (const OutageWindow& w : o.gnss_outages) {
    if (!std::isfinite(w.start_s) || !std::isfinite(w.end_s) || w.end_s < w.start_s) {
      throw Error("KF options: GNSS outage window must have finite start <= end");
    }
  }
  CheckVehicleOptions(o.vehicle);
  if (!(noise.corr_time_s > 0.0)) {
    throw Error("IMU noise: corr_time_s must be positive (infinity for a random walk)");
  }
  const Vec3* fields[] = {&noise.arw,
                          &noise.vrw,
                          &noise.gyro_bias_std,
                          &noise.accel_bias_std,
                          &noise.gyro_scale_std,
                          &noise.accel_scale_std,
                          &noise.gyro_bias_rw,
                          &noise.accel_bias_rw};
  for (const Vec3* f : fields) {
    if (!Finite(*f) || (f->array() < 0.0).any()) {
      throw Error("IMU noise: every density and std must be finite and non-negative");
    }
  }
}

void CheckInit(const KfInit& init) {
  const ins::NavState& s = init.nav;
  if (!std::isfinite(s.t_s) || !Finite(s.llh) || !Finite(s.v_n) || !s.q_nb.coeffs().allFinite() ||
      std::abs(s.q_nb.norm() - 1.0) > 1e-6) {
    throw Error("KF init: the initial navigation state must be finite with a unit quaternion");
  }
  if (std::abs(s.llh.x()) > 0.5 * math::kPi) throw Error("KF init: latitude out of range");
  const Vec3* stds[] = {
      &init.pos_std_ned_m,           &init.vel_std_ned_mps,        &init.att_std_rad,
      &init.sensors_std.gyro_bias,   &init.sensors_std.accel_bias, &init.sensors_std.gyro_scale,
      &init.sensors_std.accel_scale, &init.sensors_std.lever_arm_b};
  for (const Vec3* v : stds) {
    if (!Finite(*v) || (v->array() < 0.0).any()) {
      throw Error("KF init: every std must be finite and non-negative");
    }
  }
  const Vec3* vals[] = {&init.sensors.gyro_bias, &init.sensors.accel_bias, &init.sensors.gyro_scale,
                        &init.sensors.accel_scale, &init.sensors.lever_arm_b};
  for (const Vec3* v : vals) {
    if (!Finite(*v)) throw Error("KF init: initial sensor errors must be finite");
  }
  if ((init.sensors.gyro_scale.array() <= -1.0).any() ||
      (init.sensors.accel_scale.array() <= -1.0).any()) {
    throw Error("KF init: a scale factor <= -1 flips the sensor");
  }
}

template <int N>
class ForwardFilter {
 public:
  ForwardFilter(imu::ImuSource& imu, const ins::GnssSeries& gnss, const KfInit& init,
                const imu::ImuNoise& noise, const KfOptions& options)
      : imu_(imu),
        gnss_(gnss),
        opt_(options),
        noise_(ProcessNoiseFromImuNoise(noise)),
        acc_(noise_, options.discretization, options.strapdown) {
    Initialise(init, noise);
    if (options.trace != nullptr) {
      const VehicleOptions& v = options.vehicle;
      if (v.Any()) {
        throw Error("KF: the innovation trace holds GNSS updates only; switch the land-vehicle "
                    "updates off");
      }
      if (options.gnss.use_velocity &&
          std::any_of(gnss.begin(), gnss.end(),
                      [](const ins::GnssSample& s) { return s.has_velocity; })) {
        throw Error("KF: the innovation trace holds GNSS positions only; set "
                    "gnss.use_velocity false");
      }
      *options.trace = InnovationTrace();
      for (StateMat<N>& q : trace_q_) q.setZero();
      options.trace->state_size = N;
      options.trace->p0 = P_;
    }
  }

  KfResult Run();

 private:
  void Initialise(const KfInit& init, const imu::ImuNoise& noise);
  void UpdateScaleInverses() {
    inv_one_plus_sg_ = imu::ImuInverseGain(sens_.gyro_scale);
    inv_one_plus_sa_ = imu::ImuInverseGain(sens_.accel_scale);
  }
  // The record less the current sensor-error estimate (imu/error_model.h, the estimators'
  // IMU correction).
  imu::ImuSample Compensated(const imu::ImuSample& raw, double dt) const {
    imu::ImuSample c = raw;
    c.dtheta_rad = imu::CorrectImuIncrement(raw.dtheta_rad, inv_one_plus_sg_, sens_.gyro_bias, dt);
    c.dv_mps = imu::CorrectImuIncrement(raw.dv_mps, inv_one_plus_sa_, sens_.accel_bias, dt);
    return c;
  }
  // Mechanizes the raw piece `cur` (interval from nav_.t_s to cur.t_s) after prev_comp_.
  void Propagate(const imu::ImuSample& cur_raw);
  // Closes the covariance interval at the current nominal time (no-op when no time passed).
  void CloseStep();
  void ProcessGnss(size_t index);
  void ProcessGnssPosition(size_t index);
  // The velocity of fix g (GnssVelocityJacobian), gated on its NIS; after the position.
  void ProcessGnssVelocity(const ins::GnssSample& g);
  // Joseph update with the innovation already formed, zeroing of the frozen states, feedback
  // into the nominal state and the bookkeeping of an update at the current step.
  template <int M>
  void ApplyUpdate(const Eigen::Matrix<double, M, N>& H, const Eigen::Matrix<double, M, 1>& y,
                   const Eigen::Matrix<double, M, M>& R, UpdateResult<N, M>* inno);
  // Innovation, gate and update of one land-vehicle measurement.
  template <int M>
  void VehicleUpdate(const Eigen::Matrix<double, M, N>& H, const Eigen::Matrix<double, M, 1>& y,
                     const Eigen::Matrix<double, M, M>& R, ConstraintStats* stats, double* nis_sum);
  // The land-vehicle updates due at the current IMU epoch (vehicle.h); wheel speed of the
  // record ending here.
  void ProcessVehicle(double wheel_speed_mps);
  bool InStill(double t);
  void RecordEpoch();
  void SetStepUpdate(const StateVec<N>& dx);
  void PushSensorRecord();
  void StoreTri(const StateMat<N>& P, std::vector<double>* out, size_t offset) const;
  void FillPendingStd(double t_prev, double t_now, const StateVec<N>& var_prev,
                      const StateVec<N>& var_now);
  NavStd StdFromVariance(const StateVec<N>& var) const;

  imu::ImuSource& imu_;
  const ins::GnssSeries& gnss_;
  const KfOptions& opt_;
  ProcessNoise noise_;
  CovarianceAccumulator<N> acc_;

  KfResult result_;
  ins::NavState nav_;
  SensorErrors sens_;
  Vec3 inv_one_plus_sg_ = Vec3::Ones(), inv_one_plus_sa_ = Vec3::Ones();
  imu::ImuSample prev_comp_;  // the last compensated piece (for coning and sculling)
  double prev_dt_ = 0.0;      // its length (0: no two-sample terms)
  Mat3 R_nb_;                 // attitude of nav_
  StateMat<N> P_;
  std::array<bool, N> frozen_{};

  double t_step_ = 0.0;            // time of the last covariance step
  StateVec<N> var_step_;           // diag P+ at that step
  size_t pending_begin_ = 0;       // first epoch without a std yet
  bool step_closed_here_ = false;  // the last step is at nav_.t_s
  int consecutive_rejections_ = 0;
  double gate_nis_ = kInf;
  double nis_sum_ = 0.0;

  // Land vehicle.
  std::vector<ins::StillInterval> still_;  // shrunk by the margin
  size_t still_index_ = 0;                 // first interval not ended before the current time
  double gate_vehicle_[4] = {kInf, kInf, kInf, kInf};  // by dimension
  double last_still_update_ = -kInf, last_nhc_ = -kInf, last_odo_ = -kInf;
  // Scale-compensated gyro increments (dtheta ./ (1 + sg), no bias: the current bias
  // estimate is removed when a rate is formed) of the current IMU record, all its pieces
  // when a GNSS epoch split it, and since the last ZARU update.
  Vec3 epoch_dtheta_ = Vec3::Zero();
  double epoch_dt_ = 0.0;
  // epoch_dtheta_ and epoch_dt_ of the last record (its rate is formed only where needed).
  Vec3 last_epoch_dtheta_ = Vec3::Zero();
  double last_epoch_dt_ = 0.0;
  double vel_nis_sum_ = 0.0;
  Vec3 zaru_dtheta_ = Vec3::Zero();
  double zaru_span_s_ = 0.0;
  double nis_vehicle_[4] = {0.0, 0.0, 0.0, 0.0};  // ZUPT, ZARU, NHC, odometer

  // The innovation trace (KfOptions::trace): transition and process noise per source since
  // the last GNSS epoch.
  void TraceStep(const StateMat<N>& phi, const StateMat<N>& qi);
  void TraceEpochAt(const ins::GnssSample& g, const Eigen::Matrix<double, 3, N>& H, const Vec3& y,
                    const Vec3& sd);
  StateMat<N> trace_phi_ = StateMat<N>::Identity();
  std::array<StateMat<N>, kNumNoiseSources> trace_q_{};
};

template <int N>
void ForwardFilter<N>::TraceStep(const StateMat<N>& phi, const StateMat<N>& qi) {
  trace_phi_ = (phi * trace_phi_).eval();
  // The blocks of Qi per source (CovarianceAccumulator::Close), each propagated alone.
  for (int g = 0; g < kNumNoiseSources; ++g) {
    int first = 0, count = 3;
    bool dense = false;
    switch (g) {
      case kSourceGyroWhite: first = kAtt; dense = true; break;
      case kSourceAccelWhite: first = kVel; dense = true; break;
      case kSourceGyroBias: first = kGyroBias; break;
      case kSourceAccelBias: first = kAccelBias; break;
      case kSourceGyroScale: first = kGyroScale; count = N >= kScaleStates ? 3 : 0; break;
      case kSourceAccelScale: first = kAccelScale; count = N >= kScaleStates ? 3 : 0; break;
    }
    StateMat<N> q = StateMat<N>::Zero();
    for (int r = first; r < first + count; ++r) {
      for (int c = first; c < first + count; ++c) {
        if (dense || r == c) q(r, c) = qi(r, c);
      }
    }
    PropagateCovariance<N>(phi, q, &trace_q_[static_cast<size_t>(g)]);
  }
}

template <int N>
void ForwardFilter<N>::TraceEpochAt(const ins::GnssSample& g, const Eigen::Matrix<double, 3, N>& H,
                                    const Vec3& y, const Vec3& sd) {
  TraceEpoch e;
  e.t_s = g.t_s;
  e.quality = g.quality;
  e.phi = trace_phi_;
  for (int s = 0; s < kNumNoiseSources; ++s) {
    const StateMat<N>& q = trace_q_[static_cast<size_t>(s)];
    if (!q.isZero(0.0)) e.q[static_cast<size_t>(s)] = q;
  }
  e.h = H;
  e.y = y;
  e.std_ned_m = sd;
  e.feedback = Eigen::VectorXd::Zero(N);
  opt_.trace->epochs.push_back(std::move(e));
  trace_phi_.setIdentity();
  for (StateMat<N>& q : trace_q_) q.setZero();
}

template <int N>
void ForwardFilter<N>::Initialise(const KfInit& init, const imu::ImuNoise& noise) {
  nav_ = init.nav;
  sens_ = init.sensors;
  SensorErrors sens_std = init.sensors_std;
  const bool uncompensated = opt_.mode == KfMode::kGnssUncompensated;
  if (uncompensated) {
    // Sensor errors neither removed nor estimated: nominal zero, frozen states.
    sens_.gyro_bias.setZero();
    sens_.accel_bias.setZero();
    sens_.gyro_scale.setZero();
    sens_.accel_scale.setZero();
    sens_std.gyro_bias.setZero();
    sens_std.accel_bias.setZero();
    sens_std.gyro_scale.setZero();
    sens_std.accel_scale.setZero();
    noise_.gyro_bias.setZero();
    noise_.accel_bias.setZero();
    noise_.gyro_scale.setZero();
    noise_.accel_scale.setZero();
  }
  if (!opt_.estimate_scale_factors) {
    // The scale factors keep their nominal values (used in compensation) but are not states.
    sens_std.gyro_scale.setZero();
    sens_std.accel_scale.setZero();
    noise_.gyro_scale.setZero();
    noise_.accel_scale.setZero();
  }
  if (!opt_.estimate_lever_arm) sens_std.lever_arm_b.setZero();
  // Only the in-run (Gauss-Markov) share of each sensor error reverts to zero; the turn-on
  // part, the excess of the initial std over the instability, is a constant (ProcessNoise).
  noise_.gyro_bias_share = imu::RevertingShare(noise.gyro_bias_std, sens_std.gyro_bias);
  noise_.accel_bias_share = imu::RevertingShare(noise.accel_bias_std, sens_std.accel_bias);
  noise_.gyro_scale_share = imu::RevertingShare(noise.gyro_scale_std, sens_std.gyro_scale);
  noise_.accel_scale_share = imu::RevertingShare(noise.accel_scale_std, sens_std.accel_scale);
  acc_ = CovarianceAccumulator<N>(noise_, opt_.discretization, opt_.strapdown);
  UpdateScaleInverses();

  StateVec<N> var0 = StateVec<N>::Zero();
  StateVec<N> q_diag = StateVec<N>::Zero();
  var0.template segment<3>(kAtt) = init.att_std_rad.cwiseAbs2();
  var0.template segment<3>(kVel) = init.vel_std_ned_mps.cwiseAbs2();
  var0.template segment<3>(kPos) = init.pos_std_ned_m.cwiseAbs2();
  var0.template segment<3>(kGyroBias) = sens_std.gyro_bias.cwiseAbs2();
  var0.template segment<3>(kAccelBias) = sens_std.accel_bias.cwiseAbs2();
  q_diag.template segment<3>(kGyroBias) = noise_.gyro_bias;
  q_diag.template segment<3>(kAccelBias) = noise_.accel_bias;
  if constexpr (N >= kScaleStates) {
    var0.template segment<3>(kGyroScale) = sens_std.gyro_scale.cwiseAbs2();
    var0.template segment<3>(kAccelScale) = sens_std.accel_scale.cwiseAbs2();
    q_diag.template segment<3>(kGyroScale) = noise_.gyro_scale;
    q_diag.template segment<3>(kAccelScale) = noise_.accel_scale;
  }
  if constexpr (N >= kLeverStates) {
    var0.template segment<3>(kLever) = sens_std.lever_arm_b.cwiseAbs2();
  }
  const VehicleOptions& veh = opt_.vehicle;
  sens_.mounting_rpy_rad = veh.mounting_rpy_rad;
  sens_.odometer_scale = veh.odometer.scale;
  if constexpr (N >= kVehicleStates) {
    if (veh.MountingObserved()) {
      var0(kMountPitch) = veh.mounting_std_rad.y() * veh.mounting_std_rad.y();
      var0(kMountYaw) = veh.mounting_std_rad.z() * veh.mounting_std_rad.z();
    }
    if (veh.odometer.EstimateScale()) {
      var0(kOdoScale) = veh.odometer.scale_std * veh.odometer.scale_std;
      noise_.odometer_scale = veh.odometer.scale_rw * veh.odometer.scale_rw;
      q_diag(kOdoScale) = noise_.odometer_scale;
    }
    acc_ = CovarianceAccumulator<N>(noise_, opt_.discretization, opt_.strapdown);
  }
  P_ = var0.asDiagonal();
  for (int i = 0; i < N; ++i) {
    frozen_[i] = i >= kNavStates && var0(i) == 0.0 && q_diag(i) == 0.0;
  }

  const double p = opt_.gnss.gating_probability;
  gate_nis_ = (p > 0.0 && p < 1.0) ? math::ChiSquareQuantile(p, 3.0) : kInf;
  for (int m = 1; m <= 3; ++m) {
    gate_vehicle_[m] = (p > 0.0 && p < 1.0) ? math::ChiSquareQuantile(p, m) : kInf;
  }
  for (const ins::StillInterval& w : veh.still_intervals) {
    ins::StillInterval s = w;
    s.t_start_s += veh.still_margin_s;
    s.t_end_s -= veh.still_margin_s;
    if (s.t_end_s >= s.t_start_s) still_.push_back(s);
  }
}

template <int N>
bool ForwardFilter<N>::InStill(double t) {
  while (still_index_ < still_.size() && still_[still_index_].t_end_s < t) ++still_index_;
  return still_index_ < still_.size() && still_[still_index_].t_start_s <= t;
}

template <int N>
NavStd ForwardFilter<N>::StdFromVariance(const StateVec<N>& var) const {
  NavStd s;
  const StateVec<N> sd = var.cwiseMax(0.0).cwiseSqrt();
  s.att_rad = sd.template segment<3>(kAtt).template cast<float>();
  s.vel_ned_mps = sd.template segment<3>(kVel).template cast<float>();
  s.pos_ned_m = sd.template segment<3>(kPos).template cast<float>();
  return s;
}

template <int N>
void ForwardFilter<N>::FillPendingStd(double t_prev, double t_now, const StateVec<N>& var_prev,
                                      const StateVec<N>& var_now) {
  const double span = t_now - t_prev;
  for (size_t j = pending_begin_; j < result_.trajectory.size(); ++j) {
    const double w = span > 0.0 ? (result_.trajectory[j].t_s - t_prev) / span : 1.0;
    result_.nav_std[j] = StdFromVariance((1.0 - w) * var_prev + w * var_now);
  }
  pending_begin_ = result_.trajectory.size();
}

template <int N>
void ForwardFilter<N>::StoreTri(const StateMat<N>& P, std::vector<double>* out,
                                size_t offset) const {
  double* dst = out->data() + offset;
  for (int r = 0; r < N; ++r) {
    for (int c = r; c < N; ++c) *dst++ = P(r, c);
  }
}

template <int N>
void ForwardFilter<N>::PushSensorRecord() {
  SensorRecord rec;
  rec.t_s = nav_.t_s;
  rec.value = sens_;
  const StateVec<N> sd = P_.diagonal().cwiseMax(0.0).cwiseSqrt();
  rec.std.gyro_bias = sd.template segment<3>(kGyroBias);
  rec.std.accel_bias = sd.template segment<3>(kAccelBias);
  if constexpr (N >= kScaleStates) {
    rec.std.gyro_scale = sd.template segment<3>(kGyroScale);
    rec.std.accel_scale = sd.template segment<3>(kAccelScale);
  }
  if constexpr (N >= kLeverStates) rec.std.lever_arm_b = sd.template segment<3>(kLever);
  if constexpr (N >= kVehicleStates) {
    rec.std.mounting_rpy_rad = Vec3(0.0, sd(kMountPitch), sd(kMountYaw));
    rec.std.odometer_scale = sd(kOdoScale);
  }
  if (!result_.sensors.empty() && result_.sensors.back().t_s == rec.t_s) {
    result_.sensors.back() = rec;
  } else {
    result_.sensors.push_back(rec);
  }
}

template <int N>
void ForwardFilter<N>::Propagate(const imu::ImuSample& cur_raw) {
  const double dt = cur_raw.t_s - nav_.t_s;
  const imu::ImuSample cur = Compensated(cur_raw, dt);
  PropagationPiece piece;
  piece.R_nb_start = R_nb_;
  // The one strapdown mechanization (ins/strapdown.h).
  nav_ = ins::StrapdownStep(nav_, prev_comp_, prev_dt_, cur, opt_.strapdown);
  nav_.t_s = cur.t_s;
  R_nb_ = nav_.q_nb.toRotationMatrix();
  piece.R_nb_end = R_nb_;
  piece.dtheta_rad = cur.dtheta_rad;
  piece.dv_mps = cur.dv_mps;
  if constexpr (N >= kScaleStates) {
    piece.dtheta_scale_rad = cur_raw.dtheta_rad.cwiseProduct(inv_one_plus_sg_.cwiseAbs2());
    piece.dv_scale_mps = cur_raw.dv_mps.cwiseProduct(inv_one_plus_sa_.cwiseAbs2());
  }
  piece.dt_s = dt;
  acc_.Add(piece);
  prev_comp_ = cur;
  prev_dt_ = dt;
  epoch_dtheta_ += cur_raw.dtheta_rad.cwiseProduct(inv_one_plus_sg_);
  epoch_dt_ += dt;
  step_closed_here_ = false;
}

template <int N>
void ForwardFilter<N>::CloseStep() {
  if (acc_.Empty()) return;  // no time since the last step: it is here already
  StateMat<N> phi, qi;
  acc_.Close(nav_, &phi, &qi);
  PropagateCovariance<N>(phi, qi, &P_);
  if (opt_.trace != nullptr) TraceStep(phi, qi);
  // Conditional mean of a Gauss-Markov sensor error decays with it: the sensor-error rows of
  // Phi are diagonal.
  for (int a = 0; a < 3; ++a) {
    sens_.gyro_bias(a) *= phi(kGyroBias + a, kGyroBias + a);
    sens_.accel_bias(a) *= phi(kAccelBias + a, kAccelBias + a);
    if constexpr (N >= kScaleStates) {
      if (!frozen_[kGyroScale + a]) sens_.gyro_scale(a) *= phi(kGyroScale + a, kGyroScale + a);
      if (!frozen_[kAccelScale + a]) {
        sens_.accel_scale(a) *= phi(kAccelScale + a, kAccelScale + a);
      }
    }
  }
  UpdateScaleInverses();

  const StateVec<N> var_minus = P_.diagonal();
  FillPendingStd(t_step_, nav_.t_s, var_step_, var_minus);
  t_step_ = nav_.t_s;
  var_step_ = var_minus;
  step_closed_here_ = true;

  if (opt_.store_for_rts) {
    RtsStorage& s = result_.rts;
    s.t_s.push_back(nav_.t_s);
    s.epoch_end.push_back(static_cast<std::uint32_t>(result_.trajectory.size()));
    s.update_index.push_back(-1);
    const size_t off = s.phi.size();
    s.phi.resize(off + s.PhiStride());
    double* dst = s.phi.data() + off;
    for (int r = 0; r < kNavStates; ++r) {
      for (int c = 0; c < N; ++c) *dst++ = phi(r, c);
    }
    for (int r = kNavStates; r < N; ++r) *dst++ = phi(r, r);
    const size_t poff = s.p_minus.size();
    s.p_minus.resize(poff + s.TriStride());
    StoreTri(P_, &s.p_minus, poff);
  }
  PushSensorRecord();
}

template <int N>
void ForwardFilter<N>::SetStepUpdate(const StateVec<N>& dx) {
  if (!opt_.store_for_rts) return;
  RtsStorage& s = result_.rts;
  std::int32_t& idx = s.update_index.back();
  if (idx < 0) {
    idx = static_cast<std::int32_t>(s.feedback.size() / N);
    s.feedback.resize(s.feedback.size() + N, 0.0);
    s.p_plus.resize(s.p_plus.size() + s.TriStride());
  }
  // Several updates at one step: their feedbacks add (to first order).
  for (int i = 0; i < N; ++i) s.feedback[static_cast<size_t>(idx) * N + i] += dx(i);
  StoreTri(P_, &s.p_plus, static_cast<size_t>(idx) * s.TriStride());
}

template <int N>
void ForwardFilter<N>::ProcessGnss(size_t index) {
  ProcessGnssPosition(index);
  const ins::GnssSample& g = gnss_[index];
  const GnssStatus st = result_.gnss.epochs.back().status;
  if (g.has_velocity && opt_.gnss.use_velocity &&
      (st == GnssStatus::kUsed || st == GnssStatus::kForced || st == GnssStatus::kRejected)) {
    ProcessGnssVelocity(g);
  }
}

template <int N>
void ForwardFilter<N>::ProcessGnssVelocity(const ins::GnssSample& g) {
  GnssStats& gs = result_.gnss;
  if (!Finite(g.v_ned_mps) || !Finite(g.vel_std_ned_mps) ||
      (g.vel_std_ned_mps.array() < 0.0).any()) {
    ++gs.velocity_rejected;
    return;
  }
  const Vec3& lever = sens_.lever_arm_b;
  // Before the first record no rate is known, and the lever-arm term needs one.
  if (epoch_dt_ <= 0.0 && last_epoch_dt_ <= 0.0 && lever.squaredNorm() > 0.0) return;
  const Vec3 omega_ie_n =
      opt_.strapdown.earth_rotation ? earth::EarthRateNed(nav_.llh.x()) : Vec3::Zero();
  // The compensated rate of the record (piece) ending here, else of the last record.
  const Vec3 omega_raw = epoch_dt_ > 0.0        ? Vec3(epoch_dtheta_ / epoch_dt_)
                         : last_epoch_dt_ > 0.0 ? Vec3(last_epoch_dtheta_ / last_epoch_dt_)
                                                : Vec3::Zero();
  const Vec3 omega_eb_b = omega_raw - sens_.gyro_bias - R_nb_.transpose() * omega_ie_n;
  const Vec3 y = g.v_ned_mps - (nav_.v_n + R_nb_ * omega_eb_b.cross(lever));
  const Eigen::Matrix<double, 3, N> H = GnssVelocityJacobian<N>(R_nb_, omega_eb_b, lever);
  const Vec3 sd = g.vel_std_ned_mps.cwiseMax(opt_.gnss.min_vel_std_mps);
  const Mat3 R = sd.cwiseAbs2().asDiagonal();
  UpdateResult<N, 3> inno = Innovation<N, 3>(P_, H, y, R);
  if (!inno.ok || inno.nis > gate_nis_) {
    ++gs.velocity_rejected;
    return;
  }
  ++gs.velocity_used;
  vel_nis_sum_ += inno.nis;
  ApplyUpdate<3>(H, y, R, &inno);
}

template <int N>
void ForwardFilter<N>::ProcessGnssPosition(size_t index) {
  const ins::GnssSample& g = gnss_[index];
  GnssEpochStat stat;
  stat.t_s = g.t_s;
  GnssStats& gs = result_.gnss;
  if (InOutage(opt_.gnss_outages, g.t_s)) {
    stat.status = GnssStatus::kInOutage;
    ++gs.in_outage;
    gs.epochs.push_back(stat);
    return;
  }
  if (!Finite(g.llh) || !Finite(g.std_ned_m) || (g.std_ned_m.array() < 0.0).any()) {
    stat.status = GnssStatus::kInvalid;
    ++gs.invalid;
    gs.epochs.push_back(stat);
    return;
  }
  CloseStep();  // the covariance interval always ends at a GNSS epoch

  const Vec3& lever = sens_.lever_arm_b;
  const Vec3 z_ned = earth::NedOffset(nav_.llh, g.llh);  // antenna fix, NED at the IMU
  const Vec3 y = z_ned - R_nb_ * lever;
  const Eigen::Matrix<double, 3, N> H = GnssPositionJacobian<N>(R_nb_, lever);
  const Vec3 sd = g.std_ned_m.cwiseMax(opt_.gnss.min_std_m);
  const Mat3 R = sd.cwiseAbs2().asDiagonal();
  UpdateResult<N, 3> inno = Innovation<N, 3>(P_, H, y, R);
  if (!inno.ok) {
    stat.status = GnssStatus::kInvalid;
    ++gs.invalid;
    gs.epochs.push_back(stat);
    return;
  }
  if (opt_.trace != nullptr) TraceEpochAt(g, H, y, sd);
  stat.nis = inno.nis;
  stat.normalized = y.cwiseQuotient(inno.S.diagonal().cwiseSqrt()).template cast<float>();
  if (inno.nis > gate_nis_) {
    if (opt_.gnss.max_consecutive_rejections <= 0 ||
        consecutive_rejections_ < opt_.gnss.max_consecutive_rejections) {
      ++consecutive_rejections_;
      stat.status = GnssStatus::kRejected;
      ++gs.rejected;
      gs.epochs.push_back(stat);
      gs.rejected_epochs.push_back(stat);
      return;
    }
    stat.status = GnssStatus::kForced;
  } else {
    stat.status = GnssStatus::kUsed;
  }
  consecutive_rejections_ = 0;
  ++gs.used;
  nis_sum_ += inno.nis;
  gs.epochs.push_back(stat);
  if (opt_.trace != nullptr) {
    // log N(y; 0, S), S = H P- H^T + R (Innovation's nis = y^T S^-1 y).
    const Mat3 S = H * P_ * H.transpose() + R;
    opt_.trace->log_likelihood -=
        0.5 * (inno.nis + std::log(S.determinant()) + 3.0 * std::log(2.0 * M_PI));
    opt_.trace->epochs.back().used = true;
  }

  ApplyUpdate<3>(H, y, R, &inno);
  if (opt_.trace != nullptr) opt_.trace->epochs.back().feedback = inno.dx;
}

template <int N>
template <int M>
void ForwardFilter<N>::ApplyUpdate(const Eigen::Matrix<double, M, N>& H,
                                   const Eigen::Matrix<double, M, 1>& y,
                                   const Eigen::Matrix<double, M, M>& R, UpdateResult<N, M>* inno) {
  JosephUpdate<N, M>(H, y, R, &P_, inno);
  StateVec<N>& dx = inno->dx;
  for (int i = 0; i < N; ++i) {
    if (frozen_[i]) {
      dx(i) = 0.0;
      P_.row(i).setZero();
      P_.col(i).setZero();
    }
  }
  // Closed-loop feedback into the nominal state, then the error state is zero again.
  nav_.q_nb = (math::ExpQuat(dx.template segment<3>(kAtt)) * nav_.q_nb).normalized();
  R_nb_ = nav_.q_nb.toRotationMatrix();
  nav_.v_n += dx.template segment<3>(kVel);
  nav_.llh = earth::GeodeticAddNed(nav_.llh, dx.template segment<3>(kPos));
  sens_.gyro_bias += dx.template segment<3>(kGyroBias);
  sens_.accel_bias += dx.template segment<3>(kAccelBias);
  if constexpr (N >= kScaleStates) {
    sens_.gyro_scale += dx.template segment<3>(kGyroScale);
    sens_.accel_scale += dx.template segment<3>(kAccelScale);
    UpdateScaleInverses();
  }
  if constexpr (N >= kLeverStates) sens_.lever_arm_b += dx.template segment<3>(kLever);
  if constexpr (N >= kVehicleStates) {
    sens_.mounting_rpy_rad.y() += dx(kMountPitch);
    sens_.mounting_rpy_rad.z() += dx(kMountYaw);
    sens_.odometer_scale += dx(kOdoScale);
  }
  // The IMU interval after this epoch is compensated with the new estimates; acc_ restarts
  // its navigation blocks at the corrected state.
  acc_.Begin(nav_);
  var_step_ = P_.diagonal();
  SetStepUpdate(dx);
  PushSensorRecord();
}

template <int N>
template <int M>
void ForwardFilter<N>::VehicleUpdate(const Eigen::Matrix<double, M, N>& H,
                                     const Eigen::Matrix<double, M, 1>& y,
                                     const Eigen::Matrix<double, M, M>& R, ConstraintStats* stats,
                                     double* nis_sum) {
  UpdateResult<N, M> inno = Innovation<N, M>(P_, H, y, R);
  if (!inno.ok || inno.nis > gate_vehicle_[M]) {
    ++stats->rejected;
    return;
  }
  ++stats->used;
  *nis_sum += inno.nis;
  ApplyUpdate<M>(H, y, R, &inno);
}

template <int N>
void ForwardFilter<N>::ProcessVehicle(double wheel_speed_mps) {
  const VehicleOptions& v = opt_.vehicle;
  const double t = nav_.t_s;
  const double tol = CoincidenceTolerance(epoch_dt_);
  const bool still = InStill(t);
  if (still) {
    zaru_dtheta_ += epoch_dtheta_;
    zaru_span_s_ += epoch_dt_;
  } else {
    zaru_dtheta_.setZero();
    zaru_span_s_ = 0.0;
  }
  const bool still_due = still && (v.zero_velocity || v.zero_angular_rate) &&
                         t - last_still_update_ >= v.still_update_interval_s - tol;
  const bool moving_ok = !(still && v.zero_velocity);
  const bool nhc_due = v.non_holonomic && moving_ok && t - last_nhc_ >= v.nhc_interval_s - tol;
  const bool odo_due = v.odometer.use && moving_ok && t - last_odo_ >= v.odometer.interval_s - tol;
  if (!still_due && !nhc_due && !odo_due) return;
  CloseStep();
  VehicleStats& vs = result_.vehicle;
  const Vec3 omega_ie_n =
      opt_.strapdown.earth_rotation ? earth::EarthRateNed(nav_.llh.x()) : Vec3::Zero();
  if (still_due) {
    last_still_update_ = t;
    if (v.zero_velocity) {
      const Eigen::Matrix<double, 3, N> H = ZeroVelocityJacobian<N>();
      const Vec3 y = -nav_.v_n;
      const Mat3 R = Mat3::Identity() * (v.zero_velocity_std_mps * v.zero_velocity_std_mps);
      VehicleUpdate<3>(H, y, R, &vs.zero_velocity, &nis_vehicle_[0]);
    }
    if (v.zero_angular_rate && zaru_span_s_ > 0.0) {
      const Vec3 omega_c = zaru_dtheta_ / zaru_span_s_ - sens_.gyro_bias;
      const Vec3 y = -(omega_c - R_nb_.transpose() * omega_ie_n);
      const Eigen::Matrix<double, 3, N> H = ZeroAngularRateJacobian<N>(R_nb_, omega_ie_n);
      const double s2 = v.zero_angular_rate_std_rad_per_s * v.zero_angular_rate_std_rad_per_s;
      const Vec3 var = Vec3::Constant(s2) + noise_.gyro_white / zaru_span_s_;
      const Mat3 R = var.asDiagonal();
      VehicleUpdate<3>(H, y, R, &vs.zero_angular_rate, &nis_vehicle_[1]);
      zaru_dtheta_.setZero();
      zaru_span_s_ = 0.0;
    }
  }
  if (nhc_due || odo_due) {
    // The mean compensated rate over the record ending here.
    const Vec3 omega_raw = epoch_dt_ > 0.0 ? Vec3(epoch_dtheta_ / epoch_dt_) : Vec3::Zero();
    const Vec3 omega_eb_b = omega_raw - sens_.gyro_bias - R_nb_.transpose() * omega_ie_n;
    if (nhc_due) {
      last_nhc_ = t;
      const ConstraintVelocity c = VehicleFrameVelocity(R_nb_, nav_.v_n, omega_eb_b, omega_ie_n,
                                                        v.constraint_point_b_m, sens_.mounting_rpy_rad);
      const Eigen::Matrix<double, 2, N> H = NonHolonomicJacobian<N>(c);
      const Eigen::Vector2d y = -c.v_v.tail<2>();
      const Eigen::Matrix2d R = Eigen::Vector2d(v.nhc_lateral_std_mps * v.nhc_lateral_std_mps,
                                                v.nhc_vertical_std_mps * v.nhc_vertical_std_mps)
                                    .asDiagonal();
      VehicleUpdate<2>(H, y, R, &vs.non_holonomic, &nis_vehicle_[2]);
    }
    if (odo_due) {
      last_odo_ = t;
      // After the NHC feedback: the state has moved.
      const Vec3 omega_eb = omega_raw - sens_.gyro_bias - R_nb_.transpose() * omega_ie_n;
      const ConstraintVelocity c = VehicleFrameVelocity(R_nb_, nav_.v_n, omega_eb, omega_ie_n,
                                                        v.constraint_point_b_m, sens_.mounting_rpy_rad);
      const Eigen::Matrix<double, 1, N> H = OdometerJacobian<N>(c, wheel_speed_mps);
      Eigen::Matrix<double, 1, 1> y;
      y(0) = (1.0 + sens_.odometer_scale) * wheel_speed_mps - c.v_v.x();
      Eigen::Matrix<double, 1, 1> R;
      R(0, 0) = v.odometer.std_mps * v.odometer.std_mps;
      VehicleUpdate<1>(H, y, R, &vs.odometer, &nis_vehicle_[3]);
    }
  }
}

template <int N>
void ForwardFilter<N>::RecordEpoch() {
  if (epoch_dt_ > 0.0) {
    last_epoch_dtheta_ = epoch_dtheta_;
    last_epoch_dt_ = epoch_dt_;
  }
  epoch_dtheta_.setZero();
  epoch_dt_ = 0.0;
  if (!opt_.every_imu_epoch && !step_closed_here_) return;
  result_.trajectory.push_back(nav_);
  result_.nav_std.emplace_back();
  if (step_closed_here_) {
    result_.nav_std.back() = StdFromVariance(var_step_);
    pending_begin_ = result_.trajectory.size();
    if (opt_.store_for_rts) {
      result_.rts.epoch_end.back() = static_cast<std::uint32_t>(result_.trajectory.size());
    }
  }
}

template <int N>
KfResult ForwardFilter<N>::Run() {
  const imu::ImuSpan imu_span = imu_.Span();
  const size_t n_imu = imu_span.count;
  const size_t n_gnss = gnss_.size();
  for (size_t i = 1; i < n_gnss; ++i) {
    if (!(gnss_[i].t_s >= gnss_[i - 1].t_s)) {
      throw Error("GNSS series: epoch " + std::to_string(i) + " is not in time order");
    }
  }
  // First IMU epoch at or after the initial time, and the record before it.
  imu_.Rewind();
  imu::ImuSample first, before;
  size_t i0 = 0;
  bool has_first = false;
  while (imu_.Next(&first)) {
    if (!(first.t_s < nav_.t_s - 1e-6)) {
      has_first = true;
      break;
    }
    before = first;
    ++i0;
  }
  if (!has_first) throw Error("IMU series: no epoch at or after the initial time");
  nav_.t_s = first.t_s;
  R_nb_ = nav_.q_nb.toRotationMatrix();
  result_.state_size = N;
  result_.first_imu_index = i0;
  result_.gnss.gate_nis = gate_nis_;

  // Reserve everything the loop appends to.
  const size_t n_out = n_imu > i0 ? n_imu - i0 : 1;
  const double span = imu_span.last_t_s - nav_.t_s;
  const double dt_nominal = n_out > 1 ? span / static_cast<double>(n_out - 1) : 0.0;
  const double step = std::max(opt_.covariance_interval_s, dt_nominal);
  const size_t n_steps_est =
      (step > 0.0 ? static_cast<size_t>(span / step * 1.05) : 0) + n_gnss + 4;
  const size_t n_epochs_est = opt_.every_imu_epoch ? n_out : std::min(n_out, n_steps_est);
  result_.trajectory.reserve(n_epochs_est);
  result_.nav_std.reserve(n_epochs_est);
  result_.sensors.reserve(n_steps_est);
  result_.gnss.epochs.reserve(n_gnss);
  RtsStorage& s = result_.rts;
  if (opt_.store_for_rts) {
    s.n = N;
    s.t_s.reserve(n_steps_est);
    s.epoch_end.reserve(n_steps_est);
    s.update_index.reserve(n_steps_est);
    s.phi.reserve(n_steps_est * s.PhiStride());
    s.p_minus.reserve(n_steps_est * s.TriStride());
    s.p_plus.reserve((n_gnss + 2) * s.TriStride());
    s.feedback.reserve((n_gnss + 2) * N);
    s.frozen.assign(frozen_.begin(), frozen_.end());
  }

  // Step 0: the initial state.
  acc_.Begin(nav_);
  t_step_ = nav_.t_s;
  var_step_ = P_.diagonal();
  step_closed_here_ = true;
  if (opt_.store_for_rts) {
    s.t_s.push_back(nav_.t_s);
    s.epoch_end.push_back(0);
    s.update_index.push_back(-1);
    s.phi.resize(s.PhiStride());
    StateMat<N> I = StateMat<N>::Identity();
    double* dst = s.phi.data();
    for (int r = 0; r < kNavStates; ++r) {
      for (int c = 0; c < N; ++c) *dst++ = I(r, c);
    }
    for (int r = kNavStates; r < N; ++r) *dst++ = 1.0;
    s.p_minus.resize(s.TriStride());
    StoreTri(P_, &s.p_minus, 0);
  }
  PushSensorRecord();

  const bool use_gnss = opt_.mode != KfMode::kInsOnly;
  GnssStats& gs = result_.gnss;
  auto mark = [&](size_t g, GnssStatus status) {
    GnssEpochStat st;
    st.t_s = gnss_[g].t_s;
    st.status = status;
    gs.epochs.push_back(st);
    if (status == GnssStatus::kOutsideSpan) ++gs.outside_span;
  };
  size_t g = 0;
  if (!use_gnss) {
    for (; g < n_gnss; ++g) mark(g, GnssStatus::kNotUsedMode);
  }
  const double tol0 = CoincidenceTolerance(dt_nominal);
  for (; g < n_gnss && gnss_[g].t_s < nav_.t_s - tol0; ++g) mark(g, GnssStatus::kOutsideSpan);
  for (; g < n_gnss && gnss_[g].t_s <= nav_.t_s + tol0; ++g) ProcessGnss(g);

  // The previous sample for coning and sculling at the first interval: the record ending
  // at t_0 when there is one before it, else a zero increment (no two-sample terms).
  if (i0 > 0) {
    prev_dt_ = first.t_s - before.t_s;
    prev_comp_ = Compensated(first, prev_dt_);
  } else {
    prev_dt_ = 0.0;
    prev_comp_ = imu::ImuSample{};
    prev_comp_.t_s = nav_.t_s;
  }
  RecordEpoch();

  const double interval = opt_.covariance_interval_s;
  const bool vehicle_on = opt_.vehicle.Any();
  // Progress every 1 % of the records: one comparison per sample, no division.
  const size_t progress_every = std::max<size_t>(1, n_imu / 100);
  size_t next_progress =
      opt_.progress ? i0 + progress_every : std::numeric_limits<size_t>::max();
  imu::ImuSample cur_raw;
  double t_prev = first.t_s;
  for (size_t i = i0 + 1; imu_.Next(&cur_raw); ++i) {
    if (i >= next_progress) {
      opt_.progress(std::min(1.0, static_cast<double>(i) / static_cast<double>(n_imu)));
      next_progress += progress_every;
    }
    const double dt = cur_raw.t_s - t_prev;
    if (!(dt > 0.0) || !std::isfinite(dt)) {
      throw Error("IMU series: epoch " + std::to_string(i) + " is not after the previous one");
    }
    t_prev = cur_raw.t_s;
    const double tol = CoincidenceTolerance(dt);
    imu::ImuSample rest = cur_raw;
    // GNSS epochs strictly inside the interval split it.
    while (use_gnss && g < n_gnss && gnss_[g].t_s < cur_raw.t_s - tol) {
      const double tg = gnss_[g].t_s;
      if (tg > nav_.t_s + tol) {
        const ins::SplitSamples split = ins::SplitSample(rest, nav_.t_s, tg);
        Propagate(split.first);
        rest = split.second;
      }
      ProcessGnss(g);
      ++g;
    }
    Propagate(rest);
    const bool gnss_here = use_gnss && g < n_gnss && gnss_[g].t_s <= cur_raw.t_s + tol;
    if (gnss_here || interval <= 0.0 || acc_.ElapsedS() >= interval - tol) CloseStep();
    for (; use_gnss && g < n_gnss && gnss_[g].t_s <= cur_raw.t_s + tol; ++g) ProcessGnss(g);
    if (vehicle_on) ProcessVehicle(cur_raw.odometer_mps);
    RecordEpoch();
  }
  CloseStep();  // the last interval, so every epoch has a std and the RTS a final step
  if (!opt_.every_imu_epoch && step_closed_here_ &&
      (result_.trajectory.empty() || result_.trajectory.back().t_s < nav_.t_s)) {
    RecordEpoch();  // the last epoch, which closed no step inside the loop
  }
  for (; g < n_gnss; ++g) mark(g, GnssStatus::kOutsideSpan);
  gs.mean_nis = gs.used > 0 ? nis_sum_ / gs.used : 0.0;
  gs.velocity_mean_nis = gs.velocity_used > 0 ? vel_nis_sum_ / gs.velocity_used : 0.0;
  ConstraintStats* cs[] = {&result_.vehicle.zero_velocity, &result_.vehicle.zero_angular_rate,
                           &result_.vehicle.non_holonomic, &result_.vehicle.odometer};
  for (int k = 0; k < 4; ++k)
    cs[k]->mean_nis = cs[k]->used > 0 ? nis_vehicle_[k] / cs[k]->used : 0.0;
  return std::move(result_);
}

}  // namespace

const char* NoiseSourceName(int source) {
  switch (source) {
    case kSourceGyroWhite: return "gyro white noise (ARW)";
    case kSourceAccelWhite: return "accelerometer white noise (VRW)";
    case kSourceGyroBias: return "gyro in-run bias";
    case kSourceAccelBias: return "accelerometer in-run bias";
    case kSourceGyroScale: return "gyro scale factor";
    case kSourceAccelScale: return "accelerometer scale factor";
    default: return "?";
  }
}

size_t InnovationTrace::Bytes() const {
  size_t b = sizeof(*this) + static_cast<size_t>(p0.size()) * sizeof(double);
  for (const TraceEpoch& e : epochs) {
    b += sizeof(e) + static_cast<size_t>(e.phi.size() + e.h.size() + e.feedback.size()) * sizeof(double);
    for (const auto& q : e.q) b += static_cast<size_t>(q.size()) * sizeof(double);
  }
  return b;
}

SensorErrors SensorStdFromNoise(const imu::ImuNoise& noise) {
  SensorErrors s;
  s.gyro_bias = noise.gyro_bias_std;
  s.accel_bias = noise.accel_bias_std;
  s.gyro_scale = noise.gyro_scale_std;
  s.accel_scale = noise.accel_scale_std;
  return s;
}

const SensorRecord& SensorAt(const std::vector<SensorRecord>& records, double t_s) {
  if (records.empty()) throw Error("SensorAt: no sensor records");
  auto it = std::upper_bound(records.begin(), records.end(), t_s,
                             [](double t, const SensorRecord& r) { return t < r.t_s; });
  if (it == records.begin()) return records.front();
  return *(it - 1);
}

size_t RtsStorage::Bytes() const {
  return t_s.capacity() * sizeof(double) + epoch_end.capacity() * sizeof(std::uint32_t) +
         update_index.capacity() * sizeof(std::int32_t) +
         (phi.capacity() + p_minus.capacity() + p_plus.capacity() + feedback.capacity()) *
             sizeof(double) +
         frozen.capacity();
}

Eigen::MatrixXd StepCovariance(const RtsStorage& s, size_t k, bool after_update) {
  if (k >= s.Steps()) throw Error("StepCovariance: step out of range");
  const std::int32_t u = s.update_index[k];
  const double* src = (after_update && u >= 0)
                          ? s.p_plus.data() + static_cast<size_t>(u) * s.TriStride()
                          : s.p_minus.data() + k * s.TriStride();
  Eigen::MatrixXd P(s.n, s.n);
  for (int r = 0; r < s.n; ++r) {
    for (int c = r; c < s.n; ++c) {
      P(r, c) = *src;
      P(c, r) = *src;
      ++src;
    }
  }
  return P;
}

KfResult RunForwardKf(const imu::ImuSeries& imu, const ins::GnssSeries& gnss, const KfInit& init,
                      const imu::ImuNoise& noise, const KfOptions& options) {
  imu::ImuSeriesSource source(imu);
  return RunForwardKf(source, gnss, init, noise, options);
}

KfResult RunForwardKf(imu::ImuSource& imu, const ins::GnssSeries& gnss, const KfInit& init,
                      const imu::ImuNoise& noise, const KfOptions& options) {
  if (imu.Span().count == 0) throw Error("IMU series is empty");
  CheckOptions(options, noise);
  CheckInit(init);
  if (options.vehicle.NeedsStates()) {
    return ForwardFilter<kVehicleStates>(imu, gnss, init, noise, options).Run();
  }
  if (options.estimate_lever_arm) {
    return ForwardFilter<kLeverStates>(imu, gnss, init, noise, options).Run();
  }
  if (options.estimate_scale_factors) {
    return ForwardFilter<kScaleStates>(imu, gnss, init, noise, options).Run();
  }
  return ForwardFilter<kBaseStates>(imu, gnss, init, noise, options).Run();
}

}  // namespace memsgins::filter
