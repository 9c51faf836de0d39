// Motion profiles: the commanded motion of a simulated vehicle as six smooth scalar channels,
// the ZYX Euler angles (roll, pitch, yaw) of R_nb and the velocity in the body frame v_b.
//
// Each channel is its initial value plus a sequence of non-overlapping moves. A move changes
// the channel by delta over [t0, t0 + T] with a trapezoidal rate whose edges are raised
// cosines of length r (0 < r <= T/2):
//
//   rate(tau) = R (1 - cos(pi tau / r)) / 2            0 <= tau <= r
//             = R                                      r <= tau <= T - r
//             = R (1 - cos(pi (T - tau) / r)) / 2      T - r <= tau <= T
//   R = delta / (T - r)
//
// so the rate and its first derivative are continuous everywhere (zero at both ends of a
// move) and the value has the closed form integral used below. r = T/2 is a smoothstep. The
// rate's second derivative jumps at the knots t0, t0 + r, t0 + T - r, t0 + T; quadrature
// over the motion splits its intervals there.
//
// Times are seconds from the profile start (t = 0); the simulator adds the GPS time.
#pragma once

#include <array>
#include <vector>

#include "memsgins/math/so3.h"

namespace memsgins::sim {

using math::Mat3;
using math::Quat;
using math::Vec3;

struct Move {
  double t0_s = 0.0;
  double duration_s = 0.0;
  double ramp_s = 0.0;
  double delta = 0.0;
};

// The value and rate of a channel at a time.
struct ChannelValue {
  double value = 0.0;
  double rate = 0.0;
};

// Value and rate of one move at tau seconds after its start, tau in [0, T].
ChannelValue EvaluateMove(const Move& m, double tau_s);

class MotionChannel {
 public:
  explicit MotionChannel(double initial_value = 0.0);

  // Appends a move. Moves must come in time order and must not overlap (throws Error).
  // A move with delta == 0 is ignored.
  void AddMove(const Move& m);

  ChannelValue At(double t_s) const;
  double initial_value() const { return initial_value_; }
  double FinalValue() const;
  // End of the last move (0 when there is none).
  double LastMoveEndS() const;
  const std::vector<Move>& moves() const { return moves_; }
  // Appends the knots of this channel lying strictly inside (a, b).
  void AppendKnots(double a_s, double b_s, std::vector<double>* knots) const;

 private:
  double initial_value_;
  std::vector<Move> moves_;
  std::vector<double> value_before_;  // channel value at the start of each move
};

// Index of the channels in MotionProfile::channels.
enum Channel { kRoll = 0, kPitch, kYaw, kVelX, kVelY, kVelZ, kNumChannels };

// Euler angles, body velocity and their time derivatives at one time.
struct MotionSample {
  Vec3 rpy_rad = Vec3::Zero();
  Vec3 rpy_rate_rad_per_s = Vec3::Zero();
  Vec3 v_b_mps = Vec3::Zero();
  Vec3 a_b_mps2 = Vec3::Zero();  // time derivative of the body-frame components of v_b
};

// A window of time without GNSS, seconds from the profile start, open interval (start, end).
struct TimeSpan {
  double start_s = 0.0;
  double end_s = 0.0;
};

struct MotionProfile {
  Vec3 llh0 = Vec3::Zero();  // initial position of the IMU centre [rad, rad, m]
  double duration_s = 0.0;   // the motion runs over [0, duration_s]
  std::array<MotionChannel, kNumChannels> channels;
  // Spans during which the motion definition marks GNSS invisible (gnss-ins-sim column 9).
  std::vector<TimeSpan> gnss_blocked;
  // The channels describe the vehicle frame v (forward-right-down along the vehicle); the
  // IMU body b is mounted in it with R_vb = DcmFromEuler(imu_mounting_rpy_rad), so that
  // R_nb = R_nv R_vb (the IMU at the vehicle's reference point). Zero: the IMU is the vehicle.
  Vec3 imu_mounting_rpy_rad = Vec3::Zero();

  MotionSample At(double t_s) const;
  // All knots of all channels strictly inside (a, b), sorted, duplicates removed.
  void Knots(double a_s, double b_s, std::vector<double>* knots) const;
};

// The body rate relative to the navigation frame from ZYX Euler angles and their rates:
//   omega_nb^b = (roll' - yaw' sin(pitch),
//                 pitch' cos(roll) + yaw' sin(roll) cos(pitch),
//                 -pitch' sin(roll) + yaw' cos(roll) cos(pitch)).
Vec3 BodyRateFromEulerRates(const Vec3& rpy_rad, const Vec3& rpy_rate_rad_per_s);

// Limits that turn "reach this target" commands into durations; the defaults are
// gnss-ins-sim's "high mobility" (1 m/s^2, 0.5 rad/s^2, 2 rad/s) plus a jerk limit.
struct MobilityLimits {
  double max_accel_mps2 = 1.0;                // peak |dv_b/dt| per axis
  double max_jerk_mps3 = 1.5707963267948966;  // peak |d2v_b/dt2| (pi/2: 1 s edges at 1 m/s^2)
  double max_rate_rad_per_s = 2.0;            // peak Euler-angle rate
  double max_angular_accel_rad_per_s2 = 0.5;
};

// The shortest move of a channel by |delta| within a peak rate and a peak rate derivative:
// R = min(max_rate, sqrt(2 max_rate_dot |delta| / pi)), r = pi R / (2 max_rate_dot),
// T = |delta| / R + r. Returns {T, r}; {0, 0} for delta == 0.
struct MoveTiming {
  double duration_s = 0.0;
  double ramp_s = 0.0;
};
MoveTiming FastestMove(double delta, double max_rate, double max_rate_dot);

// Builds a MotionProfile segment by segment, keeping the current time and channel values.
// Each segment type below is one manoeuvre of the scenario files (docs/SCENARIOS.md); all
// angles in rad, speeds in m/s, times in s. transition_s is the edge length of rate changes.
class MotionBuilder {
 public:
  // Initial attitude rpy, body velocity, position.
  MotionBuilder(const Vec3& llh0, const Vec3& rpy0_rad, const Vec3& v_b0_mps);

  double now_s() const { return now_s_; }
  double Current(Channel c) const { return current_[c]; }
  double forward_speed_mps() const { return current_[kVelX]; }

  // Holds everything (static if the speed is zero, straight cruise otherwise).
  void Hold(double duration_s, bool gnss_visible = true);
  // Changes the forward speed to target at accel (>0), edges of transition_s.
  void ChangeSpeed(double target_mps, double accel_mps2, double transition_s,
                   bool gnss_visible = true);
  // Changes the forward speed to target within duration_s (smooth over the whole duration
  // when transition_s >= duration_s / 2).
  void ChangeSpeedIn(double target_mps, double duration_s, double transition_s,
                     bool gnss_visible = true);
  // Flat turn: yaw changes by angle (signed, positive = clockwise seen from above) at a peak
  // yaw rate (>0), edges of transition_s. With bank = true the roll follows the coordinated
  // bank atan(v * yaw_rate / g) in and out over the edges.
  void Turn(double angle_rad, double rate_rad_per_s, double transition_s, bool coordinated,
            bool gnss_visible = true);
  // Pitch to pitch_rad over transition_s, hold it, and back to the previous pitch over
  // transition_s at the end; duration_s in total.
  void PitchExcursion(double pitch_rad, double duration_s, double transition_s,
                      bool gnss_visible = true);
  // Every channel changes by delta[c] over duration_s with edges of ramp[c] (clamped to
  // duration_s / 2); the generic command behind the gnss-ins-sim rows.
  void Command(double duration_s, const std::array<double, kNumChannels>& delta,
               const std::array<double, kNumChannels>& ramp, bool gnss_visible = true);

  // Finishes the profile (the builder is left empty).
  MotionProfile Build();

 private:
  void Advance(double duration_s, bool gnss_visible);
  void AddMove(Channel c, double t0, double duration, double ramp, double delta);

  MotionProfile profile_;
  std::array<double, kNumChannels> current_{};
  double now_s_ = 0.0;
};

}  // namespace memsgins::sim
