#include "cli/commands.h"

#include <fmt/core.h>

#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "memsgins/error.h"
#include "memsgins/pipeline/commands.h"
#include "memsgins/pipeline/log.h"
#include "memsgins/pipeline/montecarlo.h"
#include "memsgins/pipeline/tune.h"
#include "memsgins/sim/scenario.h"

namespace memsgins::cli {
namespace {

// Subcommand name -> what runs it once parsed.
std::map<std::string, std::function<int()>>& Runners() {
  static std::map<std::string, std::function<int()>> runners;
  return runners;
}

struct GlobalFlags {
  bool quiet = false;
  bool verbose = false;
};
GlobalFlags& Flags() {
  static GlobalFlags f;
  return f;
}

// --vehicle car | none for any configuration kind (io::ApplyVehiclePreset).
void AddVehicleOption(CLI::App* sub, std::string* vehicle) {
  sub->add_option("--vehicle", *vehicle,
                  "land-vehicle constraints: 'car' = zero-velocity and zero-rate updates in "
                  "detected stops, non-holonomic constraint, mounting pitch/yaw estimated; "
                  "'none' = all off (default: as configured)")
      ->check(CLI::IsMember({"car", "none"}));
}

// --holdout WINDOWS for filter, smooth and compare (pipeline::ParseHoldout). Returns the
// option, so the runner can tell an empty value from no flag.
CLI::Option* AddHoldoutOption(CLI::App* sub, std::string* holdout) {
  return sub->add_option(
      "--holdout", *holdout,
      "withhold the GNSS fixes of these windows from every estimator and score the estimators "
      "against them: 't0:len,t0:len,...' (t0 in GPS seconds of week as the GNSS fixes carry "
      "them, len in s) or 'auto' (30 s windows where the vehicle moves, spread over the "
      "mission); gnss.outages windows are scored the same way");
}

// The flag given with an empty value is an error, not "no holdout".
void CheckHoldoutGiven(const CLI::Option* option, const std::string& text) {
  if (option->count() > 0 && text.empty()) pipeline::ParseHoldout(text);  // throws
}

void AddFilter(CLI::App& app) {
  auto args = std::make_shared<pipeline::FilterArgs>();
  CLI::App* sub = app.add_subcommand(
      "filter", "Forward error-state Kalman filter (and its RTS pass with --rts) on a "
                "memsgins, KF-GINS or OB_GINS configuration");
  sub->add_option("config", args->config_path, "configuration file (YAML)")->required();
  sub->add_option("--out", args->out_dir, "output folder (overrides the configuration's)");
  sub->add_flag("--rts", args->rts, "also run the RTS backward pass (writes rts.*)");
  AddVehicleOption(sub, &args->vehicle);
  CLI::Option* holdout = AddHoldoutOption(sub, &args->holdout);
  Runners()["filter"] = [args, holdout] {
    CheckHoldoutGiven(holdout, args->holdout);
    return pipeline::RunFilterCommand(*args);
  };
}

void AddSmooth(CLI::App& app) {
  auto args = std::make_shared<pipeline::SmoothArgs>();
  CLI::App* sub = app.add_subcommand(
      "smooth", "Batch factor-graph smoother (Ceres, SuiteSparse) over the whole mission, "
                "initialised from the KF/RTS");
  sub->add_option("config", args->config_path, "configuration file (YAML)")->required();
  sub->add_option("--out", args->out_dir, "output folder (overrides the configuration's)");
  AddVehicleOption(sub, &args->vehicle);
  CLI::Option* holdout = AddHoldoutOption(sub, &args->holdout);
  Runners()["smooth"] = [args, holdout] {
    CheckHoldoutGiven(holdout, args->holdout);
    return pipeline::RunSmoothCommand(*args);
  };
}

void AddCompare(CLI::App& app) {
  auto args = std::make_shared<pipeline::CompareArgs>();
  CLI::App* sub = app.add_subcommand(
      "compare", "KF, RTS and the factor-graph smoother side by side: table, comparison.json "
                 "and report.md with figures");
  sub->add_option("config", args->config_path, "configuration file (YAML)")->required();
  sub->add_option("--out", args->out_dir, "output folder (overrides the configuration's)");
  AddVehicleOption(sub, &args->vehicle);
  CLI::Option* holdout = AddHoldoutOption(sub, &args->holdout);
  Runners()["compare"] = [args, holdout] {
    CheckHoldoutGiven(holdout, args->holdout);
    return pipeline::RunCompareCommand(*args);
  };
}

void AddTune(CLI::App& app) {
  auto args = std::make_shared<pipeline::TuneArgs>();
  CLI::App* sub = app.add_subcommand(
      "tune", "Learn the IMU noise (ARW, VRW, in-run biases) and the GNSS std factors from the "
              "mission by maximum likelihood; writes config_tuned.yaml");
  sub->add_option("config", args->config_path, "configuration file (YAML)")->required();
  sub->add_option("--out", args->out_dir, "output folder (overrides the configuration's)");
  sub->add_option("--holdout", args->holdout,
                  "GNSS windows withheld from the estimation: 't0:len,...' or 'auto'");
  Runners()["tune"] = [args] { return pipeline::RunTuneCommand(*args); };
}

struct SimulateArgs {
  std::string scenario;
  std::string out_dir;
  std::uint64_t seed = 0;
  bool seed_given = false;
};

void AddSimulate(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Simulate a scenario: trajectory, ideal and MEMS-corrupted IMU, GNSS with "
                  "noise and outages, and the processing config.yaml");
  sub->add_option("scenario", args->scenario, "scenario file (YAML, docs/SCENARIOS.md)")->required();
  sub->add_option("--out", args->out_dir, "output folder")->required();
  CLI::Option* seed = sub->add_option("--seed", args->seed, "random seed (overrides the scenario's)");
  Runners()["simulate"] = [args, seed] {
    std::optional<std::uint64_t> s;
    if (seed->count() > 0) s = args->seed;
    const sim::SimulationSummary r = sim::SimulateToFolder(args->scenario, args->out_dir, s);
    pipeline::Log::Get().Info(
        "memsgins simulate: {} ({} IMU, seed {}): {:.0f} s, {:.1f} km, {} IMU records, {} GNSS "
        "fixes ({} dropped in {} outages)",
        r.name, r.imu_model, r.seed, r.duration_s, r.distance_m / 1000.0, r.imu_records,
        r.gnss_fixes, r.gnss_dropped_in_outages, r.outages.size());
    pipeline::Log::Get().Info("wrote {}/config.yaml: run `memsgins compare {}/config.yaml`",
                              r.out_dir, r.out_dir);
    return 0;
  };
}

void AddMonteCarlo(CLI::App& app) {
  auto args = std::make_shared<pipeline::MonteCarloArgs>();
  CLI::App* sub = app.add_subcommand(
      "montecarlo", "Monte Carlo over seeds: simulate, KF, RTS and smoother per run; RMSE, "
                    "ANEES with its chi-square band, outage drift distribution");
  sub->add_option("scenario", args->scenario_path, "scenario file (YAML)")->required();
  sub->add_option("--runs", args->runs, "number of runs (seeds first-seed .. first-seed+runs-1)")
      ->capture_default_str();
  sub->add_option("--jobs", args->jobs, "parallel runs (0 = number of cores)")->capture_default_str();
  sub->add_option("--out", args->out_dir, "output folder")->capture_default_str();
  sub->add_option("--first-seed", args->first_seed, "seed of run 0")->capture_default_str();
  sub->add_option("--only-run", args->only_run,
                  "run only this index and write its JSON (a job-array task)");
  sub->add_flag("--aggregate", args->aggregate_only, "only aggregate the runs already in OUT/runs");
  sub->add_flag("!--no-smoother", args->smoother, "KF and RTS only");
  AddVehicleOption(sub, &args->vehicle);
  Runners()["montecarlo"] = [args] { return pipeline::RunMonteCarloCommand(*args); };
}

}  // namespace

void RegisterCommands(CLI::App& app) {
  app.add_flag("-q,--quiet", Flags().quiet, "only warnings and errors");
  app.add_flag("-v,--verbose", Flags().verbose, "more detail");
  AddSimulate(app);
  AddFilter(app);
  AddSmooth(app);
  AddCompare(app);
  AddTune(app);
  AddMonteCarlo(app);
}

int RunSelected(CLI::App& app) {
  pipeline::Log::Get().SetVerbosity(Flags().quiet     ? pipeline::Verbosity::kQuiet
                                    : Flags().verbose ? pipeline::Verbosity::kVerbose
                                                      : pipeline::Verbosity::kNormal);
  for (CLI::App* sub : app.get_subcommands()) {
    auto it = Runners().find(sub->get_name());
    if (it == Runners().end()) continue;
    try {
      return it->second();
    } catch (const Error& e) {
      pipeline::Log::Get().EndProgress();
      fmt::print(stderr, "memsgins {}: error: {}\n", sub->get_name(), e.what());
      return 2;
    } catch (const std::exception& e) {
      pipeline::Log::Get().EndProgress();
      fmt::print(stderr, "memsgins {}: internal error: {}\n", sub->get_name(), e.what());
      return 3;
    }
  }
  return 1;
}

}  // namespace memsgins::cli
