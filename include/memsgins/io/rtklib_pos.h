// RTKLIB solution files (.pos) as GNSS position input.
//
// Layout (RTKLIB's solution output, as rnx2rtkp and rtkpost write it): header lines starting
// with '%', the last of them naming the columns; then one epoch a line:
//   time  position  Q  ns  sd1 sd2 sd3  sd12 sd23 sd31  age  ratio  [velocity and its std]
// time: "yyyy/mm/dd hh:mm:ss.sss" or "week tow" (two fields), on the scale the column header
// names: GPST, UTC (GPS = UTC + leap_seconds) or JST (UTC + 9 h).
// position, by the header's names:
//   latitude(deg) longitude(deg) height(m)          degrees, metres
//   latitude(d'") longitude(d'") height(m)          "ddd mm ss.sss" (three fields each; the sign
//                                                   on the degrees applies to all three)
//   x-ecef(m) y-ecef(m) z-ecef(m)                   ECEF metres
// Baseline (e/n/u-baseline) and other layouts are refused: they need the base position.
// Q: 1 fixed, 2 float, 3 SBAS, 4 DGPS, 5 single, 6 PPP. The std: sdn sde sdu [m] (ellipsoidal
// lat/lon/height layouts) are taken as std_ned_m = (sdn, sde, sdu), the up std being the down
// std; with ECEF, the covariance built from sdx sdy sdz and the signed square roots sdxy sdyz
// sdzx is rotated into NED at the fix (C_n = R_ne C_e R_en) and its diagonal's square roots
// kept. Heights are ellipsoidal unless the header says "geodetic" (a warning then).
// Velocities (RTKLIB's out-outvel option): when the header names the columns vn(m/s) ve(m/s)
// vu(m/s) [sdvn sdve sdvu sdvne sdveu sdvun] (lat/lon/height) or vx(m/s) vy(m/s) vz(m/s) [sdvx
// sdvy sdvz sdvxy sdvyz sdvzx] (ECEF), each fix gets has_velocity, v_ned_mps = (vn, ve, -vu)
// or R_ne v_e, and vel_std_ned_mps = (sdvn, sdve, sdvu) or the square roots of the diagonal of
// R_ne C_e R_en (the cross terms sdvne sdveu sdvun of lat/lon/height files are not used). A
// velocity std component below kMinGnssVelocityStdMps (RTKLIB prints 0.0000 where it has none)
// or without its column takes RtklibReadOptions::velocity_std_ned_mps; without it that is an
// error naming the line. An epoch whose velocity and velocity std (its columns present) are all
// zero (RTKLIB found no velocity) is read without a velocity, counted in
// epochs_without_velocity and warned about. Files without a header are read as positions only.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "memsgins/ins/measurements.h"

namespace memsgins::io {

struct RtklibReadOptions {
  // Window [start_s, end_s] in GPS seconds of the first epoch's week.
  double start_s = -std::numeric_limits<double>::infinity();
  double end_s = std::numeric_limits<double>::infinity();
  // Solution qualities kept (Q values); empty = all.
  std::vector<int> quality;
  // GPS - UTC for UTC/JST time columns.
  double leap_seconds = 18.0;
  // Lower bound of every std component per Q (index Q = 1..6; index 0 unused): RTKLIB's std of
  // float solutions is often as small as that of fixed ones. 0 = use the reported std (which
  // must then be > 0).
  std::array<double, 7> min_std_m{};
  // The velocity std [m/s] NED of the epochs whose file std is 0 or absent (per component);
  // nullopt = the file's std must be >= kMinGnssVelocityStdMps.
  std::optional<ins::Vec3> velocity_std_ned_mps;
};

struct RtklibData {
  ins::GnssSeries fixes;  // quality set to Q; latitude and longitude in radians
  int gps_week = -1;      // the week t = 0 belongs to, when the time column tells it
  std::array<long, 7> read_by_quality{};  // epochs in the window per Q (0: other values)
  std::array<long, 7> kept_by_quality{};
  long epochs_without_velocity = 0;  // kept epochs of a velocity file with no velocity solution
  std::vector<std::string> warnings;
};

// Throws InputError(path, line, ...) for unreadable lines, an unknown layout, a bad value or a
// file (or window) without epochs.
RtklibData ReadRtklibPos(const std::string& path, const RtklibReadOptions& options = {});

}  // namespace memsgins::io
