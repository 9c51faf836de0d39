#include "memsgins/eval/plots.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "memsgins/earth/earth.h"

namespace memsgins::eval {
namespace fs = std::filesystem;
namespace {

constexpr size_t kMaxPoints = 4000;  // per series: enough for a 1600 px wide figure

size_t Stride(size_t n) { return n <= kMaxPoints ? 1 : (n + kMaxPoints - 1) / kMaxPoints; }

// Scratch folder beside the figure for its data and script; removed after rendering.
struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& png) {
    dir = fs::path(png).parent_path() / (".plot_" + fs::path(png).stem().string());
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string File(const std::string& name) const { return (dir / name).string(); }
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "''"; else q += c;
  }
  return q + "'";
}

const char* Colour(size_t i) {
  static const char* kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e",
                                   "#8c564b"};
  return kColours[i % 6];
}

std::string OutageRects(const std::vector<TimeWindow>& outages, double t0,
                        const char* colour = "#e8e8e8") {
  std::string s;
  for (const TimeWindow& w : outages) {
    s += fmt::format(
        "set object rect from {:.3f}, graph 0 to {:.3f}, graph 1 fc rgb '{}' fs solid 1.0 "
        "noborder behind\n",
        w.start_s - t0, w.end_s - t0, colour);
  }
  return s;
}

// Still intervals (ZUPT) shaded green, over the outages' grey where both apply.
std::string StillRects(const std::vector<TimeWindow>& still, double t0) {
  return OutageRects(still, t0, "#cdebc5");
}

PlotResult Render(const std::string& png, const Scratch& scratch, const std::string& script,
                  int width = 1400, int height = 900) {
  PlotResult r;
  r.path = png;
  if (!GnuplotAvailable()) {
    r.message = "gnuplot not found (install gnuplot-nox): " + png + " not drawn";
    return r;
  }
  const std::string tmp_png = png + ".tmp.png";
  const std::string gp = scratch.File("plot.gp");
  {
    std::ofstream f(gp);
    f << "set terminal pngcairo size " << width << "," << height
      << " font 'DejaVu Sans,11' noenhanced\n";
    f << "set output " << Quote(tmp_png) << "\n";
    f << "set grid lc rgb '#cccccc'\nset key outside right top\n";
    f << "set lmargin 12\nset rmargin 20\n";  // panels of a multiplot share their x axis
    f << script;
    f << "unset output\n";
  }
  const std::string log = scratch.File("gnuplot.log");
  const std::string cmd = "gnuplot " + Quote(gp) + " > " + Quote(log) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0 || !fs::exists(tmp_png)) {
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    r.message = "gnuplot failed on " + png + ": " + text.substr(0, 400);
    std::error_code ec;
    fs::remove(tmp_png, ec);
    return r;
  }
  fs::rename(tmp_png, png);
  r.ok = true;
  return r;
}

// East/north [m] of llh relative to the origin (small-area tangent plane).
void EastNorth(const Vec3& origin, const Vec3& llh, double* e, double* n) {
  const earth::Radii r = earth::RadiiOfCurvature(origin.x());
  *n = (llh.x() - origin.x()) * (r.meridian_m + origin.z());
  *e = math::WrapPi(llh.y() - origin.y()) * (r.prime_vertical_m + origin.z()) *
       std::cos(origin.x());
}

// The std at each error epoch, matched by time (step function between std epochs).
const EpochStd* StdAt(const std::vector<EpochStd>& stds, double t, size_t* hint) {
  if (stds.empty()) return nullptr;
  while (*hint + 1 < stds.size() && stds[*hint + 1].t_s <= t + 1e-9) ++*hint;
  return &stds[*hint];
}

}  // namespace

bool GnuplotAvailable() {
  static const bool available = std::system("gnuplot --version > /dev/null 2>&1") == 0;
  return available;
}

PlotResult PlotTrajectory(const std::string& png, const ins::Trajectory& truth,
                          const std::vector<PlotSolution>& solutions, const ins::GnssSeries& gnss,
                          const std::vector<TimeWindow>& outages) {
  Scratch sc(png);
  const ins::Trajectory* ref = !truth.empty() ? &truth
                               : (!solutions.empty() ? solutions.front().trajectory : nullptr);
  if (ref == nullptr || ref->empty()) return PlotResult{false, png, "nothing to plot"};
  const Vec3 origin = ref->front().llh;
  std::string plot = "plot ";
  double e_min = 0, e_max = 0, n_min = 0, n_max = 0;
  auto write_traj = [&](const ins::Trajectory& t, const std::string& file) {
    std::ofstream f(file);
    for (size_t i = 0; i < t.size(); i += Stride(t.size())) {
      double e, n;
      EastNorth(origin, t[i].llh, &e, &n);
      e_min = std::min(e_min, e);
      e_max = std::max(e_max, e);
      n_min = std::min(n_min, n);
      n_max = std::max(n_max, n);
      f << fmt::format("{:.3f} {:.3f}\n", e, n);
    }
  };
  if (!truth.empty()) {
    write_traj(truth, sc.File("truth.dat"));
    plot += Quote(sc.File("truth.dat")) + " w l lw 3 lc rgb '#000000' t 'truth', ";
  }
  for (size_t k = 0; k < solutions.size(); ++k) {
    const std::string file = sc.File(fmt::format("sol{}.dat", k));
    write_traj(*solutions[k].trajectory, file);
    plot += Quote(file) + fmt::format(" w l lw 1.5 lc rgb '{}' t {}, ", Colour(k),
                                      Quote(solutions[k].name));
  }
  {
    std::ofstream f(sc.File("gnss.dat"));
    for (size_t i = 0; i < gnss.size(); i += Stride(gnss.size())) {
      double e, n;
      EastNorth(origin, gnss[i].llh, &e, &n);
      f << fmt::format("{:.3f} {:.3f}\n", e, n);
    }
  }
  if (!gnss.empty()) {
    plot += Quote(sc.File("gnss.dat")) + " w p pt 7 ps 0.4 lc rgb '#999999' t 'GNSS fixes', ";
  }
  {
    std::ofstream f(sc.File("outage.dat"));
    for (const TimeWindow& w : outages) {
      for (const ins::NavState& s : *ref) {
        if (s.t_s < w.start_s || s.t_s > w.end_s) continue;
        double e, n;
        EastNorth(origin, s.llh, &e, &n);
        f << fmt::format("{:.3f} {:.3f}\n", e, n);
      }
      f << "\n\n";
    }
  }
  if (!outages.empty()) {
    plot += Quote(sc.File("outage.dat")) + " w l lw 7 lc rgb '#ff9900' t 'GNSS outages', ";
  }
  plot.resize(plot.size() - 2);
  const std::string script =
      "set title 'Trajectory (east vs north from the start)'\nset xlabel 'east [m]'\n"
      "set ylabel 'north [m]'\nset size ratio -1\n" + plot + "\n";
  // A canvas of the trajectory's aspect (plus room for the key), within sensible bounds.
  const double aspect = (n_max - n_min + 1.0) / (e_max - e_min + 1.0);
  const int height = static_cast<int>(std::clamp(1100.0 * aspect + 150.0, 500.0, 1400.0));
  return Render(png, sc, script, 1400, height);
}

PlotResult PlotErrors(const std::string& png, const PlotSolution& s,
                      const std::vector<TimeWindow>& outages) {
  Scratch sc(png);
  if (s.errors == nullptr || s.errors->empty()) return PlotResult{false, png, "no errors"};
  const double t0 = s.errors->front().t_s;
  {
    std::ofstream f(sc.File("err.dat"));
    size_t hint = 0;
    const size_t stride = Stride(s.errors->size());
    for (size_t i = 0; i < s.errors->size(); i += stride) {
      const EpochError& e = (*s.errors)[i];
      const EpochStd* sd = s.std ? StdAt(*s.std, e.t_s, &hint) : nullptr;
      const EpochStd z{};
      const EpochStd& d = sd ? *sd : z;
      f << fmt::format(
          "{:.3f} {:.4f} {:.4f} {:.4f} {:.5f} {:.5f} {:.5f} {:.6f} {:.6f} {:.6f} "
          "{:.4f} {:.4f} {:.4f} {:.5f} {:.5f} {:.5f} {:.6f} {:.6f} {:.6f}\n",
          e.t_s - t0, e.pos_ned_m.x(), e.pos_ned_m.y(), e.pos_ned_m.z(), e.vel_ned_mps.x(),
          e.vel_ned_mps.y(), e.vel_ned_mps.z(), e.att_rpy_rad.x() * math::kRadToDeg,
          e.att_rpy_rad.y() * math::kRadToDeg, e.att_rpy_rad.z() * math::kRadToDeg,
          3 * d.pos_ned_m.x(), 3 * d.pos_ned_m.y(), 3 * d.pos_ned_m.z(), 3 * d.vel_ned_mps.x(),
          3 * d.vel_ned_mps.y(), 3 * d.vel_ned_mps.z(), 3 * d.att_rad.x() * math::kRadToDeg,
          3 * d.att_rad.y() * math::kRadToDeg, 3 * d.att_rad.z() * math::kRadToDeg);
    }
  }
  const std::string d = Quote(sc.File("err.dat"));
  const bool have_std = s.std != nullptr && !s.std->empty();
  std::string script = "set multiplot layout 3,1 title " +
                       Quote(s.name + ": errors against the truth" +
                             (have_std ? " with +-3 sigma (dashed)" : "")) +
                       "\n" + OutageRects(outages, t0) + "set xlabel 'time from start [s]'\n";
  const char* names[3][3] = {{"north", "east", "down"}, {"v_N", "v_E", "v_D"},
                             {"roll", "pitch", "yaw"}};
  const char* ylabels[3] = {"position [m]", "velocity [m/s]", "attitude [deg]"};
  const char* cols[3] = {"#d62728", "#2ca02c", "#1f77b4"};
  for (int panel = 0; panel < 3; ++panel) {
    script += fmt::format("set ylabel '{}'\nplot ", ylabels[panel]);
    for (int k = 0; k < 3; ++k) {
      const int col = 2 + panel * 3 + k;
      script += fmt::format("{} u 1:{} w l lw 1.2 lc rgb '{}' t '{}', ", d, col, cols[k],
                            names[panel][k]);
      if (have_std) {
        script += fmt::format("{} u 1:{} w l dt 2 lc rgb '{}' notitle, ", d, col + 9, cols[k]);
        script += fmt::format("{} u 1:(-${}) w l dt 2 lc rgb '{}' notitle, ", d, col + 9, cols[k]);
      }
    }
    script.resize(script.size() - 2);
    script += "\n";
  }
  script += "unset multiplot\n";
  return Render(png, sc, script);
}

PlotResult PlotHorizontalErrors(const std::string& png, const std::vector<PlotSolution>& sols,
                                const std::vector<TimeWindow>& outages,
                                const std::vector<TimeWindow>& still) {
  Scratch sc(png);
  double t0 = 0.0;
  bool any = false;
  for (const auto& s : sols) {
    if (s.errors && !s.errors->empty()) {
      t0 = s.errors->front().t_s;
      any = true;
      break;
    }
  }
  if (!any) return PlotResult{false, png, "no errors"};
  std::string plot = "plot ";
  for (size_t k = 0; k < sols.size(); ++k) {
    if (!sols[k].errors || sols[k].errors->empty()) continue;
    const std::string file = sc.File(fmt::format("h{}.dat", k));
    std::ofstream f(file);
    const auto& errs = *sols[k].errors;
    for (size_t i = 0; i < errs.size(); i += Stride(errs.size())) {
      f << fmt::format("{:.3f} {:.5f}\n", errs[i].t_s - t0,
                       std::max(1e-4, std::hypot(errs[i].pos_ned_m.x(), errs[i].pos_ned_m.y())));
    }
    plot += Quote(file) + fmt::format(" w l lw 1.5 lc rgb '{}' t {}, ", Colour(k), Quote(sols[k].name));
  }
  plot.resize(plot.size() - 2);
  const std::string title = still.empty()
                                ? "Horizontal position error (outages shaded)"
                                : "Horizontal position error (outages grey, still intervals green)";
  const std::string script = "set title '" + title + "'\n" + OutageRects(outages, t0) +
                             StillRects(still, t0) +
                             "set logscale y\nset xlabel 'time from start [s]'\n"
                             "set ylabel 'horizontal error [m]'\n" + plot + "\n";
  return Render(png, sc, script);
}

PlotResult PlotDriftBars(const std::string& png, const std::vector<std::string>& names,
                         const std::vector<std::vector<OutageDrift>>& drifts) {
  Scratch sc(png);
  size_t n_out = 0;
  for (const auto& d : drifts) n_out = std::max(n_out, d.size());
  if (n_out == 0) return PlotResult{false, png, "no outages"};
  {
    std::ofstream f(sc.File("bars.dat"));
    for (size_t i = 0; i < n_out; ++i) {
      f << fmt::format("{:.0f}s", drifts.front().size() > i ? drifts.front()[i].window.start_s
                                                             : 0.0);
      for (const auto& d : drifts) f << " " << (i < d.size() ? d[i].max_horizontal_m : 0.0);
      f << "\n";
    }
  }
  std::string plot = "plot ";
  for (size_t k = 0; k < names.size(); ++k) {
    plot += Quote(sc.File("bars.dat")) +
            fmt::format(" u {}:xtic(1) lc rgb '{}' t {}, ", k + 2, Colour(k), Quote(names[k]));
  }
  plot.resize(plot.size() - 2);
  const std::string script =
      "set title 'Maximum horizontal error inside each GNSS outage'\n"
      "set style data histograms\nset style histogram clustered gap 1\n"
      "set style fill solid 0.9 border -1\nset boxwidth 0.9\nset logscale y\n"
      "set xlabel 'outage (start time, s of week)'\nset ylabel 'max horizontal error [m]'\n"
      "set xtics rotate by -45\n" + plot + "\n";
  return Render(png, sc, script);
}

PlotResult PlotBiases(const std::string& png, const std::vector<BiasSeries>& series) {
  Scratch sc(png);
  if (series.empty() || series.front().t_s.empty()) return PlotResult{false, png, "no biases"};
  const double t0 = series.front().t_s.front();
  // Six small panels: the key inside, a few round x tics.
  const double span = series.front().t_s.back() - t0;
  const double raw_step = std::max(1.0, span / 3.0);
  const double mag = std::pow(10.0, std::floor(std::log10(raw_step)));
  const double step = std::ceil(raw_step / mag) * mag;
  std::string script = "set multiplot layout 2,3 title 'Sensor bias estimates'\n"
                       "set lmargin 10\nset rmargin 2\n"
                       "set key inside top right font ',8' samplen 2 opaque\n" +
                       fmt::format("set xtics {}\n", step) +
                       "set xlabel 'time from start [s]'\n";
  for (size_t k = 0; k < series.size(); ++k) {
    std::ofstream f(sc.File(fmt::format("b{}.dat", k)));
    const BiasSeries& b = series[k];
    for (size_t i = 0; i < b.t_s.size(); i += Stride(b.t_s.size())) {
      f << fmt::format("{:.3f} {:.4f} {:.4f} {:.4f} {:.3f} {:.3f} {:.3f}\n", b.t_s[i] - t0,
                       b.gyro_bias_deg_per_h[i].x(), b.gyro_bias_deg_per_h[i].y(),
                       b.gyro_bias_deg_per_h[i].z(), b.accel_bias_mgal[i].x(),
                       b.accel_bias_mgal[i].y(), b.accel_bias_mgal[i].z());
    }
  }
  const char* axes[3] = {"x", "y", "z"};
  for (int sensor = 0; sensor < 2; ++sensor) {
    for (int ax = 0; ax < 3; ++ax) {
      script += fmt::format("set title '{} bias {}'\nset ylabel '{}'\nplot ",
                            sensor == 0 ? "gyro" : "accelerometer", axes[ax],
                            sensor == 0 ? "[deg/h]" : "[mGal]");
      for (size_t k = 0; k < series.size(); ++k) {
        const bool truth = series[k].name == "truth";
        script += Quote(sc.File(fmt::format("b{}.dat", k))) +
                  fmt::format(" u 1:{} w l lw {} lc rgb '{}' t {}, ", 2 + sensor * 3 + ax,
                              truth ? 3 : 1.5, truth ? "#000000" : Colour(k),
                              Quote(series[k].name));
      }
      script.resize(script.size() - 2);
      script += "\n";
    }
  }
  script += "unset multiplot\n";
  return Render(png, sc, script);
}

PlotResult PlotDifferences(const std::string& png, const PlotSolution& reference,
                           const std::vector<PlotSolution>& others,
                           const std::vector<TimeWindow>& outages,
                           const std::vector<TimeWindow>& still) {
  Scratch sc(png);
  const ins::Trajectory& ref = *reference.trajectory;
  if (ref.empty()) return PlotResult{false, png, "empty reference"};
  const double t0 = ref.front().t_s;
  std::string plot_h = "plot ", plot_v = "plot ";
  for (size_t k = 0; k < others.size(); ++k) {
    const auto errs = ComputeErrors(*others[k].trajectory, ref);
    const std::string file = sc.File(fmt::format("d{}.dat", k));
    std::ofstream f(file);
    for (size_t i = 0; i < errs.size(); i += Stride(errs.size())) {
      f << fmt::format("{:.3f} {:.5f} {:.5f}\n", errs[i].t_s - t0,
                       std::hypot(errs[i].pos_ned_m.x(), errs[i].pos_ned_m.y()),
                       errs[i].pos_ned_m.z());
    }
    const std::string label = Quote(others[k].name + " - " + reference.name);
    plot_h += Quote(file) + fmt::format(" u 1:2 w l lw 1.5 lc rgb '{}' t {}, ", Colour(k + 1), label);
    plot_v += Quote(file) + fmt::format(" u 1:3 w l lw 1.5 lc rgb '{}' t {}, ", Colour(k + 1), label);
  }
  if (reference.std && !reference.std->empty()) {
    std::ofstream f(sc.File("std.dat"));
    const auto& sd = *reference.std;
    for (size_t i = 0; i < sd.size(); i += Stride(sd.size())) {
      f << fmt::format("{:.3f} {:.5f} {:.5f}\n", sd[i].t_s - t0,
                       3 * std::hypot(sd[i].pos_ned_m.x(), sd[i].pos_ned_m.y()),
                       3 * sd[i].pos_ned_m.z());
    }
    plot_h += Quote(sc.File("std.dat")) + " u 1:2 w l dt 2 lc rgb '#000000' t " +
              Quote("3 sigma " + reference.name) + ", ";
    plot_v += Quote(sc.File("std.dat")) + " u 1:3 w l dt 2 lc rgb '#000000' t " +
              Quote("3 sigma " + reference.name) + ", ";
  }
  plot_h.resize(plot_h.size() - 2);
  plot_v.resize(plot_v.size() - 2);
  const std::string script =
      "set multiplot layout 2,1 title 'Differences between estimators (no truth)'\n" +
      OutageRects(outages, t0) + StillRects(still, t0) + "set xlabel 'time from start [s]'\n"
      "set ylabel 'horizontal difference [m]'\n" + plot_h +
      "\nset ylabel 'down difference [m]'\n" + plot_v + "\nunset multiplot\n";
  return Render(png, sc, script);
}

PlotResult PlotHoldoutWindow(const std::string& png, const TimeWindow& window, size_t window_index,
                             const std::vector<std::string>& names,
                             const std::vector<const HoldoutScore*>& scores) {
  Scratch sc(png);
  const double t0 = window.start_s;
  std::vector<size_t> rows;
  for (size_t k = 0; k < scores.size() && k < names.size(); ++k) {
    if (scores[k] == nullptr) continue;
    std::ofstream f(sc.File(fmt::format("h{}.dat", k)));
    size_t n = 0;
    for (const HoldoutEpoch& e : scores[k]->detail) {
      if (e.window != window_index) continue;
      f << fmt::format("{:.3f} {:.5f} {:.5f} {:.5f} {:.5f}\n", e.t_s - t0, e.err_ned_m.x(),
                       e.err_ned_m.y(), e.std_ned_m.x(), e.std_ned_m.y());
      ++n;
    }
    if (n > 0) rows.push_back(k);
  }
  if (rows.empty()) return PlotResult{false, png, "no withheld fixes in the window"};
  std::string script = fmt::format(
      "set multiplot layout {},2 title {}\nset xrange [0:{:.3f}]\n"
      "set xlabel 'time from the window start [s]'\nset key inside top left font ',9' opaque\n",
      rows.size(),
      Quote(fmt::format("Holdout window [{:.2f}, {:.2f}] s of week: error against the withheld "
                        "fixes, +-1 / +-3 sigma of sqrt(std_est^2 + std_fix^2)",
                        window.start_s, window.end_s)),
      window.end_s - window.start_s);
  script += "set lmargin 10\nset rmargin 3\n";
  const char* axes[2] = {"north", "east"};
  for (size_t r = 0; r < rows.size(); ++r) {
    const size_t k = rows[r];
    const std::string d = Quote(sc.File(fmt::format("h{}.dat", k)));
    const bool has_std = scores[k]->has_std;
    for (int ax = 0; ax < 2; ++ax) {
      const int ecol = 2 + ax, scol = 4 + ax;
      script += fmt::format("set title {}\nset ylabel '{} error [m]'\nplot ",
                            Quote(names[k] + ": " + axes[ax]), axes[ax]);
      if (has_std) {
        script += fmt::format(
            "{} u 1:(-3*${}):(3*${}) w filledcurves fc rgb '#dfe6f2' fs solid 1.0 t '3 sigma', "
            "{} u 1:(-${}):(${}) w filledcurves fc rgb '#a9bbdb' fs solid 1.0 t '1 sigma', ",
            d, scol, scol, d, scol, scol);
      }
      script += fmt::format("{} u 1:{} w lp lw 1.5 pt 7 ps 0.5 lc rgb '{}' t {}\n", d, ecol,
                            Colour(k), Quote(names[k]));
    }
  }
  script += "unset multiplot\n";
  const int height = static_cast<int>(std::clamp(320.0 * rows.size() + 80.0, 450.0, 1400.0));
  return Render(png, sc, script, 1400, height);
}

PlotResult PlotAneesOverTime(const std::string& png, const std::vector<NamedSeries>& position,
                             const std::vector<NamedSeries>& attitude, double band_lo,
                             double band_hi, const std::vector<TimeWindow>& outages_from_start) {
  Scratch sc(png);
  bool any = false;
  auto panel = [&](const std::vector<NamedSeries>& series, const std::string& prefix,
                   const std::string& what) {
    std::string plot = fmt::format("plot {} lc rgb '#888888' dt 2 t '95 % band', {} lc rgb "
                                   "'#888888' dt 2 notitle, ",
                                   band_lo, band_hi);
    for (size_t k = 0; k < series.size(); ++k) {
      const std::string file = sc.File(prefix + std::to_string(k) + ".dat");
      std::ofstream f(file);
      for (size_t i = 0; i < series[k].x.size(); ++i) {
        if (!(series[k].y[i] > 0.0)) continue;
        f << series[k].x[i] << " " << series[k].y[i] << "\n";
        any = true;
      }
      plot += Quote(file) + fmt::format(" u 1:2 w l lw 1.5 lc rgb '{}' t {}, ", Colour(k + 1),
                                        Quote(series[k].name));
    }
    plot.resize(plot.size() - 2);
    return "set title " + Quote("ANEES of " + what + " over the runs (3 dof; 3 is consistent)") +
           "\nset ylabel 'ANEES'\nset logscale y\n" + plot + "\n";
  };
  const std::string rects = OutageRects(outages_from_start, 0.0);
  const std::string script = "set multiplot layout 2,1\nset xlabel 'time from start [s]'\n" +
                             rects + panel(position, "pos", "position") + rects +
                             panel(attitude, "att", "attitude") + "unset multiplot\n";
  if (!any) return PlotResult{false, png, "no ANEES series"};
  return Render(png, sc, script);
}

PlotResult PlotDriftDistribution(const std::string& png, const std::vector<std::string>& names,
                                 const std::vector<std::vector<double>>& drifts_m) {
  Scratch sc(png);
  std::string plot = "plot ";
  bool any = false;
  for (size_t k = 0; k < names.size() && k < drifts_m.size(); ++k) {
    std::vector<double> d = drifts_m[k];
    std::sort(d.begin(), d.end());
    if (d.empty()) continue;
    any = true;
    const std::string file = sc.File("cdf" + std::to_string(k) + ".dat");
    std::ofstream f(file);
    for (size_t i = 0; i < d.size(); ++i) {
      f << std::max(d[i], 1e-4) << " " << (i + 1.0) / d.size() << "\n";
    }
    plot += Quote(file) + fmt::format(" u 1:2 w steps lw 2 lc rgb '{}' t {}, ", Colour(k + 1),
                                      Quote(names[k]));
  }
  if (!any) return PlotResult{false, png, "no outages"};
  plot.resize(plot.size() - 2);
  const std::string script =
      "set title 'Maximum horizontal error inside each GNSS outage, every run and outage'\n"
      "set logscale x\nset xlabel 'max horizontal error in the outage [m]'\n"
      "set ylabel 'fraction of outages'\nset yrange [0:1]\nset key inside left top\n" +
      plot + "\n";
  return Render(png, sc, script, 1000, 650);
}

}  // namespace memsgins::eval
