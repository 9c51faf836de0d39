// The estimators of a job in the one order every command runs them: the forward KF, its RTS
// pass, then the factor-graph smoother initialised from the KF or the RTS solution
// (smoother.init_from). filter, smooth, compare and the Monte Carlo driver call RunEstimators.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "memsgins/ins/nav_state.h"
#include "memsgins/pipeline/job.h"

namespace memsgins::pipeline {

struct EstimatorOutputs;

// What a command asks for.
struct EstimatorRequest {
  bool rts = false;       // the RTS pass (run anyway when the smoother starts from it)
  bool smoother = false;  // the factor-graph smoother
  // Called once the KF (and RTS) are done and before the smoother starts, with kf and rts
  // set: a command writes their files or closes a stage there.
  std::function<void(const EstimatorOutputs&)> after_filter;
  // The smoother's dense output epoch by epoch (RunSmoother's on_epoch); empty: kept in the
  // trajectory.
  std::function<void(const ins::NavState&)> on_epoch;
};

struct EstimatorOutputs {
  Solution kf;
  std::optional<Solution> rts;  // with EstimatorRequest::rts or a smoother started from it
  // The smoother's solution when it ran and did not fail numerically; when it failed,
  // fg_failure says why (Solution::failure) and fg is empty.
  std::optional<Solution> fg;
  std::string fg_failure;
  std::string initial_guess;  // the solution the smoother started from: "kf" or "rts"
  bool SmootherFailed() const { return !fg_failure.empty(); }
};

// The solution the smoother starts from: RTS with smoother.init_from: rts (when it ran), else
// the KF.
const Solution& SmootherInitialGuess(const JobData& data, const EstimatorOutputs& filtered);

// Runs the KF, the RTS pass and the smoother as asked. A numerical failure of the smoother is
// returned (fg_failure), not thrown; bad input and misuse throw memsgins::Error.
EstimatorOutputs RunEstimators(const JobData& data, const EstimatorRequest& request);

// What the commands suggest when the smoother failed numerically.
constexpr const char* kSmootherFailureAdvice =
    "Try smoother.max_iterations higher, smoother.robust_loss: cauchy, or a larger initial "
    "attitude std.";

}  // namespace memsgins::pipeline
