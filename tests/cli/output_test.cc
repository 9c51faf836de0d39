// The real `memsgins` binary on a small valid data set: the happy path, output folders that
// are missing (created) or cannot be written (a clear error), and no partial output when a
// run fails.
#include <set>

#include "cli/cli_fixture.h"

namespace memsgins::cli_test {
namespace {

// Splits a line at blanks.
std::vector<std::string> Fields(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> f;
  std::string w;
  while (in >> w) f.push_back(w);
  return f;
}


// The filter on a static data set: one .nav line per IMU record, at the IMU epochs, and the
// position held within metres of the GNSS point (a broken filter drifts by kilometres in 60 s
// or leaves NaN behind).
TEST_F(CliTest, FilterHappyPathWritesOneNavLinePerImuRecord) {
  const RunResult r = WriteAndFilter();
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r;
  const std::vector<std::string> nav = DataLines(OutDir() / "kf.nav");
  ASSERT_EQ(nav.size(), static_cast<size_t>(kImuRecords));
  EXPECT_TRUE(fs::exists(OutDir() / "kf_std.txt"));
  EXPECT_TRUE(fs::exists(OutDir() / "kf_imu_errors.txt"));
  EXPECT_TRUE(Temporaries(OutDir()).empty());
  const double m_per_deg = 111000.0;
  for (size_t k = 0; k < nav.size(); ++k) {
    const std::vector<std::string> f = Fields(nav[k]);
    ASSERT_EQ(f.size(), 11u) << "kf.nav line " << k + 1 << ": " << nav[k];
    const double sow = std::stod(f[1]);
    ASSERT_NEAR(sow, ImuSow(static_cast<int>(k)), 1e-6) << "kf.nav line " << k + 1;
    const double lat = std::stod(f[2]), lon = std::stod(f[3]), h = std::stod(f[4]);
    ASSERT_TRUE(std::isfinite(lat) && std::isfinite(lon) && std::isfinite(h)) << nav[k];
    ASSERT_LT(std::abs(lat - kLatDeg) * m_per_deg, 5.0) << "kf.nav line " << k + 1;
    ASSERT_LT(std::abs(lon - kLonDeg) * m_per_deg * std::cos(kLatDeg * math::kDegToRad), 5.0)
        << "kf.nav line " << k + 1;
    ASSERT_LT(std::abs(h - kHeightM), 5.0) << "kf.nav line " << k + 1;
    for (int v = 5; v < 8; ++v) ASSERT_LT(std::abs(std::stod(f[v])), 0.5) << nav[k];
  }
}

// Rates declared as rates are converted at the border: the same static set given as rad/s
// and m/s^2 runs and gives the same number of epochs.
TEST_F(CliTest, RatesDeclaredAsRatesAreAccepted) {
  for (int k = 0; k < kImuRecords; ++k) {
    ImuAt(ImuLine(k)) = ImuRecord(ImuSow(k), OmegaIeN(), SpecificForceN());
  }
  config_.insert(config_.begin() + ConfigLine("  imu_rate_hz:"), "  imu_data: rates");
  const RunResult r = WriteAndFilter();
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(DataLines(OutDir() / "kf.nav").size(), static_cast<size_t>(kImuRecords));
}

TEST_F(CliTest, MissingOutputFolderIsCreatedWithItsParents) {
  ConfigAt(ConfigLine("  dir:")) = "  dir: results/run_1/filter";
  const RunResult r = WriteAndFilter();
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(DataLines(dir_ / "results/run_1/filter/kf.nav").size(),
            static_cast<size_t>(kImuRecords));
}

TEST_F(CliTest, MissingOutputFolderGivenWithOutIsCreated) {
  WriteAll();
  const RunResult r = Run({"filter", ConfigPath().string(), "--out", (dir_ / "a/b").string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(DataLines(dir_ / "a/b/kf.nav").size(), static_cast<size_t>(kImuRecords));
  EXPECT_FALSE(fs::exists(OutDir())) << "--out must replace the configuration's folder";
}

// /proc does not allow new folders, even for root.
TEST_F(CliTest, UnwritableOutputFolderUnderProcIsAClearError) {
  WriteAll();
  const std::string out = "/proc/memsgins_cli_test_out";
  const RunResult r = Run({"filter", ConfigPath().string(), "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_NE(r.err.find("memsgins filter: error: "), std::string::npos) << r;
  EXPECT_NE(r.err.find(out), std::string::npos) << "the message must name the folder:\n" << r;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r;
}

// A folder below a regular file cannot exist (root or not).
TEST_F(CliTest, OutputFolderBelowARegularFileIsAClearError) {
  WriteAll();
  const std::string out = (dir_ / "imu.txt" / "out").string();
  const RunResult r = Run({"filter", ConfigPath().string(), "--out", out});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_NE(r.err.find("memsgins filter: error: "), std::string::npos) << r;
  EXPECT_NE(r.err.find(out), std::string::npos) << "the message must name the folder:\n" << r;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r;
  EXPECT_EQ(ReadText(ImuPath()).substr(0, 5), "# sow") << "the input must be left alone";
}

// An output folder that is a file itself.
TEST_F(CliTest, OutputFolderThatIsAFileIsAClearError) {
  WriteAll();
  const RunResult r = Run({"filter", ConfigPath().string(), "--out", GnssPath().string()});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_NE(r.err.find("memsgins filter: error: "), std::string::npos) << r;
  EXPECT_NE(r.err.find(GnssPath().string()), std::string::npos) << r;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r;
  EXPECT_EQ(DataLines(GnssPath()).size(), static_cast<size_t>(kGnssFixes));
}

// A previous good result survives a run that fails late in the IMU file: the outputs are
// byte for byte the previous ones and no temporary is left behind.
TEST_F(CliTest, FailedRunLeavesThePreviousOutputIntact) {
  const RunResult good = WriteAndFilter();
  ASSERT_EQ(good.exit_code, 0) << good;
  std::set<std::string> before_names;
  std::vector<std::pair<std::string, std::string>> before;
  for (const auto& e : fs::directory_iterator(OutDir())) {
    before.emplace_back(e.path().filename().string(), ReadText(e.path()));
    before_names.insert(e.path().filename().string());
  }
  ASSERT_TRUE(before_names.count("kf.nav"));

  const int bad = kImuRecords - 100;
  ImuAt(ImuLine(bad)) = fmt::format("{:.2f} 0 0 0 0 0 zero", ImuSow(bad));
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "imu.txt", ImuLine(bad), {"column 7 (dv_z)", "'zero'"});

  std::set<std::string> after_names;
  for (const auto& e : fs::directory_iterator(OutDir())) {
    after_names.insert(e.path().filename().string());
  }
  EXPECT_EQ(after_names, before_names);
  for (const auto& [name, text] : before) {
    EXPECT_TRUE(ReadText(OutDir() / name) == text) << name << " changed by the failed run";
  }
  EXPECT_TRUE(Temporaries(OutDir()).empty());
}

// The same with a fresh folder: a failed run writes nothing at all.
TEST_F(CliTest, FailedRunWritesNoOutput) {
  ImuAt(ImuLine(kImuRecords - 1)) = fmt::format("{:.2f} 0 0 0 0 0 nan", ImuSow(kImuRecords - 1));
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "imu.txt", ImuLine(kImuRecords - 1), {"finite"});
  EXPECT_FALSE(fs::exists(OutDir() / "kf.nav"));
  EXPECT_TRUE(Temporaries(OutDir()).empty());
}

// Every command reports a bad input the same way.
TEST_F(CliTest, SmoothAndCompareReportBadInputLikeFilter) {
  ImuAt(ImuLine(10)) = fmt::format("{:.2f} 0 0 0 abc 0 0", ImuSow(10));
  WriteAll();
  for (const std::string cmd : {"smooth", "compare"}) {
    const RunResult r = Run({cmd, ConfigPath().string()});
    ExpectInputError(r, cmd, "imu.txt", ImuLine(10), {"column 5 (dv_x)", "'abc'"});
  }
  EXPECT_FALSE(fs::exists(OutDir() / "fg.nav"));
}

TEST_F(CliTest, MissingConfigFileIsAnError) {
  const RunResult r = Run({"filter", (dir_ / "nope.yaml").string()});
  ExpectInputError(r, "filter", "nope.yaml", 0, {"cannot open"});
}

}  // namespace
}  // namespace memsgins::cli_test
