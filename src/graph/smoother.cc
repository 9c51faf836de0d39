#include "memsgins/graph/smoother.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <functional>
#include <string>
#include <utility>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/graph/factors.h"
#include "memsgins/graph/preintegration.h"
#include "memsgins/graph/rotation_manifold.h"
#include "memsgins/ins/still_detector.h"
#include "memsgins/ins/strapdown.h"

namespace memsgins::graph {
namespace {

using Clock = std::chrono::steady_clock;
using Mat15 = Eigen::Matrix<double, 15, 15>;
using math::Quat;

// Times closer than this are the same instant (node times are snapped to IMU record times).
constexpr double kSameTimeS = 1e-9;
// A node time this close to an IMU record time is moved onto it (avoids a needless split).
constexpr double kSnapS = 1e-6;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6f", x);
  return buf;
}

// A node's parameter blocks (factors.h).
struct NodeBlocks {
  double p[3];
  double q[4];
  double v[3];
  double b[6];
};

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
  if ((v.zero_velocity || v.zero_angular_rate || v.non_holonomic || v.odometer) &&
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
  if (opt.gnss_loss != RobustLoss::kNone && !(opt.gnss_loss_scale > 0.0)) {
    throw Error("smoother: gnss_loss_scale must be positive");
  }
  const VehicleConstraints& vc = opt.vehicle;
  auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
  if ((vc.zero_velocity && !positive(vc.zero_velocity_std_mps)) ||
      (vc.zero_angular_rate && !positive(vc.zero_angular_rate_std_rad_per_s)) ||
      (vc.non_holonomic &&
       !(positive(vc.nhc_lateral_std_mps) && positive(vc.nhc_vertical_std_mps))) ||
      (vc.odometer && !(positive(vc.odometer_std_mps) && positive(vc.odometer_scale_std) &&
                        std::isfinite(vc.odometer_scale)))) {
    throw Error("smoother: vehicle constraint std must be positive and finite");
  }
  if (!vc.mounting_rpy_rad.allFinite() || !vc.lever_arm_b.allFinite() ||
      (vc.estimate_mounting &&
       !((vc.mounting_std_rad.array() > 0.0).all() && vc.mounting_std_rad.allFinite())) ||
      !(vc.measurement_window_s >= 0.0 && std::isfinite(vc.measurement_window_s)) ||
      !(vc.nhc_interval_s >= 0.0 && std::isfinite(vc.nhc_interval_s)) ||
      !(vc.odometer_interval_s >= 0.0 && std::isfinite(vc.odometer_interval_s)) ||
      !(vc.still_margin_s >= 0.0 && std::isfinite(vc.still_margin_s))) {
    throw Error("smoother: vehicle mounting, lever arm, prior std or window not usable");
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

// Node times before they meet the IMU (smoother.h, SmootherOptions): each candidate is moved
// onto the IMU record time nearest to it when that is within tol (WalkNodes), and the GNSS
// fixes attach to candidates.
struct NodeCandidate {
  double t = 0.0;
  double tol = 0.0;
};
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

// One record minus the biases (bg, ba) over its interval dt.
imu::ImuSample RemoveBias(const imu::ImuSample& s, double dt, const Vec3& bg, const Vec3& ba) {
  imu::ImuSample out = s;
  out.dtheta_rad -= bg * dt;
  out.dv_mps -= ba * dt;
  return out;
}

// Reads a source's records from t0 on, splitting a record where a node falls inside it
// (ins::SplitSample). Between calls, the records are integrated up to start(); prev() is the
// record (or split part) ending there, of length prev_dt(); record() the one covering
// (start(), record().t_s]. Every record read is checked: finite, later than the one before.
class RecordWalker {
 public:
  // Positions at t0: start() = t0, or the record time within tol of it.
  RecordWalker(imu::ImuSource* source, double t0, double tol, const char* stage,
               const std::function<void(const std::string&, double)>* progress)
      : source_(source), stage_(stage), progress_(progress) {
    count_ = std::max<size_t>(1, source->Span().count);
    progress_every_ = std::max<size_t>(1, count_ / 100);
    next_progress_ = (progress_ && *progress_) ? progress_every_ : std::numeric_limits<size_t>::max();
    source_->Rewind();
    // The last two records at or before t0 + tol, and the first one after.
    imu::ImuSample r1, r2;
    int behind = 0;
    while (ReadNext() && record_.t_s <= t0 + tol) {
      r2 = r1;
      r1 = record_;
      ++behind;
    }
    if (behind == 0 || !has_record_) {
      throw Error("smoother: no IMU record " + std::string(behind == 0 ? "at or before" : "after") +
                  " the first node (t = " + Num(t0) + ")");
    }
    if (std::abs(r1.t_s - t0) <= tol) {
      prev_ = r1;
      prev_dt_ = behind >= 2 ? r1.t_s - r2.t_s : record_.t_s - r1.t_s;
      start_ = r1.t_s;
      start_is_record_ = true;
    } else {
      const ins::SplitSamples split = ins::SplitSample(record_, r1.t_s, t0);
      prev_ = split.first;
      prev_dt_ = t0 - r1.t_s;
      record_ = split.second;
      start_ = t0;
      start_is_record_ = false;
    }
    prev_.t_s = start_;
  }
  double start() const { return start_; }
  bool start_is_record_time() const { return start_is_record_; }
  const imu::ImuSample& prev() const { return prev_; }
  double prev_dt() const { return prev_dt_; }
  bool has_record() const { return has_record_; }
  const imu::ImuSample& record() const { return record_; }
  // Takes the pending record whole.
  const imu::ImuSample& TakeWhole() {
    prev_dt_ = record_.t_s - start_;
    prev_ = record_;
    start_ = record_.t_s;
    start_is_record_ = true;
    ReadNext();
    return prev_;
  }
  // Takes the pending record's part up to t (start() < t < record().t_s).
  const imu::ImuSample& TakeUntil(double t) {
    const ins::SplitSamples split = ins::SplitSample(record_, start_, t);
    prev_ = split.first;
    prev_.t_s = t;
    prev_dt_ = t - start_;
    record_ = split.second;
    start_ = t;
    start_is_record_ = false;
    return prev_;
  }

 private:
  bool ReadNext() {
    has_record_ = source_->Next(&record_);
    if (!has_record_) return false;
    if (!std::isfinite(record_.t_s) || !record_.dtheta_rad.allFinite() ||
        !record_.dv_mps.allFinite()) {
      throw Error("smoother: IMU record " + std::to_string(read_) + " is not finite");
    }
    if (read_ > 0 && !(record_.t_s > last_t_s_)) {
      throw Error("smoother: IMU times do not increase at record " + std::to_string(read_) +
                  " (t = " + Num(record_.t_s) + ")");
    }
    last_t_s_ = record_.t_s;
    ++read_;
    if (read_ >= next_progress_) {
      (*progress_)(stage_, static_cast<double>(read_) / static_cast<double>(count_));
      next_progress_ += progress_every_;
    }
    return true;
  }

  imu::ImuSource* source_;
  const char* stage_;
  const std::function<void(const std::string&, double)>* progress_;
  size_t count_ = 1, progress_every_ = 1, next_progress_ = 0;
  size_t read_ = 0;
  double last_t_s_ = 0.0;
  imu::ImuSample prev_, record_;
  double prev_dt_ = 0.0;
  double start_ = 0.0;
  bool start_is_record_ = false;
  bool has_record_ = false;
};

// Walks the records across the node candidates in order. A candidate moves onto the record
// time nearest to it (the start or the end of the record that holds it) when that is within
// its tol, else the record is split there; one less than min_interval_s after the last node
// adds no node and maps to that node. Calls on_node(index, prev, prev_dt, at_record_time)
// for each node (prev: the record ending at the node time, which is prev.t_s) and
// on_record(sample, at_record_time) for each record or split part integrated between nodes
// (at_record_time: it ends at an IMU record time, not at a split). Returns the node times;
// *node_of_candidate gets each candidate's node. With the node times as candidates, tol
// kSameTimeS and min_interval_s 0 it walks the same records again.
template <class OnNode, class OnRecord>
std::vector<double> WalkNodes(imu::ImuSource* source, const std::vector<NodeCandidate>& cand,
                              double min_interval_s, std::vector<size_t>* node_of_candidate,
                              const char* stage,
                              const std::function<void(const std::string&, double)>* progress,
                              OnNode on_node, OnRecord on_record) {
  RecordWalker w(source, cand.front().t, cand.front().tol, stage, progress);
  std::vector<double> t_nodes{w.start()};
  if (node_of_candidate) node_of_candidate->assign(cand.size(), 0);
  on_node(size_t{0}, w.prev(), w.prev_dt(), w.start_is_record_time());
  for (size_t c = 1; c < cand.size(); ++c) {
    const double tc = cand[c].t, tol = cand[c].tol;
    if (tc - t_nodes.back() >= min_interval_s) {
      double t_node = w.start();
      bool at_record = w.start_is_record_time();
      while (w.has_record()) {
        const double a = w.start(), b = w.record().t_s;
        if (tc <= b) {
          const double da = std::abs(tc - a), db = b - tc;
          if (tc <= a || (da <= tol && da <= db)) {
            // at the start
          } else if (db <= tol) {
            on_record(w.TakeWhole(), true);
          } else {
            on_record(w.TakeUntil(tc), false);
          }
          t_node = w.start();
          at_record = w.start_is_record_time();
          break;
        }
        on_record(w.TakeWhole(), true);
        t_node = w.start();
        at_record = true;
      }
      if (t_node - t_nodes.back() >= min_interval_s && t_node > t_nodes.back()) {
        t_nodes.push_back(t_node);
        on_node(t_nodes.size() - 1, w.prev(), w.prev_dt(), at_record);
      }
    }
    if (node_of_candidate) (*node_of_candidate)[c] = t_nodes.size() - 1;
  }
  return t_nodes;
}

// The information matrix J^T J of the problem in blocks: the chain of nodes (diagonal blocks
// D_n, upper blocks U_n = H(n, n+1)) and g global parameters shared by many nodes (the
// vehicle mounting and odometer scale): B_n = H(n, globals) (15 x g) and C = H(globals).
struct ChainInfo {
  std::vector<Mat15> D, U;
  std::vector<Eigen::MatrixXd> B;
  Eigen::MatrixXd C;
};

// Marginal covariances. For the chain alone (block tridiagonal): forward Schur complements
// S_0 = D_0, S_n = D_n - U_{n-1}^T S_{n-1}^-1 U_{n-1}, then backwards Sigma_N = S_N^-1,
// Sigma_n = S_n^-1 + G_n Sigma_{n+1} G_n^T with G_n = S_n^-1 U_n (the conditional x_n | x_{n+1}
// of the forward elimination). With globals, H = [[A, B], [B^T, C]] (A the chain): X = A^-1 B
// by the same elimination (y_0 = B_0, y_{n+1} = B_{n+1} - G_n^T y_n; X_N = S_N^-1 y_N,
// X_n = S_n^-1 y_n - G_n X_{n+1}), the globals' marginal Sigma_g = (C - B^T X)^-1 and the
// nodes' Sigma_n(A) + X_n Sigma_g X_n^T (the block inverse). Each node and the globals are
// first scaled to a unit diagonal. Returns false if a Schur complement is not positive
// definite.
bool ChainMarginals(ChainInfo info, std::vector<Mat15>* sigma, Eigen::MatrixXd* sigma_global) {
  std::vector<Mat15>& D = info.D;
  std::vector<Mat15>& U = info.U;
  const size_t n = D.size();
  const int g = static_cast<int>(info.C.rows());
  std::vector<Eigen::Matrix<double, 15, 1>> s(n);
  for (size_t i = 0; i < n; ++i) {
    const auto d = D[i].diagonal().array();
    if (!(d > 0.0).all() || !D[i].allFinite()) return false;
    s[i] = d.rsqrt().matrix();
  }
  Eigen::VectorXd s_g(g);
  if (g > 0) {
    const auto d = info.C.diagonal().array();
    if (!(d > 0.0).all() || !info.C.allFinite()) return false;
    s_g = d.rsqrt().matrix();
    info.C = s_g.asDiagonal() * info.C * s_g.asDiagonal();
  }
  for (size_t i = 0; i < n; ++i) {
    D[i] = s[i].asDiagonal() * D[i] * s[i].asDiagonal();
    if (i + 1 < n) U[i] = s[i].asDiagonal() * U[i] * s[i + 1].asDiagonal();
    if (g > 0) info.B[i] = s[i].asDiagonal() * info.B[i] * s_g.asDiagonal();
  }
  std::vector<Mat15> S_inv(n), G(n > 0 ? n - 1 : 0);
  std::vector<Eigen::MatrixXd> X(g > 0 ? n : 0);
  Mat15 S = D[0];
  Eigen::MatrixXd y = g > 0 ? info.B[0] : Eigen::MatrixXd();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::LLT<Mat15> llt(S);
    if (llt.info() != Eigen::Success) return false;
    S_inv[i] = llt.solve(Mat15::Identity());
    if (g > 0) X[i] = y;  // y_i, turned into X_i below
    if (i + 1 < n) {
      G[i] = llt.solve(U[i]);
      S = D[i + 1] - U[i].transpose() * G[i];
      if (g > 0) y = info.B[i + 1] - G[i].transpose() * y;
    }
  }
  sigma->assign(n, Mat15::Zero());
  (*sigma)[n - 1] = S_inv[n - 1];
  if (g > 0) X[n - 1] = S_inv[n - 1] * X[n - 1];
  for (size_t i = n - 1; i-- > 0;) {
    (*sigma)[i] = S_inv[i] + G[i] * (*sigma)[i + 1] * G[i].transpose();
    if (g > 0) X[i] = S_inv[i] * X[i] - G[i] * X[i + 1];
  }
  if (g > 0) {
    Eigen::MatrixXd schur = info.C;
    for (size_t i = 0; i < n; ++i) schur -= info.B[i].transpose() * X[i];
    schur = 0.5 * (schur + schur.transpose()).eval();
    const Eigen::LLT<Eigen::MatrixXd> llt(schur);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::MatrixXd sg = llt.solve(Eigen::MatrixXd::Identity(g, g));
    for (size_t i = 0; i < n; ++i) (*sigma)[i] += X[i] * sg * X[i].transpose();
    *sigma_global = s_g.asDiagonal() * sg * s_g.asDiagonal();
    if (!sigma_global->allFinite() || !(sigma_global->diagonal().array() >= 0.0).all())
      return false;
  } else {
    sigma_global->resize(0, 0);
  }
  for (size_t i = 0; i < n; ++i) {
    (*sigma)[i] = s[i].asDiagonal() * (*sigma)[i] * s[i].asDiagonal();
    if (!(*sigma)[i].allFinite() || !((*sigma)[i].diagonal().array() >= 0.0).all()) return false;
  }
  return true;
}

// Accumulates J^T J (tangent space, robust loss applied) into ChainInfo. `blocks` lists the
// nodes' blocks (p, q, v, b) in node order, then the global blocks (Euclidean, total size
// num_global), so node n's columns are [15 n, 15 n + 15) and the globals' follow.
bool ChainInformation(ceres::Problem* problem, const std::vector<double*>& blocks, size_t num_nodes,
                      int num_global, ChainInfo* info) {
  ceres::Problem::EvaluateOptions eopt;
  eopt.parameter_blocks = blocks;
  eopt.apply_loss_function = true;
  ceres::CRSMatrix J;
  double cost = 0.0;
  if (!problem->Evaluate(eopt, &cost, nullptr, nullptr, &J)) return false;
  const int chain_cols = static_cast<int>(15 * num_nodes);
  if (J.num_cols != chain_cols + num_global) return false;
  info->D.assign(num_nodes, Mat15::Zero());
  info->U.assign(num_nodes > 0 ? num_nodes - 1 : 0, Mat15::Zero());
  info->B.assign(num_global > 0 ? num_nodes : 0, Eigen::MatrixXd::Zero(15, num_global));
  info->C = Eigen::MatrixXd::Zero(num_global, num_global);
  for (int r = 0; r < J.num_rows; ++r) {
    const int begin = J.rows[r], end = J.rows[r + 1];
    for (int a = begin; a < end; ++a) {
      const int ca = J.cols[a];
      for (int b = begin; b < end; ++b) {
        const int cb = J.cols[b];
        const double prod = J.values[a] * J.values[b];
        if (ca >= chain_cols) {
          if (cb >= chain_cols) info->C(ca - chain_cols, cb - chain_cols) += prod;
          continue;  // (global, node) is the transpose of (node, global)
        }
        const int na = ca / 15;
        if (cb >= chain_cols) {
          info->B[na](ca % 15, cb - chain_cols) += prod;
          continue;
        }
        const int nb = cb / 15;
        if (na == nb) {
          info->D[na](ca % 15, cb % 15) += prod;
        } else if (nb == na + 1) {
          info->U[na](ca % 15, cb % 15) += prod;
        } else if (na != nb + 1) {
          return false;  // not a chain
        }
      }
    }
  }
  return true;
}

// Ceres' own covariance (SPARSE_QR, SuiteSparse) of the four diagonal blocks of each node.
bool CeresMarginals(ceres::Problem* problem, std::vector<NodeBlocks>& nodes,
                    const std::vector<std::pair<double*, int>>& globals, std::vector<Mat15>* sigma,
                    Eigen::MatrixXd* sigma_global) {
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::SPARSE_QR;
  copt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  copt.apply_loss_function = true;
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (NodeBlocks& nb : nodes) {
    for (const double* blk : {static_cast<const double*>(nb.p), static_cast<const double*>(nb.q),
                              static_cast<const double*>(nb.v), static_cast<const double*>(nb.b)}) {
      pairs.emplace_back(blk, blk);
    }
  }
  for (size_t a = 0; a < globals.size(); ++a) {
    for (size_t b = a; b < globals.size(); ++b)
      pairs.emplace_back(globals[a].first, globals[b].first);
  }
  if (!covariance.Compute(pairs, problem)) return false;
  int g = 0;
  for (const auto& gb : globals) g += gb.second;
  sigma_global->setZero(g, g);
  for (size_t a = 0, oa = 0; a < globals.size(); oa += globals[a].second, ++a) {
    for (size_t b = 0, ob = 0; b < globals.size(); ob += globals[b].second, ++b) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(globals[a].second,
                                                                               globals[b].second);
      covariance.GetCovarianceBlock(globals[a].first, globals[b].first, c.data());
      sigma_global->block(oa, ob, globals[a].second, globals[b].second) = c;
    }
  }
  sigma->assign(nodes.size(), Mat15::Zero());
  for (size_t i = 0; i < nodes.size(); ++i) {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> c3;
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c6;
    Mat15& s = (*sigma)[i];
    covariance.GetCovarianceBlockInTangentSpace(nodes[i].p, nodes[i].p, c3.data());
    s.block<3, 3>(0, 0) = c3;
    covariance.GetCovarianceBlockInTangentSpace(nodes[i].q, nodes[i].q, c3.data());
    s.block<3, 3>(3, 3) = c3;
    covariance.GetCovarianceBlockInTangentSpace(nodes[i].v, nodes[i].v, c3.data());
    s.block<3, 3>(6, 6) = c3;
    covariance.GetCovarianceBlockInTangentSpace(nodes[i].b, nodes[i].b, c6.data());
    s.block<6, 6>(9, 9) = c6;
  }
  return true;
}

Vec3 StdOf(const Mat3& cov) { return cov.diagonal().cwiseMax(0.0).cwiseSqrt(); }

// Marginal std of a node in NED from its tangent covariance (p, delta, v, b in ECEF).
void FillStd(const Mat15& sigma, SmoothedState* out) {
  const Mat3 R_ne = earth::RotationEcefFromNed(out->state.llh.x(), out->state.llh.y()).transpose();
  out->pos_std_ned_m = StdOf(R_ne * sigma.block<3, 3>(0, 0) * R_ne.transpose());
  out->att_std_ned_rad = StdOf(R_ne * sigma.block<3, 3>(3, 3) * R_ne.transpose());
  out->vel_std_ned_mps = StdOf(R_ne * sigma.block<3, 3>(6, 6) * R_ne.transpose());
  out->gyro_bias_std = StdOf(sigma.block<3, 3>(9, 9));
  out->accel_bias_std = StdOf(sigma.block<3, 3>(12, 12));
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
      imu[k] = RemoveBias(imu[k], dt, b.head<3>(), b.tail<3>());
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

}  // namespace

SmootherResult Smooth(const SmootherInput& input, const SmootherOptions& options) {
  const Clock::time_point t_begin = Clock::now();
  imu::ImuSeriesSource series_source(input.imu);
  imu::ImuSource& source = input.imu_source ? *input.imu_source : series_source;
  const imu::ImuSeries* series = source.Series();
  ValidateInput(input, options, source);
  SmootherResult result;

  // ---- Still intervals (land vehicles), node candidates.
  const GuessInterpolator guess(input.initial_guess);
  const VehicleConstraints& vc = options.vehicle;
  result.still_intervals = StillIntervals(input, options, guess, series);
  std::vector<double> extra_node_times;
  for (const ins::StillInterval& iv : result.still_intervals) {
    extra_node_times.push_back(iv.t_start_s);
    extra_node_times.push_back(iv.t_end_s);
  }
  const NodePlan plan = PlanNodes(input, options, source.Span(), extra_node_times);

  // ---- Nodes and preintegration in one pass over the records: each node's initial value
  // and bias linearisation point from the guess, the interval after it integrated at that
  // point. The records are kept only for the vehicle factors between the nodes.
  const Clock::time_point t_pre = Clock::now();
  const bool interval_factors = (vc.zero_velocity && vc.zero_velocity_interval_s > 0.0) ||
                                (vc.non_holonomic && vc.nhc_interval_s > 0.0) ||
                                (vc.odometer && vc.odometer_interval_s > 0.0);
  PreintegrationOptions pre_opt;
  pre_opt.coning_sculling = options.coning_sculling;
  pre_opt.keep_records = interval_factors;
  std::vector<NodeBlocks> nodes;
  std::vector<Vec6> lin_bias;
  std::vector<Preintegration> pre;
  std::optional<Preintegration> open;
  std::vector<size_t> node_of_candidate;
  const std::vector<double> t_nodes = WalkNodes(
      &source, plan.candidates, options.min_node_interval_s, &node_of_candidate,
      "preintegration", &options.progress,
      [&](size_t i, const imu::ImuSample& prev, double prev_dt, bool) {
        EcefState e;
        Vec6 b;
        guess.At(prev.t_s, &e, &b);
        NodeBlocks nb;
        Eigen::Map<Vec3>{nb.p} = e.p_e;
        Eigen::Map<Quat>{nb.q} = e.q_eb;
        Eigen::Map<Vec3>{nb.v} = e.v_e;
        Eigen::Map<Vec6>{nb.b} = b;
        nodes.push_back(nb);
        lin_bias.push_back(b);
        if (i > 0) pre.push_back(std::move(*open));
        open.emplace(input.noise, b.head<3>(), b.tail<3>(), prev, prev_dt, pre_opt);
      },
      [&](const imu::ImuSample& s, bool) { open->Integrate(s); });
  open.reset();
  const size_t num_nodes = t_nodes.size();
  if (num_nodes < 2) throw Error("smoother: fewer than 2 nodes");
  std::vector<std::pair<size_t, size_t>> gnss_nodes;  // (fix, node)
  gnss_nodes.reserve(plan.gnss.size());
  for (const auto& [fix, c] : plan.gnss) gnss_nodes.emplace_back(fix, node_of_candidate[c]);
  // The node times as candidates that the later passes meet exactly.
  std::vector<NodeCandidate> node_times;
  node_times.reserve(num_nodes);
  for (double t : t_nodes) node_times.push_back({t, kSameTimeS});
  result.preintegration_time_s = Seconds(t_pre, Clock::now());

  // ---- Problem.
  ceres::Problem::Options popt;
  popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  LeftQuaternionManifold manifold;
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.gnss_loss == RobustLoss::kHuber) {
    loss = std::make_unique<ceres::HuberLoss>(options.gnss_loss_scale);
  } else if (options.gnss_loss == RobustLoss::kCauchy) {
    loss = std::make_unique<ceres::CauchyLoss>(options.gnss_loss_scale);
  }
  std::vector<double*> ordered_blocks;
  ordered_blocks.reserve(4 * num_nodes);
  for (NodeBlocks& nb : nodes) {
    problem.AddParameterBlock(nb.p, 3);
    problem.AddParameterBlock(nb.q, 4, &manifold);
    problem.AddParameterBlock(nb.v, 3);
    problem.AddParameterBlock(nb.b, 6);
    ordered_blocks.insert(ordered_blocks.end(), {nb.p, nb.q, nb.v, nb.b});
  }
  std::vector<ImuFactor*> imu_factors;
  imu_factors.reserve(num_nodes - 1);
  const imu::ImuNoise& noise = input.noise;
  const Vec3 kNoPrior = Vec3::Constant(std::numeric_limits<double>::infinity());
  const Vec3 initial_gyro_bias_std = input.use_prior ? input.prior.gyro_bias_std : kNoPrior;
  const Vec3 initial_accel_bias_std = input.use_prior ? input.prior.accel_bias_std : kNoPrior;
  for (size_t i = 0; i + 1 < num_nodes; ++i) {
    auto* f = new ImuFactor(std::move(pre[i]), options.earth_rotation);
    imu_factors.push_back(f);
    NodeBlocks& a = nodes[i];
    NodeBlocks& b = nodes[i + 1];
    problem.AddResidualBlock(f, nullptr, {a.p, a.q, a.v, a.b, b.p, b.q, b.v});
    // Bias transition over T: the estimators' bias model of imu/ (the turn-on part of the
    // prior's bias std is a constant, only the in-run share reverts, as in the KF), with the
    // floors of SmootherOptions.
    const double T = t_nodes[i + 1] - t_nodes[i];
    const imu::BiasTransition tg = imu::BiasStepTransition(
        noise.gyro_bias_std, initial_gyro_bias_std, noise.gyro_bias_rw, noise.corr_time_s, T);
    const imu::BiasTransition ta = imu::BiasStepTransition(
        noise.accel_bias_std, initial_accel_bias_std, noise.accel_bias_rw, noise.corr_time_s, T);
    const double floor_g = options.min_gyro_bias_rw * options.min_gyro_bias_rw * T;
    const double floor_a = options.min_accel_bias_rw * options.min_accel_bias_rw * T;
    Vec6 phi, sigma_d;
    phi << tg.phi, ta.phi;
    sigma_d << tg.variance.cwiseMax(floor_g).cwiseSqrt(), ta.variance.cwiseMax(floor_a).cwiseSqrt();
    problem.AddResidualBlock(new BiasFactor(phi, sigma_d), nullptr, a.b, b.b);
  }
  pre.clear();
  for (const auto& [fix_index, node_index] : gnss_nodes) {
    NodeBlocks& nb = nodes[node_index];
    problem.AddResidualBlock(new GnssFactor(input.gnss[fix_index], input.lever_arm_b), loss.get(),
                             nb.p, nb.q);
  }
  result.num_gnss_used = static_cast<int>(gnss_nodes.size());
  result.num_gnss_skipped = plan.skipped;
  if (input.use_prior) {
    const NodePrior& pr = input.prior;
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
    NodeBlocks& nb = nodes[0];
    problem.AddResidualBlock(new PriorFactor(pe), nullptr, {nb.p, nb.q, nb.v, nb.b});
  }

  // ---- Land-vehicle constraints (VehicleConstraints).
  double mounting[3];
  Eigen::Map<Vec3>{mounting} = vc.mounting_rpy_rad;
  double odometer_scale[1] = {vc.odometer_scale};
  bool uses_mounting = false, uses_odometer = false;
  for (size_t i = 0; i < num_nodes; ++i) {
    NodeBlocks& nb = nodes[i];
    size_t which = 0;
    const bool still = ins::InStillInterval(result.still_intervals, t_nodes[i], &which);
    if (vc.zero_angular_rate && still && i + 1 < num_nodes) {
      size_t next = 0;
      if (ins::InStillInterval(result.still_intervals, t_nodes[i + 1], &next) && next == which) {
        problem.AddResidualBlock(new ZeroAngularRateFactor(vc.zero_angular_rate_std_rad_per_s,
                                                           t_nodes[i + 1] - t_nodes[i]),
                                 nullptr, nb.q, nodes[i + 1].q);
        ++result.num_zero_angular_rate;
      }
    }
    if (vc.zero_velocity && still) {
      problem.AddResidualBlock(new ZeroVelocityFactor(vc.zero_velocity_std_mps), nullptr, nb.v);
      ++result.num_zero_velocity;
      continue;
    }
    if (!vc.non_holonomic && !vc.odometer) continue;
    const NodeRates rates = RatesAround(*series, t_nodes[i], vc.measurement_window_s);
    const Mat3 R_eb = Eigen::Map<const Quat>(nb.q).normalized().toRotationMatrix();
    const Vec3 omega_eb_b =
        rates.omega_ib_b - lin_bias[i].head<3>() - R_eb.transpose() * earth::EarthRateEcef();
    if (vc.non_holonomic) {
      problem.AddResidualBlock(
          new NonHolonomicFactor(omega_eb_b, vc.lever_arm_b, vc.nhc_lateral_std_mps,
                                 vc.nhc_vertical_std_mps),
          nullptr, nb.q, nb.v, mounting);
      ++result.num_nhc;
      uses_mounting = true;
    }
    if (vc.odometer) {
      problem.AddResidualBlock(new OdometerFactor(rates.wheel_speed_mps, omega_eb_b, vc.lever_arm_b,
                                                  vc.odometer_std_mps),
                               nullptr, nb.q, nb.v, mounting, odometer_scale);
      ++result.num_odometer;
      uses_mounting = uses_odometer = true;
    }
  }
  // ZUPT, NHC and odometer between the nodes, every zero_velocity_interval_s / nhc_interval_s /
  // odometer_interval_s after each node (factors.h, IntervalPoint): the preintegration from
  // node i stopped there.
  const double dt_zupt = vc.zero_velocity ? vc.zero_velocity_interval_s : 0.0;
  const double dt_nhc = vc.non_holonomic ? vc.nhc_interval_s : 0.0;
  const double dt_odo = vc.odometer ? vc.odometer_interval_s : 0.0;
  if (dt_zupt > 0.0 || dt_nhc > 0.0 || dt_odo > 0.0) {
    PreintegrationOptions popt;
    popt.coning_sculling = options.coning_sculling;
    const Vec3 omega_e = options.earth_rotation ? earth::EarthRateEcef() : Vec3::Zero();
    for (size_t i = 0; i + 1 < num_nodes; ++i) {
      const double T = t_nodes[i + 1] - t_nodes[i];
      const Preintegration& full = imu_factors[i]->preintegration();
      const std::vector<imu::ImuSample>& rec = full.records();
      const std::vector<double>& dts = full.record_dts();
      if (rec.size() < 3) continue;
      NodeBlocks& nb = nodes[i];
      const Vec3 g_i = earth::GravityEcef(Eigen::Map<const Vec3>(nb.p));
      const Mat3 R_i = Eigen::Map<const Quat>(nb.q).normalized().toRotationMatrix();
      Preintegration part(noise, full.gyro_bias(), full.accel_bias(), rec[0], dts[0], popt);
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
        const double t = t_nodes[i] + tau;
        if (vc.zero_velocity && ins::InStillInterval(result.still_intervals, t)) {
          if (zupt_due) {
            const IntervalPoint point =
                MakeIntervalPoint(part, g_i, omega_e, Vec3::Zero());
            problem.AddResidualBlock(
                new ZeroVelocityIntervalFactor(point, vc.zero_velocity_std_mps), nullptr,
                {nb.q, nb.v, nb.b});
            ++result.num_zero_velocity_between_nodes;
          }
          continue;  // no NHC or odometer with the ZUPT
        }
        if (!nhc_due && !odo_due) continue;
        const NodeRates rates = RatesAround(*series, t, vc.measurement_window_s);
        const Mat3 R_t = R_i * part.delta_R();  // Earth rotation over < T is below 1e-4 rad
        const Vec3 omega_eb_b =
            rates.omega_ib_b - full.gyro_bias() - R_t.transpose() * earth::EarthRateEcef();
        const IntervalPoint point = MakeIntervalPoint(part, g_i, omega_e, omega_eb_b);
        if (nhc_due) {
          problem.AddResidualBlock(
              new NonHolonomicIntervalFactor(point, vc.lever_arm_b, vc.nhc_lateral_std_mps,
                                             vc.nhc_vertical_std_mps),
              nullptr, {nb.q, nb.v, nb.b, mounting});
          ++result.num_nhc_between_nodes;
          uses_mounting = true;
        }
        if (odo_due) {
          problem.AddResidualBlock(new OdometerIntervalFactor(point, rates.wheel_speed_mps,
                                                              vc.lever_arm_b, vc.odometer_std_mps),
                                   nullptr, {nb.q, nb.v, nb.b, mounting, odometer_scale});
          ++result.num_odometer_between_nodes;
          uses_mounting = uses_odometer = true;
        }
      }
    }
  }
  // Estimated global blocks, in the order of their covariance columns.
  std::vector<std::pair<double*, int>> globals;
  if (uses_mounting) {
    if (vc.estimate_mounting) {
      problem.AddResidualBlock(new ParameterPriorFactor(vc.mounting_rpy_rad, vc.mounting_std_rad),
                               nullptr, mounting);
      globals.emplace_back(mounting, 3);
    } else {
      problem.SetParameterBlockConstant(mounting);
    }
  }
  if (uses_odometer) {
    if (vc.estimate_odometer_scale) {
      problem.AddResidualBlock(
          new ParameterPriorFactor(Eigen::VectorXd::Constant(1, vc.odometer_scale),
                                   Eigen::VectorXd::Constant(1, vc.odometer_scale_std)),
          nullptr, odometer_scale);
      globals.emplace_back(odometer_scale, 1);
    } else {
      problem.SetParameterBlockConstant(odometer_scale);
    }
  }
  int num_global = 0;
  for (const auto& g : globals) {
    ordered_blocks.push_back(g.first);
    num_global += g.second;
  }

  // ---- Solve, integrating again the intervals whose bias moved too far.
  const Clock::time_point t_solve = Clock::now();
  ceres::Solver::Options sopt;
  sopt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  sopt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  sopt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  sopt.initial_trust_region_radius = options.initial_trust_region_radius;
  sopt.max_num_iterations = options.max_iterations;
  sopt.function_tolerance = options.function_tolerance;
  sopt.gradient_tolerance = options.gradient_tolerance;
  sopt.parameter_tolerance = options.parameter_tolerance;
  sopt.num_threads = std::max(1, options.num_threads);
  sopt.minimizer_progress_to_stdout = options.verbose;
  sopt.logging_type = options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  // Solver iterations to the progress display.
  struct ProgressCallback : public ceres::IterationCallback {
    const SmootherOptions* options = nullptr;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
      options->progress("solver", std::min(1.0, static_cast<double>(it.iteration) /
                                                     std::max(1, options->max_iterations)));
      return ceres::SOLVER_CONTINUE;
    }
  } progress_callback;
  progress_callback.options = &options;
  if (options.progress) sopt.callbacks.push_back(&progress_callback);
  ceres::Solver::Summary summary;
  for (int round = 0;; ++round) {
    ceres::Solve(sopt, &problem, &summary);
    if (round == 0) result.initial_cost = summary.initial_cost;
    result.iterations += static_cast<int>(summary.iterations.size()) - 1;
    ++result.solves;
    if (!summary.IsSolutionUsable()) {
      throw Error("smoother: Ceres failed: " + summary.message);
    }
    if (!std::isfinite(summary.initial_cost) || !std::isfinite(summary.final_cost)) {
      throw Error("smoother: the cost is not finite (initial " +
                  std::to_string(summary.initial_cost) + ", final " +
                  std::to_string(summary.final_cost) +
                  "): a GNSS std or a noise figure near zero, or a non-finite initial guess");
    }
    if (round >= options.max_repropagation_rounds) break;
    // Intervals whose bias moved too far: integrated again at the node's bias, in one more
    // pass over the records.
    std::vector<char> moved_flag(num_nodes, 0);
    int moved = 0;
    for (size_t i = 0; i + 1 < num_nodes; ++i) {
      const Eigen::Map<const Vec6> b(nodes[i].b);
      const Preintegration& p = imu_factors[i]->preintegration();
      const double dg = (b.head<3>() - p.gyro_bias()).cwiseAbs().maxCoeff();
      const double da = (b.tail<3>() - p.accel_bias()).cwiseAbs().maxCoeff();
      if (dg > options.repropagate_gyro_bias_rad_per_s ||
          da > options.repropagate_accel_bias_mps2) {
        moved_flag[i] = 1;
        ++moved;
      }
    }
    if (moved > 0) {
      std::optional<Preintegration> again;
      WalkNodes(
          &source, node_times, 0.0, nullptr, "preintegration", nullptr,
          [&](size_t i, const imu::ImuSample& prev, double prev_dt, bool) {
            if (i > 0 && moved_flag[i - 1]) imu_factors[i - 1]->Replace(std::move(*again));
            again.reset();
            if (i + 1 < num_nodes && moved_flag[i]) {
              const Eigen::Map<const Vec6> b(nodes[i].b);
              again.emplace(input.noise, b.head<3>(), b.tail<3>(), prev, prev_dt, pre_opt);
            }
          },
          [&](const imu::ImuSample& s, bool) {
            if (again) again->Integrate(s);
          });
    }
    result.repropagated_intervals += moved;
    if (moved == 0) break;
  }
  result.final_cost = summary.final_cost;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.solver_report = summary.BriefReport();
  result.solve_time_s = Seconds(t_solve, Clock::now());

  // ---- Nodes and their marginal std.
  const Clock::time_point t_cov = Clock::now();
  result.nodes.resize(num_nodes);
  for (size_t i = 0; i < num_nodes; ++i) {
    SmoothedState& s = result.nodes[i];
    const Eigen::Map<const Vec6> b(nodes[i].b);
    s.state = FromEcef(t_nodes[i], Eigen::Map<const Vec3>(nodes[i].p),
                       Eigen::Map<const Quat>(nodes[i].q).normalized(),
                       Eigen::Map<const Vec3>(nodes[i].v));
    s.gyro_bias = b.head<3>();
    s.accel_bias = b.tail<3>();
  }
  result.mounting_rpy_rad = Eigen::Map<const Vec3>(mounting);
  result.odometer_scale = odometer_scale[0];
  std::vector<Mat15> sigma;
  Eigen::MatrixXd sigma_global;
  if (options.covariance == CovarianceMethod::kBlockTridiagonal) {
    ChainInfo info;
    result.covariance_ok =
        ChainInformation(&problem, ordered_blocks, num_nodes, num_global, &info) &&
        ChainMarginals(std::move(info), &sigma, &sigma_global);
  } else if (options.covariance == CovarianceMethod::kCeresSparseQr) {
    result.covariance_ok = CeresMarginals(&problem, nodes, globals, &sigma, &sigma_global);
  }
  if (result.covariance_ok) {
    for (size_t i = 0; i < num_nodes; ++i) FillStd(sigma[i], &result.nodes[i]);
    int offset = 0;
    for (const auto& g : globals) {
      const Eigen::VectorXd sd =
          sigma_global.diagonal().segment(offset, g.second).cwiseMax(0.0).cwiseSqrt();
      if (g.first == mounting) result.mounting_rpy_std_rad = sd;
      if (g.first == odometer_scale) result.odometer_scale_std = sd[0];
      offset += g.second;
    }
  }
  result.covariance_time_s = Seconds(t_cov, Clock::now());

  // ---- Dense output at the IMU record times: one more pass over the records, each interval
  // propagated from its node once its records are in.
  const Clock::time_point t_out = Clock::now();
  if (options.dense_output) {
    ins::StrapdownOptions so;
    so.earth_rotation = options.earth_rotation;
    so.coning_sculling = options.coning_sculling;
    if (!options.dense_sink) result.dense.reserve(source.Span().count);
    auto emit = [&](const SmoothedState& out) {
      if (options.dense_sink) {
        options.dense_sink(out);
      } else {
        result.dense.push_back(out);
      }
    };
    std::vector<imu::ImuSample> rec;  // the interval's records: rec[0] ends at its node
    std::vector<double> dts;
    std::vector<char> at_record;
    std::vector<ins::NavState> path;
    // Propagates interval i (nodes i, i+1) through rec and emits its epochs.
    auto interval = [&](size_t i) {
      const SmoothedState& a = result.nodes[i];
      const SmoothedState& b = result.nodes[i + 1];
      path.clear();
      ins::NavState s = a.state;
      for (size_t k = 1; k < rec.size(); ++k) {
        const imu::ImuSample prev = RemoveBias(rec[k - 1], dts[k - 1], a.gyro_bias, a.accel_bias);
        const imu::ImuSample cur = RemoveBias(rec[k], dts[k], a.gyro_bias, a.accel_bias);
        s = ins::StrapdownStep(s, prev, dts[k - 1], cur, so);
        path.push_back(s);
      }
      if (path.empty()) return;
      // End-point mismatch at node i+1 in its NED frame, spread linearly over the interval:
      // over one interval the local NED frames differ by ~|v| T / R (1e-5 rad), so applying
      // the node's NED correction at every epoch is exact far below a millimetre.
      const ins::NavState& end = path.back();
      const Vec3 dr_n = earth::NedOffset(end.llh, b.state.llh);
      const Vec3 dv_n = b.state.v_n - end.v_n;
      const Vec3 dphi_n = math::LogQuat(b.state.q_nb * end.q_nb.conjugate());
      const Vec3 dllh = earth::LlhRatePerNed(end.llh.x(), end.llh.z()).cwiseProduct(dr_n);
      const double T = b.state.t_s - a.state.t_s;
      for (size_t k = 0; k < path.size(); ++k) {
        if (!at_record[k + 1]) continue;
        const double alpha = std::clamp((path[k].t_s - a.state.t_s) / T, 0.0, 1.0);
        SmoothedState out;
        if (k + 1 == path.size()) {
          out = b;
        } else {
          out.state.llh = path[k].llh + alpha * dllh;
          if (std::abs(out.state.llh.y()) > math::kPi) {
            out.state.llh.y() = math::WrapPi(out.state.llh.y());
          }
          out.state.v_n = path[k].v_n + alpha * dv_n;
          out.state.q_nb = (math::ExpQuat(alpha * dphi_n) * path[k].q_nb).normalized();
          out.gyro_bias = (1.0 - alpha) * a.gyro_bias + alpha * b.gyro_bias;
          out.accel_bias = (1.0 - alpha) * a.accel_bias + alpha * b.accel_bias;
          auto lerp = [alpha](const Vec3& x, const Vec3& y) {
            return (1.0 - alpha) * x + alpha * y;
          };
          out.pos_std_ned_m = lerp(a.pos_std_ned_m, b.pos_std_ned_m);
          out.vel_std_ned_mps = lerp(a.vel_std_ned_mps, b.vel_std_ned_mps);
          out.att_std_ned_rad = lerp(a.att_std_ned_rad, b.att_std_ned_rad);
          out.gyro_bias_std = lerp(a.gyro_bias_std, b.gyro_bias_std);
          out.accel_bias_std = lerp(a.accel_bias_std, b.accel_bias_std);
        }
        out.state.t_s = path[k].t_s;
        emit(out);
      }
    };
    WalkNodes(
        &source, node_times, 0.0, nullptr, "output", &options.progress,
        [&](size_t i, const imu::ImuSample& prev, double prev_dt, bool at_rec) {
          if (i == 0) {
            if (at_rec) emit(result.nodes.front());
          } else {
            interval(i - 1);
          }
          rec.assign(1, prev);
          dts.assign(1, prev_dt);
          at_record.assign(1, at_rec ? 1 : 0);
        },
        [&](const imu::ImuSample& s, bool at_rec) {
          dts.push_back(s.t_s - rec.back().t_s);
          rec.push_back(s);
          at_record.push_back(at_rec ? 1 : 0);
        });
  }
  result.output_time_s = Seconds(t_out, Clock::now());
  result.total_time_s = Seconds(t_begin, Clock::now());
  return result;
}

}  // namespace memsgins::graph
