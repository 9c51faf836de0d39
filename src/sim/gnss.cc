#include "memsgins/sim/gnss.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/imu/error_model.h"
#include "memsgins/imu/random.h"

namespace memsgins::sim {
namespace {

bool FiniteVec(const Vec3& v) { return v.allFinite(); }

// Stream ids of the GNSS random draws (imu::MixSeed(seed, stream)).
constexpr std::uint64_t kWhiteStream = 101;
constexpr std::uint64_t kGaussMarkovStream = 102;
constexpr std::uint64_t kOutlierStream = 103;
constexpr std::uint64_t kVelocityStream = 104;

}  // namespace

void ValidateGnssOptions(const GnssSimOptions& o) {
  if (!(o.rate_hz > 0.0 && o.rate_hz <= 100.0)) {
    throw Error("gnss rate_hz must be in (0, 100], got " + std::to_string(o.rate_hz));
  }
  if (!std::isfinite(o.offset_s)) throw Error("gnss offset_s must be finite");
  if (!FiniteVec(o.lever_arm_b_m)) throw Error("gnss lever arm must be finite");
  if (!FiniteVec(o.white_std_ned_m) || !(o.white_std_ned_m.minCoeff() > 0.0)) {
    throw Error("gnss std_ned_m must be finite and > 0 (a zero std makes estimators fail)");
  }
  if (!FiniteVec(o.gauss_markov_std_ned_m) || o.gauss_markov_std_ned_m.minCoeff() < 0.0) {
    throw Error("gnss gauss_markov std_ned_m must be finite and >= 0");
  }
  if (!(o.gauss_markov_corr_time_s > 0.0)) {
    throw Error("gnss gauss_markov corr_time_s must be > 0");
  }
  if (!(o.outlier_probability >= 0.0 && o.outlier_probability <= 1.0)) {
    throw Error("gnss outliers probability must be in [0, 1]");
  }
  if (!(o.outlier_magnitude_m >= 0.0) || !std::isfinite(o.outlier_magnitude_m)) {
    throw Error("gnss outliers magnitude_m must be finite and >= 0");
  }
  const Vec3& sv = o.velocity_white_std_ned_mps;
  if (!FiniteVec(sv) || !((sv.array() == 0.0).all() || (sv.array() > 0.0).all())) {
    throw Error(
        "gnss velocity_std_mps must be finite and either 0 (no velocity) or > 0 on "
        "every axis (a zero std makes estimators fail)");
  }
}

std::vector<TimeSpan> OutageWindows(const std::vector<TimeSpan>& explicit_windows,
                                    const PeriodicOutages* periodic,
                                    const std::vector<TimeSpan>& motion_blocked,
                                    double duration_s) {
  std::vector<TimeSpan> all;
  for (const TimeSpan& w : explicit_windows) {
    if (!std::isfinite(w.start_s) || !std::isfinite(w.end_s) || !(w.end_s > w.start_s)) {
      throw Error("outage window [" + std::to_string(w.start_s) + ", " + std::to_string(w.end_s) +
                  "]: the end must come after the start");
    }
    all.push_back(w);
  }
  if (periodic != nullptr && periodic->period_s > 0.0) {
    const PeriodicOutages& p = *periodic;
    if (!(p.length_s > 0.0) || !(p.length_s < p.period_s) || !std::isfinite(p.start_s)) {
      throw Error("periodic outages: need 0 < length_s < period_s and a finite start_s");
    }
    for (double s = p.start_s; s < duration_s; s += p.period_s) {
      all.push_back(TimeSpan{s, s + p.length_s});
    }
  }
  all.insert(all.end(), motion_blocked.begin(), motion_blocked.end());
  std::sort(all.begin(), all.end(),
            [](const TimeSpan& a, const TimeSpan& b) { return a.start_s < b.start_s; });
  std::vector<TimeSpan> merged;
  for (TimeSpan w : all) {
    w.start_s = std::max(w.start_s, 0.0);
    w.end_s = std::min(w.end_s, duration_s);
    if (!(w.end_s > w.start_s)) continue;
    if (!merged.empty() && w.start_s <= merged.back().end_s) {
      merged.back().end_s = std::max(merged.back().end_s, w.end_s);
    } else {
      merged.push_back(w);
    }
  }
  return merged;
}

Vec3 AntennaVelocityNed(const TrueState& s, const Vec3& lever_arm_b_m) {
  const Vec3 omega_ie_n = earth::EarthRateNed(s.llh.x());
  const Vec3 omega_eb_b = s.omega_ib_b - s.R_nb.transpose() * omega_ie_n;
  return s.v_n + s.R_nb * omega_eb_b.cross(lever_arm_b_m);
}

bool InOutage(const std::vector<TimeSpan>& windows, double t) {
  // The last window starting before t.
  auto it = std::upper_bound(windows.begin(), windows.end(), t,
                             [](double tt, const TimeSpan& w) { return tt < w.start_s; });
  if (it == windows.begin()) return false;
  --it;
  return t > it->start_s && t < it->end_s;
}

SimulatedGnss SimulateGnss(const ReferenceTrajectory& traj, const GnssSimOptions& o,
                           const std::vector<TimeSpan>& outage_windows, double time_offset_s,
                           std::uint64_t seed) {
  ValidateGnssOptions(o);
  // Sorted, merged and checked, as InOutage needs them.
  const std::vector<TimeSpan> outages =
      OutageWindows(outage_windows, nullptr, {}, traj.duration_s());
  imu::GaussianRng white_rng(imu::MixSeed(seed, kWhiteStream));
  imu::GaussianRng gm_rng(imu::MixSeed(seed, kGaussMarkovStream));
  imu::GaussianRng outlier_rng(imu::MixSeed(seed, kOutlierStream));
  imu::GaussianRng velocity_rng(imu::MixSeed(seed, kVelocityStream));
  const bool has_velocity = o.HasVelocity();

  const double dt = 1.0 / o.rate_hz;
  const double tol = 1e-9;
  // First epoch strictly after the start: sow_j = offset + j dt > time_offset_s.
  double j = std::floor((time_offset_s - o.offset_s) * o.rate_hz);
  while (o.offset_s + j * dt - time_offset_s <= tol) j += 1.0;

  SimulatedGnss out;
  Vec3 gm = Vec3::Zero();
  const bool has_gm = o.gauss_markov_std_ned_m.maxCoeff() > 0.0;
  const double phi = imu::GaussMarkovPhi(dt, o.gauss_markov_corr_time_s);
  const Vec3 gm_step_std =
      imu::GaussMarkovDiscreteVariance(o.gauss_markov_std_ned_m, o.gauss_markov_corr_time_s, dt)
          .cwiseSqrt();
  bool first = true;
  for (;; j += 1.0) {
    const double sow = o.offset_s + j * dt;
    const double t = sow - time_offset_s;
    if (t > traj.duration_s() + tol) break;
    const double tc = std::min(t, traj.duration_s());

    // Noise draws happen for every epoch, also those later dropped in outages.
    Vec3 white(white_rng.Normal(), white_rng.Normal(), white_rng.Normal());
    white = white.cwiseProduct(o.white_std_ned_m);
    if (has_gm) {
      const Vec3 z(gm_rng.Normal(), gm_rng.Normal(), gm_rng.Normal());
      if (first) {
        gm = z.cwiseProduct(o.gauss_markov_std_ned_m);
      } else {
        gm = phi * gm + z.cwiseProduct(gm_step_std);
      }
    }
    first = false;
    Vec3 outlier = Vec3::Zero();
    bool is_outlier = false;
    if (o.outlier_probability > 0.0) {
      const double u = outlier_rng.Uniform();
      // Direction uniform on the sphere: a normalised standard normal vector.
      Vec3 d(outlier_rng.Normal(), outlier_rng.Normal(), outlier_rng.Normal());
      if (u < o.outlier_probability && d.norm() > 0.0) {
        outlier = o.outlier_magnitude_m * d.normalized();
        is_outlier = true;
      }
    }
    Vec3 velocity_error = Vec3::Zero();
    if (has_velocity) {
      const Vec3 z(velocity_rng.Normal(), velocity_rng.Normal(), velocity_rng.Normal());
      velocity_error = z.cwiseProduct(o.velocity_white_std_ned_mps);
    }
    if (InOutage(outages, t)) {
      ++out.dropped_in_outages;
      continue;
    }
    const ins::NavState s = traj.NavAt(tc);
    const Vec3 lever_n = s.q_nb * o.lever_arm_b_m;
    const Vec3 antenna = earth::GeodeticAddNed(s.llh, lever_n);
    const Vec3 error = white + gm + outlier;
    ins::GnssSample fix;
    fix.t_s = sow;
    fix.llh = earth::GeodeticAddNed(antenna, error);
    fix.std_ned_m = o.white_std_ned_m;
    if (has_velocity) {
      const Vec3 v_antenna = AntennaVelocityNed(traj.At(tc), o.lever_arm_b_m);
      fix.has_velocity = true;
      fix.v_ned_mps = v_antenna + velocity_error;
      fix.vel_std_ned_mps = o.velocity_white_std_ned_mps;
      out.true_antenna_v_ned_mps.push_back(v_antenna);
      out.velocity_error_ned_mps.push_back(velocity_error);
    }
    out.fixes.push_back(fix);
    out.true_antenna_llh.push_back(antenna);
    out.error_ned_m.push_back(error);
    out.is_outlier.push_back(is_outlier);
  }
  return out;
}

}  // namespace memsgins::sim
