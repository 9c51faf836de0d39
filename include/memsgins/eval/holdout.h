// Withheld-GNSS validation: scoring an estimated trajectory against GNSS fixes the estimators
// never saw (holdout windows and imposed outages), for recordings without a truth. Also the
// placement of holdout windows where the vehicle moves (`--holdout auto`).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "memsgins/eval/metrics.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/nav_state.h"

namespace memsgins::eval {

// One withheld fix compared with the estimate.
struct HoldoutEpoch {
  double t_s = 0.0;
  size_t window = 0;                 // index into the windows scored
  Vec3 err_ned_m = Vec3::Zero();     // estimated antenna - fix, in the fix's NED
  Vec3 std_ned_m = Vec3::Zero();     // sqrt(s_est^2 + s_fix^2) per axis; 0 without estimator std
  bool inside_95 = false;            // e_NE^T Sigma^-1 e_NE <= chi2(0.95, 2 dof)
};

struct HoldoutWindowScore {
  TimeWindow window;
  size_t fixes = 0;                  // withheld fixes inside the window the estimate covers
  double max_horizontal_m = 0.0;     // 0 without fixes
};

struct HoldoutScore {
  std::vector<HoldoutWindowScore> windows;
  // RMS over the windows holding fixes of each window's maximum horizontal error.
  double rms_of_max_horizontal_m = 0.0;
  // Per axis N, E, D: RMS over all withheld epochs of err_i / std_i. NaN without std.
  Vec3 ratio_ned = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  // Share of withheld epochs inside the 95 % horizontal ellipse. NaN without std.
  double inside_95_share = std::numeric_limits<double>::quiet_NaN();
  size_t epochs = 0;
  bool has_std = false;
  std::vector<HoldoutEpoch> detail;  // every scored epoch, in time order
};

// Scores a trajectory (IMU centre, sorted by time) against the withheld fixes inside the
// windows (open intervals, as TimeWindow::Contains). At each fix, the trajectory is
// interpolated at the fix time (TruthInterpolator: position linear, attitude slerp), moved to
// the antenna by R_nb * lever_arm_b_m (body FRD), and differenced with the fix in NED
// (earth::NedOffset). The estimator's position std is interpolated linearly in time between
// its std epochs (held at the first / last outside them) and combined with the fix's reported
// std as sqrt(s_est^2 + s_fix^2). Fixes outside the trajectory's span or outside every window
// are skipped. Empty std: the ratio and the share are NaN.
HoldoutScore ScoreHoldout(const ins::Trajectory& trajectory, const std::vector<EpochStd>& std,
                          const ins::GnssSeries& withheld, const std::vector<TimeWindow>& windows,
                          const Vec3& lever_arm_b_m);

// `--holdout auto`: windows of window_s seconds where the GNSS fixes say the vehicle moves.
struct AutoHoldoutOptions {
  double window_s = 30.0;
  double min_speed_mps = 0.5;        // horizontal speed from fixes about 1 s either side
  double moving_share = 0.9;         // of the window's fixes moving faster than min_speed_mps
  double edge_margin_s = 120.0;      // none in the first / last edge_margin_s ...
  double short_mission_share = 0.25; // ... or in the first / last quarter of a shorter mission
  double spacing_s = 300.0;          // one window per spacing_s of the span left (at least one)
  double min_gap_s = 30.0;           // between two windows (and to `avoid`), GNSS on
};
// Windows inside [t_first_s, t_last_s], spread evenly: the span left after the edge margins
// (min(edge_margin_s, short_mission_share * (t_last_s - t_first_s)) at each end) is cut into
// max(1, floor(span / spacing_s)) equal slots and each slot gets the window nearest its centre
// (start times on a 0.5 s grid) that lies inside the slot, where at least moving_share of the
// fixes move and hold at least half the fixes the median interval gives, and that stays
// min_gap_s away from every window in `avoid` and every window placed. Slots without one are
// left out; the result may be empty (the caller says why).
std::vector<TimeWindow> PlaceAutoHoldout(const ins::GnssSeries& gnss, double t_first_s,
                                         double t_last_s, const std::vector<TimeWindow>& avoid,
                                         const AutoHoldoutOptions& options = {});

}  // namespace memsgins::eval
