// The format registry (io/formats.h) and the one IMU reader interface (io/imu_reader.h): lookups
// by name, the format each configuration selects, every IMU format read through the interface
// against its conversion written out here, and a column file streamed against held.
#include "memsgins/io/formats.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "io/io_test_util.h"
#include "memsgins/imu/units.h"
#include "memsgins/io/gnss_ins_sim.h"
#include "memsgins/io/gps_time.h"
#include "memsgins/io/imu_csv.h"
#include "memsgins/io/imu_file.h"
#include "memsgins/io/inputs.h"
#include "memsgins/math/so3.h"

namespace memsgins::io {
namespace {

using math::Vec3;
using testing::ExpectError;
using testing::TempDir;
using testing::WriteText;

// Bit-for-bit equality of two series.
void ExpectSameSeries(const imu::ImuSeries& a, const imu::ImuSeries& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].t_s, b[k].t_s) << k;
    ASSERT_EQ(a[k].dtheta_rad, b[k].dtheta_rad) << k;
    ASSERT_EQ(a[k].dv_mps, b[k].dv_mps) << k;
    ASSERT_EQ(a[k].odometer_mps, b[k].odometer_mps) << k;
  }
}

imu::ImuSeries ReadThroughInterface(const ProcessingConfig& c) {
  const std::unique_ptr<ImuReader> reader = ImuReaderOf(c)();
  imu::ImuSeries out;
  ReadAllImu(*reader, &out);
  return out;
}

TEST(FormatRegistryTest, LookupsByName) {
  for (const char* name : {"i2nav", "csv", "gnss_ins_sim"}) {
    EXPECT_EQ(FindImuFormat(name).name, name);
  }
  for (const char* name : {"i2nav", "rtklib_pos", "gnss_ins_sim"}) {
    EXPECT_EQ(FindGnssFormat(name).name, name);
  }
  ExpectError([] { FindImuFormat("xsens_mtb"); },
              {"unknown IMU format 'xsens_mtb'", "expected one of i2nav, csv, gnss_ins_sim"});
  ExpectError([] { FindGnssFormat("nmea"); },
              {"unknown GNSS format 'nmea'", "expected one of i2nav, rtklib_pos, gnss_ins_sim"});
}

TEST(FormatRegistryTest, GnssFormatWordsAreTheConfigurationWords) {
  EXPECT_EQ(GnssFormatWords(), (std::vector<std::string>{"i2nav", "rtklib_pos"}));
  for (GnssFormat f : {GnssFormat::kI2nav, GnssFormat::kRtklibPos}) {
    EXPECT_EQ(GnssFormatFromWord(ToString(f)), f);
  }
  EXPECT_STREQ(ToString(GnssFormat::kI2nav), "i2nav");
  EXPECT_STREQ(ToString(GnssFormat::kRtklibPos), "rtklib_pos");
  // The folder format is selected by input.format, not by input.gnss_format.
  ExpectError([] { GnssFormatFromWord("gnss_ins_sim"); },
              {"not a value of input.gnss_format", "i2nav, rtklib_pos"});
}

TEST(FormatRegistryTest, EachConfigurationSelectsOneFormat) {
  ProcessingConfig files;
  files.paths.imu = "imu.txt";
  ProcessingConfig csv = files;
  csv.imu_format = ImuColumnFormat{};
  csv.paths.gnss = "sol.pos";
  csv.gnss_input.format = GnssFormat::kRtklibPos;
  ProcessingConfig with_gnss = files;
  with_gnss.paths.gnss = "gnss.txt";
  ProcessingConfig sim;
  sim.input_format = InputFormat::kGnssInsSim;
  sim.paths.gnss_ins_sim_dir = "sim";
  struct Case {
    const ProcessingConfig* config;
    const char* imu;
    const char* gnss;  // nullptr: none
    bool streams;
  };
  for (const Case& c : {Case{&files, "i2nav", nullptr, true}, Case{&csv, "csv", "rtklib_pos", true},
                        Case{&with_gnss, "i2nav", "i2nav", true},
                        Case{&sim, "gnss_ins_sim", "gnss_ins_sim", false}}) {
    int imu_selecting = 0, gnss_selecting = 0;
    for (const ImuFormatEntry& e : ImuFormats()) imu_selecting += e.selects(*c.config) ? 1 : 0;
    for (const GnssFormatEntry& e : GnssFormats()) gnss_selecting += e.selects(*c.config) ? 1 : 0;
    EXPECT_EQ(imu_selecting, 1) << c.imu;
    EXPECT_EQ(gnss_selecting, c.gnss ? 1 : 0) << c.imu;
    EXPECT_EQ(ImuFormatOf(*c.config).name, c.imu);
    const GnssFormatEntry* g = GnssFormatOf(*c.config);
    if (c.gnss) {
      ASSERT_NE(g, nullptr) << c.gnss;
      EXPECT_EQ(g->name, c.gnss);
    } else {
      EXPECT_EQ(g, nullptr);
    }
    EXPECT_EQ(CanStreamImu(*c.config), c.streams) << c.imu;
  }
}

// i2Nav: WriteImuFile writes the shortest round-trip decimals, so the interface must give the
// written series back exactly (with the window and a bridged gap).
TEST(ImuReaderTest, I2navThroughTheInterfaceGivesTheWrittenSeries) {
  TempDir dir;
  imu::ImuSeries written;
  for (int k = 0; k < 300; ++k) {
    imu::ImuSample s;
    s.t_s = 1000.0 + 0.01 * k + (k >= 200 ? 0.03 : 0.0);
    s.dtheta_rad = Vec3(1e-5 * std::sin(k), -2e-5 * k, 3e-6);
    s.dv_mps = Vec3(0.001 * std::cos(k), 1e-4, -0.0980665 + 1e-6 * k);
    written.push_back(s);
  }
  WriteImuFile(dir.File("imu.txt"), written);
  ProcessingConfig c;
  c.paths.imu = dir.File("imu.txt");
  c.imu_rate_hz = 100.0;
  c.start_time_s = 1000.495;
  c.end_time_s = 1002.475;
  imu::ImuSeries expected;
  for (const imu::ImuSample& s : written) {
    if (s.t_s >= c.start_time_s && s.t_s <= c.end_time_s) expected.push_back(s);
  }
  ASSERT_EQ(expected.size(), 195u);
  ExpectSameSeries(ReadThroughInterface(c), expected);
  ExpectSameSeries(ReadImuFile(c.paths.imu, ImuFileOptions(c)), expected);
  const std::unique_ptr<ImuReader> reader = ImuReaderOf(c)();
  imu::ImuSeries ignored;
  ReadAllImu(*reader, &ignored);
  ASSERT_EQ(reader->Warnings().size(), 1u);
  EXPECT_THAT(reader->Warnings()[0], ::testing::HasSubstr("bridged 1 IMU gap"));
  EXPECT_EQ(reader->source(), c.paths.imu);
  EXPECT_EQ(reader->gps_week(), -1);
}

// A column file of deg/s rates and g, UNIX GPS seconds, mounted rotated: the interface gives
// the trapezoid increments of io/imu_csv.h, computed here the same way.
TEST(ImuReaderTest, CsvThroughTheInterfaceGivesTheTrapezoidIncrements) {
  TempDir dir;
  const double unix_t0 = 1700000000.25;  // GPS week 2288
  const int n = 400;
  std::string text = "time,gx,gy,gz,ax,ay,az\n";
  std::vector<double> t_unix(n);
  std::vector<Vec3> w_deg(n), a_g(n);
  for (int k = 0; k < n; ++k) {
    t_unix[k] = unix_t0 + 0.005 * k + (k >= 300 ? 0.01 : 0.0);
    w_deg[k] = Vec3(0.5 * std::sin(0.1 * k), -0.25, 0.125 * k / n);
    a_g[k] = Vec3(0.01 * std::cos(0.05 * k), 0.0, 1.0);
    text += fmt::format("{:.3f},{},{},{},{},{},{}\n", t_unix[k], w_deg[k].x(), w_deg[k].y(),
                        w_deg[k].z(), a_g[k].x(), a_g[k].y(), a_g[k].z());
  }
  WriteText(dir.File("imu.csv"), text);
  ProcessingConfig c;
  c.paths.imu = dir.File("imu.csv");
  c.imu_rate_hz = 200.0;
  c.imu_max_gap_s = 0.1;
  ImuColumnFormat f;
  f.header_lines = 1;
  f.time_system = ImuTimeSystem::kUnixGps;
  f.gyro_unit = GyroUnit::kDegPerS;
  f.accel_unit = AccelUnit::kG;
  f.R_body_sensor = math::DcmFromEuler(Vec3(math::kPi, 0.0, -math::kPi / 2));
  c.imu_format = f;
  const imu::ImuSeries got = ReadThroughInterface(c);

  // The conversion of io/imu_csv.h: seconds of the first record's GPS week, trapezoid.
  const GpsTime g0 = GpsTimeFromUnix(1700000000, 0.25, 0.0);
  imu::ImuSeries expected;
  for (int k = 0; k < n; ++k) {
    // Whole seconds and fraction taken apart in the text, as the reader does.
    const std::string field = fmt::format("{:.3f}", t_unix[k]);
    const size_t dot = field.find('.');
    const GpsTime g =
        GpsTimeFromUnix(std::stoll(field.substr(0, dot)), std::stod("0" + field.substr(dot)), 0.0);
    imu::ImuSample s;
    s.t_s = (g.week - g0.week) * kSecondsPerWeek + g.sow_s;
    const Vec3 w = w_deg[k] * imu::DegToRad(1.0), a = a_g[k] * imu::GToMps2(1.0);
    if (k == 0) {
      s.dtheta_rad = f.R_body_sensor * Vec3(w * (1.0 / c.imu_rate_hz));
      s.dv_mps = f.R_body_sensor * Vec3(a * (1.0 / c.imu_rate_hz));
    } else {
      const double dt = s.t_s - expected.back().t_s;
      const Vec3 w_prev = w_deg[k - 1] * imu::DegToRad(1.0);
      const Vec3 a_prev = a_g[k - 1] * imu::GToMps2(1.0);
      s.dtheta_rad = f.R_body_sensor * Vec3(0.5 * (w_prev + w) * dt);
      s.dv_mps = f.R_body_sensor * Vec3(0.5 * (a_prev + a) * dt);
    }
    expected.push_back(s);
  }
  ExpectSameSeries(got, expected);

  ImuCsvReadOptions o;
  o.format = f;
  o.nominal_rate_hz = c.imu_rate_hz;
  o.max_gap_s = c.imu_max_gap_s;
  const ImuCsvData whole = ReadImuCsv(c.paths.imu, o);
  ExpectSameSeries(whole.samples, expected);
  const std::unique_ptr<ImuReader> reader = ImuReaderOf(c)();
  imu::ImuSample s;
  ASSERT_TRUE(reader->Next(&s));
  EXPECT_EQ(reader->gps_week(), g0.week);
  EXPECT_EQ(whole.gps_week, g0.week);
  while (reader->Next(&s)) {
  }
  EXPECT_EQ(reader->Warnings(), whole.warnings);
  ASSERT_EQ(whole.warnings.size(), 1u);  // the gap before record 300
  EXPECT_THAT(whole.warnings[0], ::testing::HasSubstr(c.paths.imu + ":302"));
}

// gnss-ins-sim: the interface gives the folder reader's IMU, record for record.
TEST(ImuReaderTest, GnssInsSimThroughTheInterfaceGivesTheFolderReadersImu) {
  TempDir dir;
  std::string time = "time (sec)\n", gyro = "gyro_x (deg/s),gyro_y (deg/s),gyro_z (deg/s)\n",
              accel = "accel_x (m/s^2),accel_y (m/s^2),accel_z (m/s^2)\n";
  std::vector<Vec3> w_deg, f_mps2;
  for (int i = 0; i <= 300; ++i) {
    time += fmt::format("{}\n", i / 100.0);
    w_deg.push_back(Vec3(0.1 * std::sin(0.2 * i), 0.02 * i, -0.5));
    f_mps2.push_back(Vec3(0.3 * std::cos(0.1 * i), 0.01, -9.8));
    gyro += fmt::format("{},{},{}\n", w_deg.back().x(), w_deg.back().y(), w_deg.back().z());
    accel += fmt::format("{},{},{}\n", f_mps2.back().x(), f_mps2.back().y(), f_mps2.back().z());
  }
  WriteText(dir.File("time.csv"), time);
  WriteText(dir.File("gyro-0.csv"), gyro);
  WriteText(dir.File("accel-0.csv"), accel);
  ProcessingConfig c;
  c.input_format = InputFormat::kGnssInsSim;
  c.paths.gnss_ins_sim_dir = dir.path().string();
  c.imu_rate_hz = 100.0;
  c.gnss_ins_sim.time_offset_s = 345600.0;
  c.start_time_s = 345600.5;
  const imu::ImuSeries got = ReadThroughInterface(c);
  const GnssInsSimData whole = ReadGnssInsSimFolder(c.paths.gnss_ins_sim_dir, GnssInsSimOptions(c));
  ExpectSameSeries(got, whole.imu);
  ASSERT_EQ(got.size(), 251u);
  // The trapezoid of io/gnss_ins_sim.h at record 100 (row 150).
  const double deg = imu::DegToRad(1.0);
  const double dt = got[100].t_s - got[99].t_s;
  EXPECT_EQ(got[100].dtheta_rad, Vec3(0.5 * (w_deg[149] * deg + w_deg[150] * deg) * dt));
  EXPECT_EQ(got[100].dv_mps, Vec3(0.5 * (f_mps2[149] + f_mps2[150]) * dt));
  EXPECT_EQ(ImuReaderOf(c)()->source(), c.paths.gnss_ins_sim_dir);
  // Not streamed: ReadInputs holds it even when asked to stream.
  InputOptions stream;
  stream.stream_imu = true;
  const InputData d = ReadInputs(c, stream);
  EXPECT_FALSE(d.imu_streamed);
  ExpectSameSeries(d.imu, whole.imu);
}

// A column file streamed (ImuReaderSource over two passes, which opens a fresh reader at each
// Rewind) gives the records of the held reading; ReadInputs streams it when asked, keeping the
// span and (for the alignment) the prefix.
TEST(ImuReaderTest, CsvStreamedEqualsHeld) {
  TempDir dir;
  std::string text;
  for (int k = 0; k < 3000; ++k) {
    text += fmt::format("{:.2f} {} {} {} {} {} {}\n", 5000.0 + 0.01 * k,
                        0.001 * std::sin(0.01 * k), 0.002, -0.001, 0.1 * std::cos(0.02 * k), 0.0,
                        9.81);
  }
  WriteText(dir.File("imu.txt"), text);
  ProcessingConfig c;
  c.paths.imu = dir.File("imu.txt");
  c.imu_rate_hz = 100.0;
  c.start_time_s = 5001.0;
  c.end_time_s = 5025.0;
  c.imu_format = ImuColumnFormat{};
  const InputData held = ReadInputs(c);
  ASSERT_EQ(held.imu.size(), 2401u);
  InputOptions options;
  options.stream_imu = true;
  const InputData asked = ReadInputs(c, options);
  EXPECT_TRUE(asked.imu_streamed);
  EXPECT_EQ(asked.imu_span.count, held.imu.size());
  EXPECT_EQ(asked.imu_span.first_t_s, held.imu.front().t_s);
  EXPECT_EQ(asked.imu_span.last_t_s, held.imu.back().t_s);
  ImuReaderSource source(ImuReaderOf(c), held.imu_span);
  for (int pass = 0; pass < 2; ++pass) {
    source.Rewind();
    imu::ImuSeries read;
    imu::ImuSample s;
    while (source.Next(&s)) read.push_back(s);
    ExpectSameSeries(read, held.imu);
  }
  EXPECT_EQ(source.Span().count, held.imu.size());
}

// Bad input through the interface keeps its file-and-line message.
TEST(ImuReaderTest, BadRecordsNameTheFileAndLine) {
  TempDir dir;
  WriteText(dir.File("imu.csv"), "1,0,0,0,0,0,9.8\n1.01,0,0,x,0,0,9.8\n");
  ProcessingConfig c;
  c.paths.imu = dir.File("imu.csv");
  c.imu_rate_hz = 100.0;
  c.imu_format = ImuColumnFormat{};
  ExpectError([&] { ReadThroughInterface(c); },
              {c.paths.imu + ":2:", "expected a finite number in column 4 (gyro)", "got 'x'"});
  c.imu_format.reset();
  WriteText(dir.File("imu.csv"), "1 0 0 0 0 0 0.098\n1.01 0 0 0 0 0\n");
  ExpectError([&] { ReadThroughInterface(c); },
              {c.paths.imu + ":2:", "expected 7 numeric columns"});
}

}  // namespace
}  // namespace memsgins::io
