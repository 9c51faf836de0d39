// Still (zero-velocity) detection from the IMU, optionally vetoed by a wheel speed or a
// reference speed: a windowed generalized likelihood-ratio test on specific force and
// angular rate in two frequency bands, with thresholds from the noise densities, robust to
// the vibration of an idling engine, and hysteresis. Works on any range of records, so it
// serves the smoother's zero-velocity factors and the KF's zero-velocity updates alike.
//
// Per record k (interval dt_k): f_k = dv_k / dt_k - b_a [m/s^2], w_k = dtheta_k / dt_k - b_g
// [rad/s] (b_a, b_g the known biases of the options, zero by default). A window is M blocks
// of B consecutive records (block_s, window_s). Still means: the body does not move relative
// to the Earth, so it senses a constant specific force of magnitude g (normal gravity,
// earth::GravityMagnitude at opts.llh, else 9.80665 m/s^2 within gravity_tolerance_mps2) and
// a constant rate (the Earth rate, |Om| = 7.3e-5 rad/s), plus white noise, residual biases
// and the vibration of a running engine: zero-mean oscillation at vibration_min_hz or above
// with RMS up to A = vibration_accel_mps2 and G = vibration_gyro_rad_per_s per axis.
//
// Low-frequency test (the motion itself). Block m has the Hann-weighted means
//   fb_m = sum h_k dv_k / sum h_k dt_k - b_a,   wb_m likewise,   h_k = sin^2(pi (k + 1/2) / B),
// whose white-noise variance per axis is sa^2 = vrw^2 sum h_k^2 dt_k / (sum h_k dt_k)^2
// (= 1.5 vrw^2 / T_b for a uniform block of length T_b), and through which a vibration at
// frequency f passes with gain |H| <= L = 1 / (pi x (x^2 - 1)), x = vibration_min_hz block_s
// (the Hann window's spectral envelope; 0.024 at x = 2.5, capped at 1 below x = 1.5). With sa'^2 = sa^2 + (A L)^2,
// sg'^2 = sg^2 + (G L)^2, the window means fm, wm, u = fm / |fm| and the bias priors
// N(0, ba^2) and N(0, bg^2) (ImuNoise accel_bias_std, gyro_bias_std: give the std of what is
// left of the biases), the GLRT statistic is
//   S = sum_m sum_i (fb_m,i - fm_i)^2 / sa'_i^2 + (|fm| - g)^2 / (u' Sa u / M + u' Ba u + dg^2)
//     + sum_m sum_i (wb_m,i - wm_i)^2 / sg'_i^2 + sum_i wm_i^2 / (sg'_i^2 / M + bg_i^2 + Om^2),
// (Sa, Ba the diagonal matrices of sa'^2, ba^2): the block-to-block changes (accelerating,
// braking, turning, pitching on the suspension, bumps), the specific-force magnitude
// (sustained acceleration: |f| = sqrt(g^2 + a^2)) and the mean rate (turning). The direction
// u of gravity is free (two parameters); for white noise and the exact priors S is
// chi-square with 6 M - 2 degrees of freedom (the Earth rate and gravity tolerance are
// offsets counted as variance, which only lowers S), so the window is still when
//   S <= gamma = ChiSquareQuantile(1 - false_alarm_probability, 6 M - 2).
//
// Variance test (the vibration band). Within each block, the plain weighted mean fp_m of the
// records with weights 1 / (vrw^2 / dt_k + A^2), and likewise for the rate:
//   V = sum_k sum_i (f_k,i - fp_m(k),i)^2 / (vrw_i^2 / dt_k + A^2)
//     + sum_k sum_i (w_k,i - wp_m(k),i)^2 / (arw_i^2 / dt_k + G^2)
// is chi-square with 6 (W - M) degrees of freedom for white noise (W = M B records) and
// smaller with engine vibration within A, G; road vibration beyond them makes it exceed
//   V <= gamma_v = ChiSquareQuantile(1 - false_alarm_probability, 6 (W - M)).
//
// What no IMU test can see: constant velocity on a straight, smooth road gives exactly the
// output of standing still. Two vetoes make such records moving whatever the IMU shows: the
// odometer (|wheel speed| > max_still_odometer_mps) and a reference speed from a navigation
// solution (opts.reference_speed, e.g. the GNSS-aided KF of a first pass: speed >
// max_speed_mps + 3 std). A real road also shakes the body beyond the engine's vibration,
// which the variance test sees.
//
// Per-record decision and hysteresis: each record takes the decision of the window centred
// on it (records [k - W/2, k - W/2 + W), clamped to the range). Then (1) moving gaps shorter
// than max_dropout_s between two still runs are filled (isolated false alarms; a gap holding
// a veto is kept); (2) each still run is checked for velocity: with f_0 the specific force
// of the run at rest (per axis, the median of the low-frequency block means over the central
// half of the run, robust to a start or stop reaching into it), the velocity change
// dv(t) = int (f - f_0) dt, integrated in the body frame outwards from the run's middle,
// must stay within max_velocity_change_mps; the run ends where it does not, the parts cut
// off are checked again as runs of their own, and of the pieces of one run only the
// longest stays still (two pieces separated by a velocity change cannot both be at rest: a
// stop followed by a start too smooth for the window test and a shorter stretch of smooth
// cruise keeps the stop); (3) still runs shorter than min_still_s are dropped.
//
// Uses: DetectStill over a whole record (or any range of it) for ZUPT intervals; TestStillWindow
// for one given window.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "memsgins/imu/error_model.h"
#include "memsgins/imu/imu_sample.h"

namespace memsgins::ins {

using math::Vec3;

// Speed of a reference solution at one time (the IMU centre's speed over the ground).
struct ReferenceSpeed {
  double t_s = 0.0;
  double speed_mps = 0.0;
  double std_mps = 0.0;
};

struct StillDetectorOptions {
  double window_s = 1.0;                    // M = max(1, round(window_s / block_s)) blocks
  double block_s = 0.25;                    // B = max(2, round(block_s / median dt)) records
  double false_alarm_probability = 1e-3;    // per window and test, white noise (file comment)
  double vibration_accel_mps2 = 0.2;        // A: RMS per axis of vibration accepted as still
  double vibration_gyro_rad_per_s = 0.003;  // G: 0.17 deg/s RMS per axis
  double vibration_min_hz = 10.0;           // lowest vibration frequency (engine idle orders)
  double min_still_s = 0.5;                 // shorter still runs are dropped
  double max_dropout_s = 0.2;               // shorter moving gaps between still runs are filled
  double max_velocity_change_mps = 0.05;    // velocity check of each run (0: off)
  // Position for the gravity magnitude; absent: 9.80665 m/s^2 with gravity_tolerance_mps2.
  std::optional<Vec3> llh;
  double gravity_tolerance_mps2 = 0.03;     // dg when llh is absent (|g| spans 9.78 .. 9.83)
  Vec3 gyro_bias_rad_per_s = Vec3::Zero();  // known biases removed from the rates
  Vec3 accel_bias_mps2 = Vec3::Zero();
  // Odometer veto: a record with |odometer_mps| above this is moving whatever the IMU shows.
  bool use_odometer = false;
  double max_still_odometer_mps = 0.05;
  // Reference-speed veto (sorted by time; empty: none): a record whose reference speed (the
  // latest one at or before it) exceeds max_speed_mps + 3 std_mps is moving.
  std::vector<ReferenceSpeed> reference_speed;
  double max_speed_mps = 0.3;
};

// One still interval: records [begin, end) of the series; t_start_s is the start of record
// begin's interval (the previous record's time), t_end_s the time of record end - 1.
struct StillInterval {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  std::size_t begin = 0;
  std::size_t end = 0;
};

// The tests of one window.
struct StillTest {
  double statistic = 0.0;           // S, the low-frequency GLRT
  double threshold = 0.0;           // gamma for this window's M
  double variance_statistic = 0.0;  // V
  double variance_threshold = 0.0;  // gamma_v (infinity when B = 1: no within-block spread)
  int num_samples = 0;              // W = M B
  int num_blocks = 0;               // M
  bool vetoed = false;              // odometer or reference speed
  bool still = false;               // S <= gamma, V <= gamma_v, no veto
};

struct StillDetection {
  std::size_t first_index = 0;           // records [first_index, first_index + still.size())
  int window_samples = 0;                // W of the interior windows
  int block_samples = 0;                 // B
  double threshold = 0.0;                // gamma of the interior windows
  double variance_threshold = 0.0;       // gamma_v of the interior windows
  double gravity_mps2 = 0.0;             // g used
  std::vector<double> statistic;         // S of the window centred on each record
  std::vector<double> variance_statistic;  // V of the same windows
  std::vector<char> vetoed;              // odometer or reference speed at each record
  std::vector<char> raw_still;           // window still (both tests, no veto), before hysteresis
  std::vector<char> still;               // after hysteresis (file comment)
  std::vector<StillInterval> intervals;  // runs of `still`, absolute record indices
};

// Tests records [begin, end) as one window (M = floor((end - begin) / B) blocks, the last
// records beyond M B unused). Throws memsgins::Error when the range holds fewer than 2 B
// records, times do not increase, an increment is not finite or the options or the noise are
// unusable (negative numbers, probability outside (0, 1)).
StillTest TestStillWindow(const imu::ImuSeries& imu, std::size_t begin, std::size_t end,
                          const imu::ImuNoise& noise, const StillDetectorOptions& opts = {});

// Detects still intervals over records [begin, end) (end clamped to imu.size()). The
// interval of record 0 is taken equal to that of record 1. Throws like TestStillWindow.
StillDetection DetectStill(const imu::ImuSeries& imu, const imu::ImuNoise& noise,
                           const StillDetectorOptions& opts = {}, std::size_t begin = 0,
                           std::size_t end = std::numeric_limits<std::size_t>::max());

// True when t lies in one of the intervals (t_start_s <= t <= t_end_s); the index of that
// interval in *which when given. Intervals must be sorted by time (DetectStill's are).
bool InStillInterval(const std::vector<StillInterval>& intervals, double t_s,
                     std::size_t* which = nullptr);

// Total duration of the intervals [s].
double TotalStillDuration(const std::vector<StillInterval>& intervals);

}  // namespace memsgins::ins
