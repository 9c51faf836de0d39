#include "memsgins/filter/kf.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "filter/kf_scenario.h"
#include "memsgins/error.h"
#include "memsgins/filter/innovation_trace.h"
#include "memsgins/math/statistics.h"

namespace memsgins::filter {
namespace {

using namespace kftest;  // NOLINT: the scenario helpers

Motion Weave(double duration_s) {
  Motion m;
  m.rate_hz = 100.0;
  m.duration_s = duration_s;
  m.weave_amp_mps2 = 1.0;
  m.weave_period_s = 20.0;
  return m;
}

const Truth& WeaveTruth() {
  static const Truth truth = MakeTruth(StartState(), Weave(150.0));
  return truth;
}

// 15-state error and NEES at step k of run r.
double Nees(const Truth& truth, const ScenarioRun& r, size_t k,
            Eigen::Matrix<double, 15, 1>* e_out) {
  const double t = r.kf.rts.t_s[k];
  const size_t j = EpochAt(r.kf.trajectory, t);
  EXPECT_EQ(r.kf.trajectory[j].t_s, t);
  const Eigen::Matrix<double, 15, 1> e =
      NavSensorError(truth.nav[j], r.kf.trajectory[j], r.sensors, SensorAt(r.kf.sensors, t).value);
  const Eigen::MatrixXd P = StepCovariance(r.kf.rts, k).topLeftCorner(15, 15);
  if (e_out != nullptr) *e_out = e;
  return e.dot(P.ldlt().solve(e));
}

// Over many seeds, with the filter's own model exactly (random-constant biases, white
// sensor and GNSS noise), the NEES of the 15 states (full P) and of the position (3) averaged
// over the seeds must lie inside the chi-square bands: the average over 15 times every 10 s
// inside the two-sided 99.9 % band of chi2(dof M) / M (conservative for an average of
// correlated values), each single time inside the 99.999 % band.
TEST(KfTest, NeesConsistentOverSeeds) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  constexpr int kSeeds = 32;
  constexpr int kTimes = 15;
  double sum[kTimes] = {}, sum_pos[kTimes] = {};
  for (int seed = 0; seed < kSeeds; ++seed) {
    const ScenarioRun r = RunSeed(truth, setup, seed);
    for (int i = 0; i < kTimes; ++i) {
      const size_t k = StepAt(r.kf.rts, truth.nav.front().t_s + 10.0 * (i + 1));
      Eigen::Matrix<double, 15, 1> e;
      sum[i] += Nees(truth, r, k, &e) / kSeeds;
      const Eigen::MatrixXd P = StepCovariance(r.kf.rts, k);
      const Eigen::Matrix3d Pp = P.block<3, 3>(kPos, kPos);
      sum_pos[i] += e.segment<3>(kPos).dot(Pp.ldlt().solve(e.segment<3>(kPos))) / kSeeds;
    }
  }
  auto band = [&](double p, double dof) {
    return math::ChiSquareQuantile(p, dof * kSeeds) / kSeeds;
  };
  double mean = 0.0, mean_pos = 0.0;
  for (int i = 0; i < kTimes; ++i) {
    mean += sum[i] / kTimes;
    mean_pos += sum_pos[i] / kTimes;
    EXPECT_GT(sum[i], band(1e-5, 15.0)) << i;
    EXPECT_LT(sum[i], band(1.0 - 1e-5, 15.0)) << i;
    EXPECT_GT(sum_pos[i], band(1e-5, 3.0)) << i;
    EXPECT_LT(sum_pos[i], band(1.0 - 1e-5, 3.0)) << i;
  }
  std::printf(
      "mean NEES over %d seeds and %d times: 15 states %.2f in [%.2f, %.2f], "
      "position %.2f in [%.2f, %.2f]\n",
      kSeeds, kTimes, mean, band(5e-4, 15.0), band(1.0 - 5e-4, 15.0), mean_pos, band(5e-4, 3.0),
      band(1.0 - 5e-4, 3.0));
  EXPECT_GT(mean, band(5e-4, 15.0));
  EXPECT_LT(mean, band(1.0 - 5e-4, 15.0));
  EXPECT_GT(mean_pos, band(5e-4, 3.0));
  EXPECT_LT(mean_pos, band(1.0 - 5e-4, 3.0));
}

// Stationary with noisy GNSS: the filter converges, the position error is consistent with
// its std over seeds, and the vertical accelerometer bias (against gravity) is found.
TEST(KfTest, StationaryConverges) {
  ins::NavState start = StartState();
  start.v_n.setZero();
  Motion m;
  m.rate_hz = 100.0;
  m.duration_s = 120.0;
  const Truth truth = MakeTruth(start, m);
  ScenarioSetup setup;
  constexpr int kSeeds = 12;
  double nees_pos = 0.0, nees_ba = 0.0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const ScenarioRun r = RunSeed(truth, setup, 400 + seed);
    const size_t j = r.kf.trajectory.size() - 1;
    // Stationary truth: the mechanization of the stationary increments stays put.
    EXPECT_LT(earth::NedOffset(truth.nav.front().llh, truth.nav[j].llh).norm(), 1e-3);
    const Vec3 e = earth::NedOffset(r.kf.trajectory[j].llh, truth.nav[j].llh);
    nees_pos += e.cwiseQuotient(r.kf.nav_std[j].pos_ned_m.cast<double>()).squaredNorm();
    const SensorRecord& s = r.kf.sensors.back();
    const double eb = s.value.accel_bias.z() - r.sensors.accel_bias.z();
    nees_ba += eb * eb / (s.std.accel_bias.z() * s.std.accel_bias.z());
    EXPECT_LT(s.std.accel_bias.z(), 0.1 * setup.noise.accel_bias_std.z());
    EXPECT_LT(r.kf.nav_std[j].pos_ned_m.x(), 0.5);
  }
  const double lo3 = math::ChiSquareQuantile(5e-4, 3.0 * kSeeds) / kSeeds;
  const double hi3 = math::ChiSquareQuantile(1.0 - 5e-4, 3.0 * kSeeds) / kSeeds;
  const double lo1 = math::ChiSquareQuantile(5e-4, 1.0 * kSeeds) / kSeeds;
  const double hi1 = math::ChiSquareQuantile(1.0 - 5e-4, 1.0 * kSeeds) / kSeeds;
  std::printf("stationary: position NEES %.2f in [%.2f, %.2f], accel-z bias %.2f in [%.2f, %.2f]\n",
              nees_pos / kSeeds, lo3, hi3, nees_ba / kSeeds, lo1, hi1);
  EXPECT_GT(nees_pos / kSeeds, lo3);
  EXPECT_LT(nees_pos / kSeeds, hi3);
  EXPECT_GT(nees_ba / kSeeds, lo1);
  EXPECT_LT(nees_ba / kSeeds, hi1);
}

TEST(KfTest, ConvergesAndEstimatesBiases) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  const ScenarioRun r = RunSeed(truth, setup, 101);
  const SensorRecord& last = r.kf.sensors.back();
  const SensorRecord& first = r.kf.sensors.front();
  // The vertical accelerometer bias is well observable: std far below its prior, estimate
  // within 4 sigma of the truth.
  EXPECT_LT(last.std.accel_bias.z(), 0.2 * first.std.accel_bias.z());
  EXPECT_LT(std::abs(last.value.accel_bias.z() - r.sensors.accel_bias.z()),
            4.0 * last.std.accel_bias.z());
  // Horizontal gyro biases through the attitude: std reduced.
  EXPECT_LT(last.std.gyro_bias.x(), 0.8 * first.std.gyro_bias.x());
  // Position within 4 sigma along every axis at every GNSS epoch after the first minute.
  for (const GnssEpochStat& g : r.kf.gnss.epochs) {
    if (g.t_s < truth.nav.front().t_s + 60.0) continue;
    const size_t j = EpochAt(r.kf.trajectory, g.t_s);
    const Vec3 e = earth::NedOffset(r.kf.trajectory[j].llh, truth.nav[j].llh);
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(std::abs(e(a)), 4.0 * r.kf.nav_std[j].pos_ned_m(a)) << g.t_s;
    }
  }
  EXPECT_EQ(r.kf.gnss.used, static_cast<int>(r.gnss.size()));
  EXPECT_EQ(r.kf.gnss.rejected, 0);
  EXPECT_GT(r.kf.gnss.mean_nis, 1.5);
  EXPECT_LT(r.kf.gnss.mean_nis, 4.5);
  // Every epoch has a finite std.
  for (const NavStd& s : r.kf.nav_std) {
    ASSERT_TRUE(s.pos_ned_m.allFinite() && s.pos_ned_m.minCoeff() > 0.0f);
  }
}

TEST(KfTest, GatingRejectsInjectedOutlierAndListsIt) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  ScenarioRun r = RunSeed(truth, setup, 5);
  // Move the fix at epoch 70 by 50 m (north-east-down mix) and rerun.
  ins::GnssSeries gnss = r.gnss;
  const double t_bad = gnss[70].t_s;
  gnss[70].llh = earth::GeodeticAddNed(gnss[70].llh, Vec3(30.0, -40.0, 0.0));
  const KfResult kf = RunForwardKf(r.imu, gnss, r.init, setup.noise, setup.options);
  ASSERT_EQ(kf.gnss.rejected, 1);
  ASSERT_EQ(kf.gnss.rejected_epochs.size(), 1u);
  EXPECT_EQ(kf.gnss.rejected_epochs[0].t_s, t_bad);
  EXPECT_GT(kf.gnss.rejected_epochs[0].nis, kf.gnss.gate_nis);
  EXPECT_GT(kf.gnss.rejected_epochs[0].nis, 1000.0);
  EXPECT_NEAR(kf.gnss.gate_nis, math::ChiSquareQuantile(0.9999, 3.0), 1e-9);
  EXPECT_EQ(kf.gnss.epochs[70].status, GnssStatus::kRejected);
  // The solution is as good as without the outlier.
  const size_t j = EpochAt(kf.trajectory, t_bad + 0.5);
  const Vec3 e = earth::NedOffset(kf.trajectory[j].llh, truth.nav[j].llh);
  const Vec3 e_clean = earth::NedOffset(r.kf.trajectory[j].llh, truth.nav[j].llh);
  EXPECT_LT((e - e_clean).norm(), 0.5);
  // Without the gate the same outlier pulls the solution by metres.
  KfOptions no_gate = setup.options;
  no_gate.gnss.gating_probability = 0.0;
  const KfResult kf_ng = RunForwardKf(r.imu, gnss, r.init, setup.noise, no_gate);
  EXPECT_EQ(kf_ng.gnss.rejected, 0);
  const Vec3 e_ng = earth::NedOffset(kf_ng.trajectory[j].llh, truth.nav[j].llh);
  EXPECT_GT((e_ng - e_clean).norm(), 2.0);
}

TEST(KfTest, ConsecutiveRejectionsForceAnUpdate) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  setup.options.gnss.max_consecutive_rejections = 3;
  const ScenarioRun base = RunSeed(truth, setup, 6);
  // A 100 m step in every fix from epoch 50 on: the first 3 are rejected, then one is
  // forced, after which the filter follows the (shifted) fixes again.
  ins::GnssSeries gnss = base.gnss;
  for (size_t i = 50; i < gnss.size(); ++i) {
    gnss[i].llh = earth::GeodeticAddNed(gnss[i].llh, Vec3(100.0, 0.0, 0.0));
  }
  const KfResult kf = RunForwardKf(base.imu, gnss, base.init, setup.noise, setup.options);
  EXPECT_EQ(kf.gnss.epochs[50].status, GnssStatus::kRejected);
  EXPECT_EQ(kf.gnss.epochs[52].status, GnssStatus::kRejected);
  EXPECT_EQ(kf.gnss.epochs[53].status, GnssStatus::kForced);
  EXPECT_GE(kf.gnss.rejected, 3);
}

TEST(KfTest, RectangularAndTrapezoidalBothWork) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup rect, trap;
  rect.options.discretization = Discretization::kRectangular;
  trap.options.discretization = Discretization::kTrapezoidal;
  const ScenarioRun a = RunSeed(truth, rect, 12);
  const ScenarioRun b = RunSeed(truth, trap, 12);
  const size_t j = a.kf.trajectory.size() - 1;
  for (const ScenarioRun* r : {&a, &b}) {
    const Vec3 e = earth::NedOffset(r->kf.trajectory[j].llh, truth.nav[j].llh);
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(e(i)), 4.0 * r->kf.nav_std[j].pos_ned_m(i));
    EXPECT_EQ(r->kf.gnss.rejected, 0);
  }
  // Same data: the two rules agree to a small fraction of the std.
  double worst_std = 0.0, worst_pos = 0.0;
  for (size_t k = 0; k <= j; k += 50) {
    const Eigen::Vector3f ra = a.kf.nav_std[k].att_rad, rb = b.kf.nav_std[k].att_rad;
    worst_std = std::max(worst_std, double(((ra - rb).cwiseQuotient(rb)).cwiseAbs().maxCoeff()));
    const Vec3 d = earth::NedOffset(a.kf.trajectory[k].llh, b.kf.trajectory[k].llh);
    worst_pos = std::max(worst_pos, d.norm() / b.kf.nav_std[k].pos_ned_m.norm());
  }
  std::printf("rectangular vs trapezoidal: attitude std rel. diff %.2e, position diff / std %.2e\n",
              worst_std, worst_pos);
  EXPECT_LT(worst_std, 0.02);
  EXPECT_LT(worst_pos, 0.05);
}

// Propagating the covariance every 0.1 s instead of at every sample costs no accuracy, on
// the gentle weave and on a hard one (4 m/s^2 lateral, 6 s period, yaw rate up to 0.4 rad/s).
TEST(KfTest, LowerRateCovarianceMatchesEverySample) {
  Motion hard = Weave(150.0);
  hard.weave_amp_mps2 = 4.0;
  hard.weave_period_s = 6.0;
  const Truth hard_truth = MakeTruth(StartState(), hard);
  for (const Truth* truth : {&WeaveTruth(), &hard_truth}) {
    ScenarioSetup every, low;
    every.options.covariance_interval_s = 0.0;
    low.options.covariance_interval_s = 0.1;
    double worst_std[3] = {0, 0, 0}, worst_diff = 0.0;
    double rms_every = 0.0, rms_low = 0.0;
    int n = 0;
    for (int seed = 0; seed < 3; ++seed) {
      const ScenarioRun a = RunSeed(*truth, every, 200 + seed);
      const ScenarioRun b = RunSeed(*truth, low, 200 + seed);
      ASSERT_EQ(a.kf.trajectory.size(), b.kf.trajectory.size());
      for (size_t k = 0; k < a.kf.trajectory.size(); k += 10) {
        const NavStd& sa = a.kf.nav_std[k];
        const NavStd& sb = b.kf.nav_std[k];
        const Eigen::Vector3f* pa[3] = {&sa.pos_ned_m, &sa.vel_ned_mps, &sa.att_rad};
        const Eigen::Vector3f* pb[3] = {&sb.pos_ned_m, &sb.vel_ned_mps, &sb.att_rad};
        for (int g = 0; g < 3; ++g) {
          worst_std[g] =
              std::max(worst_std[g],
                       double(((*pa[g] - *pb[g]).cwiseQuotient(*pa[g])).cwiseAbs().maxCoeff()));
        }
        const Vec3 d = earth::NedOffset(a.kf.trajectory[k].llh, b.kf.trajectory[k].llh);
        worst_diff = std::max(worst_diff, d.norm() / sa.pos_ned_m.cast<double>().norm());
        const Vec3 ea = earth::NedOffset(a.kf.trajectory[k].llh, truth->nav[k].llh);
        const Vec3 eb = earth::NedOffset(b.kf.trajectory[k].llh, truth->nav[k].llh);
        rms_every += ea.squaredNorm();
        rms_low += eb.squaredNorm();
        ++n;
      }
    }
    rms_every = std::sqrt(rms_every / n);
    rms_low = std::sqrt(rms_low / n);
    std::printf(
        "%s: covariance every sample vs every 0.1 s: max rel. std diff pos %.2e vel %.2e att "
        "%.2e; max position diff / std %.2e; position RMS error %.4f vs %.4f m\n",
        truth == &hard_truth ? "hard weave" : "weave", worst_std[0], worst_std[1], worst_std[2],
        worst_diff, rms_every, rms_low);
    for (double w : worst_std) EXPECT_LT(w, 0.03);
    EXPECT_LT(worst_diff, 0.05);
    EXPECT_LT(std::abs(rms_low - rms_every), 0.02 * rms_every);
  }
}

// GNSS epochs between IMU samples split the interval; the result matches the truth at the
// split time as well as on-grid epochs do.
TEST(KfTest, GnssBetweenImuSamplesIsUsedAtItsTime) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  setup.gnss_offset_s = 0.0037;  // 1 Hz at .0037 s, between two 100 Hz samples
  double sum_nis = 0.0;
  int n = 0;
  for (int seed = 0; seed < 6; ++seed) {
    const ScenarioRun r = RunSeed(truth, setup, 300 + seed);
    EXPECT_EQ(r.kf.gnss.used, static_cast<int>(r.gnss.size()));
    sum_nis += r.kf.gnss.mean_nis;
    ++n;
    // The steps include every GNSS time exactly.
    size_t found = 0;
    for (const ins::GnssSample& g : r.gnss) {
      for (double t : r.kf.rts.t_s) found += (t == g.t_s);
    }
    EXPECT_EQ(found, r.gnss.size());
  }
  // The innovations are consistent (mean NIS near 3): a misplaced time tag would inflate it
  // by (v dt / std)^2 ~ (10 m/s * 3.7 ms / 0.5 m)^2 per axis... and more for larger offsets.
  const double mean = sum_nis / n;
  std::printf("off-grid GNSS: mean NIS %.3f\n", mean);
  EXPECT_GT(mean, 2.4);
  EXPECT_LT(mean, 3.6);
}

TEST(KfTest, ZeroGnssStdIsFlooredNotNan) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  setup.gnss_std_ned_m = Vec3(0.02, 0.02, 0.02);
  ScenarioRun r = RunSeed(truth, setup, 7);
  ins::GnssSeries gnss = r.gnss;
  for (ins::GnssSample& g : gnss) g.std_ned_m = Vec3::Zero();
  KfOptions opt = setup.options;
  opt.gnss.min_std_m = 0.02;
  const KfResult kf = RunForwardKf(r.imu, gnss, r.init, setup.noise, opt);
  for (size_t k = 0; k < kf.trajectory.size(); ++k) {
    ASSERT_TRUE(kf.trajectory[k].llh.allFinite());
    ASSERT_TRUE(kf.nav_std[k].pos_ned_m.allFinite());
  }
  // With the floor equal to the true noise the result equals the run with that std.
  const KfResult ref = RunForwardKf(r.imu, r.gnss, r.init, setup.noise, opt);
  const size_t j = kf.trajectory.size() - 1;
  EXPECT_LT(earth::NedOffset(kf.trajectory[j].llh, ref.trajectory[j].llh).norm(), 1e-6);
  EXPECT_EQ(kf.gnss.used, ref.gnss.used);
}

TEST(KfTest, ModesInsOnlyUncompensatedCompensated) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup ins_only, uncomp, comp;
  ins_only.options.mode = KfMode::kInsOnly;
  uncomp.options.mode = KfMode::kGnssUncompensated;
  comp.options.mode = KfMode::kGnssCompensated;
  const ScenarioRun a = RunSeed(truth, ins_only, 21);
  const ScenarioRun b = RunSeed(truth, uncomp, 21);
  const ScenarioRun c = RunSeed(truth, comp, 21);
  // ins_only: no update; the std grows without bound.
  EXPECT_EQ(a.kf.gnss.used, 0);
  for (const GnssEpochStat& g : a.kf.gnss.epochs) EXPECT_EQ(g.status, GnssStatus::kNotUsedMode);
  EXPECT_GT(a.kf.nav_std.back().pos_ned_m.x(), 10.0 * a.kf.nav_std.front().pos_ned_m.x());
  EXPECT_LT(a.kf.rts.p_plus.size(), 1u);
  // uncompensated: the sensor errors stay zero with zero std.
  for (const SensorRecord& s : b.kf.sensors) {
    ASSERT_EQ(s.value.gyro_bias, Vec3::Zero());
    ASSERT_EQ(s.value.accel_bias, Vec3::Zero());
    ASSERT_EQ(s.std.accel_bias, Vec3::Zero());
  }
  EXPECT_GT(b.kf.gnss.used, 100);
  // compensated: the biases are estimated and the solution is better than uncompensated.
  auto rms = [&](const ScenarioRun& r) {
    double s = 0.0;
    for (size_t k = 0; k < r.kf.trajectory.size(); k += 10) {
      s += math::LogQuat(truth.nav[k].q_nb * r.kf.trajectory[k].q_nb.conjugate())
               .head<2>()
               .squaredNorm();
    }
    return std::sqrt(s / (r.kf.trajectory.size() / 10));
  };
  EXPECT_NE(c.kf.sensors.back().value.accel_bias, Vec3::Zero());
  EXPECT_LT(rms(c), rms(b));
  std::printf("level attitude RMS: uncompensated %.3e rad, compensated %.3e rad\n", rms(b), rms(c));
}

TEST(KfTest, OutageWindowEpochsAreNotUsed) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  const double t0 = truth.nav.front().t_s;
  setup.options.gnss_outages = {{t0 + 60.0, t0 + 89.5}};
  const ScenarioRun r = RunSeed(truth, setup, 8);
  int in_outage = 0;
  for (const GnssEpochStat& g : r.kf.gnss.epochs) {
    const bool inside = g.t_s >= t0 + 60.0 && g.t_s <= t0 + 89.5;
    EXPECT_EQ(g.status == GnssStatus::kInOutage, inside) << g.t_s;
    in_outage += inside;
  }
  EXPECT_EQ(in_outage, 30);
  EXPECT_EQ(r.kf.gnss.in_outage, 30);
  // The std grows during the outage.
  const size_t a = EpochAt(r.kf.trajectory, t0 + 60.0), b = EpochAt(r.kf.trajectory, t0 + 89.0);
  EXPECT_GT(r.kf.nav_std[b].pos_ned_m.x(), 3.0 * r.kf.nav_std[a].pos_ned_m.x());
}

TEST(KfTest, LeverArmKnownAndEstimated) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup known;
  known.lever_b = Vec3(0.8, -0.4, -1.5);
  const ScenarioRun a = RunSeed(truth, known, 31);
  const size_t j = a.kf.trajectory.size() - 1;
  const Vec3 e = earth::NedOffset(a.kf.trajectory[j].llh, truth.nav[j].llh);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(e(i)), 4.0 * a.kf.nav_std[j].pos_ned_m(i));

  // Estimated from a 0.5 m-off initial value, with a prior std of 1 m.
  ScenarioSetup est = known;
  est.options.estimate_lever_arm = true;
  ScenarioRun b = RunSeed(truth, est, 31);
  KfInit init = b.init;
  init.sensors.lever_arm_b = known.lever_b + Vec3(0.5, -0.5, 0.5);
  init.sensors_std.lever_arm_b = Vec3::Constant(1.0);
  const KfResult kf = RunForwardKf(b.imu, b.gnss, init, est.noise, est.options);
  EXPECT_EQ(kf.state_size, kLeverStates);
  const SensorRecord& last = kf.sensors.back();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(last.std.lever_arm_b(i), 1.0);
    EXPECT_LT(std::abs(last.value.lever_arm_b(i) - known.lever_b(i)),
              4.0 * last.std.lever_arm_b(i) + 1e-3)
        << i;
  }
}

// GNSS velocity of a 2.3 m lever arm on a weaving drive turning at 0.15 rad/s: (nearly) every
// velocity is used, its mean NIS is in the chi-square band (the lever-arm term w x l, about
// 0.27 m/s here, is right: left out, it would be 5 sigma of the 5 cm/s std), and the velocity
// error falls against positions only.
TEST(KfTest, GnssVelocityWithLeverArmIsConsistent) {
  static const Truth truth = [] {
    Motion m = Weave(150.0);
    m.yaw_rate_rad_s = 0.15;
    return MakeTruth(StartState(), m);
  }();
  ScenarioSetup setup;
  setup.lever_b = Vec3(1.5, -1.0, -1.5);
  constexpr int kSeeds = 4;
  const Vec3 vel_std = Vec3::Constant(0.05);
  double nis_sum = 0.0, sq_pos_only = 0.0, sq_with_vel = 0.0;
  int used = 0, epochs = 0, lever_term_big = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    ScenarioRun r = RunSeed(truth, setup, 70 + seed);
    imu::GaussianRng rng(imu::MixSeed(seed, 71));
    ins::GnssSeries with_vel = r.gnss;
    AddGnssVelocity(truth, vel_std, setup.lever_b, rng, &with_vel);
    const KfResult kf = RunForwardKf(r.imu, with_vel, r.init, setup.noise, setup.options);
    EXPECT_LE(kf.gnss.velocity_rejected, 1);  // the 0.9999 gate, 150 epochs
    used += kf.gnss.velocity_used;
    nis_sum += kf.gnss.velocity_mean_nis * kf.gnss.velocity_used;
    for (size_t j = truth.nav.size() / 2; j < truth.nav.size(); j += 50) {
      sq_pos_only += (r.kf.trajectory[j].v_n - truth.nav[j].v_n).squaredNorm();
      sq_with_vel += (kf.trajectory[j].v_n - truth.nav[j].v_n).squaredNorm();
      ++epochs;
    }
    for (const ins::GnssSample& g : with_vel) {
      const size_t j = EpochAt(truth.nav, g.t_s);
      if ((g.v_ned_mps - truth.nav[j].v_n).norm() > 0.15) ++lever_term_big;
    }
  }
  EXPECT_GE(used, kSeeds * 150 - 4);  // not the first fix: before the first record, no rate
  EXPECT_GT(lever_term_big, used / 2);  // the w x l term matters in this test
  const double mean_nis = nis_sum / used;
  EXPECT_GT(mean_nis, math::ChiSquareQuantile(5e-4, 3.0 * used) / used);
  EXPECT_LT(mean_nis, math::ChiSquareQuantile(1.0 - 5e-4, 3.0 * used) / used);
  EXPECT_LT(std::sqrt(sq_with_vel / epochs), 0.7 * std::sqrt(sq_pos_only / epochs));
}

// An innovation trace holds positions only: velocity in the fixes with use_velocity throws.
TEST(KfTest, TraceRefusesGnssVelocity) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  ScenarioRun r = RunSeed(truth, setup, 5);
  imu::GaussianRng rng(imu::MixSeed(5, 71));
  AddGnssVelocity(truth, Vec3::Constant(0.05), setup.lever_b, rng, &r.gnss);
  InnovationTrace trace;
  KfOptions o = setup.options;
  o.trace = &trace;
  EXPECT_THROW(RunForwardKf(r.imu, r.gnss, r.init, setup.noise, o), Error);
  o.gnss.use_velocity = false;
  EXPECT_NO_THROW(RunForwardKf(r.imu, r.gnss, r.init, setup.noise, o));
}

TEST(KfTest, ScaleFactorStatesRun) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup s;
  s.options.estimate_scale_factors = true;
  s.noise.gyro_scale_std = Vec3::Constant(1e-3);
  s.noise.accel_scale_std = Vec3::Constant(1e-3);
  const ScenarioRun r = RunSeed(truth, s, 41);
  EXPECT_EQ(r.kf.state_size, kScaleStates);
  // The vertical accelerometer scale factor sees 1 g: observable, std shrinks.
  EXPECT_LT(r.kf.sensors.back().std.accel_scale.z(), 0.5e-3);
  const size_t j = r.kf.trajectory.size() - 1;
  const Vec3 e = earth::NedOffset(r.kf.trajectory[j].llh, truth.nav[j].llh);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(e(i)), 4.0 * r.kf.nav_std[j].pos_ned_m(i));
}

TEST(KfTest, BadInputThrowsAndBadFixesAreSkipped) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  ScenarioRun r = RunSeed(truth, setup, 2);
  {
    imu::ImuSeries bad = r.imu;
    bad[500].t_s = bad[499].t_s;
    EXPECT_THROW(RunForwardKf(bad, r.gnss, r.init, setup.noise, setup.options), Error);
  }
  {
    ins::GnssSeries bad = r.gnss;
    std::swap(bad[3], bad[4]);
    EXPECT_THROW(RunForwardKf(r.imu, bad, r.init, setup.noise, setup.options), Error);
  }
  {
    KfInit bad = r.init;
    bad.nav.v_n.x() = std::nan("");
    EXPECT_THROW(RunForwardKf(r.imu, r.gnss, bad, setup.noise, setup.options), Error);
  }
  EXPECT_THROW(RunForwardKf({}, r.gnss, r.init, setup.noise, setup.options), Error);
  {
    KfOptions bad = setup.options;
    bad.gnss.min_std_m = 0.0;
    EXPECT_THROW(RunForwardKf(r.imu, r.gnss, r.init, setup.noise, bad), Error);
  }
  {
    imu::ImuNoise bad = setup.noise;
    bad.corr_time_s = -1.0;
    EXPECT_THROW(RunForwardKf(r.imu, r.gnss, r.init, bad, setup.options), Error);
  }
  {
    ins::GnssSeries gnss = r.gnss;
    gnss[10].std_ned_m.x() = std::nan("");
    gnss[11].llh.z() = std::numeric_limits<double>::infinity();
    const KfResult kf = RunForwardKf(r.imu, gnss, r.init, setup.noise, setup.options);
    EXPECT_EQ(kf.gnss.invalid, 2);
    EXPECT_EQ(kf.gnss.epochs[10].status, GnssStatus::kInvalid);
    EXPECT_TRUE(kf.trajectory.back().llh.allFinite());
  }
}

TEST(KfTest, GnssOutsideTheImuSpanIsCounted) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  ScenarioRun r = RunSeed(truth, setup, 3);
  ins::GnssSeries gnss = r.gnss;
  ins::GnssSample before = gnss.front(), after = gnss.back();
  before.t_s -= 5.0;
  after.t_s += 5.0;
  gnss.insert(gnss.begin(), before);
  gnss.push_back(after);
  const KfResult kf = RunForwardKf(r.imu, gnss, r.init, setup.noise, setup.options);
  EXPECT_EQ(kf.gnss.outside_span, 2);
  EXPECT_EQ(kf.gnss.epochs.size(), gnss.size());
  EXPECT_EQ(kf.gnss.epochs.front().status, GnssStatus::kOutsideSpan);
}

// Memory of the RTS storage: per step (PhiStride + TriStride) doubles plus P+ and feedback
// at updates; one hour at 200 Hz with 1 Hz GNSS and 0.1 s covariance steps.
TEST(KfTest, RtsStorageIsCompact) {
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  const ScenarioRun r = RunSeed(truth, setup, 4);
  const RtsStorage& s = r.kf.rts;
  EXPECT_EQ(s.PhiStride(), 9 * 15 + 6);
  EXPECT_EQ(s.TriStride(), 120);
  const double seconds = truth.nav.back().t_s - truth.nav.front().t_s;
  const double bytes_per_hour = static_cast<double>(s.Bytes()) / seconds * 3600.0;
  std::printf("RTS storage: %zu steps, %.1f MB for %.0f s -> %.0f MB per hour (15 states)\n",
              s.Steps(), s.Bytes() / 1e6, seconds, bytes_per_hour / 1e6);
  EXPECT_LT(bytes_per_hour, 200e6);
  EXPECT_EQ(s.Steps(), r.kf.sensors.size());
  EXPECT_EQ(s.epoch_end.back(), r.kf.trajectory.size());
}

}  // namespace
}  // namespace memsgins::filter

namespace memsgins::filter {
namespace {

using namespace kftest;  // NOLINT

// Gauss-Markov in-run biases simulated by imu::ImuCorruptor (the simulator's error model)
// with the same sigma and tau the filter is given: the 15-state NEES stays consistent, so
// the Q of the sensor-error states and the decay of their estimates match the model.
TEST(KfTest, GaussMarkovBiasesFromTheImuModelAreConsistent) {
  Motion m = Weave(150.0);
  const Truth truth = MakeTruth(StartState(), m);
  imu::ImuErrorModel model;
  model.name = "test";
  model.gyro.white_noise = MemsNoise().arw;
  model.accel.white_noise = MemsNoise().vrw;
  model.gyro.bias_instability = Vec3::Constant(20.0 * math::kDegToRad / 3600.0);
  model.accel.bias_instability = Vec3::Constant(5e-3);
  model.gyro.bias_corr_time_s = 100.0;
  model.accel.bias_corr_time_s = 100.0;
  const imu::ImuNoise noise = imu::NoiseFromModel(model);
  ASSERT_EQ(noise.corr_time_s, 100.0);
  ScenarioSetup setup;
  setup.noise = noise;
  constexpr int kSeeds = 24;
  const double eval_t[] = {50.0, 100.0, 150.0};
  double sum = 0.0;
  int count = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    imu::ImuCorruptor corruptor(model, 1000 + seed, 0.01);
    imu::ImuSeries raw(truth.imu.size());
    std::vector<SensorTruth> errors(truth.imu.size());
    for (size_t k = 0; k < truth.imu.size(); ++k) {
      raw[k] = corruptor.Apply(truth.imu[k]);
      const imu::TrueErrors e = corruptor.CurrentErrors();
      errors[k].gyro_bias = e.gyro.bias;
      errors[k].accel_bias = e.accel.bias;
    }
    imu::GaussianRng rng(imu::MixSeed(seed, 99));
    const ins::GnssSeries gnss = MakeGnss(truth, 1.0, 0.0, setup.gnss_std_ned_m, Vec3::Zero(), rng);
    const KfInit init = DrawInit(truth.nav.front(), noise, rng);
    const KfResult kf = RunForwardKf(raw, gnss, init, noise, setup.options);
    for (double t : eval_t) {
      const size_t k = StepAt(kf.rts, truth.nav.front().t_s + t);
      const size_t j = EpochAt(kf.trajectory, kf.rts.t_s[k]);
      // The corruptor holds the bias of interval j over (t_{j-1}, t_j].
      const Eigen::Matrix<double, 15, 1> e = NavSensorError(
          truth.nav[j], kf.trajectory[j], errors[j], SensorAt(kf.sensors, kf.rts.t_s[k]).value);
      const Eigen::MatrixXd P = StepCovariance(kf.rts, k).topLeftCorner(15, 15);
      sum += e.dot(P.ldlt().solve(e));
      ++count;
    }
  }
  const double mean = sum / count;
  const double lo = math::ChiSquareQuantile(5e-4, 15.0 * kSeeds) / kSeeds;
  const double hi = math::ChiSquareQuantile(1.0 - 5e-4, 15.0 * kSeeds) / kSeeds;
  std::printf("Gauss-Markov biases (tau 100 s): mean NEES(15) %.2f in [%.2f, %.2f]\n", mean, lo,
              hi);
  EXPECT_GT(mean, lo);
  EXPECT_LT(mean, hi);
}

}  // namespace
}  // namespace memsgins::filter

namespace memsgins::filter {
namespace {

using namespace kftest;  // NOLINT

// A sensor error = turn-on constant + in-run Gauss-Markov part (the simulator's model: a
// turn-on bias of ten instabilities, tau = 300 s, twice the run). With the initial std
// covering both, only the in-run share w = sigma^2 / sigma_0^2 reverts (error_state.h), and
// the 15-state NEES over seeds is inside the chi-square band. Decaying the whole estimate
// with 1 / tau would pull the turn-on bias towards zero by ~ 10 sigma t / tau.
TEST(KfTest, TurnOnPlusInRunBiasesAreConsistent) {
  const Truth& truth = WeaveTruth();
  imu::ImuErrorModel model;
  model.name = "test";
  model.gyro.white_noise = MemsNoise().arw;
  model.accel.white_noise = MemsNoise().vrw;
  const Vec3 gyro_gm = Vec3::Constant(2.0 * math::kDegToRad / 3600.0);  // 2 deg/h
  const Vec3 accel_gm = Vec3::Constant(5e-4);
  model.gyro.bias_instability = gyro_gm;
  model.accel.bias_instability = accel_gm;
  model.gyro.bias_corr_time_s = 300.0;
  model.accel.bias_corr_time_s = 300.0;
  const imu::ImuNoise noise = imu::NoiseFromModel(model);
  ScenarioSetup setup;
  setup.noise = noise;
  constexpr int kSeeds = 24;
  const double eval_t[] = {50.0, 100.0, 150.0};
  double sum = 0.0;
  int count = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    imu::GaussianRng rng(imu::MixSeed(seed, 77));
    imu::ImuErrorModel m = model;
    m.gyro.bias = 10.0 * gyro_gm.cwiseProduct(Normal3(rng));
    m.accel.bias = 10.0 * accel_gm.cwiseProduct(Normal3(rng));
    imu::ImuCorruptor corruptor(m, 3000 + seed, 0.01);
    imu::ImuSeries raw(truth.imu.size());
    std::vector<SensorTruth> errors(truth.imu.size());
    for (size_t k = 0; k < truth.imu.size(); ++k) {
      raw[k] = corruptor.Apply(truth.imu[k]);
      const imu::TrueErrors e = corruptor.CurrentErrors();
      errors[k].gyro_bias = e.gyro.bias;
      errors[k].accel_bias = e.accel.bias;
    }
    const ins::GnssSeries gnss = MakeGnss(truth, 1.0, 0.0, setup.gnss_std_ned_m, Vec3::Zero(), rng);
    KfInit init = DrawInit(truth.nav.front(), noise, rng);
    init.sensors_std.gyro_bias = std::sqrt(101.0) * gyro_gm;
    init.sensors_std.accel_bias = std::sqrt(101.0) * accel_gm;
    const KfResult kf = RunForwardKf(raw, gnss, init, noise, setup.options);
    for (double t : eval_t) {
      const size_t k = StepAt(kf.rts, truth.nav.front().t_s + t);
      const size_t j = EpochAt(kf.trajectory, kf.rts.t_s[k]);
      const Eigen::Matrix<double, 15, 1> e = NavSensorError(
          truth.nav[j], kf.trajectory[j], errors[j], SensorAt(kf.sensors, kf.rts.t_s[k]).value);
      const Eigen::MatrixXd P = StepCovariance(kf.rts, k).topLeftCorner(15, 15);
      sum += e.dot(P.ldlt().solve(e));
      ++count;
    }
  }
  const double mean = sum / count;
  const double lo = math::ChiSquareQuantile(5e-4, 15.0 * kSeeds) / kSeeds;
  const double hi = math::ChiSquareQuantile(1.0 - 5e-4, 15.0 * kSeeds) / kSeeds;
  std::printf("turn-on + Gauss-Markov biases: mean NEES(15) %.2f in [%.2f, %.2f]\n", mean, lo, hi);
  EXPECT_GT(mean, lo);
  EXPECT_LT(mean, hi);
}

// Without updates the estimate follows the mean of the model in closed form:
// b(t) = b(0) exp(-w t / tau), w = sigma^2 / max(sigma_0^2, sigma^2) per axis (Phi = 1 + d +
// d^2 / 2 per step: a relative error of ~ n d^3 / 6, 3e-8 here).
TEST(KfTest, SensorErrorMeanRevertsWithTheInRunShare) {
  EXPECT_EQ(imu::RevertingShare(Vec3(1.0, 2.0, 0.0), Vec3(2.0, 1.0, 3.0)), Vec3(0.25, 1.0, 0.0));
  const Truth& truth = WeaveTruth();
  ScenarioSetup setup;
  setup.noise.corr_time_s = 200.0;
  setup.noise.gyro_bias_std = Vec3::Constant(1e-4);
  setup.noise.accel_bias_std = Vec3::Constant(1e-3);
  setup.options.mode = KfMode::kInsOnly;
  imu::GaussianRng rng(5);
  KfInit init = DrawInit(truth.nav.front(), setup.noise, rng);
  init.sensors.gyro_bias = Vec3(1e-3, -2e-3, 5e-4);
  init.sensors.accel_bias = Vec3(0.01, 0.02, -0.03);
  init.sensors_std.gyro_bias = Vec3(1e-4, 2e-4, 1e-3);   // w = 1, 1/4, 1/100
  init.sensors_std.accel_bias = Vec3(5e-4, 3e-3, 1e-3);  // w = 1, 1/9, 1
  const KfResult kf = RunForwardKf(truth.imu, {}, init, setup.noise, setup.options);
  const Vec3 wg(1.0, 0.25, 0.01), wa(1.0, 1.0 / 9.0, 1.0);
  const SensorRecord& last = kf.sensors.back();
  const double t = last.t_s - kf.sensors.front().t_s;
  ASSERT_NEAR(t, 150.0, 1e-6);
  for (int a = 0; a < 3; ++a) {
    const double g = init.sensors.gyro_bias(a) * std::exp(-wg(a) * t / 200.0);
    const double f = init.sensors.accel_bias(a) * std::exp(-wa(a) * t / 200.0);
    EXPECT_NEAR(last.value.gyro_bias(a), g, 1e-6 * std::abs(g)) << a;
    EXPECT_NEAR(last.value.accel_bias(a), f, 1e-6 * std::abs(f)) << a;
  }
}

}  // namespace
}  // namespace memsgins::filter
