// i2Nav GNSS position files: one fix a line,
//   sow lat lon h std_n std_e std_d                                   (7 columns)
//   sow lat lon h v_n v_e v_d std_n std_e std_d std_vn std_ve std_vd  (13 columns)
// GPS seconds of week, latitude and longitude [deg], ellipsoidal height [m], 1-sigma [m];
// the position is the antenna's. The 13-column variant (KF-GINS's layout, the position std in
// columns 8-10) adds the antenna's velocity relative to the Earth, v_n v_e v_d [m/s] in NED
// at the fix, and its 1-sigma std_vn std_ve std_vd [m/s]: every fix read from it has
// has_velocity set. The layout of the first data line holds for the whole file.
//
// Same text rules as the IMU reader (io/imu_file.h). Checked besides: latitude in [-90, 90],
// longitude in [-180, 360) (kept in (-pi, pi]), height in [-10 km, 1000 km], every position
// std finite and >= kMinGnssStdM, every velocity std finite and >= kMinGnssVelocityStdMps (a
// zero std is the classic cause of NaN solutions downstream; a std of 1e-200 m is as bad: its
// inverse square overflows, the smoother's cost is inf).
#pragma once

#include <limits>
#include <string>

#include "memsgins/ins/measurements.h"

namespace memsgins::io {

// The smallest GNSS position std the readers accept, 0.1 mm: no GNSS position is known
// better, and the weights 1 / std^2 of every estimator stay far from overflow.
constexpr double kMinGnssStdM = 1e-4;
// The smallest GNSS velocity std the readers accept, 0.1 mm/s (Doppler velocities are good to
// a few mm/s at best).
constexpr double kMinGnssVelocityStdMps = 1e-4;

struct GnssReadOptions {
  // Time window [start_s, end_s], inclusive. Reading stops at the first fix after end_s.
  double start_s = -std::numeric_limits<double>::infinity();
  double end_s = std::numeric_limits<double>::infinity();
  // Throw when no fix is inside the window (a GNSS file is optional for INS-only runs, but a
  // given one that holds nothing is a mistake).
  bool require_records = true;
};

// Latitude and longitude in radians inside the returned samples.
ins::GnssSeries ReadGnssFile(const std::string& path, const GnssReadOptions& options = {});

// Writes the 7-column layout, or the 13-column one when the fixes carry a velocity (degrees,
// shortest round-trip decimals) through an AtomicFileWriter. Throws Error when some fixes
// carry a velocity and others do not (one layout holds for a whole file).
void WriteGnssFile(const std::string& path, const ins::GnssSeries& fixes);

}  // namespace memsgins::io
