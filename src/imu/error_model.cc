#include "memsgins/imu/error_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "memsgins/error.h"

namespace memsgins::imu {
namespace {

std::string Num(double x) {
  std::ostringstream os;
  os.precision(9);
  os << x;
  return os.str();
}

std::string VecStr(const Vec3& v) {
  return "[" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + "]";
}

// The checks build their message only on failure: ValidateTriad runs for every
// free-function Compensate call.
void RequireFinite(const Vec3& v, const std::string& prefix, const char* field) {
  if (!v.allFinite()) throw Error(prefix + field + " must be finite, got " + VecStr(v));
}

void RequireNonNegative(const Vec3& v, const std::string& prefix, const char* field) {
  RequireFinite(v, prefix, field);
  if ((v.array() < 0.0).any()) throw Error(prefix + field + " must be >= 0, got " + VecStr(v));
}

void ValidateTriad(const TriadErrorModel& m, const std::string& prefix) {
  RequireFinite(m.bias, prefix, "bias");
  RequireFinite(m.scale_factor, prefix, "scale_factor");
  if ((m.scale_factor.array() <= -1.0).any()) {
    throw Error(prefix + "scale_factor must be > -1 (1 + s is the gain), got " +
                VecStr(m.scale_factor));
  }
  if (!m.misalignment.allFinite()) throw Error(prefix + "misalignment must be finite");
  const double det = m.misalignment.determinant();
  if (!(std::abs(det) > 1e-9)) {
    throw Error(prefix + "misalignment must be invertible, determinant " + Num(det));
  }
  RequireFinite(m.nonlinearity, prefix, "nonlinearity");
  if (!std::isfinite(m.output_scale) || !(m.output_scale > 0.0)) {
    throw Error(prefix + "output_scale must be finite and > 0, got " + Num(m.output_scale));
  }
  RequireNonNegative(m.white_noise, prefix, "white_noise");
  RequireNonNegative(m.bias_instability, prefix, "bias_instability");
  if (!(m.bias_corr_time_s > 0.0)) {  // also rejects NaN; +inf is allowed
    throw Error(prefix + "bias_corr_time_s must be > 0 (infinity for a constant), got " +
                Num(m.bias_corr_time_s));
  }
  RequireNonNegative(m.bias_random_walk, prefix, "bias_random_walk");
  RequireNonNegative(m.scale_factor_std, prefix, "scale_factor_std");
  if (!std::isfinite(m.quantization) || m.quantization < 0.0) {
    throw Error(prefix + "quantization must be finite and >= 0, got " + Num(m.quantization));
  }
}

void CheckDt(double dt_s, const char* fn) {
  if (!std::isfinite(dt_s) || dt_s < 0.0) {
    throw Error(std::string(fn) + ": interval must be finite and >= 0 s, got " + Num(dt_s));
  }
}

void CheckTau(double tau_s, const char* fn) {
  if (!(tau_s > 0.0)) {
    throw Error(std::string(fn) + ": correlation time must be > 0 s, got " + Num(tau_s));
  }
}

void CheckSigma(double sigma, const char* fn) {
  if (!std::isfinite(sigma) || sigma < 0.0) {
    throw Error(std::string(fn) + ": std / density must be finite and >= 0, got " + Num(sigma));
  }
}

bool AnyPositive(const Vec3& v) { return (v.array() > 0.0).any(); }

bool SampleFinite(const ImuSample& s) {
  return std::isfinite(s.t_s) && s.dtheta_rad.allFinite() && s.dv_mps.allFinite();
}

}  // namespace

void ValidateErrorModel(const ImuErrorModel& model, const std::string& what) {
  const std::string prefix = what + (model.name.empty() ? "" : " '" + model.name + "'") + ": ";
  ValidateTriad(model.gyro, prefix + "gyro.");
  ValidateTriad(model.accel, prefix + "accel.");
}

// ---- Gauss-Markov / random walk ----

double GaussMarkovPhi(double dt_s, double tau_s) {
  CheckDt(dt_s, "GaussMarkovPhi");
  CheckTau(tau_s, "GaussMarkovPhi");
  if (std::isinf(tau_s)) return 1.0;
  return std::exp(-dt_s / tau_s);
}

double GaussMarkovDrivingDensity(double sigma, double tau_s) {
  CheckSigma(sigma, "GaussMarkovDrivingDensity");
  CheckTau(tau_s, "GaussMarkovDrivingDensity");
  if (std::isinf(tau_s)) return 0.0;
  return 2.0 * sigma * sigma / tau_s;
}

double GaussMarkovDiscreteVariance(double sigma, double tau_s, double dt_s) {
  CheckSigma(sigma, "GaussMarkovDiscreteVariance");
  CheckTau(tau_s, "GaussMarkovDiscreteVariance");
  CheckDt(dt_s, "GaussMarkovDiscreteVariance");
  if (std::isinf(tau_s)) return 0.0;
  // sigma^2 (1 - exp(-2 dt / tau)), with expm1 so that dt << tau keeps full precision
  // (it tends to q dt).
  return -sigma * sigma * std::expm1(-2.0 * dt_s / tau_s);
}

double RandomWalkDiscreteVariance(double density, double dt_s) {
  CheckSigma(density, "RandomWalkDiscreteVariance");
  CheckDt(dt_s, "RandomWalkDiscreteVariance");
  return density * density * dt_s;
}

Vec3 GaussMarkovDrivingDensity(const Vec3& sigma, double tau_s) {
  return Vec3(GaussMarkovDrivingDensity(sigma.x(), tau_s),
              GaussMarkovDrivingDensity(sigma.y(), tau_s),
              GaussMarkovDrivingDensity(sigma.z(), tau_s));
}

Vec3 GaussMarkovDiscreteVariance(const Vec3& sigma, double tau_s, double dt_s) {
  return Vec3(GaussMarkovDiscreteVariance(sigma.x(), tau_s, dt_s),
              GaussMarkovDiscreteVariance(sigma.y(), tau_s, dt_s),
              GaussMarkovDiscreteVariance(sigma.z(), tau_s, dt_s));
}

Vec3 RandomWalkDiscreteVariance(const Vec3& density, double dt_s) {
  return Vec3(RandomWalkDiscreteVariance(density.x(), dt_s),
              RandomWalkDiscreteVariance(density.y(), dt_s),
              RandomWalkDiscreteVariance(density.z(), dt_s));
}

Vec3 RevertingShare(const Vec3& gauss_markov_std, const Vec3& initial_std) {
  Vec3 w;
  for (int a = 0; a < 3; ++a) {
    const double s2 = gauss_markov_std(a) * gauss_markov_std(a);
    const double s02 = initial_std(a) * initial_std(a);
    w(a) = s2 > 0.0 ? s2 / std::max(s2, s02) : 0.0;
  }
  return w;
}

BiasTransition BiasStepTransition(const Vec3& gauss_markov_std, const Vec3& initial_std,
                                  const Vec3& random_walk_density, double tau_s, double dt_s) {
  CheckDt(dt_s, "BiasStepTransition");
  CheckTau(tau_s, "BiasStepTransition");
  BiasTransition t;
  const Vec3 w = RevertingShare(gauss_markov_std, initial_std);
  for (int a = 0; a < 3; ++a) {
    const double sigma = gauss_markov_std(a);
    CheckSigma(sigma, "BiasStepTransition");
    double var = RandomWalkDiscreteVariance(random_walk_density(a), dt_s);
    if (std::isfinite(tau_s) && sigma > 0.0) {
      if (w(a) > 0.0) {
        const double x = -w(a) * dt_s / tau_s;
        t.phi(a) = std::exp(x);
        var += -(sigma * sigma / w(a)) * std::expm1(2.0 * x);
      } else {
        var += GaussMarkovDrivingDensity(sigma, tau_s) * dt_s;
      }
    }
    t.variance(a) = var;
  }
  return t;
}

ImuNoise NoiseFromModel(const ImuErrorModel& model) {
  ValidateErrorModel(model, "NoiseFromModel");
  ImuNoise noise;
  noise.arw = model.gyro.white_noise;
  noise.vrw = model.accel.white_noise;
  noise.gyro_bias_std = model.gyro.bias_instability;
  noise.accel_bias_std = model.accel.bias_instability;
  noise.gyro_scale_std = model.gyro.scale_factor_std;
  noise.accel_scale_std = model.accel.scale_factor_std;
  noise.gyro_bias_rw = model.gyro.bias_random_walk;
  noise.accel_bias_rw = model.accel.bias_random_walk;
  const bool gyro_gm = AnyPositive(model.gyro.bias_instability);
  const bool accel_gm = AnyPositive(model.accel.bias_instability);
  if (gyro_gm && accel_gm && model.gyro.bias_corr_time_s != model.accel.bias_corr_time_s) {
    throw Error("NoiseFromModel: ImuNoise holds one bias correlation time, but model '" +
                model.name + "' has gyro " + Num(model.gyro.bias_corr_time_s) + " s and accel " +
                Num(model.accel.bias_corr_time_s) + " s");
  }
  if (gyro_gm) {
    noise.corr_time_s = model.gyro.bias_corr_time_s;
  } else if (accel_gm) {
    noise.corr_time_s = model.accel.bias_corr_time_s;
  }
  return noise;
}

// ---- ImuCorruptor ----

ImuCorruptor::TriadState::TriadState(std::uint64_t seed, std::uint64_t first_stream)
    : white_rng(MixSeed(seed, first_stream)),
      gm_rng(MixSeed(seed, first_stream + 1)),
      rw_rng(MixSeed(seed, first_stream + 2)) {}

ImuCorruptor::ImuCorruptor(const ImuErrorModel& model, std::uint64_t seed, double nominal_dt_s)
    : model_(model), nominal_dt_s_(nominal_dt_s), gyro_(seed, 0), accel_(seed, 3) {
  ValidateErrorModel(model_, "ImuCorruptor");
  if (!std::isfinite(nominal_dt_s) || !(nominal_dt_s > 0.0)) {
    throw Error("ImuCorruptor: nominal interval must be finite and > 0 s, got " +
                Num(nominal_dt_s));
  }
  // Stationary start of the Gauss-Markov part: gm_0 ~ N(0, sigma^2).
  auto start = [](const TriadErrorModel& m, TriadState& state) {
    if (!AnyPositive(m.bias_instability)) return;
    for (int i = 0; i < 3; ++i) state.gm_bias[i] = m.bias_instability[i] * state.gm_rng.Normal();
  };
  start(model_.gyro, gyro_);
  start(model_.accel, accel_);
}

Vec3 ImuCorruptor::ApplyTriad(const TriadErrorModel& m, TriadState& state, const Vec3& x,
                              double dt_s) {
  // In-run bias, stepped at the start of the interval and held over it.
  if (AnyPositive(m.bias_instability)) {
    if (dt_s != state.cached_dt_s) {  // regular data: computed once
      state.cached_dt_s = dt_s;
      state.gm_phi = GaussMarkovPhi(dt_s, m.bias_corr_time_s);
      state.gm_step_std =
          GaussMarkovDiscreteVariance(m.bias_instability, m.bias_corr_time_s, dt_s).cwiseSqrt();
    }
    for (int i = 0; i < 3; ++i) {
      state.gm_bias[i] =
          state.gm_phi * state.gm_bias[i] + state.gm_step_std[i] * state.gm_rng.Normal();
    }
  }
  if (AnyPositive(m.bias_random_walk)) {
    const double sqrt_dt = std::sqrt(dt_s);
    for (int i = 0; i < 3; ++i) {
      state.rw_bias[i] += m.bias_random_walk[i] * sqrt_dt * state.rw_rng.Normal();
    }
  }
  Vec3 white = Vec3::Zero();
  if (AnyPositive(m.white_noise)) {
    const double sqrt_dt = std::sqrt(dt_s);
    for (int i = 0; i < 3; ++i) white[i] = m.white_noise[i] * sqrt_dt * state.white_rng.Normal();
  }

  // a = M x; u = (I + S)(a + k2 o a^2 / dt + (b + b_in) dt + w).
  const Vec3 a = m.misalignment * x;
  const Vec3 inner = a + m.nonlinearity.cwiseProduct(a.cwiseProduct(a)) / dt_s +
                     (m.bias + state.gm_bias + state.rw_bias) * dt_s + white;
  Vec3 u = (Vec3::Ones() + m.scale_factor).cwiseProduct(inner);

  if (m.quantization > 0.0) {
    for (int i = 0; i < 3; ++i) {
      const double v = u[i] + state.quant_residual[i];
      const double q = m.quantization * std::round(v / m.quantization);
      state.quant_residual[i] = v - q;
      u[i] = q;
    }
  }
  return m.output_scale * u;
}

ImuSample ImuCorruptor::Apply(const ImuSample& ideal) {
  if (!SampleFinite(ideal)) {
    throw Error("ImuCorruptor: non-finite ideal sample at t = " + Num(ideal.t_s) + " s");
  }
  double dt_s = nominal_dt_s_;
  if (has_prev_) {
    dt_s = ideal.t_s - t_prev_s_;
    if (!(dt_s > 0.0)) {
      throw Error("ImuCorruptor: timestamps must increase, got " + Num(ideal.t_s) + " s after " +
                  Num(t_prev_s_) + " s");
    }
  }
  ImuSample raw = ideal;
  raw.dtheta_rad = ApplyTriad(model_.gyro, gyro_, ideal.dtheta_rad, dt_s);
  raw.dv_mps = ApplyTriad(model_.accel, accel_, ideal.dv_mps, dt_s);
  t_prev_s_ = ideal.t_s;
  has_prev_ = true;
  return raw;
}

ImuSeries ImuCorruptor::Apply(const ImuSeries& ideal) {
  ImuSeries raw;
  raw.reserve(ideal.size());
  for (const ImuSample& s : ideal) raw.push_back(Apply(s));
  return raw;
}

TriadTrueErrors ImuCorruptor::Truth(const TriadErrorModel& m, const TriadState& state) {
  TriadTrueErrors t;
  t.in_run_bias = state.gm_bias + state.rw_bias;
  t.scale_factor = m.scale_factor;
  t.bias = (Vec3::Ones() + m.scale_factor).cwiseProduct(m.bias + t.in_run_bias);
  return t;
}

TrueErrors ImuCorruptor::CurrentErrors() const {
  TrueErrors e;
  e.t_s = has_prev_ ? t_prev_s_ : 0.0;
  e.gyro = Truth(model_.gyro, gyro_);
  e.accel = Truth(model_.accel, accel_);
  return e;
}

// ---- ImuCompensator ----

ImuCompensator::Triad ImuCompensator::MakeTriad(const TriadErrorModel& cal, const char* which) {
  static const std::string kGyro = "ImuCompensator: calibration gyro.";
  static const std::string kAccel = "ImuCompensator: calibration accel.";
  ValidateTriad(cal, std::strcmp(which, "gyro") == 0 ? kGyro : kAccel);
  Triad t;
  t.bias = cal.bias;
  t.one_plus_scale = Vec3::Ones() + cal.scale_factor;
  t.k2 = cal.nonlinearity;
  t.m_inverse = cal.misalignment.inverse();
  t.output_scale = cal.output_scale;
  return t;
}

ImuCompensator::ImuCompensator(const TriadErrorModel& gyro_cal, const TriadErrorModel& accel_cal,
                               double nominal_dt_s)
    : gyro_(MakeTriad(gyro_cal, "gyro")),
      accel_(MakeTriad(accel_cal, "accel")),
      nominal_dt_s_(nominal_dt_s) {
  if (!std::isfinite(nominal_dt_s) || !(nominal_dt_s > 0.0)) {
    throw Error("ImuCompensator: nominal interval must be finite and > 0 s, got " +
                Num(nominal_dt_s));
  }
}

ImuCompensator::ImuCompensator(const ImuErrorModel& cal, double nominal_dt_s)
    : ImuCompensator(cal.gyro, cal.accel, nominal_dt_s) {}

Vec3 ImuCompensator::Invert(const Triad& t, const Vec3& raw, double dt_s) {
  const Vec3 y = (raw / t.output_scale).cwiseQuotient(t.one_plus_scale) - t.bias * dt_s;
  Vec3 a;
  for (int i = 0; i < 3; ++i) {
    if (t.k2[i] == 0.0) {
      a[i] = y[i];
      continue;
    }
    // (k2 / dt) a^2 + a - y = 0; the root continuous with a = y at k2 = 0, in the form
    // that does not cancel: a = 2 y / (1 + sqrt(1 + 4 c y)), c = k2 / dt.
    const double c = t.k2[i] / dt_s;
    const double disc = 1.0 + 4.0 * c * y[i];
    a[i] = disc > 0.0 ? 2.0 * y[i] / (1.0 + std::sqrt(disc)) : -0.5 / c;
  }
  return t.m_inverse * a;
}

ImuSample ImuCompensator::Compensate(const ImuSample& raw, double dt_s) const {
  if (!SampleFinite(raw)) {
    throw Error("ImuCompensator: non-finite raw sample at t = " + Num(raw.t_s) + " s");
  }
  if (!std::isfinite(dt_s) || !(dt_s > 0.0)) {
    throw Error("ImuCompensator: interval must be finite and > 0 s, got " + Num(dt_s) +
                " at t = " + Num(raw.t_s) + " s");
  }
  ImuSample out = raw;
  out.dtheta_rad = Invert(gyro_, raw.dtheta_rad, dt_s);
  out.dv_mps = Invert(accel_, raw.dv_mps, dt_s);
  return out;
}

ImuSample ImuCompensator::Compensate(const ImuSample& raw) {
  double dt_s = nominal_dt_s_;
  if (has_prev_) {
    dt_s = raw.t_s - t_prev_s_;
    if (!(dt_s > 0.0)) {
      throw Error("ImuCompensator: timestamps must increase, got " + Num(raw.t_s) + " s after " +
                  Num(t_prev_s_) + " s");
    }
  }
  ImuSample out = Compensate(raw, dt_s);
  t_prev_s_ = raw.t_s;
  has_prev_ = true;
  return out;
}

ImuSeries ImuCompensator::Compensate(const ImuSeries& raw) {
  ImuSeries out;
  out.reserve(raw.size());
  for (const ImuSample& s : raw) out.push_back(Compensate(s));
  return out;
}

ImuSample Compensate(const ImuSample& raw, double dt_s, const TriadErrorModel& gyro_cal,
                     const TriadErrorModel& accel_cal) {
  return ImuCompensator(gyro_cal, accel_cal, dt_s > 0.0 ? dt_s : 1.0).Compensate(raw, dt_s);
}

ImuSample Compensate(const ImuSample& raw, double dt_s, const ImuErrorModel& cal) {
  return Compensate(raw, dt_s, cal.gyro, cal.accel);
}

}  // namespace memsgins::imu
