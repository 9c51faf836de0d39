// Aiding measurements shared by the estimators, the simulator and the readers.
#pragma once

#include <vector>

#include "memsgins/math/so3.h"

namespace memsgins::ins {

using math::Vec3;

// A GNSS fix of the antenna: its position, and its velocity when the receiver gives one
// (Doppler): the antenna's velocity relative to the Earth, NED axes at the fix.
struct GnssSample {
  double t_s = 0.0;                // GPS seconds of week
  Vec3 llh = Vec3::Zero();         // antenna latitude [rad], longitude [rad], height [m]
  Vec3 std_ned_m = Vec3::Ones();   // 1-sigma north, east, down [m]; always > 0 once read
  int quality = 0;                 // RTKLIB Q flag when known (1 fixed, 2 float, ...), else 0
  bool has_velocity = false;
  Vec3 v_ned_mps = Vec3::Zero();
  Vec3 vel_std_ned_mps = Vec3::Ones();  // 1-sigma [m/s]; > 0 when has_velocity
};

using GnssSeries = std::vector<GnssSample>;

}  // namespace memsgins::ins
