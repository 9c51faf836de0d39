// Monte Carlo over seeds: each run simulates the scenario with its own seed (in memory), runs
// the forward KF, RTS and the smoother, and writes DIR/runs/seed_<seed>.json; the aggregate
// (RMSE over runs, ANEES against its chi-square band, per-outage drift distribution) goes to
// DIR/montecarlo.json, DIR/montecarlo.md and figures.
//
// Runs are independent: `--only-run I` runs the single seed first_seed + I and writes its
// JSON (one task of a scheduler's job array, e.g. Slurm's $SLURM_ARRAY_TASK_ID), and
// `--aggregate` only aggregates the JSON files already in DIR/runs.
#pragma once

#include <cstdint>
#include <string>

namespace memsgins::pipeline {

struct MonteCarloArgs {
  std::string scenario_path;
  int runs = 10;
  int jobs = 0;                 // worker threads; 0 = the number of cores
  std::string out_dir = "montecarlo";
  std::uint64_t first_seed = 1;
  int only_run = -1;            // >= 0: run just this index, no aggregation
  bool aggregate_only = false;
  bool smoother = true;         // also run the factor-graph smoother
  std::string vehicle;          // --vehicle car | none for every run (empty: as simulated)
};

int RunMonteCarloCommand(const MonteCarloArgs& args);

}  // namespace memsgins::pipeline
