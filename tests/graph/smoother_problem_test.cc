// The smoother's problem builder (smoother_problem.h), factor type by factor type, on the
// exact motion of exact_motion.h (noise-free IMU, GNSS at 1 Hz off the IMU grid):
//  - the IMU chain: one ImuFactor and one BiasFactor per interval, the preintegration moved
//    into the factor;
//  - GNSS: one factor per fix inside the node span, the others counted as skipped;
//  - the chain, GNSS and the prior solved alone return the truth; built step by step the
//    problem gives Smooth's solution bit for bit;
//  - ZUPT / ZARU at the nodes of given still intervals (counted, not solved: the motion
//    does not stop);
//  - the solver options: today's defaults reach the hook, which can override them.
#include "memsgins/graph/smoother_problem.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "graph/exact_motion.h"
#include "memsgins/earth/earth.h"
#include "memsgins/ins/still_detector.h"

namespace memsgins::graph {
namespace {

using testing::ExactMotion;

const ExactMotion& Drive() {
  static const ExactMotion motion{testing::MotionParams{}};
  return motion;
}

// 60 s at 100 Hz, GNSS at t0 + 0.37 + k s (the last fix after the IMU ends), the guess the
// truth every 10th record, the prior at the truth.
SmootherInput MakeInput() {
  const ExactMotion& motion = Drive();
  SmootherInput in;
  const double dt = 0.01;
  in.imu = motion.Series(dt, 6000);
  in.lever_arm_b = Vec3(0.3, -0.2, -1.1);
  const double t0 = motion.t0_s();
  for (int k = 0; k <= 61; ++k) {
    ins::GnssSample fix;
    fix.t_s = t0 + 0.37 + k;
    const Vec3 ant = motion.PositionEcef(fix.t_s) + motion.RotationEcef(fix.t_s) * in.lever_arm_b;
    fix.llh = earth::GeodeticFromEcef(ant);
    fix.std_ned_m = Vec3::Constant(0.02);
    in.gnss.push_back(fix);
  }
  in.noise.arw = Vec3::Constant(1e-4);
  in.noise.vrw = Vec3::Constant(1e-3);
  in.noise.gyro_bias_rw = Vec3::Constant(1e-6);
  in.noise.accel_bias_rw = Vec3::Constant(1e-5);
  in.prior.value.state = motion.State(in.imu.front().t_s);
  for (size_t k = 0; k < in.imu.size(); k += 10) {
    BiasedNavState g;
    g.state = motion.State(in.imu[k].t_s);
    in.initial_guess.push_back(g);
  }
  return in;
}

TEST(SmootherProblem, ImuChainHasOneImuAndOneBiasFactorPerInterval) {
  const SmootherInput in = MakeInput();
  const SmootherOptions opt;
  SmootherProblem problem(in, opt);
  const size_t n = problem.num_nodes();
  ASSERT_GE(n, 60u);
  EXPECT_EQ(problem.problem().NumResidualBlocks(), 0);
  EXPECT_EQ(problem.problem().NumParameterBlocks(), static_cast<int>(4 * n));
  const double T0 = problem.Interval(0).dt_s();
  problem.AddImuChain();
  EXPECT_EQ(problem.problem().NumResidualBlocks(), static_cast<int>(2 * (n - 1)));
  // The interval's preintegration is now the factor's.
  EXPECT_EQ(problem.Interval(0).dt_s(), T0);
  EXPECT_NEAR(T0, problem.node_times()[1] - problem.node_times()[0], 1e-12);
}

TEST(SmootherProblem, GnssFactorsAtTheFixesInsideTheNodeSpan) {
  const SmootherInput in = MakeInput();
  const SmootherOptions opt;
  SmootherProblem problem(in, opt);
  problem.AddGnss();
  EXPECT_EQ(problem.result().num_gnss_used, 60);
  EXPECT_EQ(problem.result().num_gnss_skipped, 2);
  EXPECT_EQ(problem.problem().NumResidualBlocks(), 60);
}

TEST(SmootherProblem, ChainGnssAndPriorReturnTheTruthAsSmoothDoes) {
  const SmootherInput in = MakeInput();
  SmootherOptions opt;
  opt.dense_output = false;
  SmootherProblem problem(in, opt);
  problem.AddImuChain();
  problem.AddGnss();
  problem.AddPrior();
  problem.Solve();
  problem.Marginals();
  const SmootherResult& r = problem.result();
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.covariance_ok);
  for (const SmoothedState& s : r.nodes) {
    const ins::NavState truth = Drive().State(s.state.t_s);
    EXPECT_LT(earth::NedOffset(truth.llh, s.state.llh).norm(), 0.01);
  }
  const SmootherResult ref = Smooth(in, opt);
  ASSERT_EQ(ref.nodes.size(), r.nodes.size());
  EXPECT_EQ(ref.final_cost, r.final_cost);
  for (size_t i = 0; i < r.nodes.size(); ++i) {
    EXPECT_EQ(ref.nodes[i].state.llh, r.nodes[i].state.llh);
    EXPECT_EQ(ref.nodes[i].state.v_n, r.nodes[i].state.v_n);
    EXPECT_EQ(ref.nodes[i].state.q_nb.coeffs(), r.nodes[i].state.q_nb.coeffs());
    EXPECT_EQ(ref.nodes[i].pos_std_ned_m, r.nodes[i].pos_std_ned_m);
  }
}

TEST(SmootherProblem, ZuptAndZaruAtTheNodesOfGivenStillIntervals) {
  SmootherInput in = MakeInput();
  const double t0 = Drive().t0_s();
  // Shrunk by still_margin_s (0.3 s) to [t0 + 10.3, t0 + 14.7]: nodes at both ends and at
  // the fixes t0 + 10.37 .. 14.37 between them.
  ins::StillInterval still;
  still.t_start_s = t0 + 10.0;
  still.t_end_s = t0 + 15.0;
  in.still_intervals = std::vector<ins::StillInterval>{still};
  SmootherOptions opt;
  opt.vehicle.zero_velocity = true;
  opt.vehicle.still_update_interval_s = 0.0;
  opt.vehicle.zero_angular_rate = true;
  SmootherProblem problem(in, opt);
  ASSERT_EQ(problem.result().still_intervals.size(), 1u);
  EXPECT_NEAR(problem.result().still_intervals[0].t_start_s, t0 + 10.3, 1e-9);
  int inside = 0;
  for (double t : problem.node_times()) {
    inside += ins::InStillInterval(problem.result().still_intervals, t) ? 1 : 0;
  }
  EXPECT_GE(inside, 5);
  EXPECT_LE(inside, 7);
  problem.AddVehicleAtNodes();
  problem.AddVehicleBetweenNodes();
  EXPECT_EQ(problem.result().num_zero_velocity, inside);
  EXPECT_EQ(problem.result().num_zero_angular_rate, inside - 1);
  EXPECT_EQ(problem.result().num_zero_velocity_between_nodes, 0);
  EXPECT_EQ(problem.problem().NumResidualBlocks(), 2 * inside - 1);
}

TEST(SmootherProblem, SolverOptionsKeepTheDefaultsAndCanBeOverridden) {
  const SmootherInput in = MakeInput();
  SmootherOptions opt;
  opt.max_repropagation_rounds = 0;
  ceres::Solver::Options seen;
  opt.configure_solver = [&](CeresSolverOptions* o) {
    seen = *o;
    o->max_num_iterations = 1;
  };
  SmootherProblem problem(in, opt);
  problem.AddImuChain();
  problem.AddGnss();
  problem.AddPrior();
  problem.Solve();
  EXPECT_EQ(seen.linear_solver_type, ceres::SPARSE_NORMAL_CHOLESKY);
  EXPECT_EQ(seen.sparse_linear_algebra_library_type, ceres::SUITE_SPARSE);
  EXPECT_EQ(seen.trust_region_strategy_type, ceres::LEVENBERG_MARQUARDT);
  EXPECT_EQ(seen.initial_trust_region_radius, opt.initial_trust_region_radius);
  EXPECT_EQ(seen.max_num_iterations, opt.max_iterations);
  EXPECT_EQ(seen.function_tolerance, opt.function_tolerance);
  EXPECT_EQ(seen.gradient_tolerance, opt.gradient_tolerance);
  EXPECT_EQ(seen.parameter_tolerance, opt.parameter_tolerance);
  EXPECT_EQ(seen.num_threads, 1);
  EXPECT_EQ(seen.logging_type, ceres::SILENT);
  EXPECT_TRUE(seen.callbacks.empty());
  EXPECT_EQ(problem.result().solves, 1);
  EXPECT_EQ(problem.result().iterations, 1);
  EXPECT_FALSE(problem.result().converged);
  EXPECT_EQ(problem.result().status, SolverStatus::kNotConverged);
}

// A solve that cannot run (here an invalid solver option) is a status with its reason, not
// an exception; Smooth() then returns no nodes and no dense output.
TEST(SmootherProblem, AFailedSolveIsAStatus) {
  const SmootherInput in = MakeInput();
  SmootherOptions opt;
  opt.configure_solver = [](CeresSolverOptions* o) { o->max_num_iterations = -1; };
  SmootherResult r;
  ASSERT_NO_THROW(r = Smooth(in, opt));
  EXPECT_EQ(r.status, SolverStatus::kFailed);
  EXPECT_NE(r.failure.find("Ceres failed"), std::string::npos) << r.failure;
  EXPECT_TRUE(r.nodes.empty());
  EXPECT_TRUE(r.dense.empty());
  EXPECT_FALSE(r.converged);
  // The same input solves with the default options.
  const SmootherResult ok = Smooth(in, SmootherOptions());
  EXPECT_EQ(ok.status, SolverStatus::kConverged);
  EXPECT_TRUE(ok.failure.empty());
  EXPECT_FALSE(ok.nodes.empty());
}

}  // namespace
}  // namespace memsgins::graph
