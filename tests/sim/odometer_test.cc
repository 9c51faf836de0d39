// The simulated wheel-speed sensor (scenario key odometer:, sim::OdometerSimSettings):
//  - the true column (imu_ideal) is the forward speed of the constraint point in the vehicle
//    frame, checked against an independent central difference of the point's ECEF position
//    r_e + R_en R_nb l_b (no rate formula involved), with a mounted IMU and a 3-D lever arm;
//  - it is exactly 0 in the stops, in the true and in the measured column;
//  - measured - true / (1 + s) over the moving records has zero mean and the configured std
//    (statistical bounds over seeds); without noise (1 + s) m is the true speed;
//  - the odometer's own random stream leaves the IMU and GNSS data unchanged;
//  - imu.txt gets the 8th column and config.yaml imu_columns 8 and vehicle.odometer in use,
//    read back by io::LoadConfig, kept by --vehicle car and dropped by --vehicle none;
//  - bad values are rejected with file:line messages naming the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/imu/units.h"
#include "memsgins/io/config.h"
#include "memsgins/io/imu_file.h"
#include "memsgins/sim/scenario.h"
#include "memsgins/sim/trajectory.h"

namespace memsgins::sim {
namespace {

namespace fs = std::filesystem;
using math::kDegToRad;

// 62 s: a stop, start, turns both ways, a slope, a stop. Line 19 is `odometer:`.
std::string DriveYaml(const std::string& odometer) {
  return "name: odo\n"                                              // 1
         "seed: 3\n"                                                // 2
         "start:\n"                                                 // 3
         "  sow: 100000.0\n"                                        // 4
         "  llh_deg: [30.5, 114.3, 25.0]\n"                         // 5
         "  rpy_deg: [0, 0, 20]\n"                                  // 6
         "trajectory:\n"                                            // 7
         "  segments:\n"                                            // 8
         "    - static: {duration_s: 5}\n"                          // 9
         "    - accelerate: {speed_mps: 12, accel_mps2: 1.0}\n"     // 10
         "    - turn: {angle_deg: 90, rate_deg_s: 15}\n"            // 11
         "    - climb: {pitch_deg: 4, duration_s: 10}\n"            // 12
         "    - turn: {angle_deg: -60, rate_deg_s: 10}\n"           // 13
         "    - decelerate: {speed_mps: 0, accel_mps2: 1.5}\n"      // 14
         "    - static: {duration_s: 6}\n"                          // 15
         "imu: {rate_hz: 100, preset: industrial, mounting_rpy_deg: [0.5, 1, 2]}\n"  // 16
         "gnss: {rate_hz: 1, std_ned_m: [0.3, 0.3, 0.5], lever_arm_m: [0.5, 0.2, -1.2]}\n"  // 17
         "output: {calibration: lab}\n" +                            // 18
         odometer;
}

const char* kOdometer =
    "odometer:\n"                         // 19
    "  std_mps: 0.03\n"                   // 20
    "  scale_ppm: 8000\n"                 // 21
    "  scale_std_ppm: 15000\n"            // 22
    "  lever_arm_m: [-0.8, 0.3, 0.5]\n";  // 23

Scenario Parse(const std::string& odometer) { return ParseScenario(DriveYaml(odometer), "s.yaml"); }

std::string Message(const std::string& odometer) {
  try {
    Parse(odometer);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

// The stops of the drive: [0, 5] s and its last 6 s, less a margin for the edges.
bool InStop(double t_s, double duration_s) { return t_s < 4.9 || t_s > duration_s - 5.9; }

TEST(OdometerScenario, KeysAreReadInSi) {
  const Scenario sc = Parse(kOdometer);
  EXPECT_TRUE(sc.odometer.enabled);  // a present section is enabled unless told otherwise
  EXPECT_DOUBLE_EQ(sc.odometer.std_mps, 0.03);
  EXPECT_NEAR(sc.odometer.scale, 8e-3, 1e-18);
  EXPECT_NEAR(sc.odometer.scale_std, 1.5e-2, 1e-18);
  EXPECT_EQ(sc.odometer.constraint_point_b_m, Vec3(-0.8, 0.3, 0.5));
  const Scenario none = Parse("");
  EXPECT_FALSE(none.odometer.enabled);
  const OdometerSimSettings d;
  EXPECT_DOUBLE_EQ(none.odometer.std_mps, d.std_mps);
  EXPECT_DOUBLE_EQ(none.odometer.std_mps, 0.02);
  EXPECT_FALSE(Parse("odometer: {enabled: false, std_mps: 0.1}\n").odometer.enabled);
  const Scenario defaults = Parse("odometer: {enabled: true}\n");
  EXPECT_TRUE(defaults.odometer.enabled);
  EXPECT_EQ(defaults.odometer.scale, 0.0);
  EXPECT_NEAR(defaults.odometer.scale_std, 0.01, 1e-18);
  EXPECT_EQ(defaults.odometer.constraint_point_b_m, Vec3::Zero());
}

TEST(OdometerScenario, BadValuesNameFileLineAndKey) {
  struct Case {
    std::string yaml;
    std::string piece;
  };
  const Case cases[] = {
      {"odometer:\n  std_mps: 0\n", "s.yaml:20: odometer.std_mps: expected a number in (0, 10]"},
      {"odometer:\n  std_mps: -0.1\n", "s.yaml:20: odometer.std_mps: expected a number in (0"},
      {"odometer:\n  std_mps: fast\n", "s.yaml:20: odometer.std_mps: expected a number: got 'fast'"},
      {"odometer:\n  scale_ppm: 300000\n",
       "s.yaml:20: odometer.scale_ppm: expected a number in [-200000, 200000]"},
      {"odometer:\n  scale_std_ppm: -1\n", "s.yaml:20: odometer.scale_std_ppm: expected a number"},
      {"odometer:\n  lever_arm_m: [1, 2]\n", "s.yaml:20: odometer.lever_arm_m: expected a list of 3"},
      {"odometer:\n  lever_arm_m: [0, 0, 50]\n",
       "s.yaml:20: odometer.lever_arm_m: expected finite values in [-10, 10]"},
      {"odometer:\n  enabled: maybe\n", "s.yaml:20: odometer.enabled: expected true or false"},
      {"odometer:\n  sdt_mps: 0.1\n",
       "s.yaml:20: unknown key 'odometer.sdt_mps'; did you mean 'std_mps'?"},
      {"odometer: 0.1\n", "s.yaml:19: expected a map of keys"},
  };
  for (const Case& c : cases) {
    const std::string m = Message(c.yaml);
    EXPECT_NE(m.find(c.piece), std::string::npos) << c.yaml << " -> " << m;
  }
}

// r_e of the constraint point at t: the IMU centre plus R_en R_nb l_b.
Vec3 PointEcef(const ReferenceTrajectory& traj, double t, const Vec3& lever_b) {
  const TrueState s = traj.At(t);
  return earth::EcefFromGeodetic(s.llh) +
         earth::RotationEcefFromNed(s.llh.x(), s.llh.y()) * s.R_nb * lever_b;
}

TEST(OdometerSimulation, TrueColumnIsTheConstraintPointForwardSpeed) {
  const Scenario sc = Parse(kOdometer);
  const SimulationData d = Simulate(sc);
  const ReferenceTrajectory traj(sc.motion, sc.trajectory_step_s, 1.0);
  const Mat3 R_vb = math::DcmFromEuler(sc.motion.imu_mounting_rpy_rad);
  const Vec3 l = sc.odometer.constraint_point_b_m;
  const double h = 1e-3;
  double worst = 0.0, max_lever_effect = 0.0;
  int moving = 0;
  for (size_t k = 1; k + 1 < d.ideal_imu.size(); k += 7) {
    const double t = static_cast<double>(k) / sc.imu_rate_hz;
    ASSERT_NEAR(d.ideal_imu[k].t_s, sc.start_sow + t, 1e-9);
    const TrueState s = traj.At(t);
    const Vec3 v_e = (PointEcef(traj, t + h, l) - PointEcef(traj, t - h, l)) / (2.0 * h);
    const Vec3 v_v =
        R_vb * s.R_nb.transpose() * earth::RotationEcefFromNed(s.llh.x(), s.llh.y()).transpose() *
        v_e;
    if (InStop(t, sc.motion.duration_s)) {
      EXPECT_EQ(d.ideal_imu[k].odometer_mps, 0.0) << t;
      continue;
    }
    if (d.ideal_imu[k].odometer_mps == 0.0) {
      // Only at the ends of the stops, slower than the wheel resolves.
      EXPECT_LE(v_v.norm(), OdometerSimSettings::kStillSpeedMps + 1e-5) << t;
      continue;
    }
    ++moving;
    worst = std::max(worst, std::abs(d.ideal_imu[k].odometer_mps - v_v.x()));
    // The lever arm matters: the IMU centre's forward speed differs in the turns and slopes.
    max_lever_effect =
        std::max(max_lever_effect, std::abs(v_v.x() - (R_vb * s.R_nb.transpose() * s.v_n).x()));
  }
  EXPECT_GT(moving, 500);
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(max_lever_effect, 0.05);  // 15 deg/s x 0.3 m in the first turn
}

TEST(OdometerSimulation, MeasuredColumnIsScaledTruthPlusWhiteNoiseAndZeroInStops) {
  const Scenario base = Parse(kOdometer);
  const double sigma = base.odometer.std_mps, s = base.odometer.scale;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    const SimulationData d = Simulate(base, seed);
    double sum = 0.0, sum2 = 0.0;
    size_t n = 0, stopped = 0;
    for (size_t k = 0; k < d.raw_imu.size(); ++k) {
      const double t = d.raw_imu[k].t_s - base.start_sow;
      const double m = d.raw_imu[k].odometer_mps, v = d.ideal_imu[k].odometer_mps;
      if (InStop(t, base.motion.duration_s)) {
        EXPECT_EQ(m, 0.0) << t;
        EXPECT_EQ(v, 0.0) << t;
        ++stopped;
        continue;
      }
      if (v == 0.0) {
        // Slower than the wheel resolves: only at the ends of the stops.
        EXPECT_TRUE(t < 5.5 || t > base.motion.duration_s - 6.5) << t;
        EXPECT_EQ(m, 0.0) << t;
        continue;
      }
      const double r = m - v / (1.0 + s);
      sum += r;
      sum2 += r * r;
      ++n;
    }
    EXPECT_GT(stopped, 1000u);
    ASSERT_GT(n, 4000u);
    const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
    // 5-sigma bounds: the mean's std is sigma / sqrt(n), the sample std's sigma / sqrt(2 n).
    // An unapplied scale would shift the mean by ~0.08 m/s, 30 times the bound.
    EXPECT_LT(std::abs(mean), 5.0 * sigma / std::sqrt(n));
    EXPECT_LT(std::abs(std - sigma), 5.0 * sigma / std::sqrt(2.0 * n));
  }
  // Without noise the estimators' convention holds exactly: v = (1 + s) m.
  Scenario quiet = base;
  quiet.odometer.std_mps = 1e-12;
  const SimulationData q = Simulate(quiet);
  double worst = 0.0;
  for (size_t k = 0; k < q.raw_imu.size(); ++k) {
    worst = std::max(worst, std::abs((1.0 + s) * q.raw_imu[k].odometer_mps -
                                     q.ideal_imu[k].odometer_mps));
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(OdometerSimulation, OwnRandomStreamLeavesImuAndGnssUnchanged) {
  const SimulationData with = Simulate(Parse(kOdometer));
  const SimulationData without = Simulate(Parse(""));
  ASSERT_EQ(with.raw_imu.size(), without.raw_imu.size());
  for (size_t k = 0; k < with.raw_imu.size(); ++k) {
    ASSERT_EQ(with.raw_imu[k].dtheta_rad, without.raw_imu[k].dtheta_rad) << k;
    ASSERT_EQ(with.raw_imu[k].dv_mps, without.raw_imu[k].dv_mps) << k;
    ASSERT_EQ(without.raw_imu[k].odometer_mps, 0.0);
    ASSERT_EQ(without.ideal_imu[k].odometer_mps, 0.0);
  }
  ASSERT_EQ(with.gnss.fixes.size(), without.gnss.fixes.size());
  for (size_t j = 0; j < with.gnss.fixes.size(); ++j) {
    ASSERT_EQ(with.gnss.fixes[j].llh, without.gnss.fixes[j].llh);
  }
  EXPECT_EQ(with.initial_estimate.llh, without.initial_estimate.llh);
}

TEST(OdometerSimulation, WrittenFilesAndConfigRoundTrip) {
  const fs::path dir =
      fs::temp_directory_path() / ("memsgins_odometer_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Scenario sc = Parse(kOdometer);
  SimulateToFolder(sc, dir.string());
  const SimulationData d = Simulate(sc);

  io::ImuReadOptions o;
  o.columns = 8;
  const imu::ImuSeries raw = io::ReadImuFile((dir / "imu.txt").string(), o);
  const imu::ImuSeries ideal = io::ReadImuFile((dir / "imu_ideal.txt").string(), o);
  ASSERT_EQ(raw.size(), d.raw_imu.size());
  for (size_t k = 0; k < raw.size(); ++k) {
    ASSERT_EQ(raw[k].odometer_mps, d.raw_imu[k].odometer_mps) << k;  // shortest round trip
    ASSERT_EQ(ideal[k].odometer_mps, d.ideal_imu[k].odometer_mps) << k;
  }

  io::ProcessingConfig c = io::LoadConfig((dir / "config.yaml").string());
  EXPECT_EQ(c.imu_columns, 8);
  EXPECT_TRUE(c.vehicle.odometer.use);
  EXPECT_DOUBLE_EQ(c.vehicle.odometer.std_mps, 0.03);
  EXPECT_NEAR(c.vehicle.odometer.scale_std, 1.5e-2, 1e-15);
  EXPECT_EQ(c.vehicle.constraint_point_b_m, Vec3(-0.8, 0.3, 0.5));
  EXPECT_FALSE(c.vehicle.non_holonomic);  // only the odometer until --vehicle car
  io::ApplyVehiclePreset("car", &c);
  EXPECT_TRUE(c.vehicle.odometer.use);
  EXPECT_TRUE(c.vehicle.non_holonomic);
  io::ApplyVehiclePreset("none", &c);
  EXPECT_FALSE(c.vehicle.odometer.use);

  // Without the odometer: 7 columns, odometer off.
  SimulateToFolder(Parse(""), (dir / "plain").string());
  const io::ProcessingConfig p = io::LoadConfig((dir / "plain" / "config.yaml").string());
  EXPECT_EQ(p.imu_columns, 7);
  EXPECT_FALSE(p.vehicle.odometer.use);
  io::ImuFileReader reader((dir / "plain" / "imu.txt").string());
  imu::ImuSample first;
  ASSERT_TRUE(reader.Next(&first));
  EXPECT_EQ(reader.columns(), 7);
  fs::remove_all(dir);
}

TEST(OdometerScenario, ShippedOdometerScenarioDiffersFromItsBaseOnlyByTheOdometer) {
  const std::string root = std::string(MEMSGINS_SOURCE_DIR) + "/data/scenarios/";
  const Scenario a = LoadScenario(root + "car_industrial.yaml");
  const Scenario b = LoadScenario(root + "car_industrial_odometer.yaml");
  EXPECT_FALSE(a.odometer.enabled);
  EXPECT_TRUE(b.odometer.enabled);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.motion.duration_s, b.motion.duration_s);
  for (int c = 0; c < kNumChannels; ++c) {
    EXPECT_EQ(a.motion.channels[c].moves().size(), b.motion.channels[c].moves().size()) << c;
  }
  EXPECT_EQ(a.motion.imu_mounting_rpy_rad, b.motion.imu_mounting_rpy_rad);
  EXPECT_EQ(a.imu_model.name, b.imu_model.name);
  EXPECT_EQ(a.gnss.lever_arm_b_m, b.gnss.lever_arm_b_m);
  // The constraint point must not sit ahead of or behind the IMU: the simulated car moves
  // the IMU centre without side slip, so a forward lever arm would slide sideways in turns.
  EXPECT_EQ(b.odometer.constraint_point_b_m.x(), 0.0);
}

}  // namespace
}  // namespace memsgins::sim
