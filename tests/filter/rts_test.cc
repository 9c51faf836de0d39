#include "memsgins/filter/rts.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "filter/kf_scenario.h"
#include "memsgins/error.h"

namespace memsgins::filter {
namespace {

using namespace kftest;  // NOLINT: the scenario helpers

const Truth& OutageTruth() {
  static const Truth truth = [] {
    Motion m;
    m.rate_hz = 100.0;
    m.duration_s = 150.0;
    m.weave_amp_mps2 = 1.0;
    m.weave_period_s = 20.0;
    return MakeTruth(StartState(), m);
  }();
  return truth;
}

ScenarioSetup OutageSetup() {
  ScenarioSetup s;
  const double t0 = OutageTruth().nav.front().t_s;
  s.options.gnss_outages = {{t0 + 70.0, t0 + 100.0}};
  return s;
}

TEST(RtsTest, SmoothedStdNeverAboveForward) {
  const Truth& truth = OutageTruth();
  for (int seed = 0; seed < 3; ++seed) {
    for (double interval : {0.1, 0.0}) {
      ScenarioSetup setup = OutageSetup();
      setup.options.covariance_interval_s = interval;
      const ScenarioRun r = RunSeed(truth, setup, 50 + seed);
      const RtsResult s = RunRts(r.kf);
      ASSERT_EQ(s.trajectory.size(), r.kf.trajectory.size());
      ASSERT_EQ(s.nav_std.size(), r.kf.nav_std.size());
      ASSERT_EQ(s.sensors.size(), r.kf.sensors.size());
      for (size_t k = 0; k < s.nav_std.size(); ++k) {
        const NavStd& a = s.nav_std[k];
        const NavStd& f = r.kf.nav_std[k];
        ASSERT_TRUE((a.pos_ned_m.array() <= f.pos_ned_m.array() * 1.000001f + 1e-7f).all()) << k;
        ASSERT_TRUE((a.vel_ned_mps.array() <= f.vel_ned_mps.array() * 1.000001f + 1e-9f).all())
            << k;
        ASSERT_TRUE((a.att_rad.array() <= f.att_rad.array() * 1.000001f + 1e-10f).all()) << k;
        ASSERT_EQ(s.trajectory[k].t_s, r.kf.trajectory[k].t_s);
      }
      for (size_t k = 0; k < s.sensors.size(); ++k) {
        ASSERT_TRUE((s.sensors[k].std.gyro_bias.array() <=
                     r.kf.sensors[k].std.gyro_bias.array() * (1.0 + 1e-9))
                        .all());
        ASSERT_TRUE((s.sensors[k].std.accel_bias.array() <=
                     r.kf.sensors[k].std.accel_bias.array() * (1.0 + 1e-9))
                        .all());
      }
      // The terminal step is the forward one.
      EXPECT_EQ(s.trajectory.back().llh, r.kf.trajectory.back().llh);
      EXPECT_EQ(s.nav_std.back().pos_ned_m, r.kf.nav_std.back().pos_ned_m);
      // Inside the outage the smoothed std is far below the forward one.
      const size_t mid = EpochAt(r.kf.trajectory, truth.nav.front().t_s + 90.0);
      EXPECT_LT(s.nav_std[mid].pos_ned_m.x(), 0.5 * r.kf.nav_std[mid].pos_ned_m.x());
    }
  }
}

// In a 30 s outage the smoothed error is much lower than the forward one, and the
// smoothed errors are consistent with the smoothed std.
TEST(RtsTest, SmoothedErrorLowerInOutageAndConsistent) {
  const Truth& truth = OutageTruth();
  const ScenarioSetup setup = OutageSetup();
  const double t0 = truth.nav.front().t_s;
  double sse_fwd = 0.0, sse_rts = 0.0, norm2 = 0.0;
  int n = 0, n_norm = 0;
  constexpr int kSeeds = 12;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const ScenarioRun r = RunSeed(truth, setup, 60 + seed);
    const RtsResult s = RunRts(r.kf);
    for (size_t k = 0; k < truth.nav.size(); k += 25) {
      const double t = truth.nav[k].t_s - t0;
      const Vec3 es = earth::NedOffset(s.trajectory[k].llh, truth.nav[k].llh);
      if (t > 70.0 && t < 100.0) {
        const Vec3 ef = earth::NedOffset(r.kf.trajectory[k].llh, truth.nav[k].llh);
        sse_fwd += ef.head<2>().squaredNorm();
        sse_rts += es.head<2>().squaredNorm();
        ++n;
      }
      if (t > 20.0) {
        // Normalized squared errors of all 9 navigation components.
        const Vec3 ev = truth.nav[k].v_n - s.trajectory[k].v_n;
        const Vec3 ea = math::LogQuat(truth.nav[k].q_nb * s.trajectory[k].q_nb.conjugate());
        const NavStd& sd = s.nav_std[k];
        norm2 += es.cwiseQuotient(sd.pos_ned_m.cast<double>()).squaredNorm() +
                 ev.cwiseQuotient(sd.vel_ned_mps.cast<double>()).squaredNorm() +
                 ea.cwiseQuotient(sd.att_rad.cast<double>()).squaredNorm();
        n_norm += 9;
      }
    }
  }
  const double rms_fwd = std::sqrt(sse_fwd / n), rms_rts = std::sqrt(sse_rts / n);
  const double mean_norm2 = norm2 / n_norm;
  std::printf("30 s outage: horizontal RMS forward %.3f m, RTS %.3f m; RTS mean (e/std)^2 %.3f\n",
              rms_fwd, rms_rts, mean_norm2);
  EXPECT_LT(rms_rts, 0.5 * rms_fwd);
  // Correlated over epochs, so only a loose band around 1.
  EXPECT_GT(mean_norm2, 0.5);
  EXPECT_LT(mean_norm2, 1.6);
}

TEST(RtsTest, SmoothedBiasesCloserToTruth) {
  const Truth& truth = OutageTruth();
  const ScenarioSetup setup = OutageSetup();
  double fwd = 0.0, rts = 0.0;
  for (int seed = 0; seed < 6; ++seed) {
    const ScenarioRun r = RunSeed(truth, setup, 80 + seed);
    const RtsResult s = RunRts(r.kf);
    // At one third of the run the forward estimate has not converged; the smoothed one has
    // the whole mission's information.
    const double t = truth.nav.front().t_s + 40.0;
    const SensorRecord& f = SensorAt(r.kf.sensors, t);
    const SensorRecord& m = SensorAt(s.sensors, t);
    fwd += (f.value.accel_bias - r.sensors.accel_bias).squaredNorm();
    rts += (m.value.accel_bias - r.sensors.accel_bias).squaredNorm();
    EXPECT_LE(m.std.accel_bias.z(), f.std.accel_bias.z());
  }
  EXPECT_LT(rts, fwd);
}

TEST(RtsTest, FrozenStatesAndLeverArm) {
  const Truth& truth = OutageTruth();
  ScenarioSetup uncomp = OutageSetup();
  uncomp.options.mode = KfMode::kGnssUncompensated;
  const ScenarioRun a = RunSeed(truth, uncomp, 90);
  const RtsResult sa = RunRts(a.kf);
  for (const ins::NavState& s : sa.trajectory) ASSERT_TRUE(s.llh.allFinite());
  for (const SensorRecord& s : sa.sensors) ASSERT_EQ(s.value.accel_bias, Vec3::Zero());

  ScenarioSetup lever = OutageSetup();
  lever.lever_b = Vec3(0.5, 0.2, -1.0);
  lever.options.estimate_lever_arm = true;
  const ScenarioRun b = RunSeed(truth, lever, 91);
  const RtsResult sb = RunRts(b.kf);
  for (const ins::NavState& s : sb.trajectory) ASSERT_TRUE(s.llh.allFinite());
  EXPECT_EQ(b.kf.state_size, kLeverStates);
}

// A source that only streams, as a file read once.
class StreamOnly final : public imu::ImuSource {
 public:
  explicit StreamOnly(const imu::ImuSeries& s) : inner_(s) {}
  void Rewind() override { inner_.Rewind(); }
  bool Next(imu::ImuSample* s) override { return inner_.Next(s); }
  imu::ImuSpan Span() const override { return inner_.Span(); }

 private:
  imu::ImuSeriesSource inner_;
};

// Output only at the covariance steps (a long mission read as a stream): the KF and RTS
// states there are those of the run that outputs every IMU epoch, bit for bit; nothing else
// is output, and the last epoch is.
TEST(RtsTest, OutputAtTheStepsOnlyEqualsTheFullRunThere) {
  const Truth& truth = OutageTruth();
  ScenarioSetup setup = OutageSetup();
  const ScenarioRun full = RunSeed(truth, setup, 7);
  const RtsResult full_rts = RunRts(full.kf);
  KfOptions opt = setup.options;
  opt.every_imu_epoch = false;
  StreamOnly source(full.imu);
  const KfResult kf = RunForwardKf(source, full.gnss, full.init, setup.noise, opt);
  const RtsResult rts = RunRts(kf);
  ASSERT_EQ(kf.trajectory.size(), kf.rts.Steps());
  ASSERT_LT(kf.trajectory.size(), full.kf.trajectory.size() / 5);
  EXPECT_EQ(kf.trajectory.back().t_s, full.kf.trajectory.back().t_s);
  EXPECT_EQ(kf.sensors.size(), full.kf.sensors.size());
  size_t j = 0;
  for (size_t k = 0; k < kf.trajectory.size(); ++k) {
    while (j < full.kf.trajectory.size() && full.kf.trajectory[j].t_s < kf.trajectory[k].t_s) ++j;
    ASSERT_LT(j, full.kf.trajectory.size());
    ASSERT_EQ(kf.trajectory[k].t_s, full.kf.trajectory[j].t_s);
    ASSERT_EQ(kf.trajectory[k].llh, full.kf.trajectory[j].llh) << k;
    ASSERT_EQ(kf.nav_std[k].pos_ned_m, full.kf.nav_std[j].pos_ned_m) << k;
    ASSERT_EQ(rts.trajectory[k].llh, full_rts.trajectory[j].llh) << k;
    ASSERT_EQ(rts.trajectory[k].q_nb.coeffs(), full_rts.trajectory[j].q_nb.coeffs()) << k;
    ASSERT_EQ(rts.nav_std[k].pos_ned_m, full_rts.nav_std[j].pos_ned_m) << k;
  }
}

TEST(RtsTest, RequiresStoredForwardPass) {
  const Truth& truth = OutageTruth();
  ScenarioSetup setup = OutageSetup();
  setup.options.store_for_rts = false;
  const ScenarioRun r = RunSeed(truth, setup, 1);
  EXPECT_EQ(r.kf.rts.Steps(), 0u);
  EXPECT_THROW(RunRts(r.kf), Error);
}

}  // namespace
}  // namespace memsgins::filter
