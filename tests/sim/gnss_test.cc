#include "memsgins/sim/gnss.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"

namespace memsgins::sim {
namespace {

using math::kDegToRad;

ReferenceTrajectory StaticTrajectory(double duration_s) {
  MotionBuilder b(Vec3(45.0 * kDegToRad, 9.0 * kDegToRad, 200.0), Vec3(0, 0, 1.0), Vec3::Zero());
  b.Hold(duration_s);
  return ReferenceTrajectory(b.Build(), 0.01);
}

// Manoeuvring: rolled, pitched and turning, so the lever arm rotates in all axes.
ReferenceTrajectory ManoeuvringTrajectory() {
  MotionBuilder b(Vec3(10.0 * kDegToRad, -70.0 * kDegToRad, 50.0),
                  Vec3(5 * kDegToRad, -4 * kDegToRad, 0.0), Vec3(20.0, 0.0, 0.0));
  b.Turn(400.0 * kDegToRad, 20.0 * kDegToRad, 2.0, true);
  b.Command(30.0, {0.2, 0.3, 1.0, 5.0, 0.0, 0.0}, {3, 3, 3, 3, 3, 3});
  return ReferenceTrajectory(b.Build());
}

// The white noise has the configured std per axis: over 40000 fixes the sample std of the
// NED error of the written fixes is within 2.5 % (about 7 standard errors) of the setting,
// its mean within 5 standard errors of zero, and axes are uncorrelated.
TEST(SimulateGnss, WhiteNoiseHasConfiguredStd) {
  const ReferenceTrajectory traj = StaticTrajectory(2000.0);
  GnssSimOptions o;
  o.rate_hz = 20.0;
  o.white_std_ned_m = Vec3(0.3, 0.7, 1.5);
  const SimulatedGnss g = SimulateGnss(traj, o, {}, 1000.0, 99);
  ASSERT_EQ(g.fixes.size(), 40000u);
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
  double cross = 0.0;
  for (size_t i = 0; i < g.fixes.size(); ++i) {
    // Recover the error from the written position (the reader's view), not the record.
    const Vec3 e = earth::NedOffset(g.true_antenna_llh[i], g.fixes[i].llh);
    EXPECT_NEAR((e - g.error_ned_m[i]).norm(), 0.0, 1e-6);
    EXPECT_EQ(g.fixes[i].std_ned_m, o.white_std_ned_m);
    sum += e;
    sum2 += e.cwiseProduct(e);
    cross += e.x() * e.y();
  }
  const double n = static_cast<double>(g.fixes.size());
  for (int a = 0; a < 3; ++a) {
    const double mean = sum[a] / n;
    const double sd = std::sqrt(sum2[a] / n - mean * mean);
    EXPECT_NEAR(sd / o.white_std_ned_m[a], 1.0, 0.025) << a;
    EXPECT_LT(std::abs(mean), 5.0 * o.white_std_ned_m[a] / std::sqrt(n)) << a;
  }
  EXPECT_LT(std::abs(cross / n) / (0.3 * 0.7), 5.0 / std::sqrt(n));
}

// The Gauss-Markov error: with negligible white noise, the lag-one correlation over many
// seeds is exp(-dt / tau) and the variance is sigma^2.
TEST(SimulateGnss, GaussMarkovCorrelation) {
  const ReferenceTrajectory traj = StaticTrajectory(600.0);
  GnssSimOptions o;
  o.rate_hz = 1.0;
  o.white_std_ned_m = Vec3::Constant(1e-6);
  o.gauss_markov_std_ned_m = Vec3(2.0, 2.0, 4.0);
  o.gauss_markov_corr_time_s = 10.0;
  double c0 = 0.0, c1 = 0.0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const SimulatedGnss g = SimulateGnss(traj, o, {}, 0.0, seed);
    for (size_t i = 1; i < g.error_ned_m.size(); ++i) {
      const Vec3 a = g.error_ned_m[i - 1].cwiseQuotient(o.gauss_markov_std_ned_m);
      const Vec3 b = g.error_ned_m[i].cwiseQuotient(o.gauss_markov_std_ned_m);
      c0 += a.squaredNorm();
      c1 += a.dot(b);
    }
  }
  const double samples = 40.0 * 599.0 * 3.0;
  EXPECT_NEAR(c0 / samples, 1.0, 0.06);
  EXPECT_NEAR(c1 / c0, std::exp(-0.1), 0.01);
}

// Outliers: the fraction is binomial around p, and each outlier error has about the
// configured length (white noise of 0.1 m on top).
TEST(SimulateGnss, OutliersHaveProbabilityAndMagnitude) {
  const ReferenceTrajectory traj = StaticTrajectory(2000.0);
  GnssSimOptions o;
  o.rate_hz = 5.0;
  o.white_std_ned_m = Vec3::Constant(0.1);
  o.outlier_probability = 0.05;
  o.outlier_magnitude_m = 20.0;
  const SimulatedGnss g = SimulateGnss(traj, o, {}, 0.0, 5);
  size_t count = 0;
  for (size_t i = 0; i < g.fixes.size(); ++i) {
    if (!g.is_outlier[i]) {
      EXPECT_LT(g.error_ned_m[i].norm(), 1.0);
      continue;
    }
    ++count;
    EXPECT_NEAR(g.error_ned_m[i].norm(), 20.0, 0.6);
  }
  const double n = static_cast<double>(g.fixes.size());
  EXPECT_NEAR(count / n, 0.05, 5.0 * std::sqrt(0.05 * 0.95 / n));
}

// Epochs: every sow = offset + j / rate, strictly after the start, none after the end.
TEST(SimulateGnss, EpochsFollowRateAndOffset) {
  const ReferenceTrajectory traj = StaticTrajectory(30.0);
  GnssSimOptions o;
  o.rate_hz = 20.0;
  o.offset_s = 0.025;
  const double t0 = 345600.0125;
  const SimulatedGnss g = SimulateGnss(traj, o, {}, t0, 1);
  ASSERT_FALSE(g.fixes.empty());
  EXPECT_GT(g.fixes.front().t_s, t0);
  EXPECT_LE(g.fixes.front().t_s - t0, 0.05);
  EXPECT_LE(g.fixes.back().t_s, t0 + 30.0);
  EXPECT_EQ(g.fixes.size(), 600u);
  for (const ins::GnssSample& f : g.fixes) {
    const double j = (f.t_s - 0.025) * 20.0;
    EXPECT_NEAR(j, std::round(j), 1e-6);
  }
  o.rate_hz = 1.0;
  o.offset_s = 0.0;
  const SimulatedGnss whole = SimulateGnss(traj, o, {}, 1000.0, 1);
  ASSERT_EQ(whole.fixes.size(), 30u);
  EXPECT_DOUBLE_EQ(whole.fixes.front().t_s, 1001.0);
}

// Outages: no fix inside any window, the fixes outside them all present, and the noise of
// the remaining fixes unchanged by the outages.
TEST(SimulateGnss, OutagesHonoured) {
  const ReferenceTrajectory traj = StaticTrajectory(1000.0);
  PeriodicOutages periodic{100.0, 60.0, 180.0};
  const std::vector<TimeSpan> windows =
      OutageWindows({{50.0, 70.0}, {65.0, 80.0}}, &periodic, {{900.0, 930.5}}, 1000.0);
  // 50-80 merged, 100-160, 280-340, ..., 820-880, 900-930.5, 1000-... clipped away.
  ASSERT_EQ(windows.size(), 7u);
  EXPECT_DOUBLE_EQ(windows[0].start_s, 50.0);
  EXPECT_DOUBLE_EQ(windows[0].end_s, 80.0);
  EXPECT_DOUBLE_EQ(windows[5].start_s, 820.0);
  GnssSimOptions o;
  o.rate_hz = 2.0;
  const SimulatedGnss all = SimulateGnss(traj, o, {}, 0.0, 3);
  const SimulatedGnss g = SimulateGnss(traj, o, windows, 0.0, 3);
  size_t expected = 0;
  for (const ins::GnssSample& f : all.fixes) expected += InOutage(windows, f.t_s) ? 0 : 1;
  EXPECT_EQ(g.fixes.size(), expected);
  EXPECT_EQ(g.dropped_in_outages, all.fixes.size() - expected);
  size_t j = 0;
  for (size_t i = 0; i < all.fixes.size(); ++i) {
    const double t = all.fixes[i].t_s;
    if (InOutage(windows, t)) continue;
    ASSERT_LT(j, g.fixes.size());
    EXPECT_DOUBLE_EQ(g.fixes[j].t_s, t);
    EXPECT_EQ(g.fixes[j].llh, all.fixes[i].llh);
    ++j;
  }
  for (const ins::GnssSample& f : g.fixes) {
    for (const TimeSpan& w : windows) {
      EXPECT_FALSE(f.t_s > w.start_s && f.t_s < w.end_s) << f.t_s;
    }
  }
  // The window edges themselves keep their fixes (open intervals): a 60 s outage is 60 s
  // between fixes.
  EXPECT_TRUE(std::any_of(g.fixes.begin(), g.fixes.end(),
                          [](const ins::GnssSample& f) { return f.t_s == 100.0; }));
  EXPECT_TRUE(std::any_of(g.fixes.begin(), g.fixes.end(),
                          [](const ins::GnssSample& f) { return f.t_s == 160.0; }));
  EXPECT_THROW(OutageWindows({{10.0, 5.0}}, nullptr, {}, 100.0), Error);
  PeriodicOutages bad{0.0, 200.0, 100.0};
  EXPECT_THROW(OutageWindows({}, &bad, {}, 100.0), Error);
}

// Lever arm: the true antenna is the IMU centre plus R_nb lever, at every epoch of a
// rolling, pitching, turning trajectory.
TEST(SimulateGnss, LeverArmApplied) {
  const ReferenceTrajectory traj = ManoeuvringTrajectory();
  GnssSimOptions o;
  o.rate_hz = 10.0;
  o.lever_arm_b_m = Vec3(0.5, 0.2, -1.2);
  const SimulatedGnss g = SimulateGnss(traj, o, {}, 500.0, 8);
  ASSERT_GT(g.fixes.size(), 100u);
  for (size_t i = 0; i < g.fixes.size(); ++i) {
    const ins::NavState s = traj.NavAt(g.fixes[i].t_s - 500.0);
    const Vec3 d = earth::NedOffset(s.llh, g.true_antenna_llh[i]);
    EXPECT_NEAR((d - s.q_nb.toRotationMatrix() * o.lever_arm_b_m).norm(), 0.0, 1e-6);
  }
}

TEST(SimulateGnss, ReproducibleFromSeedAndValidated) {
  const ReferenceTrajectory traj = StaticTrajectory(100.0);
  GnssSimOptions o;
  o.gauss_markov_std_ned_m = Vec3::Constant(0.5);
  o.outlier_probability = 0.1;
  const SimulatedGnss a = SimulateGnss(traj, o, {}, 0.0, 42);
  const SimulatedGnss b = SimulateGnss(traj, o, {}, 0.0, 42);
  const SimulatedGnss c = SimulateGnss(traj, o, {}, 0.0, 43);
  ASSERT_EQ(a.fixes.size(), b.fixes.size());
  for (size_t i = 0; i < a.fixes.size(); ++i) EXPECT_EQ(a.fixes[i].llh, b.fixes[i].llh);
  EXPECT_NE(a.fixes[5].llh, c.fixes[5].llh);
  GnssSimOptions bad = o;
  bad.white_std_ned_m.z() = 0.0;
  EXPECT_THROW(SimulateGnss(traj, bad, {}, 0.0, 1), Error);
  bad = o;
  bad.rate_hz = 0.0;
  EXPECT_THROW(SimulateGnss(traj, bad, {}, 0.0, 1), Error);
  bad = o;
  bad.outlier_probability = 1.5;
  EXPECT_THROW(SimulateGnss(traj, bad, {}, 0.0, 1), Error);
}

// Velocity: the error of the written velocity against the true antenna velocity has the
// configured std per axis (over 40000 fixes within 2.5 %, about 7 standard errors) and a mean
// within 5 standard errors of zero; standing still, the antenna's true velocity is zero
// whatever the lever arm (omega_eb^b = 0).
TEST(SimulateGnss, VelocityNoiseHasConfiguredStd) {
  const ReferenceTrajectory traj = StaticTrajectory(2000.0);
  GnssSimOptions o;
  o.rate_hz = 20.0;
  o.lever_arm_b_m = Vec3(2.0, -1.0, -1.5);
  o.velocity_white_std_ned_mps = Vec3(0.02, 0.05, 0.1);
  const SimulatedGnss g = SimulateGnss(traj, o, {}, 1000.0, 77);
  ASSERT_EQ(g.fixes.size(), 40000u);
  ASSERT_EQ(g.true_antenna_v_ned_mps.size(), g.fixes.size());
  ASSERT_EQ(g.velocity_error_ned_mps.size(), g.fixes.size());
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
  for (size_t i = 0; i < g.fixes.size(); ++i) {
    const ins::GnssSample& f = g.fixes[i];
    ASSERT_TRUE(f.has_velocity);
    ASSERT_EQ(f.vel_std_ned_mps, o.velocity_white_std_ned_mps);
    ASSERT_LT(g.true_antenna_v_ned_mps[i].norm(), 1e-9);
    const Vec3 e = f.v_ned_mps - g.true_antenna_v_ned_mps[i];
    ASSERT_LT((e - g.velocity_error_ned_mps[i]).norm(), 1e-12);
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  const double n = static_cast<double>(g.fixes.size());
  for (int a = 0; a < 3; ++a) {
    const double mean = sum[a] / n;
    const double sd = std::sqrt(sum2[a] / n - mean * mean);
    EXPECT_NEAR(sd / o.velocity_white_std_ned_mps[a], 1.0, 0.025) << a;
    EXPECT_LT(std::abs(mean), 5.0 * o.velocity_white_std_ned_mps[a] / std::sqrt(n)) << a;
  }
}

// The true antenna velocity with a large lever arm on a rolled, pitched, turning trajectory
// against the central difference of the true antenna positions (h = 1 ms: the difference's
// error, h^2/6 times the jerk, is below 1e-5 m/s): the lever-arm term R_nb (omega_eb^b x l)
// reaches metres per second here and is matched to 1 mm/s.
TEST(SimulateGnss, VelocityCarriesTheLeverArmTerm) {
  const ReferenceTrajectory traj = ManoeuvringTrajectory();
  GnssSimOptions o;
  o.rate_hz = 5.0;
  o.lever_arm_b_m = Vec3(3.0, -2.0, -1.5);
  o.velocity_white_std_ned_mps = Vec3::Constant(1e-9);
  const double t0 = 500.0;
  const SimulatedGnss g = SimulateGnss(traj, o, {}, t0, 3);
  ASSERT_GT(g.fixes.size(), 50u);
  auto antenna = [&](double t) {
    const ins::NavState s = traj.NavAt(t);
    return earth::GeodeticAddNed(s.llh, s.q_nb * o.lever_arm_b_m);
  };
  const double h = 1e-3;
  double max_lever_term = 0.0;
  size_t checked = 0;
  for (size_t i = 0; i < g.fixes.size(); ++i) {
    const double t = g.fixes[i].t_s - t0;
    if (t - h < 0.0 || t + h > traj.duration_s()) continue;
    const Vec3 v_fd = earth::NedOffset(antenna(t - h), antenna(t + h)) / (2.0 * h);
    const Vec3 v_true = g.true_antenna_v_ned_mps[i];
    ASSERT_LT((v_true - v_fd).norm(), 1e-3) << t;
    ASSERT_LT((g.fixes[i].v_ned_mps - v_true).norm(), 1e-7);
    max_lever_term = std::max(max_lever_term, (v_true - traj.NavAt(t).v_n).norm());
    ++checked;
  }
  EXPECT_GT(checked, 50u);
  EXPECT_GT(max_lever_term, 1.0);  // the lever-arm term matters in this test
}

// Velocity noise comes from a stream of its own: the positions are the same with and
// without it, bit for bit; without it the fixes carry no velocity.
TEST(SimulateGnss, VelocityLeavesThePositionsUnchanged) {
  const ReferenceTrajectory traj = ManoeuvringTrajectory();
  GnssSimOptions o;
  o.rate_hz = 2.0;
  o.lever_arm_b_m = Vec3(0.5, 0.2, -1.2);
  o.gauss_markov_std_ned_m = Vec3::Constant(0.5);
  o.outlier_probability = 0.1;
  o.outlier_magnitude_m = 5.0;
  const SimulatedGnss a = SimulateGnss(traj, o, {{10.0, 20.0}}, 0.0, 42);
  o.velocity_white_std_ned_mps = Vec3(0.05, 0.05, 0.1);
  const SimulatedGnss b = SimulateGnss(traj, o, {{10.0, 20.0}}, 0.0, 42);
  ASSERT_EQ(a.fixes.size(), b.fixes.size());
  EXPECT_TRUE(a.true_antenna_v_ned_mps.empty());
  for (size_t i = 0; i < a.fixes.size(); ++i) {
    EXPECT_FALSE(a.fixes[i].has_velocity);
    EXPECT_TRUE(b.fixes[i].has_velocity);
    EXPECT_EQ(a.fixes[i].t_s, b.fixes[i].t_s);
    EXPECT_EQ(a.fixes[i].llh, b.fixes[i].llh);
    EXPECT_EQ(a.fixes[i].std_ned_m, b.fixes[i].std_ned_m);
  }
  // 0 or > 0 on every axis.
  GnssSimOptions bad = o;
  bad.velocity_white_std_ned_mps = Vec3(0.05, 0.0, 0.05);
  EXPECT_THROW(SimulateGnss(traj, bad, {}, 0.0, 1), Error);
  bad.velocity_white_std_ned_mps = Vec3(0.05, -0.05, 0.05);
  EXPECT_THROW(SimulateGnss(traj, bad, {}, 0.0, 1), Error);
}

}  // namespace
}  // namespace memsgins::sim
