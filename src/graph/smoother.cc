#include "memsgins/graph/smoother.h"

#include "memsgins/graph/smoother_problem.h"
#include "smoother_internal.h"

namespace memsgins::graph {
namespace {

using internal::Clock;
using internal::Seconds;

}  // namespace

const char* ToString(SolverStatus status) {
  switch (status) {
    case SolverStatus::kConverged: return "converged";
    case SolverStatus::kNotConverged: return "not converged";
    case SolverStatus::kFailed: return "failed";
  }
  return "?";
}

// The factors go in this order (smoother_problem.h): the IMU and bias chain, GNSS positions
// and velocities, the prior, the vehicle factors at and between the nodes, the vehicle parameters' priors.
SmootherResult Smooth(const SmootherInput& input, const SmootherOptions& options) {
  const Clock::time_point t_begin = Clock::now();
  SmootherProblem problem(input, options);
  problem.AddImuChain();
  problem.AddGnss();
  problem.AddGnssVelocity();
  if (input.use_prior) problem.AddPrior();
  problem.AddVehicleAtNodes();
  problem.AddVehicleBetweenNodes();
  problem.AddVehicleParameterPriors();
  problem.Solve();
  problem.Marginals();
  SmootherResult result = problem.TakeResult();
  const Clock::time_point t_out = Clock::now();
  if (options.dense_output && result.status != SolverStatus::kFailed) {
    DenseOutput(problem.source(), options, result.nodes, &result.dense);
  }
  result.output_time_s = Seconds(t_out, Clock::now());
  result.total_time_s = Seconds(t_begin, Clock::now());
  return result;
}

}  // namespace memsgins::graph
