#include "memsgins/graph/factors.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <utility>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/graph/rotation_manifold.h"
#include "memsgins/ins/vehicle_frame.h"

namespace memsgins::graph {
namespace {

using math::Skew;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <int R, int C>
using RowMatRC = Eigen::Matrix<double, R, C, (C == 1 ? Eigen::ColMajor : Eigen::RowMajor)>;

Mat3 RotationOf(const double* q) {
  return Eigen::Map<const Quat>(q).normalized().toRotationMatrix();
}

// Gradient of earth::GravityEcef at p (3 x 3, d g / d p) by forward differences with a 1 m
// step: the truncation error is ~1e-12 s^-2 against entries of ~3e-6 s^-2.
Mat3 GravityGradientEcef(const Vec3& p, const Vec3& g_at_p) {
  constexpr double kStepM = 1.0;
  Mat3 G;
  for (int k = 0; k < 3; ++k) {
    Vec3 q = p;
    q[k] += kStepM;
    G.col(k) = (earth::GravityEcef(q) - g_at_p) / kStepM;
  }
  return G;
}

// Writes the whitened tangent Jacobian (rows x 3) of a quaternion block as the ambient one.
template <int Rows>
void WriteQuatJacobian(const Eigen::Matrix<double, Rows, 3>& j_delta, const double* q,
                       double* out) {
  const RowMatRC<Rows, 3> j_row = j_delta;
  LiftTangentJacobian(q, j_row.data(), Rows, out);
}

template <int Rows, int Cols>
void WriteJacobian(const Eigen::Matrix<double, Rows, Cols>& j, double* out) {
  Eigen::Map<RowMatRC<Rows, Cols>>{out} = j;
}

bool PositiveOrInfinite(const Vec3& v) { return (v.array() > 0.0).all(); }  // NaN fails

}  // namespace

// ---------------------------------------------------------------------------------------
// ImuFactor

ImuFactor::ImuFactor(Preintegration preintegration, bool earth_rotation)
    : pre_(std::move(preintegration)), earth_rotation_(earth_rotation) {
  omega_e_ = earth_rotation_ ? earth::EarthRateEcef() : Vec3::Zero();
  RefreshWeights();
}

void ImuFactor::RefreshWeights() {
  exp_omega_t_ = math::ExpSO3(omega_e_ * pre_.dt_s());
  const Eigen::LLT<Mat9> llt(pre_.Covariance());
  if (llt.info() != Eigen::Success) {
    throw Error("IMU factor: preintegration covariance is not positive definite over (" +
                std::to_string(pre_.t_start_s()) + ", " +
                std::to_string(pre_.t_start_s() + pre_.dt_s()) + "]");
  }
  sqrt_info_ = llt.matrixL().solve(Mat9::Identity());
}

void ImuFactor::Repropagate(const Vec3& gyro_bias, const Vec3& accel_bias) {
  pre_.Repropagate(gyro_bias, accel_bias);
  RefreshWeights();
}

void ImuFactor::Replace(Preintegration preintegration) {
  pre_ = std::move(preintegration);
  RefreshWeights();
}

Eigen::Matrix<double, 9, 1> ImuFactor::RawResidual(double const* const* parameters) const {
  Eigen::Matrix<double, 9, 1> r;
  Compute(parameters, &r, nullptr);
  return r;
}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  Eigen::Matrix<double, 9, 1> r;
  if (jacobians == nullptr) {
    Compute(parameters, &r, nullptr);
    Eigen::Map<Eigen::Matrix<double, 9, 1>>{residuals} = sqrt_info_ * r;
    return true;
  }
  RawJacobians J;
  Compute(parameters, &r, &J);
  Eigen::Map<Eigen::Matrix<double, 9, 1>>{residuals} = sqrt_info_ * r;
  if (jacobians[0] != nullptr) WriteJacobian<9, 3>(sqrt_info_ * J.p_i, jacobians[0]);
  if (jacobians[1] != nullptr)
    WriteQuatJacobian<9>(sqrt_info_ * J.q_i, parameters[1], jacobians[1]);
  if (jacobians[2] != nullptr) WriteJacobian<9, 3>(sqrt_info_ * J.v_i, jacobians[2]);
  if (jacobians[3] != nullptr) WriteJacobian<9, 6>(sqrt_info_ * J.b_i, jacobians[3]);
  if (jacobians[4] != nullptr) WriteJacobian<9, 3>(sqrt_info_ * J.p_j, jacobians[4]);
  if (jacobians[5] != nullptr)
    WriteQuatJacobian<9>(sqrt_info_ * J.q_j, parameters[5], jacobians[5]);
  if (jacobians[6] != nullptr) WriteJacobian<9, 3>(sqrt_info_ * J.v_j, jacobians[6]);
  return true;
}

void ImuFactor::Compute(double const* const* parameters, Eigen::Matrix<double, 9, 1>* r,
                        RawJacobians* J) const {
  const Eigen::Map<const Vec3> p_i(parameters[0]), v_i(parameters[2]);
  const Eigen::Map<const Vec3> p_j(parameters[4]), v_j(parameters[6]);
  const Eigen::Map<const Vec6> b_i(parameters[3]);
  const Mat3 R_i = RotationOf(parameters[1]);
  const Mat3 R_j = RotationOf(parameters[5]);
  const Mat3 Rt_i = R_i.transpose();
  const Vec3 bg = b_i.head<3>(), ba = b_i.tail<3>();
  const double T = pre_.dt_s(), T2 = T * T, T3 = T2 * T, T4 = T3 * T;
  const Vec3& W = omega_e_;
  const Mat3 W_x = Skew(W);

  // Gravity at the nodes and its gradient (mean of the nodes) for the path-curvature terms.
  const Vec3 g_i = earth::GravityEcef(p_i);
  const Vec3 g_j = earth::GravityEcef(p_j);
  const Mat3 G_i = GravityGradientEcef(p_i, g_i);
  const Mat3 G_j = GravityGradientEcef(p_j, g_j);
  const Mat3 G = 0.5 * (G_i + G_j);

  // Moments at the linearisation point (body frame of node i), rotated to ECEF.
  const Vec3& dP_lin = pre_.delta_p();
  const Vec3& M1 = pre_.moment1();
  const Vec3& M2 = pre_.moment2();
  const Vec3& M3 = pre_.moment3();
  const Vec3 P1 = pre_.PositionMoment1();
  const Vec3 P2 = pre_.PositionMoment2();
  const Vec3 P3 = pre_.PositionMoment3();
  const Mat3 W2 = W_x * W_x;
  // The R_i-dependent terms of w_v and w_p, each A_k R_i X_k (factors.h):
  //   w_v: W M1, -W^2/2 M2, -G X_v;
  //   w_p: 2W P2, W P1, -W^2/2 (T M2 - M3), -W^2 Q, -4 W^2 P3, -G X_p.
  const Vec3 RM1 = R_i * M1, RM2 = R_i * M2;
  const Vec3 RXv = R_i * (P2 - 0.5 * T * dP_lin);
  const Vec3 RP1 = R_i * P1, RP2 = R_i * P2, RP3 = R_i * P3;
  const Vec3 RM23 = R_i * (T * M2 - M3);
  const Vec3 RQ = R_i * (T2 * M1 - 2.0 * T * M2 + M3);
  const Vec3 RXp = R_i * (P3 - (T2 / 6.0) * dP_lin);
  const Vec3 rot_v = W_x * RM1 - 0.5 * W2 * RM2 - G * RXv;
  const Vec3 rot_p =
      2.0 * W_x * RP2 + W_x * RP1 - 0.5 * W2 * RM23 - W2 * RQ - 4.0 * W2 * RP3 - G * RXp;

  const Vec3 psi = pre_.J_R_bg() * (bg - pre_.gyro_bias());
  const Mat3 dR_c = math::ExpSO3(psi) * pre_.delta_R();
  const Vec3 r_R = math::LogSO3(Rt_i * exp_omega_t_ * R_j * dR_c.transpose());
  const Vec3 w_v = v_j - v_i - 0.5 * (g_i + g_j) * T + (T3 / 12.0) * (G * g_i) +
                   2.0 * W.cross(p_j - p_i) + rot_v;
  const Vec3 w_p = p_j - p_i - v_i * T - (g_i / 3.0 + g_j / 6.0) * T2 + (T4 / 24.0) * (G * g_i) +
                   W_x * (T2 * v_i + (T3 / 3.0) * g_i) -
                   W2 * ((2.0 * T3 / 3.0) * v_i + (T4 / 6.0) * g_i) + rot_p;
  r->head<3>() = r_R;
  r->segment<3>(3) = Rt_i * w_v - pre_.CorrectedDeltaV(bg, ba);
  r->tail<3>() = Rt_i * w_p - pre_.CorrectedDeltaP(bg, ba);
  if (J == nullptr) return;

  // Tangent Jacobians (the factors.h comment); the gradient G is held constant (its own
  // variation with position, ~1e-12 s^-2 per metre, is below any tolerance).
  const Mat3 I = Mat3::Identity();
  const Mat3 Jl_inv = math::LeftJacobianInverseSO3(r_R);
  J->p_i.topRows<3>().setZero();
  J->p_i.middleRows<3>(3) = Rt_i * (-0.5 * T * G_i + (T3 / 12.0) * G * G_i - 2.0 * W_x);
  J->p_i.bottomRows<3>() = Rt_i * (-I - (T2 / 3.0) * G_i + (T4 / 24.0) * G * G_i +
                                   ((T3 / 3.0) * W_x - (T4 / 6.0) * W2) * G_i);
  J->q_i.topRows<3>() = -Jl_inv * Rt_i;
  J->q_i.middleRows<3>(3) =
      Rt_i * (Skew(w_v) - W_x * Skew(RM1) + 0.5 * W2 * Skew(RM2) + G * Skew(RXv));
  J->q_i.bottomRows<3>() =
      Rt_i * (Skew(w_p) - 2.0 * W_x * Skew(RP2) - W_x * Skew(RP1) + 0.5 * W2 * Skew(RM23) +
              W2 * Skew(RQ) + 4.0 * W2 * Skew(RP3) + G * Skew(RXp));
  J->v_i.topRows<3>().setZero();
  J->v_i.middleRows<3>(3) = -Rt_i;
  J->v_i.bottomRows<3>() = Rt_i * (-T * I + T2 * W_x - (2.0 * T3 / 3.0) * W2);
  J->b_i.topLeftCorner<3, 3>() =
      -math::RightJacobianInverseSO3(r_R) * math::RightJacobianSO3(-psi) * pre_.J_R_bg();
  J->b_i.topRightCorner<3, 3>().setZero();
  J->b_i.block<3, 3>(3, 0) = -pre_.J_V_bg();
  J->b_i.block<3, 3>(3, 3) = -pre_.J_V_ba();
  J->b_i.block<3, 3>(6, 0) = -pre_.J_P_bg();
  J->b_i.block<3, 3>(6, 3) = -pre_.J_P_ba();
  J->p_j.topRows<3>().setZero();
  J->p_j.middleRows<3>(3) = Rt_i * (-0.5 * T * G_j + 2.0 * W_x);
  J->p_j.bottomRows<3>() = Rt_i * (I - (T2 / 6.0) * G_j);
  J->q_j.topRows<3>() = Jl_inv * Rt_i * exp_omega_t_;
  J->q_j.bottomRows<6>().setZero();
  J->v_j.topRows<3>().setZero();
  J->v_j.middleRows<3>(3) = Rt_i;
  J->v_j.bottomRows<3>().setZero();
}

// ---------------------------------------------------------------------------------------
// BiasFactor

BiasFactor::BiasFactor(const Vec6& phi, const Vec6& sigma_d) : phi_(phi) {
  if (!((sigma_d.array() > 0.0).all() && sigma_d.allFinite() && phi.allFinite())) {
    throw Error("bias factor: driving std must be positive and finite");
  }
  inv_sigma_ = sigma_d.cwiseInverse();
}

bool BiasFactor::Evaluate(double const* const* parameters, double* residuals,
                          double** jacobians) const {
  const Eigen::Map<const Vec6> b_i(parameters[0]), b_j(parameters[1]);
  Eigen::Map<Vec6>{residuals} = inv_sigma_.cwiseProduct(b_j - phi_.cwiseProduct(b_i));
  if (jacobians == nullptr) return true;
  using J66 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
  if (jacobians[0] != nullptr) {
    Eigen::Map<J66>{jacobians[0]} = (-inv_sigma_.cwiseProduct(phi_)).asDiagonal();
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<J66>{jacobians[1]} = inv_sigma_.asDiagonal();
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// GnssFactor

GnssFactor::GnssFactor(const ins::GnssSample& fix, const Vec3& lever_arm_b)
    : lever_b_(lever_arm_b) {
  if (!((fix.std_ned_m.array() > 0.0).all() && fix.std_ned_m.allFinite() && fix.llh.allFinite() &&
        lever_arm_b.allFinite())) {
    throw Error("GNSS fix at t = " + std::to_string(fix.t_s) +
                ": std must be positive and finite (got " + std::to_string(fix.std_ned_m.x()) +
                ", " + std::to_string(fix.std_ned_m.y()) + ", " +
                std::to_string(fix.std_ned_m.z()) + ")");
  }
  r_ant_e_ = earth::EcefFromGeodetic(fix.llh);
  const Mat3 R_en = earth::RotationEcefFromNed(fix.llh.x(), fix.llh.y());
  W_ = fix.std_ned_m.cwiseInverse().asDiagonal() * R_en.transpose();
}

bool GnssFactor::Evaluate(double const* const* parameters, double* residuals,
                          double** jacobians) const {
  const Eigen::Map<const Vec3> p(parameters[0]);
  const Mat3 R = RotationOf(parameters[1]);
  const Vec3 lever_e = R * lever_b_;
  Eigen::Map<Vec3>{residuals} = W_ * ((p - r_ant_e_) + lever_e);
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) WriteJacobian<3, 3>(W_, jacobians[0]);
  if (jacobians[1] != nullptr) {
    const Mat3 j = -W_ * Skew(lever_e);
    WriteQuatJacobian<3>(j, parameters[1], jacobians[1]);
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// GnssVelocityFactor

GnssVelocityFactor::GnssVelocityFactor(const ins::GnssSample& fix, const Vec3& omega_eb_b,
                                       const Vec3& lever_arm_b, double min_std_mps) {
  const Vec3 sd = fix.vel_std_ned_mps.cwiseMax(min_std_mps);
  if (!fix.has_velocity || !((sd.array() > 0.0).all() && sd.allFinite()) ||
      !fix.v_ned_mps.allFinite() || !fix.llh.allFinite() || !omega_eb_b.allFinite() ||
      !lever_arm_b.allFinite()) {
    throw Error("GNSS velocity at t = " + std::to_string(fix.t_s) +
                ": expected a finite velocity with a positive, finite std");
  }
  const Mat3 R_en = earth::RotationEcefFromNed(fix.llh.x(), fix.llh.y());
  v_ant_e_ = R_en * fix.v_ned_mps;
  w_cross_l_b_ = omega_eb_b.cross(lever_arm_b);
  W_ = sd.cwiseInverse().asDiagonal() * R_en.transpose();
}

bool GnssVelocityFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Mat3 R = RotationOf(parameters[0]);
  const Eigen::Map<const Vec3> v(parameters[1]);
  const Vec3 lever_e = R * w_cross_l_b_;
  Eigen::Map<Vec3>{residuals} = W_ * ((v - v_ant_e_) + lever_e);
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    const Mat3 j = -W_ * Skew(lever_e);
    WriteQuatJacobian<3>(j, parameters[0], jacobians[0]);
  }
  if (jacobians[1] != nullptr) WriteJacobian<3, 3>(W_, jacobians[1]);
  return true;
}

// ---------------------------------------------------------------------------------------
// PriorFactor

PriorFactor::PriorFactor(const NodePriorEcef& prior) : prior_(prior) {
  if (!PositiveOrInfinite(prior.pos_std_ned_m) || !PositiveOrInfinite(prior.att_std_ned_rad) ||
      !PositiveOrInfinite(prior.vel_std_ned_mps) || !(prior.bias_std.array() > 0.0).all()) {
    throw Error("node prior: every std must be positive (+infinity for no prior)");
  }
  prior_.q_eb.normalize();
  W_p_ = prior.pos_std_ned_m.cwiseInverse().asDiagonal() * prior.R_ne;
  W_a_ = prior.att_std_ned_rad.cwiseInverse().asDiagonal() * prior.R_ne;
  W_v_ = prior.vel_std_ned_mps.cwiseInverse().asDiagonal() * prior.R_ne;
  inv_bias_std_ = prior.bias_std.cwiseInverse();
}

bool PriorFactor::Evaluate(double const* const* parameters, double* residuals,
                           double** jacobians) const {
  const Eigen::Map<const Vec3> p(parameters[0]), v(parameters[2]);
  const Eigen::Map<const Vec6> b(parameters[3]);
  const Mat3 R = RotationOf(parameters[1]);
  const Vec3 e_att = math::LogSO3(R * prior_.q_eb.toRotationMatrix().transpose());
  Eigen::Map<Eigen::Matrix<double, 15, 1>> r(residuals);
  r.head<3>() = W_p_ * (p - prior_.p_e);
  r.segment<3>(3) = W_a_ * e_att;
  r.segment<3>(6) = W_v_ * (v - prior_.v_e);
  r.tail<6>() = inv_bias_std_.cwiseProduct(b - prior_.bias);
  if (jacobians == nullptr) return true;
  using J153 = Eigen::Matrix<double, 15, 3>;
  if (jacobians[0] != nullptr) {
    J153 j = J153::Zero();
    j.topRows<3>() = W_p_;
    WriteJacobian<15, 3>(j, jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    J153 j = J153::Zero();
    j.middleRows<3>(3) = W_a_ * math::LeftJacobianInverseSO3(e_att);
    WriteQuatJacobian<15>(j, parameters[1], jacobians[1]);
  }
  if (jacobians[2] != nullptr) {
    J153 j = J153::Zero();
    j.middleRows<3>(6) = W_v_;
    WriteJacobian<15, 3>(j, jacobians[2]);
  }
  if (jacobians[3] != nullptr) {
    Eigen::Matrix<double, 15, 6> j = Eigen::Matrix<double, 15, 6>::Zero();
    j.bottomRows<6>() = inv_bias_std_.asDiagonal();
    WriteJacobian<15, 6>(j, jacobians[3]);
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// Land-vehicle constraints

namespace {

bool PositiveFinite(double x) { return x > 0.0 && std::isfinite(x); }

}  // namespace

ZeroVelocityFactor::ZeroVelocityFactor(double std_mps) {
  if (!PositiveFinite(std_mps)) throw Error("zero-velocity factor: std must be positive");
  inv_std_ = 1.0 / std_mps;
}

bool ZeroVelocityFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  Eigen::Map<Vec3>{residuals} = inv_std_ * Eigen::Map<const Vec3>(parameters[0]);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    WriteJacobian<3, 3>(inv_std_ * Mat3::Identity(), jacobians[0]);
  }
  return true;
}

ZeroAngularRateFactor::ZeroAngularRateFactor(double std_rad_per_s, double dt_s) {
  if (!PositiveFinite(std_rad_per_s) || !PositiveFinite(dt_s)) {
    throw Error("zero-angular-rate factor: std and interval must be positive");
  }
  inv_std_ = 1.0 / (std_rad_per_s * dt_s);
}

bool ZeroAngularRateFactor::Evaluate(double const* const* parameters, double* residuals,
                                     double** jacobians) const {
  const Mat3 R_i = RotationOf(parameters[0]);
  const Mat3 R_j = RotationOf(parameters[1]);
  const Vec3 r0 = math::LogSO3(R_i.transpose() * R_j);
  Eigen::Map<Vec3>{residuals} = inv_std_ * r0;
  if (jacobians == nullptr) return true;
  const Mat3 j = inv_std_ * math::LeftJacobianInverseSO3(r0) * R_i.transpose();
  if (jacobians[0] != nullptr) WriteQuatJacobian<3>(Mat3(-j), parameters[0], jacobians[0]);
  if (jacobians[1] != nullptr) WriteQuatJacobian<3>(j, parameters[1], jacobians[1]);
  return true;
}

NonHolonomicFactor::NonHolonomicFactor(const Vec3& omega_eb_b, const Vec3& lever_arm_b,
                                       double lateral_std_mps, double vertical_std_mps)
    : omega_eb_b_(omega_eb_b), lever_b_(lever_arm_b) {
  if (!PositiveFinite(lateral_std_mps) || !PositiveFinite(vertical_std_mps) ||
      !omega_eb_b.allFinite() || !lever_arm_b.allFinite()) {
    throw Error("non-holonomic factor: std must be positive, rate and lever arm finite");
  }
  inv_lat_ = 1.0 / lateral_std_mps;
  inv_vert_ = 1.0 / vertical_std_mps;
}

bool NonHolonomicFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const Mat3 R_eb = RotationOf(parameters[0]);
  const Eigen::Map<const Vec3> v_e(parameters[1]), a(parameters[2]);
  const bool want = jacobians != nullptr;
  ins::ConstraintPointVelocityJacobians J;
  const Vec3 v_v = ins::ConstraintPointVelocityVehicle(R_eb, v_e, omega_eb_b_, lever_b_, a,
                                                       want ? &J : nullptr);
  const Eigen::Vector2d w(inv_lat_, inv_vert_);
  residuals[0] = w[0] * v_v.y();
  residuals[1] = w[1] * v_v.z();
  if (!want) return true;
  using M23 = Eigen::Matrix<double, 2, 3>;
  if (jacobians[0] != nullptr) {
    const M23 j = w.asDiagonal() * J.attitude.bottomRows<2>();
    WriteQuatJacobian<2>(j, parameters[0], jacobians[0]);
  }
  if (jacobians[1] != nullptr)
    WriteJacobian<2, 3>(M23(w.asDiagonal() * J.velocity.bottomRows<2>()), jacobians[1]);
  if (jacobians[2] != nullptr)
    WriteJacobian<2, 3>(M23(w.asDiagonal() * J.mounting.bottomRows<2>()), jacobians[2]);
  return true;
}

OdometerFactor::OdometerFactor(double wheel_speed_mps, const Vec3& omega_eb_b,
                               const Vec3& lever_arm_b, double std_mps)
    : wheel_speed_(wheel_speed_mps), omega_eb_b_(omega_eb_b), lever_b_(lever_arm_b) {
  if (!PositiveFinite(std_mps) || !std::isfinite(wheel_speed_mps) || !omega_eb_b.allFinite() ||
      !lever_arm_b.allFinite()) {
    throw Error("odometer factor: std must be positive, speed, rate and lever arm finite");
  }
  inv_std_ = 1.0 / std_mps;
}

bool OdometerFactor::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  const Mat3 R_eb = RotationOf(parameters[0]);
  const Eigen::Map<const Vec3> v_e(parameters[1]), a(parameters[2]);
  const double scale = parameters[3][0];
  const bool want = jacobians != nullptr;
  ins::ConstraintPointVelocityJacobians J;
  const Vec3 v_v = ins::ConstraintPointVelocityVehicle(R_eb, v_e, omega_eb_b_, lever_b_, a,
                                                       want ? &J : nullptr);
  residuals[0] = inv_std_ * (v_v.x() - (1.0 + scale) * wheel_speed_);
  if (!want) return true;
  using M13 = Eigen::Matrix<double, 1, 3>;
  if (jacobians[0] != nullptr) {
    const M13 j = inv_std_ * J.attitude.topRows<1>();
    WriteQuatJacobian<1>(j, parameters[0], jacobians[0]);
  }
  if (jacobians[1] != nullptr) Eigen::Map<M13>{jacobians[1]} = inv_std_ * J.velocity.topRows<1>();
  if (jacobians[2] != nullptr) Eigen::Map<M13>{jacobians[2]} = inv_std_ * J.mounting.topRows<1>();
  if (jacobians[3] != nullptr) jacobians[3][0] = -inv_std_ * wheel_speed_;
  return true;
}

IntervalPoint MakeIntervalPoint(const Preintegration& pre, const Vec3& gravity_e,
                                const Vec3& omega_e, const Vec3& omega_eb_b) {
  IntervalPoint p;
  p.tau_s = pre.dt_s();
  p.delta_R = pre.delta_R();
  p.delta_v = pre.delta_v();
  p.delta_p = pre.delta_p();
  p.moment1 = pre.moment1();
  p.J_R_bg = pre.J_R_bg();
  p.J_V_bg = pre.J_V_bg();
  p.J_V_ba = pre.J_V_ba();
  p.gyro_bias_lin = pre.gyro_bias();
  p.accel_bias_lin = pre.accel_bias();
  p.gravity_e = gravity_e;
  p.omega_e = omega_e;
  p.omega_eb_b = omega_eb_b;
  return p;
}

Vec3 IntervalConstraintVelocity(const IntervalPoint& pt, const Vec3& lever_arm_b,
                                const Mat3& R_i, const Vec3& v_i, const Vec6& b,
                                const Vec3& mounting_rpy, Mat3* J_delta, Mat3* J_v,
                                Eigen::Matrix<double, 3, 6>* J_b, Mat3* J_mounting) {
  const double tau = pt.tau_s;
  const Vec3 dbg = b.head<3>() - pt.gyro_bias_lin;
  const Vec3 dba = b.tail<3>() - pt.accel_bias_lin;
  const Vec3 phi = pt.J_R_bg * dbg;
  const Mat3 dR_c = math::ExpSO3(phi) * pt.delta_R;
  const Vec3 dV_c = pt.delta_v + pt.J_V_bg * dbg + pt.J_V_ba * dba;
  const Mat3 E = math::ExpSO3(-pt.omega_e * tau);  // Exp(-Omega tau)
  const Mat3 W = Skew(pt.omega_e);
  const Vec3 y = R_i * dV_c;
  const Vec3 y2 = R_i * (pt.moment1 + 2.0 * pt.delta_p);
  const Vec3 c =
      v_i + pt.gravity_e * tau - 2.0 * tau * (W * v_i) - tau * tau * (W * pt.gravity_e);
  const Vec3 v_tau = c + y - W * y2;
  const Vec3 Et_v = E.transpose() * v_tau;
  const Vec3 z = R_i.transpose() * Et_v;
  // u at the point (ins/vehicle_frame.h), resolved through node i's body axes: dR_c rotates
  // the body at the point into them, z is the velocity there in them.
  const Vec3 u = ins::ConstraintPointVelocityBody(dR_c.transpose(), z, pt.omega_eb_b, lever_arm_b);
  const Mat3 R_vb = math::DcmFromEuler(mounting_rpy);
  const Vec3 v_v = R_vb * u;
  const Mat3 A = R_vb * dR_c.transpose() * R_i.transpose();  // R_vb dR_c^T R_i^T
  if (J_delta != nullptr) {
    *J_delta = A * (Skew(Et_v) - E.transpose() * Skew(y) + E.transpose() * W * Skew(y2));
  }
  if (J_v != nullptr) *J_v = A * E.transpose() * (Mat3::Identity() - 2.0 * tau * W);
  if (J_b != nullptr) {
    const Mat3 ER = E.transpose() * R_i;
    J_b->leftCols<3>() = R_vb * dR_c.transpose() * Skew(z) * math::RightJacobianSO3(-phi) *
                             pt.J_R_bg +
                         A * ER * pt.J_V_bg;
    J_b->rightCols<3>() = A * ER * pt.J_V_ba;
  }
  if (J_mounting != nullptr) {
    *J_mounting = ins::ConstraintPointVelocityMountingJacobian(v_v, mounting_rpy);
  }
  return v_v;
}

namespace {

bool FinitePoint(const IntervalPoint& p) {
  return std::isfinite(p.tau_s) && p.delta_R.allFinite() && p.delta_v.allFinite() &&
         p.delta_p.allFinite() && p.moment1.allFinite() &&
         p.J_R_bg.allFinite() && p.J_V_bg.allFinite() && p.J_V_ba.allFinite() &&
         p.gyro_bias_lin.allFinite() && p.accel_bias_lin.allFinite() &&
         p.gravity_e.allFinite() && p.omega_e.allFinite() && p.omega_eb_b.allFinite();
}

}  // namespace

Vec3 IntervalVelocity(const IntervalPoint& pt, const Mat3& R_i, const Vec3& v_i, const Vec6& b,
                      Mat3* J_delta, Mat3* J_v, Eigen::Matrix<double, 3, 6>* J_b) {
  const double tau = pt.tau_s;
  const Vec3 dbg = b.head<3>() - pt.gyro_bias_lin;
  const Vec3 dba = b.tail<3>() - pt.accel_bias_lin;
  const Vec3 y = R_i * (pt.delta_v + pt.J_V_bg * dbg + pt.J_V_ba * dba);
  const Vec3 y2 = R_i * (pt.moment1 + 2.0 * pt.delta_p);
  const Mat3 W = Skew(pt.omega_e);
  if (J_delta != nullptr) *J_delta = -Skew(y) + W * Skew(y2);
  if (J_v != nullptr) *J_v = Mat3::Identity() - 2.0 * tau * W;
  if (J_b != nullptr) {
    J_b->leftCols<3>() = R_i * pt.J_V_bg;
    J_b->rightCols<3>() = R_i * pt.J_V_ba;
  }
  return v_i + pt.gravity_e * tau - 2.0 * tau * (W * v_i) - tau * tau * (W * pt.gravity_e) + y -
         W * y2;
}

ZeroVelocityIntervalFactor::ZeroVelocityIntervalFactor(const IntervalPoint& point, double std_mps)
    : point_(point) {
  if (!PositiveFinite(std_mps) || !FinitePoint(point)) {
    throw Error("zero-velocity interval factor: std must be positive, the point finite");
  }
  inv_std_ = 1.0 / std_mps;
}

bool ZeroVelocityIntervalFactor::Evaluate(double const* const* parameters, double* residuals,
                                          double** jacobians) const {
  const Mat3 R_i = RotationOf(parameters[0]);
  const Eigen::Map<const Vec3> v_i(parameters[1]);
  const Eigen::Map<const Vec6> b(parameters[2]);
  const bool want = jacobians != nullptr;
  Mat3 J_d, J_v;
  Eigen::Matrix<double, 3, 6> J_b;
  const Vec3 v = IntervalVelocity(point_, R_i, v_i, b, want ? &J_d : nullptr,
                                  want ? &J_v : nullptr, want ? &J_b : nullptr);
  Eigen::Map<Vec3>{residuals} = inv_std_ * v;
  if (!want) return true;
  if (jacobians[0] != nullptr) WriteQuatJacobian<3>(Mat3(inv_std_ * J_d), parameters[0], jacobians[0]);
  if (jacobians[1] != nullptr) WriteJacobian<3, 3>(Mat3(inv_std_ * J_v), jacobians[1]);
  if (jacobians[2] != nullptr) {
    WriteJacobian<3, 6>(Eigen::Matrix<double, 3, 6>(inv_std_ * J_b), jacobians[2]);
  }
  return true;
}

NonHolonomicIntervalFactor::NonHolonomicIntervalFactor(const IntervalPoint& point,
                                                       const Vec3& lever_arm_b,
                                                       double lateral_std_mps,
                                                       double vertical_std_mps)
    : point_(point), lever_b_(lever_arm_b) {
  if (!PositiveFinite(lateral_std_mps) || !PositiveFinite(vertical_std_mps) ||
      !FinitePoint(point) || !lever_arm_b.allFinite()) {
    throw Error("non-holonomic interval factor: std must be positive, the point finite");
  }
  inv_lat_ = 1.0 / lateral_std_mps;
  inv_vert_ = 1.0 / vertical_std_mps;
}

bool NonHolonomicIntervalFactor::Evaluate(double const* const* parameters, double* residuals,
                                          double** jacobians) const {
  const Mat3 R_i = RotationOf(parameters[0]);
  const Eigen::Map<const Vec3> v_i(parameters[1]), a(parameters[3]);
  const Eigen::Map<const Vec6> b(parameters[2]);
  const bool want = jacobians != nullptr;
  Mat3 J_d, J_v, J_a;
  Eigen::Matrix<double, 3, 6> J_b;
  const Vec3 v_v = IntervalConstraintVelocity(point_, lever_b_, R_i, v_i, b, a,
                                              want ? &J_d : nullptr, want ? &J_v : nullptr,
                                              want ? &J_b : nullptr, want ? &J_a : nullptr);
  const Eigen::Vector2d w(inv_lat_, inv_vert_);
  residuals[0] = w[0] * v_v.y();
  residuals[1] = w[1] * v_v.z();
  if (!want) return true;
  using M23 = Eigen::Matrix<double, 2, 3>;
  if (jacobians[0] != nullptr) {
    WriteQuatJacobian<2>(M23(w.asDiagonal() * J_d.bottomRows<2>()), parameters[0], jacobians[0]);
  }
  if (jacobians[1] != nullptr)
    WriteJacobian<2, 3>(M23(w.asDiagonal() * J_v.bottomRows<2>()), jacobians[1]);
  if (jacobians[2] != nullptr) {
    WriteJacobian<2, 6>(Eigen::Matrix<double, 2, 6>(w.asDiagonal() * J_b.bottomRows<2>()),
                        jacobians[2]);
  }
  if (jacobians[3] != nullptr)
    WriteJacobian<2, 3>(M23(w.asDiagonal() * J_a.bottomRows<2>()), jacobians[3]);
  return true;
}

OdometerIntervalFactor::OdometerIntervalFactor(const IntervalPoint& point, double wheel_speed_mps,
                                               const Vec3& lever_arm_b, double std_mps)
    : point_(point), wheel_speed_(wheel_speed_mps), lever_b_(lever_arm_b) {
  if (!PositiveFinite(std_mps) || !std::isfinite(wheel_speed_mps) || !FinitePoint(point) ||
      !lever_arm_b.allFinite()) {
    throw Error("odometer interval factor: std must be positive, speed and point finite");
  }
  inv_std_ = 1.0 / std_mps;
}

bool OdometerIntervalFactor::Evaluate(double const* const* parameters, double* residuals,
                                      double** jacobians) const {
  const Mat3 R_i = RotationOf(parameters[0]);
  const Eigen::Map<const Vec3> v_i(parameters[1]), a(parameters[3]);
  const Eigen::Map<const Vec6> b(parameters[2]);
  const double scale = parameters[4][0];
  const bool want = jacobians != nullptr;
  Mat3 J_d, J_v, J_a;
  Eigen::Matrix<double, 3, 6> J_b;
  const Vec3 v_v = IntervalConstraintVelocity(point_, lever_b_, R_i, v_i, b, a,
                                              want ? &J_d : nullptr, want ? &J_v : nullptr,
                                              want ? &J_b : nullptr, want ? &J_a : nullptr);
  residuals[0] = inv_std_ * (v_v.x() - (1.0 + scale) * wheel_speed_);
  if (!want) return true;
  using M13 = Eigen::Matrix<double, 1, 3>;
  if (jacobians[0] != nullptr) {
    WriteQuatJacobian<1>(M13(inv_std_ * J_d.topRows<1>()), parameters[0], jacobians[0]);
  }
  if (jacobians[1] != nullptr) Eigen::Map<M13>{jacobians[1]} = inv_std_ * J_v.topRows<1>();
  if (jacobians[2] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 1, 6>>{jacobians[2]} = inv_std_ * J_b.topRows<1>();
  }
  if (jacobians[3] != nullptr) Eigen::Map<M13>{jacobians[3]} = inv_std_ * J_a.topRows<1>();
  if (jacobians[4] != nullptr) jacobians[4][0] = -inv_std_ * wheel_speed_;
  return true;
}

ParameterPriorFactor::ParameterPriorFactor(const Eigen::VectorXd& mean, const Eigen::VectorXd& std)
    : mean_(mean) {
  if (mean.size() == 0 || mean.size() != std.size() || !mean.allFinite() || !std.allFinite() ||
      !(std.array() > 0.0).all()) {
    throw Error("parameter prior: mean and std must be finite, of one size, std positive");
  }
  inv_std_ = std.cwiseInverse();
  set_num_residuals(static_cast<int>(mean.size()));
  mutable_parameter_block_sizes()->push_back(static_cast<int>(mean.size()));
}

bool ParameterPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const int n = static_cast<int>(mean_.size());
  const Eigen::Map<const Eigen::VectorXd> x(parameters[0], n);
  Eigen::Map<Eigen::VectorXd>(residuals, n) = inv_std_.cwiseProduct(x - mean_);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<RowMat>(jacobians[0], n, n) = inv_std_.asDiagonal();
  }
  return true;
}

}  // namespace memsgins::graph
