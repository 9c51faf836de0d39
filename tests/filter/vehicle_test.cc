#include "memsgins/filter/vehicle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "filter/kf_scenario.h"
#include "memsgins/error.h"
#include "memsgins/filter/kf.h"
#include "memsgins/filter/rts.h"
#include "memsgins/imu/random.h"
#include "memsgins/ins/still_detector.h"
#include "memsgins/math/statistics.h"

namespace memsgins::filter {
namespace {

using namespace kftest;  // NOLINT: the scenario helpers

constexpr int N = kVehicleStates;
using VecN = StateVec<N>;

// ---- Measurement models against numerical derivatives ----

// A nominal state and the measurement functions of vehicle.h evaluated at the true state
// x_est (+) dx (error_state.h conventions).
struct Nominal {
  Mat3 R_nb;
  Vec3 v_n, gyro_bias, omega_raw, omega_ie_n, lever_b, mounting;
  double odo_scale = 0.0, wheel_speed = 0.0;
};

struct TrueValues {
  Mat3 R_nb;
  Vec3 v_n, gyro_bias, mounting;
  double odo_scale;
};

TrueValues Apply(const Nominal& x, const VecN& dx) {
  TrueValues t;
  t.R_nb = math::ExpSO3(dx.segment<3>(kAtt)) * x.R_nb;
  t.v_n = x.v_n + dx.segment<3>(kVel);
  t.gyro_bias = x.gyro_bias + dx.segment<3>(kGyroBias);
  t.mounting = x.mounting + Vec3(0.0, dx(kMountPitch), dx(kMountYaw));
  t.odo_scale = x.odo_scale + dx(kOdoScale);
  return t;
}

Vec3 OmegaEb(const Nominal& x, const TrueValues& t) {
  return x.omega_raw - t.gyro_bias - t.R_nb.transpose() * x.omega_ie_n;
}

Vec3 ConstraintV(const Nominal& x, const VecN& dx) {
  const TrueValues t = Apply(x, dx);
  return math::DcmFromEuler(t.mounting) *
         (t.R_nb.transpose() * t.v_n + OmegaEb(x, t).cross(x.lever_b));
}

Eigen::Vector2d HNhc(const Nominal& x, const VecN& dx) { return ConstraintV(x, dx).tail<2>(); }
Eigen::Matrix<double, 1, 1> HOdo(const Nominal& x, const VecN& dx) {
  Eigen::Matrix<double, 1, 1> h;
  h(0) = ConstraintV(x, dx).x() - (1.0 + Apply(x, dx).odo_scale) * x.wheel_speed;
  return h;
}
Vec3 HZaru(const Nominal& x, const VecN& dx) { return OmegaEb(x, Apply(x, dx)); }
Vec3 HZupt(const Nominal& x, const VecN& dx) { return Apply(x, dx).v_n; }

template <int M, typename F>
Eigen::Matrix<double, M, N> Numerical(const Nominal& x, F h) {
  Eigen::Matrix<double, M, N> J;
  for (int j = 0; j < N; ++j) {
    const double eps = 1e-6;
    VecN d = VecN::Zero();
    d(j) = eps;
    J.col(j) = (h(x, d) - h(x, -d)) / (2.0 * eps);
  }
  return J;
}

Nominal RandomNominal(imu::GaussianRng& rng) {
  Nominal x;
  x.R_nb = math::ExpSO3(Vec3(0.2 * rng.Normal(), 0.2 * rng.Normal(), 3.0 * rng.Normal()));
  x.v_n = 10.0 * Normal3(rng);
  x.gyro_bias = 1e-3 * Normal3(rng);
  x.omega_raw = 0.3 * Normal3(rng);
  x.omega_ie_n = earth::EarthRateNed(0.5 + 0.5 * rng.Normal());
  x.lever_b = Normal3(rng);
  x.mounting = Vec3(0.05 * rng.Normal(), 0.05 * rng.Normal(), 0.1 * rng.Normal());
  x.odo_scale = 0.01 * rng.Normal();
  x.wheel_speed = 10.0 + rng.Normal();
  return x;
}

TEST(VehicleTest, JacobiansMatchNumericalDerivativesOverRandomStates) {
  imu::GaussianRng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Nominal x = RandomNominal(rng);
    const Vec3 w_eb = x.omega_raw - x.gyro_bias - x.R_nb.transpose() * x.omega_ie_n;
    const ConstraintVelocity c =
        VehicleFrameVelocity(x.R_nb, x.v_n, w_eb, x.omega_ie_n, x.lever_b, x.mounting);
    EXPECT_LT((c.v_v - ConstraintV(x, VecN::Zero())).norm(), 1e-12);
    auto check = [&](const auto& H, const auto& J, const char* what) {
      const double scale = std::max(1.0, J.norm());
      EXPECT_LT((H - J).norm(), 1e-6 * scale) << what << " trial " << trial << "\nH\n"
                                              << H << "\nnumerical\n"
                                              << J;
    };
    check(NonHolonomicJacobian<N>(c), Numerical<2>(x, HNhc), "NHC");
    check(OdometerJacobian<N>(c, x.wheel_speed), Numerical<1>(x, HOdo), "odometer");
    check(ZeroAngularRateJacobian<N>(x.R_nb, x.omega_ie_n), Numerical<3>(x, HZaru), "ZARU");
    check(ZeroVelocityJacobian<N>(), Numerical<3>(x, HZupt), "ZUPT");
    // The 15-state layout holds the leading columns.
    const Eigen::Matrix<double, 2, kBaseStates> H15 = NonHolonomicJacobian<kBaseStates>(c);
    EXPECT_EQ(H15, (NonHolonomicJacobian<N>(c).leftCols<kBaseStates>()));
  }
}

// ---- Land-vehicle runs ----

constexpr double kOutageStart = 150.0;  // seconds from the start
constexpr double kOutageEnd = 210.0;

LandMotion DefaultLand() { return LandMotion{}; }

ins::NavState LandStart() {
  ins::NavState s = StartState();
  s.v_n.setZero();
  return s;
}

// The still spans of the profile (the first still_s and the last end_still_s seconds).
std::vector<ins::StillInterval> KnownStill(const LandTruth& truth, const LandMotion& m) {
  const double t0 = truth.nav.front().t_s;
  ins::StillInterval a, b;
  a.t_start_s = t0;
  a.t_end_s = t0 + m.still_s;
  b.t_start_s = t0 + m.duration_s - m.end_still_s;
  b.t_end_s = t0 + m.duration_s;
  return {a, b};
}

struct LandRun {
  SensorTruth sensors;
  imu::ImuSeries imu;
  ins::GnssSeries gnss;
  KfInit init;
};

// Random-constant sensor errors, noisy increments, wheel speed m = s / (1 + s_odo) + noise,
// GNSS with the outage, an initial state drawn around the truth.
LandRun MakeLandRun(const LandTruth& truth, const imu::ImuNoise& noise, std::uint64_t seed,
                    double odo_scale = 0.0, double odo_noise_mps = 0.0) {
  imu::GaussianRng rng(imu::MixSeed(seed, 23));
  LandRun r;
  r.sensors = DrawSensors(noise, rng);
  r.imu = Corrupt(truth.imu, r.sensors, noise, rng);
  for (size_t k = 0; k < r.imu.size(); ++k) {
    r.imu[k].odometer_mps = truth.speed_mps[k] / (1.0 + odo_scale) + odo_noise_mps * rng.Normal();
  }
  r.gnss = MakeGnss(truth, 1.0, 0.0, Vec3(0.5, 0.5, 1.0), Vec3::Zero(), rng);
  r.init = DrawInit(truth.nav.front(), noise, rng);
  return r;
}

KfOptions LandOptions(const LandTruth& truth) {
  KfOptions o;
  const double t0 = truth.nav.front().t_s;
  o.gnss_outages.push_back(OutageWindow{t0 + kOutageStart, t0 + kOutageEnd});
  return o;
}

double MaxOutageError(const LandTruth& truth, const FilterSolution& f) {
  const double t0 = truth.nav.front().t_s;
  double worst = 0.0;
  for (size_t j = 0; j < f.trajectory.size(); ++j) {
    const double t = f.trajectory[j].t_s - t0;
    if (t < kOutageStart || t > kOutageEnd) continue;
    worst =
        std::max(worst, earth::NedOffset(truth.nav[j].llh, f.trajectory[j].llh).head<2>().norm());
  }
  return worst;
}

const LandTruth& DefaultLandTruth() {
  static const LandTruth truth = MakeLandTruth(LandStart(), DefaultLand());
  return truth;
}

// The generated truth is a land vehicle: the constraint point has no lateral or vertical
// velocity (the increments' own rates, the configured mounting and lever arm), and it stands
// still in the still spans.
TEST(VehicleTest, LandTruthSatisfiesTheConstraints) {
  LandMotion m;
  m.mounting_rpy_rad = Vec3(0.0, 1.0, 2.0) * math::kDegToRad;
  m.lever_arm_b = Vec3(-1.0, 0.2, 0.8);
  const LandTruth truth = MakeLandTruth(LandStart(), m);
  double worst = 0.0, worst_still = 0.0, worst_speed = 0.0;
  for (size_t k = 1; k < truth.nav.size(); ++k) {
    const ins::NavState& s = truth.nav[k];
    const Mat3 R = s.q_nb.toRotationMatrix();
    const Vec3 w_ie = earth::EarthRateNed(s.llh.x());
    const double dt = truth.imu[k].t_s - truth.imu[k - 1].t_s;
    const Vec3 w_eb = truth.imu[k].dtheta_rad / dt - R.transpose() * w_ie;
    const ConstraintVelocity c =
        VehicleFrameVelocity(R, s.v_n, w_eb, w_ie, m.lever_arm_b, m.mounting_rpy_rad);
    worst = std::max(worst, c.v_v.tail<2>().norm());
    worst_speed = std::max(worst_speed, std::abs(c.v_v.x() - truth.speed_mps[k]));
    const double t = s.t_s - truth.nav.front().t_s;
    if (t < m.still_s || t > m.duration_s - m.end_still_s) {
      worst_still = std::max(worst_still, s.v_n.norm());
    }
  }
  std::printf("land truth: max |v_lat, v_vert| %.2e m/s, max speed error %.2e m/s\n", worst,
              worst_speed);
  EXPECT_LT(worst, 2e-3);
  EXPECT_LT(worst_speed, 2e-3);
  EXPECT_LT(worst_still, 1e-6);
}

// ZUPT in the still spans and NHC while moving cut the horizontal drift over a 60 s GNSS
// outage by at least 3x (RMS over seeds of each run's maximum), and every update kind is used.
TEST(VehicleTest, ZuptAndNhcCutTheOutageDrift) {
  const LandTruth& truth = DefaultLandTruth();
  const imu::ImuNoise noise = MemsNoise();
  constexpr int kSeeds = 6;
  double sum_gnss = 0.0, sum_aided = 0.0, sum_odo = 0.0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const LandRun r = MakeLandRun(truth, noise, 100 + seed, 0.0, 0.02);
    const KfOptions gnss_only = LandOptions(truth);
    KfOptions aided = gnss_only;
    aided.vehicle.still_intervals = KnownStill(truth, DefaultLand());
    aided.vehicle.zero_velocity = true;
    aided.vehicle.zero_angular_rate = true;
    aided.vehicle.non_holonomic = true;
    KfOptions odo = aided;
    odo.vehicle.odometer.use = true;
    const KfResult a = RunForwardKf(r.imu, r.gnss, r.init, noise, gnss_only);
    const KfResult b = RunForwardKf(r.imu, r.gnss, r.init, noise, aided);
    const KfResult c = RunForwardKf(r.imu, r.gnss, r.init, noise, odo);
    EXPECT_EQ(a.state_size, kBaseStates);
    EXPECT_EQ(b.state_size, kBaseStates);  // nothing vehicle-specific estimated
    EXPECT_GT(b.vehicle.zero_velocity.used, 400);
    EXPECT_GT(b.vehicle.zero_angular_rate.used, 400);
    EXPECT_GT(b.vehicle.non_holonomic.used, 2500);
    EXPECT_EQ(b.vehicle.odometer.used, 0);
    EXPECT_GT(c.vehicle.odometer.used, 2500);
    EXPECT_LT(b.vehicle.non_holonomic.mean_nis, 3.0);
    const double ea = MaxOutageError(truth, a), eb = MaxOutageError(truth, b),
                 ec = MaxOutageError(truth, c);
    sum_gnss += ea * ea;
    sum_aided += eb * eb;
    sum_odo += ec * ec;
  }
  const double rms_gnss = std::sqrt(sum_gnss / kSeeds), rms_aided = std::sqrt(sum_aided / kSeeds),
               rms_odo = std::sqrt(sum_odo / kSeeds);
  std::printf(
      "60 s outage, max horizontal error (RMS over %d seeds): GNSS only %.2f m, "
      "+ZUPT/ZARU/NHC %.2f m, +odometer %.2f m\n",
      kSeeds, rms_gnss, rms_aided, rms_odo);
  EXPECT_LT(3.0 * rms_aided, rms_gnss);
  EXPECT_LT(rms_odo, rms_aided);
}

// A mounting of 1 deg pitch and 2 deg yaw, started at zero with a 3 deg prior, is estimated
// within 0.2 deg by the forward filter (with a consistent std) and by the RTS pass, and the
// odometer scale (2 %) with it.
TEST(VehicleTest, MountingAndOdometerScaleEstimated) {
  LandMotion m;
  m.mounting_rpy_rad = Vec3(0.0, 1.0, 2.0) * math::kDegToRad;
  m.lever_arm_b = Vec3(-1.2, 0.0, 0.6);
  const LandTruth truth = MakeLandTruth(LandStart(), m);
  const imu::ImuNoise noise = MemsNoise();
  for (int seed = 0; seed < 3; ++seed) {
    const LandRun r = MakeLandRun(truth, noise, 200 + seed, 0.02, 0.02);
    KfOptions o = LandOptions(truth);
    VehicleOptions& v = o.vehicle;
    v.still_intervals = KnownStill(truth, m);
    v.zero_velocity = v.zero_angular_rate = v.non_holonomic = v.odometer.use = true;
    v.estimate_mounting = true;
    v.mounting_std_rad.y() = v.mounting_std_rad.z() = 3.0 * math::kDegToRad;
    v.odometer.scale_std = 0.05;
    v.constraint_point_b_m = m.lever_arm_b;
    const KfResult kf = RunForwardKf(r.imu, r.gnss, r.init, noise, o);
    ASSERT_EQ(kf.state_size, kVehicleStates);
    const SensorRecord& last = kf.sensors.back();
    const Vec3 err = last.value.mounting_rpy_rad - m.mounting_rpy_rad;
    std::printf(
        "seed %d: mounting error pitch %.3f yaw %.3f deg (std %.3f %.3f), odometer "
        "scale %.5f (std %.5f)\n",
        seed, err.y() * math::kRadToDeg, err.z() * math::kRadToDeg,
        last.std.mounting_rpy_rad.y() * math::kRadToDeg,
        last.std.mounting_rpy_rad.z() * math::kRadToDeg, last.value.odometer_scale,
        last.std.odometer_scale);
    EXPECT_EQ(err.x(), 0.0);  // roll is not a state
    for (int a = 1; a < 3; ++a) {
      EXPECT_LT(std::abs(err(a)), 0.2 * math::kDegToRad) << a;
      EXPECT_LT(std::abs(err(a)), 4.0 * last.std.mounting_rpy_rad(a)) << a;
    }
    EXPECT_LT(std::abs(last.value.odometer_scale - 0.02), 4.0 * last.std.odometer_scale);
    EXPECT_LT(last.std.odometer_scale, 0.1 * v.odometer.scale_std);

    const RtsResult rts = RunRts(kf);
    const SensorRecord& first = rts.sensors.front();
    const Vec3 err_s = first.value.mounting_rpy_rad - m.mounting_rpy_rad;
    for (int a = 1; a < 3; ++a) EXPECT_LT(std::abs(err_s(a)), 0.2 * math::kDegToRad) << a;
    EXPECT_LE(first.std.mounting_rpy_rad.z(), last.std.mounting_rpy_rad.z() * 1.0001);
    EXPECT_LT(MaxOutageError(truth, rts), MaxOutageError(truth, kf));
  }
}

// ZARU in the first still span makes the vertical gyro bias observable (it is not through
// the attitude while standing still); its estimate is consistent with its std.
TEST(VehicleTest, ZeroAngularRateFindsTheVerticalGyroBias) {
  const LandTruth& truth = DefaultLandTruth();
  const imu::ImuNoise noise = MemsNoise();
  const double t_end_still = truth.nav.front().t_s + DefaultLand().still_s - 1.0;
  double nees = 0.0;
  constexpr int kSeeds = 8;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const LandRun r = MakeLandRun(truth, noise, 300 + seed);
    KfOptions zupt = LandOptions(truth);
    zupt.vehicle.still_intervals = KnownStill(truth, DefaultLand());
    zupt.vehicle.zero_velocity = true;
    KfOptions zaru = zupt;
    zaru.vehicle.zero_angular_rate = true;
    const KfResult a = RunForwardKf(r.imu, r.gnss, r.init, noise, zupt);
    const KfResult b = RunForwardKf(r.imu, r.gnss, r.init, noise, zaru);
    const SensorRecord& sa = SensorAt(a.sensors, t_end_still);
    const SensorRecord& sb = SensorAt(b.sensors, t_end_still);
    EXPECT_GT(sa.std.gyro_bias.z(), 0.8 * noise.gyro_bias_std.z());
    EXPECT_LT(sb.std.gyro_bias.z(), 0.2 * noise.gyro_bias_std.z());
    const double e = (sb.value.gyro_bias.z() - r.sensors.gyro_bias.z()) / sb.std.gyro_bias.z();
    nees += e * e / kSeeds;
  }
  const double hi = math::ChiSquareQuantile(1.0 - 5e-4, kSeeds) / kSeeds;
  std::printf("ZARU: vertical gyro bias NEES %.2f (< %.2f)\n", nees, hi);
  EXPECT_LT(nees, hi);
}

// The still intervals from the shared detector (ins::DetectStill, with its odometer veto)
// drive the ZUPT: the intervals lie inside the true still spans, and the velocity there is
// held near zero. The detector's thresholds come from the noise, so it sees the weave's
// turning points (changing yaw rate, centripetal acceleration) even without the veto; false
// intervals in cruise (what a smooth straight road gives any IMU-only test) are rejected by
// the gate.
TEST(VehicleTest, DetectedStillIntervalsDriveTheZupt) {
  const LandTruth& truth = DefaultLandTruth();
  const imu::ImuNoise noise = MemsNoise();
  const LandRun r = MakeLandRun(truth, noise, 400);
  ins::StillDetectorOptions dopt;
  dopt.use_odometer = true;
  const ins::StillDetection d = ins::DetectStill(r.imu, noise, dopt);
  ASSERT_FALSE(d.intervals.empty());
  const double t0 = truth.nav.front().t_s;
  const LandMotion m = DefaultLand();
  for (const ins::StillInterval& w : d.intervals) {
    const bool first = w.t_end_s <= t0 + m.still_s + 0.5;
    const bool last = w.t_start_s >= t0 + m.duration_s - m.end_still_s - 0.5;
    EXPECT_TRUE(first || last) << w.t_start_s - t0 << " .. " << w.t_end_s - t0;
  }
  KfOptions o = LandOptions(truth);
  o.vehicle.still_intervals = d.intervals;
  o.vehicle.zero_velocity = true;
  o.vehicle.non_holonomic = true;
  const KfResult kf = RunForwardKf(r.imu, r.gnss, r.init, noise, o);
  EXPECT_GT(kf.vehicle.zero_velocity.used, 300);
  const size_t j = EpochAt(kf.trajectory, t0 + m.duration_s - 2.0);
  EXPECT_LT(kf.trajectory[j].v_n.norm(), 0.05);
  EXPECT_LT(kf.nav_std[j].vel_ned_mps.norm(), 0.05f);
  EXPECT_EQ(kf.vehicle.zero_velocity.rejected, 0);

  dopt.use_odometer = false;
  const ins::StillDetection d_no_veto = ins::DetectStill(r.imu, noise, dopt);
  EXPECT_EQ(d_no_veto.intervals.size(), d.intervals.size());
  std::vector<ins::StillInterval> with_false = d.intervals;
  for (double rel : {m.still_s + 60.0, m.still_s + 150.0, m.still_s + 240.0}) {
    ins::StillInterval w;
    w.t_start_s = t0 + rel;
    w.t_end_s = t0 + rel + 3.0;
    with_false.push_back(w);
  }
  std::sort(with_false.begin(), with_false.end(),
            [](const ins::StillInterval& a, const ins::StillInterval& b) {
              return a.t_start_s < b.t_start_s;
            });
  o.vehicle.still_intervals = with_false;
  const KfResult kf2 = RunForwardKf(r.imu, r.gnss, r.init, noise, o);
  EXPECT_GT(kf2.vehicle.zero_velocity.rejected, 10);
  EXPECT_LT(MaxOutageError(truth, kf2), 1.5 * MaxOutageError(truth, kf) + 0.5);
}

// With every land-vehicle update on and the mounting and odometer scale estimated, the
// 15-state NEES (navigation and biases, the marginal of the full covariance) averaged over
// seeds stays inside the chi-square band, before, inside and after the outage.
TEST(VehicleTest, ConsistentWithAllUpdates) {
  LandMotion m;
  m.mounting_rpy_rad = Vec3(0.0, 1.0, 2.0) * math::kDegToRad;
  m.lever_arm_b = Vec3(-1.2, 0.0, 0.6);
  const LandTruth truth = MakeLandTruth(LandStart(), m);
  const imu::ImuNoise noise = MemsNoise();
  constexpr int kSeeds = 16;
  const double times[] = {20.0, 100.0, 180.0, 209.0, 260.0, 320.0};
  double sum = 0.0;
  int count = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const LandRun r = MakeLandRun(truth, noise, 500 + seed, 0.02, 0.02);
    KfOptions o = LandOptions(truth);
    VehicleOptions& v = o.vehicle;
    v.still_intervals = KnownStill(truth, m);
    v.zero_velocity = v.zero_angular_rate = v.non_holonomic = v.odometer.use = true;
    v.estimate_mounting = true;
    v.mounting_std_rad.y() = v.mounting_std_rad.z() = 3.0 * math::kDegToRad;
    v.odometer.scale_std = 0.05;
    v.odometer.std_mps = 0.05;
    v.constraint_point_b_m = m.lever_arm_b;
    const KfResult kf = RunForwardKf(r.imu, r.gnss, r.init, noise, o);
    for (double t : times) {
      const size_t k = StepAt(kf.rts, truth.nav.front().t_s + t);
      const size_t j = EpochAt(kf.trajectory, kf.rts.t_s[k]);
      const Eigen::Matrix<double, 15, 1> e = NavSensorError(
          truth.nav[j], kf.trajectory[j], r.sensors, SensorAt(kf.sensors, kf.rts.t_s[k]).value);
      const Eigen::MatrixXd P = StepCovariance(kf.rts, k).topLeftCorner(15, 15);
      sum += e.dot(P.ldlt().solve(e));
      ++count;
    }
  }
  const double mean = sum / count;
  const int dof_runs = kSeeds;  // each time's average over seeds is chi2(15 kSeeds) / kSeeds
  const double lo = math::ChiSquareQuantile(5e-4, 15.0 * dof_runs) / dof_runs;
  const double hi = math::ChiSquareQuantile(1.0 - 5e-4, 15.0 * dof_runs) / dof_runs;
  std::printf("all land-vehicle updates: mean NEES(15) %.2f in [%.2f, %.2f]\n", mean, lo, hi);
  EXPECT_GT(mean, lo);
  EXPECT_LT(mean, hi);
}

TEST(VehicleTest, BadOptionsThrow) {
  const LandTruth& truth = DefaultLandTruth();
  const imu::ImuNoise noise = MemsNoise();
  const LandRun r = MakeLandRun(truth, noise, 1);
  auto run = [&](const VehicleOptions& v) {
    KfOptions o;
    o.vehicle = v;
    return RunForwardKf(r.imu, r.gnss, r.init, noise, o);
  };
  VehicleOptions v;
  v.non_holonomic = true;
  v.nhc_lateral_std_mps = 0.0;
  EXPECT_THROW(run(v), Error);
  v = VehicleOptions{};
  v.still_intervals = KnownStill(truth, DefaultLand());
  std::swap(v.still_intervals[0], v.still_intervals[1]);
  EXPECT_THROW(run(v), Error);
  v = VehicleOptions{};
  v.mounting_rpy_rad.z() = std::nan("");
  EXPECT_THROW(run(v), Error);
  v = VehicleOptions{};
  v.odometer.use = true;
  v.odometer.scale_std = -1.0;
  EXPECT_THROW(run(v), Error);
}

}  // namespace
}  // namespace memsgins::filter
