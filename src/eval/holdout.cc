#include "memsgins/eval/holdout.h"

#include <algorithm>
#include <cmath>

#include "memsgins/earth/earth.h"
#include "memsgins/math/statistics.h"

namespace memsgins::eval {
namespace {

// Position std linear in time between the std epochs, held outside them.
Vec3 PosStdAt(const std::vector<EpochStd>& stds, double t, size_t* hint) {
  if (stds.size() == 1 || t <= stds.front().t_s) return stds.front().pos_ned_m;
  if (t >= stds.back().t_s) return stds.back().pos_ned_m;
  size_t i = std::min(*hint, stds.size() - 2);
  if (stds[i].t_s > t) i = 0;
  while (i + 2 < stds.size() && stds[i + 1].t_s <= t) ++i;
  *hint = i;
  const EpochStd& a = stds[i];
  const EpochStd& b = stds[i + 1];
  const double span = b.t_s - a.t_s;
  const double u = span > 0.0 ? std::clamp((t - a.t_s) / span, 0.0, 1.0) : 0.0;
  return a.pos_ned_m + u * (b.pos_ned_m - a.pos_ned_m);
}

}  // namespace

HoldoutScore ScoreHoldout(const ins::Trajectory& trajectory, const std::vector<EpochStd>& stds,
                          const ins::GnssSeries& withheld, const std::vector<TimeWindow>& windows,
                          const Vec3& lever_arm_b_m) {
  HoldoutScore sc;
  sc.has_std = !stds.empty();
  for (const TimeWindow& w : windows) sc.windows.push_back(HoldoutWindowScore{w, 0, 0.0});
  const double gate = math::ChiSquareQuantile(0.95, 2.0);
  TruthInterpolator interp(trajectory);
  size_t hint = 0;
  Vec3 ratio_sq = Vec3::Zero();
  size_t inside = 0;
  for (const ins::GnssSample& g : withheld) {
    size_t k = 0;
    while (k < windows.size() && !windows[k].Contains(g.t_s)) ++k;
    if (k == windows.size()) continue;
    ins::NavState x;
    if (!interp.At(g.t_s, &x)) continue;
    HoldoutEpoch e;
    e.t_s = g.t_s;
    e.window = k;
    const Vec3 antenna = earth::GeodeticAddNed(x.llh, x.q_nb * lever_arm_b_m);
    e.err_ned_m = earth::NedOffset(g.llh, antenna);
    HoldoutWindowScore& ws = sc.windows[k];
    ++ws.fixes;
    ws.max_horizontal_m = std::max(ws.max_horizontal_m, e.err_ned_m.head<2>().norm());
    if (sc.has_std) {
      const Vec3 s_est = PosStdAt(stds, g.t_s, &hint);
      e.std_ned_m = (s_est.cwiseAbs2() + g.std_ned_m.cwiseAbs2()).cwiseSqrt();
      const Vec3 z = e.err_ned_m.cwiseQuotient(e.std_ned_m);
      ratio_sq += z.cwiseAbs2();
      e.inside_95 = z.head<2>().squaredNorm() <= gate;
      if (e.inside_95) ++inside;
    }
    sc.detail.push_back(e);
  }
  sc.epochs = sc.detail.size();
  double sum_max_sq = 0.0;
  size_t with_fixes = 0;
  for (const HoldoutWindowScore& w : sc.windows) {
    if (w.fixes == 0) continue;
    sum_max_sq += w.max_horizontal_m * w.max_horizontal_m;
    ++with_fixes;
  }
  if (with_fixes > 0) sc.rms_of_max_horizontal_m = std::sqrt(sum_max_sq / with_fixes);
  if (sc.has_std && sc.epochs > 0) {
    const double n = static_cast<double>(sc.epochs);
    sc.ratio_ned = (ratio_sq / n).cwiseSqrt();
    sc.inside_95_share = static_cast<double>(inside) / n;
  }
  return sc;
}

namespace {

// Horizontal speed [m/s] at each fix from the fixes about 1 s before and after it (the
// nearest at or beyond 1 s); negative where either is missing or the two are more than 10 s
// apart (a gap).
std::vector<double> FixSpeeds(const ins::GnssSeries& gnss) {
  std::vector<double> v(gnss.size(), -1.0);
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < gnss.size(); ++i) {
    const double t = gnss[i].t_s;
    while (lo + 1 <= i && gnss[lo + 1].t_s <= t - 1.0) ++lo;
    if (hi < i) hi = i;
    while (hi < gnss.size() && gnss[hi].t_s < t + 1.0) ++hi;
    if (hi >= gnss.size() || gnss[lo].t_s > t - 1.0) continue;
    const double dt = gnss[hi].t_s - gnss[lo].t_s;
    if (dt > 10.0) continue;
    v[i] = earth::NedOffset(gnss[lo].llh, gnss[hi].llh).head<2>().norm() / dt;
  }
  return v;
}

bool Near(const TimeWindow& a, const TimeWindow& b, double gap_s) {
  return a.start_s < b.end_s + gap_s && b.start_s < a.end_s + gap_s;
}

}  // namespace

std::vector<TimeWindow> PlaceAutoHoldout(const ins::GnssSeries& gnss, double t_first_s,
                                         double t_last_s, const std::vector<TimeWindow>& avoid,
                                         const AutoHoldoutOptions& o) {
  std::vector<TimeWindow> out;
  if (gnss.size() < 3 || !(t_last_s > t_first_s)) return out;
  const double margin = std::min(o.edge_margin_s, o.short_mission_share * (t_last_s - t_first_s));
  const double a = t_first_s + margin;
  const double b = t_last_s - margin;
  if (b - a < o.window_s) return out;
  const std::vector<double> speed = FixSpeeds(gnss);
  std::vector<double> dts;
  for (size_t i = 1; i < gnss.size(); ++i) dts.push_back(gnss[i].t_s - gnss[i - 1].t_s);
  std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
  const double median_dt = std::max(dts[dts.size() / 2], 1e-3);
  const size_t min_fixes = std::max<size_t>(
      3, static_cast<size_t>(std::floor(0.5 * o.window_s / median_dt)));

  auto acceptable = [&](const TimeWindow& w) {
    for (const TimeWindow& v : avoid) {
      if (Near(w, v, o.min_gap_s)) return false;
    }
    for (const TimeWindow& v : out) {
      if (Near(w, v, o.min_gap_s)) return false;
    }
    auto it = std::upper_bound(gnss.begin(), gnss.end(), w.start_s,
                               [](double t, const ins::GnssSample& g) { return t < g.t_s; });
    size_t fixes = 0, moving = 0;
    for (; it != gnss.end() && it->t_s < w.end_s; ++it) {
      ++fixes;
      if (speed[static_cast<size_t>(it - gnss.begin())] >= o.min_speed_mps) ++moving;
    }
    return fixes >= min_fixes && moving >= o.moving_share * static_cast<double>(fixes);
  };

  const int slots = std::max(1, static_cast<int>(std::floor((b - a) / o.spacing_s)));
  const double slot_len = (b - a) / slots;
  constexpr double kStep = 0.5;
  for (int k = 0; k < slots; ++k) {
    const double s0 = a + k * slot_len;                      // earliest start in the slot
    const double s1 = a + (k + 1) * slot_len - o.window_s;   // latest start in the slot
    if (s1 < s0) continue;
    const double centre = 0.5 * (s0 + s1);
    const int steps = static_cast<int>(std::floor((s1 - s0) / (2.0 * kStep))) + 1;
    for (int j = 0; j < 2 * steps + 1; ++j) {
      // centre, centre - step, centre + step, centre - 2 step, ...
      const double offset = (j % 2 == 1 ? -1.0 : 1.0) * ((j + 1) / 2) * kStep;
      const double s = std::round((centre + offset) / kStep) * kStep;
      if (s < s0 - 1e-9 || s > s1 + 1e-9) continue;
      const TimeWindow w{s, s + o.window_s};
      if (acceptable(w)) {
        out.push_back(w);
        break;
      }
    }
  }
  std::sort(out.begin(), out.end(),
            [](const TimeWindow& x, const TimeWindow& y) { return x.start_s < y.start_s; });
  return out;
}

}  // namespace memsgins::eval
