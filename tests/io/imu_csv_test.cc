// Generic column IMU files: the conversions against closed forms over random mappings, the
// time scales, the mounting rotation, gaps, and one test per class of bad input.
#include "memsgins/io/imu_csv.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "io/io_test_util.h"
#include "memsgins/imu/units.h"
#include "memsgins/math/so3.h"

namespace memsgins::io {
namespace {

using math::Mat3;
using math::Vec3;
using testing::ExpectError;
using testing::TempDir;
using testing::WriteText;

// A random rotation.
Mat3 RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return math::ExpSO3(Vec3(n(rng), n(rng), n(rng)));
}

struct Layout {
  int columns = 0;
  int time = 0;
  std::array<int, 3> gyro{}, accel{};
};

// A random placement of time, gyro and accelerometer among `columns` columns (1-based); the
// other columns hold text.
Layout RandomLayout(std::mt19937_64& rng) {
  Layout l;
  l.columns = 7 + static_cast<int>(rng() % 5);
  std::vector<int> c(static_cast<size_t>(l.columns));
  for (int i = 0; i < l.columns; ++i) c[static_cast<size_t>(i)] = i + 1;
  std::shuffle(c.begin(), c.end(), rng);
  l.time = c[0];
  for (size_t k = 0; k < 3; ++k) {
    l.gyro[k] = c[1 + k];
    l.accel[k] = c[4 + k];
  }
  return l;
}

TEST(ImuCsvTest, RatesVaryingLinearlyGiveExactIncrementsOverRandomMappings) {
  TempDir dir;
  for (int seed = 0; seed < 30; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0), dt(0.005, 0.009);
    const Layout l = RandomLayout(rng);
    const bool deg = seed % 2 == 0, in_g = seed % 3 == 0;
    const Mat3 R = RandomRotation(rng);
    // w(t) = a + b (t - t0) in the file's units; f likewise.
    Vec3 wa, wb, fa, fb;
    for (int k = 0; k < 3; ++k) {
      wa[k] = u(rng);
      wb[k] = u(rng);
      fa[k] = 2.0 * u(rng);
      fb[k] = u(rng);
    }
    const double t0 = 100000.0 + 1000.0 * std::abs(u(rng));
    std::string text = seed % 4 == 0 ? "a header line,with,names\n" : "";
    std::vector<double> times;
    double t = t0;
    for (int i = 0; i < 200; ++i) {
      if (i > 0) t += dt(rng);
      times.push_back(t);
      std::vector<std::string> f(static_cast<size_t>(l.columns), "x");
      f[static_cast<size_t>(l.time - 1)] = fmt::format("{:.17g}", t);
      for (size_t k = 0; k < 3; ++k) {
        f[static_cast<size_t>(l.gyro[k] - 1)] = fmt::format("{:.17g}", wa[k] + wb[k] * (t - t0));
        f[static_cast<size_t>(l.accel[k] - 1)] = fmt::format("{:.17g}", fa[k] + fb[k] * (t - t0));
      }
      for (size_t k = 0; k < f.size(); ++k) text += (k ? (seed % 2 ? "," : " ") : "") + f[k];
      text += "\n";
    }
    const std::string path = dir.File("imu.csv");
    WriteText(path, text);
    ImuCsvReadOptions o;
    o.format.header_lines = seed % 4 == 0 ? 1 : 0;
    o.format.time_column = l.time;
    o.format.gyro_columns = l.gyro;
    o.format.accel_columns = l.accel;
    o.format.gyro_unit = deg ? GyroUnit::kDegPerS : GyroUnit::kRadPerS;
    o.format.accel_unit = in_g ? AccelUnit::kG : AccelUnit::kMps2;
    o.format.R_body_sensor = R;
    o.nominal_rate_hz = 150.0;
    const ImuCsvData d = ReadImuCsv(path, o);
    ASSERT_EQ(d.samples.size(), times.size());
    EXPECT_TRUE(d.warnings.empty());
    EXPECT_EQ(d.gps_week, -1);
    const double ws = deg ? math::kDegToRad : 1.0, fs = in_g ? imu::kStandardGravity : 1.0;
    for (size_t i = 0; i < times.size(); ++i) {
      ASSERT_EQ(d.samples[i].t_s, times[i]);
      Vec3 dtheta, dv;
      if (i == 0) {
        dtheta = wa * (1.0 / 150.0);
        dv = fa * (1.0 / 150.0);
      } else {
        const double s0 = times[i - 1] - t0, s1 = times[i] - t0;
        dtheta = wa * (s1 - s0) + wb * (s1 * s1 - s0 * s0) / 2.0;
        dv = fa * (s1 - s0) + fb * (s1 * s1 - s0 * s0) / 2.0;
      }
      ASSERT_LT((d.samples[i].dtheta_rad - R * dtheta * ws).norm(), 1e-12) << "seed " << seed;
      ASSERT_LT((d.samples[i].dv_mps - R * dv * fs).norm(), 1e-11) << "seed " << seed;
    }
  }
}

TEST(ImuCsvTest, IncrementUnitsAreTakenAsTheyAre) {
  TempDir dir;
  const std::string path = dir.File("inc.txt");
  WriteText(path, "10.00 1 2 3 4 5 6\n10.01 -1 0.5 0 0 0 1\n");
  ImuCsvReadOptions o;
  o.format.gyro_unit = GyroUnit::kDeg;
  o.format.accel_unit = AccelUnit::kMps;
  o.nominal_rate_hz = 100.0;
  const ImuCsvData d = ReadImuCsv(path, o);
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_NEAR((d.samples[1].dtheta_rad - Vec3(-1, 0.5, 0) * math::kDegToRad).norm(), 0.0, 1e-15);
  EXPECT_EQ(d.samples[1].dv_mps, Vec3(0, 0, 1));
  EXPECT_EQ(d.samples[0].dv_mps, Vec3(4, 5, 6));
}

// The walk's mounting: at rest the sensor's z axis reads +1 g; rotated by roll, pitch, yaw
// [180, 0, -90] deg it is the level FRD body's (0, 0, -g), and sensor x, y become -y, -x.
TEST(ImuCsvTest, MountingRotationOfTheWalkRecording) {
  TempDir dir;
  const std::string path = dir.File("rest.csv");
  WriteText(path, "1.0,0,0,1,0.1,0.2,0.3\n1.01,0,0,1,0.1,0.2,0.3\n");
  ImuCsvReadOptions o;
  o.format.accel_columns = {2, 3, 4};
  o.format.gyro_columns = {5, 6, 7};
  o.format.accel_unit = AccelUnit::kG;
  o.format.R_body_sensor = math::DcmFromEuler(Vec3(180.0, 0.0, -90.0) * math::kDegToRad);
  o.nominal_rate_hz = 100.0;
  const ImuCsvData d = ReadImuCsv(path, o);
  EXPECT_LT((d.samples[1].dv_mps / 0.01 - Vec3(0, 0, -imu::kStandardGravity)).norm(), 1e-12);
  EXPECT_LT((d.samples[1].dtheta_rad / 0.01 - Vec3(-0.2, -0.1, -0.3)).norm(), 1e-12);
}

TEST(ImuCsvTest, TimeScales) {
  TempDir dir;
  ImuCsvReadOptions o;
  o.nominal_rate_hz = 100.0;
  // UNIX seconds: as GPS time counted from 1970 (the walk) and as UTC with 18 leap seconds;
  // the fraction is kept to the last digit.
  const std::string unix_path = dir.File("unix.csv");
  WriteText(unix_path, "1756402240.9610000,0,0,0,0,0,0\n1756402240.9670007,0,0,0,0,0,0\n");
  o.format.time_system = ImuTimeSystem::kUnixGps;
  ImuCsvData d = ReadImuCsv(unix_path, o);
  EXPECT_EQ(d.gps_week, 2381);
  EXPECT_NEAR(d.samples[0].t_s, 408640.961, 1e-10);
  EXPECT_NEAR(d.samples[1].t_s, 408640.9670007, 1e-10);
  o.format.time_system = ImuTimeSystem::kUnixUtc;
  o.format.time_offset_s = -0.5;
  d = ReadImuCsv(unix_path, o);
  EXPECT_NEAR(d.samples[0].t_s, 408658.461, 1e-10);
  EXPECT_TRUE(d.warnings.empty());
  // Before 2017 the default 18 leap seconds are wrong: a warning says so.
  WriteText(unix_path, "1400000000.0,0,0,0,0,0,0\n1400000000.01,0,0,0,0,0,0\n");
  d = ReadImuCsv(unix_path, o);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], ::testing::HasSubstr("leap_seconds"));
  // GPS week and seconds of week across a week boundary: the time runs on past 604800 s.
  o.format = ImuColumnFormat();
  o.format.time_system = ImuTimeSystem::kGpsWeekSow;
  o.format.week_column = 1;
  o.format.time_column = 2;
  o.format.gyro_columns = {3, 4, 5};
  o.format.accel_columns = {6, 7, 8};
  const std::string week_path = dir.File("week.txt");
  WriteText(week_path,
            "2381 604799.99 0 0 0 0 0 0\n2382 0.00 0 0 0 0 0 0\n2382 0.01 0 0 0 0 0 0\n");
  d = ReadImuCsv(week_path, o);
  EXPECT_EQ(d.gps_week, 2381);
  ASSERT_EQ(d.samples.size(), 3u);
  EXPECT_NEAR(d.samples[1].t_s, 604800.0, 1e-9);
  EXPECT_NEAR(d.samples[2].t_s, 604800.01, 1e-9);
}

TEST(ImuCsvTest, GapsAreBridgedUpToTheLimitAndRefusedBeyond) {
  TempDir dir;
  const std::string path = dir.File("gaps.csv");
  // 100 Hz with a 0.05 s gap after line 3 and a 0.02 s one after line 5.
  WriteText(path,
            "0.00,0,0,0,0,0,0\n0.01,0,0,0,0,0,0\n0.02,1,0,0,0,0,0\n0.07,1,0,0,0,0,0\n"
            "0.08,1,0,0,0,0,0\n0.10,1,0,0,0,0,0\n0.11,1,0,0,0,0,0\n");
  ImuCsvReadOptions o;
  o.nominal_rate_hz = 100.0;
  o.max_gap_s = 0.1;
  ImuCsvData d = ReadImuCsv(path, o);
  EXPECT_EQ(d.bridged_gaps, 2u);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], ::testing::HasSubstr("bridged 2 IMU gaps"));
  EXPECT_THAT(d.warnings[0], ::testing::HasSubstr(path + ":4"));
  EXPECT_THAT(d.warnings[0], ::testing::HasSubstr(path + ":6"));
  // The bridged record's rate integral covers the whole gap (trapezoid of 1 and 1 rad/s).
  EXPECT_NEAR(d.samples[3].dtheta_rad.x(), 0.05, 1e-12);
  o.max_gap_s = 0.04;
  ExpectError([&] { ReadImuCsv(path, o); },
              {path + ":4:", "gap of 0.05 s", "from t = 0.020000 to 0.070000"});
}

TEST(ImuCsvTest, BadInput) {
  TempDir dir;
  const std::string path = dir.File("bad.csv");
  ImuCsvReadOptions o;
  o.nominal_rate_hz = 100.0;
  WriteText(path, "time,gx,gy,gz,ax,ay,az\n0.0,0,0,0,0,0,0\n");
  ExpectError([&] { ReadImuCsv(path, o); },
              {path + ":1:", "column 1 (time)", "'time'", "header_lines"});
  WriteText(path, "0.0,0,0,0,0,0\n");
  ExpectError([&] { ReadImuCsv(path, o); }, {path + ":1:", "at least 7 columns", "got 6"});
  WriteText(path, "0.0,0,0,0,0,0,0\n0.01,0,0,nan,0,0,0\n");
  ExpectError([&] { ReadImuCsv(path, o); }, {path + ":2:", "column 4 (gyro)"});
  WriteText(path, "0.0,0,0,0,0,0,0\n0.0,0,0,0,0,0,0\n");
  ExpectError([&] { ReadImuCsv(path, o); }, {path + ":2:", "duplicated epoch"});
  WriteText(path, "");
  ExpectError([&] { ReadImuCsv(path, o); }, {path, "empty file"});
  WriteText(path, "0.0,0,0,0,0,0,0\n");
  ImuCsvReadOptions w = o;
  w.start_s = 5.0;
  ExpectError([&] { ReadImuCsv(path, w); }, {"inside the time window"});
  ImuCsvReadOptions m = o;
  m.format.R_body_sensor(0, 0) = -1.0;  // a reflection
  ExpectError([&] { ReadImuCsv(path, m); }, {"rotation", "det"});
  m = o;
  m.format.accel_columns = {2, 6, 7};
  ExpectError([&] { ReadImuCsv(path, m); }, {"column 2 is used twice"});
  m = o;
  m.nominal_rate_hz = 0.0;
  ExpectError([&] { ReadImuCsv(path, m); }, {"nominal IMU rate"});
  // UNIX times outside 1980-2200, up to 1e308 (which overflowed the int64 it was cast to:
  // found by fuzz/imu_csv_fuzz), are refused with their line, on both UNIX scales.
  for (const ImuTimeSystem scale : {ImuTimeSystem::kUnixUtc, ImuTimeSystem::kUnixGps}) {
    m = o;
    m.format.time_system = scale;
    for (const char* t : {"1e308", "-1e308", "315964799", "7258118401"}) {
      SCOPED_TRACE(t);
      WriteText(path, "1756402240.961,0,0,0,0,0,0\n" + std::string(t) + ",0,0,0,0,0,0\n");
      ExpectError([&] { ReadImuCsv(path, m); }, {path + ":2:", "expected a UNIX time"});
    }
  }
}

}  // namespace
}  // namespace memsgins::io
