// The error state of the forward Kalman filter and its linear dynamics.
//
// Error state (docs/CONVENTIONS.md), in this order:
//   [0, 3)   phi    attitude error, NED, on the left:   R_nb(true) = Exp(phi) R_nb(est)
//   [3, 6)   dv_n   velocity error, NED [m/s]:           v_true = v_est + dv_n
//   [6, 9)   dr_n   position error, NED [m]:             llh_true = llh_est (+) dr_n
//   [9, 12)  dbg    gyro bias error [rad/s]:             bg_true = bg_est + dbg
//   [12, 15) dba    accelerometer bias error [m/s^2]
//   [15, 18) dsg    gyro scale-factor error [-]          (21 and 24 states)
//   [18, 21) dsa    accelerometer scale-factor error [-] (21 and 24 states)
//   [21, 24) dl_b   lever-arm error, body FRD [m]        (24 states)
//   24       dpitch IMU-to-vehicle mounting pitch error [rad] (27 states, filter/vehicle.h)
//   25       dyaw   mounting yaw error [rad]                  (27 states)
//   26       ds_odo odometer scale-factor error [-]           (27 states)
// A larger layout holds every state of the smaller ones; the states a run does not estimate
// have zero variance and no process noise (frozen, kf.h).
//
// Sensor model assumed by the filter (the bias and scale part of the imu/ error model,
// f_out = (I + S)(f + b)): the increments are compensated with the current estimates as
//   dtheta_c = dtheta ./ (1 + sg) - bg dt,     dv_c = dv ./ (1 + sa) - ba dt,
// so, to first order, the compensated rates err by
//   eps_g = omega_c - omega_true = dbg + diag(omega_raw ./ (1 + sg)^2) dsg + w_g,
//   eps_a = f_c - f_true         = dba + diag(f_raw ./ (1 + sa)^2) dsa + w_a.
//
// Continuous error dynamics dx/dt = A x + G w (phi-angle form, the n frame at the
// estimated position; L latitude, Rm' = M + h, Rn' = N + h, Earth rate Om):
//   dphi/dt = -[w_in]x phi - dw_in(dv, dr) - R eps_g
//   ddv/dt  = -[f_n]x phi + [v]x (2 dw_ie + dw_en) - [2 w_ie + w_en]x dv + dg(dr) - R eps_a
//   ddr/dt  = dv + Frr dr
//   dbias/dt = -bias / tau + w_b      (random walk when tau = inf), same for scale factors
//   d(mounting)/dt = 0,  d(s_odo)/dt = w_odo   (constants; the odometer scale may random-walk)
// with f_n = R f_c, w_in = w_ie + w_en (earth/earth.h), their derivatives
//   dw_ie/dr_N = Om (-sin L, 0, -cos L) / Rm'
//   dw_en      = [ 0,     1/Rn', 0 ] dv + [ 0,                      0, vE/Rn'^2     ] dr
//                [-1/Rm', 0,     0 ]      [ 0,                      0, -vN/Rm'^2    ]
//                [ 0, -tan L/Rn', 0 ]     [ -vE/(Rn' Rm' cos^2 L),  0, -vE tan L/Rn'^2 ]
//   dg(dr)     = (d g_n / dlat) dr_N / Rm' - (d g_n / dh) dr_D   (normal gravity from earth/,
//                differentiated numerically)
//   Frr        = [ -vD/Rm',        0,                          vN/Rm' ]
//                [ vE tan L/Rm',   -(vD/Rn' + vN tan L/Rm'),   vE/Rn' ]
//                [ 0,              0,                          0      ]
// (derivatives of the radii of curvature with latitude are neglected: they are of order e^2).
//
// Discretization over one covariance interval [t_a, t_b] (T = t_b - t_a), which may hold
// several IMU samples: dPhi = integral of A dt, Phi = I + dPhi + dPhi^2 / 2. The blocks that
// move with the attitude and the sensor outputs (R, R diag(omega_raw ./ (1 + sg)^2),
// R diag(f_raw ./ (1 + sa)^2), [R f_c]x) are
// integrated sample by sample; the slowly varying navigation blocks (Earth and transport
// rate, Coriolis, gravity gradient, Frr) are taken at t_a (rectangular: A(t_a) T) or as the
// mean of t_a and t_b (trapezoidal: (A(t_a) + A(t_b)) T / 2). With one sample per interval
// both reduce to the textbook rules. Within a sample the rectangular rule takes the attitude
// at its start, the trapezoidal rule the mean of start and end. Process noise: with
// Qi = integral of G Q G^T dt, Qd = (Phi Qi Phi^T + Qi) / 2.
#pragma once

#include <Eigen/Core>

#include "memsgins/imu/error_model.h"
#include "memsgins/ins/models.h"
#include "memsgins/ins/nav_state.h"
#include "memsgins/ins/strapdown.h"

namespace memsgins::filter {

using math::Mat3;
using math::Quat;
using math::Vec3;

constexpr int kAtt = 0;
constexpr int kVel = 3;
constexpr int kPos = 6;
constexpr int kGyroBias = 9;
constexpr int kAccelBias = 12;
constexpr int kGyroScale = 15;
constexpr int kAccelScale = 18;
constexpr int kLever = 21;
constexpr int kMountPitch = 24;
constexpr int kMountYaw = 25;
constexpr int kOdoScale = 26;
constexpr int kNavStates = 9;
constexpr int kBaseStates = 15;     // nav + biases
constexpr int kScaleStates = 21;    // + scale factors
constexpr int kLeverStates = 24;    // + lever arm
constexpr int kVehicleStates = 27;  // + mounting pitch, yaw and odometer scale

template <int N>
using StateVec = Eigen::Matrix<double, N, 1>;
template <int N>
using StateMat = Eigen::Matrix<double, N, N>;

// The sensor-error part of the nominal state (and, as a std, of its uncertainty).
struct SensorErrors {
  Vec3 gyro_bias = Vec3::Zero();    // [rad/s]
  Vec3 accel_bias = Vec3::Zero();   // [m/s^2]
  Vec3 gyro_scale = Vec3::Zero();   // [-] (1e-6 = 1 ppm)
  Vec3 accel_scale = Vec3::Zero();  // [-]
  Vec3 lever_arm_b = Vec3::Zero();  // antenna in the IMU frame, FRD [m]
  // Land vehicle (filter/vehicle.h): IMU-to-vehicle mounting (roll, pitch, yaw) [rad] and
  // the odometer scale-factor error [-]. RunForwardKf takes their initial values and std
  // from KfOptions::vehicle, not from KfInit.
  Vec3 mounting_rpy_rad = Vec3::Zero();
  double odometer_scale = 0.0;
};

// One IMU interval of the nominal propagation, as the covariance accumulator sees it.
struct PropagationPiece {
  Mat3 R_nb_start = Mat3::Identity();  // attitude at the start of the piece
  Mat3 R_nb_end = Mat3::Identity();    // attitude at its end
  Vec3 dtheta_rad = Vec3::Zero();      // compensated body increments of the piece
  Vec3 dv_mps = Vec3::Zero();
  // What a scale-factor error multiplies: d(raw / (1 + s))/ds = -raw / (1 + s)^2, i.e.
  // raw ./ (1 + s)^2 (not the bias-compensated increment). Zero without scale states.
  Vec3 dtheta_scale_rad = Vec3::Zero();
  Vec3 dv_scale_mps = Vec3::Zero();
  double dt_s = 0.0;
};

using ins::Discretization;  // ins/models.h

// Continuous process-noise densities per state group (variance per second), derived from
// imu::ImuNoise: ARW^2, VRW^2, and for a first-order Gauss-Markov sensor error
// 2 sigma^2 / tau (+ rw^2 for the biases); tau = inf gives the random walk rw^2 alone.
//
// Turn-on part. A sensor error whose initial std sigma_0 exceeds its Gauss-Markov std sigma
// is a random constant c (the turn-on bias, variance sigma_0^2 - sigma^2, which does not
// decay) plus the in-run Gauss-Markov part g (std sigma, correlation time tau). The filter
// holds one state per axis for the sum b = c + g; its mean reverts only through g:
//   E[b(t + T)] = E[c] + exp(-T / tau) E[g],
// and with the share of g in b fixed at its prior value w = sigma^2 / sigma_0^2,
//   db/dt = -(w / tau) b + w_b,   Phi_bb = exp(-w T / tau),   driving density 2 sigma^2 / tau.
// w = 1 (sigma_0 <= sigma: no turn-on part, e.g. the KF-GINS defaults initbgstd = gbstd) is
// the plain Gauss-Markov model; w -> 0 (a turn-on bias much larger than the instability) is a
// random constant plus the random walk that the Gauss-Markov increments are for T << tau
// (variance 2 sigma^2 T / tau). Decaying the whole estimate with 1 / tau instead would pull a
// turn-on bias of many sigma towards zero at |b| / tau, a drift the covariance does not
// allow for (the cause of an inconsistent NEES on the bundled drive: 250 mGal / 1 h is
// 0.07 mGal/s against a 3.5 mGal instability).
struct ProcessNoise {
  Vec3 gyro_white = Vec3::Zero();   // [rad^2/s]
  Vec3 accel_white = Vec3::Zero();  // [(m/s)^2/s]
  Vec3 gyro_bias = Vec3::Zero();    // [(rad/s)^2/s]
  Vec3 accel_bias = Vec3::Zero();
  Vec3 gyro_scale = Vec3::Zero();  // [1/s]
  Vec3 accel_scale = Vec3::Zero();
  double odometer_scale = 0.0;  // random-walk density of the odometer scale [1/s]
  double inv_tau_per_s = 0.0;   // 1 / corr_time_s (0 for a random walk)
  // The reverting share w per axis (above); the decay rate of a state is w / tau.
  Vec3 gyro_bias_share = Vec3::Ones();
  Vec3 accel_bias_share = Vec3::Ones();
  Vec3 gyro_scale_share = Vec3::Ones();
  Vec3 accel_scale_share = Vec3::Ones();
};
// Densities with every share w = 1 (the plain Gauss-Markov model).
ProcessNoise ProcessNoiseFromImuNoise(const imu::ImuNoise& noise);
// The reverting share w is imu::RevertingShare (imu/error_model.h: the estimators' bias model).

// Accumulates dPhi and Qi over one covariance interval and closes it into Phi and Qd.
// Begin() with the nominal state at t_a, Add() each propagated piece in time order, then
// Close() with the nominal state at t_b. No heap allocation.
template <int N>
class CovarianceAccumulator {
 public:
  static_assert(N == kBaseStates || N == kScaleStates || N == kLeverStates || N == kVehicleStates,
                "15, 21, 24 or 27 states");

  // The Earth-rate and transport-rate terms follow the mechanization's switches.
  CovarianceAccumulator(const ProcessNoise& noise, Discretization rule,
                        const ins::StrapdownOptions& strapdown = {});

  void Begin(const ins::NavState& nav_start);
  void Add(const PropagationPiece& piece);
  // Phi from t_a to t_b and Qi, the integral of G Q G^T over the interval (and dPhi when
  // asked). Leaves the accumulator begun at nav_end. Qd = DiscreteProcessNoise(Phi, Qi).
  void Close(const ins::NavState& nav_end, StateMat<N>* phi, StateMat<N>* qi,
             StateMat<N>* dphi = nullptr);

  double ElapsedS() const { return elapsed_s_; }
  bool Empty() const { return elapsed_s_ <= 0.0; }

 private:
  // The slowly varying ("navigation") blocks of A at one nominal state.
  struct NavBlocks {
    Mat3 phi_phi, phi_vel, phi_pos, vel_vel, vel_pos, pos_pos;
  };
  NavBlocks NavigationBlocks(const ins::NavState& nav);

  ProcessNoise noise_;
  Discretization rule_;
  ins::StrapdownOptions strapdown_;
  bool isotropic_white_ = true;
  NavBlocks start_blocks_{};
  // Normal-gravity gradient (d g_n / dh, d g_n / dlat), re-evaluated when the point moves
  // by more than kGradientReuseLat / kGradientReuseH (it changes by < 1e-3 relative there).
  Vec3 gradient_llh_ = Vec3::Constant(1e300);
  Vec3 dg_dh_ = Vec3::Zero(), dg_dlat_ = Vec3::Zero();
  double elapsed_s_ = 0.0;
  // Integrals over the interval of R, R diag(omega), R diag(f), R f, R Qg R^T, R Qa R^T.
  Mat3 int_R_ = Mat3::Zero();
  Mat3 int_R_omega_ = Mat3::Zero();
  Mat3 int_R_f_ = Mat3::Zero();
  Vec3 int_f_n_ = Vec3::Zero();
  Mat3 int_q_gyro_ = Mat3::Zero();
  Mat3 int_q_accel_ = Mat3::Zero();
};

// Qd = (Phi Qi Phi^T + Qi) / 2, the trapezoidal discretization of the process noise.
template <int N>
StateMat<N> DiscreteProcessNoise(const StateMat<N>& phi, const StateMat<N>& qi) {
  StateMat<N> qd;
  qd.noalias() = phi * qi * phi.transpose();
  qd += qi;
  return 0.5 * qd;
}

// P <- Phi P Phi^T + Qd with Qd as above, in one triple product:
//   Phi (P + Qi / 2) Phi^T + Qi / 2,
// then symmetrized. Phi must have the structure Close() gives it: its sensor-error rows
// (from kNavStates on) are diagonal, so only the 9 navigation rows enter dense products.
template <int N>
void PropagateCovariance(const StateMat<N>& phi, const StateMat<N>& qi, StateMat<N>* P) {
  constexpr int S = N - kNavStates;
  const Eigen::Matrix<double, S, 1> d = phi.template bottomRightCorner<S, S>().diagonal();
  *P += 0.5 * qi;
  StateMat<N> tmp;  // Phi (P + Qi / 2)
  tmp.template topRows<kNavStates>().noalias() = phi.template topRows<kNavStates>() * (*P);
  tmp.template bottomRows<S>() = d.asDiagonal() * P->template bottomRows<S>();
  P->template leftCols<kNavStates>().noalias() =
      tmp * phi.template topRows<kNavStates>().transpose();
  P->template rightCols<S>() = tmp.template rightCols<S>() * d.asDiagonal();
  *P += 0.5 * qi;
  *P = 0.5 * (*P + P->transpose()).eval();
}

}  // namespace memsgins::filter
