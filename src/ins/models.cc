#include "memsgins/ins/models.h"

#include <cmath>

#include "memsgins/error.h"

namespace memsgins::ins {
namespace {

bool PositiveFinite(double x) { return x > 0.0 && std::isfinite(x); }
bool NonNegativeFinite(double x) { return x >= 0.0 && std::isfinite(x); }

}  // namespace

void ValidateVehicleModel(const VehicleModel& v, const std::string& what) {
  const std::string w = what + ": ";
  if ((v.zero_velocity && !PositiveFinite(v.zero_velocity_std_mps)) ||
      (v.zero_angular_rate && !PositiveFinite(v.zero_angular_rate_std_rad_per_s)) ||
      (v.non_holonomic &&
       !(PositiveFinite(v.nhc_lateral_std_mps) && PositiveFinite(v.nhc_vertical_std_mps))) ||
      (v.odometer.use && !PositiveFinite(v.odometer.std_mps))) {
    throw Error(w + "the std of every vehicle measurement in use must be positive and finite");
  }
  const double nonneg[] = {v.still_update_interval_s, v.still_margin_s,     v.nhc_interval_s,
                           v.odometer.interval_s,     v.odometer.scale_std, v.odometer.scale_rw};
  for (double x : nonneg) {
    if (!NonNegativeFinite(x)) {
      throw Error(w + "vehicle intervals, margins and odometer scale std must be >= 0 and finite");
    }
  }
  if (!std::isfinite(v.odometer.scale) || v.odometer.scale <= -1.0) {
    throw Error(w + "the odometer scale must be finite and > -1");
  }
  if (!v.mounting_rpy_rad.allFinite() || !v.constraint_point_b_m.allFinite()) {
    throw Error(w + "the mounting angles and the constraint point must be finite");
  }
  if (v.estimate_mounting &&
      !((v.mounting_std_rad.array() > 0.0).all() && v.mounting_std_rad.allFinite())) {
    throw Error(w + "the mounting prior std must be positive and finite");
  }
  if (std::abs(v.mounting_rpy_rad.y()) > 1.2) {
    throw Error(w + "mounting pitch beyond +-69 deg (the Euler angles are near singular)");
  }
}

void ValidateRobustKernel(const RobustKernel& k, const std::string& what) {
  if (k.Active() && !PositiveFinite(k.scale_sigma)) {
    throw Error(what + ": the robust loss scale must be positive and finite");
  }
}

void ValidateGnssModel(const GnssModel& g, const std::string& what) {
  if (!PositiveFinite(g.min_std_m)) {
    throw Error(what + ": the GNSS std floor min_std_m must be positive and finite");
  }
  if (!std::isfinite(g.gating_probability)) {
    throw Error(what + ": the GNSS gating_probability must be finite");
  }
  if (!PositiveFinite(g.min_vel_std_mps)) {
    throw Error(what + ": the GNSS velocity std floor min_vel_std_mps must be positive and finite");
  }
  ValidateRobustKernel(g.loss, what + ": GNSS loss");
}

}  // namespace memsgins::ins
