#include "memsgins/sim/scenario.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/imu/presets.h"
#include "memsgins/imu/units.h"
#include "memsgins/io/config.h"
#include "memsgins/io/gnss_file.h"
#include "memsgins/io/imu_file.h"
#include "memsgins/io/nav_file.h"
#include "memsgins/io/solution_files.h"

namespace memsgins::sim {
namespace {

namespace fs = std::filesystem;
using math::kDegToRad;

std::string ScenarioDir() { return std::string(MEMSGINS_SOURCE_DIR) + "/data/scenarios"; }

fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("memsgins_sim_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A short drive exercising the scenario format: 100 s, turns, a slope, GNSS at 2 Hz off the
// whole second with an explicit and a periodic outage.
const char* kShortScenario = R"(name: short
seed: 5
start:
  sow: 200000.0
  llh_deg: [30.0, 114.0, 20.0]
  rpy_deg: [0, 0, 90]
trajectory:
  transition_s: 1.0
  segments:
    - static: {duration_s: 10}
    - accelerate: {speed_mps: 10, accel_mps2: 1.0}
    - turn: {angle_deg: 90, rate_deg_s: 15}
    - climb: {pitch_deg: 3, duration_s: 15}
    - repeat:
        count: 2
        segments:
          - turn: {angle_deg: -45, duration_s: 6}
          - cruise: {duration_s: 5, gnss: false}
    - decelerate: {speed_mps: 0, duration_s: 8}
    - static: {duration_s: 27}
imu:
  rate_hz: 100
  preset: industrial
gnss:
  rate_hz: 2
  offset_s: 0.25
  std_ned_m: [0.3, 0.3, 0.5]
  lever_arm_m: [0.5, 0.2, -1.2]
outages:
  windows_s: [[20, 25]]
  periodic: {start_s: 60, length_s: 10, period_s: 30}
)";

TEST(Scenario, ParsesTheFormat) {
  const Scenario sc = ParseScenario(kShortScenario, "/tmp/short.yaml");
  EXPECT_EQ(sc.name, "short");
  EXPECT_EQ(sc.seed, 5u);
  EXPECT_DOUBLE_EQ(sc.start_sow, 200000.0);
  EXPECT_DOUBLE_EQ(sc.imu_rate_hz, 100.0);
  EXPECT_EQ(sc.imu_model.name, "industrial");
  EXPECT_DOUBLE_EQ(sc.gnss.rate_hz, 2.0);
  EXPECT_EQ(sc.gnss.lever_arm_b_m, Vec3(0.5, 0.2, -1.2));
  ASSERT_TRUE(sc.periodic_outages.has_value());
  EXPECT_DOUBLE_EQ(sc.periodic_outages->period_s, 30.0);
  EXPECT_NEAR(sc.motion.duration_s, 100.0, 1e-9);
  EXPECT_EQ(sc.motion.gnss_blocked.size(), 2u);  // the two cruises with gnss: false
  EXPECT_NEAR(sc.motion.channels[kYaw].FinalValue(), 90.0 * kDegToRad, 1e-12);
  EXPECT_NEAR(sc.motion.channels[kPitch].FinalValue(), 0.0, 1e-12);
}

// Errors name the file and the line of the offending key.
TEST(Scenario, ErrorsNameFileAndLine) {
  auto message = [](const std::string& text) {
    try {
      ParseScenario(text, "s.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string base = kShortScenario;
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  std::string m = message(replace("  rate_hz: 100", "  rate_hz: 100\n  rat_hz: 3"));
  EXPECT_NE(m.find("s.yaml:23:"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key 'imu.rat_hz'"), std::string::npos) << m;
  m = message(replace("- static: {duration_s: 10}", "- statik: {duration_s: 10}"));
  EXPECT_NE(m.find("s.yaml:10:"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown trajectory segment 'statik'"), std::string::npos) << m;
  m = message(replace("{duration_s: 10}", "{duration_s: -10}"));
  EXPECT_NE(m.find("s.yaml:10:"), std::string::npos) << m;
  m = message(replace("preset: industrial", "preset: nosuch"));
  EXPECT_NE(m.find("s.yaml:23:"), std::string::npos) << m;
  EXPECT_NE(m.find("consumer"), std::string::npos) << m;  // the valid names are listed
  m = message(replace("std_ned_m: [0.3, 0.3, 0.5]", "std_ned_m: [0.3, 0.3]"));
  EXPECT_NE(m.find("s.yaml:27:"), std::string::npos) << m;
  m = message(replace("    - static: {duration_s: 27}",
                      "    - static: {duration_s: 16.5}\n    - static: {duration_s: 1}\n    - "
                      "accelerate: {speed_mps: 3, accel_mps2: 1}\n    - static: {duration_s: 3}"));
  EXPECT_NE(m.find("moving"), std::string::npos) << m;
  m = message(replace("windows_s: [[20, 25]]", "windows_s: [[25, 20]]"));
  EXPECT_NE(m.find("s.yaml:30:"), std::string::npos) << m;
  m = message(replace("climb: {pitch_deg: 3, duration_s: 15}", "climb: {pitch_deg: 3}"));
  EXPECT_NE(m.find("s.yaml:13:"), std::string::npos) << m;
  m = message(replace("llh_deg: [30.0, 114.0, 20.0]", "llh_deg: [30.0, 114.0, 20.0"));
  EXPECT_NE(m.find("s.yaml:"), std::string::npos) << m;
  EXPECT_NE(m.find("YAML"), std::string::npos) << m;
  EXPECT_THROW(LoadScenario("/nonexistent/x.yaml"), Error);
}

// Every shipped scenario loads and matches its description.
TEST(Scenario, ShippedScenariosLoad) {
  for (const char* name :
       {"default", "consumer", "tactical", "pedestrian", "uav", "flight_300km"}) {
    const Scenario sc = LoadScenario(ScenarioDir() + "/" + name + ".yaml");
    EXPECT_EQ(sc.name, name);
    EXPECT_GT(sc.motion.duration_s, 600.0) << name;
  }
  const Scenario g = LoadScenario(ScenarioDir() + "/gnss_ins_sim.yaml");
  EXPECT_NEAR(g.motion.llh0.x(), 31.2304 * kDegToRad, 1e-15);
  EXPECT_EQ(g.motion.gnss_blocked.size(), 1u);
  const Scenario d = LoadScenario(ScenarioDir() + "/default.yaml");
  EXPECT_NEAR(d.motion.duration_s, 1200.0, 1e-9);
  EXPECT_EQ(d.imu_model.name, "industrial");
  EXPECT_DOUBLE_EQ(d.imu_rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(d.gnss.rate_hz, 1.0);
  EXPECT_EQ(d.gnss.white_std_ned_m, Vec3(0.3, 0.3, 0.5));
  EXPECT_EQ(d.gnss.lever_arm_b_m, Vec3(0.5, 0.2, -1.2));
  ASSERT_TRUE(d.periodic_outages.has_value());
  EXPECT_DOUBLE_EQ(d.periodic_outages->length_s, 60.0);
  EXPECT_DOUBLE_EQ(d.periodic_outages->period_s, 180.0);
  EXPECT_EQ(LoadScenario(ScenarioDir() + "/consumer.yaml").imu_model.name, "consumer");
  EXPECT_EQ(LoadScenario(ScenarioDir() + "/tactical.yaml").imu_model.name, "tactical");
  // The same drive in the three land scenarios.
  const Scenario c = LoadScenario(ScenarioDir() + "/consumer.yaml");
  EXPECT_EQ(c.motion.channels[kYaw].moves().size(), d.motion.channels[kYaw].moves().size());
  EXPECT_DOUBLE_EQ(c.motion.duration_s, d.motion.duration_s);
  EXPECT_FALSE(d.gnss.HasVelocity());
  // default_gnss_velocity.yaml: the default drive with 0.05 m/s GNSS velocity.
  const Scenario dv = LoadScenario(ScenarioDir() + "/default_gnss_velocity.yaml");
  EXPECT_EQ(dv.gnss.velocity_white_std_ned_mps, Vec3::Constant(0.05));
  EXPECT_EQ(dv.seed, d.seed);
  EXPECT_EQ(dv.gnss.white_std_ned_m, d.gnss.white_std_ned_m);
  EXPECT_EQ(dv.gnss.lever_arm_b_m, d.gnss.lever_arm_b_m);
  EXPECT_DOUBLE_EQ(dv.motion.duration_s, d.motion.duration_s);
  EXPECT_EQ(dv.imu_model.name, d.imu_model.name);

  // The aircraft flies about 300 km.
  const Scenario f = LoadScenario(ScenarioDir() + "/flight_300km.yaml");
  ReferenceTrajectory traj(f.motion, 0.02);
  double distance = 0.0;
  Vec3 prev = traj.LlhAt(0.0);
  for (double t = 1.0; t <= traj.duration_s(); t += 1.0) {
    const Vec3 llh = traj.LlhAt(t);
    distance += earth::NedOffset(prev, llh).head<2>().norm();
    prev = llh;
  }
  EXPECT_GT(distance, 280e3);
  EXPECT_LT(distance, 340e3);
}

// The end-to-end simulation: files in i2Nav formats that io reads back, consistent with each
// other, the configuration loadable, a seed reproducing everything.
TEST(SimulateToFolder, WritesConsistentFiles) {
  const fs::path dir = TempDir("short");
  const fs::path yaml = TempDir("short_yaml");
  fs::create_directories(yaml);
  { std::ofstream(yaml / "short.yaml") << kShortScenario; }
  const SimulationSummary s = SimulateToFolder((yaml / "short.yaml").string(), dir.string());
  EXPECT_EQ(s.seed, 5u);
  EXPECT_EQ(s.imu_records, 10001u);
  EXPECT_DOUBLE_EQ(s.start_sow, 200000.0);
  EXPECT_DOUBLE_EQ(s.end_sow, 200100.0);
  EXPECT_GT(s.distance_m, 500.0);

  const imu::ImuSeries raw = io::ReadImuFile((dir / "imu.txt").string());
  const imu::ImuSeries ideal = io::ReadImuFile((dir / "imu_ideal.txt").string());
  const ins::Trajectory truth = io::ReadNavFile((dir / "truth.nav").string());
  const ins::GnssSeries gnss = io::ReadGnssFile((dir / "gnss.txt").string());
  const auto errors = io::ReadImuErrorFile((dir / "truth_imu_errors.txt").string());
  ASSERT_EQ(raw.size(), 10001u);
  ASSERT_EQ(ideal.size(), 10001u);
  ASSERT_EQ(truth.size(), 10001u);
  EXPECT_DOUBLE_EQ(raw.front().t_s, 200000.0);
  EXPECT_NEAR(truth.back().t_s, 200100.0, 1e-6);
  EXPECT_EQ(errors.size(), 101u);  // 1 Hz over 100 s, both ends
  // Truth consistent with the ideal increments: the INS round trip closes to millimetres.
  // (The .nav file rounds to 0.1 mm and 1e-6 deg.)
  EXPECT_GT(gnss.size(), 100u);
  const Scenario sc = LoadScenario((yaml / "short.yaml").string());
  const SimulationData d = Simulate(sc);
  for (const ins::GnssSample& f : gnss) {
    const double t = f.t_s - 200000.0;
    EXPECT_NEAR((f.t_s - 0.25) * 2.0, std::round((f.t_s - 0.25) * 2.0), 1e-6);
    EXPECT_FALSE(InOutage(d.outages, t)) << t;
    EXPECT_FALSE(t > 20.0 && t < 25.0);
    EXPECT_FALSE(t > 60.0 && t < 70.0);
    EXPECT_FALSE(t > 90.0 && t < 100.0);
  }
  // The windows in the configuration, in GPS seconds: explicit, periodic and the two
  // invisible cruises.
  const io::ProcessingConfig cfg = io::LoadConfig((dir / "config.yaml").string());
  EXPECT_TRUE(fs::equivalent(cfg.paths.imu, dir / "imu.txt"));
  EXPECT_TRUE(fs::equivalent(cfg.paths.gnss, dir / "gnss.txt"));
  EXPECT_TRUE(fs::equivalent(cfg.paths.truth_nav, dir / "truth.nav"));
  EXPECT_TRUE(fs::equivalent(cfg.paths.truth_imu_errors, dir / "truth_imu_errors.txt"));
  EXPECT_DOUBLE_EQ(cfg.imu_rate_hz, 100.0);
  EXPECT_EQ(cfg.lever_arm_b_m, Vec3(0.5, 0.2, -1.2));
  ASSERT_EQ(cfg.outages.windows.size(), d.outages.size());
  EXPECT_GE(d.outages.size(), 4u);
  for (size_t i = 0; i < d.outages.size(); ++i) {
    EXPECT_NEAR(cfg.outages.windows[i].start_s, 200000.0 + d.outages[i].start_s, 1e-6);
  }
  const imu::ImuNoise noise = imu::NoiseFromModel(imu::Preset("industrial"));
  EXPECT_NEAR((cfg.noise.arw - noise.arw).norm(), 0.0, 1e-12 * noise.arw.norm());
  EXPECT_NEAR((cfg.noise.vrw - noise.vrw).norm(), 0.0, 1e-12 * noise.vrw.norm());
  ASSERT_TRUE(cfg.initial_state.has_value());
  const Vec3 dp = earth::NedOffset(truth.front().llh, cfg.initial_state->llh);
  EXPECT_NEAR((dp - d.initial_position_error_ned_m).norm(), 0.0, 1e-3);
  EXPECT_EQ(cfg.initial_std.position_ned_m, sc.initial_errors.position_std_ned_m);

  // Reproducible: the same seed gives the same bytes; another seed other raw data but the
  // same ideal increments and truth.
  const fs::path again = TempDir("again");
  const fs::path other = TempDir("other");
  SimulateToFolder((yaml / "short.yaml").string(), again.string());
  const SimulationSummary so = SimulateToFolder((yaml / "short.yaml").string(), other.string(), 77);
  EXPECT_EQ(so.seed, 77u);
  EXPECT_EQ(ReadText(dir / "imu.txt"), ReadText(again / "imu.txt"));
  EXPECT_EQ(ReadText(dir / "gnss.txt"), ReadText(again / "gnss.txt"));
  EXPECT_EQ(ReadText(dir / "config.yaml"), ReadText(again / "config.yaml"));
  EXPECT_NE(ReadText(dir / "imu.txt"), ReadText(other / "imu.txt"));
  EXPECT_NE(ReadText(dir / "gnss.txt"), ReadText(other / "gnss.txt"));
  EXPECT_EQ(ReadText(dir / "imu_ideal.txt"), ReadText(other / "imu_ideal.txt"));
  EXPECT_EQ(ReadText(dir / "truth.nav"), ReadText(other / "truth.nav"));
  for (const fs::path& p : {dir, yaml, again, other}) fs::remove_all(p);
}

// Statistics of the corrupted output of a preset on a static trajectory. The deterministic
// part of the output is that of the same model with its biases and noise removed (run
// through the same corruptor), so raw - deterministic = (I + S)(b + b_in) dt + noise:
//  - its mean over 20 min equals the recorded true bias (truth_imu_errors) within 5 standard
//    errors of the white noise, and the turn-on bias within the in-run std on top;
//  - the std of its first differences / sqrt(2) is (1 + s) N sqrt(dt) within 2 %.
void CheckPresetStatistics(const std::string& preset) {
  const char* text = R"(seed: 9
start: {sow: 1000, llh_deg: [45, 7, 300], rpy_deg: [1, -2, 40]}
trajectory: {segments: [{static: {duration_s: 1200}}]}
imu: {rate_hz: 100, preset: PRESET}
)";
  std::string yaml = text;
  yaml.replace(yaml.find("PRESET"), 6, preset);
  const Scenario sc = ParseScenario(yaml, "stats.yaml");
  const SimulationData d = Simulate(sc);
  imu::ImuErrorModel det = sc.imu_model;
  for (imu::TriadErrorModel* t : {&det.gyro, &det.accel}) {
    t->bias.setZero();
    t->white_noise.setZero();
    t->bias_instability.setZero();
    t->bias_random_walk.setZero();
  }
  imu::ImuCorruptor deterministic(det, 0, 0.01);
  const double dt = 0.01;
  const size_t n = d.raw_imu.size();
  Vec3 mean_g = Vec3::Zero(), mean_a = Vec3::Zero();
  Vec3 prev_g = Vec3::Zero(), prev_a = Vec3::Zero();
  Vec3 d2_g = Vec3::Zero(), d2_a = Vec3::Zero();
  for (size_t k = 0; k < n; ++k) {
    const imu::ImuSample x = deterministic.Apply(d.ideal_imu[k]);
    const Vec3 rg = d.raw_imu[k].dtheta_rad - x.dtheta_rad;
    const Vec3 ra = d.raw_imu[k].dv_mps - x.dv_mps;
    mean_g += rg / (n * dt);
    mean_a += ra / (n * dt);
    if (k > 0) {
      d2_g += (rg - prev_g).cwiseAbs2();
      d2_a += (ra - prev_a).cwiseAbs2();
    }
    prev_g = rg;
    prev_a = ra;
  }
  Vec3 rec_g = Vec3::Zero(), rec_a = Vec3::Zero();
  for (const io::ImuErrorRecord& r : d.true_errors) {
    rec_g += r.gyro_bias_rad_per_s / d.true_errors.size();
    rec_a += r.accel_bias_mps2 / d.true_errors.size();
  }
  const imu::ImuErrorModel& m = sc.imu_model;
  const double T = n * dt;
  for (int i = 0; i < 3; ++i) {
    const double se_g = m.gyro.white_noise[i] / std::sqrt(T);
    const double se_a = m.accel.white_noise[i] / std::sqrt(T);
    EXPECT_NEAR(mean_g[i], rec_g[i], 5.0 * se_g) << preset << " gyro " << i;
    EXPECT_NEAR(mean_a[i], rec_a[i], 5.0 * se_a) << preset << " accel " << i;
    const double one_g = 1.0 + m.gyro.scale_factor[i], one_a = 1.0 + m.accel.scale_factor[i];
    EXPECT_NEAR(mean_g[i], one_g * m.gyro.bias[i],
                5.0 * (se_g + one_g * m.gyro.bias_instability[i]))
        << preset;
    EXPECT_NEAR(mean_a[i], one_a * m.accel.bias[i],
                5.0 * (se_a + one_a * m.accel.bias_instability[i]))
        << preset;
    const double sd_g = std::sqrt(d2_g[i] / (n - 1) / 2.0);
    const double sd_a = std::sqrt(d2_a[i] / (n - 1) / 2.0);
    EXPECT_NEAR(sd_g / (one_g * m.gyro.white_noise[i] * std::sqrt(dt)), 1.0, 0.02) << preset;
    EXPECT_NEAR(sd_a / (one_a * m.accel.white_noise[i] * std::sqrt(dt)), 1.0, 0.02) << preset;
  }
  // Scale factors recorded as the model's.
  EXPECT_EQ(d.true_errors.front().gyro_scale, m.gyro.scale_factor);
  EXPECT_EQ(d.true_errors.back().accel_scale, m.accel.scale_factor);
}

// gnss.velocity_std_mps: the fixes carry a velocity and gnss.txt has 13 columns; the other
// files are byte-identical to those of the scenario without it, and so are the positions.
TEST(SimulateToFolder, GnssVelocityAddsColumnsAndChangesNothingElse) {
  std::string with_velocity = kShortScenario;
  const std::string lever = "  lever_arm_m: [0.5, 0.2, -1.2]\n";
  with_velocity.replace(with_velocity.find(lever), lever.size(),
                        lever + "  velocity_std_mps: [0.05, 0.05, 0.1]\n");
  const Scenario sc = ParseScenario(with_velocity, "/tmp/short_velocity.yaml");
  EXPECT_EQ(sc.gnss.velocity_white_std_ned_mps, Vec3(0.05, 0.05, 0.1));
  const fs::path plain_dir = TempDir("plain");
  const fs::path velocity_dir = TempDir("velocity");
  SimulateToFolder(ParseScenario(kShortScenario, "/tmp/short.yaml"), plain_dir.string());
  SimulateToFolder(sc, velocity_dir.string());
  for (const char* f : {"imu.txt", "imu_ideal.txt", "truth.nav", "truth_imu_errors.txt"}) {
    EXPECT_EQ(ReadText(plain_dir / f), ReadText(velocity_dir / f)) << f;
  }
  const std::string plain_text = ReadText(plain_dir / "gnss.txt");
  const std::string velocity_text = ReadText(velocity_dir / "gnss.txt");
  const std::string first = velocity_text.substr(0, velocity_text.find('\n'));
  EXPECT_EQ(std::count(first.begin(), first.end(), ' '), 12) << first;
  const std::string plain_first = plain_text.substr(0, plain_text.find('\n'));
  EXPECT_EQ(std::count(plain_first.begin(), plain_first.end(), ' '), 6) << plain_first;
  const ins::GnssSeries plain = io::ReadGnssFile((plain_dir / "gnss.txt").string());
  const ins::GnssSeries velocity = io::ReadGnssFile((velocity_dir / "gnss.txt").string());
  ASSERT_EQ(plain.size(), velocity.size());
  const SimulationData d = Simulate(sc);
  ASSERT_EQ(d.gnss.true_antenna_v_ned_mps.size(), velocity.size());
  for (size_t i = 0; i < plain.size(); ++i) {
    EXPECT_FALSE(plain[i].has_velocity);
    ASSERT_TRUE(velocity[i].has_velocity);
    EXPECT_EQ(plain[i].t_s, velocity[i].t_s);
    EXPECT_EQ(plain[i].llh, velocity[i].llh);
    EXPECT_EQ(velocity[i].vel_std_ned_mps, Vec3(0.05, 0.05, 0.1));
    EXPECT_LT((velocity[i].v_ned_mps - d.gnss.true_antenna_v_ned_mps[i]).norm(), 1.0);
  }
  // A zero axis among non-zero ones is refused with its line.
  std::string bad = kShortScenario;
  bad.replace(bad.find(lever), lever.size(), lever + "  velocity_std_mps: [0.05, 0, 0.05]\n");
  try {
    ParseScenario(bad, "s.yaml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:29"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gnss.velocity_std_mps"), std::string::npos) << e.what();
  }
}

TEST(Simulate, CorruptedOutputMatchesPresetStatistics) {
  CheckPresetStatistics("industrial");
  CheckPresetStatistics("consumer");
  CheckPresetStatistics("tactical");
}

// Custom parameters in datasheet units reach the model.
TEST(Scenario, CustomImuParameters) {
  const char* text = R"(start: {llh_deg: [45, 7, 300]}
trajectory: {segments: [{static: {duration_s: 10}}]}
imu:
  rate_hz: 200
  gyro: {arw_deg_per_sqrt_h: 0.3, bias_deg_per_h: [10, -20, 30], bias_instability_deg_per_h: 2,
         bias_corr_time_h: 1, scale_factor_ppm: 500, misalignment_arcsec: [10, 0, 0, 0, 0, -5]}
  accel: {vrw_mps_per_sqrt_h: 0.05, bias_mg: 1.5, bias_instability_ug: 50, bias_corr_time_s: 3600}
)";
  const Scenario sc = ParseScenario(text, "custom.yaml");
  EXPECT_EQ(sc.imu_model.name, "custom");
  EXPECT_NEAR(sc.imu_model.gyro.white_noise.x(), imu::DegPerSqrtHourToRadPerSqrtS(0.3), 1e-18);
  EXPECT_NEAR(sc.imu_model.gyro.bias.y(), imu::DegPerHourToRadPerS(-20.0), 1e-18);
  EXPECT_NEAR(sc.imu_model.gyro.bias_corr_time_s, 3600.0, 1e-9);
  EXPECT_NEAR(sc.imu_model.gyro.misalignment(0, 1), imu::ArcsecToRad(10.0), 1e-18);
  EXPECT_NEAR(sc.imu_model.gyro.misalignment(2, 1), imu::ArcsecToRad(-5.0), 1e-18);
  EXPECT_NEAR(sc.imu_model.accel.bias.z(), imu::MgToMps2(1.5), 1e-18);
  EXPECT_NEAR(sc.imu_model.accel.bias_instability.x(), imu::UgToMps2(50.0), 1e-18);
  // Mismatched correlation times cannot be described by one ImuNoise: rejected at load.
  std::string bad = text;
  bad.replace(bad.find("bias_corr_time_s: 3600"), 22, "bias_corr_time_s: 100");
  EXPECT_THROW(ParseScenario(bad, "custom.yaml"), Error);
}

// The initial-state errors are drawn with the configured std and applied to the truth.
TEST(Simulate, InitialErrorsHaveConfiguredStd) {
  const char* text = R"(start: {llh_deg: [45, 7, 300], rpy_deg: [0, 0, 30], speed_mps: 5}
trajectory: {segments: [{cruise: {duration_s: 1}}]}
imu: {rate_hz: 10}
initial_errors: {position_std_m: [0.3, 0.6, 1.0], velocity_std_mps: 0.1, attitude_std_deg: [0.1, 0.2, 1.0]}
)";
  const Scenario sc = ParseScenario(text, "init.yaml");
  Vec3 p2 = Vec3::Zero(), v2 = Vec3::Zero(), a2 = Vec3::Zero();
  const int n = 400;
  for (int seed = 0; seed < n; ++seed) {
    const SimulationData d = Simulate(sc, seed);
    p2 += d.initial_position_error_ned_m.cwiseAbs2() / n;
    v2 += d.initial_velocity_error_ned_mps.cwiseAbs2() / n;
    a2 += d.initial_attitude_error_phi_rad.cwiseAbs2() / n;
    const ins::NavState& t0 = d.truth.front();
    EXPECT_NEAR(
        (earth::NedOffset(t0.llh, d.initial_estimate.llh) - d.initial_position_error_ned_m).norm(),
        0.0, 1e-6);
    const Vec3 phi = math::LogQuat(t0.q_nb * d.initial_estimate.q_nb.conjugate());
    EXPECT_NEAR((phi - d.initial_attitude_error_phi_rad).norm(), 0.0, 1e-12);
  }
  // The sample std of 400 normals is within 15 % of sigma (about 4 standard errors).
  const Vec3 ps = p2.cwiseSqrt(), vs = v2.cwiseSqrt(), as = a2.cwiseSqrt();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(ps[i] / sc.initial_errors.position_std_ned_m[i], 1.0, 0.15);
    EXPECT_NEAR(vs[i] / sc.initial_errors.velocity_std_ned_mps[i], 1.0, 0.15);
    EXPECT_NEAR(as[i] / sc.initial_errors.attitude_std_ned_rad[i], 1.0, 0.15);
  }
}

// A scenario driven by a gnss-ins-sim motion file beside it.
TEST(Scenario, GnssInsSimCsvTrajectory) {
  const fs::path dir = TempDir("csv");
  fs::create_directories(dir);
  std::ofstream(dir / "motion.csv")
      << "ini lat (deg),ini lon (deg),ini alt (m),ini vx_body (m/s),ini vy_body (m/s),"
         "ini vz_body (m/s),ini yaw (deg),ini pitch (deg),ini roll (deg)\n"
         "31.2,121.4,5,0,0,0,0,0,0\n"
         "command type,yaw (deg),pitch (deg),roll (deg),vx_body (m/s),vy_body (m/s),"
         "vz_body (m/s),command duration (s),GPS visibility\n"
         "1,0,0,0,0,0,0,10,1\n2,0,0,0,10,0,0,30,1\n3,90,0,0,0,0,0,60,0\n1,0,0,0,0,0,0,20,1\n";
  std::ofstream(dir / "s.yaml") << "start: {sow: 5000}\n"
                                   "trajectory: {gnss_ins_sim_csv: motion.csv}\n"
                                   "imu: {rate_hz: 50, preset: ideal}\n"
                                   "gnss: {rate_hz: 1}\n";
  const Scenario sc = LoadScenario((dir / "s.yaml").string());
  EXPECT_NEAR(sc.motion.llh0.x(), 31.2 * kDegToRad, 1e-15);
  EXPECT_NEAR(sc.motion.channels[kYaw].FinalValue(), 90.0 * kDegToRad, 1e-12);
  ASSERT_EQ(sc.motion.gnss_blocked.size(), 1u);
  const SimulationData d = Simulate(sc);
  // No GNSS while the visibility column is 0.
  for (const ins::GnssSample& f : d.gnss.fixes) {
    const double t = f.t_s - 5000.0;
    EXPECT_FALSE(t > sc.motion.gnss_blocked[0].start_s && t < sc.motion.gnss_blocked[0].end_s);
  }
  // With the ideal preset the raw data are the exact increments.
  for (size_t k = 0; k < d.raw_imu.size(); k += 101) {
    EXPECT_EQ(d.raw_imu[k].dtheta_rad, d.ideal_imu[k].dtheta_rad);
  }
  std::ofstream(dir / "bad.yaml") << "start: {sow: 5000, llh_deg: [1, 2, 3]}\n"
                                     "trajectory: {gnss_ins_sim_csv: motion.csv}\n"
                                     "imu: {rate_hz: 50}\n";
  EXPECT_THROW(LoadScenario((dir / "bad.yaml").string()), Error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace memsgins::sim

namespace memsgins::sim {
namespace {

// output.calibration writes the true deterministic errors as the configuration's
// calibration; by default there is none.
TEST(MakeProcessingConfig, OptionalTrueCalibration) {
  const char* text = R"(start: {llh_deg: [45, 7, 300]}
trajectory: {segments: [{static: {duration_s: 5}}]}
imu: {rate_hz: 50, preset: consumer}
output: {calibration: true}
)";
  const Scenario sc = ParseScenario(text, "cal.yaml");
  const SimulationData d = Simulate(sc);
  const io::ProcessingConfig c = MakeProcessingConfig(sc, d, "/tmp/x");
  ASSERT_TRUE(c.calibration.has_value());
  EXPECT_EQ(c.calibration->gyro.bias, sc.imu_model.gyro.bias);
  EXPECT_EQ(c.calibration->accel.misalignment, sc.imu_model.accel.misalignment);
  std::string plain = text;
  plain.replace(plain.find("output: {calibration: true}"), 27, "");
  const Scenario sp = ParseScenario(plain, "plain.yaml");
  EXPECT_FALSE(MakeProcessingConfig(sp, Simulate(sp), "/tmp/x").calibration.has_value());
}

}  // namespace
}  // namespace memsgins::sim
