// The likelihood of the GNSS innovations as a function of the noise settings, and its
// maximisation: memsgins's noise estimation from the mission's own data (`memsgins tune`).
//
// Method (docs/TUNING.md). A forward KF run with the configured noise records an
// innovation trace (filter/innovation_trace.h). Along that run's nominal trajectory the error
// state is linear: with multipliers theta_g on the densities of the noise sources and
// multipliers r_c,a on the GNSS variance of quality class c and axis a (N, E, D),
//   x-_k   = Phi_k (x+_k-1 - dx_k-1),   P-_k = Phi_k P+_k-1 Phi_k^T + sum_g theta_g Q_k,g,
//   nu_k   = y_k - H_k x-_k,            S_k  = H_k P-_k H_k^T + diag(r_c,a sd_k,a^2),
// and the exact log likelihood (prediction-error decomposition) is
//   log L(theta, r) = -1/2 sum_k [ nu_k^T S_k^-1 nu_k + log det S_k + 3 log(2 pi) ],
// evaluated by this linear filter at the GNSS rate, milliseconds per evaluation. At theta = r = 1
// it reproduces the recorded run's likelihood (a test). The maximum over log theta and log r
// (L-BFGS, Ceres's GradientProblemSolver, central-difference gradients) is the maximum-likelihood
// estimate along that nominal; the pipeline re-records at the estimate and repeats until it
// moves by less than a few per cent (the nominal depends weakly on the noise). The
// uncertainty of each log multiplier comes from the outer product of the per-epoch scores (the
// BHHH estimate of the Fisher information), plus a weak prior on every log multiplier.
//
// Limits: the transitions are those of the recording run, so the decay of the sensor errors
// (their correlation time and the reverting share of the bias model) is held at the recorded
// values; only the densities scale.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "memsgins/filter/innovation_trace.h"

namespace memsgins::tune {

constexpr int kNumQualityClasses = 7;  // 0 = unknown, RTKLIB Q 1..6
// The class of a fix's quality flag: Q 1..6 as they are, anything else 0 (unknown).
inline int QualityClass(int quality) {
  return quality >= 0 && quality < kNumQualityClasses ? quality : 0;
}

struct NoiseMultipliers {
  // On the process-noise densities per source (filter::NoiseSource).
  std::array<double, filter::kNumNoiseSources> imu;
  // On the GNSS variance per quality class and axis N, E, D.
  std::array<Eigen::Vector3d, kNumQualityClasses> gnss_variance;
  NoiseMultipliers();
};

struct LikelihoodEvaluation {
  double log_likelihood = 0.0;
  int epochs = 0;                              // used epochs in the sum
  std::vector<double> per_epoch;               // their terms (when asked)
  std::vector<Eigen::Vector3d> normalized;     // nu_a / sqrt(S_aa) per used epoch (when asked)
  std::vector<int> quality;                    // the class of each used epoch (when asked)
};

// The linear filter above over the trace. Throws memsgins::Error on a trace of an unsupported
// state size or with inconsistent sizes.
LikelihoodEvaluation EvaluateLikelihood(const filter::InnovationTrace& trace,
                                        const NoiseMultipliers& m, bool details = false);

// One free parameter of the estimation: a noise source, or the GNSS variance of a class and axis.
struct FreeParameter {
  bool gnss = false;
  int source = 0;   // filter::NoiseSource when !gnss
  int quality = 0;  // class when gnss
  int axis = 0;     // 0 N, 1 E, 2 D when gnss
  std::string Name() const;
  bool operator==(const FreeParameter& o) const {
    return gnss == o.gnss && (gnss ? quality == o.quality && axis == o.axis : source == o.source);
  }
};

// The parameters the trace can inform: every noise source with non-zero process noise, and
// the three axes of every quality class with a used epoch.
std::vector<FreeParameter> FreeParameters(const filter::InnovationTrace& trace);

struct EstimationOptions {
  double prior_log_std = 4.6;  // std of the weak prior on each log multiplier (ln 100)
  int max_iterations = 100;
  std::vector<FreeParameter> fixed;  // held at multiplier 1
};

struct ParameterEstimate {
  FreeParameter parameter;
  double multiplier = 1.0;  // on the density / variance (the std scales by its square root)
  double log_std = 0.0;     // std of the log multiplier
};

struct EstimationResult {
  std::vector<ParameterEstimate> estimates;
  NoiseMultipliers multipliers;
  double log_likelihood_start = 0.0;  // linear model at the start (= the recorded run's)
  double log_likelihood = 0.0;        // at the estimate
  int iterations = 0;
  int evaluations = 0;
  std::string report;  // the solver's one-line summary
};

// Maximum-likelihood multipliers over the free parameters, starting from 1.
EstimationResult MaximizeLikelihood(const filter::InnovationTrace& trace,
                                    const EstimationOptions& options = {});

// Whiteness and scale of one normalised innovation series (one axis): its mean square (1 when
// the std fit), the autocorrelation at lag 1, and the Ljung-Box statistic over `lags` lags with
// its p-value (small: coloured, the errors are correlated in time).
struct WhitenessTest {
  int samples = 0;
  double mean_square = 0.0;
  double lag1_autocorrelation = 0.0;
  double ljung_box = 0.0;
  int lags = 0;
  double p_value = 1.0;
};
WhitenessTest TestWhiteness(const std::vector<double>& normalized, int lags = 10);

}  // namespace memsgins::tune
