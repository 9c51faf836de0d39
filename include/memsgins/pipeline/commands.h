// The jobs behind the CLI's subcommands, callable from code (benchmarks, Monte Carlo, tests).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "memsgins/pipeline/job.h"

namespace memsgins::pipeline {

struct FilterArgs {
  std::string config_path;
  std::string out_dir;  // empty = the configuration's output folder
  bool rts = false;
  std::string vehicle;  // --vehicle car | none (io::ApplyVehiclePreset); empty = as configured
  std::string holdout;  // --holdout auto | t0:len,... (ParseHoldout); empty = none
};
// memsgins filter: DIR/kf.nav, kf_std.txt, kf_imu_errors.txt (+ rts.* with rts), and
// DIR/summary.json when the configuration names a truth, holdout windows exist (--holdout or
// gnss.outages) or vehicle constraints are on (with
// ZUPT / ZARU also DIR/still_intervals.txt). Returns the process exit code.
int RunFilterCommand(const FilterArgs& args);

struct SmoothArgs {
  std::string config_path;
  std::string out_dir;
  std::string vehicle;
  std::string holdout;
};
// memsgins smooth: the KF (and RTS when the smoother starts from it) for the initial guess,
// then the factor-graph smoother: DIR/fg.nav, fg_std.txt, fg_imu_errors.txt, and
// DIR/summary.json with the solver statistics (the errors with a truth, the holdout block
// with holdout windows).
int RunSmoothCommand(const SmoothArgs& args);

struct CompareArgs {
  std::string config_path;
  std::string out_dir;
  std::string vehicle;
  std::string holdout;
};
// memsgins compare: KF, RTS and the smoother on the same data; the table on the terminal,
// DIR/comparison.json, DIR/report.md with its figures, and every estimator's files.
int RunCompareCommand(const CompareArgs& args);

// --holdout's text as the jobs take it: empty = no holdout, else ParseHoldout.
HoldoutRequest HoldoutOf(const std::string& text);

// A table of the estimators' accuracy and cost, for the terminal; with holdout scores (one
// per solution, any present) the holdout columns too.
std::string FormatTable(const std::vector<const Solution*>& solutions,
                        const std::vector<std::optional<Score>>& scores,
                        const std::vector<std::optional<eval::HoldoutScore>>& holdout = {});

// Loads the configuration, resolves the output folder (the override, else the config's) and
// applies a --vehicle preset when one is named (io::ApplyVehiclePreset).
io::ProcessingConfig LoadConfigFor(const std::string& config_path, const std::string& out_dir,
                                   const std::string& vehicle = "");

// The land-vehicle outputs shared by the commands: DIR/still_intervals.txt (with ZUPT /
// ZARU) and a log line per estimator with its mounting / odometer-scale estimate.
void WriteVehicleOutputs(const JobData& data, const std::vector<const Solution*>& solutions);

}  // namespace memsgins::pipeline
