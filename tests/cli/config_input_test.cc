// Bad configuration and scenario files given to the real `memsgins`: exit code 2 and a message
// naming the file, the line, the key and what was expected (with the near match of a
// mistyped key).
#include "cli/cli_fixture.h"

namespace memsgins::cli_test {
namespace {

TEST_F(CliTest, EmptyConfigFile) {
  WriteAll();
  WriteText(ConfigPath(), "");
  const RunResult r = Run({"filter", ConfigPath().string()});
  ExpectInputError(r, "filter", "config.yaml", 0, {"empty"});
}

TEST_F(CliTest, ConfigThatIsNotYaml) {
  WriteAll();
  WriteText(ConfigPath(), "memsgins: 1\ninput: [imu.txt\noutput:\n  dir: out\n");
  const RunResult r = Run({"filter", ConfigPath().string()});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_NE(r.err.find("memsgins filter: error: "), std::string::npos) << r;
  EXPECT_NE(r.err.find("config.yaml:"), std::string::npos) << r;
  EXPECT_NE(r.err.find("expected valid YAML"), std::string::npos) << r;
}

TEST_F(CliTest, MistypedMandatoryConfigKeySuggestsTheNearMatch) {
  const long line = ConfigLine("  imu_rate_hz:");
  ConfigAt(line) = "  imu_rate_hzz: 100";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line,
                   {"unknown key 'imu_rate_hzz'", "did you mean 'imu_rate_hz'?"});
}

TEST_F(CliTest, MistypedOptionalConfigKeySuggestsTheNearMatch) {
  const long line = ConfigLine("  rts:");
  ConfigAt(line) = "  rst: false";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line,
                   {"unknown key 'rst'", "did you mean 'rts'?", "section 'filter'"});
}

TEST_F(CliTest, ConfigKeyInTheWrongSectionNamesItsSection) {
  config_.push_back("  imu_columns: 7");  // under smoother:
  const long bad = static_cast<long>(config_.size());
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", bad,
                   {"unknown key 'imu_columns'", "section 'input'"});
}

TEST_F(CliTest, UnknownTopLevelConfigSection) {
  config_.push_back("smoothr:");
  config_.push_back("  enabled: false");
  const long bad = static_cast<long>(config_.size()) - 1;
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", bad,
                   {"unknown key 'smoothr'", "did you mean 'smoother'?"});
}

// The message names the key and the section where it belongs, at the section's line.
TEST_F(CliTest, MissingMandatoryConfigKey) {
  const long line = ConfigLine("  imu_rate_hz:");
  config_.erase(config_.begin() + line - 1);
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", ConfigLine("input:"),
                   {"missing mandatory key", "imu_rate_hz"});
}

TEST_F(CliTest, MissingMandatoryConfigSection) {
  const long first = ConfigLine("imu_noise:");
  config_.erase(config_.begin() + first - 1, config_.begin() + first + 4);
  const RunResult r = WriteAndFilter();
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_NE(r.err.find("memsgins filter: error: "), std::string::npos) << r;
  EXPECT_NE(r.err.find("config.yaml"), std::string::npos) << r;
  EXPECT_NE(r.err.find("missing mandatory key 'imu_noise'"), std::string::npos) << r;
}

TEST_F(CliTest, ConfigNumberOfTheWrongType) {
  const long line = ConfigLine("  imu_rate_hz:");
  ConfigAt(line) = "  imu_rate_hz: fast";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line,
                   {"key 'input.imu_rate_hz'", "expected a number in [0.001, 100000]",
                    "got 'fast'"});
}

TEST_F(CliTest, ConfigVectorOfTheWrongLength) {
  const long line = ConfigLine("  velocity_ned_mps:");
  ConfigAt(line) = "  velocity_ned_mps: [0, 0]";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line,
                   {"initial_state.velocity_ned_mps", "3 numbers"});
}

TEST_F(CliTest, ConfigBooleanOfTheWrongType) {
  const long line = ConfigLine("  rts:");
  ConfigAt(line) = "  rts: maybe";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line,
                   {"filter.rts", "expected a boolean", "'maybe'"});
}

TEST_F(CliTest, ConfigWordNotInItsList) {
  const long line = ConfigLine("  mode:");
  ConfigAt(line) = "  mode: gnss_compensate";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line,
                   {"filter.mode", "gnss_compensated", "got 'gnss_compensate'"});
}

TEST_F(CliTest, ConfigSectionThatIsNotAMap) {
  const long line = ConfigLine("output:");
  ConfigAt(line) = "output: out";
  config_.erase(config_.begin() + line);  // the "  dir: out" line
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line, {"'output'", "expected a map"});
}

TEST_F(CliTest, ConfigNanValue) {
  const long line = ConfigLine("  height_m:");
  ConfigAt(line) = "  height_m: .nan";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line, {"initial_state.height_m", "nan"});
}

TEST_F(CliTest, ConfigLatitudeOutOfRange) {
  const long line = ConfigLine("  latitude_deg:");
  ConfigAt(line) = "  latitude_deg: 95";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line,
                   {"initial_state.latitude_deg", "[-90, 90]", "95"});
}

TEST_F(CliTest, ConfigLongitudeOutOfRange) {
  const long line = ConfigLine("  longitude_deg:");
  ConfigAt(line) = "  longitude_deg: -181";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line,
                   {"initial_state.longitude_deg", "[-180, 360)", "-181"});
}

TEST_F(CliTest, DuplicatedConfigKey) {
  const long line = ConfigLine("  imu_rate_hz:");
  config_.insert(config_.begin() + line, "  imu_rate_hz: 200");
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line + 1, {"duplicate key 'imu_rate_hz'"});
}

// A KF-GINS file with a misspelt optional key runs, with a warning that names the key.
TEST_F(CliTest, KfGinsConfigUnknownKeyIsAWarning) {
  WriteAll();
  const std::string kfgins = fmt::format(
      "imupath: imu.txt\n"
      "gnsspath: gnss.txt\n"
      "outputpath: kfgins_out\n"
      "imudatarate: 100\n"
      "initpos: [{}, {}, {}]\n"
      "initvel: [0, 0, 0]\n"
      "initatt: [0, 0, 0]\n"
      "initposstd: [1, 1, 1]\n"
      "initvelstd: [0.1, 0.1, 0.1]\n"
      "initattstd: [0.5, 0.5, 1.0]\n"
      "antlevr: [0, 0, 0]\n"
      "imunoise:\n"
      "  arw: [0.2, 0.2, 0.2]\n"
      "  vrw: [0.1, 0.1, 0.1]\n"
      "  gbstd: [10, 10, 10]\n"
      "  abstd: [100, 100, 100]\n"
      "  gsstd: [1000, 1000, 1000]\n"
      "  asstd: [1000, 1000, 1000]\n"
      "  corrtime: 1\n",
      kLatDeg, kLonDeg, kHeightM);
  WriteText(dir_ / "kfgins.yaml", kfgins);
  const RunResult r = Run({"filter", (dir_ / "kfgins.yaml").string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.err.find("warning: "), std::string::npos) << r;
  EXPECT_NE(r.err.find("kfgins.yaml:11: unknown key 'antlevr'"), std::string::npos) << r;
  EXPECT_EQ(DataLines(dir_ / "kfgins_out" / "kf.nav").size(), static_cast<size_t>(kImuRecords));
}

// A short scenario: `memsgins simulate` writes a data set the filter then runs on.
const char* const kScenario =
    "name: cli_static\n"                             // 1
    "seed: 3\n"                                      // 2
    "start:\n"                                       // 3
    "  sow: 200000.0\n"                              // 4
    "  llh_deg: [30.5, 114.5, 20.0]\n"               // 5
    "  rpy_deg: [0, 0, 45]\n"                        // 6
    "trajectory:\n"                                  // 7
    "  segments:\n"                                  // 8
    "    - static: {duration_s: 20}\n"               // 9
    "    - accelerate: {speed_mps: 5, accel_mps2: 1}\n"  // 10
    "    - cruise: {duration_s: 10}\n"               // 11
    "imu:\n"                                         // 12
    "  rate_hz: 100\n"                               // 13
    "  preset: industrial\n"                         // 14
    "gnss:\n"                                        // 15
    "  rate_hz: 1\n"                                 // 16
    "  std_ned_m: [0.3, 0.3, 0.5]\n";                // 17

TEST_F(CliTest, SimulateThenFilter) {
  WriteText(dir_ / "scenario.yaml", kScenario);
  const RunResult s = Run({"simulate", (dir_ / "scenario.yaml").string(), "--out",
                           (dir_ / "sim").string(), "--seed", "5"});
  ASSERT_EQ(s.exit_code, 0) << s;
  const size_t imu_records = DataLines(dir_ / "sim" / "imu.txt").size();
  EXPECT_GT(imu_records, 3000u);
  const RunResult f = Run({"filter", (dir_ / "sim" / "config.yaml").string()});
  ASSERT_EQ(f.exit_code, 0) << f;
  EXPECT_EQ(DataLines(dir_ / "sim" / "output" / "kf.nav").size(), imu_records);
}

TEST_F(CliTest, ScenarioWithAMistypedKey) {
  std::string text = kScenario;
  text.replace(text.find("  rate_hz: 100"), 14, "  rate_hzz: 100");
  WriteText(dir_ / "scenario.yaml", text);
  const RunResult r = Run({"simulate", (dir_ / "scenario.yaml").string(), "--out",
                           (dir_ / "sim").string()});
  ExpectInputError(r, "simulate", "scenario.yaml", 13,
                   {"unknown key 'imu.rate_hzz'", "did you mean 'rate_hz'"});
  // The valid keys beside it are not unknown.
  EXPECT_EQ(r.err.find("unknown key 'imu.preset'"), std::string::npos) << r;
  EXPECT_FALSE(fs::exists(dir_ / "sim" / "imu.txt"));
}

TEST_F(CliTest, ScenarioWithANumberOutOfRange) {
  std::string text = kScenario;
  text.replace(text.find("  rate_hz: 1\n"), 13, "  rate_hz: -1\n");
  WriteText(dir_ / "scenario.yaml", text);
  const RunResult r = Run({"simulate", (dir_ / "scenario.yaml").string(), "--out",
                           (dir_ / "sim").string()});
  ExpectInputError(r, "simulate", "scenario.yaml", 16, {"gnss.rate_hz", "(0, 100]", "-1"});
}

// A YAML key that is not a scalar (a sequence or a map used as a key) is bad input like any
// other: exit code 2 with its place, not an internal error (found by fuzz/scenario_fuzz).
TEST_F(CliTest, ScenarioWithANonScalarKey) {
  struct Case {
    std::string from, to;
    long line;
    std::vector<std::string> what;
  };
  const Case cases[] = {
      // in a map: the section, the key as written and the key it resembles
      {"  preset: industrial\n", "  [preset]: industrial\n", 14,
       {"'imu': expected a key that is a word, got a sequence used as a key: '[preset]'",
        "did you mean 'preset'?"}},
      // a segment type
      {"    - cruise: {duration_s: 10}\n", "    - {[cruise]: 1}\n", 11,
       {"trajectory segment: expected a segment type", "got a sequence used as a key: '[cruise]'"}},
      // beside segments
      {"  segments:\n", "  {}: 1\n  segments:\n", 8,
       {"'trajectory': expected a key that is a word, got a map used as a key: '{}'"}},
      // at the top level
      {"seed: 3\n", "? [seed, 3]\n", 2,
       {"top level: expected a key that is a word, got a sequence used as a key: '[seed, 3]'"}},
  };
  for (const Case& c : cases) {
    std::string text = kScenario;
    text.replace(text.find(c.from), c.from.size(), c.to);
    WriteText(dir_ / "scenario.yaml", text);
    const RunResult r = Run({"simulate", (dir_ / "scenario.yaml").string(), "--out",
                             (dir_ / "sim").string()});
    SCOPED_TRACE(c.to);
    ExpectInputError(r, "simulate", "scenario.yaml", c.line, {});
    for (const std::string& piece : c.what) {
      EXPECT_NE(r.err.find(piece), std::string::npos) << "no '" << piece << "' in\n" << r;
    }
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r;
    EXPECT_FALSE(fs::exists(dir_ / "sim" / "imu.txt"));
  }
}

TEST_F(CliTest, ConfigWithANonScalarKey) {
  const long line = ConfigLine("  rts:");
  ConfigAt(line) = "  [rts]: false";
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "config.yaml", line, {"unknown key"});
}

TEST_F(CliTest, EmptyScenarioFile) {
  WriteText(dir_ / "scenario.yaml", "");
  const RunResult r = Run({"simulate", (dir_ / "scenario.yaml").string(), "--out",
                           (dir_ / "sim").string()});
  ExpectInputError(r, "simulate", "scenario.yaml", 0, {"expected a YAML map"});
}

}  // namespace
}  // namespace memsgins::cli_test
