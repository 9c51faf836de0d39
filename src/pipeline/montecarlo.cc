#include "memsgins/pipeline/montecarlo.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "memsgins/error.h"
#include "memsgins/eval/metrics.h"
#include "memsgins/eval/plots.h"
#include "memsgins/io/atomic_file.h"
#include "memsgins/pipeline/estimators.h"
#include "memsgins/pipeline/job.h"
#include "memsgins/pipeline/log.h"
#include "memsgins/sim/scenario.h"

namespace memsgins::pipeline {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

// NEES of position and attitude at each std epoch, averaged into 1 s bins from t0.
void BinnedNees(const Score& sc, const Solution& s, double t0, nlohmann::json* pos,
                nlohmann::json* att) {
  std::map<long, std::pair<double, int>> bp, ba;
  size_t j = 0;
  for (const eval::EpochStd& st : s.std) {
    while (j < sc.errors.size() && sc.errors[j].t_s < st.t_s - 1e-6) ++j;
    if (j >= sc.errors.size()) break;
    if (std::abs(sc.errors[j].t_s - st.t_s) > 1e-6) continue;
    if ((st.pos_ned_m.array() <= 0).any() || (st.att_rad.array() <= 0).any()) continue;
    const long bin = static_cast<long>(std::floor(st.t_s - t0));
    auto& p = bp[bin];
    p.first += sc.errors[j].pos_ned_m.cwiseQuotient(st.pos_ned_m).squaredNorm();
    ++p.second;
    auto& a = ba[bin];
    a.first += sc.errors[j].att_phi_rad.cwiseQuotient(st.att_rad).squaredNorm();
    ++a.second;
  }
  *pos = nlohmann::json::object();
  *att = nlohmann::json::object();
  for (const auto& [b, v] : bp) (*pos)[std::to_string(b)] = v.first / v.second;
  for (const auto& [b, v] : ba) (*att)[std::to_string(b)] = v.first / v.second;
}

nlohmann::json RunOne(const sim::Scenario& scenario, std::uint64_t seed, bool smoother,
                      const std::string& vehicle, const std::string& run_dir) {
  const sim::SimulationData sd = sim::Simulate(scenario, seed);
  io::ProcessingConfig cfg = sim::MakeProcessingConfig(scenario, sd, run_dir);
  if (!vehicle.empty()) io::ApplyVehiclePreset(vehicle, &cfg);
  const JobData data = PrepareJob(cfg, sd.raw_imu, sd.gnss.fixes, sd.truth);
  EstimatorRequest request;
  request.rts = true;
  request.smoother = smoother;
  EstimatorOutputs f = RunEstimators(data, request);
  if (f.SmootherFailed()) {
    throw Error("seed " + std::to_string(seed) + ": the smoother failed: " + f.fg_failure);
  }
  std::vector<Solution> sols;
  sols.push_back(std::move(f.kf));
  sols.push_back(std::move(*f.rts));
  if (f.fg) sols.push_back(std::move(*f.fg));
  nlohmann::json j;
  j["seed"] = seed;
  j["outages"] = data.outages.size();
  const double t0 = data.imu.front().t_s;
  j["t0_s"] = t0;
  for (const Solution& s : sols) {
    const std::optional<Score> sc = ScoreSolution(s, data);
    nlohmann::json e = ScoreToJson(*sc);
    e["seconds"] = s.seconds;
    BinnedNees(*sc, s, t0, &e["nees_pos_bins"], &e["nees_att_bins"]);
    if (s.diagnostics.solver) {
      e["converged"] = s.diagnostics.solver->converged;
      e["iterations"] = s.diagnostics.solver->iterations;
    }
    if (s.diagnostics.vehicle) e["vehicle"] = DiagnosticsJson(s.diagnostics)["vehicle"];
    j["estimators"][s.name] = e;
  }
  return j;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double idx = p * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(idx));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - lo) * (v[hi] - v[lo]);
}

int Aggregate(const MonteCarloArgs& args) {
  Log& log = Log::Get();
  const fs::path runs_dir = fs::path(args.out_dir) / "runs";
  std::vector<nlohmann::json> runs;
  if (fs::exists(runs_dir)) {
    for (const auto& entry : fs::directory_iterator(runs_dir)) {
      if (entry.path().extension() != ".json") continue;
      std::ifstream in(entry.path());
      try {
        runs.push_back(nlohmann::json::parse(in));
      } catch (const std::exception& e) {
        throw InputError(entry.path().string(), 0, std::string("expected a run's JSON: ") + e.what());
      }
    }
  }
  if (runs.empty()) throw Error(runs_dir.string() + ": no run results to aggregate");
  std::sort(runs.begin(), runs.end(),
            [](const auto& a, const auto& b) { return a["seed"] < b["seed"]; });
  const int n = static_cast<int>(runs.size());
  const eval::Band band = eval::AneesBand95(n, 3);
  nlohmann::json out;
  out["scenario"] = args.scenario_path;
  out["runs"] = n;
  out["seeds"] = nlohmann::json::array();
  for (const auto& r : runs) out["seeds"].push_back(r["seed"]);
  out["anees_band95"] = {band.lo, band.hi};
  std::string table = fmt::format(
      "{:<4} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>12}\n", "", "pos RMSE",
      "vel RMSE", "yaw RMSE", "drift RMS", "drift p50", "drift p95", "ANEES pos", "ANEES att",
      "in band p/a");
  table += fmt::format("{:<4} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>12}\n",
                       "", "hor [m]", "hor [m/s]", "[deg]", "[m]", "[m]", "[m]", "", "", "[%]");
  std::vector<std::string> plot_names;
  std::vector<eval::NamedSeries> plot_pos, plot_att;
  std::vector<std::vector<double>> plot_drifts;
  for (const char* name : {"kf", "rts", "fg"}) {
    if (!runs.front()["estimators"].contains(name)) continue;
    double sp = 0, sv = 0, sy = 0;
    std::vector<double> drifts;
    std::map<long, std::pair<double, int>> np, na;
    double seconds = 0;
    for (const auto& r : runs) {
      const auto& e = r["estimators"][name];
      sp += std::pow(e["position_m"]["horizontal_rms"].get<double>(), 2);
      sv += std::pow(e["velocity_mps"]["horizontal_rms"].get<double>(), 2);
      sy += std::pow(e["attitude_deg"]["rms"][2].get<double>(), 2);
      seconds += e["seconds"].get<double>();
      for (const auto& o : e["outages"]) drifts.push_back(o["max_horizontal_m"].get<double>());
      for (const auto& [k, v] : e["nees_pos_bins"].items()) {
        auto& a = np[std::stol(k)];
        a.first += v.get<double>();
        ++a.second;
      }
      for (const auto& [k, v] : e["nees_att_bins"].items()) {
        auto& a = na[std::stol(k)];
        a.first += v.get<double>();
        ++a.second;
      }
    }
    auto anees = [&](const std::map<long, std::pair<double, int>>& m, double* mean,
                     double* inside, nlohmann::json* series) {
      double s = 0;
      int cnt = 0, in = 0;
      *series = nlohmann::json::array();
      for (const auto& [bin, v] : m) {
        if (v.second != n) continue;  // only bins every run has
        const double a = v.first / n;
        series->push_back({bin, a});
        s += a;
        ++cnt;
        if (a >= band.lo && a <= band.hi) ++in;
      }
      *mean = cnt ? s / cnt : 0.0;
      *inside = cnt ? 100.0 * in / cnt : 0.0;
    };
    double ap, ip, aa, ia;
    nlohmann::json sp_series, sa_series;
    anees(np, &ap, &ip, &sp_series);
    anees(na, &aa, &ia, &sa_series);
    double drift_rms = 0;
    for (double d : drifts) drift_rms += d * d;
    drift_rms = drifts.empty() ? 0.0 : std::sqrt(drift_rms / drifts.size());
    nlohmann::json e;
    e["position_horizontal_rmse_m"] = std::sqrt(sp / n);
    e["velocity_horizontal_rmse_mps"] = std::sqrt(sv / n);
    e["yaw_rmse_deg"] = std::sqrt(sy / n);
    e["outage_drift_m"] = {{"rms", drift_rms},
                           {"p50", Percentile(drifts, 0.5)},
                           {"p95", Percentile(drifts, 0.95)},
                           {"max", Percentile(drifts, 1.0)},
                           {"count", drifts.size()}};
    e["anees_position"] = {{"mean", ap}, {"percent_of_time_in_band", ip}};
    e["anees_attitude"] = {{"mean", aa}, {"percent_of_time_in_band", ia}};
    e["anees_position_series"] = sp_series;
    e["anees_attitude_series"] = sa_series;
    e["mean_seconds_per_run"] = seconds / n;
    out["estimators"][name] = e;
    plot_names.push_back(name);
    plot_drifts.push_back(drifts);
    for (auto [series, plot] : {std::pair{&sp_series, &plot_pos}, std::pair{&sa_series, &plot_att}}) {
      eval::NamedSeries ns;
      ns.name = name;
      for (const auto& xy : *series) {
        ns.x.push_back(xy[0].get<double>());
        ns.y.push_back(xy[1].get<double>());
      }
      plot->push_back(std::move(ns));
    }
    table += fmt::format(
        "{:<4} {:>10.3f} {:>10.4f} {:>10.4f} {:>10.3f} {:>10.3f} {:>10.3f} {:>10.2f} {:>10.2f} "
        "{:>5.0f}/{:<6.0f}\n",
        name, std::sqrt(sp / n), std::sqrt(sv / n), std::sqrt(sy / n), drift_rms,
        Percentile(drifts, 0.5), Percentile(drifts, 0.95), ap, aa, ip, ia);
  }
  table += fmt::format("{} runs; ANEES 95 % band for {} runs (3 dof): [{:.2f}, {:.2f}]\n", n, n,
                       band.lo, band.hi);
  WriteJson((fs::path(args.out_dir) / "montecarlo.json").string(), out);
  // Figures: ANEES against time with the band, and the distribution of per-outage drift.
  std::vector<eval::TimeWindow> outages_from_start;
  const nlohmann::json& first = runs.front();
  if (first.contains("t0_s") && !plot_names.empty()) {
    for (const auto& o : first["estimators"][plot_names.front()]["outages"]) {
      outages_from_start.push_back({o["start_s"].get<double>() - first["t0_s"].get<double>(),
                                    o["end_s"].get<double>() - first["t0_s"].get<double>()});
    }
  }
  std::string figures;
  const eval::PlotResult anees_png =
      eval::PlotAneesOverTime((fs::path(args.out_dir) / "anees.png").string(), plot_pos, plot_att,
                              band.lo, band.hi, outages_from_start);
  const eval::PlotResult drift_png = eval::PlotDriftDistribution(
      (fs::path(args.out_dir) / "outage_drift_cdf.png").string(), plot_names, plot_drifts);
  for (const auto& [r, title] : {std::pair{&anees_png, "ANEES against time with the 95 % band"},
                                 std::pair{&drift_png, "Distribution of the per-outage drift"}}) {
    if (r->ok) {
      figures += fmt::format("\n## {}\n\n![{}]({})\n", title, title,
                             fs::path(r->path).filename().string());
    } else {
      log.Warn("{}", r->message);
    }
  }
  std::string md = "# memsgins Monte Carlo\n\nScenario `" + args.scenario_path + "`, " +
                   std::to_string(n) + " runs, seeds " + std::to_string(runs.front()["seed"].get<std::uint64_t>()) +
                   ".." + std::to_string(runs.back()["seed"].get<std::uint64_t>()) + ".\n\n```\n" +
                   table + "```\n" + figures;
  io::WriteFileAtomically((fs::path(args.out_dir) / "montecarlo.md").string(), md);
  log.Info("{}", table);
  log.Info("aggregate: {}", (fs::path(args.out_dir) / "montecarlo.json").string());
  return 0;
}

}  // namespace

int RunMonteCarloCommand(const MonteCarloArgs& args) {
  Log& log = Log::Get();
  if (args.aggregate_only) return Aggregate(args);
  if (args.runs < 1) throw Error("--runs must be at least 1");
  const sim::Scenario scenario = sim::LoadScenario(args.scenario_path);
  const fs::path runs_dir = fs::path(args.out_dir) / "runs";
  fs::create_directories(runs_dir);
  std::vector<int> todo;
  if (args.only_run >= 0) {
    todo.push_back(args.only_run);
  } else {
    for (int i = 0; i < args.runs; ++i) todo.push_back(i);
  }
  const int jobs = std::max(1, std::min<int>(static_cast<int>(todo.size()),
                                             args.jobs > 0 ? args.jobs
                                                           : static_cast<int>(std::thread::hardware_concurrency())));
  log.Info("memsgins montecarlo: {} ({} run{}, {} in parallel, seeds from {})", scenario.name,
           todo.size(), todo.size() == 1 ? "" : "s", jobs, args.first_seed);
  const Verbosity saved = log.verbosity();
  std::atomic<size_t> next{0};
  std::atomic<int> done{0};
  std::mutex mu;
  std::vector<std::string> failures;
  const auto t0 = Clock::now();
  // Per-run messages would interleave: keep only warnings while the workers run.
  if (saved != Verbosity::kVerbose) log.SetVerbosity(Verbosity::kQuiet);
  auto worker = [&] {
    for (size_t k; (k = next.fetch_add(1)) < todo.size();) {
      const std::uint64_t seed = args.first_seed + static_cast<std::uint64_t>(todo[k]);
      const std::string run_dir = (runs_dir / fmt::format("seed_{}", seed)).string();
      try {
        const nlohmann::json j = RunOne(scenario, seed, args.smoother, args.vehicle, run_dir);
        WriteJson((runs_dir / fmt::format("seed_{}.json", seed)).string(), j);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mu);
        failures.push_back(fmt::format("seed {}: {}", seed, e.what()));
      }
      const int d = ++done;
      std::lock_guard<std::mutex> lock(mu);
      if (saved != Verbosity::kQuiet && isatty(fileno(stderr)) == 1) {
        std::fprintf(stderr, "\r  runs done: %d / %zu", d, todo.size());
        std::fflush(stderr);
      }
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < jobs; ++i) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  log.SetVerbosity(saved);
  if (saved != Verbosity::kQuiet && isatty(fileno(stderr)) == 1) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  log.Info("{} run(s) in {:.1f} s", todo.size(), wall);
  for (const std::string& f : failures) log.Warn("{}", f);
  if (!failures.empty() && failures.size() == todo.size()) throw Error("every run failed");
  if (args.only_run >= 0) return failures.empty() ? 0 : 2;
  return Aggregate(args);
}

}  // namespace memsgins::pipeline
