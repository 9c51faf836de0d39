// Readers of the i2Nav text formats: round trips through the writers, every accepted
// separator and comment form, streaming, time windows, and one test per class of bad input
// checking that the message names the file, the line and the expectation.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "io/io_test_util.h"
#include "memsgins/error.h"
#include "memsgins/io/gnss_file.h"
#include "memsgins/io/imu_file.h"
#include "memsgins/io/nav_file.h"

namespace memsgins::io {
namespace {

using testing::ExpectError;
using ::testing::HasSubstr;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

constexpr double kPi = 3.14159265358979323846;

imu::ImuSeries RandomImu(std::mt19937_64& rng, int n, bool odometer) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-14, 1);
  imu::ImuSeries out(static_cast<size_t>(n));
  double t = 456300.0 + std::abs(u(rng)) * 1e5;
  for (auto& s : out) {
    t += 0.005 + 1e-4 * std::abs(u(rng));
    s.t_s = t;
    for (int k = 0; k < 3; ++k) {
      s.dtheta_rad[k] = u(rng) * std::pow(10.0, exponent(rng));
      s.dv_mps[k] = u(rng) * std::pow(10.0, exponent(rng));
    }
    s.odometer_mps = odometer ? 30.0 * u(rng) : 0.0;
  }
  return out;
}

TEST(ImuFileTest, RoundTripIsBitExactOverManySeeds) {
  TempDir dir;
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    const bool odometer = seed % 2 == 1;
    const imu::ImuSeries in = RandomImu(rng, 500, odometer);
    const std::string path = dir.File("imu.txt");
    WriteImuFile(path, in, odometer);
    ImuReadOptions o;
    o.check_increments = false;  // random values, not a physical specific force
    const imu::ImuSeries out = ReadImuFile(path, o);
    ASSERT_EQ(out.size(), in.size());
    for (size_t i = 0; i < in.size(); ++i) {
      ASSERT_EQ(out[i].t_s, in[i].t_s);
      ASSERT_EQ(out[i].dtheta_rad, in[i].dtheta_rad);
      ASSERT_EQ(out[i].dv_mps, in[i].dv_mps);
      ASSERT_EQ(out[i].odometer_mps, in[i].odometer_mps);
    }
  }
}

TEST(ImuFileTest, AcceptsSeparatorsCommentsAndLineEndings) {
  TempDir dir;
  const std::string path = dir.File("mixed.txt");
  WriteText(path,
            "\xEF\xBB\xBF# header comment\r\n"
            "% another comment\n"
            "\n"
            "   \t \n"
            "100.000\t1e-3\t-2E-3\t+3.5e-4\t0.01\t-0.02\t9.8e-2\r\n"
            "100.005, 1, 2, 3, 4, 5, 6\n"
            "  100.010,1,2,3,4,5,6  \n"
            "100.015 ,1 ,2 ,3, 4,5 , 6\n"
            "   # indented comment\n"
            "100.020 0 0 0 0 0 0");  // no final newline
  ImuReadOptions o;
  o.check_increments = false;  // not a physical specific force
  const imu::ImuSeries s = ReadImuFile(path, o);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0].t_s, 100.0);
  EXPECT_EQ(s[0].dtheta_rad, imu::Vec3(1e-3, -2e-3, 3.5e-4));
  EXPECT_EQ(s[0].dv_mps, imu::Vec3(0.01, -0.02, 9.8e-2));
  for (int i = 1; i <= 3; ++i) {
    EXPECT_EQ(s[i].dtheta_rad, imu::Vec3(1, 2, 3));
    EXPECT_EQ(s[i].dv_mps, imu::Vec3(4, 5, 6));
  }
  EXPECT_EQ(s[4].t_s, 100.020);
}

TEST(ImuFileTest, NineColumnsAverageTheOdometerColumns) {
  TempDir dir;
  const std::string path = dir.File("odo9.txt");
  WriteText(path, "1 0 0 0 0 0 0 2 4\n2 0 0 0 0 0 0 -1 3\n");
  const imu::ImuSeries s = ReadImuFile(path);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].odometer_mps, 3.0);
  EXPECT_EQ(s[1].odometer_mps, 1.0);
  ImuReadOptions o;
  o.columns = 7;
  ExpectError([&] { ReadImuFile(path, o); },
              {path + ":1:", "expected 7 numeric columns (sow dtheta_x", "got 9"});
}

TEST(ImuFileTest, StreamingMatchesWholeReadForAnyChunkSize) {
  TempDir dir;
  std::mt19937_64 rng(7);
  const imu::ImuSeries in = RandomImu(rng, 3000, false);
  const std::string path = dir.File("imu.txt");
  WriteImuFile(path, in);
  for (size_t chunk : {size_t{16}, size_t{100}, size_t{4096}, size_t{1} << 22}) {
    ImuReadOptions o;
    o.read_chunk_bytes = chunk;
    o.check_increments = false;
    ImuFileReader reader(path, o);
    imu::ImuSeries got;
    while (reader.ReadChunk(257, &got) > 0) {
    }
    ASSERT_EQ(got.size(), in.size()) << "chunk " << chunk;
    for (size_t i = 0; i < in.size(); ++i) {
      ASSERT_EQ(got[i].t_s, in[i].t_s);
      ASSERT_EQ(got[i].dv_mps, in[i].dv_mps);
    }
    EXPECT_EQ(reader.columns(), 7);
    imu::ImuSample extra;
    EXPECT_FALSE(reader.Next(&extra));  // stays at the end without throwing
  }
  size_t calls = 0;
  double last_t = 0.0;
  ImuReadOptions unchecked;
  unchecked.check_increments = false;
  ForEachImuSample(path, unchecked, [&](const imu::ImuSample& s) {
    ++calls;
    last_t = s.t_s;
  });
  EXPECT_EQ(calls, in.size());
  EXPECT_EQ(last_t, in.back().t_s);
}

TEST(ImuFileTest, TimeWindowIsInclusiveAndStopsReadingAfterTheEnd) {
  TempDir dir;
  const std::string path = dir.File("imu.txt");
  std::string text;
  for (int i = 0; i < 100; ++i) text += fmt::format("{} 0 0 0 0 0 0\n", 10.0 + 0.01 * i);
  text += "this line is never read\n";
  WriteText(path, text);
  ImuReadOptions o;
  o.start_s = 10.2;
  o.end_s = 10.5;
  const imu::ImuSeries s = ReadImuFile(path, o);
  ASSERT_FALSE(s.empty());
  EXPECT_NEAR(s.front().t_s, 10.2, 1e-12);
  EXPECT_NEAR(s.back().t_s, 10.5, 1e-12);
  EXPECT_EQ(s.size(), 31u);
  o.start_s = 20.0;
  o.end_s = 30.0;
  ExpectError([&] { ReadImuFile(path, o); }, {path + ":101:", "got 'this'"});
  o.start_s = 5.0;
  o.end_s = 6.0;
  ExpectError([&] { ReadImuFile(path, o); },
              {path, "expected IMU records inside the time window [5, 6] s, got none"});
}

TEST(ImuFileTest, WeekRolloverIsUnwrapped) {
  TempDir dir;
  const std::string path = dir.File("imu.txt");
  WriteText(path,
            "604799.99 0 0 0 0 0 0\n604799.995 0 0 0 0 0 0\n0.0 0 0 0 0 0 0\n0.005 0 0 0 0 0 0\n");
  const imu::ImuSeries s = ReadImuFile(path);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_DOUBLE_EQ(s[2].t_s, 604800.0);
  EXPECT_DOUBLE_EQ(s[3].t_s, 604800.005);
}

TEST(ImuFileTest, RatesAreConvertedWithTheIntervals) {
  TempDir dir;
  const std::string path = dir.File("rates.txt");
  // 0.1 rad/s and 9.8 m/s^2 on every axis at 100 Hz, one 0.02 s gap.
  WriteText(path,
            "1.00 0.1 0.1 0.1 9.8 9.8 9.8\n1.01 0.1 0.1 0.1 9.8 9.8 9.8\n"
            "1.03 0.1 0.1 0.1 9.8 9.8 9.8\n");
  ImuReadOptions o;
  o.input_is_rates = true;
  o.nominal_rate_hz = 100.0;
  const imu::ImuSeries s = ReadImuFile(path, o);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_NEAR(s[0].dtheta_rad.x(), 0.001, 1e-15);
  EXPECT_NEAR(s[1].dv_mps.y(), 0.098, 1e-12);
  EXPECT_NEAR(s[2].dv_mps.z(), 0.196, 1e-12);
  // The same file read as increments: caught by the scale check.
  ExpectError([&] { ReadImuFile(path); }, {path + ":3:", "looks like specific force rates"});
  o.nominal_rate_hz = 0.0;
  ExpectError([&] { ReadImuFile(path, o); }, {path, "expected a nominal IMU rate > 0 Hz"});
}

struct BadLine {
  std::string name;
  std::string text;
  int line;
  std::string expectation;
};

// Each case written to dir/<name><extension> and read with read: an error naming the file,
// the case's line and its expectation.
template <typename Read>
void ExpectEachBadLine(const TempDir& dir, const std::vector<BadLine>& cases,
                       const std::string& extension, Read read) {
  for (const BadLine& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.File(c.name + extension);
    WriteText(path, c.text);
    ExpectError([&] { read(path); }, {fmt::format("{}:{}: ", path, c.line), c.expectation});
  }
}

TEST(ImuFileTest, EveryBadInputClassNamesFileLineAndExpectation) {
  const std::string good = "100.000 1 2 3 4 5 6\n";
  const std::vector<BadLine> cases = {
      {"non_numeric", good + "100.005 1 abc 3 4 5 6\n", 2,
       "expected a number in column 3 (dtheta_y), got 'abc'"},
      {"trailing_garbage", good + "100.005 1 2 3 4 5 6x\n", 2,
       "expected a number in column 7 (dv_z), got '6x'"},
      {"nan", "# c\n" + good + "100.005 1 2 nan 4 5 6\n", 3,
       "expected a finite number in column 4 (dtheta_z), got 'nan'"},
      {"inf", good + "100.005 1 2 3 -inf 5 6\n", 2,
       "expected a finite number in column 5 (dv_x), got '-inf'"},
      {"overflow", good + "100.005 1 2 3 4 1e999 6\n", 2,
       "expected a finite number in column 6 (dv_y), got '1e999'"},
      {"too_few", good + "100.005 1 2 3 4\n", 2,
       "expected 7 numeric columns (sow dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z), got 5"},
      {"first_line_short", "100.000 1 2 3\n", 1,
       "expected 7 numeric columns (sow dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z), or 8/9 "
       "with odometer speed, got 4"},
      {"count_changes", good + "100.005 1 2 3 4 5 6 7\n", 2, "expected 7 numeric columns"},
      {"empty_field", good + "100.005,1,,3,4,5,6\n", 2,
       "expected a number in column 3 (dtheta_y), got an empty field"},
      {"trailing_comma", good + "100.005,1,2,3,4,5,6,\n", 2, "got an empty field"},
      {"backwards", good + "99.995 1 2 3 4 5 6\n", 2,
       "expected increasing time, got sow 99.995 after 100 (time goes back)"},
      {"duplicate", good + "\n100.000 1 2 3 4 5 6\n", 3,
       "expected increasing time, got sow 100 twice (duplicated epoch)"},
  };
  TempDir dir;
  ExpectEachBadLine(dir, cases, ".imu", [](const std::string& f) { ReadImuFile(f); });
  const std::string empty = dir.File("empty.imu");
  WriteText(empty, "");
  ExpectError([&] { ReadImuFile(empty); }, {empty + ": expected IMU records", "got an empty file"});
  const std::string comments = dir.File("comments.imu");
  WriteText(comments, "# only\n% comments\n\n");
  ExpectError([&] { ReadImuFile(comments); }, {comments, "got an empty file"});
  ExpectError([&] { ReadImuFile(dir.File("missing.imu")); },
              {dir.File("missing.imu"), "cannot open file for reading"});
}

// Random fixes (seeded), with a velocity or without; and the write/read round trip of them.
ins::GnssSeries RandomFixes(std::uint64_t seed, bool with_velocity) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ins::GnssSeries in(200);
  double t = 1000.0 * u(rng);
  for (auto& g : in) {
    t += 0.1 + u(rng);
    g.t_s = t;
    g.llh = ins::Vec3((u(rng) - 0.5) * kPi, (2.0 * u(rng) - 1.0) * kPi * 0.999,
                      -100.0 + 9000.0 * u(rng));
    g.std_ned_m = ins::Vec3(1e-3 + u(rng), 1e-3 + u(rng), 1e-3 + 3.0 * u(rng));
    if (!with_velocity) continue;
    g.has_velocity = true;
    g.v_ned_mps = ins::Vec3(60.0 * (u(rng) - 0.5), 60.0 * (u(rng) - 0.5), 5.0 * (u(rng) - 0.5));
    g.vel_std_ned_mps = ins::Vec3(1e-3 + u(rng), 1e-3 + u(rng), 1e-3 + 0.1 * u(rng));
  }
  return in;
}

void ExpectRoundTrip(const ins::GnssSeries& in, const ins::GnssSeries& out) {
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    ASSERT_EQ(out[i].t_s, in[i].t_s);
    ASSERT_NEAR(out[i].llh.x(), in[i].llh.x(), 1e-15);
    ASSERT_NEAR(out[i].llh.y(), in[i].llh.y(), 1e-15);
    ASSERT_EQ(out[i].llh.z(), in[i].llh.z());
    ASSERT_EQ(out[i].std_ned_m, in[i].std_ned_m);
    ASSERT_EQ(out[i].has_velocity, in[i].has_velocity);
    if (!in[i].has_velocity) continue;
    ASSERT_EQ(out[i].v_ned_mps, in[i].v_ned_mps);
    ASSERT_EQ(out[i].vel_std_ned_mps, in[i].vel_std_ned_mps);
  }
}

TEST(GnssFileTest, RoundTripOverManySeeds) {
  TempDir dir;
  for (int seed = 0; seed < 20; ++seed) {
    const ins::GnssSeries in = RandomFixes(100 + seed, false);
    const std::string path = dir.File("gnss.txt");
    WriteGnssFile(path, in);
    ExpectRoundTrip(in, ReadGnssFile(path));
  }
}

TEST(GnssFileTest, ThirteenColumnsTakeStdFromColumnsEightToTen) {
  TempDir dir;
  const std::string path = dir.File("gnss13.txt");
  WriteText(path,
            "456300 30.5 114.25 20.0  0.1 0.2 0.3  0.01 0.02 0.03  0.4 0.5 0.6\n"
            "456301 30.5 244.0 20.0  0.1 0.2 0.3  0.04 0.05 0.06  0.4 0.5 0.6\n");
  const ins::GnssSeries g = ReadGnssFile(path);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_NEAR(g[0].llh.x(), 30.5 * kPi / 180.0, 1e-15);
  EXPECT_NEAR(g[0].llh.y(), 114.25 * kPi / 180.0, 1e-15);
  EXPECT_EQ(g[0].std_ned_m, ins::Vec3(0.01, 0.02, 0.03));
  EXPECT_EQ(g[1].std_ned_m, ins::Vec3(0.04, 0.05, 0.06));
  EXPECT_NEAR(g[1].llh.y(), (244.0 - 360.0) * kPi / 180.0, 1e-14);  // kept in (-pi, pi]
}

TEST(GnssFileTest, ThirteenColumnsKeepTheVelocityAndItsStd) {
  TempDir dir;
  const std::string path = dir.File("gnss13.txt");
  WriteText(path,
            "456300 30.5 114.25 20.0  0.1 0.2 0.3  0.01 0.02 0.03  0.4 0.5 0.6\n"
            "456301 30.5 114.25 20.0  -12.5 3.25 -0.125  0.04 0.05 0.06  0.01 0.02 0.03\n");
  const ins::GnssSeries g = ReadGnssFile(path);
  ASSERT_EQ(g.size(), 2u);
  for (const ins::GnssSample& s : g) EXPECT_TRUE(s.has_velocity);
  EXPECT_EQ(g[0].v_ned_mps, ins::Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(g[0].vel_std_ned_mps, ins::Vec3(0.4, 0.5, 0.6));
  EXPECT_EQ(g[1].v_ned_mps, ins::Vec3(-12.5, 3.25, -0.125));
  EXPECT_EQ(g[1].vel_std_ned_mps, ins::Vec3(0.01, 0.02, 0.03));
  // The 7-column layout has none.
  const std::string path7 = dir.File("gnss7.txt");
  WriteText(path7, "456300 30.5 114.25 20.0 0.1 0.2 0.3\n");
  EXPECT_FALSE(ReadGnssFile(path7).front().has_velocity);
}

TEST(GnssFileTest, BadVelocityStdNamesFileLineAndColumn) {
  const std::string good = "100 30 114 20 1 2 3 0.1 0.1 0.2 0.05 0.05 0.05\n";
  const std::vector<BadLine> cases = {
      {"zero", good + "101 30 114 20 1 2 3 0.1 0.1 0.2 0 0.05 0.05\n", 2,
       "expected a velocity std > 0 m/s in column 11 (std_vn), got 0"},
      {"negative", good + "101 30 114 20 1 2 3 0.1 0.1 0.2 0.05 -0.05 0.05\n", 2,
       "expected a velocity std > 0 m/s in column 12 (std_ve), got -0.05"},
      {"tiny", good + "101 30 114 20 1 2 3 0.1 0.1 0.2 0.05 0.05 1e-9\n", 2,
       "expected a velocity std >= 0.0001 m/s (0.1 mm/s) in column 13 (std_vd), got 1e-09"},
      {"nan", good + "101 30 114 20 1 2 3 0.1 0.1 0.2 0.05 nan 0.05\n", 2,
       "expected a finite number in column 12 (std_ve), got 'nan'"},
      {"inf_velocity", good + "101 30 114 20 1 inf 3 0.1 0.1 0.2 0.05 0.05 0.05\n", 2,
       "expected a finite number in column 6 (v_e), got 'inf'"},
      {"first_line", "100 30 114 20 1 2 3 0.1 0.1 0.2 0.05 0 0.05\n", 1,
       "column 12 (std_ve), got 0"},
  };
  TempDir dir;
  ExpectEachBadLine(dir, cases, ".gnss", [](const std::string& f) { ReadGnssFile(f); });
}

TEST(GnssFileTest, ThirteenColumnRoundTripOverManySeeds) {
  TempDir dir;
  for (int seed = 0; seed < 20; ++seed) {
    const ins::GnssSeries in = RandomFixes(300 + seed, true);
    const std::string path = dir.File("gnss13.txt");
    WriteGnssFile(path, in);
    if (seed == 0) {
      const std::string text = ReadText(path);
      const std::string first = text.substr(0, text.find('\n'));
      EXPECT_EQ(std::count(first.begin(), first.end(), ' '), 12) << first;
    }
    ExpectRoundTrip(in, ReadGnssFile(path));
  }
  // Fixes with and without a velocity do not share a file.
  ins::GnssSeries mixed(2);
  mixed[1].t_s = 1.0;
  mixed[1].has_velocity = true;
  const std::string path = dir.File("mixed.txt");
  ExpectError([&] { WriteGnssFile(path, mixed); }, {path, "1 of 2 GNSS fixes carry a velocity"});
}

TEST(GnssFileTest, EveryBadInputClassNamesFileLineAndExpectation) {
  const std::string good = "100 30 114 20 0.1 0.1 0.2\n";
  const std::vector<BadLine> cases = {
      {"zero_std", good + "101 30 114 20 0.1 0 0.2\n", 2,
       "expected a position std > 0 m in column 6 (std_e), got 0"},
      {"negative_std", good + "101 30 114 20 0.1 0.1 -0.2\n", 2,
       "expected a position std > 0 m in column 7 (std_d), got -0.2"},
      {"tiny_std", good + "101 30 114 20 0.1 0.1 1e-200\n", 2,
       "expected a position std >= 0.0001 m (0.1 mm) in column 7 (std_d), got 1e-200"},
      {"nan_std", good + "101 30 114 20 nan 0.1 0.2\n", 2,
       "expected a finite number in column 5 (std_n), got 'nan'"},
      {"latitude", good + "101 91 114 20 0.1 0.1 0.2\n", 2,
       "expected latitude in [-90, 90] deg in column 2 (lat), got 91"},
      {"longitude", good + "101 30 360 20 0.1 0.1 0.2\n", 2,
       "expected longitude in [-180, 360) deg in column 3 (lon), got 360"},
      {"height", good + "101 30 114 -2e4 0.1 0.1 0.2\n", 2,
       "expected ellipsoidal height in [-10000, 1000000] m"},
      {"columns", good + "101 30 114 20 0.1 0.1 0.2 1 1\n", 2,
       "expected 7 numeric columns as on the first line"},
      {"first_columns", "101 30 114 20 0.1 0.1\n", 1,
       "expected 7 numeric columns (sow lat lon h std_n std_e std_d) or 13"},
      {"duplicate", good + good, 2, "duplicated epoch"},
      {"backwards", good + "99 30 114 20 0.1 0.1 0.2\n", 2, "expected increasing time"},
      {"text", good + "101 30 114 20 0.1 0.1 abc\n", 2,
       "expected a number in column 7 (std_d), got 'abc'"},
  };
  TempDir dir;
  ExpectEachBadLine(dir, cases, ".gnss", [](const std::string& f) { ReadGnssFile(f); });
  const std::string empty = dir.File("empty.gnss");
  WriteText(empty, "\n\n# nothing\n");
  ExpectError([&] { ReadGnssFile(empty); }, {empty + ": expected GNSS fixes", "got an empty file"});
}

TEST(GnssFileTest, WindowSelectsFixes) {
  TempDir dir;
  const std::string path = dir.File("gnss.txt");
  WriteText(path, "1 30 114 20 1 1 1\n2 30 114 20 1 1 1\n3 30 114 20 1 1 1\n");
  GnssReadOptions o;
  o.start_s = 2.0;
  EXPECT_EQ(ReadGnssFile(path, o).size(), 2u);
  o.start_s = 10.0;
  ExpectError([&] { ReadGnssFile(path, o); }, {"inside the time window"});
  o.require_records = false;
  EXPECT_TRUE(ReadGnssFile(path, o).empty());
}

TEST(NavFileTest, RoundTripWithinTheWrittenResolution) {
  TempDir dir;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ins::Trajectory in(2000);
  double t = 345600.0;
  for (auto& s : in) {
    t += 0.005;
    s.t_s = t;
    s.llh = ins::Vec3(u(rng) * 1.5, u(rng) * kPi * 0.999, 1000.0 * u(rng));
    s.v_n = ins::Vec3(30.0 * u(rng), 30.0 * u(rng), 3.0 * u(rng));
    s.q_nb = math::QuatFromEuler(ins::Vec3(u(rng) * kPi, u(rng) * 1.5, u(rng) * kPi));
  }
  // Yaw just below 0 (would print as 360.000000 if not wrapped after rounding).
  in[0].q_nb = math::QuatFromEuler(ins::Vec3(0.1, 0.2, -1e-12));
  const std::string path = dir.File("out/traj.nav");
  WriteNavFile(path, in);
  const ins::Trajectory out = ReadNavFile(path);
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    ASSERT_NEAR(out[i].t_s, in[i].t_s, 5e-7);
    ASSERT_NEAR(out[i].llh.x(), in[i].llh.x(), 1e-11);
    ASSERT_NEAR(out[i].llh.y(), in[i].llh.y(), 1e-11);
    ASSERT_NEAR(out[i].llh.z(), in[i].llh.z(), 5.1e-5);
    ASSERT_LT((out[i].v_n - in[i].v_n).cwiseAbs().maxCoeff(), 5.1e-5);
    // 5e-7 deg per angle: under 2e-8 rad of rotation.
    ASSERT_LT(out[i].q_nb.angularDistance(in[i].q_nb), 2.6e-8);
  }
  // Format: week 0, lat/lon with 9 decimals, yaw in [0, 360).
  const std::string text = ReadText(path);
  const std::string first = text.substr(0, text.find('\n'));
  EXPECT_EQ(first.substr(0, 2), "0 ");
  size_t line_start = 0;
  int lines = 0;
  while (line_start < text.size()) {
    const size_t end = text.find('\n', line_start);
    const std::string line = text.substr(line_start, end - line_start);
    const double yaw = std::stod(line.substr(line.rfind(' ') + 1));
    ASSERT_GE(yaw, 0.0) << line;
    ASSERT_LT(yaw, 360.0) << line;
    line_start = end + 1;
    ++lines;
  }
  EXPECT_EQ(lines, 2000);
  EXPECT_THAT(first, ::testing::EndsWith(" 0.000000"));
  EXPECT_THAT(first, ::testing::ContainsRegex("^0 345600\\.005000 -?[0-9]+\\.[0-9]{9} "));
}

TEST(NavFileTest, BadInputsNameFileLineAndExpectation) {
  const std::string good = "0 100 30 114 20 0 0 0 0 0 90\n";
  const std::vector<BadLine> cases = {
      {"columns", good + "0 101 30 114 20 0 0 0 0 0\n", 2,
       "expected 11 numeric columns (week sow lat lon h v_n v_e v_d roll pitch yaw), got 10"},
      {"latitude", good + "0 101 -90.5 114 20 0 0 0 0 0 90\n", 2,
       "expected latitude in [-90, 90] deg in column 3 (lat), got -90.5"},
      {"pitch", good + "0 101 30 114 20 0 0 0 0 95 90\n", 2,
       "expected pitch in [-90, 90] deg in column 10 (pitch), got 95"},
      {"nan", good + "0 101 30 114 20 0 NaN 0 0 0 90\n", 2,
       "expected a finite number in column 7 (v_e), got 'NaN'"},
      {"time", good + good, 2, "duplicated epoch"},
  };
  TempDir dir;
  ExpectEachBadLine(dir, cases, ".nav", [](const std::string& f) { ReadNavFile(f); });
  const std::string empty = dir.File("empty.nav");
  WriteText(empty, "");
  ExpectError([&] { ReadNavFile(empty); }, {empty + ": expected trajectory epochs", "empty file"});
}

}  // namespace
}  // namespace memsgins::io

namespace memsgins::io {
namespace {

// Random garbage never crashes a reader: it parses or throws memsgins::Error.
TEST(ReaderRobustnessTest, RandomMutationsThrowOnlyMemsginsErrors) {
  TempDir dir;
  const std::string base =
      "100.000 1e-4 2e-4 3e-4 0.001 0.002 -0.049\n100.005 1e-4 2e-4 3e-4 0.001 0.002 -0.049\n"
      "100.010 1e-4 2e-4 3e-4 0.001 0.002 -0.049\n";
  const std::string gnss = "100 30 114 20 0.1 0.1 0.2\n101 30 114 20 0.1 0.1 0.2\n";
  const std::string nav = "0 100 30 114 20 0 0 0 0 0 90\n0 101 30 114 20 0 0 0 0 0 90\n";
  const std::string alphabet = "0123456789.eE+-, \t\n#%naifxNAIF\r\x01\xff";
  std::mt19937_64 rng(5);
  int errors = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = trial % 3 == 0 ? base : trial % 3 == 1 ? gnss : nav;
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int k = 0; k < edits; ++k) {
      const size_t at = rng() % text.size();
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0:
          text[at] = c;
          break;
        case 1:
          text.insert(text.begin() + static_cast<long>(at), c);
          break;
        default:
          text.erase(at, 1 + rng() % 4);
          break;
      }
      if (text.empty()) text = " ";
    }
    const std::string path = dir.File("fuzz.txt");
    WriteText(path, text);
    try {
      if (trial % 3 == 0) {
        ImuReadOptions o;
        o.check_increments = trial % 2 == 0;
        ReadImuFile(path, o);
      } else if (trial % 3 == 1) {
        ReadGnssFile(path);
      } else {
        ReadNavFile(path);
      }
    } catch (const Error& e) {
      ++errors;
      ASSERT_THAT(e.what(), HasSubstr(path)) << text;
    }
  }
  EXPECT_GT(errors, 1000);  // most mutations are caught
}

}  // namespace
}  // namespace memsgins::io
