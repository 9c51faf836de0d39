// The `vehicle:` section of the memsgins configuration (docs/CONFIG.md) and the --vehicle
// presets: values in SI against conversions written out here, defaults (all off), file:line
// errors with the nearest valid key or the section a misplaced key belongs in, the legacy
// top-level odometer section, SaveConfig's vehicle section read back, and the presets on
// every configuration kind.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "io/io_test_util.h"
#include "memsgins/error.h"
#include "memsgins/io/config.h"

namespace memsgins::io {
namespace {

using testing::ExpectError;
using ::testing::HasSubstr;
using testing::TempDir;
using testing::WriteText;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A memsgins configuration whose line 16 is the first line of `tail` (the vehicle section).
std::string Memsgins(const std::string& tail, const std::string& input_extra = "") {
  return "memsgins: 1\n"                           // 1
         "input:\n"                                // 2
         "  imu_path: imu.txt\n"                   // 3
         "  imu_rate_hz: 200\n" +                  // 4
         input_extra +                             //
         "output:\n"                               // 5
         "  dir: out\n"                            // 6
         "filter:\n"                               // 7
         "  mode: ins_only\n"                      // 8
         "imu_noise:\n"                            // 9
         "  arw_deg_per_sqrt_h: 0.2\n"             // 10
         "  vrw_mps_per_sqrt_h: 0.1\n"             // 11
         "  gyro_bias_std_deg_per_h: 5\n"          // 12
         "  accel_bias_std_mgal: 50\n"             // 13
         "  corr_time_h: 1\n"                      // 14
         "alignment: {min_still_s: 5}\n" +         // 15
         tail;
}

const char* kFullVehicle =
    "vehicle:\n"                                   // 16
    "  zupt: true\n"                               // 17
    "  zupt_std_mps: 0.03\n"                       // 18
    "  zero_rate: yes\n"                           // 19
    "  zero_rate_std_deg_per_h: 36\n"              // 20
    "  still_interval_s: 0.2\n"                    // 21
    "  still_margin_s: 0.5\n"                      // 22
    "  nhc: on\n"                                  // 23
    "  nhc_lateral_std_mps: 0.05\n"                // 24
    "  nhc_vertical_std_mps: 0.15\n"               // 25
    "  nhc_interval_s: 0.25\n"                     // 26
    "  lever_arm_frd_m: [-1.2, 0.1, 0.6]\n"        // 27
    "  mounting_rpy_deg: [0.5, 1, -2]\n"           // 28
    "  estimate_mounting: true\n"                  // 29
    "  mounting_std_deg: 3\n"                      // 30
    "  odometer:\n"                                // 31
    "    use: true\n"                              // 32
    "    std_mps: 0.07\n"                          // 33
    "    interval_s: 0.5\n"                        // 34
    "    scale_std_ppm: 2000\n"                    // 35
    "  still_detector:\n"                          // 36
    "    window_s: 2\n"                            // 37
    "    false_alarm_probability: 0.0001\n"        // 38
    "    vibration_accel_mps2: 0.4\n"              // 39
    "    vibration_gyro_deg_per_s: 0.3\n"          // 40
    "    min_still_s: 1.5\n"                       // 41
    "    max_speed_mps: 0.5\n"                     // 42
    "    vibration_min_hz: 15\n"                   // 43
    "    max_still_odometer_mps: 0.12\n";          // 44

TEST(VehicleConfig, SectionIsReadInSi) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  WriteText(dir.File("c.yaml"), Memsgins(kFullVehicle, "  imu_columns: 8\n"));
  const ProcessingConfig c = LoadConfig(dir.File("c.yaml"));
  const VehicleSettings& v = c.vehicle;
  EXPECT_TRUE(v.zero_velocity);
  EXPECT_DOUBLE_EQ(v.zero_velocity_std_mps, 0.03);
  EXPECT_TRUE(v.zero_angular_rate);
  EXPECT_NEAR(v.zero_angular_rate_std_rad_per_s, 36.0 * kDeg / 3600.0, 1e-18);
  EXPECT_DOUBLE_EQ(v.still_update_interval_s, 0.2);
  EXPECT_DOUBLE_EQ(v.still_margin_s, 0.5);
  EXPECT_TRUE(v.non_holonomic);
  EXPECT_DOUBLE_EQ(v.nhc_lateral_std_mps, 0.05);
  EXPECT_DOUBLE_EQ(v.nhc_vertical_std_mps, 0.15);
  EXPECT_DOUBLE_EQ(v.nhc_interval_s, 0.25);
  EXPECT_EQ(v.constraint_point_b_m, Vec3(-1.2, 0.1, 0.6));
  EXPECT_LT((v.mounting_rpy_rad - Vec3(0.5, 1.0, -2.0) * kDeg).norm(), 1e-16);
  EXPECT_TRUE(v.estimate_mounting);
  EXPECT_LT((v.mounting_std_rad - Vec3::Constant(3.0 * kDeg)).norm(), 1e-16);
  EXPECT_TRUE(v.odometer.use);
  EXPECT_DOUBLE_EQ(v.odometer.std_mps, 0.07);
  EXPECT_DOUBLE_EQ(v.odometer.interval_s, 0.5);
  EXPECT_NEAR(v.odometer.scale_std, 2e-3, 1e-18);
  EXPECT_DOUBLE_EQ(v.still_detector.window_s, 2.0);
  EXPECT_DOUBLE_EQ(v.still_detector.false_alarm_probability, 1e-4);
  EXPECT_DOUBLE_EQ(v.still_detector.vibration_accel_mps2, 0.4);
  EXPECT_NEAR(v.still_detector.vibration_gyro_rad_per_s, 0.3 * kDeg, 1e-18);
  EXPECT_DOUBLE_EQ(v.still_detector.min_still_s, 1.5);
  EXPECT_DOUBLE_EQ(v.still_detector.max_speed_mps, 0.5);
  EXPECT_DOUBLE_EQ(v.still_detector.vibration_min_hz, 15.0);
  EXPECT_DOUBLE_EQ(v.still_detector.max_still_odometer_mps, 0.12);
  EXPECT_TRUE(v.Still());
  EXPECT_TRUE(v.Any());
}

TEST(VehicleConfig, OffByDefault) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  WriteText(dir.File("c.yaml"), Memsgins(""));
  const VehicleSettings v = LoadConfig(dir.File("c.yaml")).vehicle;
  const VehicleSettings d;
  EXPECT_FALSE(v.Any());
  EXPECT_FALSE(v.estimate_mounting);
  EXPECT_EQ(v.zero_velocity_std_mps, d.zero_velocity_std_mps);
  EXPECT_EQ(v.nhc_lateral_std_mps, d.nhc_lateral_std_mps);
  EXPECT_EQ(v.mounting_rpy_rad, Vec3::Zero());
  EXPECT_EQ(v.still_detector.window_s, d.still_detector.window_s);
  // The detector's own defaults (one definition).
  const ins::StillDetectorOptions det;
  EXPECT_EQ(d.still_detector.window_s, det.window_s);
  EXPECT_EQ(d.still_detector.vibration_accel_mps2, det.vibration_accel_mps2);
  EXPECT_EQ(d.still_detector.max_speed_mps, det.max_speed_mps);
  EXPECT_EQ(d.still_detector.max_still_odometer_mps, det.max_still_odometer_mps);
  EXPECT_EQ(v.still_detector.max_still_odometer_mps, 0.05);
  // An empty section is the same.
  WriteText(dir.File("c.yaml"), Memsgins("vehicle:\n"));
  EXPECT_FALSE(LoadConfig(dir.File("c.yaml")).vehicle.Any());
}

TEST(VehicleConfig, ErrorsNameFileLineAndKey) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  const std::string path = dir.File("c.yaml");
  struct Case {
    std::string tail;
    std::vector<std::string> pieces;
  };
  const std::vector<Case> cases = {
      {"vehicle:\n  zupt: maybe\n", {":17: key 'vehicle.zupt': expected"}},
      {"vehicle:\n  zupt_std_mps: 0\n", {":17: key 'vehicle.zupt_std_mps': expected a number > 0"}},
      {"vehicle:\n  nhc_lateral_std_mps: fast\n",
       {":17: key 'vehicle.nhc_lateral_std_mps': expected a number", "'fast'"}},
      {"vehicle:\n  mounting_rpy_deg: [1, 2]\n", {":17: key 'vehicle.mounting_rpy_deg'"}},
      {"vehicle:\n  mounting_rpy_deg: [0, 75, 0]\n",
       {":17: key 'vehicle.mounting_rpy_deg': expected a mounting pitch within +-60 deg"}},
      {"vehicle:\n  nhc_std_mps: 0.1\n",
       {":17: unknown key 'nhc_std_mps'", "(in section 'vehicle')"}},
      {"vehicle:\n  zuptt: true\n",
       {":17: unknown key 'zuptt'; did you mean 'zupt'? (in section 'vehicle')"}},
      {"vehicle:\n  still_detector:\n    windw_s: 1\n",
       {":18: unknown key 'windw_s'; did you mean 'window_s'? (in section "
        "'vehicle.still_detector')"}},
      {"vehicle:\n  odometer:\n    use: true\n",
       {":18: key 'vehicle.odometer.use': expected input.imu_columns 8 or 9"}},
      {"vehicle:\n  still_detector:\n    false_alarm_probability: 1\n",
       {":18: key 'vehicle.still_detector.false_alarm_probability'"}},
      {"vehicle:\n  still_detector:\n    max_still_odometer_mps: -0.01\n",
       {":18: key 'vehicle.still_detector.max_still_odometer_mps': expected a number >= 0"}},
      {"vehicle:\n  still_detector:\n    max_still_odometer_mps: .inf\n",
       {":18: key 'vehicle.still_detector.max_still_odometer_mps': expected a number >= 0"}},
      {"vehicle:\n  still_detector:\n    max_still_odometer: 0.1\n",
       {":18: unknown key 'max_still_odometer'; did you mean 'max_still_odometer_mps'?"}},
      // A vehicle key in the wrong place.
      {"smoother:\n  nhc: true\n", {":17: unknown key 'nhc'; it belongs in section 'vehicle'"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.tail);
    WriteText(path, Memsgins(c.tail));
    ExpectError([&] { LoadConfig(path); }, c.pieces);
    for (const std::string& p : c.pieces) {
      if (p.rfind(":1", 0) == 0) {
        ExpectError([&] { LoadConfig(path); }, {path + p});
        break;
      }
    }
  }
}

TEST(VehicleConfig, LegacyOdometerSectionIsReadWithAWarning) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  const std::string path = dir.File("c.yaml");
  WriteText(path, Memsgins("odometer:\n  use: true\n  std_mps: [0.2, 0.1, 0.1]\n"
                           "  scale_std_ppm: 100\n  lever_arm_frd_m: [1, 2, 3]\n"
                           "  mounting_rpy_deg: [0, 0, 4]\n",
                           "  imu_columns: 8\n"));
  const ProcessingConfig c = LoadConfig(path);
  EXPECT_TRUE(c.vehicle.odometer.use);
  EXPECT_DOUBLE_EQ(c.vehicle.odometer.std_mps, 0.2);
  EXPECT_NEAR(c.vehicle.odometer.scale_std, 1e-4, 1e-18);
  EXPECT_EQ(c.vehicle.constraint_point_b_m, Vec3(1, 2, 3));
  EXPECT_LT((c.vehicle.mounting_rpy_rad - Vec3(0, 0, 4 * kDeg)).norm(), 1e-16);
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_THAT(c.warnings[0], HasSubstr("read as 'vehicle.odometer'"));
  // Both forms at once is an error.
  WriteText(path, Memsgins("odometer:\n  use: false\nvehicle:\n  odometer:\n    use: false\n"));
  ExpectError([&] { LoadConfig(path); }, {path + ":17: key 'odometer.use': expected the odometer in "
                                                 "section 'vehicle.odometer' only"});
}

TEST(VehicleConfig, SaveConfigWritesTheSectionBack) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  WriteText(dir.File("c.yaml"), Memsgins(kFullVehicle, "  imu_columns: 8\n"));
  const ProcessingConfig a = LoadConfig(dir.File("c.yaml"));
  SaveConfig(a, dir.File("saved.yaml"));
  const std::string text = testing::ReadText(dir.File("saved.yaml"));
  EXPECT_THAT(text, HasSubstr("\nvehicle:\n  zupt: true\n"));
  EXPECT_THAT(text, HasSubstr("  odometer:\n    use: true\n"));
  EXPECT_THAT(text, HasSubstr("  still_detector:\n    window_s: 2\n"));
  const ProcessingConfig b = LoadConfig(dir.File("saved.yaml"));
  EXPECT_TRUE(b.warnings.empty());
  EXPECT_EQ(b.vehicle.zero_velocity, a.vehicle.zero_velocity);
  EXPECT_NEAR(b.vehicle.zero_angular_rate_std_rad_per_s, a.vehicle.zero_angular_rate_std_rad_per_s,
              1e-18);
  EXPECT_LT((b.vehicle.mounting_rpy_rad - a.vehicle.mounting_rpy_rad).norm(), 1e-16);
  EXPECT_LT((b.vehicle.mounting_std_rad - a.vehicle.mounting_std_rad).norm(), 1e-16);
  EXPECT_NEAR(b.vehicle.still_detector.vibration_gyro_rad_per_s,
              a.vehicle.still_detector.vibration_gyro_rad_per_s, 1e-18);
  EXPECT_EQ(b.vehicle.odometer.interval_s, a.vehicle.odometer.interval_s);
  EXPECT_EQ(b.vehicle.still_detector.vibration_min_hz, 15.0);
  EXPECT_THAT(text, HasSubstr("    max_still_odometer_mps: 0.12\n"));
  EXPECT_EQ(b.vehicle.still_detector.max_still_odometer_mps, 0.12);
}

TEST(VehiclePreset, CarAndNoneOnEveryConfigurationKind) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  WriteText(dir.File("gnss.txt"), "");
  WriteText(dir.File("m.yaml"), Memsgins("vehicle:\n  nhc_lateral_std_mps: 0.2\n"
                                         "  mounting_rpy_deg: [0, 1, 2]\n"));
  WriteText(dir.File("k.yaml"),
            "imupath: imu.txt\ngnsspath: gnss.txt\noutputpath: out\nimudatarate: 200\n"
            "initpos: [30, 114, 20]\ninitvel: [0, 0, 0]\ninitposstd: [1, 1, 1]\n"
            "initvelstd: [0.1, 0.1, 0.1]\ninitattstd: [1, 1, 1]\n"
            "imunoise: {arw: 0.2, vrw: 0.1, gbstd: 10, abstd: 100, gsstd: 0, asstd: 0, "
            "corrtime: 1}\n");
  WriteText(dir.File("o.yaml"),
            "imufile: imu.txt\ngnssfile: gnss.txt\noutputpath: out\nimudatarate: 200\n"
            "imumodel: {arw: 0.2, vrw: 0.1, gbstd: 10, abstd: 100, corrtime: 1}\n");
  for (const char* f : {"m.yaml", "k.yaml", "o.yaml"}) {
    SCOPED_TRACE(f);
    ProcessingConfig c = LoadConfig(dir.File(f));
    EXPECT_FALSE(c.vehicle.Any());
    const VehicleSettings before = c.vehicle;
    ApplyVehiclePreset("car", &c);
    EXPECT_TRUE(c.vehicle.zero_velocity);
    EXPECT_TRUE(c.vehicle.zero_angular_rate);
    EXPECT_TRUE(c.vehicle.non_holonomic);
    EXPECT_TRUE(c.vehicle.estimate_mounting);
    EXPECT_FALSE(c.vehicle.odometer.use);
    // Every other value as configured.
    EXPECT_EQ(c.vehicle.nhc_lateral_std_mps, before.nhc_lateral_std_mps);
    EXPECT_EQ(c.vehicle.mounting_rpy_rad, before.mounting_rpy_rad);
    EXPECT_EQ(c.vehicle.zero_velocity_std_mps, before.zero_velocity_std_mps);
    ApplyVehiclePreset("none", &c);
    EXPECT_FALSE(c.vehicle.Any());
    EXPECT_FALSE(c.vehicle.estimate_mounting);
  }
  ProcessingConfig m = LoadConfig(dir.File("m.yaml"));
  EXPECT_DOUBLE_EQ(m.vehicle.nhc_lateral_std_mps, 0.2);
  ExpectError([&] { ApplyVehiclePreset("truck", &m); },
              {"unknown vehicle preset 'truck': expected one of car, none"});
  EXPECT_EQ(VehiclePresetNames(), (std::vector<std::string>{"car", "none"}));
}

}  // namespace
}  // namespace memsgins::io
