#include "memsgins/pipeline/estimators.h"

#include <utility>

namespace memsgins::pipeline {

const Solution& SmootherInitialGuess(const JobData& data, const EstimatorOutputs& filtered) {
  const bool from_rts = data.config.smoother.init_from == io::SmootherInit::kRts;
  return from_rts && filtered.rts ? *filtered.rts : filtered.kf;
}

EstimatorOutputs RunEstimators(const JobData& data, const EstimatorRequest& request) {
  const bool smoother_from_rts =
      request.smoother && data.config.smoother.init_from == io::SmootherInit::kRts;
  FilterOutputs filtered = RunFilter(data, request.rts || smoother_from_rts);
  EstimatorOutputs out;
  out.kf = std::move(filtered.kf);
  out.rts = std::move(filtered.rts);
  if (request.after_filter) request.after_filter(out);
  if (!request.smoother) return out;
  const Solution& guess = SmootherInitialGuess(data, out);
  out.initial_guess = guess.name;
  Solution fg = RunSmoother(data, guess, request.on_epoch);
  if (fg.Failed()) {
    out.fg_failure = fg.failure;
  } else {
    out.fg = std::move(fg);
  }
  return out;
}

}  // namespace memsgins::pipeline
