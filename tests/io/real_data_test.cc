// The real recording rtklibexplorer walk_0827 (handheld low-cost IMU and RTK, 134 s), read
// through data/real/walk_0827.yaml from ../shared/data beside the checkout (skipped when the
// folder is absent):
// record counts, the time scale of the IMU column and the mounting rotation as the data show
// them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "memsgins/earth/earth.h"
#include "memsgins/imu/units.h"
#include "memsgins/io/config.h"
#include "memsgins/io/inputs.h"

namespace memsgins::io {
namespace {

using math::Vec3;
using ::testing::HasSubstr;

const std::string kConfig = std::string(MEMSGINS_SOURCE_DIR) + "/data/real/walk_0827.yaml";
const std::string kData =
    std::string(MEMSGINS_SOURCE_DIR) + "/../shared/data/rtklibexplorer_walk_0827";

class RealDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(kData + "/imu_1730_sf.csv", ec) ||
        !std::filesystem::is_regular_file(kData + "/gnss_1730_sf.pos", ec)) {
      GTEST_SKIP() << "the recording is not in " << kData;
    }
  }
};

// Correlation between the GNSS course rate (from consecutive fixes moving faster than
// 0.5 m/s) and the mean yaw rate the gyros give over the same interval shifted by offset_s
// (body down-axis angle increments; the device is held roughly level).
double CourseRateCorrelation(const InputData& d, double offset_s) {
  std::vector<double> t, angle;  // the running sum of the down-axis increments
  double a = 0.0;
  for (const imu::ImuSample& s : d.imu) {
    a += s.dtheta_rad.z();
    t.push_back(s.t_s);
    angle.push_back(a);
  }
  auto angle_at = [&](double x, double* out) {
    const auto it = std::lower_bound(t.begin(), t.end(), x);
    if (it == t.begin() || it == t.end()) return false;
    const size_t i = static_cast<size_t>(it - t.begin());
    const double f = (x - t[i - 1]) / (t[i] - t[i - 1]);
    *out = angle[i - 1] + f * (angle[i] - angle[i - 1]);
    return true;
  };
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  int n = 0;
  for (size_t k = 1; k + 1 < d.gnss.size(); ++k) {
    const ins::GnssSample &g0 = d.gnss[k - 1], &g1 = d.gnss[k], &g2 = d.gnss[k + 1];
    const Vec3 d1 = earth::NedOffset(g0.llh, g1.llh), d2 = earth::NedOffset(g1.llh, g2.llh);
    const double dt1 = g1.t_s - g0.t_s, dt2 = g2.t_s - g1.t_s;
    if (dt1 > 0.3 || dt2 > 0.3) continue;
    if (d1.head<2>().norm() / dt1 < 0.5 || d2.head<2>().norm() / dt2 < 0.5) continue;
    const double turn =
        std::remainder(std::atan2(d2.y(), d2.x()) - std::atan2(d1.y(), d1.x()), 2.0 * math::kPi);
    const double ta = 0.5 * (g0.t_s + g1.t_s), tb = 0.5 * (g1.t_s + g2.t_s);
    double aa = 0.0, ab = 0.0;
    if (!angle_at(ta + offset_s, &aa) || !angle_at(tb + offset_s, &ab)) continue;
    const double x = turn / (tb - ta), y = (ab - aa) / (tb - ta);
    sxy += x * y;
    sxx += x * x;
    syy += y * y;
    ++n;
  }
  EXPECT_GT(n, 300);
  return sxy / std::sqrt(sxx * syy);
}

TEST_F(RealDataTest, ReadsTheRecordingThroughItsConfiguration) {
  const ProcessingConfig c = LoadConfig(kConfig);
  const InputData d = ReadInputs(c);
  ASSERT_EQ(d.imu.size(), 20455u);
  // UNIX-style GPS time 1756402240.961 = 408640.961 s of GPS week 2381.
  EXPECT_NEAR(d.imu.front().t_s, 408640.961, 1e-9);
  EXPECT_NEAR(d.imu.back().t_s, 408775.2319999, 1e-9);
  // 536 RTKLIB epochs (349 fixed, 187 float); the first 5 precede the IMU.
  EXPECT_EQ(d.gnss.size(), 531u);
  EXPECT_NEAR(d.gnss.front().t_s, 408640.999, 1e-9);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("5 of 536 GNSS fixes are outside the IMU time span"));
  bool counted = false;
  for (const std::string& n : d.notes) {
    if (n.find("Q=1: 349 of 349, Q=2: 187 of 187") != std::string::npos) counted = true;
  }
  EXPECT_TRUE(counted);
  const auto floats = std::count_if(d.gnss.begin(), d.gnss.end(),
                                    [](const ins::GnssSample& g) { return g.quality == 2; });
  EXPECT_EQ(floats, 187);
  for (const ins::GnssSample& g : d.gnss) {
    ASSERT_GE(g.std_ned_m.minCoeff(), g.quality == 1 ? 0.03 : 0.3);
  }
  // Still for the first 2 s: with the mounting rotation the body is level FRD, the specific
  // force (0, 0, -1.01 g) and the angular rate small.
  Vec3 dv = Vec3::Zero(), dtheta = Vec3::Zero();
  size_t i = 0;
  for (; d.imu[i].t_s < d.imu.front().t_s + 2.0; ++i) {
    dv += d.imu[i].dv_mps;
    dtheta += d.imu[i].dtheta_rad;
  }
  const double span = d.imu[i - 1].t_s - d.imu.front().t_s + 1.0 / c.imu_rate_hz;
  const Vec3 f = dv / span, w = dtheta / span;
  EXPECT_LT(f.head<2>().norm(), 0.3);
  EXPECT_NEAR(f.z(), -1.011 * imu::kStandardGravity, 0.05);
  EXPECT_LT(w.norm(), 0.01);
}

// The time scale of the IMU column, from the data: its yaw rate follows the GNSS course rate
// when the column is read as GPS time counted from 1970 (the configuration's unix_gps), and
// not at all when read as UTC (18 s later).
TEST_F(RealDataTest, ImuTimeColumnIsGpsTimeNotUtc) {
  const InputData d = ReadInputs(LoadConfig(kConfig));
  const double as_gps = CourseRateCorrelation(d, 0.0);
  const double as_utc = CourseRateCorrelation(d, -18.0);
  EXPECT_GT(as_gps, 0.7);
  EXPECT_LT(std::abs(as_utc), 0.3);
  // Nothing near the UTC reading does better than GPS time.
  for (double off = -19.0; off <= -17.0; off += 0.25) {
    EXPECT_LT(CourseRateCorrelation(d, off), as_gps - 0.3) << off;
  }
}

}  // namespace
}  // namespace memsgins::io
