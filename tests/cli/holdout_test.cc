// `--holdout` through the real binary: GNSS fixes withheld from every estimator and scored
// as the reference. Bad windows fail with exit code 2 and a message naming --holdout and what
// was expected; on the fixture's static data (no truth) the filter scores the withheld fixes
// and writes summary.json; on a short simulated drive `compare` reports the holdout block of
// every estimator beside the truth's figures.
#include <nlohmann/json.hpp>

#include <cmath>

#include "cli/cli_fixture.h"

namespace memsgins::cli_test {
namespace {

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadText(p)); }

class HoldoutCliTest : public CliTest {
 protected:
  // Exit code 2 and "memsgins CMD: error: --holdout" followed by every piece of `what`.
  static void ExpectHoldoutError(const RunResult& r, const std::string& cmd,
                                 std::initializer_list<std::string> what) {
    EXPECT_EQ(r.exit_code, 2) << r;
    const std::string head = "memsgins " + cmd + ": error: --holdout";
    const size_t at = r.err.find(head);
    ASSERT_NE(at, std::string::npos) << "no '" << head << "' in\n" << r;
    for (const std::string& piece : what) {
      EXPECT_NE(r.err.find(piece, at), std::string::npos)
          << "the message does not say '" << piece << "':\n" << r;
    }
  }
  RunResult Filter(const std::string& holdout) {
    WriteAll();
    return Run({"filter", ConfigPath().string(), "--holdout", holdout});
  }
  void AddOutages(const std::string& windows) {
    config_.push_back("gnss:");
    config_.push_back("  outages: " + windows);
  }
};

TEST_F(HoldoutCliTest, UnreadableText) {
  ExpectHoldoutError(Filter("abc"), "filter", {"cannot read 'abc'", "expected 'auto' or windows t0:len"});
  ExpectHoldoutError(Filter("100010:5,"), "filter", {"cannot read ''", "t0:len"});
  ExpectHoldoutError(Filter("100010:5x"), "filter", {"cannot read '100010:5x'"});
  ExpectHoldoutError(Filter(""), "filter", {"empty", "expected 'auto'"});
}

TEST_F(HoldoutCliTest, LengthMustBePositive) {
  ExpectHoldoutError(Filter("100010:0"), "filter", {"'100010:0'", "expected len > 0"});
  ExpectHoldoutError(Filter("100010:-5"), "filter", {"'100010:-5'", "expected len > 0"});
}

TEST_F(HoldoutCliTest, WindowOutsideTheData) {
  // The data: IMU 100000 ... 100059.99, fixes 100001 ... 100059.
  ExpectHoldoutError(Filter("99990:5"), "filter",
                     {"[99990.000, 99995.000]", "outside the data's time span",
                      "[100001.000, 100059.000]"});
  ExpectHoldoutError(Filter("100050:10"), "filter", {"[100050.000, 100060.000]", "outside"});
}

TEST_F(HoldoutCliTest, OverlappingWindows) {
  ExpectHoldoutError(Filter("100020:10,100010:15"), "filter",
                     {"[100010.000, 100025.000] and [100020.000, 100030.000] overlap"});
  AddOutages("[[100030, 100040]]");
  ExpectHoldoutError(Filter("100035:10"), "filter",
                     {"[100035.000, 100045.000] overlaps the imposed outage", "gnss.outages"});
}

TEST_F(HoldoutCliTest, EveryFixWithheldOrNoneBeforeTheFirstWindow) {
  // The imposed outages take the first and the last fix, the window every other one.
  AddOutages("[[99990, 100001.5], [100058.5, 100070]]");
  ExpectHoldoutError(Filter("100001.5:57"), "filter", {"withhold every GNSS fix"});
  // Fixes 1 ... 5 s imposed away: the estimators have no fix before the window.
  config_.back() = "  outages: [[99990, 100005.5]]";
  ExpectHoldoutError(Filter("100005.5:5"), "filter",
                     {"[100005.500, 100010.500] leaves no GNSS fix before it",
                      "expected the first window after at least one fix"});
}

TEST_F(HoldoutCliTest, AutoWithoutMotion) {
  ExpectHoldoutError(Filter("auto"), "filter",
                     {"--holdout auto: no 30 s window fits", "faster than 0.5 m/s",
                      "give the windows as t0:len"});
}

// No truth: the withheld fixes are the only reference. The fixture's IMU increments are exact
// and its fixes sit on the IMU (no lever arm), so the KF stays within centimetres of them.
TEST_F(HoldoutCliTest, FilterWithoutTruthScoresTheWithheldFixes) {
  const RunResult r = Filter("100020:10, 100040:5");
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.out.find("holdout: 2 windows, 15.0 s in all, 13 GNSS fixes withheld"),
            std::string::npos) << r;
  EXPECT_NE(r.out.find("err/std"), std::string::npos) << r;
  const nlohmann::json s = ReadJson(OutDir() / "summary.json");
  EXPECT_EQ(s["gnss_used"].get<int>(), kGnssFixes - 13);
  ASSERT_EQ(s["holdout_windows"].size(), 2u);
  EXPECT_EQ(s["holdout_windows"][0]["source"], "holdout");
  EXPECT_DOUBLE_EQ(s["holdout_windows"][1]["start_s"].get<double>(), 100040.0);
  EXPECT_DOUBLE_EQ(s["holdout_windows"][1]["end_s"].get<double>(), 100045.0);
  const nlohmann::json& h = s["estimators"]["kf"]["holdout"];
  EXPECT_FALSE(s["estimators"]["kf"].contains("errors"));
  EXPECT_EQ(h["epochs"].get<int>(), 13);
  EXPECT_EQ(h["windows"][0]["fixes"].get<int>(), 9);  // 100021 ... 100029
  EXPECT_EQ(h["windows"][1]["fixes"].get<int>(), 4);  // 100041 ... 100044
  const double drift = h["rms_of_max_horizontal_m"].get<double>();
  EXPECT_GE(drift, 0.0);
  EXPECT_LT(drift, 0.05);
  ASSERT_TRUE(h["ratio_ned"].is_array()) << h;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(h["ratio_ned"][i].get<double>(), 0.0);
    EXPECT_LT(h["ratio_ned"][i].get<double>(), 0.5);  // errors far below the std
  }
  EXPECT_DOUBLE_EQ(h["inside_95_share"].get<double>(), 1.0);
}

// A short drive (static 20 s, then 5 m/s for 60 s), simulated without outages.
const char* const kDrive =
    "name: cli_drive\n"
    "seed: 3\n"
    "start:\n"
    "  sow: 200000.0\n"
    "  llh_deg: [30.5, 114.5, 20.0]\n"
    "  rpy_deg: [0, 0, 45]\n"
    "trajectory:\n"
    "  segments:\n"
    "    - static: {duration_s: 20}\n"
    "    - accelerate: {speed_mps: 5, accel_mps2: 1}\n"
    "    - cruise: {duration_s: 60}\n"
    "imu:\n"
    "  rate_hz: 100\n"
    "  preset: industrial\n"
    "gnss:\n"
    "  rate_hz: 1\n"
    "  std_ned_m: [0.3, 0.3, 0.5]\n";

TEST_F(HoldoutCliTest, CompareOnASimulatedDriveReportsEveryEstimator) {
  WriteText(dir_ / "scenario.yaml", kDrive);
  const RunResult s = Run({"simulate", (dir_ / "scenario.yaml").string(), "--out",
                           (dir_ / "sim").string(), "--seed", "5"});
  ASSERT_EQ(s.exit_code, 0) << s;
  const fs::path out = dir_ / "cmp";
  const RunResult r = Run({"compare", (dir_ / "sim" / "config.yaml").string(), "--out",
                           out.string(), "--holdout", "200050:15"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_NE(r.out.find("holdout"), std::string::npos) << r;
  const nlohmann::json c = ReadJson(out / "comparison.json");
  ASSERT_EQ(c["holdout_windows"].size(), 1u);
  EXPECT_EQ(c["holdout_windows"][0]["fixes_withheld"].get<int>(), 14);  // 200051 ... 200064
  for (const char* name : {"kf", "rts", "fg"}) {
    SCOPED_TRACE(name);
    const nlohmann::json& e = c["estimators"][name];
    ASSERT_TRUE(e.contains("holdout")) << e;
    ASSERT_TRUE(e.contains("errors"));  // the truth stays the reference of the other figures
    const nlohmann::json& h = e["holdout"];
    EXPECT_EQ(h["epochs"].get<int>(), 14);
    ASSERT_EQ(h["windows"].size(), 1u);
    EXPECT_EQ(h["windows"][0]["fixes"].get<int>(), 14);
    const double drift = h["rms_of_max_horizontal_m"].get<double>();
    // Fixes with 0.3 m noise, a 15 s outage of an industrial IMU: decimetres to metres.
    EXPECT_GT(drift, 0.05);
    EXPECT_LT(drift, 5.0);
    EXPECT_DOUBLE_EQ(drift, h["windows"][0]["max_horizontal_m"].get<double>());
    ASSERT_TRUE(h["ratio_ned"].is_array()) << h;
    for (int i = 0; i < 3; ++i) {
      const double q = h["ratio_ned"][i].get<double>();
      EXPECT_TRUE(std::isfinite(q));
      EXPECT_GT(q, 0.1);
      EXPECT_LT(q, 5.0);
    }
    const double share = h["inside_95_share"].get<double>();
    EXPECT_GE(share, 0.0);
    EXPECT_LE(share, 1.0);
  }
  // Simulated data, the estimators consistent: the withheld fixes' 0.3 m noise dominates a
  // 15 s outage of the smoother (0.21 m against the truth), so its errors stay within the
  // combined std (measured 0.56 / 1.27 / 0.90, 93 % inside the 95 % ellipse).
  const nlohmann::json& fg = c["estimators"]["fg"]["holdout"];
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(fg["ratio_ned"][i].get<double>(), 0.3) << i;
    EXPECT_LT(fg["ratio_ned"][i].get<double>(), 2.5) << i;
  }
  EXPECT_GE(fg["inside_95_share"].get<double>(), 0.5);
  // `smooth` without the truth reads the IMU as a stream and keeps only the epochs near the
  // window for the scoring: the same figures as compare's smoother.
  std::string cfg = ReadText(dir_ / "sim" / "config.yaml");
  for (const char* key : {"truth_nav_path:", "truth_imu_errors_path:"}) {
    const size_t at = cfg.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    cfg.erase(at, cfg.find('\n', at) - at);
  }
  WriteText(dir_ / "sim" / "config_no_truth.yaml", cfg);
  const fs::path smooth_out = dir_ / "smooth";
  const RunResult sm = Run({"smooth", (dir_ / "sim" / "config_no_truth.yaml").string(), "--out",
                            smooth_out.string(), "--holdout", "200050:15"});
  ASSERT_EQ(sm.exit_code, 0) << sm;
  const nlohmann::json ss = ReadJson(smooth_out / "summary.json");
  EXPECT_TRUE(ss["imu_streamed"].get<bool>());
  EXPECT_FALSE(ss["estimators"]["fg"].contains("errors"));
  const nlohmann::json& sh = ss["estimators"]["fg"]["holdout"];
  EXPECT_EQ(sh["epochs"].get<int>(), 14);
  EXPECT_NEAR(sh["rms_of_max_horizontal_m"].get<double>(),
              fg["rms_of_max_horizontal_m"].get<double>(), 1e-6);
  EXPECT_NEAR(sh["ratio_ned"][1].get<double>(), fg["ratio_ned"][1].get<double>(), 1e-6);
  EXPECT_EQ(ss["holdout_windows"].size(), 1u);

  // auto on the 86 s drive: margins of a quarter (21.5 s) at each end, one 30 s window in
  // the middle of the span left, where the car moves; the log gives it as --holdout text.
  const RunResult a = Run({"filter", (dir_ / "sim" / "config.yaml").string(), "--out",
                           (dir_ / "auto").string(), "--holdout", "auto"});
  ASSERT_EQ(a.exit_code, 0) << a;
  EXPECT_NE(a.out.find("--holdout auto: 1 window (30 s where the vehicle moves): --holdout "),
            std::string::npos) << a;
  const nlohmann::json as = ReadJson(dir_ / "auto" / "summary.json");
  ASSERT_EQ(as["holdout_windows"].size(), 1u);
  const double start = as["holdout_windows"][0]["start_s"].get<double>();
  EXPECT_NEAR(as["holdout_windows"][0]["end_s"].get<double>() - start, 30.0, 1e-9);
  EXPECT_GE(start, 200020.0);
  EXPECT_LE(start + 30.0, 200066.0);
  EXPECT_GE(as["holdout_windows"][0]["fixes_withheld"].get<int>(), 29);

  const std::string md = ReadText(out / "report.md");
  EXPECT_NE(md.find("## Withheld GNSS fixes (holdout)"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "holdout_1.png") || md.find("holdout_1.png") == std::string::npos);
}

}  // namespace
}  // namespace memsgins::cli_test
