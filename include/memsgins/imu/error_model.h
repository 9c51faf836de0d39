// The MEMS IMU error model (docs/CONVENTIONS.md, ../shared/DESIGN.md), one definition used
// three ways: Apply corrupts ideal increments (the simulator), Compensate removes the
// deterministic part with calibration values (before the INS), and NoiseFromModel gives the
// stochastic numbers every estimator uses (KF Q, preintegration covariance, bias factors).
//
//   f_out = (1/A)(I + S_a)(M_a f + b_a + b_a,in-run(t) + n_a(f) + q_a + w_a)
//   w_out = (1/W)(I + S_g)(M_g w + b_g + b_g,in-run(t) + q_g + w_g)
//
// All fields are SI: rad, rad/s, m/s, m/s^2, seconds. Datasheet units enter through
// imu/units.h.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "memsgins/imu/imu_sample.h"
#include "memsgins/imu/random.h"

namespace memsgins::imu {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Errors of one sensor triad (gyroscopes in rad/s, accelerometers in m/s^2).
struct TriadErrorModel {
  // Deterministic part (what calibration values remove).
  Vec3 bias = Vec3::Zero();              // turn-on bias [rad/s | m/s^2]
  Vec3 scale_factor = Vec3::Zero();      // diagonal of S, dimensionless (1e-6 = 1 ppm)
  Mat3 misalignment = Mat3::Identity();  // M: misalignment / non-orthogonality, ~ identity
  Vec3 nonlinearity = Vec3::Zero();      // k2 per axis [1/(m/s^2)]: adds k2 a_i^2, a = M f
  double output_scale = 1.0;             // 1/A or 1/W: output units per SI unit
  // Stochastic part.
  Vec3 white_noise = Vec3::Zero();       // ARW [rad/sqrt(s)] | VRW [m/s/sqrt(s)]
  Vec3 bias_instability = Vec3::Zero();  // Gauss-Markov std [rad/s | m/s^2]
  double bias_corr_time_s = kInfinity;   // tau of the Gauss-Markov bias (inf: constant)
  Vec3 bias_random_walk = Vec3::Zero();  // density [rad/s/sqrt(s) | m/s^2/sqrt(s)]
  Vec3 scale_factor_std = Vec3::Zero();  // 1-sigma of the residual scale factor (estimators)
  double quantization = 0.0;             // increment LSB [rad | m/s]; 0 = none
};

struct ImuErrorModel {
  std::string name;  // preset name or "custom"
  TriadErrorModel gyro;
  TriadErrorModel accel;
};

// The stochastic description every estimator takes, derived from an ImuErrorModel or read
// directly from a KF-GINS / OB_GINS imunoise block. Per axis, SI.
struct ImuNoise {
  Vec3 arw = Vec3::Zero();              // [rad/sqrt(s)]
  Vec3 vrw = Vec3::Zero();              // [m/s/sqrt(s)]
  Vec3 gyro_bias_std = Vec3::Zero();    // Gauss-Markov std [rad/s]
  Vec3 accel_bias_std = Vec3::Zero();   // Gauss-Markov std [m/s^2]
  Vec3 gyro_scale_std = Vec3::Zero();   // [-]
  Vec3 accel_scale_std = Vec3::Zero();  // [-]
  double corr_time_s = kInfinity;       // one tau for biases and scale factors
  Vec3 gyro_bias_rw = Vec3::Zero();     // extra random-walk density [rad/s/sqrt(s)]
  Vec3 accel_bias_rw = Vec3::Zero();    // extra random-walk density [m/s^2/sqrt(s)]
};

// ---- Validation ----

// Throws memsgins::Error naming the field when the model is not usable: non-finite values,
// negative noise numbers, tau <= 0, a scale factor <= -1 (sign flip), a singular
// misalignment, output_scale <= 0 or a negative quantization step. `what` prefixes the
// message (e.g. the preset or config file name).
void ValidateErrorModel(const ImuErrorModel& model, const std::string& what = "IMU error model");

// ---- Gauss-Markov and random-walk discretisation (the one definition every estimator and
// the simulator use) ----
//
// First-order Gauss-Markov bias b with std sigma and correlation time tau:
//   db/dt = -b / tau + w,  E[w(t) w(s)] = q delta(t - s),  q = 2 sigma^2 / tau.
// Exact discretisation over dt:
//   b_k = phi b_{k-1} + w_k,  phi = exp(-dt / tau),  Var(w_k) = sigma^2 (1 - exp(-2 dt / tau)).
// tau = infinity is the limit: phi = 1, q = 0, Var(w_k) = 0 (a random constant of std sigma).
// A random walk of density K adds Var = K^2 dt per step. All throw memsgins::Error on
// dt < 0, tau <= 0 or a negative sigma / density.
double GaussMarkovPhi(double dt_s, double tau_s);
double GaussMarkovDrivingDensity(double sigma, double tau_s);  // q [unit^2 / s]
double GaussMarkovDiscreteVariance(double sigma, double tau_s, double dt_s);
double RandomWalkDiscreteVariance(double density, double dt_s);
// Per-axis versions (sigma, density as Vec3).
Vec3 GaussMarkovDrivingDensity(const Vec3& sigma, double tau_s);
Vec3 GaussMarkovDiscreteVariance(const Vec3& sigma, double tau_s, double dt_s);
Vec3 RandomWalkDiscreteVariance(const Vec3& density, double dt_s);

// The estimators' bias model (KF, RTS and the smoother share it). The bias an estimator
// starts with has std sigma_0 per axis (the turn-on uncertainty of the configuration) of
// which only the in-run part, a Gauss-Markov process of std sigma and correlation time tau,
// reverts to zero: the excess of sigma_0 over sigma is a constant of the run. One
// first-order state carries both: decay rate w / tau with the reverting share
//   w = sigma^2 / max(sigma_0^2, sigma^2)      (0 where sigma = 0: nothing reverts),
// and the Gauss-Markov driving density q = 2 sigma^2 / tau, so that its stationary variance
// q tau / (2 w) = max(sigma_0^2, sigma^2) keeps the turn-on uncertainty instead of pulling it
// down to sigma^2 within tau. sigma_0 = infinity (no prior) gives w = 0: a random walk of
// density q. Exact discretisation over dt, per axis:
//   phi = exp(-w dt / tau),  Var = (sigma^2 / w) (1 - phi^2) + K^2 dt   (w > 0)
//   phi = 1,                 Var = q dt + K^2 dt                        (w = 0)
// with K the bias random-walk density. tau = infinity: phi = 1, Var = K^2 dt.
Vec3 RevertingShare(const Vec3& gauss_markov_std, const Vec3& initial_std);
struct BiasTransition {
  Vec3 phi = Vec3::Ones();
  Vec3 variance = Vec3::Zero();
};
BiasTransition BiasStepTransition(const Vec3& gauss_markov_std, const Vec3& initial_std,
                                  const Vec3& random_walk_density, double tau_s, double dt_s);

// The stochastic numbers of a model for the estimators: arw = gyro.white_noise,
// vrw = accel.white_noise, *_bias_std = bias_instability, *_scale_std = scale_factor_std,
// *_bias_rw = bias_random_walk. ImuNoise holds one correlation time, so the gyro and
// accelerometer taus must agree wherever their bias instability is non-zero (else
// memsgins::Error); corr_time_s is that tau, or infinity when both instabilities are zero.
ImuNoise NoiseFromModel(const ImuErrorModel& model);

// ---- Apply (simulate a sensor) ----
//
// Per interval (t_prev, t], dt = t - t_prev, ideal increments x (dtheta or dv) of one triad:
//   a = M x                                     (sensed increment along each sensor axis)
//   u = (I + S) (a + k2 o a^2 / dt + (b + b_in(t)) dt + w)
//   raw = output_scale * Q(u)
// k2 o a^2 / dt is the quadratic nonlinearity k2 f_i^2 of the mean specific force over the
// interval, f = a / dt, integrated over dt (the field is meant for accelerometers but is
// applied to gyros too when set). b_in = Gauss-Markov part + random-walk part, each held
// constant over the interval and stepped at its start:
//   gm_k = phi gm_{k-1} + N(0, sigma^2 (1 - phi^2)), gm_0 ~ N(0, sigma^2) (stationary start;
//   tau = infinity makes gm a random constant of std sigma),
//   rw_k = rw_{k-1} + N(0, K^2 dt), rw_0 = 0.
// w ~ N(0, N^2 dt) per axis (white noise of density N integrated over dt). Q rounds to a
// multiple of the LSB `quantization` (in SI increment units) and carries the rounding
// residual to the next sample, so |sum(Q(u)) - sum(u)| <= LSB / 2 at every sample.
//
// The interval of the first sample is nominal_dt_s; later intervals are the differences of
// timestamps, which must increase (else memsgins::Error). Noise sources draw from separate
// streams seeded from `seed` (gyro/accel x white/GM/RW), so enabling one source leaves the
// others' sequences unchanged and a seed reproduces the output bit for bit.

// Errors the corruptor is applying, for the truth file: `bias` is referred to the output
// the way the estimators model it (rate_raw = (I + S) rate + bias when M = I and the
// nonlinearity is zero), i.e. bias = (I + S)(b + b_in); in_run_bias = b_in (inside the
// model); scale_factor = diag(S).
struct TriadTrueErrors {
  Vec3 bias = Vec3::Zero();          // [rad/s | m/s^2]
  Vec3 in_run_bias = Vec3::Zero();   // [rad/s | m/s^2]
  Vec3 scale_factor = Vec3::Zero();  // [-]
};
struct TrueErrors {
  double t_s = 0.0;  // time of the last applied sample (0 before the first)
  TriadTrueErrors gyro;
  TriadTrueErrors accel;
};

class ImuCorruptor final {
 public:
  // Throws memsgins::Error when the model is invalid or nominal_dt_s is not positive.
  ImuCorruptor(const ImuErrorModel& model, std::uint64_t seed, double nominal_dt_s);

  // Ideal increments in, raw increments out (t_s and odometer_mps copied). Throws
  // memsgins::Error on non-finite input or a timestamp not after the previous one.
  ImuSample Apply(const ImuSample& ideal);
  ImuSeries Apply(const ImuSeries& ideal);

  TrueErrors CurrentErrors() const;
  const ImuErrorModel& model() const { return model_; }

 private:
  struct TriadState {
    explicit TriadState(std::uint64_t seed, std::uint64_t first_stream);
    GaussianRng white_rng, gm_rng, rw_rng;
    Vec3 gm_bias = Vec3::Zero();         // Gauss-Markov part of b_in
    Vec3 rw_bias = Vec3::Zero();         // random-walk part of b_in
    Vec3 quant_residual = Vec3::Zero();  // u - Q(u) carried to the next sample
    double cached_dt_s = -1.0;           // interval of the cached GM step below
    double gm_phi = 1.0;
    Vec3 gm_step_std = Vec3::Zero();
  };
  Vec3 ApplyTriad(const TriadErrorModel& m, TriadState& state, const Vec3& x, double dt_s);
  static TriadTrueErrors Truth(const TriadErrorModel& m, const TriadState& state);

  ImuErrorModel model_;
  double nominal_dt_s_;
  TriadState gyro_, accel_;
  double t_prev_s_ = 0.0;
  bool has_prev_ = false;
};

// ---- The estimators' IMU correction (the one definition the KF, the smoother and the
// pipeline's still detection use) ----
//
// An estimator models one record's raw increments over its interval dt as
//   raw = (1 + s) o (x + b dt)      (per axis of the body frame, FRD)
// with b the bias [rad/s | m/s^2] and s the scale-factor error [-] it estimates. The
// corrected increments x [rad | m/s] are
//   x = raw o g - b dt,   g = 1 / (1 + s)   (the inverse gain, ImuInverseGain)
// g is formed once per estimate and multiplies each record; an estimator without scale-factor
// states (the smoother) has g = 1, so x = raw - b dt exactly. Unlike ImuCompensator (the
// calibration's full inverse), this is the estimators' model only: no output scale,
// nonlinearity or misalignment.
struct ImuCorrection {
  Vec3 gyro_bias_rad_per_s = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  Vec3 gyro_inverse_gain = Vec3::Ones();   // 1 / (1 + s_g) per axis [-]
  Vec3 accel_inverse_gain = Vec3::Ones();  // 1 / (1 + s_a) per axis [-]
};

// 1 / (1 + s) per axis for a scale-factor error s [-] (> -1).
inline Vec3 ImuInverseGain(const Vec3& scale_factor) {
  return (Vec3::Ones() + scale_factor).cwiseInverse();
}

// One triad's increment [rad | m/s] over dt_s less its estimated errors: raw o g - b dt.
inline Vec3 CorrectImuIncrement(const Vec3& raw, const Vec3& inverse_gain, const Vec3& bias,
                                double dt_s) {
  return raw.cwiseProduct(inverse_gain) - bias * dt_s;
}

// The correction for biases and scale-factor errors (zero: biases only).
inline ImuCorrection MakeImuCorrection(const Vec3& gyro_bias_rad_per_s, const Vec3& accel_bias_mps2,
                                       const Vec3& gyro_scale = Vec3::Zero(),
                                       const Vec3& accel_scale = Vec3::Zero()) {
  return ImuCorrection{gyro_bias_rad_per_s, accel_bias_mps2, ImuInverseGain(gyro_scale),
                       ImuInverseGain(accel_scale)};
}

// A record (t_s and the odometer copied) with both triads corrected over its interval dt_s.
inline ImuSample CorrectImu(const ImuSample& raw, double dt_s, const ImuCorrection& c) {
  ImuSample out = raw;
  out.dtheta_rad =
      CorrectImuIncrement(raw.dtheta_rad, c.gyro_inverse_gain, c.gyro_bias_rad_per_s, dt_s);
  out.dv_mps = CorrectImuIncrement(raw.dv_mps, c.accel_inverse_gain, c.accel_bias_mps2, dt_s);
  return out;
}

// ---- Compensate (invert the deterministic part with calibration values) ----
//
// Inverts output_scale, (I + S), the turn-on bias b, the nonlinearity and M exactly:
//   y = u / (1 + s) - b dt, with u = raw / output_scale,
//   a_i solves (k2_i / dt) a_i^2 + a_i = y_i:  a_i = 2 y_i / (1 + sqrt(1 + 4 k2_i y_i / dt))
//   (the root that tends to y_i as k2 -> 0; beyond the parabola's vertex a_i is clamped to
//   -dt / (2 k2_i)),   x = M^-1 a.
// So Compensate(Apply(x)) == x to rounding when the stochastic parts are zero and there is
// no quantization. The stochastic fields of the calibration are ignored.
class ImuCompensator final {
 public:
  // Throws memsgins::Error when a calibration triad is invalid or nominal_dt_s <= 0.
  ImuCompensator(const TriadErrorModel& gyro_cal, const TriadErrorModel& accel_cal,
                 double nominal_dt_s);
  ImuCompensator(const ImuErrorModel& cal, double nominal_dt_s);

  // One interval of known length dt_s (> 0).
  ImuSample Compensate(const ImuSample& raw, double dt_s) const;
  // Streaming: dt from consecutive timestamps (nominal_dt_s for the first); timestamps
  // must increase.
  ImuSample Compensate(const ImuSample& raw);
  ImuSeries Compensate(const ImuSeries& raw);

 private:
  struct Triad {
    Vec3 bias, one_plus_scale, k2;
    Mat3 m_inverse;
    double output_scale;
  };
  static Triad MakeTriad(const TriadErrorModel& cal, const char* which);
  static Vec3 Invert(const Triad& triad, const Vec3& raw, double dt_s);
  Triad gyro_, accel_;
  double nominal_dt_s_;
  double t_prev_s_ = 0.0;
  bool has_prev_ = false;
};

// Free-function forms of ImuCompensator for one interval of length dt_s.
ImuSample Compensate(const ImuSample& raw, double dt_s, const TriadErrorModel& gyro_cal,
                     const TriadErrorModel& accel_cal);
ImuSample Compensate(const ImuSample& raw, double dt_s, const ImuErrorModel& cal);

}  // namespace memsgins::imu
