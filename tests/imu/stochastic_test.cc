// The stochastic part of the error model: the Gauss-Markov / random-walk discretisation
// helpers in closed form, and the statistics of what ImuCorruptor draws.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "memsgins/error.h"
#include "memsgins/imu/error_model.h"
#include "memsgins/imu/units.h"

namespace memsgins::imu {
namespace {

ImuSample Zero(double t) {
  ImuSample s;
  s.t_s = t;
  return s;
}

struct Moments {
  double mean = 0.0, std = 0.0, lag1 = 0.0;
};

Moments MomentsOf(const std::vector<double>& x) {
  Moments m;
  const double n = static_cast<double>(x.size());
  for (double v : x) m.mean += v;
  m.mean /= n;
  double var = 0.0, cov = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    var += (x[i] - m.mean) * (x[i] - m.mean);
    if (i > 0) cov += (x[i] - m.mean) * (x[i - 1] - m.mean);
  }
  m.std = std::sqrt(var / (n - 1.0));
  m.lag1 = cov / var;
  return m;
}

TEST(GaussMarkov, ClosedForms) {
  const double sigma = 2e-5, tau = 300.0, dt = 0.01;
  EXPECT_DOUBLE_EQ(GaussMarkovPhi(dt, tau), std::exp(-dt / tau));
  EXPECT_DOUBLE_EQ(GaussMarkovDrivingDensity(sigma, tau), 2.0 * sigma * sigma / tau);
  EXPECT_NEAR(GaussMarkovDiscreteVariance(sigma, tau, dt),
              sigma * sigma * (1.0 - std::exp(-2.0 * dt / tau)),
              1e-10 * GaussMarkovDiscreteVariance(sigma, tau, dt));
  // dt << tau: the discrete variance tends to q dt (1 - dt / tau), with full precision.
  const double tiny = 1e-9;
  const double q = GaussMarkovDrivingDensity(sigma, tau);
  EXPECT_NEAR(GaussMarkovDiscreteVariance(sigma, tau, tiny), q * tiny * (1.0 - tiny / tau),
              1e-14 * q * tiny);
  // tau = infinity: a random constant.
  EXPECT_EQ(GaussMarkovPhi(dt, kInfinity), 1.0);
  EXPECT_EQ(GaussMarkovDrivingDensity(sigma, kInfinity), 0.0);
  EXPECT_EQ(GaussMarkovDiscreteVariance(sigma, kInfinity, dt), 0.0);
  EXPECT_DOUBLE_EQ(RandomWalkDiscreteVariance(3e-4, 0.5), 9e-8 * 0.5);
  const Vec3 v = GaussMarkovDiscreteVariance(Vec3(1.0, 2.0, 3.0), tau, dt);
  EXPECT_DOUBLE_EQ(v.z(), GaussMarkovDiscreteVariance(3.0, tau, dt));
  EXPECT_THROW(GaussMarkovPhi(-1.0, tau), Error);
  EXPECT_THROW(GaussMarkovPhi(dt, 0.0), Error);
  EXPECT_THROW(GaussMarkovDiscreteVariance(-1.0, tau, dt), Error);
  EXPECT_THROW(GaussMarkovDrivingDensity(sigma, NAN), Error);
  EXPECT_THROW(RandomWalkDiscreteVariance(1.0, NAN), Error);
}

TEST(GaussMarkov, DiscretisationComposesOverRandomIntervals) {
  // Exact discretisation: stepping dt1 then dt2 equals one step of dt1 + dt2, i.e.
  //   phi(dt1 + dt2) = phi(dt1) phi(dt2),  V(dt1 + dt2) = phi(dt2)^2 V(dt1) + V(dt2),
  // and V(dt) = integral_0^dt q exp(-2 s / tau) ds (Simpson's rule here).
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> log_u(-3.0, 3.0);
  for (int trial = 0; trial < 500; ++trial) {
    const double sigma = std::pow(10.0, log_u(rng)), tau = std::pow(10.0, log_u(rng));
    const double dt1 = std::pow(10.0, log_u(rng)), dt2 = std::pow(10.0, log_u(rng));
    const double v12 = GaussMarkovDiscreteVariance(sigma, tau, dt1 + dt2);
    const double p2 = GaussMarkovPhi(dt2, tau);
    EXPECT_NEAR(GaussMarkovPhi(dt1 + dt2, tau), GaussMarkovPhi(dt1, tau) * p2, 1e-14);
    EXPECT_NEAR(v12,
                p2 * p2 * GaussMarkovDiscreteVariance(sigma, tau, dt1) +
                    GaussMarkovDiscreteVariance(sigma, tau, dt2),
                1e-13 * v12);
    if (dt1 / tau > 20.0) continue;  // Simpson below needs a resolved exponential
    const double q = GaussMarkovDrivingDensity(sigma, tau);
    const int n = 2000;
    const double h = dt1 / n;
    double integral = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      integral += w * q * std::exp(-2.0 * i * h / tau);
    }
    integral *= h / 3.0;
    const double v1 = GaussMarkovDiscreteVariance(sigma, tau, dt1);
    EXPECT_NEAR(v1, integral, 1e-7 * v1);
  }
}

// The estimators' bias model: the plain Gauss-Markov step where the prior std does not exceed
// sigma; the stationary variance max(sigma_0^2, sigma^2) kept step after step; two steps
// compose into one; no prior gives the random-walk limit q dt.
TEST(BiasModel, TransitionClosedFormsAndStationarity) {
  const double tau = 3600.0, dt = 7.5;
  const Vec3 sigma(1e-5, 2e-5, 0.0), k(1e-7, 0.0, 3e-7);
  // sigma_0 <= sigma: w = 1, the Gauss-Markov step plus the random walk.
  const BiasTransition plain = BiasStepTransition(sigma, Vec3(5e-6, 2e-5, 1.0), k, tau, dt);
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(plain.phi(a), GaussMarkovPhi(dt, tau), 1e-15);
    EXPECT_NEAR(plain.variance(a),
                GaussMarkovDiscreteVariance(sigma(a), tau, dt) +
                    RandomWalkDiscreteVariance(k(a), dt),
                1e-12 * plain.variance(a));
  }
  EXPECT_EQ(plain.phi(2), 1.0);  // sigma = 0: nothing reverts
  EXPECT_NEAR(plain.variance(2), k(2) * k(2) * dt, 1e-30);
  // sigma_0 = 5 sigma: w = 1/25, and the variance max(sigma_0^2, sigma^2) is stationary.
  const Vec3 sigma0 = 5.0 * sigma;
  const Vec3 none = Vec3::Zero();
  const BiasTransition big = BiasStepTransition(sigma, sigma0, none, tau, dt);
  EXPECT_NEAR(big.phi(0), std::exp(-dt / (25.0 * tau)), 1e-15);
  for (int a = 0; a < 2; ++a) {
    double var = sigma0(a) * sigma0(a);
    for (int step = 0; step < 2000; ++step) var = big.phi(a) * big.phi(a) * var + big.variance(a);
    EXPECT_NEAR(var, sigma0(a) * sigma0(a), 1e-9 * var);
  }
  // Composition: (dt1, dt2) equals dt1 + dt2 (exact for the first-order part; the random walk
  // added beside it is not, so leave it out here).
  const BiasTransition t1 = BiasStepTransition(sigma, sigma0, none, tau, 2.0);
  const BiasTransition t2 = BiasStepTransition(sigma, sigma0, none, tau, 5.5);
  const BiasTransition t12 = BiasStepTransition(sigma, sigma0, none, tau, 7.5);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(t1.phi(a) * t2.phi(a), t12.phi(a), 1e-15);
    EXPECT_NEAR(t2.phi(a) * t2.phi(a) * t1.variance(a) + t2.variance(a), t12.variance(a),
                1e-12 * t12.variance(a) + 1e-40);
  }
  // No prior (sigma_0 = infinity): w = 0, a random walk of density q = 2 sigma^2 / tau.
  const double inf = std::numeric_limits<double>::infinity();
  const BiasTransition rw = BiasStepTransition(sigma, Vec3::Constant(inf), k, tau, dt);
  EXPECT_EQ(rw.phi(0), 1.0);
  EXPECT_NEAR(rw.variance(0), 2.0 * sigma(0) * sigma(0) / tau * dt + k(0) * k(0) * dt, 1e-25);
  // tau = infinity: a random constant, only the random walk moves it.
  const BiasTransition constant = BiasStepTransition(sigma, sigma0, k, inf, dt);
  EXPECT_EQ(constant.phi(0), 1.0);
  EXPECT_NEAR(constant.variance(0), k(0) * k(0) * dt, 1e-30);
  EXPECT_THROW(BiasStepTransition(sigma, sigma0, k, tau, -1.0), Error);
}

TEST(Corruptor, WhiteNoiseIncrementStdIsDensityTimesSqrtDt) {
  ImuErrorModel model;
  model.gyro.white_noise = Vec3(DegPerSqrtHourToRadPerSqrtS(0.15), DegPerSqrtHourToRadPerSqrtS(0.3),
                                DegPerSqrtHourToRadPerSqrtS(1.0));
  model.accel.white_noise = Vec3::Constant(MpsPerSqrtHourToMpsPerSqrtS(0.05));
  const double dt = 0.005;
  const int n = 200000;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    ImuCorruptor corruptor(model, seed, dt);
    std::vector<std::vector<double>> g(3), a(3);
    for (int k = 0; k < n; ++k) {
      const ImuSample raw = corruptor.Apply(Zero(k * dt));
      for (int i = 0; i < 3; ++i) {
        g[i].push_back(raw.dtheta_rad[i]);
        a[i].push_back(raw.dv_mps[i]);
      }
    }
    for (int i = 0; i < 3; ++i) {
      const Moments mg = MomentsOf(g[i]), ma = MomentsOf(a[i]);
      const double sg = model.gyro.white_noise[i] * std::sqrt(dt);
      const double sa = model.accel.white_noise[i] * std::sqrt(dt);
      // The std of a sample std over n draws is std / sqrt(2n) = 0.16 %; 3 % is the brief.
      EXPECT_NEAR(mg.std / sg, 1.0, 0.03);
      EXPECT_NEAR(ma.std / sa, 1.0, 0.03);
      EXPECT_NEAR(mg.mean / sg, 0.0, 5.0 / std::sqrt(n));
      EXPECT_NEAR(mg.lag1, 0.0, 5.0 / std::sqrt(n));
      EXPECT_NEAR(ma.lag1, 0.0, 5.0 / std::sqrt(n));
    }
    // Axes are independent.
    double c = 0.0;
    for (int k = 0; k < n; ++k) c += g[0][k] * g[2][k];
    c /= n * model.gyro.white_noise[0] * model.gyro.white_noise[2] * dt;
    EXPECT_NEAR(c, 0.0, 5.0 / std::sqrt(n));
  }
}

TEST(Corruptor, GaussMarkovBiasStationaryStdAndLag1Autocorrelation) {
  // Static input, GM bias only: the increment is b_k dt, so b_k = dtheta / dt.
  const double dt = 0.01, tau = 0.05;  // phi = exp(-0.2) = 0.8187
  ImuErrorModel model;
  model.gyro.bias_instability = Vec3::Constant(DegPerHourToRadPerS(10.0));
  model.gyro.bias_corr_time_s = tau;
  model.accel.bias_instability = Vec3::Constant(UgToMps2(50.0));
  model.accel.bias_corr_time_s = tau;
  const int n = 200000;
  const double phi = std::exp(-dt / tau);
  for (std::uint64_t seed : {4u, 5u, 6u}) {
    ImuCorruptor corruptor(model, seed, dt);
    std::vector<double> bg, ba;
    for (int k = 0; k < n; ++k) {
      const ImuSample raw = corruptor.Apply(Zero(k * dt));
      bg.push_back(raw.dtheta_rad.y() / dt);
      ba.push_back(raw.dv_mps.z() / dt);
    }
    for (const auto& [b, sigma] :
         {std::pair<const std::vector<double>&, double>{bg, model.gyro.bias_instability.y()},
          std::pair<const std::vector<double>&, double>{ba, model.accel.bias_instability.z()}}) {
      const Moments m = MomentsOf(b);
      // Effective sample size n (1 - phi) / (1 + phi) = 20000: std of the std ~0.5 %,
      // std of the lag-1 estimate ~sqrt((1 - phi^2) / n) = 0.0013.
      EXPECT_NEAR(m.std / sigma, 1.0, 0.03);
      EXPECT_NEAR(m.lag1, phi, 0.01);
    }
  }
}

TEST(Corruptor, GaussMarkovWithIrregularIntervalsHasUnitInnovations) {
  // With random intervals, z_k = (b_k - phi_k b_{k-1}) / sqrt(V_k) must be N(0, 1) and
  // uncorrelated: only the exact discretisation gives that.
  const double tau = 0.2;
  ImuErrorModel model;
  model.gyro.bias_instability = Vec3::Constant(1e-4);
  model.gyro.bias_corr_time_s = tau;
  ImuCorruptor corruptor(model, 8, 0.01);
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> udt(0.001, 0.5);
  double t = 0.0, b_prev = 0.0;
  std::vector<double> z;
  for (int k = 0; k < 100000; ++k) {
    const double dt = k == 0 ? 0.01 : udt(rng);
    t += dt;
    const ImuSample raw = corruptor.Apply(Zero(t));
    const double b = raw.dtheta_rad.x() / dt;
    if (k > 0) {
      z.push_back((b - GaussMarkovPhi(dt, tau) * b_prev) /
                  std::sqrt(GaussMarkovDiscreteVariance(1e-4, tau, dt)));
    }
    b_prev = b;
  }
  const Moments m = MomentsOf(z);
  EXPECT_NEAR(m.std, 1.0, 0.015);
  EXPECT_NEAR(m.mean, 0.0, 0.015);
  EXPECT_NEAR(m.lag1, 0.0, 0.015);
}

TEST(Corruptor, InfiniteTauGivesARandomConstantOfStdSigma) {
  ImuErrorModel model;
  model.accel.bias_instability = Vec3::Constant(1e-3);  // tau stays infinite
  std::vector<double> first;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    ImuCorruptor corruptor(model, seed, 0.01);
    corruptor.Apply(Zero(0.0));
    const double b0 = corruptor.CurrentErrors().accel.in_run_bias.x();
    for (int k = 1; k < 5; ++k) {
      corruptor.Apply(Zero(k * 0.5));
      ASSERT_EQ(corruptor.CurrentErrors().accel.in_run_bias.x(), b0);
    }
    first.push_back(b0);
  }
  // std of a std over 2000 draws ~1.6 %.
  EXPECT_NEAR(MomentsOf(first).std / 1e-3, 1.0, 0.06);
}

TEST(Corruptor, BiasRandomWalkStepsHaveVarianceKSquaredDt) {
  const double dt = 0.02, k_density = DegPerHourPerSqrtHourToRadPerSPerSqrtS(5.0);
  ImuErrorModel model;
  model.gyro.bias_random_walk = Vec3::Constant(k_density);
  ImuCorruptor corruptor(model, 31, dt);
  std::vector<double> steps;
  double prev = 0.0;
  for (int k = 0; k < 100000; ++k) {
    corruptor.Apply(Zero(k * dt));
    const double b = corruptor.CurrentErrors().gyro.in_run_bias.z();
    steps.push_back(b - prev);
    prev = b;
  }
  const Moments m = MomentsOf(steps);
  EXPECT_NEAR(m.std / (k_density * std::sqrt(dt)), 1.0, 0.02);
  EXPECT_NEAR(m.lag1, 0.0, 0.02);
  // Across independent seeds the bias after T seconds has variance K^2 T.
  std::vector<double> finals;
  const int steps_per_run = 500;
  for (std::uint64_t seed = 100; seed < 1100; ++seed) {
    ImuCorruptor c(model, seed, dt);
    for (int k = 0; k < steps_per_run; ++k) c.Apply(Zero(k * dt));
    finals.push_back(c.CurrentErrors().gyro.in_run_bias.x());
  }
  const double expected = k_density * std::sqrt(steps_per_run * dt);
  EXPECT_NEAR(MomentsOf(finals).std / expected, 1.0, 0.1);  // 1000 runs: ~2.2 % std
}

}  // namespace
}  // namespace memsgins::imu
