// Figures of the comparison report, rendered by gnuplot (Debian's gnuplot-nox, pngcairo).
// Each function writes one PNG and returns false (with a reason) when gnuplot is missing or
// fails, so a run without gnuplot still writes every other result.
#pragma once

#include <string>
#include <vector>

#include "memsgins/eval/holdout.h"
#include "memsgins/eval/metrics.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/nav_state.h"

namespace memsgins::eval {

// One estimator as the plots see it.
struct PlotSolution {
  std::string name;                       // legend label ("kf", "rts", "fg")
  const ins::Trajectory* trajectory = nullptr;
  const std::vector<EpochError>* errors = nullptr;  // empty without a truth
  const std::vector<EpochStd>* std = nullptr;
};

struct PlotResult {
  bool ok = false;
  std::string path;     // the PNG
  std::string message;  // why not, when !ok
};

// Is gnuplot on the PATH?
bool GnuplotAvailable();

// East vs north [m] from the first epoch: the truth (if any), each solution, the GNSS fixes,
// and the stretches of the truth (or the first solution) inside outages drawn thick.
PlotResult PlotTrajectory(const std::string& png, const ins::Trajectory& truth,
                          const std::vector<PlotSolution>& solutions, const ins::GnssSeries& gnss,
                          const std::vector<TimeWindow>& outages);

// Position, velocity and attitude errors against time (three panels of N/E/D or r/p/y) of one
// solution with its +-3 sigma envelope, outages shaded.
PlotResult PlotErrors(const std::string& png, const PlotSolution& solution,
                      const std::vector<TimeWindow>& outages);

// Horizontal error of every solution against time on one panel (log scale), outages shaded
// grey and the land-vehicle still intervals (ZUPT) green.
PlotResult PlotHorizontalErrors(const std::string& png, const std::vector<PlotSolution>& solutions,
                                const std::vector<TimeWindow>& outages,
                                const std::vector<TimeWindow>& still = {});

// Per-outage maximum horizontal drift, one bar group per outage, one bar per solution.
PlotResult PlotDriftBars(const std::string& png, const std::vector<std::string>& names,
                         const std::vector<std::vector<OutageDrift>>& drifts);

// Sensor-error estimates of each solution against time, with the truth when given.
struct BiasSeries {
  std::string name;
  std::vector<double> t_s;
  std::vector<Vec3> gyro_bias_deg_per_h;
  std::vector<Vec3> accel_bias_mgal;
};
PlotResult PlotBiases(const std::string& png, const std::vector<BiasSeries>& series);

// Without truth: the difference of each solution to a reference solution (horizontal and
// vertical [m]) with the reference's 3-sigma, outages shaded grey, still intervals green.
PlotResult PlotDifferences(const std::string& png, const PlotSolution& reference,
                           const std::vector<PlotSolution>& others,
                           const std::vector<TimeWindow>& outages,
                           const std::vector<TimeWindow>& still = {});

// One holdout window: for each estimator (a row of panels), its north and east errors
// against the withheld fixes (estimated antenna - fix) against time, with the +-1 sigma
// (dark) and +-3 sigma (light) bands of the combined std sqrt(std_est^2 + std_fix^2).
// scores[k] belongs to names[k]; window_index selects the epochs of scores[k]->detail.
PlotResult PlotHoldoutWindow(const std::string& png, const TimeWindow& window, size_t window_index,
                             const std::vector<std::string>& names,
                             const std::vector<const HoldoutScore*>& scores);

// Monte Carlo figures. A named series of (x, y) points.
struct NamedSeries {
  std::string name;
  std::vector<double> x, y;
};
// ANEES of position (top) and attitude (bottom) against time from the start [s], one line per
// estimator, with the 95 % chi-square band [band_lo, band_hi] and the outages (seconds from
// the start) shaded; log y.
PlotResult PlotAneesOverTime(const std::string& png, const std::vector<NamedSeries>& position,
                             const std::vector<NamedSeries>& attitude, double band_lo,
                             double band_hi, const std::vector<TimeWindow>& outages_from_start);
// Empirical cumulative distribution of the per-outage maximum horizontal error of each
// estimator over every run and outage (log x).
PlotResult PlotDriftDistribution(const std::string& png, const std::vector<std::string>& names,
                                 const std::vector<std::vector<double>>& drifts_m);

}  // namespace memsgins::eval
