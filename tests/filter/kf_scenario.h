// Small synthetic scenarios for the filter tests (the simulator lives in sim/, which the
// filter layer does not link). The truth is the strapdown mechanization itself run on clean
// increments, so truth and filter share one model by construction; the filter then sees the
// increments corrupted by the model it assumes, f_out = (1 + s)(f + b + w).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "memsgins/earth/earth.h"
#include "memsgins/filter/kf.h"
#include "memsgins/imu/random.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/strapdown.h"

namespace memsgins::filter::kftest {

using math::Mat3;
using math::Quat;
using math::Vec3;

struct Motion {
  double rate_hz = 100.0;
  double duration_s = 120.0;
  Vec3 accel_n = Vec3::Zero();  // commanded NED acceleration [m/s^2]
  double yaw_rate_rad_s = 0.0;  // commanded body yaw rate
  // A gentle weave (sinusoidal lateral acceleration and yaw rate) for observability.
  double weave_amp_mps2 = 0.0;
  double weave_period_s = 20.0;
};

struct Truth {
  imu::ImuSeries imu;   // clean increments, imu[0] ends at the start time
  ins::Trajectory nav;  // truth at every IMU epoch
};

inline ins::NavState StartState(double t0 = 1000.0) {
  ins::NavState s;
  s.t_s = t0;
  s.llh = Vec3(30.5 * math::kDegToRad, 114.3 * math::kDegToRad, 25.0);
  s.v_n = Vec3(10.0, 2.0, 0.0);
  s.q_nb = math::QuatFromEuler(Vec3(0.01, -0.02, std::atan2(2.0, 10.0)));
  return s;
}

// Increments that drive the mechanization along the commanded motion, built from the truth
// state at the start of each interval; the truth is then the mechanization of exactly them.
inline Truth MakeTruth(const ins::NavState& start, const Motion& m) {
  Truth out;
  const double dt = 1.0 / m.rate_hz;
  const size_t n = static_cast<size_t>(std::llround(m.duration_s * m.rate_hz)) + 1;
  out.imu.reserve(n);
  out.nav.reserve(n);
  ins::NavState s = start;
  imu::ImuSample prev;
  prev.t_s = start.t_s;
  prev.dtheta_rad = Vec3::Zero();
  prev.dv_mps = Vec3::Zero();
  // imu[0] only marks t_0 (its increments are not integrated by the filter).
  out.imu.push_back(prev);
  out.nav.push_back(s);
  double prev_dt = 0.0;
  for (size_t k = 1; k < n; ++k) {
    const double t_rel = (k - 1) * dt;
    const Vec3 w_ie = earth::EarthRateNed(s.llh.x());
    const Vec3 w_en = earth::TransportRateNed(s.llh.x(), s.llh.z(), s.v_n);
    const Vec3 g_n = earth::GravityNed(s.llh.x(), s.llh.z());
    const Mat3 R = s.q_nb.toRotationMatrix();
    Vec3 a_n = m.accel_n;
    double yaw_rate = m.yaw_rate_rad_s;
    if (m.weave_amp_mps2 != 0.0) {
      const double ph = 2.0 * math::kPi * t_rel / m.weave_period_s;
      const Vec3 lateral = R * Vec3(0.0, 1.0, 0.0);
      a_n += m.weave_amp_mps2 * std::sin(ph) * lateral;
      yaw_rate += m.weave_amp_mps2 * std::sin(ph) / std::max(1.0, s.v_n.norm());
    }
    const Vec3 f_n = a_n - g_n + (2.0 * w_ie + w_en).cross(s.v_n);
    const Vec3 omega_b = R.transpose() * (w_ie + w_en) + Vec3(0.0, 0.0, yaw_rate);
    imu::ImuSample cur;
    cur.t_s = start.t_s + k * dt;
    cur.dtheta_rad = omega_b * dt;
    cur.dv_mps = R.transpose() * f_n * dt;
    s = ins::StrapdownStep(s, prev, prev_dt, cur);
    out.imu.push_back(cur);
    out.nav.push_back(s);
    prev = cur;
    prev_dt = dt;
  }
  return out;
}

struct SensorTruth {
  Vec3 gyro_bias = Vec3::Zero();
  Vec3 accel_bias = Vec3::Zero();
  Vec3 gyro_scale = Vec3::Zero();
  Vec3 accel_scale = Vec3::Zero();
};

inline Vec3 Normal3(imu::GaussianRng& rng) {
  return Vec3(rng.Normal(), rng.Normal(), rng.Normal());
}

// Corrupts clean increments: raw = (1 + s)(x + b dt + w), w ~ N(0, density^2 dt). Biases
// are random constants here (the noise's corr_time_s should be infinity for consistency).
inline imu::ImuSeries Corrupt(const imu::ImuSeries& clean, const SensorTruth& e,
                              const imu::ImuNoise& noise, imu::GaussianRng& rng) {
  imu::ImuSeries out = clean;
  for (size_t k = 1; k < clean.size(); ++k) {
    const double dt = clean[k].t_s - clean[k - 1].t_s;
    const double sq = std::sqrt(dt);
    const Vec3 wg = noise.arw.cwiseProduct(Normal3(rng)) * sq;
    const Vec3 wa = noise.vrw.cwiseProduct(Normal3(rng)) * sq;
    out[k].dtheta_rad =
        (Vec3::Ones() + e.gyro_scale).cwiseProduct(clean[k].dtheta_rad + e.gyro_bias * dt + wg);
    out[k].dv_mps =
        (Vec3::Ones() + e.accel_scale).cwiseProduct(clean[k].dv_mps + e.accel_bias * dt + wa);
  }
  return out;
}

// GNSS fixes of the antenna every period_s from t0 + offset_s, with white noise std.
inline ins::GnssSeries MakeGnss(const Truth& truth, double period_s, double offset_s,
                                const Vec3& std_ned_m, const Vec3& lever_b, imu::GaussianRng& rng) {
  ins::GnssSeries out;
  const double t0 = truth.nav.front().t_s, t1 = truth.nav.back().t_s;
  const double dt = truth.nav[1].t_s - t0;
  for (double t = t0 + offset_s; t <= t1 + 1e-9; t += period_s) {
    // Truth at t: nearest IMU epoch at or before, advanced linearly (epochs off the grid).
    const size_t k = std::min(truth.nav.size() - 1, static_cast<size_t>((t - t0) / dt + 1e-9));
    const ins::NavState& a = truth.nav[k];
    const ins::NavState& b = truth.nav[std::min(k + 1, truth.nav.size() - 1)];
    const double w = (b.t_s > a.t_s) ? (t - a.t_s) / (b.t_s - a.t_s) : 0.0;
    const Vec3 d_ab = earth::NedOffset(a.llh, b.llh);
    const Quat q = a.q_nb.slerp(w, b.q_nb);
    ins::GnssSample g;
    g.t_s = t;
    const Vec3 offset =
        w * d_ab + q.toRotationMatrix() * lever_b + std_ned_m.cwiseProduct(Normal3(rng));
    g.llh = earth::GeodeticAddNed(a.llh, offset);
    g.std_ned_m = std_ned_m;
    out.push_back(g);
  }
  return out;
}

// Gives each fix the antenna's velocity relative to the Earth, v_n + R_nb (w x l_b) with
// w = omega_eb^b from the clean increments of the record around it, plus white noise std.
inline void AddGnssVelocity(const Truth& truth, const Vec3& vel_std_ned_mps, const Vec3& lever_b,
                            imu::GaussianRng& rng, ins::GnssSeries* fixes) {
  const double t0 = truth.nav.front().t_s;
  const double dt = truth.nav[1].t_s - t0;
  for (ins::GnssSample& g : *fixes) {
    const size_t k =
        std::min(truth.nav.size() - 2, static_cast<size_t>((g.t_s - t0) / dt + 1e-9));
    const ins::NavState& a = truth.nav[k];
    const ins::NavState& b = truth.nav[k + 1];
    const double w = (g.t_s - a.t_s) / (b.t_s - a.t_s);
    const Mat3 R_nb = a.q_nb.slerp(w, b.q_nb).toRotationMatrix();
    const Vec3 omega_ib_b = truth.imu[k + 1].dtheta_rad / dt;
    const Vec3 omega_eb_b = omega_ib_b - R_nb.transpose() * earth::EarthRateNed(a.llh.x());
    g.has_velocity = true;
    g.v_ned_mps = (1.0 - w) * a.v_n + w * b.v_n + R_nb * omega_eb_b.cross(lever_b) +
                  vel_std_ned_mps.cwiseProduct(Normal3(rng));
    g.vel_std_ned_mps = vel_std_ned_mps;
  }
}

// A MEMS-like noise set with random-constant biases.
inline imu::ImuNoise MemsNoise() {
  imu::ImuNoise n;
  n.arw = Vec3::Constant(0.2 * math::kDegToRad / 60.0);               // 0.2 deg/sqrt(h)
  n.vrw = Vec3::Constant(0.1 / 60.0);                                 // 0.1 m/s/sqrt(h)
  n.gyro_bias_std = Vec3::Constant(20.0 * math::kDegToRad / 3600.0);  // 20 deg/h
  n.accel_bias_std = Vec3::Constant(5e-3);                            // ~0.5 mg
  n.corr_time_s = imu::kInfinity;
  return n;
}

// The 15-state error of an estimate against the truth (error_state.h conventions).
inline Eigen::Matrix<double, 15, 1> NavSensorError(const ins::NavState& truth,
                                                   const ins::NavState& est,
                                                   const SensorTruth& sensor_truth,
                                                   const SensorErrors& sensor_est) {
  Eigen::Matrix<double, 15, 1> e;
  e.segment<3>(kAtt) = math::LogQuat(truth.q_nb * est.q_nb.conjugate());
  e.segment<3>(kVel) = truth.v_n - est.v_n;
  e.segment<3>(kPos) = earth::NedOffset(est.llh, truth.llh);
  e.segment<3>(kGyroBias) = sensor_truth.gyro_bias - sensor_est.gyro_bias;
  e.segment<3>(kAccelBias) = sensor_truth.accel_bias - sensor_est.accel_bias;
  return e;
}

// An initial state drawn around the truth with the init's std.
inline KfInit DrawInit(const ins::NavState& truth0, const imu::ImuNoise& noise,
                       imu::GaussianRng& rng) {
  KfInit init;
  init.pos_std_ned_m = Vec3(2.0, 2.0, 3.0);
  init.vel_std_ned_mps = Vec3::Constant(0.2);
  init.att_std_rad = Vec3(0.2, 0.2, 1.0) * math::kDegToRad;
  init.sensors_std = SensorStdFromNoise(noise);
  init.nav = truth0;
  init.nav.llh = earth::GeodeticAddNed(truth0.llh, -init.pos_std_ned_m.cwiseProduct(Normal3(rng)));
  init.nav.v_n = truth0.v_n - init.vel_std_ned_mps.cwiseProduct(Normal3(rng));
  // R_true = Exp(phi) R_est  ->  R_est = Exp(-phi) R_true.
  init.nav.q_nb =
      (math::ExpQuat(-init.att_std_rad.cwiseProduct(Normal3(rng))) * truth0.q_nb).normalized();
  return init;
}

inline SensorTruth DrawSensors(const imu::ImuNoise& noise, imu::GaussianRng& rng) {
  SensorTruth s;
  s.gyro_bias = noise.gyro_bias_std.cwiseProduct(Normal3(rng));
  s.accel_bias = noise.accel_bias_std.cwiseProduct(Normal3(rng));
  return s;
}

}  // namespace memsgins::filter::kftest

namespace memsgins::filter::kftest {

struct ScenarioSetup {
  double gnss_period_s = 1.0;
  double gnss_offset_s = 0.0;
  Vec3 gnss_std_ned_m = Vec3(0.5, 0.5, 1.0);
  Vec3 lever_b = Vec3::Zero();
  imu::ImuNoise noise = MemsNoise();
  KfOptions options;
};

struct ScenarioRun {
  SensorTruth sensors;
  KfInit init;
  ins::GnssSeries gnss;
  imu::ImuSeries imu;
  KfResult kf;
};

// One seeded run over a precomputed truth: random-constant sensor errors, noisy increments,
// noisy GNSS at the antenna, an initial state drawn around the truth, the forward filter.
inline ScenarioRun RunSeed(const Truth& truth, const ScenarioSetup& setup, std::uint64_t seed) {
  imu::GaussianRng rng(imu::MixSeed(seed, 17));
  ScenarioRun r;
  r.sensors = DrawSensors(setup.noise, rng);
  r.imu = Corrupt(truth.imu, r.sensors, setup.noise, rng);
  r.gnss = MakeGnss(truth, setup.gnss_period_s, setup.gnss_offset_s, setup.gnss_std_ned_m,
                    setup.lever_b, rng);
  r.init = DrawInit(truth.nav.front(), setup.noise, rng);
  r.init.sensors.lever_arm_b = setup.lever_b;
  r.kf = RunForwardKf(r.imu, r.gnss, r.init, setup.noise, setup.options);
  return r;
}

// Index of the step at time t (the closest one).
inline size_t StepAt(const RtsStorage& s, double t) {
  size_t best = 0;
  for (size_t k = 0; k < s.Steps(); ++k) {
    if (std::abs(s.t_s[k] - t) < std::abs(s.t_s[best] - t)) best = k;
  }
  return best;
}

// Index of the output epoch at time t (the closest one).
inline size_t EpochAt(const ins::Trajectory& traj, double t) {
  const double t0 = traj.front().t_s;
  const double dt = traj[1].t_s - t0;
  return std::min(traj.size() - 1, static_cast<size_t>(std::llround((t - t0) / dt)));
}

}  // namespace memsgins::filter::kftest

namespace memsgins::filter::kftest {

// A land vehicle: the vehicle frame v (forward-right-down) has yaw psi(t) and pitch theta(t)
// and no roll; its constraint point moves along its forward axis at speed s(t):
//   v_point = R_nv (s, 0, 0),   R_nv = Rz(psi) Ry(theta).
// The IMU is mounted with R_vb = DcmFromEuler(mounting) (filter/vehicle.h), R_nb = R_nv R_vb,
// at lever arm l_b from the constraint point's IMU-side description (the point is at l_b from
// the IMU centre), so v_imu = v_point - R_nb (omega_eb^b x l_b).
// Profile: still for still_s, a raised-cosine ramp to cruise_mps over ramp_s, cruise with a
// weave in heading (amplitude heading_amp_rad, period heading_period_s) and gentle hills
// (pitch amplitude pitch_amp_rad, period pitch_period_s), a ramp down ending stop_ramp_end_s
// before the end, then still again.
struct LandMotion {
  double rate_hz = 100.0;
  double duration_s = 330.0;
  double still_s = 30.0;
  double ramp_s = 10.0;
  double cruise_mps = 10.0;
  double end_still_s = 20.0;
  double heading_amp_rad = 0.8;
  double heading_period_s = 70.0;
  double pitch_amp_rad = 0.03;
  double pitch_period_s = 50.0;
  Vec3 mounting_rpy_rad = Vec3::Zero();
  Vec3 lever_arm_b = Vec3::Zero();
};

struct LandProfile {
  double speed_mps, yaw_rad, pitch_rad;
};

inline double SmoothStep(double x) {  // 0 for x <= 0, 1 for x >= 1, raised cosine between
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return 0.5 - 0.5 * std::cos(math::kPi * x);
}

inline LandProfile LandAt(const LandMotion& m, double t) {
  const double t_stop = m.duration_s - m.end_still_s;
  const double up = SmoothStep((t - m.still_s) / m.ramp_s);
  const double down = 1.0 - SmoothStep((t - (t_stop - m.ramp_s)) / m.ramp_s);
  const double moving = up * down;
  const double tm = std::max(0.0, t - m.still_s);
  LandProfile p;
  p.speed_mps = m.cruise_mps * moving;
  // Heading and pitch change only while moving (the amplitudes fade in with the speed).
  p.yaw_rad =
      0.3 + moving * m.heading_amp_rad * std::sin(2.0 * math::kPi * tm / m.heading_period_s);
  p.pitch_rad = moving * m.pitch_amp_rad * std::sin(2.0 * math::kPi * tm / m.pitch_period_s);
  return p;
}

inline Mat3 VehicleAttitude(const LandProfile& p) {
  return math::DcmFromEuler(Vec3(0.0, p.pitch_rad, p.yaw_rad));
}

struct LandTruth : Truth {
  std::vector<double> speed_mps;  // forward speed of the constraint point per IMU epoch
};

// Increments that make the mechanization follow the profile: at each step the increments are
// corrected (three fixed-point passes) until the mechanized attitude and velocity at the end
// of the interval match the profile's; the truth is the mechanization of the final ones.
inline LandTruth MakeLandTruth(const ins::NavState& start_position, const LandMotion& m) {
  LandTruth out;
  const double dt = 1.0 / m.rate_hz;
  const size_t n = static_cast<size_t>(std::llround(m.duration_s * m.rate_hz)) + 1;
  const Mat3 R_vb = math::DcmFromEuler(m.mounting_rpy_rad);
  const double t0 = start_position.t_s;
  auto attitude = [&](double t) { return Mat3(VehicleAttitude(LandAt(m, t)) * R_vb); };
  auto imu_velocity = [&](double t) {
    const LandProfile p = LandAt(m, t);
    const Mat3 R_nb = attitude(t);
    // Body rate relative to the navigation frame by central differences of the profile.
    const double h = 1e-4;
    const Vec3 w_b = math::LogSO3(attitude(std::max(0.0, t - h)).transpose() * attitude(t + h)) /
                     (t + h - std::max(0.0, t - h));
    return Vec3(VehicleAttitude(p) * Vec3(p.speed_mps, 0.0, 0.0) - R_nb * w_b.cross(m.lever_arm_b));
  };
  ins::NavState s = start_position;
  s.q_nb = Quat(attitude(0.0)).normalized();
  s.v_n = imu_velocity(0.0);
  imu::ImuSample prev;
  prev.t_s = t0;
  out.imu.push_back(prev);
  out.nav.push_back(s);
  out.speed_mps.push_back(LandAt(m, 0.0).speed_mps);
  double prev_dt = 0.0;
  for (size_t k = 1; k < n; ++k) {
    const double t = k * dt;
    const Quat q_des(attitude(t));
    const Vec3 v_des = imu_velocity(t);
    imu::ImuSample cur;
    cur.t_s = t0 + t;
    // First guess: the rotation and velocity change in the body at the start.
    const Mat3 R0 = s.q_nb.toRotationMatrix();
    const Vec3 g_n = earth::GravityNed(s.llh.x(), s.llh.z());
    cur.dtheta_rad = math::LogSO3(R0.transpose() * q_des.toRotationMatrix());
    cur.dv_mps = R0.transpose() * (v_des - s.v_n - g_n * dt);
    ins::NavState next;
    for (int it = 0; it < 4; ++it) {
      next = ins::StrapdownStep(s, prev, prev_dt, cur);
      cur.dtheta_rad += math::LogQuat(next.q_nb.conjugate() * q_des);
      cur.dv_mps += next.q_nb.conjugate() * (v_des - next.v_n);
    }
    s = ins::StrapdownStep(s, prev, prev_dt, cur);
    s.t_s = cur.t_s;
    out.imu.push_back(cur);
    out.nav.push_back(s);
    out.speed_mps.push_back(LandAt(m, t).speed_mps);
    prev = cur;
    prev_dt = dt;
  }
  return out;
}

}  // namespace memsgins::filter::kftest
