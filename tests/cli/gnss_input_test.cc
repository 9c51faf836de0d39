// Bad GNSS files given to the real `memsgins filter`: exit code 2 and a message naming the
// file, the line and what was expected.
#include "cli/cli_fixture.h"

namespace memsgins::cli_test {
namespace {

double GnssSow(int j) { return kT0Sow + 1.0 + j; }

TEST_F(CliTest, EmptyGnssFile) {
  WriteAll();
  WriteText(GnssPath(), "");
  const RunResult r = Run({"filter", ConfigPath().string()});
  ExpectInputError(r, "filter", "gnss.txt", 0, {"expected GNSS fixes", "empty file"});
}

TEST_F(CliTest, TruncatedGnssFile) {
  WriteAll();
  std::string text = ReadText(GnssPath());
  text.pop_back();
  size_t p = text.rfind('\n') + 1;
  for (int f = 0; f < 2; ++f) p = text.find(' ', p) + 1;  // start of the 3rd field (lon)
  text.resize(p + 4);                                      // "114." of the longitude
  WriteText(GnssPath(), text);
  const RunResult r = Run({"filter", ConfigPath().string()});
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(kGnssFixes - 1),
                   {"expected 7 numeric columns", "got 3"});
}

TEST_F(CliTest, NonNumericGnssLatitude) {
  const int j = 12;
  GnssAt(GnssLine(j)) = fmt::format("{:.3f} 30.5N 114.5 20 0.5 0.5 1", GnssSow(j));
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j), {"column 2 (lat)", "'30.5N'"});
}

TEST_F(CliTest, GnssStdZero) {
  const int j = 10;
  GnssAt(GnssLine(j)) = GnssRecord(GnssSow(j), kLatDeg, kLonDeg, kHeightM, "0.5", "0", "1.0");
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j),
                   {"expected a position std > 0 m in column 6 (std_e)", "got 0"});
}

TEST_F(CliTest, GnssStdNegative) {
  const int j = 11;
  GnssAt(GnssLine(j)) = GnssRecord(GnssSow(j), kLatDeg, kLonDeg, kHeightM, "-0.5");
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j),
                   {"expected a position std > 0 m in column 5 (std_n)", "got -0.5"});
}

// A std of 1e-200 m is positive but its inverse square overflows: the smoother's cost was inf
// and Ceres reported "CONVERGENCE". Refused like a zero std.
TEST_F(CliTest, GnssStdTooSmall) {
  const int j = 13;
  GnssAt(GnssLine(j)) = GnssRecord(GnssSow(j), kLatDeg, kLonDeg, kHeightM, "1e-200");
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j),
                   {"expected a position std >= 0.0001 m (0.1 mm) in column 5 (std_n)",
                    "got 1e-200"});
}

TEST_F(CliTest, GnssStdNan) {
  const int j = 12;
  GnssAt(GnssLine(j)) = GnssRecord(GnssSow(j), kLatDeg, kLonDeg, kHeightM, "0.5", "0.5", "nan");
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j),
                   {"expected a finite number in column 7 (std_d)", "'nan'"});
}

// Every fix 1000 s after the IMU data: none can be used; the message gives both spans.
TEST_F(CliTest, GnssOutsideTheImuTimeSpan) {
  for (int j = 0; j < kGnssFixes; ++j) {
    GnssAt(GnssLine(j)) = GnssRecord(kT0Sow + 1000.0 + j, kLatDeg, kLonDeg, kHeightM);
  }
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", 0,
                   {"expected GNSS fixes inside the time window", "101000"});
}

// Fixes partly outside the IMU span are fine: those inside are used.
TEST_F(CliTest, GnssPartlyOutsideTheImuTimeSpanIsAccepted) {
  for (int j = 0; j < kGnssFixes; ++j) {
    GnssAt(GnssLine(j)) = GnssRecord(kT0Sow - 29.0 + j, kLatDeg, kLonDeg, kHeightM);
  }
  const RunResult r = WriteAndFilter();
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(DataLines(OutDir() / "kf.nav").size(), static_cast<size_t>(kImuRecords));
}

TEST_F(CliTest, GnssLatitudeOutOfRange) {
  const int j = 20;
  GnssAt(GnssLine(j)) = GnssRecord(GnssSow(j), 91.0, kLonDeg, kHeightM);
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j),
                   {"expected latitude in [-90, 90] deg", "got 91"});
}

TEST_F(CliTest, GnssLongitudeOutOfRange) {
  const int j = 21;
  GnssAt(GnssLine(j)) = GnssRecord(GnssSow(j), kLatDeg, 400.0, kHeightM);
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j),
                   {"expected longitude in [-180, 360) deg", "got 400"});
}

TEST_F(CliTest, GnssTimestampsGoingBackwards) {
  const int j = 30;
  GnssAt(GnssLine(j)) = GnssRecord(GnssSow(j - 5), kLatDeg, kLonDeg, kHeightM);
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j), {"time goes back"});
}

TEST_F(CliTest, DuplicatedGnssEpoch) {
  const int j = 31;
  GnssAt(GnssLine(j)) = GnssRecord(GnssSow(j - 1), kLatDeg, kLonDeg, kHeightM);
  const RunResult r = WriteAndFilter();
  ExpectInputError(r, "filter", "gnss.txt", GnssLine(j), {"duplicated epoch"});
}

}  // namespace
}  // namespace memsgins::cli_test
