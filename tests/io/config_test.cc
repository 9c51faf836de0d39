// Configuration files: KF-GINS and OB_GINS files as their users write them (values checked
// against conversions written out here, independently of imu/units.h), the memsgins format's
// SaveConfig/LoadConfig round trip over random configurations, and the error messages.
#include "memsgins/io/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "io/io_test_util.h"
#include "memsgins/error.h"

namespace memsgins::io {
namespace {

using testing::ExpectError;
using ::testing::HasSubstr;
using testing::TempDir;
using testing::WriteText;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

void ExpectVecNear(const Vec3& a, const Vec3& b, double rel = 1e-14) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a[k], b[k], rel * std::max(1.0, std::abs(b[k]))) << "axis " << k;
  }
}

// Creates empty data files the configurations point at.
void MakeDataFiles(const TempDir& dir) {
  WriteText(dir.File("data/imu.txt"), "");
  WriteText(dir.File("data/gnss.txt"), "");
}

// A KF-GINS configuration laid out like the tool's own example: comment blocks, quoted
// paths, flow sequences with inner spaces, commented-out optional keys.
std::string KfGinsYaml(const std::string& extra = "") {
  return R"(# KF-GINS style configuration (test data)

# paths of the IMU and GNSS data files
imupath: "./data/imu.txt"
gnsspath: "./data/gnss.txt"

# folder for the results
outputpath: "./result"

# number of columns in the IMU file
imudatalen: 7
# IMU data rate [Hz]
imudatarate: 200

# processing interval [s]; endtime -1 = to the end of the IMU file
starttime: 456300
endtime: -1

# initial position: latitude, longitude, height [deg, deg, m]
initpos: [ 30.4447873701, 114.4718632047, 20.899 ]

# initial velocity north, east, down [m/s]
initvel: [ 0.0, 0.0, 0.0 ]

# initial attitude, ZYX Euler angles roll, pitch, yaw [deg]
initatt: [ 0.85421502, -2.03480295, 185.70235133 ]

# initial IMU errors, forward-right-down axes
initgyrbias: [ 10, -20, 30 ]    # [deg/h]
initaccbias: [ 100, 200, -300 ] # [mGal]
initgyrscale: [ 1000, 0, 0 ]    # [ppm]
initaccscale: [ 0, -500, 0 ]    # [ppm]

# initial state std
initposstd: [ 0.005, 0.004, 0.008 ]   # [m]
initvelstd: [ 0.003, 0.004, 0.004 ]   # [m/s]
initattstd: [ 0.003, 0.003, 0.023 ]   # [deg]

# initial sensor-error std; default to the noise block below
#initbgstd: [ 1, 1, 1 ]          # [deg/h]
#initbastd: [ 50, 50, 50 ]       # [mGal]
#initsgstd: [ 300, 300, 300 ]    # [ppm]
#initsastd: [ 300, 300, 300 ]    # [ppm]

# IMU noise
imunoise:
  arw: [0.003, 0.003, 0.003]          # [deg/sqrt(hr)]
  vrw: [0.03, 0.03, 0.03]             # [m/s/sqrt(hr)]
  gbstd: [0.027, 0.027, 0.027]        # [deg/hr]
  abstd: [15.0, 15.0, 15.0]           # [mGal]
  gsstd: [300.0, 300.0, 300.0]        # [ppm]
  asstd: [300.0, 300.0, 300.0]        # [ppm]
  corrtime: 4.0                       # [hr]

# antenna lever arm, forward, right, down in the IMU frame [m]
antlever:  [ 0.136, -0.301, -0.184 ]
)" + extra;
}

TEST(KfGinsConfigTest, ValuesAreConvertedToSi) {
  TempDir dir;
  MakeDataFiles(dir);
  const std::string path = dir.File("kf-gins.yaml");
  WriteText(path, KfGinsYaml());
  const ProcessingConfig c = LoadConfig(path);
  EXPECT_EQ(c.kind, ConfigKind::kKfGins);
  EXPECT_TRUE(c.warnings.empty()) << c.warnings.front();
  // Paths relative to the configuration's folder.
  EXPECT_EQ(c.paths.imu, dir.File("data/imu.txt"));
  EXPECT_EQ(c.paths.gnss, dir.File("data/gnss.txt"));
  EXPECT_EQ(c.paths.output_dir, dir.File("result"));
  EXPECT_EQ(c.imu_columns, 7);
  EXPECT_EQ(c.imu_rate_hz, 200.0);
  EXPECT_EQ(c.start_time_s, 456300.0);
  EXPECT_EQ(c.end_time_s, kInf);
  ASSERT_TRUE(c.initial_state.has_value());
  EXPECT_EQ(c.initial_state->position_source, PositionSource::kGiven);
  ExpectVecNear(c.initial_state->llh, Vec3(30.4447873701 * kDeg, 114.4718632047 * kDeg, 20.899));
  ExpectVecNear(c.initial_state->v_n, Vec3::Zero());
  ASSERT_TRUE(c.initial_state->rpy_rad.has_value());
  // Yaw 185.7 deg stays as given (no wrapping of the input attitude).
  ExpectVecNear(*c.initial_state->rpy_rad,
                Vec3(0.85421502 * kDeg, -2.03480295 * kDeg, 185.70235133 * kDeg));
  // deg/h -> rad/s, mGal -> m/s^2, ppm -> 1.
  const double deg_per_h = kDeg / 3600.0;
  ExpectVecNear(c.initial_sensor_errors.gyro_bias_rad_per_s, Vec3(10, -20, 30) * deg_per_h);
  ExpectVecNear(c.initial_sensor_errors.accel_bias_mps2, Vec3(100e-5, 200e-5, -300e-5));
  ExpectVecNear(c.initial_sensor_errors.gyro_scale, Vec3(1e-3, 0, 0));
  ExpectVecNear(c.initial_sensor_errors.accel_scale, Vec3(0, -5e-4, 0));
  ExpectVecNear(c.initial_std.position_ned_m, Vec3(0.005, 0.004, 0.008));
  ExpectVecNear(c.initial_std.velocity_ned_mps, Vec3(0.003, 0.004, 0.004));
  ExpectVecNear(c.initial_std.attitude_ned_rad, Vec3(0.003, 0.003, 0.023) * kDeg);
  // Noise: deg/sqrt(h) -> rad/sqrt(s) is / 60; corrtime h -> s.
  ExpectVecNear(c.noise.arw, Vec3::Constant(0.003 * kDeg / 60.0));
  ExpectVecNear(c.noise.vrw, Vec3::Constant(0.03 / 60.0));
  ExpectVecNear(c.noise.gyro_bias_std, Vec3::Constant(0.027 * deg_per_h));
  ExpectVecNear(c.noise.accel_bias_std, Vec3::Constant(15e-5));
  ExpectVecNear(c.noise.gyro_scale_std, Vec3::Constant(300e-6));
  ExpectVecNear(c.noise.accel_scale_std, Vec3::Constant(300e-6));
  EXPECT_DOUBLE_EQ(c.noise.corr_time_s, 4.0 * 3600.0);
  // The sensor-error std default to the noise block.
  ExpectVecNear(c.initial_std.gyro_bias_rad_per_s, c.noise.gyro_bias_std);
  ExpectVecNear(c.initial_std.accel_bias_mps2, c.noise.accel_bias_std);
  ExpectVecNear(c.initial_std.gyro_scale, c.noise.gyro_scale_std);
  ExpectVecNear(c.initial_std.accel_scale, c.noise.accel_scale_std);
  ExpectVecNear(c.lever_arm_b_m, Vec3(0.136, -0.301, -0.184));
  // KF-GINS's own filter: 21 states, every-sample covariance, no gate.
  EXPECT_TRUE(c.filter.estimate_scale_factors);
  EXPECT_EQ(c.filter.covariance_interval_s, 0.0);
  EXPECT_EQ(c.gnss_model.gating_probability, 0.0);
  EXPECT_FALSE(c.calibration.has_value());
}

TEST(KfGinsConfigTest, OptionalStdKeysAndUnknownKeysAreWarnings) {
  TempDir dir;
  MakeDataFiles(dir);
  const std::string path = dir.File("kf.yaml");
  WriteText(path, KfGinsYaml("initbgstd: [ 1, 2, 3 ]\ninitsastd: [ 10, 20, 30 ]\n"
                             "plotting: true\nimunoise_extra: 1\n"));
  const ProcessingConfig c = LoadConfig(path);
  ExpectVecNear(c.initial_std.gyro_bias_rad_per_s, Vec3(1, 2, 3) * kDeg / 3600.0);
  ExpectVecNear(c.initial_std.accel_scale, Vec3(10e-6, 20e-6, 30e-6));
  ExpectVecNear(c.initial_std.accel_bias_mps2, c.noise.accel_bias_std);  // still the default
  ASSERT_EQ(c.warnings.size(), 2u);
  EXPECT_THAT(c.warnings[0], HasSubstr(path + ":59: unknown key 'plotting'"));
  EXPECT_THAT(c.warnings[1], HasSubstr("unknown key 'imunoise_extra'"));
}

TEST(KfGinsConfigTest, EndTimeAndWorkingDirectoryFallback) {
  TempDir dir;
  MakeDataFiles(dir);
  // The configuration in a sub-folder with paths relative to the working directory, as the
  // KF-GINS example (dataset/kf-gins.yaml naming ./dataset/...) does.
  const std::string path = dir.File("cfg/kf.yaml");
  std::string text = KfGinsYaml();
  text.replace(text.find("endtime: -1"), 11, "endtime: 457000.5");
  WriteText(path, text);
  const auto old_cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  ProcessingConfig c;
  try {
    c = LoadConfig(path);
  } catch (...) {
    std::filesystem::current_path(old_cwd);
    throw;
  }
  std::filesystem::current_path(old_cwd);
  EXPECT_EQ(c.end_time_s, 457000.5);
  EXPECT_EQ(c.paths.imu, dir.File("data/imu.txt"));
  EXPECT_EQ(c.paths.output_dir, dir.File("result"));  // with the inputs, not beside the file
  ASSERT_EQ(c.warnings.size(), 3u);
  EXPECT_THAT(c.warnings[0], HasSubstr("resolved against the working directory"));
}

struct BadConfig {
  std::string name;
  std::string from;  // text replaced in KfGinsYaml()
  std::string to;
  std::vector<std::string> pieces;
};

TEST(KfGinsConfigTest, BadValuesNameKeyLineAndExpectation) {
  const std::vector<BadConfig> cases = {
      {"wrong_type",
       "imudatarate: 200",
       "imudatarate: fast",
       {":13: key 'imudatarate': expected a number in [0.001, 100000], got 'fast'"}},
      {"negative_rate",
       "imudatarate: 200",
       "imudatarate: -200",
       {":13: key 'imudatarate': expected a number in [0.001, 100000], got '-200'"}},
      {"short_vector",
       "initvel: [ 0.0, 0.0, 0.0 ]",
       "initvel: [ 0.0, 0.0 ]",
       {":23: key 'initvel': expected a sequence of 3 numbers, got a sequence of 2 items"}},
      {"nan",
       "initvel: [ 0.0, 0.0, 0.0 ]",
       "initvel: [ 0.0, .nan, 0.0 ]",
       {":23: key 'initvel': expected a sequence of 3 numbers, got '.nan'"}},
      {"latitude", "30.4447873701", "95.0", {":20: key 'initpos': expected latitude in [-90, 90]"}},
      {"negative_std",
       "initposstd: [ 0.005,",
       "initposstd: [ -0.005,",
       {":35: key 'initposstd': expected a sequence of 3 numbers >= 0, got '-0.005'"}},
      {"missing_noise",
       "  arw: [0.003, 0.003, 0.003]          # [deg/sqrt(hr)]\n",
       "",
       {":46: missing mandatory key 'imunoise.arw' (in section 'imunoise')"}},
      {"missing_top",
       "initpos: [ 30.4447873701, 114.4718632047, 20.899 ]",
       "",
       {"missing mandatory key 'initpos'"}},
      {"noise_not_map",
       "imunoise:\n",
       "imunoise: 3\nnoise_block:\n",
       {":46: key 'imunoise': expected a map of keys, got '3'"}},
      {"columns",
       "imudatalen: 7",
       "imudatalen: 12",
       {":11: key 'imudatalen': expected an integer in [7, 9], got 12"}},
      {"integer",
       "imudatalen: 7",
       "imudatalen: 7.5",
       {":11: key 'imudatalen': expected an integer, got '7.5'"}},
      {"window",
       "endtime: -1",
       "endtime: 1000",
       {":17: key 'endtime': expected endtime > starttime (456300) or -1, got 1000"}},
      {"missing_file",
       "./data/imu.txt",
       "./data/nothing.txt",
       {":4: key 'imupath': expected an existing file, got './data/nothing.txt'"}},
      {"yaml_syntax",
       "initvel: [ 0.0, 0.0, 0.0 ]",
       "initvel: [ 0.0, 0.0, 0.0",
       {"expected valid YAML"}},
      {"duplicate",
       "imudatalen: 7",
       "imudatalen: 7\nimudatalen: 8",
       {":12: duplicate key 'imudatalen'"}},
  };
  TempDir dir;
  MakeDataFiles(dir);
  for (const BadConfig& c : cases) {
    SCOPED_TRACE(c.name);
    std::string text = KfGinsYaml();
    const size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, c.from.size(), c.to);
    const std::string path = dir.File(c.name + ".yaml");
    WriteText(path, text);
    std::vector<std::string> pieces = c.pieces;
    pieces.push_back(path);
    ExpectError([&] { LoadConfig(path); }, pieces);
  }
}

std::string ObGinsYaml() {
  return R"(# OB_GINS style configuration (test data)

# data files
imufile: "data/imu.txt"
gnssfile: "data/gnss.txt"
outputpath: "out/"

# processing time [s]
windows: 30
starttime: 357473
endtime: 359090

# iterations
num_iterations: 20

# GNSS outlier culling
is_outlier_culling: false

# initial state
initvel: [ 0, 0, 0 ]   # NED velocity, m/s
initatt: [ 0, 0, 276 ] # roll pitch yaw, deg

# initial biases
initgb: [ 36, 0, 0 ]  # deg/hr
initab: [ 0, 0, 500 ]  # mGal

# IMU file columns (7 IMU only, 8 with odometer)
imudatalen: 8
# IMU data rate, Hz
imudatarate: 200

# Earth rotation in the preintegration
isearth: true

# installation
antlever: [ -0.073, 0.302, 0.087 ]  # antenna, IMU front-right-down, m
odolever: [ -0.64, -0.628, 2.122 ]  # odometer, m
bodyangle: [ 0, -0.30, -1.09 ]       # IMU to vehicle, deg

odometer:
    isuseodo: true              # use the odometer

    std: [ 0.05, 0.05, 0.05 ]   # vehicle velocity std, m/s
    srw: 100                    # odometer scale-factor std, PPM

# IMU noise
imumodel:
    arw: 0.1     # deg/sqrt(hr)
    vrw: 0.1     # m/s/sqrt(hr)
    gbstd: 25.0   # deg/hr
    abstd: 200.0  # mGal
    corrtime: 1.0 # hr

# simulated GNSS outages
isuseoutage: true
outagetime: 357900
outagelen: 60
outageperiod: 150

# GNSS std threshold (m)
gnssthreshold: 0.2
)";
}

TEST(ObGinsConfigTest, ValuesAreConvertedToSi) {
  TempDir dir;
  MakeDataFiles(dir);
  const std::string path = dir.File("ob_gins.yaml");
  WriteText(path, ObGinsYaml());
  const ProcessingConfig c = LoadConfig(path);
  EXPECT_EQ(c.kind, ConfigKind::kObGins);
  EXPECT_TRUE(c.warnings.empty());
  EXPECT_EQ(c.paths.imu, dir.File("data/imu.txt"));
  EXPECT_EQ(c.paths.output_dir, dir.File("out/"));
  EXPECT_EQ(c.smoother.sliding_window_nodes, 30);
  EXPECT_EQ(c.start_time_s, 357473.0);
  EXPECT_EQ(c.end_time_s, 359090.0);
  EXPECT_EQ(c.smoother.max_iterations, 20);
  EXPECT_FALSE(c.smoother.outlier_culling);
  ASSERT_TRUE(c.initial_state.has_value());
  EXPECT_EQ(c.initial_state->position_source, PositionSource::kFirstGnss);
  ExpectVecNear(*c.initial_state->rpy_rad, Vec3(0, 0, 276 * kDeg));
  ExpectVecNear(c.initial_sensor_errors.gyro_bias_rad_per_s, Vec3(36 * kDeg / 3600.0, 0, 0));
  ExpectVecNear(c.initial_sensor_errors.accel_bias_mps2, Vec3(0, 0, 500e-5));
  EXPECT_EQ(c.imu_columns, 8);
  EXPECT_TRUE(c.smoother.earth_rotation);
  ExpectVecNear(c.lever_arm_b_m, Vec3(-0.073, 0.302, 0.087));
  ExpectVecNear(c.vehicle.constraint_point_b_m, Vec3(-0.64, -0.628, 2.122));
  ExpectVecNear(c.vehicle.mounting_rpy_rad, Vec3(0, -0.30, -1.09) * kDeg);
  EXPECT_TRUE(c.vehicle.odometer.use);
  EXPECT_DOUBLE_EQ(c.vehicle.odometer.std_mps, 0.05);
  // OB_GINS's odometer is a vehicle-frame velocity: forward from the wheel, NHC across.
  EXPECT_TRUE(c.vehicle.non_holonomic);
  EXPECT_DOUBLE_EQ(c.vehicle.nhc_lateral_std_mps, 0.05);
  EXPECT_DOUBLE_EQ(c.vehicle.nhc_vertical_std_mps, 0.05);
  EXPECT_FALSE(c.vehicle.zero_velocity);
  EXPECT_DOUBLE_EQ(c.vehicle.odometer.scale_std, 100e-6);
  // Scalars in imumodel apply to the three axes.
  ExpectVecNear(c.noise.arw, Vec3::Constant(0.1 * kDeg / 60.0));
  ExpectVecNear(c.noise.vrw, Vec3::Constant(0.1 / 60.0));
  ExpectVecNear(c.noise.gyro_bias_std, Vec3::Constant(25.0 * kDeg / 3600.0));
  ExpectVecNear(c.noise.accel_bias_std, Vec3::Constant(200e-5));
  EXPECT_DOUBLE_EQ(c.noise.corr_time_s, 3600.0);
  EXPECT_EQ(c.outages.periodic_start_s, 357900.0);
  EXPECT_EQ(c.outages.periodic_duration_s, 60.0);
  EXPECT_EQ(c.outages.period_s, 150.0);
  EXPECT_EQ(c.gnss_threshold_m, 0.2);
  EXPECT_EQ(c.gnss_model.loss.loss, RobustLoss::kHuber);
  // No std keys in OB_GINS: documented defaults, biases from the noise model.
  const InitialStd defaults;
  ExpectVecNear(c.initial_std.position_ned_m, defaults.position_ned_m);
  ExpectVecNear(c.initial_std.attitude_ned_rad, defaults.attitude_ned_rad);
  ExpectVecNear(c.initial_std.gyro_bias_rad_per_s, c.noise.gyro_bias_std);
}

TEST(ObGinsConfigTest, KeysOurUsersOmitAreNotMandatory) {
  TempDir dir;
  MakeDataFiles(dir);
  const std::string path = dir.File("ob.yaml");
  WriteText(path,
            "imufile: data/imu.txt\ngnssfile: data/gnss.txt\noutputpath: out\n"
            "imudatarate: 100\nimumodel: {arw: 0.2, vrw: [0.1, 0.2, 0.3], gbstd: 10, "
            "abstd: 100, corrtime: 2}\nodometer: {isuseodo: true}\n");
  ExpectError([&] { LoadConfig(path); },
              {path + ":6: key 'odometer.isuseodo': expected imudatalen 8 or 9"});
  WriteText(path,
            "imufile: data/imu.txt\ngnssfile: data/gnss.txt\noutputpath: out\n"
            "imudatarate: 100\nimumodel: {arw: 0.2, vrw: [0.1, 0.2, 0.3], gbstd: 10, "
            "abstd: 100, corrtime: 2}\n");
  const ProcessingConfig c = LoadConfig(path);
  EXPECT_FALSE(c.initial_state->rpy_rad.has_value());  // no initatt: align
  ExpectVecNear(c.noise.vrw, Vec3(0.1, 0.2, 0.3) / 60.0);
  EXPECT_EQ(c.outages.period_s, 0.0);
  EXPECT_EQ(c.gnss_threshold_m, kInf);
}

// A memsgins configuration with every field away from its default.
ProcessingConfig RandomConfig(std::mt19937_64& rng, const TempDir& dir) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto vec = [&](double scale) -> Vec3 { return Vec3(u(rng), u(rng), u(rng)) * scale; };
  ProcessingConfig c;
  c.paths.imu = dir.File("data/imu.txt");
  c.paths.gnss = dir.File("data/gnss.txt");
  c.paths.truth_nav = dir.File("data/truth.nav");
  c.paths.truth_imu_errors = dir.File("data/truth_imu_errors.txt");
  c.paths.output_dir = dir.File("out");
  c.imu_columns = 8;
  c.imu_rate_hz = 50.0 + 400.0 * u(rng);
  c.imu_input_is_rates = true;
  c.start_time_s = 1e5 * u(rng);
  c.end_time_s = c.start_time_s + 1e4 * u(rng) + 1.0;
  InitialState s;
  s.llh = Vec3((u(rng) - 0.5) * 3.0, (u(rng) - 0.5) * 6.0, 100.0 * u(rng));
  s.v_n = vec(10.0);
  s.rpy_rad = vec(3.0) - Vec3::Constant(1.5);
  c.initial_state = s;
  c.initial_std.position_ned_m = vec(2.0);
  c.initial_std.velocity_ned_mps = vec(0.2);
  c.initial_std.attitude_ned_rad = vec(0.02);
  c.initial_std.gyro_bias_rad_per_s = vec(1e-4);
  c.initial_std.accel_bias_mps2 = vec(1e-2);
  c.initial_std.gyro_scale = vec(1e-3);
  c.initial_std.accel_scale = vec(1e-3);
  c.initial_sensor_errors.gyro_bias_rad_per_s = vec(1e-4);
  c.initial_sensor_errors.accel_bias_mps2 = vec(1e-2);
  c.initial_sensor_errors.gyro_scale = vec(1e-3);
  c.initial_sensor_errors.accel_scale = vec(1e-3);
  c.noise.arw = vec(1e-3);
  c.noise.vrw = vec(1e-2);
  c.noise.gyro_bias_std = vec(1e-5);
  c.noise.accel_bias_std = vec(1e-3);
  c.noise.gyro_scale_std = vec(1e-4);
  c.noise.accel_scale_std = vec(1e-4);
  c.noise.corr_time_s = 3600.0 * (0.5 + u(rng));
  c.noise.gyro_bias_rw = vec(1e-7);
  c.noise.accel_bias_rw = vec(1e-5);
  imu::ImuErrorModel cal;
  cal.name = "bench \"calibration\"";
  cal.gyro.bias = vec(1e-4);
  cal.gyro.scale_factor = vec(1e-3);
  cal.gyro.misalignment = math::Mat3::Identity() + math::Mat3::Random() * 1e-3;
  cal.accel.bias = vec(1e-2);
  cal.accel.scale_factor = vec(1e-3);
  cal.accel.misalignment = math::Mat3::Identity() + math::Mat3::Random() * 1e-3;
  cal.accel.nonlinearity = vec(1e-5);
  c.calibration = cal;
  c.lever_arm_b_m = vec(2.0) - Vec3::Constant(1.0);
  c.gnss_threshold_m = 0.5 + u(rng);
  c.gnss_input.std_scale_ned = vec(2.0) + Vec3::Constant(0.1);
  c.gnss_input.std_scale_by_quality[2] = vec(3.0) + Vec3::Constant(0.01);  // float
  c.outages.windows = {{c.start_time_s + 10.0, c.start_time_s + 70.0},
                       {c.start_time_s + 100.0, c.start_time_s + 100.5}};
  c.outages.periodic_start_s = c.start_time_s + 200.0;
  c.outages.periodic_duration_s = 30.0;
  c.outages.period_s = 120.0;
  c.filter.mode = FilterMode::kGnssUncompensated;
  c.filter.discretization = Discretization::kRectangular;
  c.filter.estimate_scale_factors = true;
  c.filter.estimate_lever_arm = true;
  c.gnss_model.gating_probability = 0.99;
  c.filter.covariance_interval_s = 0.05;
  c.filter.run_rts = false;
  c.smoother.enabled = false;
  c.smoother.node_interval_s = 0.5;
  c.gnss_model.loss.loss = RobustLoss::kCauchy;
  c.gnss_model.loss.scale_sigma = 2.5;
  c.smoother.earth_rotation = false;
  c.smoother.init_from = SmootherInit::kKf;
  c.smoother.max_iterations = 17;
  c.smoother.compute_covariance = false;
  c.smoother.outlier_culling = true;
  c.smoother.sliding_window_nodes = 40;
  VehicleSettings& v = c.vehicle;
  v.zero_velocity = u(rng) < 0.5;
  v.zero_velocity_std_mps = 0.01 + 0.1 * u(rng);
  v.zero_angular_rate = u(rng) < 0.5;
  v.zero_angular_rate_std_rad_per_s = 1e-5 + 1e-3 * u(rng);
  v.still_update_interval_s = 0.5 * u(rng);
  v.still_margin_s = u(rng);
  v.non_holonomic = u(rng) < 0.5;
  v.nhc_lateral_std_mps = 0.01 + 0.3 * u(rng);
  v.nhc_vertical_std_mps = 0.01 + 0.3 * u(rng);
  v.nhc_interval_s = 0.5 * u(rng);
  v.constraint_point_b_m = vec(1.0);
  v.mounting_rpy_rad = vec(0.01);
  v.estimate_mounting = u(rng) < 0.5;
  v.mounting_std_rad = vec(0.1).cwiseAbs() + Vec3::Constant(0.001);
  v.odometer.use = true;
  v.odometer.std_mps = 0.01 + u(rng);
  v.odometer.interval_s = 0.5 * u(rng);
  v.odometer.scale_std = 1e-4 * u(rng);
  ins::StillDetectorOptions& d = v.still_detector;
  d.window_s = 0.1 + 2.0 * u(rng);
  d.false_alarm_probability = 1e-6 + 0.1 * u(rng);
  d.vibration_accel_mps2 = u(rng);
  d.vibration_gyro_rad_per_s = 0.01 * u(rng);
  d.vibration_min_hz = 1.0 + 30.0 * u(rng);
  d.min_still_s = u(rng);
  d.max_speed_mps = 0.01 + u(rng);
  d.max_still_odometer_mps = u(rng);
  return c;
}

TEST(MemsginsConfigTest, SaveLoadRoundTripOverRandomConfigurations) {
  TempDir dir;
  for (const char* f :
       {"data/imu.txt", "data/gnss.txt", "data/truth.nav", "data/truth_imu_errors.txt"}) {
    WriteText(dir.File(f), "");
  }
  for (int seed = 0; seed < 25; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937_64 rng(seed);
    std::srand(static_cast<unsigned>(seed));
    const ProcessingConfig a = RandomConfig(rng, dir);
    const std::string path = dir.File("config.yaml");
    SaveConfig(a, path);
    const ProcessingConfig b = LoadConfig(path);
    EXPECT_EQ(b.kind, ConfigKind::kMemsgins);
    EXPECT_TRUE(b.warnings.empty());
    EXPECT_EQ(b.paths.imu, a.paths.imu);
    EXPECT_EQ(b.paths.gnss, a.paths.gnss);
    EXPECT_EQ(b.paths.truth_nav, a.paths.truth_nav);
    EXPECT_EQ(b.paths.truth_imu_errors, a.paths.truth_imu_errors);
    EXPECT_EQ(b.paths.output_dir, a.paths.output_dir);
    EXPECT_EQ(b.imu_columns, a.imu_columns);
    EXPECT_EQ(b.imu_rate_hz, a.imu_rate_hz);
    EXPECT_EQ(b.imu_input_is_rates, a.imu_input_is_rates);
    EXPECT_EQ(b.start_time_s, a.start_time_s);
    EXPECT_EQ(b.end_time_s, a.end_time_s);
    ASSERT_TRUE(b.initial_state.has_value());
    ExpectVecNear(b.initial_state->llh, a.initial_state->llh);
    ExpectVecNear(b.initial_state->v_n, a.initial_state->v_n);
    ExpectVecNear(*b.initial_state->rpy_rad, *a.initial_state->rpy_rad);
    ExpectVecNear(b.initial_std.position_ned_m, a.initial_std.position_ned_m);
    ExpectVecNear(b.initial_std.velocity_ned_mps, a.initial_std.velocity_ned_mps);
    ExpectVecNear(b.initial_std.attitude_ned_rad, a.initial_std.attitude_ned_rad);
    ExpectVecNear(b.initial_std.gyro_bias_rad_per_s, a.initial_std.gyro_bias_rad_per_s);
    ExpectVecNear(b.initial_std.accel_bias_mps2, a.initial_std.accel_bias_mps2);
    ExpectVecNear(b.initial_std.gyro_scale, a.initial_std.gyro_scale);
    ExpectVecNear(b.initial_std.accel_scale, a.initial_std.accel_scale);
    ExpectVecNear(b.initial_sensor_errors.gyro_bias_rad_per_s,
                  a.initial_sensor_errors.gyro_bias_rad_per_s);
    ExpectVecNear(b.initial_sensor_errors.accel_bias_mps2, a.initial_sensor_errors.accel_bias_mps2);
    ExpectVecNear(b.initial_sensor_errors.gyro_scale, a.initial_sensor_errors.gyro_scale);
    ExpectVecNear(b.initial_sensor_errors.accel_scale, a.initial_sensor_errors.accel_scale);
    ExpectVecNear(b.noise.arw, a.noise.arw);
    ExpectVecNear(b.noise.vrw, a.noise.vrw);
    ExpectVecNear(b.noise.gyro_bias_std, a.noise.gyro_bias_std);
    ExpectVecNear(b.noise.accel_bias_std, a.noise.accel_bias_std);
    ExpectVecNear(b.noise.gyro_scale_std, a.noise.gyro_scale_std);
    ExpectVecNear(b.noise.accel_scale_std, a.noise.accel_scale_std);
    EXPECT_NEAR(b.noise.corr_time_s, a.noise.corr_time_s, 1e-10);
    ExpectVecNear(b.noise.gyro_bias_rw, a.noise.gyro_bias_rw);
    ExpectVecNear(b.noise.accel_bias_rw, a.noise.accel_bias_rw);
    ASSERT_TRUE(b.calibration.has_value());
    EXPECT_EQ(b.calibration->name, a.calibration->name);
    ExpectVecNear(b.calibration->gyro.bias, a.calibration->gyro.bias);
    ExpectVecNear(b.calibration->gyro.scale_factor, a.calibration->gyro.scale_factor);
    EXPECT_EQ(b.calibration->gyro.misalignment, a.calibration->gyro.misalignment);
    ExpectVecNear(b.calibration->accel.bias, a.calibration->accel.bias);
    ExpectVecNear(b.calibration->accel.scale_factor, a.calibration->accel.scale_factor);
    EXPECT_EQ(b.calibration->accel.misalignment, a.calibration->accel.misalignment);
    ExpectVecNear(b.calibration->accel.nonlinearity, a.calibration->accel.nonlinearity);
    ExpectVecNear(b.lever_arm_b_m, a.lever_arm_b_m);
    EXPECT_EQ(b.gnss_threshold_m, a.gnss_threshold_m);
    ExpectVecNear(b.gnss_input.std_scale_ned, a.gnss_input.std_scale_ned);
    for (size_t q = 0; q < 7; ++q) {
      ExpectVecNear(b.gnss_input.std_scale_by_quality[q], a.gnss_input.std_scale_by_quality[q]);
    }
    ASSERT_EQ(b.outages.windows.size(), 2u);
    EXPECT_EQ(b.outages.windows[1].start_s, a.outages.windows[1].start_s);
    EXPECT_EQ(b.outages.windows[1].end_s, a.outages.windows[1].end_s);
    EXPECT_EQ(b.outages.periodic_start_s, a.outages.periodic_start_s);
    EXPECT_EQ(b.outages.periodic_duration_s, a.outages.periodic_duration_s);
    EXPECT_EQ(b.outages.period_s, a.outages.period_s);
    EXPECT_EQ(b.filter.mode, a.filter.mode);
    EXPECT_EQ(b.filter.discretization, a.filter.discretization);
    EXPECT_EQ(b.filter.estimate_scale_factors, a.filter.estimate_scale_factors);
    EXPECT_EQ(b.filter.estimate_lever_arm, a.filter.estimate_lever_arm);
    EXPECT_EQ(b.gnss_model.gating_probability, a.gnss_model.gating_probability);
    EXPECT_EQ(b.filter.covariance_interval_s, a.filter.covariance_interval_s);
    EXPECT_EQ(b.filter.run_rts, a.filter.run_rts);
    EXPECT_EQ(b.smoother.enabled, a.smoother.enabled);
    EXPECT_EQ(b.smoother.node_interval_s, a.smoother.node_interval_s);
    EXPECT_EQ(b.gnss_model.loss.loss, a.gnss_model.loss.loss);
    EXPECT_EQ(b.gnss_model.loss.scale_sigma, a.gnss_model.loss.scale_sigma);
    EXPECT_EQ(b.smoother.earth_rotation, a.smoother.earth_rotation);
    EXPECT_EQ(b.smoother.init_from, a.smoother.init_from);
    EXPECT_EQ(b.smoother.max_iterations, a.smoother.max_iterations);
    EXPECT_EQ(b.smoother.compute_covariance, a.smoother.compute_covariance);
    EXPECT_EQ(b.smoother.outlier_culling, a.smoother.outlier_culling);
    EXPECT_EQ(b.smoother.sliding_window_nodes, a.smoother.sliding_window_nodes);
    const VehicleSettings &va = a.vehicle, &vb = b.vehicle;
    EXPECT_EQ(vb.zero_velocity, va.zero_velocity);
    EXPECT_NEAR(vb.zero_velocity_std_mps, va.zero_velocity_std_mps, 1e-15);
    EXPECT_EQ(vb.zero_angular_rate, va.zero_angular_rate);
    EXPECT_NEAR(vb.zero_angular_rate_std_rad_per_s, va.zero_angular_rate_std_rad_per_s, 1e-15);
    EXPECT_NEAR(vb.still_update_interval_s, va.still_update_interval_s, 1e-15);
    EXPECT_NEAR(vb.still_margin_s, va.still_margin_s, 1e-15);
    EXPECT_EQ(vb.non_holonomic, va.non_holonomic);
    EXPECT_NEAR(vb.nhc_lateral_std_mps, va.nhc_lateral_std_mps, 1e-15);
    EXPECT_NEAR(vb.nhc_vertical_std_mps, va.nhc_vertical_std_mps, 1e-15);
    EXPECT_NEAR(vb.nhc_interval_s, va.nhc_interval_s, 1e-15);
    ExpectVecNear(vb.constraint_point_b_m, va.constraint_point_b_m);
    ExpectVecNear(vb.mounting_rpy_rad, va.mounting_rpy_rad);
    EXPECT_EQ(vb.estimate_mounting, va.estimate_mounting);
    ExpectVecNear(vb.mounting_std_rad, va.mounting_std_rad);
    EXPECT_EQ(vb.odometer.use, va.odometer.use);
    EXPECT_NEAR(vb.odometer.std_mps, va.odometer.std_mps, 1e-15);
    EXPECT_NEAR(vb.odometer.interval_s, va.odometer.interval_s, 1e-15);
    EXPECT_NEAR(vb.odometer.scale_std, va.odometer.scale_std, 1e-18);
    const ins::StillDetectorOptions &da = va.still_detector, &db = vb.still_detector;
    EXPECT_NEAR(db.window_s, da.window_s, 1e-15);
    EXPECT_NEAR(db.false_alarm_probability, da.false_alarm_probability, 1e-18);
    EXPECT_NEAR(db.vibration_accel_mps2, da.vibration_accel_mps2, 1e-15);
    EXPECT_NEAR(db.vibration_gyro_rad_per_s, da.vibration_gyro_rad_per_s, 1e-17);
    EXPECT_NEAR(db.min_still_s, da.min_still_s, 1e-15);
    EXPECT_NEAR(db.vibration_min_hz, da.vibration_min_hz, 1e-13);
    EXPECT_NEAR(db.max_speed_mps, da.max_speed_mps, 1e-15);
    EXPECT_EQ(db.max_still_odometer_mps, da.max_still_odometer_mps);
  }
}

TEST(MemsginsConfigTest, SavedPathsAreRelativeInsideTheFolderAndAbsoluteOutside) {
  TempDir dir;
  WriteText(dir.File("run/imu.txt"), "");
  WriteText(dir.File("elsewhere/gnss.txt"), "");
  ProcessingConfig c;
  c.paths.imu = dir.File("run/imu.txt");
  c.paths.gnss = dir.File("elsewhere/gnss.txt");
  c.paths.output_dir = dir.File("run/out");
  c.imu_rate_hz = 100.0;
  SaveConfig(c, dir.File("run/config.yaml"));
  const std::string text = testing::ReadText(dir.File("run/config.yaml"));
  EXPECT_THAT(text, HasSubstr("imu_path: \"imu.txt\""));
  EXPECT_THAT(text, HasSubstr("gnss_path: \"" + dir.File("elsewhere/gnss.txt") + "\""));
  EXPECT_THAT(text, HasSubstr("dir: \"out\""));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("initial_state")));
  // The folder moves as a whole.
  std::filesystem::rename(dir.File("run"), dir.File("moved"));
  const ProcessingConfig b = LoadConfig(dir.File("moved/config.yaml"));
  EXPECT_EQ(b.paths.imu, dir.File("moved/imu.txt"));
  EXPECT_EQ(b.paths.output_dir, dir.File("moved/out"));
  EXPECT_FALSE(b.initial_state.has_value());
}

std::string MinimalMemsgins(const std::string& input_extra = "", const std::string& extra = "") {
  return "memsgins: 1\n"
         "input:\n"
         "  imu_path: imu.txt\n"
         "  imu_rate_hz: 200\n" +
         input_extra +
         "output:\n"
         "  dir: out\n"
         "filter:\n"
         "  mode: ins_only\n"
         "imu_noise:\n"
         "  arw_deg_per_sqrt_h: 0.2\n"
         "  vrw_mps_per_sqrt_h: 0.1\n"
         "  gyro_bias_std_deg_per_h: 5\n"
         "  accel_bias_std_mgal: 50\n"
         "  corr_time_h: .inf\n" +
         extra;
}

TEST(MemsginsConfigTest, MinimalConfigurationTakesTheDocumentedDefaults) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  WriteText(dir.File("c.yaml"), MinimalMemsgins());
  const ProcessingConfig c = LoadConfig(dir.File("c.yaml"));
  EXPECT_EQ(c.filter.mode, FilterMode::kInsOnly);
  EXPECT_EQ(c.noise.corr_time_s, kInf);
  EXPECT_EQ(c.imu_columns, 7);
  EXPECT_EQ(c.start_time_s, -kInf);
  EXPECT_EQ(c.end_time_s, kInf);
  EXPECT_FALSE(c.initial_state.has_value());
  EXPECT_EQ(c.filter.discretization, Discretization::kTrapezoidal);
  EXPECT_EQ(c.smoother.init_from, SmootherInit::kRts);
  ExpectVecNear(c.noise.arw, Vec3::Constant(0.2 * kDeg / 60.0));
  ExpectVecNear(c.initial_std.gyro_bias_rad_per_s, Vec3::Constant(5.0 * kDeg / 3600.0));
}

TEST(MemsginsConfigTest, UnknownKeysAreErrorsWithTheNearestValidKey) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  const std::string path = dir.File("c.yaml");
  std::string text = MinimalMemsgins();
  text.replace(text.find("imu_path"), 8, "imu_paht");
  WriteText(path, text);
  ExpectError([&] { LoadConfig(path); },
              {path + ":3: unknown key 'imu_paht'; did you mean 'imu_path'? (in section 'input')"});
  // (The mandatory imu_path is then missing too; the unknown key is reported first only when
  // the mandatory one is present, so check a harmless misspelling as well.)
  WriteText(path, MinimalMemsgins("  imu_colums: 8\n"));
  ExpectError([&] { LoadConfig(path); },
              {path + ":5: unknown key 'imu_colums'; did you mean 'imu_columns'?"});
  WriteText(path, MinimalMemsgins("", "smoother:\n  max_iteration: 3\n"));
  ExpectError([&] { LoadConfig(path); }, {":16: unknown key 'max_iteration'; did you mean "
                                          "'max_iterations'? (in section 'smoother')"});
  // A key in the wrong section.
  WriteText(path, MinimalMemsgins("", "gnss:\n  imu_rate_hz: 3\n"));
  ExpectError([&] { LoadConfig(path); },
              {":16: unknown key 'imu_rate_hz'; it belongs in section 'input'"});
  // Nothing close: the valid keys are listed.
  WriteText(path, MinimalMemsgins("", "time:\n  zzzzzzzzzz: 3\n"));
  ExpectError([&] { LoadConfig(path); },
              {"unknown key 'zzzzzzzzzz'; valid keys: start_s, end_s (in section 'time')"});
  WriteText(path, MinimalMemsgins("", "colour: blue\n"));
  ExpectError([&] { LoadConfig(path); }, {":15: unknown key 'colour'"});
}

TEST(MemsginsConfigTest, BadValuesNameKeyLineAndExpectation) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  const std::string path = dir.File("c.yaml");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {MinimalMemsgins("  imu_data: rate\n"),
       ":5: key 'input.imu_data': expected one of increments | rates, got 'rate'"},
      {MinimalMemsgins("", "filter:\n  mode: gnss\n"), "duplicate key 'filter'"},
      {MinimalMemsgins("", "smoother:\n  max_iterations: 0\n"),
       ":16: key 'smoother.max_iterations': expected an integer in [1, 100000], got 0"},
      {MinimalMemsgins("", "smoother:\n  enabled: maybe\n"),
       ":16: key 'smoother.enabled': expected a boolean (true or false), got 'maybe'"},
      {MinimalMemsgins("", "gnss:\n  outages: [[10, 5]]\n"),
       ":16: key 'gnss.outages': expected end_s > start_s in item 1, got [10, 5]"},
      {MinimalMemsgins("", "alignment:\n  course_model_std_deg: -1\n"),
       ":16: key 'alignment.course_model_std_deg': expected a number in [0, 180], got '-1'"},
      {MinimalMemsgins("", "gnss:\n  threshold_m: 0\n"),
       ":16: key 'gnss.threshold_m': expected a number > 0, got '0'"},
      {MinimalMemsgins("", "time:\n  start_s: 10\n  end_s: 5\n"),
       ":17: key 'time.end_s': expected end_s > start_s (10), got 5"},
      {MinimalMemsgins("", "initial_state:\n  latitude_deg: 30\n  longitude_deg: 114\n"),
       ":15: missing mandatory key 'initial_state.height_m' (in section 'initial_state')"},
      {MinimalMemsgins("", "calibration:\n  gyro_misalignment: [[1, 0, 0], [0, 1]]\n"),
       "key 'calibration.gyro_misalignment': expected a 3x3 matrix"},
      {"memsgins: 2\n", ":1: key 'memsgins': expected format version 1, got 2"},
      {"memsgins: 1\n", "missing mandatory key 'input'"},
      {"imu: 3\n", "expected a memsgins configuration (a top-level 'memsgins: 1' key)"},
      {"- 1\n- 2\n", "expected a YAML map of configuration keys, got a sequence"},
  };
  for (const auto& [text, expected] : cases) {
    SCOPED_TRACE(expected);
    WriteText(path, text);
    ExpectError([&] { LoadConfig(path); }, {path, expected});
  }
  // GNSS updates without a GNSS file.
  std::string text = MinimalMemsgins();
  text.replace(text.find("mode: ins_only"), 14, "mode: gnss_compensated");
  WriteText(path, text);
  ExpectError([&] { LoadConfig(path); }, {":2: missing mandatory key 'input.gnss_path'"});
  ExpectError([&] { LoadConfig(dir.File("nope.yaml")); },
              {dir.File("nope.yaml"), "cannot open the configuration file"});
}

TEST(ConfigReaderTest, AttitudeAutoAndFirstGnssPosition) {
  TempDir dir;
  WriteText(dir.File("imu.txt"), "");
  WriteText(dir.File("gnss.txt"), "");
  const std::string path = dir.File("c.yaml");
  WriteText(path, MinimalMemsgins("  gnss_path: gnss.txt\n",
                                  "initial_state:\n  position_source: first_gnss\n"
                                  "  velocity_ned_mps: [1, 2, 3]\n  attitude_rpy_deg: auto\n"));
  const ProcessingConfig c = LoadConfig(path);
  ASSERT_TRUE(c.initial_state.has_value());
  EXPECT_EQ(c.initial_state->position_source, PositionSource::kFirstGnss);
  EXPECT_FALSE(c.initial_state->rpy_rad.has_value());
  EXPECT_EQ(c.initial_state->v_n, Vec3(1, 2, 3));
}

}  // namespace
}  // namespace memsgins::io

namespace memsgins::io {
namespace {

// The example in docs/CONFIG.md is a valid configuration (lines with "..." left out).
TEST(ConfigDocTest, DocumentedExampleLoads) {
  const std::string doc = testing::ReadText(std::string(MEMSGINS_SOURCE_DIR) + "/docs/CONFIG.md");
  const size_t begin = doc.find("```yaml\n");
  ASSERT_NE(begin, std::string::npos);
  const size_t end = doc.find("```", begin + 8);
  std::string yaml;
  size_t pos = begin + 8;
  while (pos < end) {
    const size_t nl = doc.find('\n', pos);
    const std::string line = doc.substr(pos, nl - pos + 1);
    if (line.find("...") == std::string::npos) yaml += line;
    pos = nl + 1;
  }
  TempDir dir;
  for (const char* f : {"imu.txt", "gnss.txt", "truth.nav", "err.txt"}) WriteText(dir.File(f), "");
  WriteText(dir.File("run.yaml"), yaml);
  const ProcessingConfig c = LoadConfig(dir.File("run.yaml"));
  EXPECT_EQ(c.kind, ConfigKind::kMemsgins);
  EXPECT_EQ(c.paths.truth_imu_errors, dir.File("err.txt"));
  ASSERT_TRUE(c.initial_state && c.initial_state->rpy_rad);
  EXPECT_NEAR(c.initial_state->rpy_rad->z(), 185.7 * kDeg, 1e-12);
  EXPECT_NEAR(c.initial_std.attitude_ned_rad.x(), 0.573 * kDeg, 1e-12);
  EXPECT_EQ(c.outages.period_s, 150.0);
  ASSERT_EQ(c.outages.windows.size(), 1u);
  EXPECT_EQ(c.outages.windows[0].end_s, 456560.0);
  // The other input formats' examples: a column IMU with an RTKLIB solution, and a
  // gnss-ins-sim folder.
  const size_t b2 = doc.find("```yaml\n", end);
  ASSERT_NE(b2, std::string::npos);
  const size_t e2 = doc.find("```", b2 + 8);
  const size_t b3 = doc.find("```yaml\n", e2 + 3);
  ASSERT_NE(b3, std::string::npos);
  const size_t e3 = doc.find("```", b3 + 8);
  for (const char* f : {"imu.csv", "sol.pos", "sim_out/time.csv"}) WriteText(dir.File(f), "");
  WriteText(dir.File("csv.yaml"), doc.substr(b2 + 8, e2 - b2 - 8));
  const ProcessingConfig csv = LoadConfig(dir.File("csv.yaml"));
  ASSERT_TRUE(csv.imu_format.has_value());
  EXPECT_EQ(csv.imu_format->time_system, ImuTimeSystem::kUnixGps);
  EXPECT_EQ(csv.gnss_input.format, GnssFormat::kRtklibPos);
  EXPECT_EQ(csv.gnss_input.min_std_m[2], 0.3);
  WriteText(dir.File("sim.yaml"), doc.substr(b3 + 8, e3 - b3 - 8));
  const ProcessingConfig sim = LoadConfig(dir.File("sim.yaml"));
  EXPECT_EQ(sim.input_format, InputFormat::kGnssInsSim);
  EXPECT_EQ(sim.gnss_ins_sim.time_offset_s, 345600.0);
}

}  // namespace
}  // namespace memsgins::io

namespace memsgins::io {
namespace {

TEST(ConfigRobustnessTest, RandomMutationsThrowOnlyMemsginsErrors) {
  TempDir dir;
  MakeDataFiles(dir);
  const std::string alphabet = "abc019.-:[]{},#\"' \n\t&*!|>%@`";
  std::mt19937_64 rng(9);
  int loaded = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string text = trial % 2 == 0 ? KfGinsYaml() : ObGinsYaml();
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const size_t at = rng() % text.size();
      const char c = alphabet[rng() % alphabet.size()];
      if (rng() % 2 == 0) {
        text[at] = c;
      } else {
        text.insert(text.begin() + static_cast<long>(at), c);
      }
    }
    const std::string path = dir.File("fuzz.yaml");
    WriteText(path, text);
    try {
      LoadConfig(path);
      ++loaded;
    } catch (const Error& e) {
      ASSERT_THAT(e.what(), HasSubstr(path));
    }
  }
  EXPECT_GT(loaded, 10);  // many edits fall into comments and still load
}

}  // namespace
}  // namespace memsgins::io
