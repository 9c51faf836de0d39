// Land-vehicle constraints through the pipeline (pipeline/job.h) on simulated drives
// (sim/, the IMU mounted 1 deg in pitch and 2 deg in yaw):
//  - a drive with three stops, one inside a 50 s GNSS outage: the two-pass still detection
//    finds exactly the stops (each interval inside a true stop, covering it but for the
//    window and the margins);
//  - the same drive with an idling engine's band-limited vibration (18-35 Hz, 0.15 m/s^2
//    and 0.1 deg/s RMS per axis, all the time) and road-induced body motion while moving
//    (1-3 Hz rocking and 5-15 Hz road roughness, growing with the speed): the stops are
//    still found, the driving is not;
//  - a drive that never stops: no interval, while the IMU-only test (no speed veto) takes
//    the smooth cruise for standing still;
//  - the estimators: with --vehicle car the KF's maximum horizontal error in the outage
//    falls at least 3x, RTS and the smoother improve too, and the mounting's pitch and yaw
//    are found within 0.2 deg by the KF and the smoother.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "memsgins/earth/earth.h"
#include "memsgins/io/config.h"
#include "memsgins/pipeline/job.h"
#include "memsgins/sim/scenario.h"

namespace memsgins::pipeline {
namespace {

namespace fs = std::filesystem;
using math::kDegToRad;
using math::kPi;
using math::Vec3;

const char* kStopsScenario = R"(
name: stops
seed: 3
start: {sow: 100000, llh_deg: [30.5, 114.3, 20], rpy_deg: [0, 0, 40], speed_mps: 0}
trajectory:
  segments:
    - static: {duration_s: 30}
    - accelerate: {speed_mps: 12, accel_mps2: 1}
    - turn: {angle_deg: 90, rate_deg_s: 10}
    - cruise: {duration_s: 20}
    - decelerate: {speed_mps: 0, accel_mps2: 1.5}
    - static: {duration_s: 15}
    - accelerate: {speed_mps: 10, accel_mps2: 1}
    - cruise: {duration_s: 25}
    - turn: {angle_deg: -60, rate_deg_s: 10}
    - decelerate: {speed_mps: 0, accel_mps2: 1}
    - static: {duration_s: 20}
imu: {rate_hz: 100, preset: industrial, mounting_rpy_deg: [0, 1, 2]}
gnss: {rate_hz: 1, std_ned_m: [0.3, 0.3, 0.5], lever_arm_m: [0.5, 0.2, -1.2]}
outages: {windows_s: [[60, 110]]}
output: {calibration: lab}
)";

const char* kNonStopScenario = R"(
name: nonstop
seed: 4
start: {sow: 100000, llh_deg: [30.5, 114.3, 20], rpy_deg: [0, 0, 40], speed_mps: 10}
trajectory:
  segments:
    - cruise: {duration_s: 25}
    - turn: {angle_deg: 90, rate_deg_s: 10}
    - cruise: {duration_s: 25}
    - accelerate: {speed_mps: 15, accel_mps2: 1}
    - cruise: {duration_s: 25}
    - turn: {angle_deg: -120, rate_deg_s: 12}
    - decelerate: {speed_mps: 6, accel_mps2: 1}
    - cruise: {duration_s: 25}
imu: {rate_hz: 100, preset: industrial, mounting_rpy_deg: [0, 1, 2]}
gnss: {rate_hz: 1, std_ned_m: [0.3, 0.3, 0.5], lever_arm_m: [0.5, 0.2, -1.2]}
outages: {windows_s: [[60, 110]]}
output: {calibration: lab}
)";

struct Drive {
  sim::Scenario scenario;
  sim::SimulationData data;
  std::vector<eval::TimeWindow> true_stops;  // speed exactly zero
};

Drive Simulate(const char* yaml) {
  Drive d;
  d.scenario = sim::ParseScenario(yaml, "test.yaml");
  d.data = sim::Simulate(d.scenario);
  double start = -1.0;
  for (const ins::NavState& s : d.data.truth) {
    const bool still = s.v_n.norm() < 1e-6;
    if (still && start < 0.0) start = s.t_s;
    if (!still && start >= 0.0) {
      d.true_stops.push_back(eval::TimeWindow{start, s.t_s});
      start = -1.0;
    }
  }
  if (start >= 0.0) d.true_stops.push_back(eval::TimeWindow{start, d.data.truth.back().t_s});
  return d;
}

// n sinusoids at random frequencies in [f_lo, f_hi], random phases, per-axis RMS `rms`.
struct Band {
  std::vector<double> f, phase;
  std::vector<Vec3> amp;
  Band(double f_lo, double f_hi, double rms, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = 30;
    for (int k = 0; k < n; ++k) {
      f.push_back(f_lo + (f_hi - f_lo) * u(rng));
      phase.push_back(2.0 * kPi * u(rng));
      amp.push_back(std::sqrt(2.0 / n) * rms * Vec3(2 * u(rng) - 1, 2 * u(rng) - 1, 1.0));
    }
  }
  // The exact integral over (a, b].
  Vec3 Integral(double a, double b) const {
    Vec3 s = Vec3::Zero();
    for (size_t k = 0; k < f.size(); ++k) {
      const double w = 2.0 * kPi * f[k];
      s += amp[k] * (std::cos(w * a + phase[k]) - std::cos(w * b + phase[k])) / w;
    }
    return s;
  }
};

// Engine idle vibration all the time, road-induced motion scaled by the speed.
imu::ImuSeries WithVibration(const Drive& d) {
  imu::ImuSeries imu = d.data.raw_imu;
  const Band idle_a(18.0, 35.0, 0.15, 1), idle_w(18.0, 35.0, 0.1 * kDegToRad, 2);
  const Band rock_a(1.0, 3.0, 0.05, 3), rock_w(1.0, 3.0, 0.5 * kDegToRad, 4);
  const Band rough_a(5.0, 15.0, 0.3, 5), rough_w(5.0, 15.0, 0.3 * kDegToRad, 6);
  for (size_t k = 1; k < imu.size(); ++k) {
    const double a = imu[k - 1].t_s, b = imu[k].t_s;
    const double speed = d.data.truth[k].v_n.norm();
    const double road = std::min(1.0, speed / 10.0);
    imu[k].dv_mps += idle_a.Integral(a, b) + road * (rock_a.Integral(a, b) + rough_a.Integral(a, b));
    imu[k].dtheta_rad +=
        idle_w.Integral(a, b) + road * (rock_w.Integral(a, b) + rough_w.Integral(a, b));
  }
  return imu;
}

io::ProcessingConfig Config(const Drive& d, const std::string& vehicle) {
  const std::string dir = (fs::temp_directory_path() / "memsgins_vehicle_pipeline").string();
  io::ProcessingConfig c = sim::MakeProcessingConfig(d.scenario, d.data, dir);
  io::ApplyVehiclePreset(vehicle, &c);
  return c;
}

// Every interval inside a true stop, every stop longer than 5 s covered but for `slack`.
void ExpectIntervalsAreTheStops(const std::vector<ins::StillInterval>& found,
                                const std::vector<eval::TimeWindow>& stops, double slack) {
  for (const ins::StillInterval& w : found) {
    bool inside = false;
    for (const eval::TimeWindow& s : stops) {
      inside = inside || (w.t_start_s >= s.start_s - 0.05 && w.t_end_s <= s.end_s + 0.05);
    }
    EXPECT_TRUE(inside) << "interval [" << w.t_start_s << ", " << w.t_end_s << "] is no stop";
  }
  for (const eval::TimeWindow& s : stops) {
    double covered = 0.0;
    for (const ins::StillInterval& w : found) {
      covered += std::max(0.0, std::min(w.t_end_s, s.end_s) - std::max(w.t_start_s, s.start_s));
    }
    std::printf("  stop [%.1f, %.1f] s: %.1f s found still\n", s.start_s - 100000.0,
                s.end_s - 100000.0, covered);
    EXPECT_GT(covered, s.end_s - s.start_s - slack);
  }
}

TEST(VehiclePipeline, FindsTheStopsOfADrive) {
  const Drive d = Simulate(kStopsScenario);
  ASSERT_EQ(d.true_stops.size(), 3u);
  const JobData job = PrepareJob(Config(d, "car"), d.data.raw_imu, d.data.gnss.fixes, d.data.truth);
  ASSERT_EQ(job.still_intervals.size(), 3u);
  ExpectIntervalsAreTheStops(job.still_intervals, d.true_stops, 1.5);
  // Without ZUPT / ZARU no detection runs.
  const JobData none = PrepareJob(Config(d, "none"), d.data.raw_imu, d.data.gnss.fixes, d.data.truth);
  EXPECT_TRUE(none.still_intervals.empty());
  EXPECT_TRUE(VehicleJson(none).is_null());
  const nlohmann::json j = VehicleJson(job);
  EXPECT_EQ(j["still_intervals"]["count"].get<int>(), 3);
  EXPECT_NEAR(j["still_intervals"]["total_s"].get<double>(),
              ins::TotalStillDuration(job.still_intervals), 1e-9);
}

TEST(VehiclePipeline, IdlingEngineIsStillRoadVibrationIsNot) {
  const Drive d = Simulate(kStopsScenario);
  const imu::ImuSeries imu = WithVibration(d);
  const JobData job = PrepareJob(Config(d, "car"), imu, d.data.gnss.fixes, d.data.truth);
  ASSERT_EQ(job.still_intervals.size(), 3u);
  ExpectIntervalsAreTheStops(job.still_intervals, d.true_stops, 1.5);
  // The IMU test alone (no speed veto) tells the vibrating road from the idling stops too.
  io::ProcessingConfig c = Config(d, "car");
  c.vehicle.still_detector.max_speed_mps = std::numeric_limits<double>::infinity();
  const JobData alone = PrepareJob(c, imu, d.data.gnss.fixes, d.data.truth);
  ASSERT_EQ(alone.still_intervals.size(), 3u);
  ExpectIntervalsAreTheStops(alone.still_intervals, d.true_stops, 1.5);
}

TEST(VehiclePipeline, AVehicleThatNeverStopsHasNoStillInterval) {
  const Drive d = Simulate(kNonStopScenario);
  ASSERT_TRUE(d.true_stops.empty());
  const JobData job = PrepareJob(Config(d, "car"), d.data.raw_imu, d.data.gnss.fixes, d.data.truth);
  EXPECT_TRUE(job.still_intervals.empty());
  // Smooth cruise on the simulated road looks still to the IMU alone: the veto is needed.
  io::ProcessingConfig c = Config(d, "car");
  c.vehicle.still_detector.max_speed_mps = std::numeric_limits<double>::infinity();
  const JobData alone = PrepareJob(c, d.data.raw_imu, d.data.gnss.fixes, d.data.truth);
  EXPECT_FALSE(alone.still_intervals.empty());
  // The estimators still gain from NHC alone.
  const FilterOutputs a = RunFilter(PrepareJob(Config(d, "none"), d.data.raw_imu,
                                               d.data.gnss.fixes, d.data.truth),
                                    false);
  const FilterOutputs b = RunFilter(job, false);
  const double ea = ScoreSolution(a.kf, job)->outage_rms_of_max_horizontal_m;
  const double eb = ScoreSolution(b.kf, job)->outage_rms_of_max_horizontal_m;
  std::printf("never stops: KF outage drift %.2f m without, %.2f m with NHC\n", ea, eb);
  EXPECT_GT(ea, 2.0 * eb);
}

TEST(VehiclePipeline, EstimatorsGainAndFindTheMounting) {
  const Drive d = Simulate(kStopsScenario);
  const JobData none = PrepareJob(Config(d, "none"), d.data.raw_imu, d.data.gnss.fixes, d.data.truth);
  const JobData car = PrepareJob(Config(d, "car"), d.data.raw_imu, d.data.gnss.fixes, d.data.truth);
  const FilterOutputs f0 = RunFilter(none, true), f1 = RunFilter(car, true);
  const Solution g0 = RunSmoother(none, *f0.rts), g1 = RunSmoother(car, *f1.rts);
  auto drift = [&](const Solution& s, const JobData& j) {
    return ScoreSolution(s, j)->outage_rms_of_max_horizontal_m;
  };
  const double kf0 = drift(f0.kf, none), kf1 = drift(f1.kf, car);
  const double rts0 = drift(*f0.rts, none), rts1 = drift(*f1.rts, car);
  const double fg0 = drift(g0, none), fg1 = drift(g1, car);
  std::printf("outage max horizontal error without / with car: KF %.2f / %.2f, RTS %.3f / %.3f, "
              "FG %.3f / %.3f m\n",
              kf0, kf1, rts0, rts1, fg0, fg1);
  EXPECT_GT(kf0, 3.0 * kf1);
  EXPECT_GT(rts0, 1.2 * rts1);
  EXPECT_GT(fg0, 1.2 * fg1);
  for (const Solution* s : {&f1.kf, &g1}) {
    const nlohmann::json m = DiagnosticsJson(s->diagnostics)["vehicle"]["mounting_rpy_deg"];
    std::printf("  %s mounting pitch %.3f yaw %.3f deg (true 1, 2)\n", s->name.c_str(),
                m[1].get<double>(), m[2].get<double>());
    EXPECT_NEAR(m[1].get<double>(), 1.0, 0.2) << s->name;
    EXPECT_NEAR(m[2].get<double>(), 2.0, 0.2) << s->name;
  }
  EXPECT_GT(f1.kf.diagnostics.vehicle->zupt->used, 200);
  EXPECT_GT(*g1.diagnostics.vehicle->nhc_factors, 500);
}

}  // namespace
}  // namespace memsgins::pipeline
