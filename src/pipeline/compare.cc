#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "memsgins/error.h"
#include "memsgins/eval/plots.h"
#include "memsgins/imu/units.h"
#include "memsgins/io/atomic_file.h"
#include "memsgins/io/solution_files.h"
#include "memsgins/pipeline/commands.h"
#include "memsgins/pipeline/estimators.h"
#include "memsgins/pipeline/log.h"

namespace memsgins::pipeline {
namespace fs = std::filesystem;
namespace {

std::string MarkdownTable(const std::vector<const Solution*>& sols,
                          const std::vector<std::optional<Score>>& scores) {
  std::string t =
      "| estimator | hor. pos RMS [m] | hor. pos max [m] | down RMS [m] | hor. vel RMS [m/s] | "
      "roll/pitch RMS [deg] | yaw RMS [deg] | outage drift RMS [m] | NEES pos / att | time [s] |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < sols.size(); ++i) {
    const Solution& s = *sols[i];
    if (!scores[i]) {
      t += fmt::format("| {} | - | - | - | - | - | - | - | - | {:.2f} |\n", s.name, s.seconds);
      continue;
    }
    const Score& sc = *scores[i];
    t += fmt::format(
        "| {} | {:.3f} | {:.3f} | {:.3f} | {:.4f} | {:.4f} | {:.4f} | {:.3f} | {:.2f} / {:.2f} | "
        "{:.2f} |\n",
        s.name, sc.stats.pos_m.horizontal_rms, sc.stats.pos_m.horizontal_max, sc.stats.pos_m.rms.z(),
        sc.stats.vel_mps.horizontal_rms,
        std::hypot(sc.stats.att_rad.rms.x(), sc.stats.att_rad.rms.y()) / std::sqrt(2.0) *
            math::kRadToDeg,
        sc.stats.att_rad.rms.z() * math::kRadToDeg, sc.outage_rms_of_max_horizontal_m,
        sc.nees.mean_pos, sc.nees.mean_att, s.seconds);
  }
  return t;
}

// The holdout table of report.md (one row per estimator) and its windows.
std::string MarkdownHoldout(const JobData& data, const std::vector<const Solution*>& sols,
                            const std::vector<std::optional<eval::HoldoutScore>>& holdout) {
  std::string t = fmt::format(
      "## Withheld GNSS fixes (holdout)\n\n{} window{}: the fixes inside them were kept from "
      "every estimator and are the reference here (estimated antenna position, interpolated at "
      "each fix, minus the fix).\n\n"
      "| estimator | holdout drift RMS [m] | err/std N / E / D | inside 95 % | epochs |\n"
      "|---|---|---|---|---|\n",
      data.holdout.size(), data.holdout.size() == 1 ? "" : "s");
  for (size_t i = 0; i < sols.size(); ++i) {
    if (!holdout[i]) continue;
    const eval::HoldoutScore& h = *holdout[i];
    const bool std_ok = h.has_std && h.epochs > 0;
    t += fmt::format("| {} | {:.3f} | {} | {} | {} |\n", sols[i]->name, h.rms_of_max_horizontal_m,
                     std_ok ? fmt::format("{:.2f} / {:.2f} / {:.2f}", h.ratio_ned.x(),
                                          h.ratio_ned.y(), h.ratio_ned.z())
                            : std::string("-"),
                     std_ok ? fmt::format("{:.0f} %", 100.0 * h.inside_95_share) : std::string("-"),
                     h.epochs);
  }
  t += "\n| window [s of week] | source | fixes |";
  for (const Solution* s : sols) t += fmt::format(" {} max hor. [m] |", s->name);
  t += "\n|---|---|---|";
  for (size_t i = 0; i < sols.size(); ++i) t += "---|";
  t += "\n";
  for (size_t w = 0; w < data.holdout.size(); ++w) {
    size_t fixes = 0;
    for (const auto& h : holdout) {
      if (h) fixes = std::max(fixes, h->windows[w].fixes);
    }
    t += fmt::format("| {:.2f} - {:.2f} | {} | {} |", data.holdout[w].start_s,
                     data.holdout[w].end_s, data.holdout_source[w], fixes);
    for (const auto& h : holdout) {
      t += h && h->windows[w].fixes > 0 ? fmt::format(" {:.3f} |", h->windows[w].max_horizontal_m)
                                        : std::string(" - |");
    }
    t += "\n";
  }
  t += "\nHoldout drift: the RMS over the windows of the maximum horizontal error inside each. "
       "err/std: per axis, the RMS over the withheld epochs of the error divided by "
       "sqrt(std_est^2 + std_fix^2), the estimator's std interpolated at the fix and the fix's "
       "reported std (1 is consistent). Inside 95 %: the share of epochs whose north-east error "
       "lies inside the 95 % ellipse of that std (chi-square, 2 dof).\n\n";
  return t;
}

eval::BiasSeries ToBiasSeries(const std::string& name, const std::vector<io::ImuErrorRecord>& r) {
  eval::BiasSeries b;
  b.name = name;
  for (const auto& e : r) {
    b.t_s.push_back(e.t_s);
    b.gyro_bias_deg_per_h.push_back(e.gyro_bias_rad_per_s / imu::DegPerHourToRadPerS(1.0));
    b.accel_bias_mgal.push_back(e.accel_bias_mps2 / imu::MGalToMps2(1.0));
  }
  return b;
}

// The figures of report.md in DIR, each with its caption (a failed one is warned about and
// kept with its message; report.md shows the ones made).
std::vector<std::pair<std::string, eval::PlotResult>> CompareFigures(
    const JobData& data, const std::string& dir, const std::vector<const Solution*>& sols,
    const std::vector<std::optional<Score>>& scores,
    const std::vector<std::optional<eval::HoldoutScore>>& holdout) {
  Log& log = Log::Get();
  std::vector<eval::PlotSolution> ps;
  for (size_t i = 0; i < sols.size(); ++i) {
    ps.push_back(eval::PlotSolution{sols[i]->name, &sols[i]->trajectory,
                                    scores[i] ? &scores[i]->errors : nullptr, &sols[i]->std});
  }
  std::vector<std::pair<std::string, eval::PlotResult>> figs;
  auto fig = [&](const std::string& caption, eval::PlotResult r) {
    if (!r.ok) log.Warn("{}", r.message);
    figs.emplace_back(caption, r);
  };
  const auto png = [&](const std::string& n) { return (fs::path(dir) / n).string(); };
  fig("Trajectory with the GNSS outages marked",
      eval::PlotTrajectory(png("trajectory.png"), data.truth, ps, data.gnss, data.outages));
  std::vector<eval::TimeWindow> still;
  for (const ins::StillInterval& w : data.still_intervals) {
    still.push_back(eval::TimeWindow{w.t_start_s, w.t_end_s});
  }
  if (!data.truth.empty()) {
    fig(still.empty() ? "Horizontal error of each estimator"
                      : "Horizontal error of each estimator (still intervals green)",
        eval::PlotHorizontalErrors(png("horizontal_error.png"), ps, data.outages, still));
    for (const auto& p : ps) {
      fig(p.name + ": errors with their +-3 sigma envelope",
          eval::PlotErrors(png("errors_" + p.name + ".png"), p, data.outages));
    }
    if (!data.outages.empty()) {
      std::vector<std::string> names;
      std::vector<std::vector<eval::OutageDrift>> drifts;
      for (size_t i = 0; i < sols.size(); ++i) {
        names.push_back(sols[i]->name);
        drifts.push_back(scores[i]->drifts);
      }
      fig("Maximum horizontal drift inside each outage",
          eval::PlotDriftBars(png("outage_drift.png"), names, drifts));
    }
  } else if (sols.size() > 1) {
    std::vector<eval::PlotSolution> others(ps.begin(), ps.end() - 1);
    fig("Differences to the smoother (no truth), with the smoother's 3 sigma",
        eval::PlotDifferences(png("differences.png"), ps.back(), others, data.outages, still));
  }
  for (size_t w = 0; w < data.holdout.size(); ++w) {
    std::vector<std::string> names;
    std::vector<const eval::HoldoutScore*> hs;
    for (size_t i = 0; i < sols.size(); ++i) {
      names.push_back(sols[i]->name);
      hs.push_back(holdout[i] ? &*holdout[i] : nullptr);
    }
    const eval::TimeWindow& win = data.holdout[w];
    eval::PlotResult r = eval::PlotHoldoutWindow(png(fmt::format("holdout_{}.png", w + 1)), win, w,
                                                 names, hs);
    const std::string caption =
        fmt::format("Holdout window {} ({:.2f} - {:.2f} s of week, {}): errors against the "
                    "withheld fixes with +-1 and +-3 sigma",
                    w + 1, win.start_s, win.end_s, data.holdout_source[w]);
    if (!r.ok && r.message == "no withheld fixes in the window") {
      // An imposed outage on data that never had fixes there (a simulation drops them) is
      // normal; a --holdout window without fixes is worth saying.
      if (data.holdout_source[w] == "holdout") {
        log.Warn("holdout window {:.2f} - {:.2f}: no withheld GNSS fix inside it, nothing to "
                 "score", win.start_s, win.end_s);
      } else {
        log.Detail("gnss.outages window {:.2f} - {:.2f}: no GNSS fix in the data there, nothing "
                   "to score", win.start_s, win.end_s);
      }
      continue;
    }
    fig(caption, r);
  }
  {
    std::vector<eval::BiasSeries> bs;
    const std::string& truth_errors = data.config.paths.truth_imu_errors;
    if (!truth_errors.empty() && fs::exists(truth_errors)) {
      bs.push_back(ToBiasSeries("truth", io::ReadImuErrorFile(truth_errors)));
    }
    for (const Solution* s : sols) bs.push_back(ToBiasSeries(s->name, s->sensor_records));
    fig(bs.front().name == "truth" ? "Estimated against true sensor biases"
                                   : "Estimated sensor biases",
        eval::PlotBiases(png("biases.png"), bs));
  }

  return figs;
}

}  // namespace

int RunCompareCommand(const CompareArgs& args) {
  Log& log = Log::Get();
  const auto t0 = std::chrono::steady_clock::now();
  const io::ProcessingConfig cfg = LoadConfigFor(args.config_path, args.out_dir, args.vehicle);
  const JobData data = LoadJob(cfg, false, HoldoutOf(args.holdout));
  const std::string& dir = cfg.paths.output_dir;
  log.Info("memsgins compare: {} ({}), {} IMU records over {:.1f} s, {} GNSS fixes used, {} "
           "outages",
           args.config_path, io::ToString(cfg.kind), data.imu.size(),
           data.imu.back().t_s - data.imu.front().t_s, data.gnss.size(), data.outages.size());

  EstimatorRequest request;
  request.rts = true;
  request.smoother = true;
  request.after_filter = [&](const EstimatorOutputs& f) {
    WriteSolution(f.kf, dir, data);
    WriteSolution(*f.rts, dir, data);
  };
  const EstimatorOutputs f = RunEstimators(data, request);
  const std::optional<Solution>& fg = f.fg;
  const std::string& fg_failure = f.fg_failure;
  if (fg) {
    WriteSolution(*fg, dir, data);
  } else {
    // The KF and RTS results are already written: report and carry on with them.
    log.Warn("the smoother failed ({}); the KF and RTS results are written. {}", fg_failure,
             kSmootherFailureAdvice);
  }

  std::vector<const Solution*> sols = {&f.kf, &*f.rts};
  if (fg) sols.push_back(&*fg);
  WriteVehicleOutputs(data, sols);
  std::vector<std::optional<Score>> scores;
  std::vector<std::optional<eval::HoldoutScore>> holdout;
  nlohmann::json doc;
  doc["config"] = args.config_path;
  doc["config_kind"] = io::ToString(cfg.kind);
  doc["imu_records"] = data.imu.size();
  doc["duration_s"] = data.imu.back().t_s - data.imu.front().t_s;
  doc["gnss_used"] = data.gnss.size();
  doc["vehicle"] = VehicleJson(data);
  if (!data.noise_tuning.is_null()) doc["noise_tuning"] = data.noise_tuning;
  doc["outages"] = nlohmann::json::array();
  for (const auto& w : data.outages) doc["outages"].push_back({w.start_s, w.end_s});
  if (!data.holdout.empty()) doc["holdout_windows"] = HoldoutWindowsJson(data);
  if (!fg_failure.empty()) doc["smoother_failure"] = fg_failure;
  for (const Solution* s : sols) {
    scores.push_back(ScoreSolution(*s, data));
    holdout.push_back(ScoreHoldoutOf(*s, data));
    doc["estimators"][s->name] = EstimatorJson(*s, scores.back(), holdout.back());
  }

  const std::vector<std::pair<std::string, eval::PlotResult>> figs =
      CompareFigures(data, dir, sols, scores, holdout);
  const auto png = [&](const std::string& n) { return (fs::path(dir) / n).string(); };

  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  doc["total_seconds"] = total;
  WriteJson(png("comparison.json"), doc);

  std::string md = "# memsgins comparison report\n\n";
  md += fmt::format("Configuration `{}` ({}), {} IMU records over {:.1f} s, {} GNSS fixes used, "
                    "{} GNSS outages.\n\n",
                    args.config_path, io::ToString(cfg.kind), data.imu.size(),
                    data.imu.back().t_s - data.imu.front().t_s, data.gnss.size(),
                    data.outages.size());
  md += data.truth.empty() ? "No truth is given: the figures show the estimators' differences and "
                             "std.\n\n"
                           : "Errors against the truth `" + cfg.paths.truth_nav + "`.\n\n";
  if (cfg.vehicle.Any()) {
    const io::VehicleSettings& v = cfg.vehicle;
    std::string on;
    for (const auto& [flag, name] : {std::pair<bool, const char*>{v.zero_velocity, "ZUPT"},
                                     {v.zero_angular_rate, "zero rate"},
                                     {v.non_holonomic, "NHC"},
                                     {v.odometer.use, "odometer"}}) {
      if (flag) on += (on.empty() ? "" : ", ") + std::string(name);
    }
    md += fmt::format("Land-vehicle constraints: {}{}.", on,
                      v.estimate_mounting ? "; mounting pitch and yaw estimated" : "");
    if (v.Still()) {
      md += fmt::format(" {} still intervals, {:.1f} s in all (`still_intervals.txt`).",
                        data.still_intervals.size(), ins::TotalStillDuration(data.still_intervals));
    }
    md += "\n\n| estimator | mounting roll / pitch / yaw [deg] |\n|---|---|\n";
    for (const Solution* s : sols) {
      if (!s->diagnostics.vehicle) continue;
      const math::Vec3 m = s->diagnostics.vehicle->mounting_rpy_rad * math::kRadToDeg;
      md += fmt::format("| {} | {:.3f} / {:.3f} / {:.3f} |\n", s->name, m.x(), m.y(), m.z());
    }
    md += "\n";
  }
  md += MarkdownTable(sols, scores);
  md += "\nOutage drift: the RMS over the GNSS outages of the maximum horizontal error inside "
        "each outage. NEES: average normalised error squared of position and attitude (3 dof "
        "each; 3 is consistent).\n\n";
  if (!data.withheld.empty()) md += MarkdownHoldout(data, sols, holdout);
  for (const auto& [caption, r] : figs) {
    if (r.ok) md += fmt::format("## {}\n\n![{}]({})\n\n", caption, caption, fs::path(r.path).filename().string());
  }
  io::WriteFileAtomically(png("report.md"), md);

  log.Info("{}", FormatTable(sols, scores, holdout));
  log.Info("report: {}  data: {}  ({:.2f} s in all)", png("report.md"), png("comparison.json"),
           total);
  return 0;
}

}  // namespace memsgins::pipeline
