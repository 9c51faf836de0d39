// The settings both estimators share, defined once below them: the forward KF
// (filter/kf.h), the smoother (graph/smoother.h) and the configuration (io/config.h) embed
// these types, so a setting has one name, one default and one validation everywhere.
//  - AidingMode, Discretization: the seed paper's three experiments and the KF's transition.
//  - TimeWindow: a closed time interval [start_s, end_s] (GNSS outages, holdout windows).
//  - RobustKernel: the robust loss on whitened GNSS residuals and its scale.
//  - GnssModel: how the GNSS position fixes are weighed (std floor, the KF's gate, the
//    smoother's robust loss). The antenna lever arm is each estimator's input, not part of
//    it: the KF may estimate it (KfInit), the smoother takes it with the fixes.
//  - VehicleModel (with OdometerModel): the land-vehicle constraints. The vehicle frame is
//    forward-right-down along the vehicle; the IMU body sits in it with
//    R_vb = DcmFromEuler(mounting_rpy_rad); the constraint point (rear-axle middle, the
//    odometer wheel) is at constraint_point_b_m from the IMU centre, body FRD
//    (ins/vehicle_frame.h has the kinematics). It is not the GNSS antenna, whose lever arm is
//    the estimators' `lever_arm_b`.
// The IMU noise and the bias model are imu::ImuNoise (imu/error_model.h), shared the same way.
#pragma once

#include <string>

#include "memsgins/ins/still_detector.h"
#include "memsgins/math/so3.h"

namespace memsgins::ins {

using math::Vec3;

enum class AidingMode {
  kInsOnly,            // no GNSS update at all: the covariance only grows
  kGnssUncompensated,  // GNSS updates; sensor errors neither estimated nor removed
  kGnssCompensated,    // GNSS updates; biases (and optional scale factors) estimated, the
                       // deterministic calibration errors removed beforehand
};

enum class Discretization { kRectangular, kTrapezoidal };

struct TimeWindow {
  double start_s = 0.0;
  double end_s = 0.0;
  bool Contains(double t_s) const { return t_s >= start_s && t_s <= end_s; }
};

enum class RobustLoss { kNone, kHuber, kCauchy };

struct RobustKernel {
  RobustLoss loss = RobustLoss::kNone;
  double scale_sigma = 1.0;  // in units of the whitened residual
  bool Active() const { return loss != RobustLoss::kNone; }
};

struct GnssModel {
  double min_std_m = 0.01;  // KF: a fix's std below this (0 included) is raised to it, per axis
  // KF gate: an epoch is rejected when its NIS exceeds the chi-square (3 dof) quantile of this
  // probability; <= 0 or >= 1 disables the gate.
  double gating_probability = 0.9999;
  // KF: after this many consecutive rejections the next epoch is used whatever its NIS, so a
  // filter that has drifted (after a long outage) recovers; <= 0: never.
  int max_consecutive_rejections = 5;
  RobustKernel loss;  // smoother: robust loss on the whitened GNSS residual
  // The velocity of the fixes that carry one (GnssSample::has_velocity) is measured too, its
  // std floored at min_vel_std_mps; the KF gates it on its own NIS (3 dof, same probability).
  bool use_velocity = true;
  double min_vel_std_mps = 0.001;
};

// Wheel speed (ImuSample::odometer_mps): forward speed of the constraint point = (1 + s) times
// the wheel speed, s a scale-factor error.
struct OdometerModel {
  bool use = false;
  double std_mps = 0.1;     // forward-speed std of one measurement
  double interval_s = 0.1;  // one measurement per this interval (0 = every IMU epoch / node)
  double scale = 0.0;       // initial value and prior mean of s [-]
  double scale_std = 0.0;   // its prior std; 0 = s held at `scale`
  double scale_rw = 0.0;    // random-walk density of s in the KF [1/sqrt(s)]
  bool EstimateScale() const { return use && scale_std > 0.0; }
};

struct VehicleModel {
  bool zero_velocity = false;  // ZUPT inside the still intervals
  double zero_velocity_std_mps = 0.02;
  bool zero_angular_rate = false;                 // ZARU inside the still intervals
  double zero_angular_rate_std_rad_per_s = 1e-4;  // 20 deg/h, on top of arw^2 / T
  double still_update_interval_s = 0.1;           // ZUPT / ZARU measurement interval
  double still_margin_s = 0.3;                    // still intervals shrunk by this at both ends

  bool non_holonomic = false;  // NHC: no lateral / vertical velocity at the constraint point
  double nhc_lateral_std_mps = 0.1;
  double nhc_vertical_std_mps = 0.1;
  double nhc_interval_s = 0.1;  // one NHC measurement per this interval

  OdometerModel odometer;

  Vec3 constraint_point_b_m = Vec3::Zero();  // IMU centre -> constraint point, body FRD [m]
  Vec3 mounting_rpy_rad = Vec3::Zero();      // IMU-to-vehicle angles (OB_GINS bodyangle)
  bool estimate_mounting = false;            // pitch and yaw estimated (roll is not observable)
  Vec3 mounting_std_rad = Vec3::Constant(0.08726646259971647);  // their prior std (5 deg)

  // The still detector behind ZUPT / ZARU (its position, biases and reference speeds are
  // the pipeline's to fill in).
  StillDetectorOptions still_detector;

  bool Still() const { return zero_velocity || zero_angular_rate; }
  bool Any() const { return Still() || non_holonomic || odometer.use; }
  // The mounting angles are estimated and something measures them (NHC or the odometer).
  bool MountingObserved() const { return estimate_mounting && (non_holonomic || odometer.use); }
};

// Throws memsgins::Error naming `what` and the offending setting: every std of an enabled
// measurement positive and finite, intervals and margins >= 0, the odometer scale > -1,
// angles and lever arm finite, |mounting pitch| <= 1.2 rad (the Euler angles near singular).
void ValidateVehicleModel(const VehicleModel& v, const std::string& what);
void ValidateRobustKernel(const RobustKernel& k, const std::string& what);
// min_std_m positive and finite, gating_probability finite, the loss as above.
void ValidateGnssModel(const GnssModel& g, const std::string& what);

}  // namespace memsgins::ins
