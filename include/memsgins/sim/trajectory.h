// The reference trajectory of a motion profile, and the exact inertial quantities along it.
//
// Attitude and velocity follow in closed form from the profile: R_nv = DcmFromEuler(rpy(t)),
// v_n = R_nv v_v(t) for the vehicle frame v of the channels, and the IMU body
// R_nb = R_nv R_vb with the profile's mounting R_vb (identity by default: b = v). The position is the solution of
//   d(lat)/dt = v_N / (M + h),  d(lon)/dt = v_E / ((N + h) cos lat),  dh/dt = -v_D
// integrated with classical RK4 on a fixed grid (every step_s, t = 0 on a node) and read
// between nodes by cubic Hermite interpolation with the exact derivative at the nodes. The
// motion is band-limited (rates change over transitions of ~1 s), so at step_s = 5 ms both
// errors are below 1e-9 m.
//
// The inertial quantities sensed in the body frame at time t are
//   omega_ib^b = omega_nb^b + R_bn (omega_ie^n + omega_en^n)
//   f^b        = R_bn (dv_n/dt + (2 omega_ie^n + omega_en^n) x v_n - g^n)
// with dv_n/dt = R_nb (omega_nb^b x v_b + dv_b/dt), omega_nb^b from the Euler rates, and the
// Earth rate, transport rate and normal gravity of earth/.
#pragma once

#include <vector>

#include "memsgins/imu/imu_sample.h"
#include "memsgins/ins/nav_state.h"
#include "memsgins/sim/motion.h"

namespace memsgins::sim {

// The true state of the IMU centre and what an ideal IMU senses, at one time.
struct TrueState {
  double t_s = 0.0;         // seconds from the profile start
  Vec3 llh = Vec3::Zero();  // [rad, rad, m]
  Vec3 v_n = Vec3::Zero();  // [m/s] NED
  Mat3 R_nb = Mat3::Identity();
  Vec3 rpy_rad = Vec3::Zero();     // ZYX Euler angles of R_nb, continuous (yaw unwrapped)
  Vec3 a_n = Vec3::Zero();         // dv_n/dt [m/s^2]
  Vec3 omega_nb_b = Vec3::Zero();  // [rad/s]
  Vec3 omega_ib_b = Vec3::Zero();  // [rad/s]
  Vec3 f_b = Vec3::Zero();         // specific force [m/s^2]
};

class ReferenceTrajectory {
 public:
  // Integrates the position over [-pre_roll_s, duration] (the motion is held constant
  // before t = 0, so the first IMU interval may start before it).
  explicit ReferenceTrajectory(MotionProfile profile, double step_s = 0.005,
                               double pre_roll_s = 1.0);

  // The state at t in [-pre_roll_s, duration_s] (throws Error outside).
  TrueState At(double t_s) const;
  // Only the position, cheaper.
  Vec3 LlhAt(double t_s) const;
  // The sensed rates only: omega_ib^b and f^b at t.
  void InertialAt(double t_s, Vec3* omega_ib_b, Vec3* f_b) const;

  // Normal gravity in NED at t. Gravity changes by parts in 1e9 over an IMU interval, so
  // IdealImu evaluates it once, at the midpoint of each quadrature piece: its linear change
  // integrates to zero about the midpoint, and the rest (g' R_bn' h^3 / 12 per interval) is
  // below 1e-17 m/s at 200 Hz. Earth and transport rates are evaluated at every node.
  Vec3 GravityAt(double t_s) const;
  // omega_ib^b and f^b at t with a given gravity g_n.
  void InertialAt(double t_s, const Vec3& g_n, Vec3* omega_ib_b, Vec3* f_b) const;

  // The navigation state at t, stamped t_s + time_offset_s.
  ins::NavState NavAt(double t_s, double time_offset_s = 0.0) const;

  double duration_s() const { return profile_.duration_s; }
  double step_s() const { return step_s_; }
  const MotionProfile& profile() const { return profile_; }

 private:
  Vec3 VelocityNed(double t_s) const;
  Vec3 LlhRate(const Vec3& llh, const Vec3& v_n) const;
  // Fills s from the motion sample, the position and the gravity there.
  void Inertial(const MotionSample& m, const Vec3& llh, const Vec3& g_n, TrueState* s) const;
  // Grid index j (node time j * step_s) -> storage index.
  double first_node_s_ = 0.0;
  Mat3 R_vb_ = Mat3::Identity();  // the IMU mounting (MotionProfile)
  bool mounted_ = false;          // R_vb_ is not the identity
  MotionProfile profile_;
  double step_s_;
  std::vector<Vec3> llh_;
  std::vector<Vec3> llh_rate_;
};

// Exact IMU increments along a trajectory at rate_hz. Record k (k = 0 .. floor(duration *
// rate)) carries the increments over (t_k - dt, t_k], t_k = k / rate_hz, stamped
// t_k + time_offset_s:
//   dtheta_k = integral of omega_ib^b dt,   dv_k = integral of f^b dt
// (f^b in the instantaneous body frame), each by gauss_points-point Gauss-Legendre
// quadrature on the pieces of the interval between the profile's knots (gravity at each
// piece's midpoint, see GravityAt). Record 0 covers the
// interval ending at the start, so an INS started at t = 0 has a previous increment for its
// coning and sculling terms.
imu::ImuSeries IdealImu(const ReferenceTrajectory& trajectory, double rate_hz,
                        double time_offset_s = 0.0, int gauss_points = 3);

// The navigation states at the IMU epochs t_k = k / rate_hz (k = 0 .. floor(duration * rate)).
ins::Trajectory TruthAtRate(const ReferenceTrajectory& trajectory, double rate_hz,
                            double time_offset_s = 0.0);

// Gauss-Legendre nodes on [-1, 1] and weights, n = 1 .. 5.
void GaussLegendre(int n, std::vector<double>* nodes, std::vector<double>* weights);

}  // namespace memsgins::sim
