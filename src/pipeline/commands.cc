#include "memsgins/pipeline/commands.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <ctime>

#include <sys/resource.h>
#include <filesystem>
#include <functional>
#include <optional>

#include "memsgins/error.h"
#include "memsgins/io/nav_file.h"
#include "memsgins/pipeline/estimators.h"
#include "memsgins/pipeline/log.h"

namespace memsgins::pipeline {

io::ProcessingConfig LoadConfigFor(const std::string& config_path, const std::string& out_dir,
                                   const std::string& vehicle) {
  io::ProcessingConfig c = io::LoadConfig(config_path);
  for (const std::string& w : c.warnings) Log::Get().Warn("{}", w);
  if (!vehicle.empty()) {
    try {
      io::ApplyVehiclePreset(vehicle, &c);
    } catch (const Error& e) {
      throw Error(std::string("--vehicle: ") + e.what());
    }
  }
  if (!out_dir.empty()) c.paths.output_dir = out_dir;
  if (c.paths.output_dir.empty()) {
    throw Error(config_path + ": no output folder: give --out DIR or set it in the configuration");
  }
  return c;
}

HoldoutRequest HoldoutOf(const std::string& text) {
  return text.empty() ? HoldoutRequest{} : ParseHoldout(text);
}

namespace {

// The holdout columns of one row (empty without holdout windows).
std::string HoldoutCells(const std::optional<eval::HoldoutScore>& h) {
  if (!h) return fmt::format(" {:>9} {:>14} {:>6}", "-", "-", "-");
  const std::string drift = h->epochs > 0 ? fmt::format("{:.3f}", h->rms_of_max_horizontal_m) : "-";
  std::string ratio = "-", share = "-";
  if (h->has_std && h->epochs > 0) {
    ratio = fmt::format("{:.2f}/{:.2f}/{:.2f}", h->ratio_ned.x(), h->ratio_ned.y(),
                        h->ratio_ned.z());
    share = fmt::format("{:.0f}%", 100.0 * h->inside_95_share);
  }
  return fmt::format(" {:>9} {:>14} {:>6}", drift, ratio, share);
}

}  // namespace

std::string FormatTable(const std::vector<const Solution*>& sols,
                        const std::vector<std::optional<Score>>& scores,
                        const std::vector<std::optional<eval::HoldoutScore>>& holdout) {
  // The holdout columns only where some fix was withheld (imposed outages of a simulation
  // hold none).
  const bool with_holdout = std::any_of(holdout.begin(), holdout.end(), [](const auto& h) {
    return h.has_value() && h->epochs > 0;
  });
  std::string t;
  auto out = std::back_inserter(t);
  fmt::format_to(out, "{:<6} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>11} {:>8}", "", "pos RMS",
                 "pos max", "vel RMS", "att RMS", "att max", "yaw RMS", "outage", "NEES pos", "time");
  if (with_holdout) fmt::format_to(out, " {:>9} {:>14} {:>6}", "holdout", "err/std", "in");
  t += "\n";
  fmt::format_to(out, "{:<6} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>11} {:>8}", "", "hor [m]",
                 "hor [m]", "[m/s]", "r/p[deg]", "r/p[deg]", "[deg]", "drift[m]", "/att", "[s]");
  if (with_holdout) fmt::format_to(out, " {:>9} {:>14} {:>6}", "drift[m]", "N/E/D", "95%");
  t += "\n";
  for (size_t i = 0; i < sols.size(); ++i) {
    const Solution& s = *sols[i];
    const std::string extra =
        with_holdout ? HoldoutCells(i < holdout.size() ? holdout[i] : std::nullopt) : "";
    if (!scores[i]) {
      fmt::format_to(out, "{:<6} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>11} {:>8.2f}{}\n",
                     s.name, "-", "-", "-", "-", "-", "-", "-", "-", s.seconds, extra);
      continue;
    }
    const Score& sc = *scores[i];
    const double rp_rms = std::hypot(sc.stats.att_rad.rms.x(), sc.stats.att_rad.rms.y()) /
                          std::sqrt(2.0) * math::kRadToDeg;
    const double rp_max =
        std::max(sc.stats.att_rad.max_abs.x(), sc.stats.att_rad.max_abs.y()) * math::kRadToDeg;
    fmt::format_to(out,
                   "{:<6} {:>9.3f} {:>9.3f} {:>8.3f} {:>8.4f} {:>8.4f} {:>8.4f} {:>8.3f} "
                   "{:>5.2f}/{:<5.2f} {:>8.2f}{}\n",
                   s.name, sc.stats.pos_m.horizontal_rms, sc.stats.pos_m.horizontal_max,
                   sc.stats.vel_mps.horizontal_rms, rp_rms, rp_max,
                   sc.stats.att_rad.rms.z() * math::kRadToDeg, sc.outage_rms_of_max_horizontal_m,
                   sc.nees.mean_pos, sc.nees.mean_att, s.seconds, extra);
  }
  t += "outage drift: RMS over GNSS outages of the maximum horizontal error inside each outage\n";
  if (with_holdout) {
    t += "holdout: against the withheld GNSS fixes (antenna). drift: RMS over the windows of the "
         "maximum horizontal error;\n  err/std: RMS of error / sqrt(std_est^2 + std_fix^2) per "
         "axis (1 is consistent); in 95%: epochs inside the 95 % ellipse\n";
  }
  return t;
}

// Wall and process CPU seconds of the stages of a command, for summary.json (the CPU figure
// separates a command's own cost from the load of a shared machine).
class StageTimes {
 public:
  StageTimes() : wall_(std::chrono::steady_clock::now()), cpu_(std::clock()) {}
  void End(const std::string& stage) {
    const auto wall = std::chrono::steady_clock::now();
    const std::clock_t cpu = std::clock();
    stages_.push_back({{"stage", stage},
                       {"wall_s", std::chrono::duration<double>(wall - wall_).count()},
                       {"cpu_s", static_cast<double>(cpu - cpu_) / CLOCKS_PER_SEC}});
    wall_ = wall;
    cpu_ = cpu;
  }
  const nlohmann::json& Json() const { return stages_; }

 private:
  std::chrono::steady_clock::time_point wall_;
  std::clock_t cpu_;
  nlohmann::json stages_ = nlohmann::json::array();
};

void WriteVehicleOutputs(const JobData& data, const std::vector<const Solution*>& solutions) {
  const io::VehicleSettings& v = data.config.vehicle;
  if (!v.Any()) return;
  Log& log = Log::Get();
  const std::string& dir = data.config.paths.output_dir;
  if (v.Still()) {
    const std::string path = (std::filesystem::path(dir) / "still_intervals.txt").string();
    WriteStillIntervals(path, data.still_intervals);
    log.Info("still intervals: {}, {:.1f} s in all ({})", data.still_intervals.size(),
             ins::TotalStillDuration(data.still_intervals), path);
  }
  for (const Solution* s : solutions) {
    if (!s->diagnostics.vehicle) continue;
    const VehicleDiagnostics& v = *s->diagnostics.vehicle;
    const math::Vec3 rpy_deg = v.mounting_rpy_rad * math::kRadToDeg;
    std::string line = fmt::format("{}: vehicle mounting roll/pitch/yaw {:.3f} {:.3f} {:.3f} deg",
                                   s->name, rpy_deg.x(), rpy_deg.y(), rpy_deg.z());
    if (v.mounting_std_rad) {
      line += fmt::format(" (std pitch {:.3f}, yaw {:.3f})",
                          v.mounting_std_rad->y() * math::kRadToDeg,
                          v.mounting_std_rad->z() * math::kRadToDeg);
    }
    if (v.odometer_scale) line += fmt::format(", odometer scale {:.0f} ppm", *v.odometer_scale * 1e6);
    log.Info("{}", line);
  }
}

int RunFilterCommand(const FilterArgs& args) {
  Log& log = Log::Get();
  const auto t0 = std::chrono::steady_clock::now();
  StageTimes stages;
  const io::ProcessingConfig cfg = LoadConfigFor(args.config_path, args.out_dir, args.vehicle);
  const JobData data = LoadJob(cfg, false, HoldoutOf(args.holdout));
  stages.End("read");
  log.Info("memsgins filter: {} ({}), {} IMU records over {:.1f} s, {} GNSS fixes used, {} outages",
           args.config_path, io::ToString(cfg.kind), data.imu.size(),
           data.imu.back().t_s - data.imu.front().t_s, data.gnss.size(), data.outages.size());
  EstimatorRequest request;
  request.rts = args.rts;
  const EstimatorOutputs f = RunEstimators(data, request);
  stages.End(args.rts ? "kf+rts" : "kf");
  const std::string& dir = cfg.paths.output_dir;
  WriteSolution(f.kf, dir, data);
  if (f.rts) WriteSolution(*f.rts, dir, data);
  stages.End("write");

  std::vector<const Solution*> sols = {&f.kf};
  if (f.rts) sols.push_back(&*f.rts);
  WriteVehicleOutputs(data, sols);
  std::vector<std::optional<Score>> scores;
  std::vector<std::optional<eval::HoldoutScore>> holdout;
  nlohmann::json summary;
  summary["config"] = args.config_path;
  summary["config_kind"] = io::ToString(cfg.kind);
  summary["mode"] = io::ToString(cfg.filter.mode);
  summary["imu_records"] = data.imu.size();
  summary["gnss_used"] = data.gnss.size();
  summary["vehicle"] = VehicleJson(data);
  if (!data.noise_tuning.is_null()) summary["noise_tuning"] = data.noise_tuning;
  if (!data.holdout.empty()) summary["holdout_windows"] = HoldoutWindowsJson(data);
  for (const Solution* s : sols) {
    scores.push_back(ScoreSolution(*s, data));
    holdout.push_back(ScoreHoldoutOf(*s, data));
    summary["estimators"][s->name] = EstimatorJson(*s, scores.back(), holdout.back());
  }
  stages.End("score");
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary["total_seconds"] = total;
  summary["stages"] = stages.Json();
  if (!data.truth.empty() || cfg.vehicle.Any() || !data.holdout.empty()) {
    WriteJson((std::filesystem::path(dir) / "summary.json").string(), summary);
  }
  log.Info("{}", FormatTable(sols, scores, holdout));
  const UpdateCounts& g = f.kf.diagnostics.gnss->positions;
  log.Info("GNSS: {} used, {} rejected by the gate; outputs in {} ({:.2f} s in all)", g.used,
           g.rejected, dir, total);
  return 0;
}

}  // namespace memsgins::pipeline

namespace memsgins::pipeline {
namespace {

// Peak resident memory of this process so far [MiB] (getrusage; Linux reports KiB).
double PeakRssMib() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

int RunSmoothCommand(const SmoothArgs& args) {
  Log& log = Log::Get();
  const auto t0 = std::chrono::steady_clock::now();
  StageTimes stages;
  const io::ProcessingConfig cfg = LoadConfigFor(args.config_path, args.out_dir, args.vehicle);
  // An i2Nav IMU file is read as a stream (pipeline/job.h LoadJob): nothing at the IMU rate
  // stays in memory unless a truth file or an output format other than .nav needs it.
  const JobData data = LoadJob(cfg, /*stream_imu=*/true, HoldoutOf(args.holdout));
  stages.End("read");
  const imu::ImuSpan span = ImuSpanOf(data);
  log.Info("memsgins smooth: {} ({}), {} IMU records over {:.1f} s{}, {} GNSS fixes used",
           args.config_path, io::ToString(cfg.kind), span.count, span.last_t_s - span.first_t_s,
           data.imu_stream ? " (read as a stream)" : "", data.gnss.size());
  const std::string& dir = cfg.paths.output_dir;
  // Streamed: DIR/fg.nav is written as the smoother propagates (atomically: it appears only
  // when complete), and the trajectory is kept only for the scoring or the other formats.
  const bool streamed = data.imu_stream.has_value();
  const auto& formats = cfg.output.formats;
  const bool nav_wanted =
      std::find(formats.begin(), formats.end(), io::OutputFormat::kNav) != formats.end();
  const bool keep = !data.truth.empty() ||
                    std::any_of(formats.begin(), formats.end(),
                                [](io::OutputFormat x) { return x != io::OutputFormat::kNav; });
  std::optional<io::NavFileWriter> nav;
  ins::Trajectory kept;
  EstimatorRequest request;
  request.smoother = true;  // after the KF (and RTS when the smoother starts from it)
  request.after_filter = [&](const EstimatorOutputs& f) {
    stages.End(f.rts ? "kf+rts" : "kf");
    if (streamed && nav_wanted) nav.emplace((std::filesystem::path(dir) / "fg.nav").string());
  };
  if (streamed) {
    // Without a truth or another format, only the epochs the holdout scoring needs.
    request.on_epoch = [&](const ins::NavState& s) {
      if (nav) nav->Add(s);
      if (keep || NearHoldout(data, s.t_s)) kept.push_back(s);
    };
  }
  EstimatorOutputs f = RunEstimators(data, request);
  if (!f.SmootherFailed()) {
    if (nav) nav->Commit();
  } else {
    nav.reset();  // nothing of a half-written fg.nav is left
    // Keep what the forward pass gives: write the KF (and RTS) result, say what to try.
    WriteSolution(f.kf, dir, data);
    if (f.rts) WriteSolution(*f.rts, dir, data);
    log.Warn("the smoother failed ({}); the {} result{} written to {} instead{}. {}",
             f.fg_failure, f.rts ? "KF and RTS" : "KF", f.rts ? "s are" : " is", dir,
             streamed ? " (at the KF's covariance steps: the IMU was streamed)" : "",
             kSmootherFailureAdvice);
    return kExitSmootherFailed;
  }
  Solution& fg = *f.fg;
  if (streamed) fg.trajectory = std::move(kept);
  stages.End("smoother");
  WriteSolution(fg, dir, data, /*nav_written=*/streamed);
  WriteVehicleOutputs(data, {&fg});
  stages.End("write");
  const std::optional<Score> sc = ScoreSolution(fg, data);
  const std::optional<eval::HoldoutScore> ho = ScoreHoldoutOf(fg, data);
  stages.End("score");
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    // Always: the solver statistics, the stage times and the peak memory matter without a
    // truth too (the errors are added with one).
    nlohmann::json summary;
    summary["config"] = args.config_path;
    summary["imu_records"] = span.count;
    summary["imu_streamed"] = streamed;
    summary["vehicle"] = VehicleJson(data);
    if (!data.noise_tuning.is_null()) summary["noise_tuning"] = data.noise_tuning;
    summary["estimators"]["fg"] = EstimatorJson(fg, sc, ho);
    if (ho) summary["holdout_windows"] = HoldoutWindowsJson(data);
    summary["initial_guess"] = f.initial_guess;
    summary["total_seconds"] = total;
    summary["stages"] = stages.Json();
    summary["peak_rss_mib"] = PeakRssMib();
    WriteJson((std::filesystem::path(dir) / "summary.json").string(), summary);
  }
  log.Info("{}", FormatTable({&fg}, {sc}, {ho}));
  const SolverDiagnostics& so = *fg.diagnostics.solver;
  log.Info("solver: {} nodes, {} iterations, {}; outputs in {} ({:.2f} s in all)", so.nodes,
           so.iterations, so.converged ? "converged" : "NOT converged", dir, total);
  return 0;
}

}  // namespace memsgins::pipeline
