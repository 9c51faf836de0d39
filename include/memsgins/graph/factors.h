// The smoother's cost functions, all with analytic Jacobians.
//
// A node holds four parameter blocks, all in ECEF (WGS84):
//   p   [3]  IMU-centre position [m]
//   q   [4]  q_eb, body FRD -> ECEF, Eigen order (x, y, z, w), LeftQuaternionManifold
//            (tangent: rotation vector delta_e on the left, R_eb <- Exp(delta_e) R_eb)
//   v   [3]  velocity relative to the Earth, in ECEF axes [m/s]
//   b   [6]  gyro bias [rad/s] (0..2), accelerometer bias [m/s^2] (3..5)
// Jacobians are computed in the tangent and lifted to the quaternion's four coefficients with
// LiftTangentJacobian (rotation_manifold.h). Every residual is whitened: r = W e with
// W^T W the inverse covariance of e.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "memsgins/graph/preintegration.h"
#include "memsgins/ins/measurements.h"
#include "memsgins/math/so3.h"

namespace memsgins::graph {

using math::Quat;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr int kPositionSize = 3;
constexpr int kQuaternionSize = 4;
constexpr int kVelocitySize = 3;
constexpr int kBiasSize = 6;

// IMU factor between nodes i and j. Parameters (p_i, q_i, v_i, b_i, p_j, q_j, v_j); the
// 9-dim residual (in the body frame of node i, see preintegration.h):
//   r_R = Log(R_i^T E R_j dR_c^T),          E = Exp(Omega T), dR_c = Exp(J_R_bg dbg) dR
//   r_V = R_i^T w_v - dV_c,   r_P = R_i^T w_p - dP_c,
// where w_v, w_p are (2) and (3) of preintegration.h solved for R_i dV and R_i dP:
//   w_v = v_j - v_i - int g + 2 W (p_j - p_i) + rot_v,
//   w_p = p_j - p_i - v_i T - int (T - tau) g + W (T^2 v_i + T^3 g_i / 3)
//         - W^2 (2 T^3 v_i / 3 + T^4 g_i / 6) + rot_p,
// rot_v = sum A_k R_i X_k over (W, M1), (-W^2/2, M2), (-G, P2 - T dP/2) and
// rot_p = sum A_k R_i X_k over (2W, P2), (W, P1), (-W^2/2, T M2 - M3), (-W^2, Q), (-4 W^2, P3),
// (-G, P3 - T^2 dP/6) (the moments at the linearisation point), dbg = bg_i - bg_lin and
// dV_c, dP_c the first-order bias-corrected increments. Tangent Jacobians:
//   d r_R / d delta_i = -Jl^-1(r_R) R_i^T,     d r_R / d delta_j = Jl^-1(r_R) R_i^T E,
//   d r_R / d bg = -Jr^-1(r_R) Jr(-J_R_bg dbg) J_R_bg,
//   d r_{V,P} / d delta_i = R_i^T ([w]x - sum A_k [R_i X_k]x),
//   d r_V / d p_j = R_i^T (-G_j T/2 + 2W),     d r_P / d p_j = R_i^T (I - G_j T^2/6),
//   d r_V / d p_i = R_i^T (-G_i T/2 + G G_i T^3/12 - 2W),
//   d r_P / d p_i = R_i^T (-I - G_i T^2/3 + G G_i T^4/24 + (W T^3/3 - W^2 T^4/6) G_i),
//   d r_P / d v_i = R_i^T (-T I + T^2 W - 2 T^3 W^2 / 3),  d r_V / d v_{i,j} = -/+ R_i^T,
//   d r_{V,P} / d b = -J_{V,P}_{bg,ba},
// holding G constant (its variation, ~1e-12 s^-2 per metre, is below any tolerance).
// It is
// whitened by the inverse Cholesky factor of the preintegration covariance. With
// earth_rotation = false, Omega = 0 (the experiment that ignores the Earth's rotation).
// Together with the 6-dim BiasFactor over the same interval it forms the 15-dim residual of
// one IMU interval.
class ImuFactor final : public ceres::SizedCostFunction<9, 3, 4, 3, 6, 3, 4, 3> {
 public:
  ImuFactor(Preintegration preintegration, bool earth_rotation);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The unwhitened residual (r_R, r_V, r_P) at the given blocks.
  Eigen::Matrix<double, 9, 1> RawResidual(double const* const* parameters) const;

  // Moves the bias linearisation point and integrates again (and refreshes the weights).
  void Repropagate(const Vec3& gyro_bias, const Vec3& accel_bias);
  // The same with a preintegration made elsewhere over the same interval (the smoother's,
  // integrated again from its IMU source).
  void Replace(Preintegration preintegration);
  const Preintegration& preintegration() const { return pre_; }
  const Mat9& sqrt_information() const { return sqrt_info_; }

 private:
  struct RawJacobians {
    Eigen::Matrix<double, 9, 3> p_i, q_i, v_i, p_j, q_j, v_j;
    Eigen::Matrix<double, 9, 6> b_i;
  };
  void Compute(double const* const* parameters, Eigen::Matrix<double, 9, 1>* r,
               RawJacobians* J) const;
  void RefreshWeights();
  Preintegration pre_;
  bool earth_rotation_;
  Vec3 omega_e_;  // Omega or zero
  Mat3 exp_omega_t_;
  Mat9 sqrt_info_;
};

// First-order Gauss-Markov (or random-walk, phi = 1) bias between consecutive nodes:
//   r = W (b_j - Phi b_i),   Phi = diag(exp(-T / tau)),   W = diag(1 / sigma_d),
// sigma_d^2 the discrete driving variance over T (imu/). Parameters (b_i, b_j).
class BiasFactor final : public ceres::SizedCostFunction<6, 6, 6> {
 public:
  BiasFactor(const Vec6& phi, const Vec6& sigma_d);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Vec6 phi_;
  Vec6 inv_sigma_;
};

// GNSS antenna position: r = W (p + R_eb l_b - r_ant), with r_ant the measured antenna
// position in ECEF and W = diag(1 / std_ned) R_ne (the NED std turned into ECEF weights).
// Parameters (p, q). d r / d delta = -W [R_eb l_b]x.
class GnssFactor final : public ceres::SizedCostFunction<3, 3, 4> {
 public:
  // Throws memsgins::Error when the std is not positive and finite.
  GnssFactor(const ins::GnssSample& fix, const Vec3& lever_arm_b);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Vec3 r_ant_e_;
  Vec3 lever_b_;
  Mat3 W_;
};

// GNSS antenna velocity: r = W (v + R_eb (w x l_b) - v_ant), v_ant the measured antenna
// velocity turned into ECEF, W = diag(1 / vel_std_ned) R_ne, w = omega_eb^b the body's rate
// relative to the Earth at the node (held fixed: the record's rate less the node's initial
// bias guess and the Earth rate, as for the vehicle factors). Parameters (q, v).
// d r / d delta = -W [R_eb (w x l_b)]x, d r / d v = W.
class GnssVelocityFactor final : public ceres::SizedCostFunction<3, 4, 3> {
 public:
  // Throws memsgins::Error when the fix has no velocity or its std (floored at min_std_mps)
  // is not positive and finite.
  GnssVelocityFactor(const ins::GnssSample& fix, const Vec3& omega_eb_b, const Vec3& lever_arm_b,
                     double min_std_mps);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Vec3 v_ant_e_;
  Vec3 w_cross_l_b_;
  Mat3 W_;
};

// Prior on one node (position, attitude, velocity, biases), residual of 15:
//   r = [W_p (p - p0); W_a Log(R R0^T); W_v (v - v0); (b - b0) / sigma_b]
// with W_x = diag(1 / std_ned) R_ne at the prior's position; Log(R R0^T) is the ECEF
// left-attitude error, its NED components the phi-angle. d r_a / d delta = W_a Jl^-1(Log(...)).
// A std of +infinity gives zero weight. Parameters (p, q, v, b).
struct NodePriorEcef {
  Vec3 p_e = Vec3::Zero();
  Quat q_eb = Quat::Identity();
  Vec3 v_e = Vec3::Zero();
  Vec6 bias = Vec6::Zero();
  Mat3 R_ne = Mat3::Identity();  // NED axes of the std
  Vec3 pos_std_ned_m = Vec3::Ones();
  Vec3 att_std_ned_rad = Vec3::Ones();
  Vec3 vel_std_ned_mps = Vec3::Ones();
  Vec6 bias_std = Vec6::Ones();
};
class PriorFactor final : public ceres::SizedCostFunction<15, 3, 4, 3, 6> {
 public:
  // Throws memsgins::Error when a std is not positive (NaN or <= 0).
  explicit PriorFactor(const NodePriorEcef& prior);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  NodePriorEcef prior_;
  Mat3 W_p_, W_a_, W_v_;
  Vec6 inv_bias_std_;
};

// ---------------------------------------------------------------------------------------
// Land-vehicle constraints.
//
// The vehicle frame v is forward-right-down along the vehicle's own axes. The IMU body b is
// mounted in it with the rotation R_vb = math::DcmFromEuler(a), a = (roll, pitch, yaw) [rad]
// the mounting angles (ZYX, v_v = R_vb v_b: a yaw of +2 deg turns the IMU's x axis 2 deg to
// the right of the vehicle's forward axis). The mounting is a 3-parameter block a (Euclidean,
// small angles; singular at pitch = +-90 deg), shared by all NHC and odometer factors.
//
// The velocity of the constraint point (where the wheels hold the vehicle: e.g. the middle of
// the rear axle), at lever arm l_b from the IMU centre in the body, in the vehicle frame, is
// ins::ConstraintPointVelocityVehicle (ins/vehicle_frame.h) with n = ECEF:
//   u = R_eb^T v_e + w x l_b,      v_v = R_vb(a) u,
// w = omega_eb^b, the body rate relative to the Earth, a constant of the factor (the gyro rate
// around the node less the node's bias guess and the Earth rate; its dependence on the
// estimates, ~1e-3 rad/s x |l|, is far below the constraint std). Its Jacobians there
// (ins::ConstraintPointVelocityJacobians) are the factors' tangent ones:
//   d v_v / d delta = R_vb R_eb^T [v_e]x,   d v_v / d v_e = R_vb R_eb^T,
//   d v_v / d a = -[v_v]x E(a),  E = math::EulerRateMatrix(a).

// Zero velocity at a node inside a still interval: r = v_e / sigma (ECEF axes, isotropic).
// Parameters (v).
class ZeroVelocityFactor final : public ceres::SizedCostFunction<3, 3> {
 public:
  // Throws memsgins::Error when the std is not positive and finite.
  explicit ZeroVelocityFactor(double std_mps);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double inv_std_;
};

// Zero angular rate between two consecutive nodes of one still interval: the body does not
// turn relative to the Earth, R_eb,j = R_eb,i, i.e. the attitude change is the Earth's
// rotation only (the IMU factor then ties the gyro bias to the preintegrated rotation):
//   r = Log(R_i^T R_j) / (sigma_w T),
//   d r / d delta_i = -Jl^-1(r_0) R_i^T / (sigma_w T),  d r / d delta_j = Jl^-1(r_0) R_i^T / (...),
// r_0 = Log(R_i^T R_j), sigma_w the rate std [rad/s], T the interval. Parameters (q_i, q_j).
class ZeroAngularRateFactor final : public ceres::SizedCostFunction<3, 4, 4> {
 public:
  // Throws memsgins::Error when the std or the interval is not positive and finite.
  ZeroAngularRateFactor(double std_rad_per_s, double dt_s);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double inv_std_;
};

// Non-holonomic constraint: the constraint point moves along the vehicle's forward axis,
//   r = (v_v,y / sigma_lat, v_v,z / sigma_vert)    (ins::ConstraintPointVelocityVehicle).
// Parameters (q, v, a).
class NonHolonomicFactor final : public ceres::SizedCostFunction<2, 4, 3, 3> {
 public:
  // Throws memsgins::Error when a std is not positive and finite or a vector is not finite.
  NonHolonomicFactor(const Vec3& omega_eb_b, const Vec3& lever_arm_b, double lateral_std_mps,
                     double vertical_std_mps);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Vec3 omega_eb_b_, lever_b_;
  double inv_lat_, inv_vert_;
};

// Odometer: the forward speed of the constraint point is the wheel speed m scaled by the
// odometer scale-factor error s (a 1-parameter block):
//   r = (v_v,x - (1 + s) m) / sigma,   d r / d s = -m / sigma.
// Parameters (q, v, a, s).
class OdometerFactor final : public ceres::SizedCostFunction<1, 4, 3, 3, 1> {
 public:
  // Throws memsgins::Error when the std is not positive and finite or an input not finite.
  OdometerFactor(double wheel_speed_mps, const Vec3& omega_eb_b, const Vec3& lever_arm_b,
                 double std_mps);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double wheel_speed_;
  Vec3 omega_eb_b_, lever_b_;
  double inv_std_;
};

// Constraints between nodes. The smoother's nodes come once per GNSS epoch (1 s, say), but a
// constraint measured only there carries a tenth of the information of the KF's 10 Hz
// updates. A time t = t_i + tau inside the interval of nodes i, i+1 is reached from node i
// with the preintegration from t_i to t (Preintegration stopped at t, bias Jacobians at its
// linearisation point (bg0, ba0)); with (1), (2) and (3) of preintegration.h to first order
// in Omega (W = [Omega]x), p(tau) - p_i = v_i tau + R_i dP + g_i tau^2 / 2 in the Coriolis
// integral, and the gravity g_i of node i held over the interval,
//   R(tau) = Exp(-Omega tau) R_i dR_c,      dR_c = Exp(J_R_bg dbg) dR,
//   v(tau) = c + y - W y2,   c = v_i + g_i tau - 2 W v_i tau - W g_i tau^2,
//   y = R_i dV_c,   y2 = R_i (M1 + 2 dP),
//   dV_c = dV + J_V_bg dbg + J_V_ba dba,    dbg = bg_i - bg0, dba = ba_i - ba0,
// M1, dP taken at the linearisation point (they only appear times Omega, as in the IMU
// factor). The neglected terms (Omega^2, the gravity gradient) stay below 1e-4 m/s over 1 s.
// In the body at t, u = R(tau)^T v(tau) + w x l_b (w the body rate relative to the Earth at
// t, a constant as for the node factors; ins::ConstraintPointVelocityBody resolved in node i's
// body axes, u = dR_c^T z + w x l_b), v_v = R_vb(a) u. With E = Exp(-Omega tau),
// z = R_i^T E^T v(tau):
//   d u / d delta_i = dR_c^T R_i^T ([E^T v(tau)]x - E^T [y]x + E^T W [y2]x),
//   d u / d v_i     = dR_c^T R_i^T E^T (I - 2 [Omega]x tau),
//   d u / d bg      = dR_c^T [z]x Jr(-J_R_bg dbg) J_R_bg + dR_c^T R_i^T E^T R_i J_V_bg,
//   d u / d ba      = dR_c^T R_i^T E^T R_i J_V_ba,
//   d v_v / d x = R_vb d u / d x,   d v_v / d a = -[v_v]x E(a).
struct IntervalPoint {
  double tau_s = 0.0;  // t - t_i
  Mat3 delta_R = Mat3::Identity();
  Vec3 delta_v = Vec3::Zero();
  Vec3 delta_p = Vec3::Zero(), moment1 = Vec3::Zero();  // dP, M1 (preintegration.h)
  Mat3 J_R_bg = Mat3::Zero(), J_V_bg = Mat3::Zero(), J_V_ba = Mat3::Zero();
  Vec3 gyro_bias_lin = Vec3::Zero(), accel_bias_lin = Vec3::Zero();
  Vec3 gravity_e = Vec3::Zero();   // g at node i, ECEF [m/s^2]
  Vec3 omega_e = Vec3::Zero();     // Earth rate (or zero without Earth rotation) [rad/s]
  Vec3 omega_eb_b = Vec3::Zero();  // body rate relative to the Earth at t [rad/s]
};
// The point at the end of `pre` (a Preintegration from node i stopped at t).
IntervalPoint MakeIntervalPoint(const Preintegration& pre, const Vec3& gravity_e,
                                const Vec3& omega_e, const Vec3& omega_eb_b);
// v_v at the point and its tangent Jacobians (above); J_b is 3 x 6 over (bg, ba).
Vec3 IntervalConstraintVelocity(const IntervalPoint& point, const Vec3& lever_arm_b,
                                const Mat3& R_eb_i, const Vec3& v_e_i, const Vec6& bias_i,
                                const Vec3& mounting_rpy, Mat3* J_delta = nullptr,
                                Mat3* J_v = nullptr, Eigen::Matrix<double, 3, 6>* J_b = nullptr,
                                Mat3* J_mounting = nullptr);

// The velocity at the point itself, v(tau) above (ECEF axes, relative to the Earth), with
// d v / d delta_i = -[y]x + W [y2]x, d v / d v_i = I - 2 W tau, d v / d (bg, ba) =
// R_i (J_V_bg, J_V_ba).
Vec3 IntervalVelocity(const IntervalPoint& point, const Mat3& R_eb_i, const Vec3& v_e_i,
                      const Vec6& bias_i, Mat3* J_delta = nullptr, Mat3* J_v = nullptr,
                      Eigen::Matrix<double, 3, 6>* J_b = nullptr);

// Zero velocity at a time between nodes i and i+1 inside a still interval:
// r = v(tau) / sigma (IntervalVelocity). Parameters (q_i, v_i, b_i).
class ZeroVelocityIntervalFactor final : public ceres::SizedCostFunction<3, 4, 3, 6> {
 public:
  ZeroVelocityIntervalFactor(const IntervalPoint& point, double std_mps);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  IntervalPoint point_;
  double inv_std_;
};

// NHC at a time between nodes i and i+1: r = (v_v,y / sigma_lat, v_v,z / sigma_vert) of
// IntervalConstraintVelocity. Parameters (q_i, v_i, b_i, a).
class NonHolonomicIntervalFactor final : public ceres::SizedCostFunction<2, 4, 3, 6, 3> {
 public:
  // Throws memsgins::Error when a std is not positive and finite or the point is not finite.
  NonHolonomicIntervalFactor(const IntervalPoint& point, const Vec3& lever_arm_b,
                             double lateral_std_mps, double vertical_std_mps);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  IntervalPoint point_;
  Vec3 lever_b_;
  double inv_lat_, inv_vert_;
};

// Odometer at a time between nodes: r = (v_v,x - (1 + s) m) / sigma. Parameters
// (q_i, v_i, b_i, a, s).
class OdometerIntervalFactor final : public ceres::SizedCostFunction<1, 4, 3, 6, 3, 1> {
 public:
  OdometerIntervalFactor(const IntervalPoint& point, double wheel_speed_mps,
                         const Vec3& lever_arm_b, double std_mps);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  IntervalPoint point_;
  double wheel_speed_;
  Vec3 lever_b_;
  double inv_std_;
};

// Gaussian prior on one Euclidean block: r = (x - mean) / std per component (std > 0, finite).
class ParameterPriorFactor final : public ceres::CostFunction {
 public:
  ParameterPriorFactor(const Eigen::VectorXd& mean, const Eigen::VectorXd& std);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::VectorXd mean_, inv_std_;
};

}  // namespace memsgins::graph
