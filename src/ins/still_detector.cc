#include "memsgins/ins/still_detector.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/math/statistics.h"

namespace memsgins::ins {
namespace {

constexpr double kStandardGravityMps2 = 9.80665;
constexpr double kInf = std::numeric_limits<double>::infinity();

void ValidateOptions(const StillDetectorOptions& o) {
  auto nonneg = [](double x) { return std::isfinite(x) && x >= 0.0; };
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(o.window_s) || !positive(o.block_s)) {
    throw Error("still detector: window_s and block_s must be positive");
  }
  if (!(o.false_alarm_probability > 0.0 && o.false_alarm_probability < 1.0)) {
    throw Error("still detector: false_alarm_probability must be in (0, 1)");
  }
  if (!nonneg(o.vibration_accel_mps2) || !nonneg(o.vibration_gyro_rad_per_s) ||
      !positive(o.vibration_min_hz) || !nonneg(o.min_still_s) || !nonneg(o.max_dropout_s) ||
      !nonneg(o.max_velocity_change_mps) || !nonneg(o.gravity_tolerance_mps2) ||
      !nonneg(o.max_still_odometer_mps) || !(o.max_speed_mps >= 0.0) ||
      !o.gyro_bias_rad_per_s.allFinite() || !o.accel_bias_mps2.allFinite()) {
    throw Error(
        "still detector: allowances, durations, speeds and the biases must be finite and "
        "non-negative (vibration_min_hz positive)");
  }
  if (o.llh && !o.llh->allFinite()) throw Error("still detector: llh is not finite");
  for (std::size_t k = 0; k < o.reference_speed.size(); ++k) {
    const ReferenceSpeed& r = o.reference_speed[k];
    if (!std::isfinite(r.t_s) || !nonneg(r.speed_mps) || !nonneg(r.std_mps) ||
        (k > 0 && r.t_s < o.reference_speed[k - 1].t_s)) {
      throw Error("still detector: reference speeds must be finite, non-negative and sorted "
                  "by time (entry " + std::to_string(k) + ")");
    }
  }
}

void ValidateNoise(const imu::ImuNoise& n) {
  const bool ok = n.arw.allFinite() && n.vrw.allFinite() && (n.arw.array() >= 0.0).all() &&
                  (n.vrw.array() >= 0.0).all() && n.gyro_bias_std.allFinite() &&
                  n.accel_bias_std.allFinite() && (n.gyro_bias_std.array() >= 0.0).all() &&
                  (n.accel_bias_std.array() >= 0.0).all();
  if (!ok) throw Error("still detector: ARW, VRW and bias std must be finite and non-negative");
}

// The Hann window's spectral envelope 1 / (pi x |x^2 - 1|) at x = f T, capped at 1.
double HannLeak(double x) {
  if (x <= 1.5) return 1.0;
  return std::min(1.0, 1.0 / (math::kPi * x * (x * x - 1.0)));
}

// Per-record rates and the per-block quantities of the two tests (header comment).
class Statistic {
 public:
  Statistic(const imu::ImuSeries& imu, std::size_t begin, std::size_t end,
            const imu::ImuNoise& noise, const StillDetectorOptions& o)
      : o_(o) {
    ValidateOptions(o);
    ValidateNoise(noise);
    if (!(end <= imu.size() && begin + 2 <= end)) {
      throw Error("still detector: needs at least 2 records in [" + std::to_string(begin) + ", " +
                  std::to_string(end) + ") of " + std::to_string(imu.size()));
    }
    g_ = o.llh ? earth::GravityMagnitude(o.llh->x(), o.llh->z()) : kStandardGravityMps2;
    dg2_ = o.llh ? 0.0 : o.gravity_tolerance_mps2 * o.gravity_tolerance_mps2;
    const double om = earth::EarthRateRadPerS();
    om2_ = om * om;
    ba2_ = noise.accel_bias_std.cwiseAbs2();
    bg2_ = noise.gyro_bias_std.cwiseAbs2();
    vrw2_ = noise.vrw.cwiseAbs2();
    arw2_ = noise.arw.cwiseAbs2();
    const std::size_t n = end - begin;
    f_.reserve(n);
    w_.reserve(n);
    dt_.reserve(n);
    veto_.assign(n, 0);
    std::size_t ref = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const imu::ImuSample& s = imu[k];
      if (!std::isfinite(s.t_s) || !s.dtheta_rad.allFinite() || !s.dv_mps.allFinite() ||
          !std::isfinite(s.odometer_mps)) {
        throw Error("still detector: IMU record " + std::to_string(k) + " is not finite");
      }
      const double dt = k > 0 ? s.t_s - imu[k - 1].t_s : imu[1].t_s - imu[0].t_s;
      if (!(dt > 0.0)) {
        throw Error("still detector: IMU times do not increase at record " +
                    std::to_string(k > 0 ? k : 1));
      }
      f_.push_back(s.dv_mps / dt - o.accel_bias_mps2);
      w_.push_back(s.dtheta_rad / dt - o.gyro_bias_rad_per_s);
      dt_.push_back(dt);
      bool veto = o.use_odometer && std::abs(s.odometer_mps) > o.max_still_odometer_mps;
      const std::vector<ReferenceSpeed>& rs = o.reference_speed;
      while (ref + 1 < rs.size() && rs[ref + 1].t_s <= s.t_s) ++ref;
      if (!rs.empty() && rs[ref].t_s <= s.t_s + 1e-9 &&
          rs[ref].speed_mps > o.max_speed_mps + 3.0 * rs[ref].std_mps) {
        veto = true;
      }
      veto_[k - begin] = veto ? 1 : 0;
    }
    const Vec3 a2 = Vec3::Constant(o.vibration_accel_mps2 * o.vibration_accel_mps2);
    const Vec3 g2 = Vec3::Constant(o.vibration_gyro_rad_per_s * o.vibration_gyro_rad_per_s);
    for (std::size_t k = 0; k < n; ++k) {
      if (!((vrw2_ / dt_[k] + a2).minCoeff() > 0.0 && (arw2_ / dt_[k] + g2).minCoeff() > 0.0)) {
        throw Error("still detector: zero noise and zero allowances leave no variance");
      }
    }
  }

  std::size_t size() const { return f_.size(); }
  const Vec3& specific_force(std::size_t i) const { return f_[i]; }
  // The Hann-weighted mean specific force of the block of records [j, j + B) (PrepareBlocks).
  const Vec3& block_specific_force(std::size_t j) const { return blocks_[j].f; }
  std::size_t num_block_starts() const { return blocks_.size(); }
  int block_samples() const { return B_; }
  double dt(std::size_t i) const { return dt_[i]; }
  const std::vector<double>& dts() const { return dt_; }
  bool veto(std::size_t i) const { return veto_[i] != 0; }
  double gravity() const { return g_; }

  // Blocks of B records starting at every record [0, n - B] (B >= 1).
  void PrepareBlocks(int B) {
    B_ = B;
    const std::size_t n = size();
    const std::size_t nb = n >= static_cast<std::size_t>(B) ? n - B + 1 : 0;
    blocks_.resize(nb);
    std::vector<double> h(B);
    for (int k = 0; k < B; ++k) {
      const double s = std::sin(math::kPi * (k + 0.5) / B);
      h[k] = s * s;
    }
    const double A2 = o_.vibration_accel_mps2 * o_.vibration_accel_mps2;
    const double G2 = o_.vibration_gyro_rad_per_s * o_.vibration_gyro_rad_per_s;
    for (std::size_t j = 0; j < nb; ++j) {
      Block& b = blocks_[j];
      double sh = 0.0, sh2dt = 0.0;
      Vec3 hf = Vec3::Zero(), hw = Vec3::Zero();
      Vec3 pw_a = Vec3::Zero(), pw_g = Vec3::Zero(), pf = Vec3::Zero(), pwv = Vec3::Zero();
      Vec3 pf2 = Vec3::Zero(), pw2 = Vec3::Zero();
      for (int k = 0; k < B; ++k) {
        const std::size_t i = j + k;
        const double dt = dt_[i];
        const double hk = h[k];
        sh += hk * dt;
        sh2dt += hk * hk * dt;
        hf += hk * dt * f_[i];
        hw += hk * dt * w_[i];
        // Plain weighted block sums for the variance test.
        const Vec3 wa = (vrw2_ / dt + Vec3::Constant(A2)).cwiseInverse();
        const Vec3 wg = (arw2_ / dt + Vec3::Constant(G2)).cwiseInverse();
        const Vec3 df = f_[i] - f_[j], dw = w_[i] - w_[j];  // about the first record: exact
        pw_a += wa;
        pw_g += wg;
        pf += wa.cwiseProduct(df);
        pwv += wg.cwiseProduct(dw);
        pf2 += wa.cwiseProduct(df.cwiseAbs2());
        pw2 += wg.cwiseProduct(dw.cwiseAbs2());
      }
      b.f = hf / sh;
      b.w = hw / sh;
      const double var_factor = sh2dt / (sh * sh);
      b.sa2 = vrw2_ * var_factor;
      b.sg2 = arw2_ * var_factor;
      // sum w (x - xbar)^2 = sum w x^2 - (sum w x)^2 / sum w, per axis.
      b.v = (pf2 - pf.cwiseAbs2().cwiseQuotient(pw_a)).sum() +
            (pw2 - pwv.cwiseAbs2().cwiseQuotient(pw_g)).sum();
      b.v = std::max(b.v, 0.0);
    }
    // The leak at the nominal block length (the same for every window of a record).
    const double leak = HannLeak(o_.vibration_min_hz * o_.block_s);
    leak_a2_ = A2 * leak * leak;
    leak_g2_ = G2 * leak * leak;
  }

  struct Window {
    double S = 0.0, V = 0.0;
    int M = 0;
  };
  // The window of M blocks starting at record s (blocks s, s + B, ...).
  Window Evaluate(std::size_t s, int M) const {
    Window out;
    out.M = M;
    Vec3 fm = Vec3::Zero(), wm = Vec3::Zero(), sa2m = Vec3::Zero(), sg2m = Vec3::Zero();
    for (int m = 0; m < M; ++m) {
      const Block& b = blocks_[s + static_cast<std::size_t>(m) * B_];
      fm += b.f;
      wm += b.w;
      sa2m += b.sa2;
      sg2m += b.sg2;
      out.V += b.v;
    }
    fm /= M;
    wm /= M;
    sa2m = sa2m / M + Vec3::Constant(leak_a2_);
    sg2m = sg2m / M + Vec3::Constant(leak_g2_);
    double S = 0.0;
    for (int m = 0; m < M; ++m) {
      const Block& b = blocks_[s + static_cast<std::size_t>(m) * B_];
      const Vec3 sa2 = b.sa2 + Vec3::Constant(leak_a2_);
      const Vec3 sg2 = b.sg2 + Vec3::Constant(leak_g2_);
      S += (b.f - fm).cwiseAbs2().cwiseQuotient(sa2).sum();
      S += (b.w - wm).cwiseAbs2().cwiseQuotient(sg2).sum();
    }
    const double norm = fm.norm();
    const Vec3 u = norm > 0.0 ? Vec3(fm / norm) : Vec3(0.0, 0.0, -1.0);
    const Vec3 u2 = u.cwiseAbs2();
    const double mag_var = u2.dot(sa2m) / M + u2.dot(ba2_) + dg2_;
    S += (norm - g_) * (norm - g_) / mag_var;
    S += wm.cwiseAbs2().cwiseQuotient(sg2m / M + bg2_ + Vec3::Constant(om2_)).sum();
    out.S = S;
    return out;
  }

  static double Threshold(int M, double p) {
    return math::ChiSquareQuantile(1.0 - p, 6.0 * M - 2.0);
  }
  static double VarianceThreshold(int M, int B, double p) {
    if (B <= 1) return kInf;
    return math::ChiSquareQuantile(1.0 - p, 6.0 * M * (B - 1));
  }

 private:
  struct Block {
    Vec3 f, w;      // Hann-weighted means
    Vec3 sa2, sg2;  // their white-noise variances
    double v = 0.0; // within-block weighted spread (variance test)
  };
  const StillDetectorOptions& o_;
  double g_ = kStandardGravityMps2;
  double dg2_ = 0.0, om2_ = 0.0;
  Vec3 ba2_, bg2_, vrw2_, arw2_;
  std::vector<Vec3> f_, w_;
  std::vector<double> dt_;
  std::vector<char> veto_;
  int B_ = 1;
  std::vector<Block> blocks_;
  double leak_a2_ = 0.0, leak_g2_ = 0.0;
};

double MedianDt(const std::vector<double>& dts) {
  std::vector<double> sorted = dts;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  return sorted[sorted.size() / 2];
}

int BlockSamples(const StillDetectorOptions& o, double dt_med) {
  return static_cast<int>(std::max<double>(2.0, std::lround(o.block_s / dt_med)));
}

}  // namespace

StillTest TestStillWindow(const imu::ImuSeries& imu, std::size_t begin, std::size_t end,
                          const imu::ImuNoise& noise, const StillDetectorOptions& opts) {
  Statistic stat(imu, begin, end, noise, opts);
  const int B = BlockSamples(opts, MedianDt(stat.dts()));
  const int M = static_cast<int>(stat.size() / static_cast<std::size_t>(B));
  if (M < 1) {
    throw Error("still detector: a window needs at least one block of " + std::to_string(B) +
                " records, got " + std::to_string(stat.size()));
  }
  stat.PrepareBlocks(B);
  const Statistic::Window w = stat.Evaluate(0, M);
  StillTest t;
  t.num_samples = M * B;
  t.num_blocks = M;
  t.statistic = w.S;
  t.threshold = Statistic::Threshold(M, opts.false_alarm_probability);
  t.variance_statistic = w.V;
  t.variance_threshold = Statistic::VarianceThreshold(M, B, opts.false_alarm_probability);
  for (std::size_t k = 0; k < static_cast<std::size_t>(M * B); ++k) {
    t.vetoed = t.vetoed || stat.veto(k);
  }
  t.still = t.statistic <= t.threshold && t.variance_statistic <= t.variance_threshold &&
            !t.vetoed;
  return t;
}

StillDetection DetectStill(const imu::ImuSeries& imu, const imu::ImuNoise& noise,
                           const StillDetectorOptions& opts, std::size_t begin, std::size_t end) {
  end = std::min(end, imu.size());
  Statistic stat(imu, begin, end, noise, opts);
  const std::size_t n = stat.size();
  StillDetection d;
  d.first_index = begin;
  d.gravity_mps2 = stat.gravity();

  // B from the median interval; W = M B, at most the whole range.
  const int B = std::min<int>(BlockSamples(opts, MedianDt(stat.dts())), static_cast<int>(n));
  const int M_full = static_cast<int>(std::max<double>(1.0, std::lround(opts.window_s / opts.block_s)));
  const int M = std::max(1, std::min<int>(M_full, static_cast<int>(n / B)));
  const int W = M * B;
  d.window_samples = W;
  d.block_samples = B;
  d.threshold = Statistic::Threshold(M, opts.false_alarm_probability);
  d.variance_threshold = Statistic::VarianceThreshold(M, B, opts.false_alarm_probability);
  stat.PrepareBlocks(B);

  d.statistic.resize(n);
  d.variance_statistic.resize(n);
  d.raw_still.resize(n);
  d.vetoed.resize(n);
  // Vetoes inside each centred window, counted with a running sum.
  std::vector<int> veto_prefix(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    veto_prefix[k + 1] = veto_prefix[k] + (stat.veto(k) ? 1 : 0);
    d.vetoed[k] = stat.veto(k) ? 1 : 0;
  }
  const std::size_t half = static_cast<std::size_t>(W / 2);
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t start =
        std::min(c >= half ? c - half : std::size_t{0}, n - static_cast<std::size_t>(W));
    const Statistic::Window w = stat.Evaluate(start, M);
    d.statistic[c] = w.S;
    d.variance_statistic[c] = w.V;
    const bool vetoed = veto_prefix[start + W] - veto_prefix[start] > 0;
    d.raw_still[c] = (w.S <= d.threshold && w.V <= d.variance_threshold && !vetoed) ? 1 : 0;
  }

  // Hysteresis: fill short moving gaps between still runs, check the runs' velocity, then
  // drop short still runs. Durations run from the start of a run's first interval to its
  // last record.
  const std::vector<double>& dts = stat.dts();
  auto t_of = [&](std::size_t i) { return imu[begin + i].t_s; };
  auto run_duration = [&](std::size_t a, std::size_t b) {  // records [a, b)
    return t_of(b - 1) - t_of(a) + dts[a];
  };
  d.still = d.raw_still;
  std::vector<char>& s = d.still;
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a;
    while (b < n && s[b] == s[a]) ++b;
    if (!s[a] && a > 0 && b < n && run_duration(a, b) < opts.max_dropout_s &&
        veto_prefix[b] - veto_prefix[a] == 0) {
      std::fill(s.begin() + a, s.begin() + b, 1);
    }
    a = b;
  }
  if (opts.max_velocity_change_mps > 0.0) {
    // Velocity check (header): a run is cut where the velocity relative to its middle leaves
    // the limit, and the parts cut off are checked again; of the pieces of one run only the
    // longest stays still (two pieces separated by a velocity change cannot both be at rest).
    const double limit = opts.max_velocity_change_mps;
    // The piece of [a, b) around its middle that passes the check: [*new_a, *new_b). The
    // reference f_0 is the median (per axis) of the block means over the central half: a
    // start or stop reaching into it shifts a median far less than a mean.
    const std::size_t Bs = static_cast<std::size_t>(stat.block_samples());
    auto check = [&](std::size_t a, std::size_t b, std::size_t* new_a, std::size_t* new_b) {
      const double t0 = t_of(a) - dts[a], t1 = t_of(b - 1), len = t1 - t0;
      std::size_t mid = a;
      for (std::size_t k = a; k < b; ++k) {
        if (t_of(k) - t0 <= 0.5 * len) mid = k;
      }
      std::vector<double> fx, fy, fz;
      for (std::size_t j = a; j + Bs <= b && j < stat.num_block_starts(); j += Bs) {
        const double tj = t_of(j);
        if (tj - t0 >= 0.25 * len && t1 - t_of(j + Bs - 1) >= 0.25 * len) {
          const Vec3& f = stat.block_specific_force(j);
          fx.push_back(f.x());
          fy.push_back(f.y());
          fz.push_back(f.z());
        }
      }
      Vec3 f_mean = stat.specific_force(mid);
      if (!fx.empty()) {
        auto median = [](std::vector<double>& v) {
          std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
          return v[v.size() / 2];
        };
        f_mean = Vec3(median(fx), median(fy), median(fz));
      }
      *new_b = b;
      *new_a = a;
      Vec3 dv = Vec3::Zero();
      for (std::size_t k = mid + 1; k < b; ++k) {
        dv += (stat.specific_force(k) - f_mean) * dts[k];
        if (dv.norm() > limit) {
          *new_b = k;
          break;
        }
      }
      dv.setZero();
      for (std::size_t k = mid + 1; k-- > a;) {
        dv += (stat.specific_force(k) - f_mean) * dts[k];
        if (dv.norm() > limit) {
          *new_a = k + 1;
          break;
        }
      }
    };
    for (std::size_t a = 0; a < n;) {
      std::size_t b = a;
      while (b < n && s[b] == s[a]) ++b;
      if (s[a]) {
        std::vector<std::pair<std::size_t, std::size_t>> todo = {{a, b}}, pieces;
        while (!todo.empty()) {
          const auto [pa, pb] = todo.back();
          todo.pop_back();
          std::size_t na, nb;
          check(pa, pb, &na, &nb);
          pieces.emplace_back(na, nb);
          // The record where the check failed is moving; what lies beyond it is checked
          // again when it can still make a still run.
          if (na > pa + 1 && run_duration(pa, na - 1) >= opts.min_still_s) {
            todo.emplace_back(pa, na - 1);
          }
          if (nb + 1 < pb && run_duration(nb + 1, pb) >= opts.min_still_s) {
            todo.emplace_back(nb + 1, pb);
          }
        }
        std::size_t best = 0;
        double best_len = -1.0;
        for (std::size_t p = 0; p < pieces.size(); ++p) {
          const double len =
              pieces[p].second > pieces[p].first ? run_duration(pieces[p].first, pieces[p].second)
                                                 : 0.0;
          if (len > best_len) {
            best_len = len;
            best = p;
          }
        }
        std::fill(s.begin() + a, s.begin() + b, 0);
        std::fill(s.begin() + pieces[best].first, s.begin() + pieces[best].second, 1);
      }
      a = b;
    }
  }
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a;
    while (b < n && s[b] == s[a]) ++b;
    if (s[a] && run_duration(a, b) < opts.min_still_s) std::fill(s.begin() + a, s.begin() + b, 0);
    a = b;
  }
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a;
    while (b < n && s[b] == s[a]) ++b;
    if (s[a]) {
      StillInterval iv;
      iv.begin = begin + a;
      iv.end = begin + b;
      iv.t_start_s = t_of(a) - dts[a];
      iv.t_end_s = t_of(b - 1);
      d.intervals.push_back(iv);
    }
    a = b;
  }
  return d;
}

bool InStillInterval(const std::vector<StillInterval>& intervals, double t_s, std::size_t* which) {
  // The last interval starting at or before t.
  const auto it =
      std::upper_bound(intervals.begin(), intervals.end(), t_s,
                       [](double t, const StillInterval& iv) { return t < iv.t_start_s; });
  if (it == intervals.begin()) return false;
  const auto prev = it - 1;
  if (t_s > prev->t_end_s) return false;
  if (which != nullptr) *which = static_cast<std::size_t>(prev - intervals.begin());
  return true;
}

double TotalStillDuration(const std::vector<StillInterval>& intervals) {
  double total = 0.0;
  for (const StillInterval& iv : intervals) total += iv.t_end_s - iv.t_start_s;
  return total;
}

}  // namespace memsgins::ins
