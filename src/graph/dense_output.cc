#include <algorithm>
#include <cmath>
#include <vector>

#include "memsgins/earth/earth.h"
#include "memsgins/graph/smoother_problem.h"
#include "memsgins/imu/error_model.h"
#include "memsgins/ins/strapdown.h"
#include "smoother_internal.h"

namespace memsgins::graph {
namespace {

using internal::kSameTimeS;
using internal::NodeCandidate;
using internal::WalkNodes;

// The records of one interval as the walk delivers them: rec[0] ends at the interval's first
// node, dts their lengths, at_record whether each ends at an IMU record time (not a split).
struct IntervalRecords {
  std::vector<imu::ImuSample> rec;
  std::vector<double> dts;
  std::vector<char> at_record;
};

// Propagates the interval between nodes a and b through its records and emits its epochs
// (those at IMU record times; the last one is b itself).
template <class Emit>
void PropagateInterval(const SmoothedState& a, const SmoothedState& b, const IntervalRecords& r,
                       const ins::StrapdownOptions& so, std::vector<ins::NavState>* path,
                       Emit emit) {
  const std::vector<imu::ImuSample>& rec = r.rec;
  const std::vector<double>& dts = r.dts;
  path->clear();
  ins::NavState s = a.state;
  // The records less node a's biases (the smoother estimates no scale factors).
  const imu::ImuCorrection bias = imu::MakeImuCorrection(a.gyro_bias, a.accel_bias);
  for (size_t k = 1; k < rec.size(); ++k) {
    const imu::ImuSample prev = imu::CorrectImu(rec[k - 1], dts[k - 1], bias);
    const imu::ImuSample cur = imu::CorrectImu(rec[k], dts[k], bias);
    s = ins::StrapdownStep(s, prev, dts[k - 1], cur, so);
    path->push_back(s);
  }
  if (path->empty()) return;
  // End-point mismatch at node i+1 in its NED frame, spread linearly over the interval:
  // over one interval the local NED frames differ by ~|v| T / R (1e-5 rad), so applying
  // the node's NED correction at every epoch is exact far below a millimetre.
  const ins::NavState& end = path->back();
  const Vec3 dr_n = earth::NedOffset(end.llh, b.state.llh);
  const Vec3 dv_n = b.state.v_n - end.v_n;
  const Vec3 dphi_n = math::LogQuat(b.state.q_nb * end.q_nb.conjugate());
  const Vec3 dllh = earth::LlhRatePerNed(end.llh.x(), end.llh.z()).cwiseProduct(dr_n);
  const double T = b.state.t_s - a.state.t_s;
  for (size_t k = 0; k < path->size(); ++k) {
    if (!r.at_record[k + 1]) continue;
    const ins::NavState& p = (*path)[k];
    const double alpha = std::clamp((p.t_s - a.state.t_s) / T, 0.0, 1.0);
    SmoothedState out;
    if (k + 1 == path->size()) {
      out = b;
    } else {
      out.state.llh = p.llh + alpha * dllh;
      if (std::abs(out.state.llh.y()) > math::kPi) {
        out.state.llh.y() = math::WrapPi(out.state.llh.y());
      }
      out.state.v_n = p.v_n + alpha * dv_n;
      out.state.q_nb = (math::ExpQuat(alpha * dphi_n) * p.q_nb).normalized();
      out.gyro_bias = (1.0 - alpha) * a.gyro_bias + alpha * b.gyro_bias;
      out.accel_bias = (1.0 - alpha) * a.accel_bias + alpha * b.accel_bias;
      auto lerp = [alpha](const Vec3& x, const Vec3& y) { return (1.0 - alpha) * x + alpha * y; };
      out.pos_std_ned_m = lerp(a.pos_std_ned_m, b.pos_std_ned_m);
      out.vel_std_ned_mps = lerp(a.vel_std_ned_mps, b.vel_std_ned_mps);
      out.att_std_ned_rad = lerp(a.att_std_ned_rad, b.att_std_ned_rad);
      out.gyro_bias_std = lerp(a.gyro_bias_std, b.gyro_bias_std);
      out.accel_bias_std = lerp(a.accel_bias_std, b.accel_bias_std);
    }
    out.state.t_s = p.t_s;
    emit(out);
  }
}

}  // namespace

// One more pass over the records, each interval propagated from its node once its records
// are in.
void DenseOutput(imu::ImuSource* source, const SmootherOptions& options,
                 const std::vector<SmoothedState>& nodes, std::vector<SmoothedState>* dense) {
  ins::StrapdownOptions so;
  so.earth_rotation = options.earth_rotation;
  so.coning_sculling = options.coning_sculling;
  if (!options.dense_sink) dense->reserve(source->Span().count);
  auto emit = [&](const SmoothedState& out) {
    if (options.dense_sink) {
      options.dense_sink(out);
    } else {
      dense->push_back(out);
    }
  };
  // The node times as candidates that the walk meets exactly.
  std::vector<NodeCandidate> node_times;
  node_times.reserve(nodes.size());
  for (const SmoothedState& n : nodes) node_times.push_back({n.state.t_s, kSameTimeS});
  IntervalRecords r;
  std::vector<ins::NavState> path;
  WalkNodes(
      source, node_times, 0.0, nullptr, "output", &options.progress,
      [&](size_t i, const imu::ImuSample& prev, double prev_dt, bool at_rec) {
        if (i == 0) {
          if (at_rec) emit(nodes.front());
        } else {
          PropagateInterval(nodes[i - 1], nodes[i], r, so, &path, emit);
        }
        r.rec.assign(1, prev);
        r.dts.assign(1, prev_dt);
        r.at_record.assign(1, at_rec ? 1 : 0);
      },
      [&](const imu::ImuSample& s, bool at_rec) {
        r.dts.push_back(s.t_s - r.rec.back().t_s);
        r.rec.push_back(s);
        r.at_record.push_back(at_rec ? 1 : 0);
      });
}

}  // namespace memsgins::graph
