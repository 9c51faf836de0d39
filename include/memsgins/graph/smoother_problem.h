// The smoother's Ceres problem, built factor by factor (smoother.h has the model).
//
// graph::Smooth is a short driver over this class: construct (nodes and the preintegration
// between them), add the factors, Solve, Marginals, then DenseOutput. The header is public,
// though the pipeline calls only Smooth, so that the graph tests can build a problem with
// one factor type at a time.
//
// Adding a factor: its cost function in factors.h / factors.cc, one Add* member here that
// adds its residual blocks (and counts them in result()), a call to it in Smooth (or in
// AddVehicleAtNodes / AddVehicleInInterval for a vehicle factor), and a test. The order of
// the Add* calls is the order of the residual blocks, which fixes the order of the sums in
// J^T J and the cost, and so the bits of the solution: a new factor goes after the others.
#pragma once

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "memsgins/graph/factors.h"
#include "memsgins/graph/preintegration.h"
#include "memsgins/graph/rotation_manifold.h"
#include "memsgins/graph/smoother.h"
#include "memsgins/imu/imu_source.h"

namespace memsgins::graph {

// The options of the smoother's Ceres solve, as SmootherOptions::configure_solver sees them.
struct CeresSolverOptions : public ceres::Solver::Options {};

// A node's parameter blocks (factors.h).
struct NodeBlocks {
  double p[3];
  double q[4];
  double v[3];
  double b[6];
};

class SmootherProblem {
 public:
  // Checks the input (throws memsgins::Error as Smooth does), finds the still intervals,
  // places the nodes and integrates the IMU between them in one pass over the records (each
  // node's initial value and bias linearisation point from the initial guess), and adds the
  // nodes' parameter blocks. No factors yet. `input` and `options` must outlive the problem.
  SmootherProblem(const SmootherInput& input, const SmootherOptions& options);
  ~SmootherProblem();
  SmootherProblem(const SmootherProblem&) = delete;
  SmootherProblem& operator=(const SmootherProblem&) = delete;

  // ---- Factors (factors.h). Each adds its residual blocks and counts them in result().
  // For every interval: AddImuFactor(i), then AddBiasFactor(i).
  void AddImuChain();
  // ImuFactor between nodes i and i + 1 (the interval's preintegration moves into it).
  void AddImuFactor(size_t i);
  // BiasFactor between nodes i and i + 1: the bias transition over their interval.
  void AddBiasFactor(size_t i);
  // A GnssFactor (with SmootherOptions::gnss.loss) at the node of each fix in the node span.
  void AddGnss();
  // A GnssVelocityFactor (same loss) at the node of each fix with a velocity, when
  // SmootherOptions::gnss.use_velocity.
  void AddGnssVelocity();
  // PriorFactor on the first node (SmootherInput::prior).
  void AddPrior();
  // Land-vehicle factors at the nodes (VehicleConstraints), node by node: ZARU to the next
  // node in the same still interval; ZUPT in a still interval, else NHC and odometer.
  void AddVehicleAtNodes();
  // ZeroAngularRateFactor between nodes i and i + 1 when both lie in still interval `which`.
  void AddZeroAngularRate(size_t i, size_t which);
  void AddZeroVelocity(size_t i);
  // omega_eb_b: the body rate relative to the Earth at the node [rad/s] (NodeRate).
  void AddNonHolonomic(size_t i, const Vec3& omega_eb_b);
  void AddOdometer(size_t i, double wheel_speed_mps, const Vec3& omega_eb_b);
  // The body rate relative to the Earth at node i (the mean gyro rate around it less the
  // node's bias guess and the Earth rate) and the mean wheel speed there.
  struct NodeRate {
    Vec3 omega_eb_b = Vec3::Zero();
    double wheel_speed_mps = 0.0;
  };
  NodeRate RateAtNode(size_t i) const;
  // ZUPT, NHC and odometer between the nodes (AddVehicleInInterval for every interval).
  void AddVehicleBetweenNodes();
  // Every dt_zupt_s / dt_nhc_s / dt_odo_s (0: none) after node i, through the interval's
  // preintegration stopped there (factors.h IntervalPoint). Needs the interval's records
  // (kept when an interval factor is enabled in the options).
  void AddVehicleInInterval(size_t i, double dt_zupt_s, double dt_nhc_s, double dt_odo_s);
  void AddZeroVelocityBetween(size_t i, const IntervalPoint& point);
  void AddNonHolonomicBetween(size_t i, const IntervalPoint& point);
  void AddOdometerBetween(size_t i, const IntervalPoint& point, double wheel_speed_mps);
  // The priors of the mounting and the odometer scale when estimated, else held constant
  // (for the blocks that a factor uses); after the vehicle factors.
  void AddVehicleParameterPriors();

  // ---- Solution.
  // Levenberg-Marquardt (SmootherOptions, then SmootherOptions::configure_solver), integrating
  // again the intervals whose bias moved too far and solving again. Throws memsgins::Error
  // when Ceres fails or the cost is not finite.
  void Solve();
  // The optimised nodes into result().nodes, with their marginal std
  // (SmootherOptions::covariance), and the mounting and odometer scale.
  void Marginals();

  size_t num_nodes() const { return t_nodes_.size(); }
  const std::vector<double>& node_times() const { return t_nodes_; }
  // The preintegration of interval i (nodes i, i + 1), in its ImuFactor once added.
  const Preintegration& Interval(size_t i) const;
  imu::ImuSource* source() const { return source_; }
  ceres::Problem& problem() { return problem_; }
  const SmootherResult& result() const { return result_; }
  // The result so far (the problem keeps its solution blocks; result() is then empty).
  SmootherResult TakeResult() { return std::move(result_); }

 private:
  void Preintegrate();
  void AddParameterBlocks();
  // Integrates again the intervals whose bias moved from its linearisation point by more
  // than the thresholds (one pass over the records); returns their number.
  int Repreintegrate();

  const SmootherInput& input_;
  const SmootherOptions& options_;
  imu::ImuSeriesSource series_source_;
  imu::ImuSource* source_;
  const imu::ImuSeries* series_;
  SmootherResult result_;

  PreintegrationOptions pre_options_;
  std::vector<NodeBlocks> nodes_;
  std::vector<Vec6> lin_bias_;              // bias linearisation point of each node's guess
  std::vector<Vec3> node_omega_ib_b_;       // gyro rate of the record ending at each node
  std::vector<double> t_nodes_;
  std::vector<std::pair<size_t, size_t>> gnss_nodes_;  // (fix, node)
  std::vector<Preintegration> pre_;         // interval i until its ImuFactor takes it
  std::vector<ImuFactor*> imu_factors_;     // owned by problem_; null until added

  LeftQuaternionManifold manifold_;
  std::unique_ptr<ceres::LossFunction> gnss_loss_;
  ceres::Problem problem_;
  std::vector<double*> ordered_blocks_;  // nodes' (p, q, v, b), then the estimated globals
  // Global blocks of the vehicle factors, shared by the whole mission.
  double mounting_[3];
  double odometer_scale_[1];
  bool uses_mounting_ = false, uses_odometer_ = false;
  std::vector<std::pair<double*, int>> globals_;  // estimated, in covariance column order
};

// The dense output (smoother.h): at every IMU record time from the first to the last node,
// the IMU propagated from each node (its biases removed) with ins::StrapdownStep, the
// end-point mismatch at the next node spread linearly over the interval, the std
// interpolated linearly; one more pass over the records of `source`. Each epoch goes to
// options.dense_sink when set, else into *dense.
void DenseOutput(imu::ImuSource* source, const SmootherOptions& options,
                 const std::vector<SmoothedState>& nodes, std::vector<SmoothedState>* dense);

}  // namespace memsgins::graph
