// Helpers shared by the smoother's passes over the IMU records (smoother_problem.cc,
// dense_output.cc): node candidates, the record walker that splits records at node times,
// and the walk across the nodes. Internal to graph/.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "memsgins/error.h"
#include "memsgins/imu/imu_sample.h"
#include "memsgins/imu/imu_source.h"
#include "memsgins/ins/strapdown.h"
#include "memsgins/math/so3.h"

namespace memsgins::graph::internal {

using math::Vec3;

// Times closer than this are the same instant (node times are snapped to IMU record times).
constexpr double kSameTimeS = 1e-9;
// A node time this close to an IMU record time is moved onto it (avoids a needless split).
constexpr double kSnapS = 1e-6;

using Clock = std::chrono::steady_clock;
// Wall seconds from a to b (the stage times of SmootherResult).
inline double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

inline std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6f", x);
  return buf;
}

// Node times before they meet the IMU (smoother.h, SmootherOptions): each candidate is moved
// onto the IMU record time nearest to it when that is within tol (WalkNodes), and the GNSS
// fixes attach to candidates.
struct NodeCandidate {
  double t = 0.0;
  double tol = 0.0;
};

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

}  // namespace memsgins::graph::internal
