// Simulated GNSS position fixes of the antenna along a reference trajectory.
//
// Epochs: every GPS time sow = offset_s + j / rate_hz (j integer) inside (start, end] of the
// trajectory, so 1 Hz with offset 0 gives whole seconds and offset 0.5 s the half seconds.
// The true antenna is r_antenna = r_imu + R_nb lever_b (docs/CONVENTIONS.md), displaced in
// the NED frame of the IMU point through ECEF (earth::GeodeticAddNed). The reported fix is the
// true antenna moved by an NED error
//   e = white + gauss_markov + outlier,
//   white ~ N(0, diag(std^2)) each epoch;
//   gauss_markov: per axis, first order, std sigma and correlation time tau, stationary
//     start, exact discretisation over the epoch spacing (imu::GaussMarkov*);
//   outlier: with probability p each epoch, a vector of length magnitude_m in a uniformly
//     random direction.
// Fixes inside an outage window (open interval (start, end), seconds from the trajectory
// start) are dropped, after the noise is drawn, so the outages do not change the noise of
// the other fixes. The std written with each fix is the configured white std.
//
// Velocity (velocity_white_std_ned_mps > 0): each fix also carries the true antenna velocity
// relative to the Earth, NED,
//   v_antenna = v_n + R_nb (omega_eb^b x lever_b),  omega_eb^b = omega_ib^b - R_bn omega_ie^n,
// from the trajectory's truth at the fix, plus white noise N(0, diag(std^2)) per epoch, and
// that std; the velocity rate is the fix rate. Its noise comes from a stream of its own, so
// the position noise is the same with and without velocity. 0 (the default) = no velocity.
#pragma once

#include <cstdint>
#include <vector>

#include "memsgins/ins/measurements.h"
#include "memsgins/sim/motion.h"
#include "memsgins/sim/trajectory.h"

namespace memsgins::sim {

struct GnssSimOptions {
  double rate_hz = 1.0;               // 0 < rate <= 100
  double offset_s = 0.0;              // epoch phase in GPS seconds
  Vec3 lever_arm_b_m = Vec3::Zero();  // antenna in the body frame, FRD [m]
  Vec3 white_std_ned_m = Vec3(0.3, 0.3, 0.5);
  Vec3 gauss_markov_std_ned_m = Vec3::Zero();
  double gauss_markov_corr_time_s = 300.0;
  double outlier_probability = 0.0;  // per epoch, in [0, 1]
  double outlier_magnitude_m = 0.0;
  Vec3 velocity_white_std_ned_mps = Vec3::Zero();  // 0 = no velocity; else every axis > 0
  bool HasVelocity() const { return velocity_white_std_ned_mps.maxCoeff() > 0.0; }
};

// Periodic outages: windows (start + i period, start + i period + length) for i >= 0 while
// the window starts before the end of the trajectory.
struct PeriodicOutages {
  double start_s = 0.0;
  double length_s = 0.0;
  double period_s = 0.0;
};

// The explicit windows, the periodic ones (period_s > 0) and the motion's own blocked spans
// as one sorted list of non-overlapping windows (overlapping ones merged), clipped to
// [0, duration_s]. Throws Error on a window with end <= start or a periodic length >= period.
std::vector<TimeSpan> OutageWindows(const std::vector<TimeSpan>& explicit_windows,
                                    const PeriodicOutages* periodic,
                                    const std::vector<TimeSpan>& motion_blocked, double duration_s);

// The antenna's velocity relative to the Earth, NED at the IMU point [m/s]:
// v_n + R_nb (omega_eb^b x lever_b), omega_eb^b = omega_ib^b - R_bn omega_ie^n.
Vec3 AntennaVelocityNed(const TrueState& state, const Vec3& lever_arm_b_m);

// True when t is inside one of the sorted windows (open intervals).
bool InOutage(const std::vector<TimeSpan>& windows, double t_s);

struct SimulatedGnss {
  ins::GnssSeries fixes;  // what gnss.txt holds (t_s in GPS seconds)
  // Per written fix: the true antenna position, the NED error added, outlier flag.
  std::vector<Vec3> true_antenna_llh;
  std::vector<Vec3> error_ned_m;
  std::vector<bool> is_outlier;
  // Per written fix when the options have a velocity: the true antenna velocity and the NED
  // velocity error added [m/s]; empty otherwise.
  std::vector<Vec3> true_antenna_v_ned_mps;
  std::vector<Vec3> velocity_error_ned_mps;
  size_t dropped_in_outages = 0;
};

// time_offset_s: GPS time of the trajectory's t = 0. The outage windows may come in any
// order (they are merged as by OutageWindows).
SimulatedGnss SimulateGnss(const ReferenceTrajectory& trajectory, const GnssSimOptions& options,
                           const std::vector<TimeSpan>& outages, double time_offset_s,
                           std::uint64_t seed);

// Throws Error naming the field when an option is out of range.
void ValidateGnssOptions(const GnssSimOptions& options);

}  // namespace memsgins::sim
