// The still detector (ins/still_detector.h) on synthetic IMU records:
//  - white noise only: the low-frequency GLRT statistic S is chi-square with 6 M - 2 degrees
//    of freedom and the variance statistic V with 6 M (B - 1), their exceedance rates match
//    the configured false-alarm probability (over many windows, three window layouts);
//  - the sliding per-record statistics equal a direct evaluation of the same window, at
//    random records of a record with motion, irregular sampling included;
//  - a drive (still, idling engine, crawl at 1 m/s, driving, idling) at two rates and two
//    noise grades: still and idling are found still, crawl and driving are not, the interval
//    edges within a window of the true ones;
//  - engine vibration up to the allowance (sinusoids at 12-40 Hz, and band-limited random
//    vibration) is still; twice the allowance, or road-induced body motion at 1-3 Hz far
//    below the allowance, is not; a smooth start that the window test alone would miss is
//    caught by the thresholds from the noise (not an allowance);
//  - hysteresis and the velocity check: a gentle start and stop end the runs, the static part
//    before a smooth start is kept (the longest piece of a run), a 0.3 s pause while driving
//    is not a still interval, a 2 s stop is; noise dropouts inside a long still period are
//    filled;
//  - a perfectly smooth crawl looks still to any IMU test (documented) and is caught by the
//    odometer veto and by the reference-speed veto;
//  - ranges, InStillInterval, TotalStillDuration, and bad input throwing memsgins::Error.
#include "memsgins/ins/still_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/math/statistics.h"

namespace memsgins::ins {
namespace {

using imu::ImuSample;
using imu::ImuSeries;
using math::kDegToRad;
using math::kPi;

constexpr double kG = 9.80665;  // the detector's default gravity (no llh)

// Body rates at time t: angular rate [rad/s], specific force [m/s^2], wheel speed [m/s].
struct Rates {
  Vec3 w = Vec3::Zero();
  Vec3 f = Vec3::Zero();
  double odometer = 0.0;
};
using Profile = std::function<Rates(double)>;

// Records at rate_hz from t0 over duration_s, increments = rate at mid-interval times dt,
// plus white noise of the given densities (variance density^2 dt per increment).
ImuSeries Synthesize(const Profile& profile, double rate_hz, double duration_s,
                     const imu::ImuNoise& noise, unsigned seed, double t0 = 100.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double dt = 1.0 / rate_hz;
  const int n = static_cast<int>(std::lround(duration_s * rate_hz));
  ImuSeries out;
  out.reserve(n);
  for (int k = 1; k <= n; ++k) {
    const double t = t0 + k * dt;
    const Rates r = profile(t - 0.5 * dt);
    ImuSample s;
    s.t_s = t;
    s.dtheta_rad = r.w * dt;
    s.dv_mps = r.f * dt;
    s.odometer_mps = r.odometer;
    for (int i = 0; i < 3; ++i) {
      s.dtheta_rad[i] += noise.arw[i] * std::sqrt(dt) * n01(rng);
      s.dv_mps[i] += noise.vrw[i] * std::sqrt(dt) * n01(rng);
    }
    out.push_back(s);
  }
  return out;
}

// A still body at attitude rpy: f = -R_bn (0, 0, g), w = R_bn omega_ie^n (latitude 0.6 rad).
Rates StillRates(const Vec3& rpy) {
  const math::Mat3 R_bn = math::DcmFromEuler(rpy).transpose();
  Rates r;
  r.f = -R_bn * Vec3(0.0, 0.0, kG);
  r.w = R_bn * earth::EarthRateNed(0.6);
  return r;
}

imu::ImuNoise Grade(const std::string& name) {
  imu::ImuNoise n;
  if (name == "industrial") {  // ADIS16465 class (imu/presets.cc)
    n.arw = Vec3::Constant(0.15 * kDegToRad / 60.0);
    n.vrw = Vec3::Constant(0.012 / 60.0);
    n.gyro_bias_std = Vec3::Constant(2.0 * kDegToRad / 3600.0);
    n.accel_bias_std = Vec3::Constant(3.6e-6 * kG);
  } else {  // consumer, ICM-20602 class
    n.arw = Vec3::Constant(0.004 * kDegToRad);
    n.vrw = Vec3::Constant(100e-6 * kG);
    n.gyro_bias_std = Vec3::Constant(10.0 * kDegToRad / 3600.0);
    n.accel_bias_std = Vec3::Constant(50e-6 * kG);
  }
  return n;
}

// An idling engine: vibration at 25 and 33 Hz, mostly vertical, ~0.15 m/s^2 and 0.1 deg/s.
Rates IdleVibration(double t) {
  Rates v;
  const double a = std::sin(2.0 * kPi * 25.0 * t), b = std::sin(2.0 * kPi * 33.0 * t + 0.7);
  v.f = Vec3(0.06 * a + 0.03 * b, 0.04 * b, 0.15 * a + 0.08 * b);
  v.w = Vec3(0.0015 * b, 0.002 * a, 0.0008 * a);
  return v;
}

// Crawling at 1 m/s on an ordinary road: speed wobble of 0.1 m/s^2, the body pitching and
// rolling on the suspension over road unevenness (~0.1 deg at 1-3 Hz, i.e. rates of
// ~0.5-1 deg/s), vertical bumps of ~0.3 m/s^2 and a gentle curve (0.3 deg/s), engine running.
Rates CrawlRates(double t, const Vec3& rpy0) {
  const double s = 2.0 * kPi;
  const double pitch =
      0.1 * kDegToRad * (std::sin(s * 1.3 * t) + 0.6 * std::sin(s * 2.1 * t + 1.0));
  const double roll =
      0.07 * kDegToRad * (std::sin(s * 1.7 * t + 0.4) + 0.7 * std::sin(s * 2.6 * t));
  const double pitch_rate =
      0.1 * kDegToRad * s * (1.3 * std::cos(s * 1.3 * t) + 0.6 * 2.1 * std::cos(s * 2.1 * t + 1.0));
  const double roll_rate = 0.07 * kDegToRad * s *
                           (1.7 * std::cos(s * 1.7 * t + 0.4) + 0.7 * 2.6 * std::cos(s * 2.6 * t));
  const double yaw_rate = 0.3 * kDegToRad;
  Rates r = StillRates(rpy0 + Vec3(roll, pitch, 0.0));
  r.w += Vec3(roll_rate, pitch_rate, yaw_rate);
  // Body-frame acceleration: wobble along x, centripetal along y (v * yaw rate), bumps along z.
  r.f += Vec3(0.1 * std::sin(s * 0.5 * t), 1.0 * yaw_rate,
              0.3 * std::sin(s * 2.9 * t) + 0.15 * std::sin(s * 4.3 * t + 2.0));
  const Rates v = IdleVibration(t);
  r.f += v.f;
  r.w += v.w;
  r.odometer = 1.0;
  return r;
}

// Ordinary driving: 1 m/s^2 accelerations, turning at up to 6 deg/s, road vibration.
Rates DriveRates(double t, const Vec3& rpy0) {
  Rates r = CrawlRates(t, rpy0);
  const double s = 2.0 * kPi;
  r.f += Vec3(1.0 * std::sin(s * 0.07 * t), 10.0 * 0.1 * std::sin(s * 0.05 * t), 0.0);
  r.w.z() += 0.1 * std::sin(s * 0.05 * t);
  r.odometer = 10.0;
  return r;
}

TEST(StillDetector, WhiteNoiseStatisticsAreChiSquare) {
  // No allowances, gravity known, no bias, and a gyro noise that makes the Earth-rate
  // allowance negligible: S ~ chi-square(6 M - 2), V ~ chi-square(6 M (B - 1)).
  imu::ImuNoise noise;
  noise.arw = Vec3::Constant(1e-2);
  noise.vrw = Vec3::Constant(2e-3);
  StillDetectorOptions o;
  o.vibration_accel_mps2 = 0.0;
  o.vibration_gyro_rad_per_s = 0.0;
  o.gravity_tolerance_mps2 = 0.0;
  o.llh = Vec3(0.6, 0.0, 0.0);
  o.false_alarm_probability = 0.02;
  const double g = earth::GravityMagnitude(0.6, 0.0);
  const Vec3 rpy(0.04, -0.07, 1.0);
  const math::Mat3 R_bn = math::DcmFromEuler(rpy).transpose();
  const Profile still = [&](double) {
    Rates r;
    r.f = -R_bn * Vec3(0.0, 0.0, g);
    return r;
  };
  struct Layout {
    double block_s;
    int M;
  };
  for (const Layout lay : {Layout{0.25, 4}, Layout{0.1, 2}, Layout{0.2, 1}}) {
    o.block_s = lay.block_s;
    const int B = static_cast<int>(std::lround(lay.block_s * 100.0));
    const int W = lay.M * B;
    const int windows = 2000;
    const ImuSeries imu = Synthesize(still, 100.0, windows * W / 100.0, noise, 7 + W);
    double sum_s = 0.0, sum_v = 0.0;
    int exceed_s = 0, exceed_v = 0;
    StillTest t;
    for (int k = 0; k < windows; ++k) {
      t = TestStillWindow(imu, k * W, (k + 1) * W, noise, o);
      ASSERT_EQ(t.num_samples, W);
      ASSERT_EQ(t.num_blocks, lay.M);
      sum_s += t.statistic;
      sum_v += t.variance_statistic;
      exceed_s += t.statistic > t.threshold ? 1 : 0;
      exceed_v += t.variance_statistic > t.variance_threshold ? 1 : 0;
    }
    const double dof_s = 6.0 * lay.M - 2.0, dof_v = 6.0 * lay.M * (B - 1);
    const double ps = static_cast<double>(exceed_s) / windows;
    const double pv = static_cast<double>(exceed_v) / windows;
    std::printf("M %d B %d: mean S %.2f (dof %.0f), mean V %.1f (dof %.0f), exceedance %.4f / "
                "%.4f (target 0.02)\n",
                lay.M, B, sum_s / windows, dof_s, sum_v / windows, dof_v, ps, pv);
    EXPECT_NEAR(t.threshold, math::ChiSquareQuantile(0.98, dof_s), 1e-6 * dof_s);
    EXPECT_NEAR(t.variance_threshold, math::ChiSquareQuantile(0.98, dof_v), 1e-6 * dof_v);
    EXPECT_NEAR(sum_s / windows, dof_s, 4.0 * std::sqrt(2.0 * dof_s / windows));
    EXPECT_NEAR(sum_v / windows, dof_v, 4.0 * std::sqrt(2.0 * dof_v / windows));
    const double sd = std::sqrt(0.02 * 0.98 / windows);
    EXPECT_NEAR(ps, 0.02, 4.0 * sd);
    EXPECT_NEAR(pv, 0.02, 4.0 * sd);
  }
}

TEST(StillDetector, SlidingStatisticEqualsTheDirectWindow) {
  std::mt19937 rng(3);
  const imu::ImuNoise noise = Grade("consumer");
  const Vec3 rpy(0.1, 0.2, -2.0);
  // Still, then driving, with irregular sampling (jittered record times).
  const Profile p = [&](double t) { return t < 110.0 ? StillRates(rpy) : DriveRates(t, rpy); };
  ImuSeries imu = Synthesize(p, 200.0, 20.0, noise, 5);
  std::uniform_real_distribution<double> jitter(-0.5e-3, 0.5e-3);
  for (auto& s : imu) s.t_s += jitter(rng);
  StillDetectorOptions o;
  o.window_s = 0.6;
  o.block_s = 0.1;
  const StillDetection d = DetectStill(imu, noise, o);
  const int W = d.window_samples;
  EXPECT_EQ(d.block_samples, 20);
  EXPECT_EQ(W, 120);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(imu.size()) - 1);
  for (int trial = 0; trial < 300; ++trial) {
    const int c = trial < 2 ? (trial == 0 ? 0 : static_cast<int>(imu.size()) - 1) : pick(rng);
    const int start = std::clamp(c - W / 2, 0, static_cast<int>(imu.size()) - W);
    const StillTest t = TestStillWindow(imu, start, start + W, noise, o);
    // Record `start` of the direct window takes its interval from its predecessor (as in the
    // full run) except at record 0.
    EXPECT_NEAR(d.statistic[c], t.statistic, 1e-9 * std::max(1.0, t.statistic)) << c;
    EXPECT_NEAR(d.variance_statistic[c], t.variance_statistic,
                1e-9 * std::max(1.0, t.variance_statistic))
        << c;
    EXPECT_EQ(d.raw_still[c] != 0, t.still) << c;
  }
}

struct DriveCase {
  double rate_hz;
  const char* grade;
};
class StillDetectorDrive : public ::testing::TestWithParam<DriveCase> {};

TEST_P(StillDetectorDrive, StillAndIdlingAreStillCrawlAndDrivingAreNot) {
  const DriveCase c = GetParam();
  const imu::ImuNoise noise = Grade(c.grade);
  const Vec3 rpy(1.5 * kDegToRad, -2.0 * kDegToRad, 0.7);
  const double t0 = 100.0;
  // 0-10 s engine off, 10-20 idling, 20-30 crawling at 1 m/s, 30-40 driving, 40-50 idling.
  const Profile p = [&](double t) {
    const double rel = t - t0;
    Rates r = StillRates(rpy);
    if (rel >= 10.0 && rel < 20.0) {
      const Rates v = IdleVibration(t);
      r.f += v.f;
      r.w += v.w;
    } else if (rel >= 20.0 && rel < 30.0) {
      r = CrawlRates(t, rpy);
    } else if (rel >= 30.0 && rel < 40.0) {
      r = DriveRates(t, rpy);
    } else if (rel >= 40.0) {
      const Rates v = IdleVibration(t);
      r.f += v.f;
      r.w += v.w;
    }
    return r;
  };
  const ImuSeries imu = Synthesize(p, c.rate_hz, 50.0, noise, 11, t0);
  const StillDetection d = DetectStill(imu, noise);
  std::printf("%s %.0f Hz: W %d, B %d, gamma %.1f / %.1f, %zu intervals:", c.grade, c.rate_hz,
              d.window_samples, d.block_samples, d.threshold, d.variance_threshold,
              d.intervals.size());
  for (const auto& iv : d.intervals)
    std::printf(" [%.2f, %.2f]", iv.t_start_s - t0, iv.t_end_s - t0);
  std::printf("\n");
  ASSERT_EQ(d.intervals.size(), 2u);
  const double window = d.window_samples / c.rate_hz;
  EXPECT_NEAR(d.intervals[0].t_start_s - t0, 0.0, 1e-9);
  EXPECT_NEAR(d.intervals[0].t_end_s - t0, 20.0, window);
  EXPECT_LE(d.intervals[0].t_end_s - t0, 20.0 + 1e-9);  // ends before the motion begins
  EXPECT_NEAR(d.intervals[1].t_start_s - t0, 40.0, window);
  EXPECT_GE(d.intervals[1].t_start_s - t0, 40.0 - 1e-9);
  EXPECT_NEAR(d.intervals[1].t_end_s - t0, 50.0, 1e-9);
  // Every record: the statistics of the motion windows are well above the thresholds.
  double min_moving = 1e300, max_still = 0.0;
  for (size_t k = 0; k < imu.size(); ++k) {
    const double rel = imu[k].t_s - t0;
    const double ratio = std::max(d.statistic[k] / d.threshold,
                                  d.variance_statistic[k] / d.variance_threshold);
    if (rel > 20.0 + window && rel < 40.0 - window) {
      EXPECT_FALSE(d.still[k]) << rel;
      min_moving = std::min(min_moving, ratio);
    } else if (rel < 20.0 - window || rel > 40.0 + window) {
      EXPECT_TRUE(d.still[k]) << rel;
      max_still = std::max(max_still, ratio);
    }
  }
  std::printf("  still/idle max statistic/threshold %.2f, crawl/drive min %.2f\n", max_still,
              min_moving);
  EXPECT_LT(max_still, 1.0);
  EXPECT_GT(min_moving, 2.0);
  EXPECT_EQ(d.intervals[0].begin, 0u);
  EXPECT_EQ(d.intervals[1].end, imu.size());
}

INSTANTIATE_TEST_SUITE_P(Grades, StillDetectorDrive,
                         ::testing::Values(DriveCase{100.0, "industrial"},
                                           DriveCase{200.0, "industrial"},
                                           DriveCase{100.0, "consumer"},
                                           DriveCase{200.0, "consumer"}));

// Band-limited random vibration: n sinusoids at random frequencies in [f_lo, f_hi] with
// random phases, scaled to the given RMS per axis (accelerometer) and rate RMS (gyro).
struct BandVibration {
  std::vector<double> freq, phase;
  std::vector<Vec3> fa, wa;
  BandVibration(double f_lo, double f_hi, double accel_rms, double gyro_rms, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = 40;
    for (int k = 0; k < n; ++k) {
      freq.push_back(f_lo + (f_hi - f_lo) * u(rng));
      phase.push_back(2.0 * kPi * u(rng));
      // Each axis gets amplitude sqrt(2 / n) rms (sum of n unit sinusoids of rms sqrt(1/2)).
      const double a = std::sqrt(2.0 / n);
      fa.push_back(a * accel_rms * Vec3(u(rng) < 0.5 ? 1 : -1, u(rng) < 0.5 ? 1 : -1, 1));
      wa.push_back(a * gyro_rms * Vec3(1, u(rng) < 0.5 ? 1 : -1, u(rng) < 0.5 ? 1 : -1));
    }
  }
  Rates At(double t) const {
    Rates r;
    for (size_t k = 0; k < freq.size(); ++k) {
      const double s = std::sin(2.0 * kPi * freq[k] * t + phase[k]);
      r.f += s * fa[k];
      r.w += s * wa[k];
    }
    return r;
  }
};

TEST(StillDetector, EngineVibrationWithinTheAllowanceIsStill) {
  for (const char* grade : {"industrial", "consumer"}) {
    const imu::ImuNoise noise = Grade(grade);
    const Vec3 rpy(-0.03, 0.05, 2.0);
    const StillDetectorOptions o;
    // Sinusoids at the top of the allowance, the lowest at 12 Hz (an idling 3-cylinder's
    // firing order); then band-limited random vibration at 15-40 Hz.
    const Profile sines = [&](double t) {
      Rates r = StillRates(rpy);
      const double a = std::sin(2.0 * kPi * 12.0 * t), b = std::sin(2.0 * kPi * 40.0 * t + 1.1);
      r.f += 0.2 * Vec3(a, b, 0.5 * (a + b));
      r.w += 0.003 * Vec3(b, a, 0.5 * (a - b));
      return r;
    };
    const BandVibration band(15.0, 40.0, 0.18, 0.0025, 9);
    const Profile random = [&](double t) {
      Rates r = StillRates(rpy);
      const Rates v = band.At(t);
      r.f += v.f;
      r.w += v.w;
      return r;
    };
    for (const Profile* p : {&sines, &random}) {
      const ImuSeries imu = Synthesize(*p, 200.0, 20.0, noise, 61);
      const StillDetection d = DetectStill(imu, noise, o);
      ASSERT_EQ(d.intervals.size(), 1u) << grade;
      EXPECT_EQ(d.intervals[0].begin, 0u);
      EXPECT_EQ(d.intervals[0].end, imu.size());
    }
    // Twice the allowance is motion (the variance test).
    const Profile twice = [&](double t) {
      Rates r = sines(t);
      const Rates base = StillRates(rpy);
      r.f = base.f + 2.0 * (r.f - base.f);
      r.w = base.w + 3.0 * (r.w - base.w);
      return r;
    };
    EXPECT_TRUE(DetectStill(Synthesize(twice, 200.0, 20.0, noise, 62), noise).intervals.empty())
        << grade;
    // The body rocking on its suspension at 1-3 Hz (a car rolling over an uneven road) with
    // angular rates of 0.05 deg/s RMS and 0.02 m/s^2: far below the vibration allowance, but
    // at low frequency, where the thresholds come from the noise alone.
    const BandVibration body(1.0, 3.0, 0.02, 0.05 * kDegToRad, 17);
    const Profile rocking = [&](double t) {
      Rates r = StillRates(rpy);
      const Rates v = body.At(t);
      r.f += v.f;
      r.w += v.w;
      return r;
    };
    const StillDetection dr = DetectStill(Synthesize(rocking, 200.0, 20.0, noise, 63), noise);
    EXPECT_TRUE(dr.intervals.empty()) << grade << " " << dr.intervals.size();
  }
}

TEST(StillDetector, VelocityCheckEndsStillRunsAtGentleStartsAndStops) {
  // Still 0-10 s, then a smooth start with jerk 1 m/s^3 for 1.5 s (no vibration, no
  // rotation), driving 12-28 s, and the mirror image: a smooth stop ending at 30 s, still to
  // 40 s. With the window test made blind to such changes (a large allowance and no
  // low-pass gain: what an allowance-based test sees), the velocity check cuts the runs
  // where the velocity change reaches 0.05 m/s: 0.32 s into the motion.
  const imu::ImuNoise noise = Grade("industrial");
  const Vec3 rpy(0.01, -0.02, 0.5);
  const double t0 = 100.0;
  auto accel = [](double rel) {  // forward acceleration [m/s^2]
    auto ramp = [](double x) { return std::clamp(x, 0.0, 1.5); };
    if (rel < 10.0 || rel > 30.0) return 0.0;
    if (rel < 20.0) return ramp(rel - 10.0);
    return -ramp(30.0 - rel);
  };
  const Profile p = [&](double t) {
    const double rel = t - t0;
    if (rel > 12.0 && rel < 28.0) return DriveRates(t, rpy);
    Rates r = StillRates(rpy);
    r.f.x() += accel(rel);
    return r;
  };
  const ImuSeries imu = Synthesize(p, 100.0, 40.0, noise, 71, t0);
  StillDetectorOptions blind;
  blind.vibration_accel_mps2 = 0.6;
  blind.vibration_min_hz = 1.0;
  const StillDetection d = DetectStill(imu, noise, blind);
  StillDetectorOptions off = blind;
  off.max_velocity_change_mps = 0.0;
  const StillDetection d_off = DetectStill(imu, noise, off);
  ASSERT_EQ(d.intervals.size(), 2u);
  ASSERT_EQ(d_off.intervals.size(), 2u);
  std::printf(
      "gentle start at 10 s: still until %.2f s (without the check %.2f s); gentle stop "
      "at 30 s: still from %.2f s (%.2f s)\n",
      d.intervals[0].t_end_s - t0, d_off.intervals[0].t_end_s - t0, d.intervals[1].t_start_s - t0,
      d_off.intervals[1].t_start_s - t0);
  EXPECT_LT(d.intervals[0].t_end_s - t0, 10.0 + 0.35);
  EXPECT_GT(d.intervals[0].t_end_s - t0, 10.0 - 0.3);
  EXPECT_GT(d.intervals[1].t_start_s - t0, 30.0 - 0.35);
  EXPECT_LT(d.intervals[1].t_start_s - t0, 30.0 + 0.3);
  // Without the check the runs reach well into the motion.
  EXPECT_GT(d_off.intervals[0].t_end_s - t0, 10.7);
  EXPECT_LT(d_off.intervals[1].t_start_s - t0, 29.3);
  // The default test sees the start itself: the thresholds come from the noise.
  const StillDetection dd = DetectStill(imu, noise);
  ASSERT_EQ(dd.intervals.size(), 2u);
  EXPECT_LT(dd.intervals[0].t_end_s - t0, 10.0 + 0.2);
  EXPECT_GT(dd.intervals[1].t_start_s - t0, 30.0 - 0.2);
}

TEST(StillDetector, StaticPartBeforeASmoothStartAndCruiseIsKept) {
  // Still 0-15 s, a start so smooth (jerk 0.05 m/s^3, no vibration) that no window sees
  // it, then 8 s at constant speed, which looks still: the run [0, 25] fails the velocity
  // check after the start; of its pieces the longest, the stop, stays.
  const imu::ImuNoise noise = Grade("industrial");
  const Vec3 rpy(0.0, 0.01, 0.3);
  const double t0 = 100.0;
  const Profile p = [&](double t) {
    const double rel = t - t0;
    Rates r = StillRates(rpy);
    // Acceleration 0.05 (rel - 15) up to 0.1 m/s^2 at 17 s, back down to 0 at 19 s.
    double a = 0.0;
    if (rel > 15.0 && rel < 17.0) a = 0.05 * (rel - 15.0);
    if (rel >= 17.0 && rel < 19.0) a = 0.05 * (19.0 - rel);
    r.f.x() += a;
    return r;
  };
  const ImuSeries imu = Synthesize(p, 100.0, 27.0, noise, 81, t0);
  const StillDetection d = DetectStill(imu, noise);
  ASSERT_EQ(d.intervals.size(), 1u);
  std::printf("stop 0-15 s before a smooth start: still [%.2f, %.2f] s\n",
              d.intervals[0].t_start_s - t0, d.intervals[0].t_end_s - t0);
  EXPECT_NEAR(d.intervals[0].t_start_s - t0, 0.0, 1e-9);
  EXPECT_GT(d.intervals[0].t_end_s - t0, 14.0);
  EXPECT_LT(d.intervals[0].t_end_s - t0, 16.5);  // 0.05 m/s after 1.41 s of the ramp
}

TEST(StillDetector, HysteresisDropsShortPausesAndFillsDropouts) {
  const imu::ImuNoise noise = Grade("consumer");
  const Vec3 rpy(0.0, 0.02, 0.3);
  const double t0 = 100.0;
  for (double pause : {0.3, 2.0}) {
    // Driving with one still pause of `pause` seconds at 10 s.
    const Profile p = [&](double t) {
      const double rel = t - t0;
      return (rel >= 10.0 && rel < 10.0 + pause) ? StillRates(rpy) : DriveRates(t, rpy);
    };
    const ImuSeries imu = Synthesize(p, 100.0, 20.0, noise, 21, t0);
    StillDetectorOptions o;
    o.window_s = 0.5;
    const StillDetection d = DetectStill(imu, noise, o);
    if (pause < 0.5) {
      EXPECT_TRUE(d.intervals.empty()) << pause;
    } else {
      ASSERT_EQ(d.intervals.size(), 1u) << pause;
      EXPECT_GT(d.intervals[0].t_start_s - t0, 10.0 - 1e-9);
      EXPECT_LT(d.intervals[0].t_end_s - t0, 10.0 + pause + 1e-9);
      EXPECT_GT(d.intervals[0].t_end_s - d.intervals[0].t_start_s, pause - 0.6);
    }
  }
  // A high false-alarm probability makes many raw dropouts in a long still period; the
  // hysteresis fills them.
  const Profile still = [&](double) { return StillRates(rpy); };
  const ImuSeries imu = Synthesize(still, 100.0, 60.0, noise, 22, t0);
  StillDetectorOptions o;
  o.vibration_accel_mps2 = 0.0;
  o.vibration_gyro_rad_per_s = 0.0;
  o.gravity_tolerance_mps2 = 0.0;
  o.false_alarm_probability = 0.05;
  o.block_s = 0.05;
  o.window_s = 0.1;
  const StillDetection d = DetectStill(imu, noise, o);
  int dropouts = 0;
  for (size_t k = 1; k < imu.size(); ++k) dropouts += (d.raw_still[k - 1] && !d.raw_still[k]);
  std::printf("raw dropouts %d -> %zu interval(s)\n", dropouts, d.intervals.size());
  EXPECT_GT(dropouts, 20);
  ASSERT_EQ(d.intervals.size(), 1u);
  EXPECT_EQ(d.intervals[0].begin, 0u);
  EXPECT_EQ(d.intervals[0].end, imu.size());
}

TEST(StillDetector, SmoothCrawlLooksStillButTheVetoesTell) {
  // Constant 1 m/s on a perfectly smooth straight road: the IMU output is that of a still
  // body (the file comment of still_detector.h); only the wheel speed or a navigation
  // solution tells.
  const imu::ImuNoise noise = Grade("industrial");
  const Vec3 rpy(0.0, 0.0, 1.0);
  const double t0 = 100.0;
  const Profile p = [&](double t) {
    Rates r = StillRates(rpy);
    r.odometer = t - t0 < 10.0 ? 1.0 : 0.0;  // stopped from 10 s on
    return r;
  };
  const ImuSeries imu = Synthesize(p, 100.0, 20.0, noise, 31, t0);
  EXPECT_EQ(DetectStill(imu, noise).intervals.size(), 1u);
  StillDetectorOptions o;
  o.use_odometer = true;
  const StillDetection d = DetectStill(imu, noise, o);
  ASSERT_EQ(d.intervals.size(), 1u);
  EXPECT_GT(d.intervals[0].t_start_s - t0, 10.0 - 1e-9);
  EXPECT_FALSE(TestStillWindow(imu, 0, 100, noise, o).still);
  EXPECT_TRUE(TestStillWindow(imu, 0, 100, noise, o).vetoed);
  // The same from a reference speed: 1 m/s +- 0.05 until 10 s, then 0.02 +- 0.05.
  StillDetectorOptions r;
  for (double t = t0; t < t0 + 20.0; t += 0.5) {
    r.reference_speed.push_back(ReferenceSpeed{t, t - t0 < 10.0 ? 1.0 : 0.02, 0.05});
  }
  const StillDetection dr = DetectStill(imu, noise, r);
  ASSERT_EQ(dr.intervals.size(), 1u);
  EXPECT_GT(dr.intervals[0].t_start_s - t0, 10.0 - 1e-9);
  EXPECT_LT(dr.intervals[0].t_start_s - t0, 10.0 + d.window_samples / 100.0);
  // A speed within 3 std of the limit is no veto.
  for (auto& s : r.reference_speed) s = ReferenceSpeed{s.t_s, 0.4, 0.05};
  EXPECT_EQ(DetectStill(imu, noise, r).intervals.size(), 1u);
  for (auto& s : r.reference_speed) s = ReferenceSpeed{s.t_s, 0.46, 0.05};
  EXPECT_TRUE(DetectStill(imu, noise, r).intervals.empty());
}

TEST(StillDetector, RangesAndIntervalLookup) {
  const imu::ImuNoise noise = Grade("industrial");
  const Vec3 rpy(0.0, 0.0, 1.0);
  const double t0 = 100.0;
  const Profile p = [&](double t) {
    const double rel = t - t0;
    return (rel >= 5.0 && rel < 10.0) ? DriveRates(t, rpy) : StillRates(rpy);
  };
  const ImuSeries imu = Synthesize(p, 100.0, 15.0, noise, 41, t0);
  const StillDetection full = DetectStill(imu, noise);
  ASSERT_EQ(full.intervals.size(), 2u);
  // Records [300, 1300): the same statistic away from the range's ends, absolute indices.
  const StillDetection part = DetectStill(imu, noise, {}, 300, 1300);
  EXPECT_EQ(part.first_index, 300u);
  ASSERT_EQ(part.statistic.size(), 1000u);
  for (size_t k = 100; k < 900; ++k) {
    EXPECT_NEAR(part.statistic[k], full.statistic[300 + k], 1e-9 * full.statistic[300 + k]);
  }
  ASSERT_EQ(part.intervals.size(), 2u);
  EXPECT_EQ(part.intervals[0].begin, 300u);
  EXPECT_EQ(part.intervals[0].end, full.intervals[0].end);
  EXPECT_EQ(part.intervals[1].begin, full.intervals[1].begin);
  EXPECT_EQ(part.intervals[1].end, 1300u);
  // Lookup and total.
  size_t which = 99;
  EXPECT_TRUE(InStillInterval(full.intervals, t0 + 2.0, &which));
  EXPECT_EQ(which, 0u);
  EXPECT_FALSE(InStillInterval(full.intervals, t0 + 7.5));
  EXPECT_TRUE(InStillInterval(full.intervals, t0 + 13.0, &which));
  EXPECT_EQ(which, 1u);
  EXPECT_TRUE(InStillInterval(full.intervals, full.intervals[1].t_start_s));
  EXPECT_TRUE(InStillInterval(full.intervals, full.intervals[1].t_end_s));
  EXPECT_FALSE(InStillInterval(full.intervals, full.intervals[1].t_end_s + 1e-6));
  EXPECT_FALSE(InStillInterval(full.intervals, t0 - 1.0));
  EXPECT_FALSE(InStillInterval({}, t0));
  EXPECT_NEAR(TotalStillDuration(full.intervals),
              full.intervals[0].t_end_s - full.intervals[0].t_start_s +
                  full.intervals[1].t_end_s - full.intervals[1].t_start_s,
              1e-12);
  EXPECT_EQ(TotalStillDuration({}), 0.0);
}

TEST(StillDetector, RejectsBadInput) {
  const imu::ImuNoise noise = Grade("industrial");
  const Profile p = [&](double) { return StillRates(Vec3::Zero()); };
  const ImuSeries imu = Synthesize(p, 100.0, 2.0, noise, 51);
  {
    ImuSeries bad = imu;
    bad[50].t_s = bad[49].t_s;
    EXPECT_THROW(DetectStill(bad, noise), Error);
  }
  {
    ImuSeries bad = imu;
    bad[10].dv_mps.y() = std::nan("");
    EXPECT_THROW(DetectStill(bad, noise), Error);
  }
  EXPECT_THROW(DetectStill(ImuSeries(imu.begin(), imu.begin() + 1), noise), Error);
  EXPECT_THROW(TestStillWindow(imu, 10, 11, noise), Error);
  EXPECT_THROW(TestStillWindow(imu, 10, 20, noise), Error);  // shorter than a block
  EXPECT_THROW(TestStillWindow(imu, 10, imu.size() + 1, noise), Error);
  {
    StillDetectorOptions o;
    o.false_alarm_probability = 1.0;
    EXPECT_THROW(DetectStill(imu, noise, o), Error);
    o.false_alarm_probability = 1e-3;
    o.window_s = 0.0;
    EXPECT_THROW(DetectStill(imu, noise, o), Error);
    o.window_s = 1.0;
    o.block_s = -0.1;
    EXPECT_THROW(DetectStill(imu, noise, o), Error);
    o.block_s = 0.25;
    o.vibration_accel_mps2 = -1.0;
    EXPECT_THROW(DetectStill(imu, noise, o), Error);
    o.vibration_accel_mps2 = 0.2;
    o.vibration_min_hz = 0.0;
    EXPECT_THROW(DetectStill(imu, noise, o), Error);
    o.vibration_min_hz = 10.0;
    o.reference_speed = {ReferenceSpeed{2.0, 0.0, 0.1}, ReferenceSpeed{1.0, 0.0, 0.1}};
    EXPECT_THROW(DetectStill(imu, noise, o), Error);
    o.reference_speed = {ReferenceSpeed{1.0, -1.0, 0.1}};
    EXPECT_THROW(DetectStill(imu, noise, o), Error);
  }
  {
    imu::ImuNoise bad = noise;
    bad.arw.x() = -1.0;
    EXPECT_THROW(DetectStill(imu, bad), Error);
    // Zero noise and no allowances leave nothing to normalise by.
    imu::ImuNoise zero;
    StillDetectorOptions o;
    o.vibration_accel_mps2 = 0.0;
    o.vibration_gyro_rad_per_s = 0.0;
    o.gravity_tolerance_mps2 = 0.0;
    EXPECT_THROW(DetectStill(imu, zero, o), Error);
  }
}

}  // namespace
}  // namespace memsgins::ins
