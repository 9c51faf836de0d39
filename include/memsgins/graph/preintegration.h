// IMU preintegration between two smoother nodes, exact on the rotating WGS84 Earth.
//
// Node states are in ECEF: position p (m), velocity v = dp/dt (m/s, relative to the Earth),
// attitude R = R_eb (body FRD -> ECEF). With Omega = omega_ie^e = (0, 0, omega) constant and
// g(p) = earth::GravityEcef(p) (gravitation plus centrifugal), the continuous dynamics are
//
//   dp/dt = v,   dv/dt = R f - 2 Omega x v + g(p),   dR/dt = R [w]x - [Omega]x R,
//
// f and w being the specific force and inertial angular rate in the body. Over (t_i, t_j],
// T = t_j - t_i, tau = t - t_i, the attitude solves exactly as
//
//   R(tau) = Exp(-Omega tau) R_i dR(tau),   d(dR)/dtau = dR [w]x,  dR(0) = I,        (1)
//
// so R_j = Exp(-Omega T) R_i dR_ij. Write W = [Omega]x and a(tau) = dR(tau) f(tau) (the
// specific force in the body frame of node i), with the moments
//
//   M0 = dV = int a dtau,   Mn = int tau^n a dtau (n = 1, 2, 3),
//   dP = int (T - tau) a dtau = T M0 - M1,    P1 = int (T - tau) tau a dtau = T M1 - M2,
//   P2 = int (T - tau)^2/2 a dtau = (T^2 M0 - 2 T M1 + M2) / 2,
//   P3 = int (T - tau)^3/6 a dtau = (T^3 M0 - 3 T^2 M1 + 3 T M2 - M3) / 6,
//   Q  = int (T - tau)^2 tau a dtau = T^2 M1 - 2 T M2 + M3.
//
// Velocity: insert (1) with Exp(-Omega tau) = I - tau W + tau^2 W^2 / 2 + O(Omega^3) and use
// the exact Coriolis integral int 2 Omega x v dtau = 2 Omega x (p_j - p_i):
//
//   v_j = v_i + R_i dV - W R_i M1 + W^2 R_i M2 / 2 + int g - 2 Omega x (p_j - p_i).     (2)
//
// Position: p_j = p_i + v_i T + int (T - tau) dv/dtau, where the Coriolis part is
// -2 W int_0^T (p - p_i) dtau and that integral, v_i T^2/2 + int (T - tau)^2/2 dv/dtau, is
// needed to first order in Omega only:
//   S = v_i T^2/2 + R_i P2 + g_i T^3/6 - 2 W (v_i T^3/6 + g_i T^4/24 + R_i P3) - W R_i Q/2,
//
//   p_j = p_i + v_i T + R_i dP - W R_i P1 + W^2 R_i (T M2 - M3)/2 + int (T - tau) g
//         - 2 W S.                                                                       (3)
//
// Gravity: g along the path is g at the chord p_c(tau) = p_i + (p_j - p_i) tau / T, linear
// in time, plus the gradient G = dg/dp (earth::GravityEcef differentiated numerically, the
// mean of nodes i and j) times the path's departure from the chord,
//   p(tau) - p_c(tau) = R_i (dP(tau) - tau/T dP) + g (tau^2 - tau T) / 2,
// so that, with dP(tau) integrated once more in closed form,
//   int g dtau           = T (g_i + g_j)/2      + G [R_i (P2 - T dP/2)   - g_i T^3/12],
//   int (T - tau) g dtau = T^2 (g_i/3 + g_j/6) + G [R_i (P3 - T^2 dP/6) - g_i T^4/24].
//
// The neglected terms are O(Omega^3), O(Omega G) and the curvature of g along the path:
// at 200 Hz the residual at exact states is ~1e-7 m over 1 s and ~1e-5 m over 10 s (tests).
// Nothing depends on the distance travelled, so a 300 km flight is as exact as a 3 km drive.
// Kept to first order only, the Earth-rate terms would leave ~(2/3) Omega^2 |v| T^3 (2e-4 m
// over 10 s at 60 m/s); without the G terms the error would be |G| |a| T^3 / 12 in velocity
// (2.5e-4 m/s over 10 s at a = 1 m/s^2).

// Discretization: the samples are corrected for the biases of the linearisation point
// (dtheta - bg dt, dv - ba dt), passed through ins::CompensateConingSculling (the shared
// two-sample increment core), and accumulated with a_k = dR_k dv'_k, dR_{k+1} = dR_k
// Exp(dtheta'_k), and the moments integrated exactly for a specific force uniform inside a
// sample: M0 += a_k, M1 += (tau_k + dt/2) a_k, M2 += (tau_k^2 + tau_k dt + dt^2/3) a_k,
// M3 += (tau_k^3 + 3/2 tau_k^2 dt + tau_k dt^2 + dt^3/4) a_k.
//
// Errors and bias Jacobians are expressed in the body frame of node i, with the rotation
// error on the LEFT of dR: dR(true) = Exp(phi) dR. A bias change (dbg, dba) moves
//   dR -> Exp(J_R_bg dbg) dR,  dV -> dV + J_V_bg dbg + J_V_ba dba,  dP likewise,
// propagated per sample (B_k = dR_{k+1} Jr(dtheta'_k), S_k = [a_k]x):
//   J_R_bg += -B_k dt,
//   J_V_bg += -S_k J_R_bg + (dt/2) dR_k [dv_k]x     (the second term: the sculling half-turn)
//   J_V_ba += -dR_k dt,   J_P_* += J_V_* dt + (increment of J_V_*) / 2.
// The covariance of e = (phi, dV, dP) from the white noise of the same ImuNoise as the KF
// (ARW, VRW; increment variances arw^2 dt, vrw^2 dt) follows
//   e_{k+1} = A_k e_k + noise,  A_k = [[I, 0, 0], [-S_k, I, 0], [-S_k dt/2, I dt, I]],
//   Q_k = blkdiag(B arw^2 B^T dt, R_k vrw^2 R_k^T (x) [[dt, dt^2/2], [dt^2/2, dt^3/3]]),
// the velocity/position block being the exact integral of a white acceleration over a sample
// (positive definite even for a single sample). The moments V1, P1, P2 only ever appear times
// Omega or G: the factor uses them at the linearisation point (their bias sensitivity is
// O(Omega T) or O(G T^2) below that of dV, dP) and they are refreshed by Repropagate.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "memsgins/imu/error_model.h"
#include "memsgins/imu/imu_sample.h"
#include "memsgins/math/so3.h"

namespace memsgins::graph {

using math::Mat3;
using math::Vec3;
using Mat9 = Eigen::Matrix<double, 9, 9>;

struct PreintegrationOptions {
  bool coning_sculling = true;  // passed to ins::CompensateConingSculling
  // Keep every record (records(), Repropagate). Off, only the last record is held, so a
  // whole mission's preintegrations take memory per node, not per IMU record; the smoother
  // then integrates again from its IMU source.
  bool keep_records = true;
};

class Preintegration {
 public:
  // Starts at t_i = prev.t_s with the bias linearisation point (bg, ba). prev is the record
  // ending at t_i (its increment is not integrated: it feeds the coning and sculling terms of
  // the first sample), prev_dt_s its interval length (used to bias-correct it and for the
  // two-sample terms; 0 disables them for the first sample).
  // Throws memsgins::Error if any ARW or VRW component is not positive and finite.
  Preintegration(const imu::ImuNoise& noise, const Vec3& gyro_bias, const Vec3& accel_bias,
                 const imu::ImuSample& prev, double prev_dt_s,
                 const PreintegrationOptions& options = {});

  // Adds the record covering (last time, sample.t_s]. Throws if sample.t_s does not advance.
  void Integrate(const imu::ImuSample& sample);

  // Integrates again from the stored records with a new bias linearisation point. Throws
  // memsgins::Error when the records were not kept (PreintegrationOptions::keep_records).
  void Repropagate(const Vec3& gyro_bias, const Vec3& accel_bias);

  double t_start_s() const { return t_start_s_; }
  double dt_s() const { return dt_s_; }
  int num_samples() const { return num_samples_; }
  const Vec3& gyro_bias() const { return bias_.gyro_bias_rad_per_s; }
  const Vec3& accel_bias() const { return bias_.accel_bias_mps2; }
  // The records as given: records()[0] ends at t_i, record_dts()[k] is the length of
  // records()[k]'s interval (with keep_records off: the last record only).
  const std::vector<imu::ImuSample>& records() const { return samples_; }
  const std::vector<double>& record_dts() const { return dts_; }

  const Mat3& delta_R() const { return dR_; }
  const Vec3& delta_v() const { return dV_; }
  const Vec3& delta_p() const { return dP_; }
  const Vec3& moment1() const { return M1_; }  // M1 = V1
  const Vec3& moment2() const { return M2_; }
  const Vec3& moment3() const { return M3_; }
  // P1 = T M1 - M2 and P2 = (T^2 M0 - 2 T M1 + M2) / 2 of the file comment (dP = T M0 - M1
  // is accumulated directly).
  Vec3 PositionMoment1() const { return dt_s_ * M1_ - M2_; }
  Vec3 PositionMoment2() const { return 0.5 * (dt_s_ * dt_s_ * dV_ - 2.0 * dt_s_ * M1_ + M2_); }
  // P3 = (T^3 M0 - 3 T^2 M1 + 3 T M2 - M3) / 6.
  Vec3 PositionMoment3() const {
    const double T = dt_s_;
    return (T * T * T * dV_ - 3.0 * T * T * M1_ + 3.0 * T * M2_ - M3_) / 6.0;
  }

  const Mat3& J_R_bg() const { return J_R_bg_; }
  const Mat3& J_V_bg() const { return J_V_bg_; }
  const Mat3& J_V_ba() const { return J_V_ba_; }
  const Mat3& J_P_bg() const { return J_P_bg_; }
  const Mat3& J_P_ba() const { return J_P_ba_; }
  // Covariance of (phi, dV, dP), 9 x 9.
  Mat9 Covariance() const;

  // The increments corrected to first order for biases (bg, ba) (file comment).
  Mat3 CorrectedDeltaR(const Vec3& gyro_bias) const;
  Vec3 CorrectedDeltaV(const Vec3& gyro_bias, const Vec3& accel_bias) const;
  Vec3 CorrectedDeltaP(const Vec3& gyro_bias, const Vec3& accel_bias) const;

 private:
  void Reset();
  void Step(const imu::ImuSample& prev_raw, double prev_dt, const imu::ImuSample& cur_raw,
            double dt);

  PreintegrationOptions options_;
  Vec3 arw_var_, vrw_var_;  // per-axis spectral densities squared
  // The bias linearisation point, as the records' correction (imu/error_model.h CorrectImu;
  // no scale factors).
  imu::ImuCorrection bias_;
  double t_start_s_ = 0.0;
  // samples_[0] is the record ending at t_i; dts_[k] the interval of samples_[k].
  std::vector<imu::ImuSample> samples_;
  std::vector<double> dts_;
  int num_samples_ = 0;

  double dt_s_ = 0.0;
  Mat3 dR_;
  Vec3 dV_, dP_, M1_, M2_, M3_;
  Mat3 J_R_bg_, J_V_bg_, J_V_ba_, J_P_bg_, J_P_ba_;
  bool isotropic_gyro_ = false, isotropic_accel_ = false;
  // The distinct 3 x 3 blocks of the covariance of (phi, dV, dP).
  Mat3 P00_, P01_, P02_, P11_, P12_, P22_;
};

}  // namespace memsgins::graph
