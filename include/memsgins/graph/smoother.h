// The batch factor-graph smoother: the whole mission in one Ceres problem.
//
// Nodes sit at every GNSS epoch (any rate, any time tag: IMU records are split at node times)
// and at least every max_node_interval_s through outages. Each node holds ECEF position,
// attitude q_eb, velocity and the gyro / accelerometer biases (factors.h). Between
// consecutive nodes: an ImuFactor (preintegration.h, 9 residuals) and a BiasFactor (6: the
// Gauss-Markov / random-walk bias of ImuNoise, discretised by imu/); at GNSS nodes a
// GnssFactor with the lever arm (optionally robust); on the first node a PriorFactor. For
// land vehicles (VehicleConstraints, off by default): zero-velocity and zero-angular-rate
// factors in still intervals, non-holonomic and odometer factors elsewhere, with the IMU
// mounting and the odometer scale factor as parameter blocks shared by the whole mission.
// Solved with Levenberg-Marquardt, SPARSE_NORMAL_CHOLESKY on SuiteSparse, from the given
// initial trajectory (e.g. the KF / RTS output, interpolated to node times). When a node's
// bias estimate moves from its interval's linearisation point by more than the thresholds,
// that interval is integrated again and the problem re-solved.
//
// Outputs: the optimised nodes and, at every IMU record time between the first and last
// node, the IMU propagated from each node with ins::StrapdownStep (the node's biases
// removed) and made continuous by spreading the end-point mismatch at the next node linearly
// over the interval (position and velocity in the next node's NED, attitude as a NED
// rotation vector on the left). Marginal std per node (and of the mounting and odometer
// scale) from the inverse of J^T J at the solution (tangent space),
// turned into NED (attitude: the phi-angle of docs/CONVENTIONS.md), interpolated linearly in
// time to the dense epochs.
#pragma once

#include <limits>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include "memsgins/imu/error_model.h"
#include "memsgins/imu/imu_sample.h"
#include "memsgins/imu/imu_source.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/models.h"
#include "memsgins/ins/nav_state.h"
#include "memsgins/ins/still_detector.h"

namespace memsgins::graph {

using math::Vec3;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using ins::RobustLoss;  // ins/models.h
enum class CovarianceMethod {
  kNone,
  kBlockTridiagonal,  // exact marginals of the chain's block-tridiagonal J^T J (fast)
  kCeresSparseQr,     // ceres::Covariance, SPARSE_QR on SuiteSparse (slow; a cross-check)
};

// Land-vehicle constraints: the model both estimators share (ins/models.h VehicleModel), as
// the smoother applies it (factors.h has the equations). All off by default.
//  - Zero velocity (ZUPT): v_e = 0 at every node inside a still interval, std per ECEF axis,
//    and between the nodes every still_update_interval_s (ZeroVelocityIntervalFactor), so
//    that a stop carries the information of the KF's updates at that interval.
//  - Zero angular rate (ZARU): R_eb unchanged between consecutive nodes of one still
//    interval (the attitude change is the Earth's rotation only), std on the mean rate.
//  - Still intervals: SmootherInput::still_intervals when given (e.g. the pipeline's
//    ins::DetectStill), else detected inside Smooth with ins::DetectStill and
//    VehicleModel::still_detector on the IMU less the initial guess's biases (so give the guess the KF's biases),
//    the detector's bias prior widened by the node prior's bias std.
//    Either way each interval is shrunk by still_margin_s at both ends (a gentle start is
//    seen by the IMU only once the vehicle moves: the detection may run a few tenths of a
//    second into the motion), and the shrunk interval gets nodes at its start and end.
//  - Non-holonomic constraint (NHC): at every node without a ZUPT, the constraint point's
//    velocity in the vehicle frame has zero lateral (y) and vertical (z) components; and
//    between the nodes every nhc_interval_s (0: nodes only), outside the ZUPT intervals,
//    through the preintegration from the node before (factors.h NonHolonomicIntervalFactor).
//    Measured at the nodes only, a 1 Hz node rate would carry a tenth of the information of
//    the KF's 10 Hz updates with the same std (session measurements: the smoother's outage
//    drift with NHC 1.5x that of RTS; with the interval factors the two agree).
//  - Odometer: at every node without a ZUPT (and between the nodes every
//    odometer.interval_s, as for NHC), the constraint point's forward speed equals (1 + s)
//    times the wheel speed (ImuSample::odometer_mps averaged over the records ending within
//    +-measurement_window_s / 2 of the time), s a scale-factor error: estimated with a prior
//    N(odometer.scale, odometer.scale_std^2) when odometer.scale_std > 0, else held at
//    odometer.scale.
//  - Mounting: R_vb from mounting_rpy_rad (IMU -> vehicle, ZYX roll, pitch, yaw), held fixed
//    or estimated (one block for the whole mission, prior N(mounting_rpy_rad,
//    mounting_std_rad^2)). Forward motion makes pitch and yaw observable; roll is not (it
//    turns the lateral and vertical axes about the forward one, and both are constrained to
//    zero), so its estimate and std are those of the prior. With a wrong roll the pitch and
//    yaw estimates still give the right forward axis (they absorb the second-order
//    roll x pitch / roll x yaw coupling of the Euler angles).
//  - constraint_point_b_m: IMU centre -> constraint point (rear axle middle for a car), body
//    FRD [m].
// The gyro rate for the lever-arm term w x l is the mean over the same records as the wheel
// speed, less the node's initial bias guess and the Earth rate.
struct VehicleConstraints : ins::VehicleModel {
  double measurement_window_s = 0.1;
};

struct SmoothedState;
// ceres::Solver::Options, defined in smoother_problem.h (kept out of this header).
struct CeresSolverOptions;

struct SmootherOptions {
  // Node placement.
  double max_node_interval_s = 1.0;   // nodes at least this often (outages, sparse GNSS)
  double min_node_interval_s = 1e-3;  // a GNSS epoch closer than this to the previous node
                                      // is attached to it (time error < this)
  // Models.
  bool earth_rotation = true;   // Earth rate and Coriolis in the IMU factors and the output
  bool coning_sculling = true;  // two-sample terms of ins::CompensateConingSculling
  // Floors on the bias driving densities, so a bias with no modelled drift (tau = infinity
  // and no random walk) keeps a finite weight [rad/s/sqrt(s)], [m/s^2/sqrt(s)]. They sit below
  // the drift of every grade preset (a navigation-grade gyro's 0.003 deg/h over tau = 1 h
  // drives its bias with 3.4e-10 rad/s/sqrt(s)) so that they never loosen a modelled bias.
  double min_gyro_bias_rw = 1e-11;
  double min_accel_bias_rw = 1e-9;
  // The GNSS measurement model (ins/models.h); the smoother uses its robust loss.
  ins::GnssModel gnss;
  // Re-preintegration when |b_node - b_linearisation| exceeds these (max over axes).
  double repropagate_gyro_bias_rad_per_s = 1e-3;
  double repropagate_accel_bias_mps2 = 0.1;
  int max_repropagation_rounds = 3;
  // Solver.
  int max_iterations = 50;
  // Ceres' LM damping starts at 1 / radius. The problem is nearly linear once the attitude
  // is within a few degrees, so a large radius (little damping) converges in a few steps;
  // a step that fails is retried with more damping.
  double initial_trust_region_radius = 1e8;
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-14;  // relative to |x|, and ECEF positions are ~6.4e6 m
  int num_threads = 1;
  bool verbose = false;  // Ceres progress to stdout
  // Called with the Ceres solver options once the above (and the progress callback) are set,
  // before the first solve: overrides any of them (e.g. the linear solver); empty = none.
  std::function<void(CeresSolverOptions*)> configure_solver;
  // Called with a stage name ("preintegration", "solver") and its fraction done (the solver's:
  // iterations over max_iterations); empty = none.
  std::function<void(const std::string& stage, double fraction)> progress;
  // Outputs.
  CovarianceMethod covariance = CovarianceMethod::kBlockTridiagonal;
  bool dense_output = true;
  // When set (and dense_output), each dense epoch is passed here in time order instead of
  // being stored in SmootherResult::dense (a writer streaming it to a file).
  std::function<void(const SmoothedState&)> dense_sink;
  // Land vehicles.
  VehicleConstraints vehicle;
};

// A navigation state with the sensor biases estimated with it.
struct BiasedNavState {
  ins::NavState state;
  Vec3 gyro_bias = Vec3::Zero();   // [rad/s]
  Vec3 accel_bias = Vec3::Zero();  // [m/s^2]
};

// Prior on the first node (its own t_s is not used: it applies at the first node's time).
// Std are 1-sigma along north, east, down (attitude: the phi-angle); +infinity = no prior.
struct NodePrior {
  BiasedNavState value;
  Vec3 pos_std_ned_m = Vec3::Constant(10.0);
  Vec3 vel_std_ned_mps = Vec3::Constant(1.0);
  Vec3 att_std_ned_rad = Vec3::Constant(0.1);
  Vec3 gyro_bias_std = Vec3::Constant(1e-3);
  Vec3 accel_bias_std = Vec3::Constant(0.1);
};

struct SmootherInput {
  imu::ImuSeries imu;               // increments (deterministic errors already compensated)
  // When set, the records come from here instead of `imu` (which is then unused), read once
  // to integrate between the nodes, once for the dense output and once per
  // re-preintegration round: the smoother's memory then grows with the number of nodes, not
  // of IMU records. Vehicle constraints need the records in memory (source->Series()).
  imu::ImuSource* imu_source = nullptr;
  ins::GnssSeries gnss;             // antenna fixes; those outside the node span are skipped
  Vec3 lever_arm_b = Vec3::Zero();  // antenna in the body frame, FRD [m]
  imu::ImuNoise noise;              // ARW, VRW (> 0), bias model (as the KF's Q)
  // Initial guess, time-ordered (at IMU or node times), interpolated to the nodes: position
  // linearly in ECEF, velocity in ECEF, attitude by slerp of q_eb, biases linearly. The nodes
  // span [max(imu.front, guess.front), min(imu.back, guess.back)].
  std::vector<BiasedNavState> initial_guess;
  bool use_prior = true;
  NodePrior prior;
  // Still intervals for ZUPT / ZARU (sorted, non-overlapping, times only are used); absent:
  // detected inside Smooth when ZUPT or ZARU is enabled (VehicleConstraints).
  std::optional<std::vector<ins::StillInterval>> still_intervals;
};

// One output epoch. Std fields are NaN when no covariance was computed (or it failed).
struct SmoothedState {
  ins::NavState state;
  Vec3 gyro_bias = Vec3::Zero();
  Vec3 accel_bias = Vec3::Zero();
  Vec3 pos_std_ned_m = Vec3::Constant(kNaN);
  Vec3 vel_std_ned_mps = Vec3::Constant(kNaN);
  Vec3 att_std_ned_rad = Vec3::Constant(kNaN);
  Vec3 gyro_bias_std = Vec3::Constant(kNaN);
  Vec3 accel_bias_std = Vec3::Constant(kNaN);
};

// The outcome of the solve. Bad input and misuse throw memsgins::Error before any solve; a
// solve that fails numerically is a status, not an exception.
enum class SolverStatus {
  kConverged,     // Ceres reported CONVERGENCE in the last solve
  kNotConverged,  // stopped at the iteration limit: a usable solution, not the optimum
  kFailed,        // no usable solution (Ceres failed, or the cost is not finite): `failure`
                  // says why; nodes and dense output are empty
};
const char* ToString(SolverStatus status);

struct SmootherResult {
  std::vector<SmoothedState> nodes;  // the optimised nodes
  std::vector<SmoothedState> dense;  // at the IMU record times in [first node, last node]
  SolverStatus status = SolverStatus::kFailed;
  std::string failure;               // why, when status is kFailed
  bool converged = false;            // status == kConverged
  int iterations = 0;                // LM iterations, summed over solves
  int solves = 0;                    // 1 + re-preintegration rounds that re-solved
  int repropagated_intervals = 0;    // intervals integrated again (summed)
  double initial_cost = 0.0;         // Ceres cost (1/2 |r|^2) at the initial guess
  double final_cost = 0.0;           // at the solution
  int num_gnss_used = 0;
  int num_gnss_velocity = 0;  // GNSS velocity factors
  int num_gnss_skipped = 0;  // outside the node span
  bool covariance_ok = false;
  double preintegration_time_s = 0.0;
  double solve_time_s = 0.0;
  double covariance_time_s = 0.0;
  double output_time_s = 0.0;
  double total_time_s = 0.0;
  std::string solver_report;  // Ceres BriefReport of the last solve
  // Land-vehicle constraints (VehicleConstraints).
  std::vector<ins::StillInterval> still_intervals;  // as used (given or detected, shrunk)
  int num_zero_velocity = 0;                        // ZUPT factors (nodes)
  int num_zero_angular_rate = 0;                    // ZARU factors (node pairs)
  int num_nhc = 0;                     // at nodes
  int num_odometer = 0;
  int num_zero_velocity_between_nodes = 0;  // interval factors (VehicleConstraints)
  int num_nhc_between_nodes = 0;
  int num_odometer_between_nodes = 0;
  Vec3 mounting_rpy_rad = Vec3::Zero();              // estimated, or the configured value
  Vec3 mounting_rpy_std_rad = Vec3::Constant(kNaN);  // NaN unless estimated with covariance
  double odometer_scale = 0.0;
  double odometer_scale_std = kNaN;
};

// Throws memsgins::Error on unusable input (fewer than 2 IMU records, non-increasing or
// non-finite IMU records (found while reading), empty or non-overlapping initial guess,
// non-positive ARW/VRW or GNSS std, ...); a numerical failure of the solve is
// SmootherResult::status kFailed.
SmootherResult Smooth(const SmootherInput& input, const SmootherOptions& options = {});

}  // namespace memsgins::graph
