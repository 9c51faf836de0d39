// `memsgins tune` through the real binary: on a short simulated drive whose configuration
// claims a GNSS std 3 times too large, the tuned factor brings it back, config_tuned.yaml
// carries it and the other commands take that file as is; bad requests exit with code 2.
#include <nlohmann/json.hpp>

#include <cmath>

#include "cli/cli_fixture.h"

namespace memsgins::cli_test {
namespace {

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadText(p)); }

// A drive with turns (static 20 s, then 8 m/s with three turns), 1 Hz GNSS of 0.3/0.3/0.5 m.
const char* const kDrive =
    "name: tune_drive\n"
    "seed: 4\n"
    "start:\n"
    "  sow: 300000.0\n"
    "  llh_deg: [30.5, 114.5, 20.0]\n"
    "  rpy_deg: [0, 0, 10]\n"
    "trajectory:\n"
    "  segments:\n"
    "    - static: {duration_s: 20}\n"
    "    - accelerate: {speed_mps: 8, accel_mps2: 1}\n"
    "    - cruise: {duration_s: 30}\n"
    "    - turn: {angle_deg: 90, rate_deg_s: 10}\n"
    "    - cruise: {duration_s: 30}\n"
    "    - turn: {angle_deg: -120, rate_deg_s: 12}\n"
    "    - cruise: {duration_s: 30}\n"
    "    - turn: {angle_deg: 60, rate_deg_s: 10}\n"
    "    - cruise: {duration_s: 40}\n"
    "imu:\n"
    "  rate_hz: 100\n"
    "  preset: industrial\n"
    "gnss:\n"
    "  rate_hz: 1\n"
    "  std_ned_m: [0.3, 0.3, 0.5]\n";

class TuneCliTest : public CliTest {
 protected:
  // Simulates the drive and returns its config with `extra` lines added under gnss:.
  fs::path SimulatedConfig(const std::string& gnss_extra) {
    WriteText(dir_ / "scenario.yaml", kDrive);
    const RunResult s = Run({"simulate", (dir_ / "scenario.yaml").string(), "--out",
                             (dir_ / "sim").string(), "--seed", "6"});
    EXPECT_EQ(s.exit_code, 0) << s;
    std::string cfg = ReadText(dir_ / "sim" / "config.yaml");
    // simulate writes the neutral factors: replace them.
    const std::string neutral = "  std_scale_ned: [1, 1, 1]\n";
    const size_t at = cfg.find(neutral);
    EXPECT_NE(at, std::string::npos) << cfg;
    if (at != std::string::npos) cfg.replace(at, neutral.size(), gnss_extra);
    const fs::path p = dir_ / "sim" / "config_wrong.yaml";
    WriteText(p, cfg);
    return p;
  }
};

TEST_F(TuneCliTest, RecoversAGnssStdThreeTimesTooLargeAndWritesAUsableConfig) {
  const fs::path cfg = SimulatedConfig("  std_scale_ned: [3, 3, 3]\n");
  const fs::path out = dir_ / "tune";
  const RunResult r = Run({"tune", cfg.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.out.find("GNSS std factor north"), std::string::npos) << r;
  EXPECT_NE(r.out.find("config_tuned.yaml"), std::string::npos) << r;
  const nlohmann::json t = ReadJson(out / "tune.json");
  EXPECT_GT(t["log_likelihood_tuned"].get<double>(), t["log_likelihood_config"].get<double>());
  int gnss_axes = 0;
  for (const nlohmann::json& v : t["values"]) {
    const std::string name = v["name"];
    if (name.rfind("GNSS std factor", 0) != 0) continue;
    ++gnss_axes;
    SCOPED_TRACE(name);
    EXPECT_DOUBLE_EQ(v["config"].get<double>(), 3.0);
    // About 170 epochs: the factor's std is about 6 %; the truth is 1.
    EXPECT_NEAR(v["tuned"].get<double>(), 1.0, 0.25);
    EXPECT_FALSE(v["kept_not_informed"].get<bool>());
  }
  EXPECT_EQ(gnss_axes, 3);
  const std::string tuned = ReadText(out / "config_tuned.yaml");
  EXPECT_NE(tuned.find("std_scale_ned: ["), std::string::npos);
  // The tuned configuration runs as is (its output folder is the tune folder).
  const RunResult f = Run({"filter", (out / "config_tuned.yaml").string()});
  ASSERT_EQ(f.exit_code, 0) << f;
  EXPECT_TRUE(fs::exists(out / "kf.nav"));
}

// `gnss.std_scale_ned: auto` and `imu_noise.auto: true`: the same estimation inside filter,
// before the KF runs; summary.json carries it.
TEST_F(TuneCliTest, AutoNoiseInsideFilter) {
  const fs::path cfg = SimulatedConfig("  std_scale_ned: auto\n");
  std::string text = ReadText(cfg);
  const size_t at = text.find("\nimu_noise:\n");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 12, "  auto: true\n");
  WriteText(cfg, text);
  const fs::path out = dir_ / "auto";
  const RunResult r = Run({"filter", cfg.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.out.find("noise estimated from the mission (imu_noise: auto, gnss.std_scale_ned: auto)"),
            std::string::npos) << r;
  const nlohmann::json s = ReadJson(out / "summary.json");
  ASSERT_TRUE(s.contains("noise_tuning")) << s.dump(1);
  const nlohmann::json& t = s["noise_tuning"];
  EXPECT_GE(t["log_likelihood_tuned"].get<double>(), t["log_likelihood_config"].get<double>() - 0.5);
  for (const nlohmann::json& v : t["values"]) {
    const std::string name = v["name"];
    if (name.rfind("GNSS std factor", 0) != 0) continue;
    EXPECT_NEAR(v["tuned"].get<double>(), 1.0, 0.25) << name;  // the simulation's own std
  }
}

TEST_F(TuneCliTest, BadRequestsExitWithTwo) {
  const fs::path cfg = SimulatedConfig("");
  const RunResult h = Run({"tune", cfg.string(), "--out", (dir_ / "t1").string(), "--holdout",
                           "abc"});
  EXPECT_EQ(h.exit_code, 2) << h;
  EXPECT_NE(h.err.find("--holdout: cannot read 'abc'"), std::string::npos) << h;
  std::string text = ReadText(cfg);
  const size_t at = text.find("mode: gnss_compensated");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("mode: gnss_compensated").size(), "mode: ins_only");
  WriteText(cfg, text);
  const RunResult n = Run({"tune", cfg.string(), "--out", (dir_ / "t2").string()});
  EXPECT_EQ(n.exit_code, 2) << n;
  EXPECT_NE(n.err.find("tune learns the noise from the GNSS updates"), std::string::npos) << n;
  EXPECT_FALSE(fs::exists(dir_ / "t2" / "config_tuned.yaml"));
}

}  // namespace
}  // namespace memsgins::cli_test
