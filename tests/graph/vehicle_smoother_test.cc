// The smoother with land-vehicle constraints (smoother.h VehicleConstraints) on the exact
// vehicle motion of vehicle_motion.h: a 300 s drive with a still start and a 12 s stop inside
// a 60 s GNSS outage, the IMU mounted with a lever arm to the rear axle.
//  - the simulated IMU integrates (ins::Integrate) to the simulated trajectory;
//  - noise-free data: with every constraint on (and the mounting estimated) the smoother
//    returns the truth, so the factors' conventions agree with the motion;
//  - consumer and industrial noise (imu/ presets through ImuCorruptor, biases estimated):
//    NHC + ZUPT + ZARU cut the drift of a 60 s outage bracketed by GNSS by a factor > 2.5
//    (the smoother anchors both ends, so the IMU alone already does well; with the
//    constraints measured at the nodes only, 1 Hz here, the factor was 1.6-1.8: the
//    constraints between the nodes carry the information of the KF's 10 Hz updates) and of
//    an open-ended one (the record ends in it, as every outage is for a forward filter) by
//    > 5; the odometer does not make it worse and cuts the along-track error where NHC
//    leaves it;
//  - a mounting 2 deg off in yaw and 1 deg in pitch is estimated within 0.2 deg (and within
//    3 of its std), the odometer scale factor within 0.2 %;
//  - still intervals detected inside Smooth match the true stops;
//  - the block-tridiagonal covariance with the global mounting / odometer blocks matches
//    Ceres' own;
//  - unusable vehicle options throw.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "graph/vehicle_motion.h"
#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/graph/smoother.h"
#include "memsgins/imu/error_model.h"
#include "memsgins/imu/presets.h"
#include "memsgins/ins/strapdown.h"

namespace memsgins::graph {
namespace {

using testing::VehicleMotion;
using testing::VehicleParams;
constexpr double kDeg = math::kDegToRad;

// Time line (relative to t0): still 0-20 s, drive, GNSS outage 150-210 s with a stop at
// 175-187 s inside it, drive to 300 s. Starts and stops take a few seconds (jerk up to
// ~3 m/s^3, as in town). With road_vibration the body rolls on the suspension over road
// unevenness (0.1 and 0.05 deg at 3 and 1.4 m wavelengths: ~2 deg/s at 10 m/s); a roll about
// the forward axis keeps the non-holonomic constraint exact.
VehicleParams DriveParams(const Vec3& mounting_rpy, const Vec3& lever_arm_b, bool road_vibration) {
  VehicleParams vp;
  vp.speed_knots = {{0.0, 0.0},    {20.0, 0.0},   {24.0, 6.0},  {30.0, 10.0}, {60.0, 10.0},
                    {70.0, 15.0},  {110.0, 15.0}, {120.0, 8.0}, {140.0, 8.0}, {150.0, 12.0},
                    {165.0, 12.0}, {171.0, 4.0},  {175.0, 0.0}, {187.0, 0.0}, {191.0, 6.0},
                    {197.0, 10.0}, {230.0, 10.0}, {240.0, 14.0}};
  vp.heading_terms = {Vec3(1.0, 150.0, 0.0), Vec3(0.3, 45.0, 1.0)};
  if (road_vibration) {
    vp.roll_terms.push_back(Vec3(0.1 * kDeg, 0.5, 0.2));
    vp.roll_terms.push_back(Vec3(0.05 * kDeg, 0.23, 1.3));
  }
  vp.mounting_rpy_rad = mounting_rpy;
  vp.lever_arm_b = lever_arm_b;
  return vp;
}

struct Scenario {
  std::string grade = "consumer";  // imu/ preset, or "none" for exact increments
  double imu_dt = 0.01;
  double duration_s = 300.0;
  double outage_start_s = 150.0, outage_end_s = 210.0;
  double gnss_std_m = 0.2;
  bool gnss_noise = true;
  Vec3 mounting_rpy = Vec3::Zero();
  Vec3 lever_arm_b = Vec3(-1.2, 0.1, 0.5);  // IMU -> rear axle
  Vec3 antenna_b = Vec3(0.3, 0.0, -1.2);    // IMU -> GNSS antenna
  double odometer_scale = 0.0;              // true s: wheel speed = forward speed / (1 + s)
  double odometer_noise_mps = 0.0;
  bool road_vibration = true;
  // Keep the preset's scale factors, misalignments and nonlinearity (which the smoother does
  // not estimate): the IMU as it comes, uncalibrated.
  bool uncalibrated = false;
  unsigned seed = 1;
};

struct Generated {
  std::shared_ptr<VehicleMotion> motion;
  SmootherInput input;
  Vec3 gyro_bias = Vec3::Zero(), accel_bias = Vec3::Zero();  // true turn-on biases
  std::vector<ins::StillInterval> true_still;                // where the speed is zero
};

Vec3 Noise3(std::mt19937& rng, const Vec3& sigma) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Vec3(sigma.x() * g(rng), sigma.y() * g(rng), sigma.z() * g(rng));
}

Generated Generate(const Scenario& sc) {
  Generated out;
  out.motion = std::make_shared<VehicleMotion>(
      DriveParams(sc.mounting_rpy, sc.lever_arm_b, sc.road_vibration));
  const VehicleMotion& motion = *out.motion;
  const int n = static_cast<int>(std::lround(sc.duration_s / sc.imu_dt));
  imu::ImuSeries ideal = motion.Series(sc.imu_dt, n);
  std::mt19937 rng(sc.seed);
  SmootherInput& in = out.input;
  if (sc.grade == "none") {
    out.gyro_bias = Vec3(1e-4, -2e-4, 5e-5);
    out.accel_bias = Vec3(0.02, -0.01, 0.03);
    for (auto& s : ideal) {
      s.dtheta_rad += out.gyro_bias * sc.imu_dt;
      s.dv_mps += out.accel_bias * sc.imu_dt;
    }
    in.imu = ideal;
    in.noise.arw = Vec3::Constant(1e-4);
    in.noise.vrw = Vec3::Constant(1e-3);
    in.noise.gyro_bias_rw = Vec3::Constant(1e-6);
    in.noise.accel_bias_rw = Vec3::Constant(1e-5);
  } else {
    // The preset's noise and biases; its scale factors, misalignment and nonlinearity are
    // taken as calibrated away (the smoother estimates biases only).
    imu::ImuErrorModel m = imu::Preset(sc.grade);
    for (imu::TriadErrorModel* t : {&m.gyro, &m.accel}) {
      if (!sc.uncalibrated) {
        t->scale_factor.setZero();
        t->misalignment.setIdentity();
        t->nonlinearity.setZero();
      }
      t->quantization = 0.0;
    }
    imu::ImuCorruptor corruptor(m, sc.seed, sc.imu_dt);
    in.imu = corruptor.Apply(ideal);
    out.gyro_bias = m.gyro.bias;
    out.accel_bias = m.accel.bias;
    // Over a few minutes the 1 h Gauss-Markov biases are random walks of the GM's driving
    // density sqrt(2 sigma^2 / tau).
    const imu::ImuNoise nm = imu::NoiseFromModel(m);
    in.noise.arw = nm.arw;
    in.noise.vrw = nm.vrw;
    in.noise.gyro_bias_rw =
        imu::GaussMarkovDrivingDensity(nm.gyro_bias_std, nm.corr_time_s).cwiseSqrt();
    in.noise.accel_bias_rw =
        imu::GaussMarkovDrivingDensity(nm.accel_bias_std, nm.corr_time_s).cwiseSqrt();
  }
  for (size_t k = 0; k < in.imu.size(); ++k) {
    in.imu[k].odometer_mps = ideal[k].odometer_mps / (1.0 + sc.odometer_scale) +
                             sc.odometer_noise_mps * Noise3(rng, Vec3::Ones()).x();
  }
  // GNSS antenna fixes at 1 Hz outside the outage.
  const double t0 = motion.t0_s();
  for (double rel = 0.0; rel <= sc.duration_s + 1e-9; rel += 1.0) {
    if (rel >= sc.outage_start_s && rel < sc.outage_end_s) continue;
    const auto k = motion.At(t0 + rel);
    ins::GnssSample fix;
    fix.t_s = t0 + rel;
    fix.llh = earth::GeodeticFromEcef(k.p_e + k.R_eb * sc.antenna_b);
    if (sc.gnss_noise) {
      fix.llh = earth::GeodeticAddNed(fix.llh, Noise3(rng, Vec3(1.0, 1.0, 1.5) * sc.gnss_std_m));
    }
    fix.std_ned_m = Vec3(1.0, 1.0, 1.5) * sc.gnss_std_m;
    in.gnss.push_back(fix);
  }
  in.lever_arm_b = sc.antenna_b;
  // Prior at the truth; biases unknown to twice the turn-on magnitude.
  in.prior.value.state = motion.State(t0);
  in.prior.pos_std_ned_m = Vec3::Constant(1.0);
  in.prior.vel_std_ned_mps = Vec3::Constant(0.1);
  in.prior.att_std_ned_rad = Vec3(0.02, 0.02, 0.1);
  in.prior.gyro_bias_std = Vec3::Constant(2.0 * out.gyro_bias.cwiseAbs().maxCoeff());
  in.prior.accel_bias_std = Vec3::Constant(2.0 * out.accel_bias.cwiseAbs().maxCoeff());
  // Initial guess: the truth perturbed at 10 Hz, biases off by 10 % (what a KF would give).
  for (size_t k = 0; k < in.imu.size(); k += 10) {
    BiasedNavState g;
    g.state = motion.State(in.imu[k].t_s);
    g.state.llh = earth::GeodeticAddNed(g.state.llh, Noise3(rng, Vec3(1.0, 1.0, 0.5)));
    g.state.v_n += Noise3(rng, Vec3::Constant(0.1));
    g.state.q_nb = math::ExpQuat(Noise3(rng, Vec3(0.005, 0.005, 0.02))) * g.state.q_nb;
    g.gyro_bias = 0.9 * out.gyro_bias;
    g.accel_bias = 0.9 * out.accel_bias;
    in.initial_guess.push_back(g);
  }
  // The true stops (speed exactly zero): the knots with zero speed at both ends.
  const auto& K = motion.params().speed_knots;
  for (size_t k = 1; k < K.size(); ++k) {
    if (K[k - 1].second == 0.0 && K[k].second == 0.0) {
      ins::StillInterval iv;
      iv.t_start_s = t0 + K[k - 1].first;
      iv.t_end_s = t0 + K[k].first;
      out.true_still.push_back(iv);
    }
  }
  return out;
}

const Generated& Cached(const Scenario& sc, const std::string& key) {
  static std::map<std::string, Generated> cache;
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, Generate(sc)).first;
  return it->second;
}

struct Drift {
  double max_outage_h_m = 0.0;  // max horizontal error inside the outage (dense output)
  double max_along_m = 0.0, max_cross_m = 0.0;  // its components along / across the track
  double rms_h_m = 0.0;                         // over the whole record
  double max_att_deg = 0.0;
};

Drift Errors(const SmootherResult& r, const Generated& g, const Scenario& sc) {
  Drift d;
  const double t0 = g.motion->t0_s();
  double sum = 0.0;
  int count = 0;
  for (size_t k = 0; k < r.dense.size(); k += 5) {
    const ins::NavState& est = r.dense[k].state;
    const ins::NavState truth = g.motion->State(est.t_s);
    const double e = earth::NedOffset(truth.llh, est.llh).head<2>().norm();
    const double rel = est.t_s - t0;
    if (rel >= sc.outage_start_s && rel <= sc.outage_end_s) {
      d.max_outage_h_m = std::max(d.max_outage_h_m, e);
      const Vec3 err = earth::NedOffset(truth.llh, est.llh);
      const double yaw = math::EulerFromQuat(truth.q_nb).z();
      const double along = std::cos(yaw) * err.x() + std::sin(yaw) * err.y();
      const double cross = -std::sin(yaw) * err.x() + std::cos(yaw) * err.y();
      d.max_along_m = std::max(d.max_along_m, std::abs(along));
      d.max_cross_m = std::max(d.max_cross_m, std::abs(cross));
    }
    d.max_att_deg =
        std::max(d.max_att_deg, math::LogQuat(est.q_nb * truth.q_nb.conjugate()).norm() / kDeg);
    sum += e * e;
    ++count;
  }
  d.rms_h_m = std::sqrt(sum / std::max(1, count));
  return d;
}

VehicleConstraints AllConstraints(const Scenario& sc, bool odometer) {
  VehicleConstraints vc;
  vc.zero_velocity = true;
  vc.zero_velocity_std_mps = 0.01;
  vc.zero_angular_rate = true;
  vc.non_holonomic = true;
  vc.odometer.use = odometer;
  vc.odometer.std_mps = 0.05;
  vc.odometer.scale_std = 0.05;
  vc.constraint_point_b_m = sc.lever_arm_b;
  vc.mounting_rpy_rad = sc.mounting_rpy;
  return vc;
}

// Exact increments (plus constant biases), exact GNSS, a mounting with roll, pitch and yaw.
Scenario ExactScenario() {
  Scenario sc;
  sc.grade = "none";
  sc.gnss_noise = false;
  sc.gnss_std_m = 0.05;
  sc.mounting_rpy = Vec3(0.5, 1.0, 2.0) * kDeg;
  sc.road_vibration = false;
  return sc;
}

TEST(VehicleSmoother, SimulatedImuIntegratesToTheSimulatedTrajectory) {
  // Unaided over 300 s and 3.4 km: the strapdown's own error is ~1e-4 m on the smooth road;
  // the road vibration (roll at up to 10 Hz, sampled at 100 Hz) costs a few cm in sculling.
  for (bool vibration : {false, true}) {
    Scenario sc = ExactScenario();
    sc.road_vibration = vibration;
    const Generated g = vibration ? Generate(sc) : Cached(sc, "exact");
    imu::ImuSeries imu = g.input.imu;
    for (auto& s : imu) {  // remove the added biases
      s.dtheta_rad -= g.gyro_bias * sc.imu_dt;
      s.dv_mps -= g.accel_bias * sc.imu_dt;
    }
    const ins::Trajectory tr = ins::Integrate(g.motion->State(imu.front().t_s), imu);
    double worst = 0.0, worst_att = 0.0;
    for (size_t k = 0; k < tr.size(); k += 100) {
      const ins::NavState truth = g.motion->State(tr[k].t_s);
      worst = std::max(worst, earth::NedOffset(truth.llh, tr[k].llh).norm());
      worst_att = std::max(worst_att, math::LogQuat(tr[k].q_nb * truth.q_nb.conjugate()).norm());
    }
    std::printf(
        "strapdown of the exact vehicle IMU over 300 s (vibration %d): max pos %.3e m, "
        "att %.3e deg\n",
        vibration, worst, worst_att / kDeg);
    EXPECT_LT(worst, vibration ? 0.2 : 1e-3);
    EXPECT_LT(worst_att, 1e-3 * kDeg);
  }
}

TEST(VehicleSmoother, NoiseFreeConstraintsAgreeWithTheTruth) {
  const Scenario sc = ExactScenario();
  const Generated& g = Cached(sc, "exact");
  SmootherInput in = g.input;
  in.still_intervals = g.true_still;
  SmootherOptions opt;
  opt.vehicle = AllConstraints(sc, true);
  opt.vehicle.zero_velocity_std_mps = 1e-3;
  opt.vehicle.estimate_mounting = true;
  opt.vehicle.mounting_rpy_rad = Vec3::Zero();  // start 2 deg off
  const SmootherResult r = Smooth(in, opt);
  const Drift d = Errors(r, g, sc);
  const Vec3 dm = (r.mounting_rpy_rad - sc.mounting_rpy) / kDeg;
  std::printf(
      "noise-free, all constraints: outage max %.2e m, att %.2e deg, mounting error "
      "(%.1e %.1e %.1e) deg, odometer scale %.1e; %d ZUPT %d ZARU %d NHC %d odo\n",
      d.max_outage_h_m, d.max_att_deg, dm.x(), dm.y(), dm.z(), r.odometer_scale,
      r.num_zero_velocity, r.num_zero_angular_rate, r.num_nhc, r.num_odometer);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(d.max_outage_h_m, 0.01);
  EXPECT_LT(d.max_att_deg, 2e-3);
  // The forward axis of the vehicle in the body is found; roll is unobservable and stays at
  // its prior (smoother.h), pitch and yaw absorbing the second-order coupling.
  const Vec3 fwd_true = math::DcmFromEuler(sc.mounting_rpy).transpose() * Vec3::UnitX();
  const Vec3 fwd_est = math::DcmFromEuler(r.mounting_rpy_rad).transpose() * Vec3::UnitX();
  const double fwd_err_deg = std::acos(std::min(1.0, fwd_true.dot(fwd_est))) / kDeg;
  std::printf("  forward-axis error %.2e deg, roll %.2e deg (std %.3f deg)\n", fwd_err_deg,
              r.mounting_rpy_rad.x() / kDeg, r.mounting_rpy_std_rad.x() / kDeg);
  EXPECT_LT(fwd_err_deg, 1e-3);
  EXPECT_LT(std::abs(dm.y()), 0.03);
  EXPECT_LT(std::abs(dm.z()), 0.03);
  EXPECT_LT(std::abs(r.mounting_rpy_rad.x()), 0.01 * kDeg);
  EXPECT_NEAR(r.mounting_rpy_std_rad.x(), opt.vehicle.mounting_std_rad.x(),
              0.01 * opt.vehicle.mounting_std_rad.x());
  EXPECT_LT(std::abs(r.odometer_scale), 5e-5);
  EXPECT_GT(r.num_zero_velocity, 20);
  EXPECT_GT(r.num_zero_angular_rate, 20);
  EXPECT_GT(r.num_nhc, 200);
  EXPECT_EQ(r.num_nhc, r.num_odometer);
  EXPECT_EQ(static_cast<size_t>(r.num_nhc + r.num_zero_velocity), r.nodes.size());
  EXPECT_TRUE(r.covariance_ok);
  EXPECT_TRUE(r.mounting_rpy_std_rad.allFinite());
}

// Two kinds of 60 s outage: bracketed by GNSS (150-210 s, the smoother's case: both ends
// are anchored, so the IMU alone already does well) and open-ended at the end of the record
// (180-240 s, data end at 240 s: what a forward filter faces in every outage). Both hold a stop
// (175-187 s).
struct OutageCase {
  const char* grade;
  bool uncalibrated;
  bool open_ended;
  double min_ratio;  // required none / (NHC + ZUPT + ZARU) drift ratio
};
class VehicleOutage : public ::testing::TestWithParam<OutageCase> {};

TEST_P(VehicleOutage, NhcAndZuptCutTheOutageDrift) {
  const OutageCase c = GetParam();
  Scenario sc;
  sc.grade = c.grade;
  sc.uncalibrated = c.uncalibrated;
  sc.odometer_noise_mps = 0.05;
  sc.odometer_scale = 0.01;
  if (c.open_ended) {
    sc.duration_s = 240.0;
    sc.outage_start_s = 180.0;
    sc.outage_end_s = 1e9;
  }
  const Generated g = Generate(sc);
  const SmootherResult r0 = Smooth(g.input, SmootherOptions{});
  SmootherOptions nhc;
  nhc.vehicle = AllConstraints(sc, false);  // intervals detected inside Smooth
  const SmootherResult r1 = Smooth(g.input, nhc);
  SmootherOptions odo;
  odo.vehicle = AllConstraints(sc, true);
  const SmootherResult r2 = Smooth(g.input, odo);
  const Drift d0 = Errors(r0, g, sc), d1 = Errors(r1, g, sc), d2 = Errors(r2, g, sc);
  std::printf(
      "%s%s, %s 60 s outage, max horizontal error: none %.2f m, NHC+ZUPT+ZARU %.2f m "
      "(ratio %.1f), + odometer %.2f m (ratio %.1f); odometer scale %.4f (true %.4f); "
      "times %.2f %.2f %.2f s\n",
      sc.grade.c_str(), sc.uncalibrated ? " (uncalibrated)" : "",
      c.open_ended ? "open-ended" : "bracketed", d0.max_outage_h_m, d1.max_outage_h_m,
      d0.max_outage_h_m / d1.max_outage_h_m, d2.max_outage_h_m,
      d0.max_outage_h_m / d2.max_outage_h_m, r2.odometer_scale, sc.odometer_scale, r0.total_time_s,
      r1.total_time_s, r2.total_time_s);
  std::printf("  along / cross track: none %.2f / %.2f, NHC %.2f / %.2f, odometer %.2f / %.2f m\n",
              d0.max_along_m, d0.max_cross_m, d1.max_along_m, d1.max_cross_m, d2.max_along_m,
              d2.max_cross_m);
  EXPECT_GT(d0.max_outage_h_m, c.min_ratio * d1.max_outage_h_m);
  // Bracketed, the drift with NHC is close to the GNSS-aided error at the outage's ends: the
  // odometer adds little there; open-ended, it cuts the along-track drift.
  EXPECT_LT(d2.max_outage_h_m, 1.05 * d1.max_outage_h_m + 0.01);
  EXPECT_LT(d2.max_along_m, d1.max_along_m + 0.01);
  EXPECT_NEAR(r2.odometer_scale, sc.odometer_scale, 2e-3);
  // The detected stops (shrunk by the margin, smoother.h) are the true ones: the vehicle
  // moves at less than 1 cm/s at their ends, and they miss less than the detector's window
  // (1 s) and the two margins (0.3 s) of each stop.
  ASSERT_EQ(r1.still_intervals.size(), g.true_still.size());
  for (size_t k = 0; k < g.true_still.size(); ++k) {
    const ins::StillInterval& iv = r1.still_intervals[k];
    std::printf("  stop [%.2f, %.2f] s used as [%.2f, %.2f] s\n",
                g.true_still[k].t_start_s - g.motion->t0_s(),
                g.true_still[k].t_end_s - g.motion->t0_s(), iv.t_start_s - g.motion->t0_s(),
                iv.t_end_s - g.motion->t0_s());
    for (double t : {iv.t_start_s, iv.t_end_s}) {
      double sigma, speed, sdot;
      g.motion->Speed(std::max(t, g.motion->t0_s()), &sigma, &speed, &sdot);
      EXPECT_LT(speed, 0.01) << k;
    }
    EXPECT_GT(iv.t_end_s - iv.t_start_s, g.true_still[k].t_end_s - g.true_still[k].t_start_s - 1.6)
        << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Grades, VehicleOutage,
                         ::testing::Values(OutageCase{"industrial", false, false, 2.5},
                                           OutageCase{"consumer", false, false, 2.5},
                                           OutageCase{"industrial", false, true, 5.0},
                                           OutageCase{"consumer", false, true, 5.0},
                                           OutageCase{"consumer", true, true, 5.0}));

class VehicleMounting : public ::testing::TestWithParam<const char*> {};

TEST_P(VehicleMounting, MountingAndOdometerScaleAreEstimated) {
  Scenario sc;
  sc.grade = GetParam();
  sc.mounting_rpy = Vec3(0.0, 1.0, 2.0) * kDeg;
  sc.outage_start_s = sc.outage_end_s = -1.0;  // GNSS throughout
  sc.odometer_scale = 0.02;
  sc.odometer_noise_mps = 0.05;
  sc.seed = 3;
  const Generated& g = Cached(sc, std::string("mounting-") + sc.grade);
  SmootherOptions opt;
  opt.vehicle = AllConstraints(sc, true);
  opt.vehicle.mounting_rpy_rad = Vec3::Zero();
  opt.vehicle.estimate_mounting = true;
  const SmootherResult r = Smooth(g.input, opt);
  const Vec3 err = (r.mounting_rpy_rad - sc.mounting_rpy) / kDeg;
  const Vec3 sd = r.mounting_rpy_std_rad / kDeg;
  std::printf(
      "%s: mounting error roll %.3f pitch %.3f yaw %.3f deg (std %.3f %.3f %.3f), "
      "odometer scale %.5f +- %.5f (true %.3f)\n",
      sc.grade.c_str(), err.x(), err.y(), err.z(), sd.x(), sd.y(), sd.z(), r.odometer_scale,
      r.odometer_scale_std, sc.odometer_scale);
  EXPECT_LT(std::abs(err.y()), 0.2);
  EXPECT_LT(std::abs(err.z()), 0.2);
  EXPECT_LT(std::abs(err.y()), 3.0 * sd.y() + 0.02);
  EXPECT_LT(std::abs(err.z()), 3.0 * sd.z() + 0.02);
  EXPECT_NEAR(r.odometer_scale, sc.odometer_scale, 2e-3);
  EXPECT_LT(std::abs(r.odometer_scale - sc.odometer_scale), 3.0 * r.odometer_scale_std + 2e-4);
  // Without the estimate, the 2 deg yaw offset puts 2 deg x 15 m/s = 0.5 m/s into the
  // lateral constraint: the solution is worse.
  SmootherOptions fixed = opt;
  fixed.vehicle.estimate_mounting = false;
  const SmootherResult rf = Smooth(g.input, fixed);
  std::printf("  cost estimated %.1f (%d it, conv %d), fixed at zero %.1f (%d it, conv %d)\n",
              r.final_cost, r.iterations, r.converged, rf.final_cost, rf.iterations, rf.converged);
  EXPECT_GT(rf.final_cost, 2.0 * r.final_cost);
}

INSTANTIATE_TEST_SUITE_P(Grades, VehicleMounting, ::testing::Values("industrial", "consumer"));

TEST(VehicleSmoother, CovarianceWithGlobalBlocksMatchesCeres) {
  Scenario sc;
  sc.grade = "industrial";
  sc.duration_s = 60.0;
  sc.outage_start_s = 35.0;
  sc.outage_end_s = 50.0;
  sc.mounting_rpy = Vec3(0.0, 1.0, 2.0) * kDeg;
  sc.odometer_noise_mps = 0.05;
  const Generated g = Generate(sc);
  SmootherOptions opt;
  opt.vehicle = AllConstraints(sc, true);
  opt.vehicle.estimate_mounting = true;
  opt.dense_output = false;
  const SmootherResult a = Smooth(g.input, opt);
  opt.covariance = CovarianceMethod::kCeresSparseQr;
  const SmootherResult b = Smooth(g.input, opt);
  ASSERT_TRUE(a.covariance_ok);
  ASSERT_TRUE(b.covariance_ok);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  auto rel = [](const Vec3& x, const Vec3& y) {
    return ((x - y).cwiseAbs().array() / y.array()).maxCoeff();
  };
  double worst = 0.0;
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    worst = std::max({worst, rel(a.nodes[i].pos_std_ned_m, b.nodes[i].pos_std_ned_m),
                      rel(a.nodes[i].vel_std_ned_mps, b.nodes[i].vel_std_ned_mps),
                      rel(a.nodes[i].att_std_ned_rad, b.nodes[i].att_std_ned_rad),
                      rel(a.nodes[i].gyro_bias_std, b.nodes[i].gyro_bias_std),
                      rel(a.nodes[i].accel_bias_std, b.nodes[i].accel_bias_std)});
  }
  worst = std::max(worst, rel(a.mounting_rpy_std_rad, b.mounting_rpy_std_rad));
  worst =
      std::max(worst, std::abs(a.odometer_scale_std - b.odometer_scale_std) / b.odometer_scale_std);
  std::printf("block-tridiagonal + globals vs Ceres SPARSE_QR: worst relative std diff %.2e\n",
              worst);
  EXPECT_LT(worst, 1e-5);
  // The globals' correction matters: without it the mounting-correlated states would be too
  // confident. Compare against holding the mounting fixed.
  opt.covariance = CovarianceMethod::kBlockTridiagonal;
  opt.vehicle.estimate_mounting = false;
  opt.vehicle.mounting_rpy_rad = a.mounting_rpy_rad;
  const SmootherResult c = Smooth(g.input, opt);
  EXPECT_TRUE(std::isnan(c.mounting_rpy_std_rad.x()));
  double larger = 0.0;
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    larger = std::max(larger, a.nodes[i].att_std_ned_rad.z() / c.nodes[i].att_std_ned_rad.z());
  }
  EXPECT_GT(larger, 1.01);
}

TEST(VehicleSmoother, RejectsUnusableVehicleOptions) {
  Scenario sc;
  sc.grade = "none";
  sc.duration_s = 10.0;
  const Generated g = Generate(sc);
  {
    SmootherOptions opt;
    opt.vehicle.non_holonomic = true;
    opt.vehicle.nhc_lateral_std_mps = 0.0;
    EXPECT_THROW(Smooth(g.input, opt), Error);
  }
  {
    SmootherOptions opt;
    opt.vehicle.odometer.use = true;
    opt.vehicle.odometer.scale_std = std::nan("");
    EXPECT_THROW(Smooth(g.input, opt), Error);
  }
  {
    SmootherOptions opt;
    opt.vehicle.non_holonomic = true;
    opt.vehicle.estimate_mounting = true;
    opt.vehicle.mounting_std_rad.y() = -1.0;
    EXPECT_THROW(Smooth(g.input, opt), Error);
  }
  {
    SmootherOptions opt;
    opt.vehicle.zero_velocity = true;
    SmootherInput in = g.input;
    ins::StillInterval a, b;
    a.t_start_s = 10.0;
    a.t_end_s = 20.0;
    b.t_start_s = 15.0;
    b.t_end_s = 25.0;
    in.still_intervals = std::vector<ins::StillInterval>{a, b};  // overlapping
    EXPECT_THROW(Smooth(in, opt), Error);
  }
}

}  // namespace
}  // namespace memsgins::graph
