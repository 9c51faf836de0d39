// The innovation likelihood of tune/: the linear model over a recorded KF trace against the
// KF itself, the maximum-likelihood GNSS std on data whose std is known, and the whiteness
// test on series with known autocorrelation.
#include "memsgins/tune/noise_likelihood.h"

#include <gtest/gtest.h>

#include <cmath>

#include "filter/kf_scenario.h"
#include "memsgins/imu/random.h"

namespace memsgins::tune {
namespace {

using filter::kftest::MakeTruth;
using filter::kftest::Motion;
using filter::kftest::ScenarioRun;
using filter::kftest::ScenarioSetup;
using filter::kftest::StartState;
using filter::kftest::Truth;

const Truth& WeaveTruth() {
  static const Truth t = [] {
    Motion m;
    m.rate_hz = 100.0;
    m.duration_s = 300.0;
    m.weave_amp_mps2 = 1.5;
    m.weave_period_s = 25.0;
    m.yaw_rate_rad_s = 0.01;
    return MakeTruth(StartState(), m);
  }();
  return t;
}

// A forward KF run with the trace on; the GNSS series's std scaled by gnss_std_factor and the
// filter's white noise by arw_factor against what the data were made with.
struct Traced {
  ScenarioRun run;
  filter::InnovationTrace trace;
};
Traced RunTraced(std::uint64_t seed, double gnss_std_factor, double arw_factor) {
  ScenarioSetup setup;
  setup.options.store_for_rts = false;
  setup.options.every_imu_epoch = false;
  // No gate: the likelihood sums every epoch (memsgins tune records the same way).
  setup.options.gnss.gating_probability = 0.0;
  Traced t;
  t.run = filter::kftest::RunSeed(WeaveTruth(), setup, seed);
  imu::ImuNoise noise = setup.noise;
  noise.arw *= arw_factor;
  ins::GnssSeries gnss = t.run.gnss;
  for (ins::GnssSample& g : gnss) g.std_ned_m *= gnss_std_factor;
  filter::KfOptions opt = setup.options;
  opt.trace = &t.trace;
  filter::RunForwardKf(t.run.imu, gnss, t.run.init, noise, opt);
  return t;
}

TEST(NoiseLikelihood, ReproducesTheRecordedRunAtUnitMultipliers) {
  const Traced t = RunTraced(1, 1.0, 1.0);
  ASSERT_GT(t.trace.epochs.size(), 250u);
  const LikelihoodEvaluation e = EvaluateLikelihood(t.trace, NoiseMultipliers());
  EXPECT_EQ(e.epochs, static_cast<int>(t.trace.epochs.size()));
  EXPECT_NEAR(e.log_likelihood, t.trace.log_likelihood, 1e-7 * std::abs(t.trace.log_likelihood));
}

// Along the recorded nominal the model is linear; a KF re-run with other noise moves its
// nominal only to second order, so the linear model predicts its likelihood closely.
TEST(NoiseLikelihood, PredictsTheKfRunWithOtherNoise) {
  const Traced base = RunTraced(2, 1.0, 1.0);
  for (const auto& [gnss_factor, arw_factor] :
       {std::pair<double, double>{1.5, 1.0}, {0.7, 1.0}, {1.0, 3.0}, {1.3, 0.5}}) {
    SCOPED_TRACE(testing::Message() << "gnss x" << gnss_factor << " arw x" << arw_factor);
    NoiseMultipliers m;
    m.gnss_variance[0] = Eigen::Vector3d::Constant(gnss_factor * gnss_factor);
    m.imu[filter::kSourceGyroWhite] = arw_factor * arw_factor;
    const double predicted = EvaluateLikelihood(base.trace, m).log_likelihood;
    const double actual = RunTraced(2, gnss_factor, arw_factor).trace.log_likelihood;
    const double change = std::abs(actual - base.trace.log_likelihood);
    EXPECT_NEAR(predicted, actual, 0.02 * change + 0.05);
  }
}

// The data's GNSS noise is 0.5 / 0.5 / 1.0 m; configured 3 times too large or too small, the
// maximum-likelihood factor returns it within 10 % per axis (about 300 epochs, 4 % std) after
// one re-linearisation, as memsgins tune does it (the nominal of a run that trusts the GNSS 3
// times too much follows its noise).
TEST(NoiseLikelihood, RecoversTheGnssStd) {
  for (const double wrong : {3.0, 1.0 / 3.0}) {
    for (std::uint64_t seed = 3; seed <= 4; ++seed) {
      SCOPED_TRACE(testing::Message() << "configured x" << wrong << ", seed " << seed);
      const EstimationResult first = MaximizeLikelihood(RunTraced(seed, wrong, 1.0).trace);
      EXPECT_GT(first.log_likelihood, first.log_likelihood_start);
      // Re-recorded at the first estimate (one factor for the three axes: the run scales all).
      const double f1 = std::sqrt(first.multipliers.gnss_variance[0].mean());
      const Traced t = RunTraced(seed, wrong * f1, 1.0);
      const EstimationResult r = MaximizeLikelihood(t.trace);
      int gnss_axes = 0;
      for (const ParameterEstimate& e : r.estimates) {
        if (!e.parameter.gnss) continue;
        ++gnss_axes;
        const double std_factor = std::sqrt(e.multiplier) * wrong * f1;  // against the truth
        EXPECT_NEAR(std_factor, 1.0, 0.10) << e.parameter.Name();
        EXPECT_GT(e.log_std, 0.0);
        EXPECT_LT(e.log_std, 0.3);
      }
      EXPECT_EQ(gnss_axes, 3);
    }
  }
}

TEST(NoiseLikelihood, FreeParametersFollowTheTrace) {
  const Traced t = RunTraced(5, 1.0, 1.0);
  // Random-constant biases (no driving noise): white noise and the three GNSS axes only.
  const std::vector<FreeParameter> p = FreeParameters(t.trace);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0].source, filter::kSourceGyroWhite);
  EXPECT_EQ(p[1].source, filter::kSourceAccelWhite);
  EXPECT_TRUE(p[2].gnss && p[3].gnss && p[4].gnss);
  EstimationOptions o;
  o.fixed = {p[0], p[1]};
  const EstimationResult r = MaximizeLikelihood(t.trace, o);
  EXPECT_EQ(r.estimates.size(), 3u);
  EXPECT_EQ(r.multipliers.imu[filter::kSourceGyroWhite], 1.0);
}

TEST(Whiteness, WhiteNoisePassesAndAnAutoregressiveSeriesIsCaught) {
  imu::GaussianRng rng(11);
  int rejected_white = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> white(600), ar(600);
    double a = 0.0;
    for (size_t k = 0; k < white.size(); ++k) {
      white[k] = 2.0 * rng.Normal();
      a = 0.6 * a + std::sqrt(1.0 - 0.36) * rng.Normal();  // unit variance, lag-1 0.6
      ar[k] = a;
    }
    const WhitenessTest w = TestWhiteness(white);
    EXPECT_NEAR(w.mean_square, 4.0, 0.6);
    EXPECT_NEAR(w.lag1_autocorrelation, 0.0, 0.15);
    if (w.p_value < 0.01) ++rejected_white;
    const WhitenessTest c = TestWhiteness(ar);
    EXPECT_NEAR(c.lag1_autocorrelation, 0.6, 0.1);
    EXPECT_LT(c.p_value, 1e-6);
    EXPECT_EQ(c.lags, 10);
  }
  EXPECT_LE(rejected_white, 2);  // 1 % false alarms: 0.2 expected in 20 trials
}

}  // namespace
}  // namespace memsgins::tune
