#include "memsgins/eval/holdout.h"

#include <gtest/gtest.h>

#include <cmath>

#include "memsgins/earth/earth.h"
#include "memsgins/math/statistics.h"

namespace memsgins::eval {
namespace {

using math::kDegToRad;

const Vec3 kOrigin(30.0 * kDegToRad, 114.0 * kDegToRad, 20.0);

// An IMU moving north at 1 m/s with yaw 90 deg (body forward = east), epochs every 0.5 s
// over [0, 10] s.
ins::Trajectory NorthboundTrajectory() {
  ins::Trajectory x;
  for (int k = 0; k <= 20; ++k) {
    ins::NavState s;
    s.t_s = 0.5 * k;
    s.llh = earth::GeodeticAddNed(kOrigin, Vec3(s.t_s, 0.0, 0.0));
    s.v_n = Vec3(1.0, 0.0, 0.0);
    s.q_nb = math::QuatFromEuler(Vec3(0.0, 0.0, 90.0 * kDegToRad));
    x.push_back(s);
  }
  return x;
}

// A fix at t whose antenna position is offset_ned_m short of the estimate's antenna (the
// lever arm 1 m forward = 1 m east here), so the error estimate - fix is offset_ned_m.
ins::GnssSample FixAt(double t, const Vec3& offset_ned_m, const Vec3& std_ned_m) {
  ins::GnssSample g;
  g.t_s = t;
  const Vec3 antenna = earth::GeodeticAddNed(kOrigin, Vec3(t, 1.0, 0.0));
  g.llh = earth::GeodeticAddNed(antenna, -offset_ned_m);
  g.std_ned_m = std_ned_m;
  return g;
}

TEST(ScoreHoldout, HandComputedOffsetsRatiosAndShare) {
  const ins::Trajectory x = NorthboundTrajectory();
  // Estimator std constant (0.3, 0.6, 0.5); fix std (0.4, 0.8, 1.2): combined (0.5, 1.0, 1.3).
  std::vector<EpochStd> stds;
  for (double t : {0.0, 5.0, 10.0}) {
    stds.push_back(EpochStd{t, Vec3(0.3, 0.6, 0.5), Vec3::Zero(), Vec3::Zero()});
  }
  const Vec3 fix_std(0.4, 0.8, 1.2);
  const Vec3 small(0.3, 0.4, 0.13);  // window 1: ratios 0.6, 0.4, 0.1; d2 = 0.52, inside
  const Vec3 large(3.0, 0.0, 0.0);   // window 2: ratio N 6; d2 = 36, outside
  const ins::GnssSeries fixes = {
      FixAt(1.0, Vec3(9, 9, 9), fix_std),  // outside every window: ignored
      FixAt(2.25, small, fix_std), FixAt(3.0, small, fix_std), FixAt(4.0, small, fix_std),
      FixAt(7.0, large, fix_std), FixAt(8.0, large, fix_std),
      FixAt(9.5, Vec3(9, 9, 9), fix_std),  // at the window's end: open window, ignored
  };
  const std::vector<TimeWindow> windows = {{2.0, 4.5}, {6.5, 9.5}, {9.7, 9.9}};
  const HoldoutScore s = ScoreHoldout(x, stds, fixes, windows, Vec3(1.0, 0.0, 0.0));
  ASSERT_EQ(s.epochs, 5u);
  ASSERT_EQ(s.windows.size(), 3u);
  EXPECT_EQ(s.windows[0].fixes, 3u);
  EXPECT_EQ(s.windows[1].fixes, 2u);
  EXPECT_EQ(s.windows[2].fixes, 0u);
  EXPECT_NEAR(s.windows[0].max_horizontal_m, 0.5, 1e-6);
  EXPECT_NEAR(s.windows[1].max_horizontal_m, 3.0, 1e-6);
  // Windows without fixes stay out: sqrt((0.5^2 + 3^2) / 2).
  EXPECT_NEAR(s.rms_of_max_horizontal_m, std::sqrt(4.625), 1e-6);
  for (const HoldoutEpoch& e : s.detail) {
    EXPECT_NEAR(e.std_ned_m.x(), 0.5, 1e-12);
    EXPECT_NEAR(e.std_ned_m.y(), 1.0, 1e-12);
    EXPECT_NEAR(e.std_ned_m.z(), 1.3, 1e-12);
  }
  EXPECT_NEAR(s.detail[1].err_ned_m.x(), 0.3, 1e-6);
  EXPECT_NEAR(s.detail[1].err_ned_m.y(), 0.4, 1e-6);
  EXPECT_NEAR(s.detail[1].err_ned_m.z(), 0.13, 1e-6);
  // RMS of e/s over the five epochs: N sqrt((3 * 0.6^2 + 2 * 6^2) / 5), E sqrt(3 * 0.4^2 / 5),
  // D sqrt(3 * 0.1^2 / 5).
  EXPECT_NEAR(s.ratio_ned.x(), std::sqrt((3 * 0.36 + 2 * 36.0) / 5), 1e-6);
  EXPECT_NEAR(s.ratio_ned.y(), std::sqrt(3 * 0.16 / 5), 1e-6);
  EXPECT_NEAR(s.ratio_ned.z(), std::sqrt(3 * 0.01 / 5), 1e-6);
  EXPECT_NEAR(s.inside_95_share, 0.6, 1e-12);
  EXPECT_TRUE(s.detail[0].inside_95);
  EXPECT_FALSE(s.detail[4].inside_95);
}

TEST(ScoreHoldout, EstimatorStdInterpolatedAndEllipseEdge) {
  const ins::Trajectory x = NorthboundTrajectory();
  // N std 0 at t = 0 and 0.6 at t = 10: 0.3 at t = 5; with the fix's 0.4, 0.5 combined.
  const std::vector<EpochStd> stds = {
      EpochStd{0.0, Vec3(0.0, 0.0, 0.0), Vec3::Zero(), Vec3::Zero()},
      EpochStd{10.0, Vec3(0.6, 1.2, 0.0), Vec3::Zero(), Vec3::Zero()}};
  // East std at t = 5: 0.6 with the fix's 0.8: 1.0. An error on the 95 % ellipse's inside
  // edge: (0.5 z, 0) with z^2 just below chi2(0.95, 2).
  const double q = math::ChiSquareQuantile(0.95, 2.0);
  const double z_in = std::sqrt(q) * 0.999, z_out = std::sqrt(q) * 1.001;
  const ins::GnssSeries fixes = {FixAt(5.0, Vec3(0.5 * z_in, 0, 0), Vec3(0.4, 0.8, 1.0)),
                                 FixAt(5.0 + 1e-3, Vec3(0, 1.0 * z_out, 0), Vec3(0.4, 0.8, 1.0))};
  const HoldoutScore s = ScoreHoldout(x, stds, fixes, {{4.0, 6.0}}, Vec3(1.0, 0.0, 0.0));
  ASSERT_EQ(s.epochs, 2u);
  EXPECT_NEAR(s.detail[0].std_ned_m.x(), 0.5, 1e-12);
  EXPECT_NEAR(s.detail[0].std_ned_m.y(), 1.0, 1e-12);
  EXPECT_TRUE(s.detail[0].inside_95);
  EXPECT_FALSE(s.detail[1].inside_95);
  EXPECT_NEAR(s.inside_95_share, 0.5, 1e-12);
  EXPECT_NEAR(s.ratio_ned.x(), std::sqrt(z_in * z_in / 2), 1e-5);
}

TEST(ScoreHoldout, WithoutStdOnlyTheDrift) {
  const ins::Trajectory x = NorthboundTrajectory();
  const HoldoutScore s = ScoreHoldout(x, {}, {FixAt(3.0, Vec3(0.6, 0.8, 0), Vec3::Ones())},
                                      {{2.0, 4.0}}, Vec3(1.0, 0.0, 0.0));
  ASSERT_EQ(s.epochs, 1u);
  EXPECT_NEAR(s.rms_of_max_horizontal_m, 1.0, 1e-6);
  EXPECT_FALSE(s.has_std);
  EXPECT_TRUE(std::isnan(s.ratio_ned.x()));
  EXPECT_TRUE(std::isnan(s.inside_95_share));
}

// Fixes at 1 Hz over [0, 1000] s: still until 400 s, then north at 2 m/s.
ins::GnssSeries StillThenMoving() {
  ins::GnssSeries g;
  for (int k = 0; k <= 1000; ++k) {
    ins::GnssSample s;
    s.t_s = k;
    s.llh = earth::GeodeticAddNed(kOrigin, Vec3(k < 400 ? 0.0 : 2.0 * (k - 400), 0.0, 0.0));
    g.push_back(s);
  }
  return g;
}

TEST(PlaceAutoHoldout, EvenlyWhereMovingAwayFromTheEdges) {
  const ins::GnssSeries g = StillThenMoving();
  AutoHoldoutOptions o;
  o.moving_share = 1.0;  // every fix of a window moving
  // Span left: [120, 880], 760 s: two slots of 380 s, [120, 500] and [500, 880]. The first
  // slot's centre window (295, 325) is still; the nearest where every fix moves is (399, 429)
  // (the fix at 400 s moves: its neighbours 1 s either side are 2 m apart).
  const std::vector<TimeWindow> w = PlaceAutoHoldout(g, 0.0, 1000.0, {}, o);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0].start_s, 399.0, 1e-9);
  EXPECT_NEAR(w[0].end_s, 429.0, 1e-9);
  // The second slot's centre: start (500 + 850) / 2 = 675.
  EXPECT_NEAR(w[1].start_s, 675.0, 1e-9);
  // A window to avoid at the second centre pushes it min_gap_s (30 s) away: the nearest
  // start is 730 (610 is farther).
  const std::vector<TimeWindow> w2 = PlaceAutoHoldout(g, 0.0, 1000.0, {{670.0, 700.0}}, o);
  ASSERT_EQ(w2.size(), 2u);
  EXPECT_NEAR(w2[1].start_s, 730.0, 1e-9);
  // Still everywhere: nothing fits.
  ins::GnssSeries still = g;
  for (auto& s : still) s.llh = kOrigin;
  EXPECT_TRUE(PlaceAutoHoldout(still, 0.0, 1000.0, {}, o).empty());
  // A short mission (100 s, moving): margins of a quarter, one window in [25, 75].
  ins::GnssSeries shorter(g.begin() + 500, g.begin() + 601);
  const std::vector<TimeWindow> w3 = PlaceAutoHoldout(shorter, 500.0, 600.0, {}, o);
  ASSERT_EQ(w3.size(), 1u);
  EXPECT_NEAR(w3[0].start_s, 535.0, 1e-9);
}

}  // namespace
}  // namespace memsgins::eval
