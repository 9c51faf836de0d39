#include "memsgins/graph/smoother_problem.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "marginals.h"
#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/imu/error_model.h"
#include "memsgins/ins/still_detector.h"
#include "memsgins/ins/strapdown.h"
#include "smoother_internal.h"

namespace memsgins::graph {
namespace {

using internal::Clock;
using internal::kSameTimeS;
using internal::kSnapS;
using internal::NodeCandidate;
using internal::Num;
using internal::Seconds;
using internal::WalkNodes;
using math::Quat;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct EcefState {
  Vec3 p_e;
  Quat q_eb;
  Vec3 v_e;
};

EcefState ToEcef(const ins::NavState& s) {
  const Mat3 R_en = earth::RotationEcefFromNed(s.llh.x(), s.llh.y());
  return EcefState{earth::EcefFromGeodetic(s.llh), Quat(R_en) * s.q_nb.normalized(), R_en * s.v_n};
}

ins::NavState FromEcef(double t_s, const Vec3& p_e, const Quat& q_eb, const Vec3& v_e) {
  ins::NavState s;
  s.t_s = t_s;
  s.llh = earth::GeodeticFromEcef(p_e);
  const Mat3 R_ne = earth::RotationEcefFromNed(s.llh.x(), s.llh.y()).transpose();
  s.v_n = R_ne * v_e;
  s.q_nb = math::Canonical(Quat(R_ne) * q_eb);
  return s;
}

// The initial guess in ECEF, interpolated in time (smoother.h).
class GuessInterpolator {
 public:
  explicit GuessInterpolator(const std::vector<BiasedNavState>& guess) {
    t_.reserve(guess.size());
    for (const BiasedNavState& g : guess) {
      t_.push_back(g.state.t_s);
      ecef_.push_back(ToEcef(g.state));
      bias_.push_back((Vec6() << g.gyro_bias, g.accel_bias).finished());
    }
  }
  void At(double t, EcefState* s, Vec6* bias) const {
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    size_t j = static_cast<size_t>(it - t_.begin());
    if (j == 0) j = 1;
    if (j >= t_.size()) j = t_.size() - 1;
    if (t_.size() == 1) {
      *s = ecef_[0];
      *bias = bias_[0];
      return;
    }
    const size_t i = j - 1;
    const double span = t_[j] - t_[i];
    const double a = span > 0.0 ? std::clamp((t - t_[i]) / span, 0.0, 1.0) : 0.0;
    s->p_e = (1.0 - a) * ecef_[i].p_e + a * ecef_[j].p_e;
    s->v_e = (1.0 - a) * ecef_[i].v_e + a * ecef_[j].v_e;
    s->q_eb = ecef_[i].q_eb.slerp(a, ecef_[j].q_eb).normalized();
    *bias = (1.0 - a) * bias_[i] + a * bias_[j];
  }

 private:
  std::vector<double> t_;
  std::vector<EcefState> ecef_;
  std::vector<Vec6> bias_;
};

void ValidateInput(const SmootherInput& in, const SmootherOptions& opt,
                   const imu::ImuSource& source) {
  // The records themselves are checked as they are read (RecordWalker).
  if (source.Span().count < 2) throw Error("smoother: needs at least 2 IMU records");
  const VehicleConstraints& v = opt.vehicle;
  if (v.Any() &&
      source.Series() == nullptr) {
    throw Error("smoother: vehicle constraints need the IMU records in memory");
  }
  if (in.initial_guess.empty()) throw Error("smoother: empty initial guess");
  for (size_t k = 0; k < in.initial_guess.size(); ++k) {
    const BiasedNavState& g = in.initial_guess[k];
    if (!std::isfinite(g.state.t_s) || !g.state.llh.allFinite() || !g.state.v_n.allFinite() ||
        !g.state.q_nb.coeffs().allFinite() || g.state.q_nb.norm() < 0.5 ||
        !g.gyro_bias.allFinite() || !g.accel_bias.allFinite()) {
      throw Error("smoother: initial guess state " + std::to_string(k) + " is not finite");
    }
    if (k > 0 && !(g.state.t_s > in.initial_guess[k - 1].state.t_s)) {
      throw Error("smoother: initial guess times do not increase at state " + std::to_string(k));
    }
  }
  if (!in.lever_arm_b.allFinite()) throw Error("smoother: lever arm is not finite");
  if (!(opt.max_node_interval_s > 0.0) || !(opt.min_node_interval_s > 0.0) ||
      !(opt.min_node_interval_s < opt.max_node_interval_s)) {
    throw Error("smoother: need 0 < min_node_interval_s < max_node_interval_s");
  }
  if (!(opt.min_gyro_bias_rw > 0.0) || !(opt.min_accel_bias_rw > 0.0)) {
    throw Error("smoother: the bias random-walk floors must be positive");
  }
  ins::ValidateGnssModel(opt.gnss, "smoother");
  const VehicleConstraints& vc = opt.vehicle;
  ins::ValidateVehicleModel(vc, "smoother");
  if (!(vc.measurement_window_s >= 0.0 && std::isfinite(vc.measurement_window_s))) {
    throw Error("smoother: the vehicle measurement window must be >= 0 and finite");
  }
  if (in.still_intervals) {
    const std::vector<ins::StillInterval>& iv = *in.still_intervals;
    for (size_t k = 0; k < iv.size(); ++k) {
      if (!std::isfinite(iv[k].t_start_s) || !std::isfinite(iv[k].t_end_s) ||
          iv[k].t_end_s < iv[k].t_start_s || (k > 0 && iv[k].t_start_s < iv[k - 1].t_end_s)) {
        throw Error("smoother: still intervals must be finite, sorted and non-overlapping (" +
                    std::to_string(k) + ")");
      }
    }
  }
}

struct NodePlan {
  std::vector<NodeCandidate> candidates;
  std::vector<std::pair<size_t, size_t>> gnss;  // (fix index, candidate index)
  int skipped = 0;
};

NodePlan PlanNodes(const SmootherInput& in, const SmootherOptions& opt,
                   const imu::ImuSpan& span, const std::vector<double>& extra_times) {
  const double t_first = std::max(span.first_t_s, in.initial_guess.front().state.t_s);
  const double t_last = std::min(span.last_t_s, in.initial_guess.back().state.t_s);
  if (!(t_last - t_first >= opt.min_node_interval_s)) {
    throw Error("smoother: the IMU data and the initial guess do not overlap (IMU " +
                Num(span.first_t_s) + " .. " + Num(span.last_t_s) + ", guess " +
                Num(in.initial_guess.front().state.t_s) + " .. " +
                Num(in.initial_guess.back().state.t_s) + ")");
  }
  NodePlan plan;
  std::vector<NodeCandidate>& c = plan.candidates;
  c.push_back({t_first, kSnapS});
  // Fills (last candidate, t) with evenly spaced ones, so that no interval exceeds
  // max_node_interval_s; each may move by a quarter of its spacing onto an IMU time.
  auto fill_to = [&](double t) {
    const double t0 = c.back().t;
    const double gap = t - t0;
    const int n = static_cast<int>(std::ceil(gap / opt.max_node_interval_s - 1e-9));
    for (int k = 1; k < n; ++k) {
      c.push_back({t0 + gap * k / n, std::min(0.25 * gap / n, 0.5 * opt.max_node_interval_s)});
    }
  };
  // Events in time order: GNSS fixes (index) and extra node times (index -1).
  std::vector<std::pair<double, long>> events;
  events.reserve(in.gnss.size() + extra_times.size());
  for (size_t k = 0; k < in.gnss.size(); ++k)
    events.emplace_back(in.gnss[k].t_s, static_cast<long>(k));
  for (double t : extra_times) events.emplace_back(t, -1);
  std::stable_sort(events.begin(), events.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [tg, idx] : events) {
    if (!std::isfinite(tg) || tg < t_first - kSnapS || tg > t_last + kSnapS) {
      if (idx >= 0) ++plan.skipped;
      continue;
    }
    const double t = std::clamp(tg, t_first, t_last);
    if (t - c.back().t >= opt.min_node_interval_s) {
      fill_to(t);
      c.push_back({t, kSnapS});
    }
    if (idx >= 0) plan.gnss.emplace_back(static_cast<size_t>(idx), c.size() - 1);
  }
  if (t_last - c.back().t >= opt.min_node_interval_s) {
    fill_to(t_last);
    c.push_back({t_last, kSnapS});
  }
  if (c.size() < 2) throw Error("smoother: fewer than 2 nodes");
  return plan;
}

// Still intervals for ZUPT / ZARU: given, or detected on the IMU less the guess's biases.
std::vector<ins::StillInterval> StillIntervals(const SmootherInput& in, const SmootherOptions& opt,
                                               const GuessInterpolator& guess,
                                               const imu::ImuSeries* series) {
  const VehicleConstraints& vc = opt.vehicle;
  if (!(vc.zero_velocity || vc.zero_angular_rate)) return {};
  std::vector<ins::StillInterval> intervals;
  if (in.still_intervals) {
    intervals = *in.still_intervals;
  } else {
    imu::ImuSeries imu = *series;
    for (size_t k = 0; k < imu.size(); ++k) {
      const double dt = k > 0 ? imu[k].t_s - imu[k - 1].t_s : imu[1].t_s - imu[0].t_s;
      EcefState s;
      Vec6 b;
      guess.At(imu[k].t_s, &s, &b);
      imu[k] = imu::CorrectImu(imu[k], dt, imu::MakeImuCorrection(b.head<3>(), b.tail<3>()));
    }
    ins::StillDetectorOptions o = vc.still_detector;
    if (!o.llh) o.llh = in.initial_guess.front().state.llh;  // for the gravity magnitude
    // The detector's bias prior: what the guess's biases may miss, at most the node prior's
    // bias std (the noise's in-run std on top).
    imu::ImuNoise noise = in.noise;
    if (in.use_prior) {
      auto widen = [](const Vec3& in_run, const Vec3& prior) {
        Vec3 out = in_run;
        for (int i = 0; i < 3; ++i) {
          if (std::isfinite(prior[i])) out[i] = std::hypot(in_run[i], prior[i]);
        }
        return out;
      };
      noise.gyro_bias_std = widen(noise.gyro_bias_std, in.prior.gyro_bias_std);
      noise.accel_bias_std = widen(noise.accel_bias_std, in.prior.accel_bias_std);
    }
    intervals = ins::DetectStill(imu, noise, o).intervals;
  }
  std::vector<ins::StillInterval> shrunk;
  for (ins::StillInterval iv : intervals) {
    iv.t_start_s += vc.still_margin_s;
    iv.t_end_s -= vc.still_margin_s;
    if (iv.t_end_s >= iv.t_start_s) shrunk.push_back(iv);
  }
  return shrunk;
}

// Mean gyro rate [rad/s] over the records ending in (t - window/2, t + window/2] (the rate
// over that span), or of the record covering t when there is none; and the mean wheel speed
// [m/s] of the records stamped in [t - window/2, t + window/2] (speeds sampled at the record
// times: a window symmetric about t, so a steady acceleration does not shift the mean), or
// interpolated to t between the records around it when none is.
struct NodeRates {
  Vec3 omega_ib_b = Vec3::Zero();
  double wheel_speed_mps = 0.0;
};
NodeRates RatesAround(const imu::ImuSeries& imu, double t, double window_s) {
  auto dt_of = [&](size_t k) {
    return k > 0 ? imu[k].t_s - imu[k - 1].t_s : imu[1].t_s - imu[0].t_s;
  };
  const double lo = t - 0.5 * window_s, hi = t + 0.5 * window_s;
  size_t k = static_cast<size_t>(
      std::upper_bound(imu.begin(), imu.end(), lo,
                       [](double x, const imu::ImuSample& s) { return x < s.t_s; }) -
      imu.begin());
  Vec3 dth = Vec3::Zero();
  double T = 0.0;
  for (; k < imu.size() && imu[k].t_s <= hi; ++k) {
    dth += imu[k].dtheta_rad;
    T += dt_of(k);
  }
  if (T <= 0.0) {
    k = static_cast<size_t>(
        std::lower_bound(imu.begin(), imu.end(), t,
                         [](const imu::ImuSample& s, double x) { return s.t_s < x; }) -
        imu.begin());
    k = std::min(k, imu.size() - 1);
    T = dt_of(k);
    dth = imu[k].dtheta_rad;
  }
  constexpr double kEdge = 1e-9;
  size_t j = static_cast<size_t>(
      std::lower_bound(imu.begin(), imu.end(), lo - kEdge,
                       [](const imu::ImuSample& s, double x) { return s.t_s < x; }) -
      imu.begin());
  double speed_sum = 0.0;
  int count = 0;
  for (; j < imu.size() && imu[j].t_s <= hi + kEdge; ++j) {
    speed_sum += imu[j].odometer_mps;
    ++count;
  }
  double speed = 0.0;
  if (count > 0) {
    speed = speed_sum / count;
  } else {
    const size_t b = std::min(
        imu.size() - 1,
        static_cast<size_t>(std::max<long>(1, static_cast<long>(j))));
    const imu::ImuSample& s0 = imu[b - 1];
    const imu::ImuSample& s1 = imu[b];
    const double a = std::clamp((t - s0.t_s) / (s1.t_s - s0.t_s), 0.0, 1.0);
    speed = (1.0 - a) * s0.odometer_mps + a * s1.odometer_mps;
  }
  return NodeRates{dth / T, speed};
}

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options popt;
  popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return popt;
}

// Solver iterations to the progress display.
struct ProgressCallback : public ceres::IterationCallback {
  const SmootherOptions* options = nullptr;
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    options->progress("solver", std::min(1.0, static_cast<double>(it.iteration) /
                                                   std::max(1, options->max_iterations)));
    return ceres::SOLVER_CONTINUE;
  }
};

}  // namespace

SmootherProblem::SmootherProblem(const SmootherInput& input, const SmootherOptions& options)
    : input_(input),
      options_(options),
      series_source_(input.imu),
      source_(input.imu_source ? input.imu_source : &series_source_),
      series_(source_->Series()),
      problem_(ProblemOptions()) {
  ValidateInput(input_, options_, *source_);
  Preintegrate();
  if (options_.gnss.loss.loss == RobustLoss::kHuber) {
    gnss_loss_ = std::make_unique<ceres::HuberLoss>(options_.gnss.loss.scale_sigma);
  } else if (options_.gnss.loss.loss == RobustLoss::kCauchy) {
    gnss_loss_ = std::make_unique<ceres::CauchyLoss>(options_.gnss.loss.scale_sigma);
  }
  AddParameterBlocks();
  Eigen::Map<Vec3>{mounting_} = options_.vehicle.mounting_rpy_rad;
  odometer_scale_[0] = options_.vehicle.odometer.scale;
}

SmootherProblem::~SmootherProblem() = default;

// Still intervals (land vehicles), node candidates, then the nodes and the preintegration in
// one pass over the records: each node's initial value and bias linearisation point from the
// guess, the interval after it integrated at that point. The records are kept only for the
// vehicle factors between the nodes.
void SmootherProblem::Preintegrate() {
  const GuessInterpolator guess(input_.initial_guess);
  const VehicleConstraints& vc = options_.vehicle;
  result_.still_intervals = StillIntervals(input_, options_, guess, series_);
  std::vector<double> extra_node_times;
  for (const ins::StillInterval& iv : result_.still_intervals) {
    extra_node_times.push_back(iv.t_start_s);
    extra_node_times.push_back(iv.t_end_s);
  }
  const NodePlan plan = PlanNodes(input_, options_, source_->Span(), extra_node_times);

  const Clock::time_point t_pre = Clock::now();
  const bool interval_factors = (vc.zero_velocity && vc.still_update_interval_s > 0.0) ||
                                (vc.non_holonomic && vc.nhc_interval_s > 0.0) ||
                                (vc.odometer.use && vc.odometer.interval_s > 0.0);
  pre_options_.coning_sculling = options_.coning_sculling;
  pre_options_.keep_records = interval_factors;
  std::optional<Preintegration> open;
  std::vector<size_t> node_of_candidate;
  t_nodes_ = WalkNodes(
      source_, plan.candidates, options_.min_node_interval_s, &node_of_candidate,
      "preintegration", &options_.progress,
      [&](size_t i, const imu::ImuSample& prev, double prev_dt, bool) {
        EcefState e;
        Vec6 b;
        guess.At(prev.t_s, &e, &b);
        NodeBlocks nb;
        Eigen::Map<Vec3>{nb.p} = e.p_e;
        Eigen::Map<Quat>{nb.q} = e.q_eb;
        Eigen::Map<Vec3>{nb.v} = e.v_e;
        Eigen::Map<Vec6>{nb.b} = b;
        nodes_.push_back(nb);
        lin_bias_.push_back(b);
        node_omega_ib_b_.push_back(prev_dt > 0.0 ? Vec3(prev.dtheta_rad / prev_dt) : Vec3::Zero());
        if (i > 0) pre_.push_back(std::move(*open));
        open.emplace(input_.noise, b.head<3>(), b.tail<3>(), prev, prev_dt, pre_options_);
      },
      [&](const imu::ImuSample& s, bool) { open->Integrate(s); });
  open.reset();
  if (t_nodes_.size() < 2) throw Error("smoother: fewer than 2 nodes");
  imu_factors_.assign(t_nodes_.size() - 1, nullptr);
  gnss_nodes_.reserve(plan.gnss.size());
  for (const auto& [fix, c] : plan.gnss) gnss_nodes_.emplace_back(fix, node_of_candidate[c]);
  result_.num_gnss_skipped = plan.skipped;
  result_.preintegration_time_s = Seconds(t_pre, Clock::now());
}

void SmootherProblem::AddParameterBlocks() {
  ordered_blocks_.reserve(4 * nodes_.size());
  for (NodeBlocks& nb : nodes_) {
    problem_.AddParameterBlock(nb.p, 3);
    problem_.AddParameterBlock(nb.q, 4, &manifold_);
    problem_.AddParameterBlock(nb.v, 3);
    problem_.AddParameterBlock(nb.b, 6);
    ordered_blocks_.insert(ordered_blocks_.end(), {nb.p, nb.q, nb.v, nb.b});
  }
}

const Preintegration& SmootherProblem::Interval(size_t i) const {
  return imu_factors_[i] ? imu_factors_[i]->preintegration() : pre_[i];
}

void SmootherProblem::AddImuChain() {
  for (size_t i = 0; i + 1 < num_nodes(); ++i) {
    AddImuFactor(i);
    AddBiasFactor(i);
  }
  pre_.clear();
}

void SmootherProblem::AddImuFactor(size_t i) {
  auto* f = new ImuFactor(std::move(pre_[i]), options_.earth_rotation);
  imu_factors_[i] = f;
  NodeBlocks& a = nodes_[i];
  NodeBlocks& b = nodes_[i + 1];
  problem_.AddResidualBlock(f, nullptr, {a.p, a.q, a.v, a.b, b.p, b.q, b.v});
}

// Bias transition over T: the estimators' bias model of imu/ (the turn-on part of the prior's
// bias std is a constant, only the in-run share reverts, as in the KF), with the floors of
// SmootherOptions.
void SmootherProblem::AddBiasFactor(size_t i) {
  const imu::ImuNoise& noise = input_.noise;
  const Vec3 kNoPrior = Vec3::Constant(std::numeric_limits<double>::infinity());
  const Vec3 initial_gyro_bias_std = input_.use_prior ? input_.prior.gyro_bias_std : kNoPrior;
  const Vec3 initial_accel_bias_std = input_.use_prior ? input_.prior.accel_bias_std : kNoPrior;
  const double T = t_nodes_[i + 1] - t_nodes_[i];
  const imu::BiasTransition tg = imu::BiasStepTransition(
      noise.gyro_bias_std, initial_gyro_bias_std, noise.gyro_bias_rw, noise.corr_time_s, T);
  const imu::BiasTransition ta = imu::BiasStepTransition(
      noise.accel_bias_std, initial_accel_bias_std, noise.accel_bias_rw, noise.corr_time_s, T);
  const double floor_g = options_.min_gyro_bias_rw * options_.min_gyro_bias_rw * T;
  const double floor_a = options_.min_accel_bias_rw * options_.min_accel_bias_rw * T;
  Vec6 phi, sigma_d;
  phi << tg.phi, ta.phi;
  sigma_d << tg.variance.cwiseMax(floor_g).cwiseSqrt(), ta.variance.cwiseMax(floor_a).cwiseSqrt();
  problem_.AddResidualBlock(new BiasFactor(phi, sigma_d), nullptr, nodes_[i].b, nodes_[i + 1].b);
}

void SmootherProblem::AddGnssVelocity() {
  if (!options_.gnss.use_velocity) return;
  const Vec3 omega_e = options_.earth_rotation ? earth::EarthRateEcef() : Vec3::Zero();
  for (const auto& [fix_index, node_index] : gnss_nodes_) {
    const ins::GnssSample& fix = input_.gnss[fix_index];
    if (!fix.has_velocity) continue;
    NodeBlocks& nb = nodes_[node_index];
    const Mat3 R_eb = Eigen::Map<const Quat>(nb.q).normalized().toRotationMatrix();
    const Vec3 omega_eb_b =
        node_omega_ib_b_[node_index] - lin_bias_[node_index].head<3>() - R_eb.transpose() * omega_e;
    problem_.AddResidualBlock(
        new GnssVelocityFactor(fix, omega_eb_b, input_.lever_arm_b, options_.gnss.min_vel_std_mps),
        gnss_loss_.get(), nb.q, nb.v);
    ++result_.num_gnss_velocity;
  }
}

void SmootherProblem::AddGnss() {
  for (const auto& [fix_index, node_index] : gnss_nodes_) {
    NodeBlocks& nb = nodes_[node_index];
    problem_.AddResidualBlock(new GnssFactor(input_.gnss[fix_index], input_.lever_arm_b),
                              gnss_loss_.get(), nb.p, nb.q);
  }
  result_.num_gnss_used = static_cast<int>(gnss_nodes_.size());
}

void SmootherProblem::AddPrior() {
  const NodePrior& pr = input_.prior;
  NodePriorEcef pe;
  ins::NavState s0 = pr.value.state;
  const EcefState e = ToEcef(s0);
  pe.p_e = e.p_e;
  pe.q_eb = e.q_eb;
  pe.v_e = e.v_e;
  pe.bias << pr.value.gyro_bias, pr.value.accel_bias;
  pe.R_ne = earth::RotationEcefFromNed(s0.llh.x(), s0.llh.y()).transpose();
  pe.pos_std_ned_m = pr.pos_std_ned_m;
  pe.att_std_ned_rad = pr.att_std_ned_rad;
  pe.vel_std_ned_mps = pr.vel_std_ned_mps;
  pe.bias_std << pr.gyro_bias_std, pr.accel_bias_std;
  NodeBlocks& nb = nodes_[0];
  problem_.AddResidualBlock(new PriorFactor(pe), nullptr, {nb.p, nb.q, nb.v, nb.b});
}

// ---- Land-vehicle constraints (VehicleConstraints).

void SmootherProblem::AddVehicleAtNodes() {
  const VehicleConstraints& vc = options_.vehicle;
  for (size_t i = 0; i < num_nodes(); ++i) {
    size_t which = 0;
    const bool still = ins::InStillInterval(result_.still_intervals, t_nodes_[i], &which);
    if (vc.zero_angular_rate && still) AddZeroAngularRate(i, which);
    if (vc.zero_velocity && still) {
      AddZeroVelocity(i);
      continue;
    }
    if (!vc.non_holonomic && !vc.odometer.use) continue;
    const NodeRate rate = RateAtNode(i);
    if (vc.non_holonomic) AddNonHolonomic(i, rate.omega_eb_b);
    if (vc.odometer.use) AddOdometer(i, rate.wheel_speed_mps, rate.omega_eb_b);
  }
}

void SmootherProblem::AddZeroAngularRate(size_t i, size_t which) {
  const VehicleConstraints& vc = options_.vehicle;
  if (i + 1 >= num_nodes()) return;
  size_t next = 0;
  if (!ins::InStillInterval(result_.still_intervals, t_nodes_[i + 1], &next) || next != which) {
    return;
  }
  problem_.AddResidualBlock(new ZeroAngularRateFactor(vc.zero_angular_rate_std_rad_per_s,
                                                      t_nodes_[i + 1] - t_nodes_[i]),
                            nullptr, nodes_[i].q, nodes_[i + 1].q);
  ++result_.num_zero_angular_rate;
}

void SmootherProblem::AddZeroVelocity(size_t i) {
  problem_.AddResidualBlock(new ZeroVelocityFactor(options_.vehicle.zero_velocity_std_mps),
                            nullptr, nodes_[i].v);
  ++result_.num_zero_velocity;
}

SmootherProblem::NodeRate SmootherProblem::RateAtNode(size_t i) const {
  const NodeRates rates =
      RatesAround(*series_, t_nodes_[i], options_.vehicle.measurement_window_s);
  const Mat3 R_eb = Eigen::Map<const Quat>(nodes_[i].q).normalized().toRotationMatrix();
  NodeRate out;
  out.omega_eb_b =
      rates.omega_ib_b - lin_bias_[i].head<3>() - R_eb.transpose() * earth::EarthRateEcef();
  out.wheel_speed_mps = rates.wheel_speed_mps;
  return out;
}

void SmootherProblem::AddNonHolonomic(size_t i, const Vec3& omega_eb_b) {
  const VehicleConstraints& vc = options_.vehicle;
  NodeBlocks& nb = nodes_[i];
  problem_.AddResidualBlock(new NonHolonomicFactor(omega_eb_b, vc.constraint_point_b_m,
                                                   vc.nhc_lateral_std_mps, vc.nhc_vertical_std_mps),
                            nullptr, nb.q, nb.v, mounting_);
  ++result_.num_nhc;
  uses_mounting_ = true;
}

void SmootherProblem::AddOdometer(size_t i, double wheel_speed_mps, const Vec3& omega_eb_b) {
  const VehicleConstraints& vc = options_.vehicle;
  NodeBlocks& nb = nodes_[i];
  problem_.AddResidualBlock(
      new OdometerFactor(wheel_speed_mps, omega_eb_b, vc.constraint_point_b_m, vc.odometer.std_mps),
      nullptr, nb.q, nb.v, mounting_, odometer_scale_);
  ++result_.num_odometer;
  uses_mounting_ = uses_odometer_ = true;
}

// ZUPT, NHC and odometer between the nodes, every still_update_interval_s / nhc_interval_s /
// odometer_interval_s after each node (factors.h, IntervalPoint): the preintegration from
// node i stopped there.
void SmootherProblem::AddVehicleBetweenNodes() {
  const VehicleConstraints& vc = options_.vehicle;
  const double dt_zupt = vc.zero_velocity ? vc.still_update_interval_s : 0.0;
  const double dt_nhc = vc.non_holonomic ? vc.nhc_interval_s : 0.0;
  const double dt_odo = vc.odometer.use ? vc.odometer.interval_s : 0.0;
  if (!(dt_zupt > 0.0 || dt_nhc > 0.0 || dt_odo > 0.0)) return;
  for (size_t i = 0; i + 1 < num_nodes(); ++i) AddVehicleInInterval(i, dt_zupt, dt_nhc, dt_odo);
}

void SmootherProblem::AddVehicleInInterval(size_t i, double dt_zupt, double dt_nhc,
                                           double dt_odo) {
  const VehicleConstraints& vc = options_.vehicle;
  PreintegrationOptions popt;
  popt.coning_sculling = options_.coning_sculling;
  const Vec3 omega_e = options_.earth_rotation ? earth::EarthRateEcef() : Vec3::Zero();
  const double T = t_nodes_[i + 1] - t_nodes_[i];
  const Preintegration& full = Interval(i);
  const std::vector<imu::ImuSample>& rec = full.records();
  const std::vector<double>& dts = full.record_dts();
  if (rec.size() < 3) return;
  const NodeBlocks& nb = nodes_[i];
  const Vec3 g_i = earth::GravityEcef(Eigen::Map<const Vec3>(nb.p));
  const Mat3 R_i = Eigen::Map<const Quat>(nb.q).normalized().toRotationMatrix();
  Preintegration part(input_.noise, full.gyro_bias(), full.accel_bias(), rec[0], dts[0], popt);
  double next_zupt = dt_zupt > 0.0 ? dt_zupt : kInfinity;
  double next_nhc = dt_nhc > 0.0 ? dt_nhc : kInfinity;
  double next_odo = dt_odo > 0.0 ? dt_odo : kInfinity;
  for (size_t k = 1; k + 1 < rec.size(); ++k) {
    part.Integrate(rec[k]);
    const double tau = part.dt_s();
    const double tol = 0.5 * dts[k];
    const bool zupt_due = tau >= next_zupt - tol && T - tau >= 0.5 * dt_zupt;
    const bool nhc_due = tau >= next_nhc - tol && T - tau >= 0.5 * dt_nhc;
    const bool odo_due = tau >= next_odo - tol && T - tau >= 0.5 * dt_odo;
    if (!zupt_due && !nhc_due && !odo_due) continue;
    while (zupt_due && next_zupt <= tau + tol) next_zupt += dt_zupt;
    while (nhc_due && next_nhc <= tau + tol) next_nhc += dt_nhc;
    while (odo_due && next_odo <= tau + tol) next_odo += dt_odo;
    const double t = t_nodes_[i] + tau;
    if (vc.zero_velocity && ins::InStillInterval(result_.still_intervals, t)) {
      if (zupt_due) AddZeroVelocityBetween(i, MakeIntervalPoint(part, g_i, omega_e, Vec3::Zero()));
      continue;  // no NHC or odometer with the ZUPT
    }
    if (!nhc_due && !odo_due) continue;
    const NodeRates rates = RatesAround(*series_, t, vc.measurement_window_s);
    const Mat3 R_t = R_i * part.delta_R();  // Earth rotation over < T is below 1e-4 rad
    const Vec3 omega_eb_b =
        rates.omega_ib_b - full.gyro_bias() - R_t.transpose() * earth::EarthRateEcef();
    const IntervalPoint point = MakeIntervalPoint(part, g_i, omega_e, omega_eb_b);
    if (nhc_due) AddNonHolonomicBetween(i, point);
    if (odo_due) AddOdometerBetween(i, point, rates.wheel_speed_mps);
  }
}

void SmootherProblem::AddZeroVelocityBetween(size_t i, const IntervalPoint& point) {
  NodeBlocks& nb = nodes_[i];
  problem_.AddResidualBlock(
      new ZeroVelocityIntervalFactor(point, options_.vehicle.zero_velocity_std_mps), nullptr,
      {nb.q, nb.v, nb.b});
  ++result_.num_zero_velocity_between_nodes;
}

void SmootherProblem::AddNonHolonomicBetween(size_t i, const IntervalPoint& point) {
  const VehicleConstraints& vc = options_.vehicle;
  NodeBlocks& nb = nodes_[i];
  problem_.AddResidualBlock(new NonHolonomicIntervalFactor(point, vc.constraint_point_b_m,
                                                           vc.nhc_lateral_std_mps,
                                                           vc.nhc_vertical_std_mps),
                            nullptr, {nb.q, nb.v, nb.b, mounting_});
  ++result_.num_nhc_between_nodes;
  uses_mounting_ = true;
}

void SmootherProblem::AddOdometerBetween(size_t i, const IntervalPoint& point,
                                         double wheel_speed_mps) {
  const VehicleConstraints& vc = options_.vehicle;
  NodeBlocks& nb = nodes_[i];
  problem_.AddResidualBlock(
      new OdometerIntervalFactor(point, wheel_speed_mps, vc.constraint_point_b_m, vc.odometer.std_mps),
      nullptr, {nb.q, nb.v, nb.b, mounting_, odometer_scale_});
  ++result_.num_odometer_between_nodes;
  uses_mounting_ = uses_odometer_ = true;
}

void SmootherProblem::AddVehicleParameterPriors() {
  const VehicleConstraints& vc = options_.vehicle;
  if (uses_mounting_) {
    if (vc.estimate_mounting) {
      problem_.AddResidualBlock(new ParameterPriorFactor(vc.mounting_rpy_rad, vc.mounting_std_rad),
                                nullptr, mounting_);
      globals_.emplace_back(mounting_, 3);
    } else {
      problem_.SetParameterBlockConstant(mounting_);
    }
  }
  if (uses_odometer_) {
    if (vc.odometer.EstimateScale()) {
      problem_.AddResidualBlock(
          new ParameterPriorFactor(Eigen::VectorXd::Constant(1, vc.odometer.scale),
                                   Eigen::VectorXd::Constant(1, vc.odometer.scale_std)),
          nullptr, odometer_scale_);
      globals_.emplace_back(odometer_scale_, 1);
    } else {
      problem_.SetParameterBlockConstant(odometer_scale_);
    }
  }
  for (const auto& g : globals_) ordered_blocks_.push_back(g.first);
}

// ---- Solution.

void SmootherProblem::Solve() {
  const Clock::time_point t_solve = Clock::now();
  CeresSolverOptions sopt;
  sopt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  sopt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  sopt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  sopt.initial_trust_region_radius = options_.initial_trust_region_radius;
  sopt.max_num_iterations = options_.max_iterations;
  sopt.function_tolerance = options_.function_tolerance;
  sopt.gradient_tolerance = options_.gradient_tolerance;
  sopt.parameter_tolerance = options_.parameter_tolerance;
  sopt.num_threads = std::max(1, options_.num_threads);
  sopt.minimizer_progress_to_stdout = options_.verbose;
  sopt.logging_type = options_.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  ProgressCallback progress_callback;
  progress_callback.options = &options_;
  if (options_.progress) sopt.callbacks.push_back(&progress_callback);
  if (options_.configure_solver) options_.configure_solver(&sopt);
  ceres::Solver::Summary summary;
  for (int round = 0;; ++round) {
    ceres::Solve(sopt, &problem_, &summary);
    if (round == 0) result_.initial_cost = summary.initial_cost;
    result_.iterations += static_cast<int>(summary.iterations.size()) - 1;
    ++result_.solves;
    if (!summary.IsSolutionUsable()) {
      result_.status = SolverStatus::kFailed;
      result_.failure = "Ceres failed: " + summary.message;
    } else if (!std::isfinite(summary.initial_cost) || !std::isfinite(summary.final_cost)) {
      result_.status = SolverStatus::kFailed;
      result_.failure = "the cost is not finite (initial " + std::to_string(summary.initial_cost) +
                        ", final " + std::to_string(summary.final_cost) +
                        "): a GNSS std or a noise figure near zero, or a non-finite initial guess";
    }
    if (!result_.failure.empty()) {
      result_.solver_report = summary.BriefReport();
      result_.solve_time_s = Seconds(t_solve, Clock::now());
      return;
    }
    if (round >= options_.max_repropagation_rounds) break;
    const int moved = Repreintegrate();
    result_.repropagated_intervals += moved;
    if (moved == 0) break;
  }
  result_.final_cost = summary.final_cost;
  result_.converged = summary.termination_type == ceres::CONVERGENCE;
  result_.status = result_.converged ? SolverStatus::kConverged : SolverStatus::kNotConverged;
  result_.solver_report = summary.BriefReport();
  result_.solve_time_s = Seconds(t_solve, Clock::now());
}

// Intervals whose bias moved too far: integrated again at the node's bias, in one more pass
// over the records (the node times as candidates that the pass meets exactly).
int SmootherProblem::Repreintegrate() {
  const size_t n = num_nodes();
  std::vector<char> moved_flag(n, 0);
  int moved = 0;
  for (size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Map<const Vec6> b(nodes_[i].b);
    const Preintegration& p = Interval(i);
    const double dg = (b.head<3>() - p.gyro_bias()).cwiseAbs().maxCoeff();
    const double da = (b.tail<3>() - p.accel_bias()).cwiseAbs().maxCoeff();
    if (dg > options_.repropagate_gyro_bias_rad_per_s ||
        da > options_.repropagate_accel_bias_mps2) {
      moved_flag[i] = 1;
      ++moved;
    }
  }
  if (moved == 0) return 0;
  std::vector<NodeCandidate> node_times;
  node_times.reserve(n);
  for (double t : t_nodes_) node_times.push_back({t, kSameTimeS});
  std::optional<Preintegration> again;
  WalkNodes(
      source_, node_times, 0.0, nullptr, "preintegration", nullptr,
      [&](size_t i, const imu::ImuSample& prev, double prev_dt, bool) {
        if (i > 0 && moved_flag[i - 1]) {
          if (imu_factors_[i - 1]) {
            imu_factors_[i - 1]->Replace(std::move(*again));
          } else {
            pre_[i - 1] = std::move(*again);
          }
        }
        again.reset();
        if (i + 1 < n && moved_flag[i]) {
          const Eigen::Map<const Vec6> b(nodes_[i].b);
          again.emplace(input_.noise, b.head<3>(), b.tail<3>(), prev, prev_dt, pre_options_);
        }
      },
      [&](const imu::ImuSample& s, bool) {
        if (again) again->Integrate(s);
      });
  return moved;
}

void SmootherProblem::Marginals() {
  if (result_.status == SolverStatus::kFailed) return;  // nothing usable to marginalise
  const Clock::time_point t_cov = Clock::now();
  const size_t n = num_nodes();
  result_.nodes.resize(n);
  for (size_t i = 0; i < n; ++i) {
    SmoothedState& s = result_.nodes[i];
    const Eigen::Map<const Vec6> b(nodes_[i].b);
    s.state = FromEcef(t_nodes_[i], Eigen::Map<const Vec3>(nodes_[i].p),
                       Eigen::Map<const Quat>(nodes_[i].q).normalized(),
                       Eigen::Map<const Vec3>(nodes_[i].v));
    s.gyro_bias = b.head<3>();
    s.accel_bias = b.tail<3>();
  }
  result_.mounting_rpy_rad = Eigen::Map<const Vec3>(mounting_);
  result_.odometer_scale = odometer_scale_[0];
  int num_global = 0;
  for (const auto& g : globals_) num_global += g.second;
  std::vector<internal::Mat15> sigma;
  Eigen::MatrixXd sigma_global;
  if (options_.covariance == CovarianceMethod::kBlockTridiagonal) {
    internal::ChainInfo info;
    result_.covariance_ok =
        internal::ChainInformation(&problem_, ordered_blocks_, n, num_global, &info) &&
        internal::ChainMarginals(std::move(info), &sigma, &sigma_global);
  } else if (options_.covariance == CovarianceMethod::kCeresSparseQr) {
    result_.covariance_ok =
        internal::CeresMarginals(&problem_, nodes_, globals_, &sigma, &sigma_global);
  }
  if (result_.covariance_ok) {
    for (size_t i = 0; i < n; ++i) internal::FillStd(sigma[i], &result_.nodes[i]);
    int offset = 0;
    for (const auto& g : globals_) {
      const Eigen::VectorXd sd =
          sigma_global.diagonal().segment(offset, g.second).cwiseMax(0.0).cwiseSqrt();
      if (g.first == mounting_) result_.mounting_rpy_std_rad = sd;
      if (g.first == odometer_scale_) result_.odometer_scale_std = sd[0];
      offset += g.second;
    }
  }
  result_.covariance_time_s = Seconds(t_cov, Clock::now());
}

}  // namespace memsgins::graph
