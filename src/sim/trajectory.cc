#include "memsgins/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "memsgins/earth/earth.h"
#include "memsgins/error.h"

namespace memsgins::sim {

void GaussLegendre(int n, std::vector<double>* x, std::vector<double>* w) {
  switch (n) {
    case 1:
      *x = {0.0};
      *w = {2.0};
      return;
    case 2: {
      const double a = 1.0 / std::sqrt(3.0);
      *x = {-a, a};
      *w = {1.0, 1.0};
      return;
    }
    case 3: {
      const double a = std::sqrt(0.6);
      *x = {-a, 0.0, a};
      *w = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
      return;
    }
    case 4: {
      const double a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(1.2));
      const double b = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(1.2));
      const double wa = (18.0 + std::sqrt(30.0)) / 36.0;
      const double wb = (18.0 - std::sqrt(30.0)) / 36.0;
      *x = {-b, -a, a, b};
      *w = {wb, wa, wa, wb};
      return;
    }
    case 5: {
      const double a = std::sqrt(5.0 - 2.0 * std::sqrt(10.0 / 7.0)) / 3.0;
      const double b = std::sqrt(5.0 + 2.0 * std::sqrt(10.0 / 7.0)) / 3.0;
      const double wa = (322.0 + 13.0 * std::sqrt(70.0)) / 900.0;
      const double wb = (322.0 - 13.0 * std::sqrt(70.0)) / 900.0;
      *x = {-b, -a, 0.0, a, b};
      *w = {wb, wa, 128.0 / 225.0, wa, wb};
      return;
    }
    default:
      throw Error("sim: Gauss-Legendre order must be 1..5, got " + std::to_string(n));
  }
}

ReferenceTrajectory::ReferenceTrajectory(MotionProfile profile, double step_s, double pre_roll_s)
    : profile_(std::move(profile)), step_s_(step_s) {
  if (!(step_s_ > 0.0) || !(pre_roll_s >= 0.0) || !(profile_.duration_s >= 0.0)) {
    throw Error("sim: invalid trajectory grid");
  }
  if (!profile_.imu_mounting_rpy_rad.allFinite()) throw Error("sim: IMU mounting not finite");
  mounted_ = !profile_.imu_mounting_rpy_rad.isZero(0.0);
  R_vb_ = math::DcmFromEuler(profile_.imu_mounting_rpy_rad);
  const long n_pre = static_cast<long>(std::ceil(pre_roll_s / step_s_ - 1e-9));
  const long n_post = static_cast<long>(std::ceil(profile_.duration_s / step_s_ - 1e-9));
  first_node_s_ = -n_pre * step_s_;
  const size_t n = static_cast<size_t>(n_pre + n_post + 1);
  llh_.assign(n, Vec3::Zero());
  llh_rate_.assign(n, Vec3::Zero());

  // RK4 from t = 0 forward, then backward over the pre-roll. v_n(t) is known in closed form,
  // so only the radii depend on the integrated state.
  const size_t i0 = static_cast<size_t>(n_pre);
  llh_[i0] = profile_.llh0;
  std::vector<Vec3> v_nodes(n, Vec3::Zero());
  v_nodes[i0] = VelocityNed(0.0);
  auto integrate = [&](long from, long to) {
    const long dir = to > from ? 1 : -1;
    const double h = dir * step_s_;
    for (long j = from; j != to; j += dir) {
      const double t = j * step_s_;
      const size_t i = static_cast<size_t>(j + n_pre);
      const size_t i_next = static_cast<size_t>(j + dir + n_pre);
      const Vec3& v_a = v_nodes[i];
      const Vec3 v_m = VelocityNed(t + 0.5 * h);
      v_nodes[i_next] = VelocityNed(t + h);
      const Vec3& y = llh_[i];
      const Vec3 k1 = LlhRate(y, v_a);
      const Vec3 k2 = LlhRate(y + 0.5 * h * k1, v_m);
      const Vec3 k3 = LlhRate(y + 0.5 * h * k2, v_m);
      const Vec3 k4 = LlhRate(y + h * k3, v_nodes[i_next]);
      llh_[i_next] = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  };
  integrate(0, n_post);
  integrate(0, -n_pre);
  for (size_t i = 0; i < n; ++i) llh_rate_[i] = LlhRate(llh_[i], v_nodes[i]);
}

Vec3 ReferenceTrajectory::VelocityNed(double t) const {
  const MotionSample m = profile_.At(t);
  return math::DcmFromEuler(m.rpy_rad) * m.v_b_mps;
}

Vec3 ReferenceTrajectory::LlhRate(const Vec3& llh, const Vec3& v_n) const {
  return earth::LlhRatePerNed(llh.x(), llh.z()).cwiseProduct(v_n);
}

Vec3 ReferenceTrajectory::LlhAt(double t) const {
  const double u = (t - first_node_s_) / step_s_;
  const double last = static_cast<double>(llh_.size() - 1);
  if (!(u >= -1e-6) || !(u <= last + 1e-6)) {
    throw Error("sim: time " + std::to_string(t) + " s outside the trajectory [" +
                std::to_string(first_node_s_) + ", " + std::to_string(profile_.duration_s) + "]");
  }
  if (llh_.size() < 2) return llh_[0];
  size_t j = static_cast<size_t>(std::max(0.0, std::floor(u)));
  if (j + 1 >= llh_.size()) j = llh_.size() - 2;
  const double s = u - static_cast<double>(j);
  // Cubic Hermite basis.
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
  const double h10 = s3 - 2.0 * s2 + s;
  const double h01 = -2.0 * s3 + 3.0 * s2;
  const double h11 = s3 - s2;
  return h00 * llh_[j] + h10 * step_s_ * llh_rate_[j] + h01 * llh_[j + 1] +
         h11 * step_s_ * llh_rate_[j + 1];
}

void ReferenceTrajectory::Inertial(const MotionSample& m, const Vec3& llh, const Vec3& g_n,
                                   TrueState* s) const {
  s->llh = llh;
  s->rpy_rad = m.rpy_rad;
  s->R_nb = math::DcmFromEuler(m.rpy_rad);
  s->v_n = s->R_nb * m.v_b_mps;
  s->omega_nb_b = BodyRateFromEulerRates(m.rpy_rad, m.rpy_rate_rad_per_s);
  s->a_n = s->R_nb * (s->omega_nb_b.cross(m.v_b_mps) + m.a_b_mps2);
  const Vec3 omega_ie_n = earth::EarthRateNed(llh.x());
  const Vec3 omega_en_n = earth::TransportRateNed(llh.x(), llh.z(), s->v_n);
  const Mat3 R_bn = s->R_nb.transpose();
  s->omega_ib_b = s->omega_nb_b + R_bn * (omega_ie_n + omega_en_n);
  s->f_b = R_bn * (s->a_n + (2.0 * omega_ie_n + omega_en_n).cross(s->v_n) - g_n);
  if (mounted_) {
    // So far b was the vehicle frame v: the IMU senses the same rates in its own axes,
    // omega_b = R_bv omega_v, f_b = R_bv f_v, and R_nb = R_nv R_vb.
    const Mat3 R_bv = R_vb_.transpose();
    s->omega_nb_b = R_bv * s->omega_nb_b;
    s->omega_ib_b = R_bv * s->omega_ib_b;
    s->f_b = R_bv * s->f_b;
    s->R_nb = s->R_nb * R_vb_;
    const Vec3 rpy = math::EulerFromDcm(s->R_nb);
    for (int i = 0; i < 3; ++i) s->rpy_rad[i] = m.rpy_rad[i] + math::WrapPi(rpy[i] - m.rpy_rad[i]);
  }
}

TrueState ReferenceTrajectory::At(double t) const {
  TrueState s;
  s.t_s = t;
  const Vec3 llh = LlhAt(t);
  Inertial(profile_.At(t), llh, earth::GravityNed(llh.x(), llh.z()), &s);
  return s;
}

void ReferenceTrajectory::InertialAt(double t, Vec3* omega_ib_b, Vec3* f_b) const {
  InertialAt(t, GravityAt(t), omega_ib_b, f_b);
}

Vec3 ReferenceTrajectory::GravityAt(double t) const {
  const Vec3 llh = LlhAt(t);
  return earth::GravityNed(llh.x(), llh.z());
}

void ReferenceTrajectory::InertialAt(double t, const Vec3& g_n, Vec3* omega_ib_b, Vec3* f_b) const {
  TrueState s;
  Inertial(profile_.At(t), LlhAt(t), g_n, &s);
  *omega_ib_b = s.omega_ib_b;
  *f_b = s.f_b;
}

ins::NavState ReferenceTrajectory::NavAt(double t, double offset) const {
  const MotionSample m = profile_.At(t);
  ins::NavState n;
  n.t_s = t + offset;
  n.llh = LlhAt(t);
  const Mat3 R_nv = math::DcmFromEuler(m.rpy_rad);
  n.v_n = R_nv * m.v_b_mps;
  n.q_nb = math::Canonical(Quat(mounted_ ? Mat3(R_nv * R_vb_) : R_nv));
  return n;
}

namespace {

size_t NumEpochs(double duration_s, double rate_hz) {
  if (!(rate_hz > 0.0)) throw Error("sim: IMU rate must be positive");
  return static_cast<size_t>(std::floor(duration_s * rate_hz + 1e-9)) + 1;
}

}  // namespace

imu::ImuSeries IdealImu(const ReferenceTrajectory& traj, double rate_hz, double offset,
                        int gauss_points) {
  std::vector<double> x, w;
  GaussLegendre(gauss_points, &x, &w);
  const size_t n = NumEpochs(traj.duration_s(), rate_hz);
  const double dt = 1.0 / rate_hz;
  imu::ImuSeries out(n);
  std::vector<double> knots;
  Vec3 omega, f;
  for (size_t k = 0; k < n; ++k) {
    const double tb = static_cast<double>(k) * dt;
    const double ta = tb - dt;
    traj.profile().Knots(ta, tb, &knots);
    Vec3 dtheta = Vec3::Zero(), dv = Vec3::Zero();
    double a = ta;
    for (size_t p = 0; p <= knots.size(); ++p) {
      const double b = p < knots.size() ? knots[p] : tb;
      const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
      const Vec3 g_n = traj.GravityAt(mid);
      for (size_t q = 0; q < x.size(); ++q) {
        traj.InertialAt(mid + half * x[q], g_n, &omega, &f);
        dtheta += (half * w[q]) * omega;
        dv += (half * w[q]) * f;
      }
      a = b;
    }
    out[k].t_s = tb + offset;
    out[k].dtheta_rad = dtheta;
    out[k].dv_mps = dv;
  }
  return out;
}

ins::Trajectory TruthAtRate(const ReferenceTrajectory& traj, double rate_hz, double offset) {
  const size_t n = NumEpochs(traj.duration_s(), rate_hz);
  ins::Trajectory out(n);
  for (size_t k = 0; k < n; ++k) out[k] = traj.NavAt(static_cast<double>(k) / rate_hz, offset);
  return out;
}

}  // namespace memsgins::sim
