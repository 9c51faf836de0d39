// The forward error-state Kalman filter: strapdown mechanization of the IMU increments
// (ins/strapdown.h), covariance propagation at a lower rate (filter/error_state.h), GNSS
// antenna-position updates with chi-square gating and closed-loop feedback
// (filter/update.h), and the storage the RTS pass (filter/rts.h) needs.
//
// Time line. The filter starts at the first IMU epoch t_0 at or after init.nav.t_s; the
// initial state is taken to hold there. Each later IMU record i is the increment over
// (t_{i-1}, t_i]. A GNSS epoch strictly inside an IMU interval splits it (ins::SplitSample):
// mechanize to the epoch, update, go on with the rest. A GNSS epoch within
// max(1e-6 s, 1e-3 dt) of an IMU epoch is taken at that epoch. The covariance is propagated
// over intervals of covariance_interval_s (<= 0: every IMU sample), always closed at a GNSS
// epoch and at the end of the data. The output at an IMU epoch is the state after any update
// at that epoch.
//
// Feedback. After an update the error-state estimate dx is applied to the nominal state
// (q <- Exp(phi) q, v += dv, llh <- llh (+) dr through ECEF, sensor errors +=) and reset to
// zero. The covariance is not transformed by the reset (its Jacobian is I to first order).
//
// Sensor errors. Each increment is compensated with the current estimates before the
// mechanization, dtheta ./ (1 + sg) - bg dt and dv ./ (1 + sa) - ba dt (error_state.h). With
// a finite corr_time_s the estimates decay between updates with the Gauss-Markov model's
// conditional mean (b <- Phi_bb b at each covariance step), consistent with the error-state
// model; with tau = inf they are held. Only the in-run share reverts: where the initial std
// (KfInit::sensors_std) exceeds the noise's Gauss-Markov std, the excess is a turn-on
// constant and Phi_bb = exp(-w T / tau) with w = sigma^2 / sigma_0^2 (ProcessNoise in
// error_state.h).
//
// Land vehicles. ZUPT, ZARU, NHC and odometer updates (filter/vehicle.h, KfOptions::vehicle)
// are made at IMU epochs after any GNSS update there, each closing the covariance step like
// a GNSS epoch; the mounting pitch and yaw and the odometer scale can be states (27).
//
// Outputs: the navigation state and its std (float) at every IMU epoch; the sensor-error
// estimates and std once per covariance step (SensorAt() finds the one in force at a time).
//
// Sensor-error states whose initial std and process noise are both zero (for instance the
// biases in the gnss_uncompensated mode) keep exactly zero variance: they are never changed
// by an update, and the RTS pass skips them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "memsgins/filter/error_state.h"
#include "memsgins/filter/innovation_trace.h"
#include "memsgins/filter/vehicle.h"
#include "memsgins/imu/error_model.h"
#include "memsgins/imu/imu_sample.h"
#include "memsgins/imu/imu_source.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/ins/nav_state.h"
#include "memsgins/ins/strapdown.h"

namespace memsgins::filter {

// The seed paper's three experiments (ins/models.h AidingMode).
using KfMode = ins::AidingMode;

// A time window [start_s, end_s] whose GNSS epochs are not used (a blockage).
using OutageWindow = ins::TimeWindow;

struct KfOptions {
  KfMode mode = KfMode::kGnssCompensated;
  Discretization discretization = Discretization::kTrapezoidal;
  bool estimate_scale_factors = false;  // 21 states
  bool estimate_lever_arm = false;      // 24 states (with the scale-factor states, frozen
                                        // when estimate_scale_factors is false)
  // Covariance propagation interval; <= 0 propagates at every IMU sample.
  double covariance_interval_s = 0.1;
  // The GNSS measurement model (ins/models.h): std floor, NIS gate, forced use after
  // max_consecutive_rejections (its robust loss is the smoother's).
  ins::GnssModel gnss;
  std::vector<OutageWindow> gnss_outages;
  bool store_for_rts = true;
  // Output (trajectory, nav_std, and the epochs RTS smooths) at every IMU epoch; false: only
  // at the epochs that close a covariance step (covariance_interval_s, GNSS and vehicle
  // updates, the last epoch), so a long mission's outputs do not grow with the IMU rate.
  bool every_imu_epoch = true;
  ins::StrapdownOptions strapdown;
  // Called with the fraction of the IMU records processed, about every 1 % (for a progress
  // display); empty = none.
  std::function<void(double fraction)> progress;
  // Land-vehicle updates (filter/vehicle.h), all off by default. With estimate_mounting or an
  // estimated odometer scale the filter runs the 27-state layout.
  VehicleOptions vehicle;
  // When set, the run records its GNSS innovations, the transitions and the process noise per
  // source between them (filter/innovation_trace.h; its memory grows with the GNSS epochs).
  // Land-vehicle and GNSS velocity updates are not part of the trace: with any of them on
  // (gnss.use_velocity and a fix with a velocity), RunForwardKf throws.
  InnovationTrace* trace = nullptr;
};

struct KfInit {
  ins::NavState nav;                         // at (or just before) the first IMU epoch used
  Vec3 pos_std_ned_m = Vec3::Constant(1.0);  // 1-sigma north, east, down [m]
  Vec3 vel_std_ned_mps = Vec3::Constant(0.1);
  Vec3 att_std_rad = Vec3::Constant(0.01);  // std of phi along north, east, down [rad]
  SensorErrors sensors;                     // initial estimates
  SensorErrors sensors_std;                 // their 1-sigma; zero = known exactly
};

// KF-GINS's defaults for the sensor-error std: the noise block's bias and scale std.
SensorErrors SensorStdFromNoise(const imu::ImuNoise& noise);

// Navigation std at one IMU epoch, compact (float).
struct NavStd {
  Eigen::Vector3f pos_ned_m = Eigen::Vector3f::Zero();
  Eigen::Vector3f vel_ned_mps = Eigen::Vector3f::Zero();
  Eigen::Vector3f att_rad = Eigen::Vector3f::Zero();  // std of phi N, E, D
};

// Sensor-error estimate and std from one covariance step on (until the next record).
struct SensorRecord {
  double t_s = 0.0;
  SensorErrors value;
  SensorErrors std;
};

enum class GnssStatus : std::uint8_t {
  kUsed,
  kRejected,     // NIS above the gate
  kForced,       // NIS above the gate but used after max_consecutive_rejections
  kInOutage,     // inside an OutageWindow
  kOutsideSpan,  // before the first or after the last IMU epoch
  kInvalid,      // non-finite position or std
  kNotUsedMode,  // ins_only mode
};

struct GnssEpochStat {
  double t_s = 0.0;
  double nis = 0.0;  // 0 when no innovation was formed
  GnssStatus status = GnssStatus::kUsed;
  // The innovation per axis N, E, D over its std, y_a / sqrt(S_aa) (zero when none was formed):
  // white and of unit variance when the model fits (tune::TestWhiteness).
  Eigen::Vector3f normalized = Eigen::Vector3f::Zero();
};

struct GnssStats {
  int used = 0;  // kUsed + kForced
  int rejected = 0;
  int in_outage = 0;
  int outside_span = 0;
  int invalid = 0;
  double gate_nis = 0.0;              // the threshold (inf when disabled)
  double mean_nis = 0.0;              // over the used epochs
  // GNSS velocity (fixes with has_velocity, GnssModel::use_velocity), gated on its own NIS.
  int velocity_used = 0;
  int velocity_rejected = 0;
  double velocity_mean_nis = 0.0;
  std::vector<GnssEpochStat> epochs;  // every GNSS epoch, in time order
  std::vector<GnssEpochStat> rejected_epochs;
};

// Counts of one kind of land-vehicle update (filter/vehicle.h).
struct ConstraintStats {
  int used = 0;
  int rejected = 0;       // NIS above the gate
  double mean_nis = 0.0;  // over the used ones
};
struct VehicleStats {
  ConstraintStats zero_velocity, zero_angular_rate, non_holonomic, odometer;
};

// What the RTS pass needs from the forward pass, stored compactly per covariance step k
// (step 0 is the initial state):
//   Phi_k (from step k-1 to k): its 9 navigation rows (9 x n) and the diagonal of the
//     sensor-error rows (n - 9), the only non-zero part of those rows;
//   P-_k (upper triangle, row-major), and where step k had an update, P+_k and the
//     feedback dx_k applied to the nominal state;
//   epoch_end_k: number of output epochs with t <= t_k (output epochs in (t_{k-1}, t_k]
//     are [epoch_end_{k-1}, epoch_end_k)).
// The nominal states at the steps are those of the output trajectory and sensor records.
struct RtsStorage {
  int n = 0;                // state size (15, 21, 24 or 27)
  std::vector<double> t_s;  // per step
  std::vector<std::uint32_t> epoch_end;
  std::vector<std::int32_t> update_index;  // -1 or the index into p_plus / feedback
  std::vector<double> phi;                 // per step: PhiStride()
  std::vector<double> p_minus;             // per step: TriStride()
  std::vector<double> p_plus;              // per update step: TriStride()
  std::vector<double> feedback;            // per update step: n
  std::vector<std::uint8_t> frozen;        // per state: 1 if its variance is identically zero

  int PhiStride() const { return kNavStates * n + (n - kNavStates); }
  int TriStride() const { return n * (n + 1) / 2; }
  size_t Steps() const { return t_s.size(); }
  size_t Bytes() const;
};

// The full n x n covariance stored at step k: P+_k (after its update; P-_k when it had none)
// or, with after_update = false, P-_k.
Eigen::MatrixXd StepCovariance(const RtsStorage& storage, size_t k, bool after_update = true);

// Outputs shared by the forward pass and the RTS pass.
struct FilterSolution {
  ins::Trajectory trajectory;         // one NavState per IMU epoch from t_0 on
  std::vector<NavStd> nav_std;        // per IMU epoch
  std::vector<SensorRecord> sensors;  // per covariance step, in time order
};

// The sensor record in force at t (the last one with t_s <= t; the first one before it).
const SensorRecord& SensorAt(const std::vector<SensorRecord>& records, double t_s);

struct KfResult : FilterSolution {
  int state_size = 0;
  size_t first_imu_index = 0;  // IMU record of trajectory[0]
  GnssStats gnss;
  VehicleStats vehicle;
  RtsStorage rts;  // empty unless options.store_for_rts
};

// Runs the forward filter over the whole IMU series. Throws memsgins::Error on an empty or
// non-increasing IMU series, unsorted GNSS epochs, a non-finite initial state or bad options.
KfResult RunForwardKf(const imu::ImuSeries& imu, const ins::GnssSeries& gnss, const KfInit& init,
                      const imu::ImuNoise& noise, const KfOptions& options);
// The same reading the records from a source, once (a file read as a stream: with
// options.every_imu_epoch false nothing in the result grows with the IMU rate).
KfResult RunForwardKf(imu::ImuSource& imu, const ins::GnssSeries& gnss, const KfInit& init,
                      const imu::ImuNoise& noise, const KfOptions& options);

}  // namespace memsgins::filter
