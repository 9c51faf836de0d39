#include "memsgins/tune/noise_likelihood.h"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "memsgins/error.h"
#include "memsgins/filter/error_state.h"
#include "memsgins/math/statistics.h"

namespace memsgins::tune {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;

template <int N>
LikelihoodEvaluation Evaluate(const filter::InnovationTrace& trace, const NoiseMultipliers& m,
                              bool details) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  LikelihoodEvaluation out;
  Mat P = trace.p0;
  Vec x = Vec::Zero();
  Mat Pm;
  for (const filter::TraceEpoch& e : trace.epochs) {
    if (e.phi.rows() != N || e.h.cols() != N || e.feedback.size() != N) {
      throw Error("innovation trace: an epoch's sizes do not match its state size");
    }
    const Eigen::Map<const Mat> phi(e.phi.data());
    x = phi * x;
    Pm.noalias() = phi * P * phi.transpose();
    for (int g = 0; g < filter::kNumNoiseSources; ++g) {
      const Eigen::MatrixXd& q = e.q[static_cast<size_t>(g)];
      if (q.size() == N * N) Pm += m.imu[static_cast<size_t>(g)] * Eigen::Map<const Mat>(q.data());
    }
    P = Pm;
    if (!e.used) continue;
    const Eigen::Matrix<double, 3, N> H = e.h;
    const int c = QualityClass(e.quality);
    const Eigen::Vector3d r =
        e.std_ned_m.cwiseAbs2().cwiseProduct(m.gnss_variance[static_cast<size_t>(c)]);
    const Eigen::Vector3d nu = e.y - H * x;
    const Eigen::Matrix<double, N, 3> PHt = P * H.transpose();
    Eigen::Matrix3d S = H * PHt;
    S.diagonal() += r;
    const Eigen::LLT<Eigen::Matrix3d> llt(S);
    if (llt.info() != Eigen::Success) {
      out.log_likelihood = -std::numeric_limits<double>::infinity();
      return out;
    }
    const Eigen::Vector3d s_inv_nu = llt.solve(nu);
    const double log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
    const double term = -0.5 * (nu.dot(s_inv_nu) + log_det + 3.0 * kLog2Pi);
    out.log_likelihood += term;
    ++out.epochs;
    if (details) {
      out.per_epoch.push_back(term);
      out.normalized.push_back(nu.cwiseQuotient(S.diagonal().cwiseSqrt()));
      out.quality.push_back(c);
    }
    // Joseph update, then the recorded feedback moves the nominal.
    const Eigen::Matrix<double, N, 3> K = llt.solve(PHt.transpose()).transpose();
    x += K * nu;
    Mat IKH = -K * H;
    IKH.diagonal().array() += 1.0;
    P = IKH * P * IKH.transpose() + K * r.asDiagonal() * K.transpose();
    P = 0.5 * (P + P.transpose()).eval();
    x -= e.feedback;
  }
  return out;
}

// The multipliers of a parameter vector (log multipliers of the free parameters).
NoiseMultipliers FromLog(const std::vector<FreeParameter>& params, const double* log_m) {
  NoiseMultipliers m;
  for (size_t i = 0; i < params.size(); ++i) {
    const FreeParameter& p = params[i];
    const double v = std::exp(log_m[i]);
    if (p.gnss) {
      m.gnss_variance[static_cast<size_t>(p.quality)](p.axis) = v;
    } else {
      m.imu[static_cast<size_t>(p.source)] = v;
    }
  }
  return m;
}

// The negative log likelihood (plus the weak prior) in the log multipliers, with central
// differences for the gradient.
class NegativeLogLikelihood final : public ceres::FirstOrderFunction {
 public:
  NegativeLogLikelihood(const filter::InnovationTrace& trace, std::vector<FreeParameter> params,
                        double prior_log_std, int* evaluations)
      : trace_(trace),
        params_(std::move(params)),
        prior_w_(1.0 / (prior_log_std * prior_log_std)),
        evaluations_(evaluations) {}

  double Cost(const double* x) const {
    ++*evaluations_;
    const double ll = EvaluateLikelihood(trace_, FromLog(params_, x)).log_likelihood;
    double prior = 0.0;
    for (size_t i = 0; i < params_.size(); ++i) prior += 0.5 * prior_w_ * x[i] * x[i];
    return std::isfinite(ll) ? -ll + prior : std::numeric_limits<double>::max();
  }

  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    *cost = Cost(x);
    if (*cost == std::numeric_limits<double>::max()) return false;
    if (gradient != nullptr) {
      std::vector<double> xp(x, x + params_.size());
      for (size_t i = 0; i < params_.size(); ++i) {
        const double h = kStep;
        xp[i] = x[i] + h;
        const double fp = Cost(xp.data());
        xp[i] = x[i] - h;
        const double fm = Cost(xp.data());
        xp[i] = x[i];
        if (fp == std::numeric_limits<double>::max() || fm == std::numeric_limits<double>::max()) {
          return false;
        }
        gradient[i] = (fp - fm) / (2.0 * h);
      }
    }
    return true;
  }
  int NumParameters() const override { return static_cast<int>(params_.size()); }

  static constexpr double kStep = 1e-4;

 private:
  const filter::InnovationTrace& trace_;
  std::vector<FreeParameter> params_;
  double prior_w_;
  int* evaluations_;
};

}  // namespace

NoiseMultipliers::NoiseMultipliers() {
  imu.fill(1.0);
  gnss_variance.fill(Eigen::Vector3d::Ones());
}

LikelihoodEvaluation EvaluateLikelihood(const filter::InnovationTrace& trace,
                                        const NoiseMultipliers& m, bool details) {
  if (trace.p0.rows() != trace.state_size || trace.p0.cols() != trace.state_size) {
    throw Error("innovation trace: the initial covariance does not match the state size");
  }
  switch (trace.state_size) {
    case filter::kBaseStates: return Evaluate<filter::kBaseStates>(trace, m, details);
    case filter::kScaleStates: return Evaluate<filter::kScaleStates>(trace, m, details);
    case filter::kLeverStates: return Evaluate<filter::kLeverStates>(trace, m, details);
    case filter::kVehicleStates: return Evaluate<filter::kVehicleStates>(trace, m, details);
    default:
      throw Error(fmt::format("innovation trace: unsupported state size {}", trace.state_size));
  }
}

std::string FreeParameter::Name() const {
  if (!gnss) return filter::NoiseSourceName(source);
  static const char* kClass[kNumQualityClasses] = {"GNSS",       "GNSS fixed", "GNSS float",
                                                   "GNSS SBAS",  "GNSS DGPS",  "GNSS single",
                                                   "GNSS PPP"};
  static const char* kAxis[3] = {"north", "east", "down"};
  return fmt::format("{} std {}", kClass[quality], kAxis[axis]);
}

std::vector<FreeParameter> FreeParameters(const filter::InnovationTrace& trace) {
  std::array<bool, filter::kNumNoiseSources> has_q{};
  std::array<bool, kNumQualityClasses> has_class{};
  for (const filter::TraceEpoch& e : trace.epochs) {
    for (int g = 0; g < filter::kNumNoiseSources; ++g) {
      if (e.q[static_cast<size_t>(g)].size() > 0) has_q[static_cast<size_t>(g)] = true;
    }
    if (e.used) {
      has_class[static_cast<size_t>(QualityClass(e.quality))] = true;
    }
  }
  std::vector<FreeParameter> out;
  for (int g = 0; g < filter::kNumNoiseSources; ++g) {
    if (!has_q[static_cast<size_t>(g)]) continue;
    FreeParameter p;
    p.source = g;
    out.push_back(p);
  }
  for (int c = 0; c < kNumQualityClasses; ++c) {
    if (!has_class[static_cast<size_t>(c)]) continue;
    for (int a = 0; a < 3; ++a) {
      FreeParameter p;
      p.gnss = true;
      p.quality = c;
      p.axis = a;
      out.push_back(p);
    }
  }
  return out;
}

EstimationResult MaximizeLikelihood(const filter::InnovationTrace& trace,
                                    const EstimationOptions& options) {
  EstimationResult res;
  std::vector<FreeParameter> params;
  for (const FreeParameter& p : FreeParameters(trace)) {
    if (std::find(options.fixed.begin(), options.fixed.end(), p) == options.fixed.end()) {
      params.push_back(p);
    }
  }
  res.log_likelihood_start = EvaluateLikelihood(trace, NoiseMultipliers()).log_likelihood;
  if (!std::isfinite(res.log_likelihood_start)) {
    throw Error("noise estimation: the likelihood of the recorded run is not finite");
  }
  std::vector<double> x(params.size(), 0.0);
  auto* f = new NegativeLogLikelihood(trace, params, options.prior_log_std, &res.evaluations);
  ceres::GradientProblem problem(f);  // takes ownership of f
  ceres::GradientProblemSolver::Options so;
  so.line_search_direction_type = ceres::LBFGS;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-10;
  so.gradient_tolerance = 1e-8;
  so.parameter_tolerance = 1e-6;
  so.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  if (!params.empty()) ceres::Solve(so, problem, x.data(), &summary);
  res.iterations = static_cast<int>(summary.iterations.size());
  res.report = params.empty() ? "nothing to estimate" : summary.BriefReport();
  res.multipliers = FromLog(params, x.data());
  const LikelihoodEvaluation best = EvaluateLikelihood(trace, res.multipliers, true);
  res.log_likelihood = best.log_likelihood;

  // BHHH information from the per-epoch scores (central differences), plus the prior.
  const size_t n = params.size();
  const size_t k = best.per_epoch.size();
  Eigen::MatrixXd scores(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> xp = x, xm = x;
    const double h = NegativeLogLikelihood::kStep;
    xp[i] += h;
    xm[i] -= h;
    const LikelihoodEvaluation ep = EvaluateLikelihood(trace, FromLog(params, xp.data()), true);
    const LikelihoodEvaluation em = EvaluateLikelihood(trace, FromLog(params, xm.data()), true);
    res.evaluations += 2;
    for (size_t j = 0; j < k; ++j) {
      scores(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) =
          (ep.per_epoch[j] - em.per_epoch[j]) / (2.0 * h);
    }
  }
  Eigen::MatrixXd info = scores.transpose() * scores;
  info.diagonal().array() += 1.0 / (options.prior_log_std * options.prior_log_std);
  const Eigen::MatrixXd cov = info.inverse();
  for (size_t i = 0; i < n; ++i) {
    ParameterEstimate e;
    e.parameter = params[i];
    e.multiplier = std::exp(x[i]);
    const double v = cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i));
    e.log_std = v > 0.0 ? std::sqrt(v) : 0.0;
    res.estimates.push_back(e);
  }
  return res;
}

WhitenessTest TestWhiteness(const std::vector<double>& z, int lags) {
  WhitenessTest t;
  const int n = static_cast<int>(z.size());
  t.samples = n;
  if (n == 0) return t;
  double mean = 0.0, ms = 0.0;
  for (double v : z) {
    mean += v;
    ms += v * v;
  }
  mean /= n;
  t.mean_square = ms / n;
  double c0 = 0.0;
  for (double v : z) c0 += (v - mean) * (v - mean);
  t.lags = std::min(lags, n / 5);
  if (c0 <= 0.0 || t.lags < 1) return t;
  for (int k = 1; k <= t.lags; ++k) {
    double ck = 0.0;
    for (int i = k; i < n; ++i) ck += (z[static_cast<size_t>(i)] - mean) * (z[static_cast<size_t>(i - k)] - mean);
    const double rho = ck / c0;
    if (k == 1) t.lag1_autocorrelation = rho;
    t.ljung_box += rho * rho / (n - k);
  }
  t.ljung_box *= static_cast<double>(n) * (n + 2);
  t.p_value = 1.0 - math::ChiSquareCdf(t.ljung_box, t.lags);
  return t;
}

}  // namespace memsgins::tune
