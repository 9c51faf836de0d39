// The input formats as a configuration selects them: the new configuration keys (their
// values, SaveConfig/LoadConfig round trip and errors) and io::ReadInputs (GNSS outside the
// IMU span, week reconciliation, gaps, a gnss-ins-sim folder).
#include "memsgins/io/inputs.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "io/io_test_util.h"
#include "memsgins/io/config.h"
#include "memsgins/math/so3.h"

namespace memsgins::io {
namespace {

using math::Vec3;
using testing::ExpectError;
using ::testing::HasSubstr;
using testing::TempDir;
using testing::WriteText;

constexpr const char* kPosHeader =
    "%  GPST            latitude(deg) longitude(deg) height(m) Q  ns  sdn(m)  sde(m)  sdu(m)  "
    "sdne(m) sdeu(m) sdun(m) age(s) ratio\n";

// A static IMU in UNIX-style GPS seconds at 100 Hz from unix_t0, n records (g units, the
// walk's column layout: time, accel xyz, gyro xyz).
std::string ImuCsv(double unix_t0, int n, double gap_after_s = 0.0, int gap_at = -1) {
  std::string s;
  double t = unix_t0;
  for (int i = 0; i < n; ++i) {
    s += fmt::format("{:.4f},0,0,1,0,0,0,0,0,0,0\n", t);
    t += 0.01 + (i == gap_at ? gap_after_s : 0.0);
  }
  return s;
}

// RTKLIB lines at 1 Hz from a GPST date and time.
std::string Pos(const std::string& date, int hour, int minute, int second0, int n, int q = 1) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    const int sec = second0 + i;
    s += fmt::format(
        "{} {:02d}:{:02d}:{:06.3f} 40.0966916 -105.1471665 1601.435 {} 25 0.0099 "
        "0.0099 0.0100 0 0 0 0 0\n",
        date, hour + (minute + sec / 60) / 60, (minute + sec / 60) % 60,
        static_cast<double>(sec % 60), q);
  }
  return s;
}

std::string Config(const std::string& input, const std::string& extra = "") {
  return "memsgins: 1\ninput:\n" + input +
         "output:\n  dir: out\n  formats: [nav, csv, kml, sbet]\n  kml_max_points: 500\n"
         "  kml_outages: false\n"
         "imu_noise:\n  arw_deg_per_sqrt_h: 0.2\n  vrw_mps_per_sqrt_h: 0.04\n"
         "  gyro_bias_std_deg_per_h: 10\n  accel_bias_std_mgal: 1000\n  corr_time_h: 1\n" +
         extra;
}

const std::string kWalkInput =
    "  imu_path: imu.csv\n  imu_rate_hz: 100\n  imu_max_gap_s: 0.2\n  imu_format:\n"
    "    time: unix_gps\n    time_offset_s: -0.02\n    accel_columns: [2, 3, 4]\n"
    "    gyro_columns: [5, 6, 7]\n    accel_unit: g\n    gyro_unit: rad/s\n"
    "    mounting_rpy_deg: [180, 0, -90]\n"
    "  gnss_path: sol.pos\n  gnss_format: rtklib_pos\n  gnss_quality: [1, 2]\n"
    "  gnss_min_std_m: [0.03, 0.3, 1, 1, 3, 0.5]\n";

TEST(InputConfigTest, NewKeysAreReadAndRoundTrip) {
  TempDir dir;
  WriteText(dir.File("imu.csv"), "");
  WriteText(dir.File("sol.pos"), "");
  WriteText(dir.File("run.yaml"),
            Config(kWalkInput, "alignment:\n  min_gnss_speed_mps: 0.8\n  min_still_s: 2\n"
                               "  course_model_std_deg: 20\n"));
  const ProcessingConfig c = LoadConfig(dir.File("run.yaml"));
  ASSERT_TRUE(c.imu_format.has_value());
  const ImuColumnFormat& f = *c.imu_format;
  EXPECT_EQ(f.time_system, ImuTimeSystem::kUnixGps);
  EXPECT_EQ(f.time_offset_s, -0.02);
  EXPECT_EQ(f.accel_columns, (std::array<int, 3>{2, 3, 4}));
  EXPECT_EQ(f.gyro_columns, (std::array<int, 3>{5, 6, 7}));
  EXPECT_EQ(f.accel_unit, AccelUnit::kG);
  EXPECT_EQ(f.gyro_unit, GyroUnit::kRadPerS);
  math::Mat3 R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  EXPECT_LT((f.R_body_sensor - R).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(c.imu_max_gap_s, 0.2);
  EXPECT_EQ(c.gnss_input.format, GnssFormat::kRtklibPos);
  EXPECT_EQ(c.gnss_input.quality, (std::vector<int>{1, 2}));
  EXPECT_EQ(c.gnss_input.min_std_m[1], 0.03);
  EXPECT_EQ(c.gnss_input.min_std_m[6], 0.5);
  EXPECT_EQ(c.output.formats.size(), 4u);
  EXPECT_EQ(c.output.formats[3], OutputFormat::kSbet);
  EXPECT_EQ(c.output.kml_max_points, 500);
  EXPECT_FALSE(c.output.kml_outages);
  EXPECT_EQ(c.alignment.min_gnss_speed_mps, 0.8);
  EXPECT_EQ(c.alignment.min_still_s, 2.0);
  EXPECT_NEAR(c.alignment.course_model_std_rad, 20.0 * math::kDegToRad, 1e-15);
  // SaveConfig writes them; LoadConfig reads the same values back.
  SaveConfig(c, dir.File("saved.yaml"));
  const ProcessingConfig b = LoadConfig(dir.File("saved.yaml"));
  ASSERT_TRUE(b.imu_format.has_value());
  EXPECT_EQ(b.imu_format->time_system, f.time_system);
  EXPECT_EQ(b.imu_format->time_offset_s, f.time_offset_s);
  EXPECT_EQ(b.imu_format->accel_columns, f.accel_columns);
  EXPECT_EQ(b.imu_format->gyro_unit, f.gyro_unit);
  EXPECT_EQ(b.imu_format->accel_unit, f.accel_unit);
  EXPECT_LT((b.imu_format->R_body_sensor - f.R_body_sensor).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(b.imu_max_gap_s, c.imu_max_gap_s);
  EXPECT_EQ(b.gnss_input.quality, c.gnss_input.quality);
  EXPECT_EQ(b.gnss_input.min_std_m, c.gnss_input.min_std_m);
  EXPECT_EQ(b.output.formats, c.output.formats);
  EXPECT_EQ(b.output.kml_max_points, c.output.kml_max_points);
  EXPECT_EQ(b.alignment.min_gnss_speed_mps, 0.8);
  EXPECT_NEAR(b.alignment.course_model_std_rad, c.alignment.course_model_std_rad, 1e-15);
  EXPECT_EQ(b.paths.imu, c.paths.imu);
}

TEST(InputConfigTest, GnssVelocityKeysAreReadAndRoundTrip) {
  TempDir dir;
  WriteText(dir.File("imu.csv"), "");
  WriteText(dir.File("sol.pos"), "");
  // Default: no configured velocity std, velocity used.
  WriteText(dir.File("run.yaml"), Config(kWalkInput));
  const ProcessingConfig d = LoadConfig(dir.File("run.yaml"));
  EXPECT_FALSE(d.gnss_input.velocity_std_ned_mps.has_value());
  EXPECT_TRUE(d.gnss_model.use_velocity);
  // One number for all axes, and gnss.use_velocity.
  WriteText(dir.File("run.yaml"), Config(kWalkInput + "  gnss_velocity_std_mps: 0.05\n",
                                         "gnss:\n  use_velocity: false\n"));
  const ProcessingConfig c = LoadConfig(dir.File("run.yaml"));
  ASSERT_TRUE(c.gnss_input.velocity_std_ned_mps.has_value());
  EXPECT_EQ(*c.gnss_input.velocity_std_ned_mps, Vec3(0.05, 0.05, 0.05));
  EXPECT_FALSE(c.gnss_model.use_velocity);
  SaveConfig(c, dir.File("saved.yaml"));
  const ProcessingConfig b = LoadConfig(dir.File("saved.yaml"));
  ASSERT_TRUE(b.gnss_input.velocity_std_ned_mps.has_value());
  EXPECT_EQ(*b.gnss_input.velocity_std_ned_mps, Vec3(0.05, 0.05, 0.05));
  EXPECT_FALSE(b.gnss_model.use_velocity);
  // Three numbers.
  WriteText(dir.File("run.yaml"),
            Config(kWalkInput + "  gnss_velocity_std_mps: [0.05, 0.06, 0.1]\n"));
  EXPECT_EQ(*LoadConfig(dir.File("run.yaml")).gnss_input.velocity_std_ned_mps,
            Vec3(0.05, 0.06, 0.1));
  // Absent stays absent through SaveConfig.
  SaveConfig(d, dir.File("saved_default.yaml"));
  EXPECT_FALSE(LoadConfig(dir.File("saved_default.yaml")).gnss_input.velocity_std_ned_mps);
  EXPECT_TRUE(LoadConfig(dir.File("saved_default.yaml")).gnss_model.use_velocity);
}

TEST(InputConfigTest, BadKeys) {
  TempDir dir;
  WriteText(dir.File("imu.csv"), "");
  WriteText(dir.File("sol.pos"), "");
  const std::string path = dir.File("run.yaml");
  auto expect = [&](const std::string& input, const std::vector<std::string>& pieces) {
    WriteText(path, Config(input));
    ExpectError([&] { LoadConfig(path); }, pieces);
  };
  std::string in = kWalkInput;
  expect(in + "  imu_data: rates\n", {"key 'input.imu_data'", "gyro_unit, accel_unit"});
  in = kWalkInput;
  in.replace(in.find("gyro_unit: rad/s"), 16, "gyro_unit: rpm");
  expect(in, {"input.imu_format.gyro_unit", "rad/s | deg/s | rad | deg", "'rpm'"});
  in = kWalkInput;
  in.replace(in.find("mounting_rpy_deg: [180, 0, -90]"), 31,
             "r_body_sensor: [[1, 0, 0], [0, 1, 0], [0, 0, 2]]");
  expect(in, {"run.yaml:", "input.imu_format", "rotation"});
  in = kWalkInput;
  in.replace(in.find("time: unix_gps"), 14, "time: gps_week_sow");
  expect(in, {"missing mandatory key 'input.imu_format.week_column'"});
  in = kWalkInput;
  in.replace(in.find("gnss_format: rtklib_pos"), 23, "gnss_format: i2nav");
  expect(in, {"'gnss_quality' with gnss_format rtklib_pos only"});
  expect("  imu_path: imu.csv\n  imu_rate_hz: 100\n  gnss_path: sol.pos\n"
         "  gnss_velocity_std_mps: 0.05\n",
         {"'gnss_velocity_std_mps' with gnss_format rtklib_pos only"});
  expect(kWalkInput + "  gnss_velocity_std_mps: 0\n", {"input.gnss_velocity_std_mps"});
  expect(kWalkInput + "  gnss_velocity_std_mps: [0.1, 0.1]\n", {"input.gnss_velocity_std_mps"});
  expect("  format: gnss_ins_sim\n  folder: .\n  imu_rate_hz: 100\n  imu_path: imu.csv\n",
         {"no 'imu_path' with input.format gnss_ins_sim"});
  expect("  format: gnss_ins_sim\n  folder: nowhere\n  imu_rate_hz: 100\n",
         {"input.folder", "existing folder"});
  expect(kWalkInput + "  run: 1\n", {"'run' with input.format gnss_ins_sim only"});
  in = kWalkInput;
  in.replace(in.find("gnss_quality: [1, 2]"), 20, "gnss_quality: [1, 7]");
  expect(in, {"input.gnss_quality", "[1, 6]", "'7'"});
  WriteText(path, Config(kWalkInput) + "output:\n  dir: x\n");
  ExpectError([&] { LoadConfig(path); }, {"duplicate key 'output'"});
  std::string bad_out = Config(kWalkInput);
  bad_out.replace(bad_out.find("formats: [nav, csv, kml, sbet]"), 30, "formats: [nav, gpx]");
  WriteText(path, bad_out);
  ExpectError([&] { LoadConfig(path); }, {"output.formats", "nav | csv | kml | sbet", "'gpx'"});
}

// The walk's layout in small: a static IMU on UNIX-style GPS time, RTKLIB fixes partly
// outside its span.
TEST(ReadInputsTest, GnssOutsideTheImuSpanIsDroppedWithCountsOrRefused) {
  TempDir dir;
  // 2025/08/28 17:30:40.000 GPST = UNIX-style GPS seconds 1756402240.
  WriteText(dir.File("imu.csv"), ImuCsv(1756402240.0, 1001));  // 10 s
  WriteText(dir.File("sol.pos"), std::string(kPosHeader) + Pos("2025/08/28", 17, 30, 38, 14));
  WriteText(dir.File("run.yaml"), Config(kWalkInput));
  InputData d = ReadInputs(LoadConfig(dir.File("run.yaml")));
  ASSERT_EQ(d.imu.size(), 1001u);
  EXPECT_NEAR(d.imu.front().t_s, 408640.0 - 0.02, 1e-9);  // the time offset applied
  EXPECT_LT((d.imu[5].dv_mps / 0.01 - Vec3(0, 0, -9.80665)).norm(), 1e-6);  // the mounting
  // Fixes at 38 .. 51 s: 38, 39 before the span [39.98, 49.98], 50, 51 after it.
  ASSERT_EQ(d.gnss.size(), 10u);
  EXPECT_NEAR(d.gnss.front().t_s, 408640.0, 1e-9);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("4 of 14 GNSS fixes are outside the IMU time span"));
  EXPECT_THAT(d.warnings[0], HasSubstr("2 before it, 2 after it"));
  EXPECT_EQ(d.gnss.front().std_ned_m, Vec3(0.03, 0.03, 0.03));  // the Q=1 floor
  // The same IMU read as UTC is 18 s later: no fix overlaps, and the message says why.
  std::string utc = Config(kWalkInput);
  utc.replace(utc.find("time: unix_gps"), 14, "time: unix_utc");
  WriteText(dir.File("utc.yaml"), utc);
  ExpectError([&] { ReadInputs(LoadConfig(dir.File("utc.yaml"))); },
              {"sol.pos", "expected GNSS fixes inside the time window of the IMU data",
               "UTC against GPS time"});
}

// A mission across the end of a GPS week: the IMU (UNIX time) runs on past 604800 s of its
// first week; the RTKLIB fixes, dated in the next week, are moved onto the IMU's week.
TEST(ReadInputsTest, GnssIsMovedOntoTheImuWeek) {
  TempDir dir;
  // Saturday 2025/08/30 23:59:55 GPST = UNIX-style GPS 1756598395 (week 2381, 604795 s).
  WriteText(dir.File("imu.csv"), ImuCsv(1756598395.0, 1001));
  WriteText(dir.File("sol.pos"), std::string(kPosHeader) + Pos("2025/08/30", 23, 59, 56, 4) +
                                     Pos("2025/08/31", 0, 0, 0, 4));
  WriteText(dir.File("run.yaml"), Config(kWalkInput));
  const InputData d = ReadInputs(LoadConfig(dir.File("run.yaml")));
  ASSERT_EQ(d.gnss.size(), 8u);
  for (size_t i = 0; i < 8; ++i) EXPECT_NEAR(d.gnss[i].t_s, 604796.0 + i, 1e-9);
  EXPECT_GT(d.imu.back().t_s, 604800.0);
}

TEST(ReadInputsTest, I2navImuGapsThroughTheConfiguration) {
  TempDir dir;
  std::string imu, gnss;
  for (int i = 0; i < 300; ++i) {
    const double t = 1000.0 + 0.01 * i + (i >= 100 ? 0.05 : 0.0);  // a 0.06 s interval
    imu += fmt::format("{:.3f} 0 0 0 0 0 -0.098\n", t);
  }
  for (int j = 1; j < 3; ++j) gnss += fmt::format("{} 30 114 20 1 1 1\n", 1000 + j);
  WriteText(dir.File("imu.txt"), imu);
  WriteText(dir.File("gnss.txt"), gnss);
  const std::string input = "  imu_path: imu.txt\n  imu_rate_hz: 100\n  gnss_path: gnss.txt\n";
  WriteText(dir.File("run.yaml"), Config(input));
  const InputData d = ReadInputs(LoadConfig(dir.File("run.yaml")));
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("bridged 1 IMU gap"));
  EXPECT_THAT(d.warnings[0], HasSubstr("imu.txt:101 (t = 1000.990 .. 1001.050 s)"));
  WriteText(dir.File("strict.yaml"), Config(input + "  imu_max_gap_s: 0.05\n"));
  ExpectError([&] { ReadInputs(LoadConfig(dir.File("strict.yaml"))); },
              {"imu.txt:101:", "gap of 0.06 s"});
}

TEST(ReadInputsTest, GnssInsSimFolderThroughTheConfiguration) {
  TempDir dir;
  std::string time = "time (sec)\n", gyro = "gyro_x (deg/s),gyro_y (deg/s),gyro_z (deg/s)\n",
              accel = "accel_x (m/s^2),accel_y (m/s^2),accel_z (m/s^2)\n";
  for (int i = 0; i <= 200; ++i) {
    time += fmt::format("{}\n", i / 100.0);
    gyro += "0,0,0\n";
    accel += "0,0,-9.8\n";
  }
  WriteText(dir.File("sim/time.csv"), time);
  WriteText(dir.File("sim/gyro-0.csv"), gyro);
  WriteText(dir.File("sim/accel-0.csv"), accel);
  WriteText(dir.File("sim/gps_time.csv"), "gps_time (sec)\n0\n1\n2\n3\n");
  WriteText(dir.File("sim/gps-0.csv"),
            "gps_lat (deg),gps_lon (deg),gps_alt (m),gps_vN (m/s),gps_vE (m/s),gps_vD (m/s)\n"
            "31,120,0,0,0,0\n31,120,0,0,0,0\n31,120,0,0,0,0\n31,120,0,0,0,0\n");
  WriteText(dir.File("run.yaml"),
            Config("  format: gnss_ins_sim\n  folder: sim\n  imu_rate_hz: 100\n"
                   "  gnss_std_ned_m: 2\n  time_offset_s: 100\n"));
  const ProcessingConfig c = LoadConfig(dir.File("run.yaml"));
  EXPECT_EQ(c.input_format, InputFormat::kGnssInsSim);
  const InputData d = ReadInputs(c);
  EXPECT_EQ(d.imu.size(), 201u);
  EXPECT_NEAR(d.imu.back().t_s, 102.0, 1e-12);
  // GPS at 100 .. 103 s; 103 is after the IMU's last sample.
  ASSERT_EQ(d.gnss.size(), 3u);
  EXPECT_EQ(d.gnss[0].std_ned_m, Vec3(2, 2, 2));
  EXPECT_TRUE(d.truth.empty());
  // The folder format round-trips through SaveConfig.
  SaveConfig(c, dir.File("saved.yaml"));
  const ProcessingConfig b = LoadConfig(dir.File("saved.yaml"));
  EXPECT_EQ(b.input_format, InputFormat::kGnssInsSim);
  EXPECT_EQ(b.paths.gnss_ins_sim_dir, c.paths.gnss_ins_sim_dir);
  EXPECT_EQ(b.gnss_ins_sim.time_offset_s, 100.0);
  EXPECT_EQ(b.gnss_ins_sim.gnss_std_ned_m, Vec3(2, 2, 2));
}

}  // namespace
}  // namespace memsgins::io
