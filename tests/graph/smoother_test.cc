#include "memsgins/graph/smoother.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "graph/exact_motion.h"
#include "memsgins/earth/earth.h"
#include "memsgins/error.h"
#include "memsgins/ins/strapdown.h"

namespace memsgins::graph {
namespace {

using testing::ExactMotion;
using testing::MotionParams;

struct Scenario {
  double imu_dt = 0.005;
  double duration_s = 180.0;
  double gnss_period_s = 1.0;
  double gnss_offset_s = 0.0;  // GNSS time tags t0 + offset + k period (off the IMU grid)
  double gnss_std_m = 0.02;
  double gnss_noise_m = 0.0;  // actual noise added
  Vec3 lever_arm_b = Vec3(0.3, -0.2, -1.1);
  Vec3 gyro_bias = Vec3(1e-4, -2e-4, 5e-5);
  Vec3 accel_bias = Vec3(0.02, -0.01, 0.03);
  Vec3 arw = Vec3::Constant(1e-4);  // model (and, if add_imu_noise, the simulated noise)
  Vec3 vrw = Vec3::Constant(1e-3);
  bool add_imu_noise = false;
  double outage_start_s = -1.0, outage_end_s = -1.0;  // relative to t0
  unsigned seed = 1;
};

struct Generated {
  SmootherInput input;
  std::vector<ins::NavState> truth;  // at the IMU times
};

Vec3 Noise3(std::mt19937& rng, const Vec3& sigma) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Vec3(sigma.x() * g(rng), sigma.y() * g(rng), sigma.z() * g(rng));
}

Generated Generate(const ExactMotion& motion, const Scenario& sc) {
  Generated out;
  std::mt19937 rng(sc.seed);
  const int n = static_cast<int>(std::lround(sc.duration_s / sc.imu_dt));
  out.input.imu = motion.Series(sc.imu_dt, n);
  for (auto& s : out.input.imu) {
    s.dtheta_rad += sc.gyro_bias * sc.imu_dt;
    s.dv_mps += sc.accel_bias * sc.imu_dt;
    if (sc.add_imu_noise) {
      s.dtheta_rad += Noise3(rng, sc.arw * std::sqrt(sc.imu_dt));
      s.dv_mps += Noise3(rng, sc.vrw * std::sqrt(sc.imu_dt));
    }
    out.truth.push_back(motion.State(s.t_s));
  }
  const double t0 = motion.t0_s();
  for (double t = t0 + sc.gnss_offset_s; t <= t0 + sc.duration_s + 1e-9; t += sc.gnss_period_s) {
    const double rel = t - t0;
    if (rel >= sc.outage_start_s && rel < sc.outage_end_s) continue;
    ins::GnssSample fix;
    fix.t_s = t;
    const Vec3 ant = motion.PositionEcef(t) + motion.RotationEcef(t) * sc.lever_arm_b;
    const Vec3 llh = earth::GeodeticFromEcef(ant);
    fix.llh = earth::GeodeticAddNed(llh, Noise3(rng, Vec3::Constant(sc.gnss_noise_m)));
    fix.std_ned_m = Vec3::Constant(sc.gnss_std_m);
    out.input.gnss.push_back(fix);
  }
  out.input.lever_arm_b = sc.lever_arm_b;
  out.input.noise.arw = sc.arw;
  out.input.noise.vrw = sc.vrw;
  // Random-walk biases (tau = infinity): the constant true biases are then an exact solution
  // (a Gauss-Markov model would pull them towards zero by (1 - exp(-T/tau)) b).
  out.input.noise.gyro_bias_rw = Vec3::Constant(1e-6);
  out.input.noise.accel_bias_rw = Vec3::Constant(1e-5);
  // Prior at the truth, initial guess perturbed (every 10th IMU epoch, biases zero).
  out.input.prior.value.state = out.truth.front();
  out.input.prior.value.gyro_bias = sc.gyro_bias;
  out.input.prior.value.accel_bias = sc.accel_bias;
  out.input.prior.pos_std_ned_m = Vec3::Constant(1.0);
  out.input.prior.vel_std_ned_mps = Vec3::Constant(0.1);
  out.input.prior.att_std_ned_rad = Vec3::Constant(0.05);
  out.input.prior.gyro_bias_std = Vec3::Constant(1e-3);
  out.input.prior.accel_bias_std = Vec3::Constant(0.1);
  for (size_t k = 0; k < out.truth.size(); k += 10) {
    BiasedNavState g;
    g.state = out.truth[k];
    g.state.llh = earth::GeodeticAddNed(g.state.llh, Noise3(rng, Vec3(2.0, 2.0, 1.0)));
    g.state.v_n += Noise3(rng, Vec3::Constant(0.2));
    g.state.q_nb = math::ExpQuat(Noise3(rng, Vec3(0.01, 0.01, 0.03))) * g.state.q_nb;
    out.input.initial_guess.push_back(g);
  }
  return out;
}

struct Errors {
  double max_pos_m = 0.0, rms_pos_m = 0.0, max_att_rad = 0.0, max_vel_mps = 0.0;
  int count = 0;
};

void Accumulate(const ins::NavState& est, const ins::NavState& truth, Errors* e) {
  const double dp = earth::NedOffset(truth.llh, est.llh).norm();
  const double da = math::LogQuat(est.q_nb * truth.q_nb.conjugate()).norm();
  const double dv = (est.v_n - truth.v_n).norm();
  e->max_pos_m = std::max(e->max_pos_m, dp);
  e->max_att_rad = std::max(e->max_att_rad, da);
  e->max_vel_mps = std::max(e->max_vel_mps, dv);
  e->rms_pos_m += dp * dp;
  ++e->count;
}
void Finish(Errors* e) { e->rms_pos_m = std::sqrt(e->rms_pos_m / std::max(1, e->count)); }

Errors NodeErrors(const SmootherResult& r, const ExactMotion& motion) {
  Errors e;
  for (const auto& n : r.nodes) Accumulate(n.state, motion.State(n.state.t_s), &e);
  Finish(&e);
  return e;
}

Errors DenseErrors(const SmootherResult& r, const Generated& g) {
  Errors e;
  size_t k = 0;
  for (const auto& d : r.dense) {
    while (k < g.truth.size() && g.truth[k].t_s < d.state.t_s - 1e-9) ++k;
    if (k >= g.truth.size()) break;
    EXPECT_NEAR(g.truth[k].t_s, d.state.t_s, 1e-9);
    Accumulate(d.state, g.truth[k], &e);
  }
  Finish(&e);
  return e;
}

constexpr double kMilliDegree = 1e-3 * math::kDegToRad;

const ExactMotion& Drive() {
  static const ExactMotion motion{MotionParams{}};
  return motion;
}

TEST(Smoother, NoiseFreeDataReturnsTheTruthFromAPerturbedGuess) {
  Scenario sc;
  sc.gnss_offset_s = 0.3721;  // fixes between IMU records: records are split at nodes
  const Generated g = Generate(Drive(), sc);
  const SmootherResult r = Smooth(g.input);
  std::printf("%s\n", r.solver_report.c_str());
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.final_cost, 1e-6 * r.initial_cost);
  const Errors en = NodeErrors(r, Drive());
  const Errors ed = DenseErrors(r, g);
  std::printf("nodes %zu: max pos %.2e m, att %.2e deg, vel %.2e m/s; dense %zu: %.2e m %.2e deg\n",
              r.nodes.size(), en.max_pos_m, en.max_att_rad * math::kRadToDeg, en.max_vel_mps,
              r.dense.size(), ed.max_pos_m, ed.max_att_rad * math::kRadToDeg);
  EXPECT_LT(en.max_pos_m, 0.01);
  EXPECT_LT(en.max_att_rad, kMilliDegree);
  EXPECT_LT(en.max_vel_mps, 1e-3);
  EXPECT_LT(ed.max_pos_m, 0.01);
  EXPECT_LT(ed.max_att_rad, kMilliDegree);
  // Every IMU record time from the first node on is in the dense output, in order.
  EXPECT_EQ(r.dense.size(), g.input.imu.size());
  for (size_t k = 1; k < r.dense.size(); ++k) {
    ASSERT_GT(r.dense[k].state.t_s, r.dense[k - 1].state.t_s);
  }
  // Biases recovered (the guess had none).
  for (const auto& n : r.nodes) {
    EXPECT_LT((n.gyro_bias - sc.gyro_bias).norm(), 1e-6);
    EXPECT_LT((n.accel_bias - sc.accel_bias).norm(), 1e-4);
  }
  // Nodes: at every GNSS fix and no more than 1 s apart.
  EXPECT_EQ(r.num_gnss_used, static_cast<int>(g.input.gnss.size()));
  for (size_t k = 1; k < r.nodes.size(); ++k) {
    EXPECT_LE(r.nodes[k].state.t_s - r.nodes[k - 1].state.t_s, 1.0 + 1e-9);
  }
  EXPECT_TRUE(r.covariance_ok);
  EXPECT_TRUE(r.nodes.back().pos_std_ned_m.allFinite());
}

TEST(Smoother, LargeGyroBiasTriggersRepreintegrationAndStillConverges) {
  Scenario sc;
  sc.duration_s = 60.0;
  sc.gyro_bias = Vec3(3e-3, -2.5e-3, 2e-3);  // 0.17 deg/s: beyond the 1e-3 rad/s threshold
  const Generated g = Generate(Drive(), sc);
  const SmootherResult r = Smooth(g.input);
  EXPECT_GT(r.repropagated_intervals, 0);
  EXPECT_GE(r.solves, 2);
  const Errors en = NodeErrors(r, Drive());
  EXPECT_LT(en.max_pos_m, 0.01);
  EXPECT_LT(en.max_att_rad, kMilliDegree);
  EXPECT_LT((r.nodes.back().gyro_bias - sc.gyro_bias).norm(), 1e-6);
}

// A source that only streams (no random access), counting its passes.
class StreamOnly final : public imu::ImuSource {
 public:
  explicit StreamOnly(const imu::ImuSeries& s) : inner_(s) {}
  void Rewind() override {
    ++passes;
    inner_.Rewind();
  }
  bool Next(imu::ImuSample* s) override { return inner_.Next(s); }
  imu::ImuSpan Span() const override { return inner_.Span(); }
  int passes = 0;

 private:
  imu::ImuSeriesSource inner_;
};

// Reading the IMU as a stream (records not kept, dense epochs to a sink) gives the same
// solution as holding it, bit for bit, including the re-preintegration rounds.
TEST(Smoother, StreamedImuGivesTheSameSolutionAsTheSeries) {
  for (const bool large_bias : {false, true}) {
    Scenario sc;
    sc.duration_s = 60.0;
    sc.gnss_offset_s = 0.3721;
    sc.add_imu_noise = true;
    sc.gnss_noise_m = 0.02;
    if (large_bias) sc.gyro_bias = Vec3(3e-3, -2.5e-3, 2e-3);
    const Generated g = Generate(Drive(), sc);
    const SmootherResult held = Smooth(g.input);
    SmootherInput in = g.input;
    StreamOnly source(in.imu);
    in.imu_source = &source;
    std::vector<SmoothedState> sunk;
    SmootherOptions opt;
    opt.dense_sink = [&](const SmoothedState& s) { sunk.push_back(s); };
    const SmootherResult streamed = Smooth(in, opt);
    EXPECT_TRUE(streamed.dense.empty());
    EXPECT_EQ(streamed.repropagated_intervals, held.repropagated_intervals);
    if (large_bias) {
      EXPECT_GT(streamed.repropagated_intervals, 0);
    }
    // One pass to integrate, one for the output, one per round that moved an interval.
    EXPECT_EQ(source.passes, 2 + (streamed.solves - 1));
    EXPECT_EQ(streamed.iterations, held.iterations);
    ASSERT_EQ(streamed.nodes.size(), held.nodes.size());
    for (size_t i = 0; i < held.nodes.size(); ++i) {
      EXPECT_EQ(streamed.nodes[i].state.t_s, held.nodes[i].state.t_s);
      EXPECT_EQ(streamed.nodes[i].state.llh, held.nodes[i].state.llh);
      EXPECT_EQ(streamed.nodes[i].gyro_bias, held.nodes[i].gyro_bias);
      EXPECT_EQ(streamed.nodes[i].pos_std_ned_m, held.nodes[i].pos_std_ned_m);
    }
    ASSERT_EQ(sunk.size(), held.dense.size());
    for (size_t k = 0; k < sunk.size(); ++k) {
      ASSERT_EQ(sunk[k].state.t_s, held.dense[k].state.t_s);
      ASSERT_EQ(sunk[k].state.llh, held.dense[k].state.llh);
      ASSERT_EQ(sunk[k].state.q_nb.coeffs(), held.dense[k].state.q_nb.coeffs());
    }
    // Vehicle constraints need the records in memory.
    SmootherOptions vehicle;
    vehicle.vehicle.non_holonomic = true;
    EXPECT_THROW(Smooth(in, vehicle), Error);
  }
}

TEST(Smoother, LongFlightIsAsExactAsAShortDrive) {
  // 300 km at 220 m/s: the ECEF formulation has no error that grows with distance.
  MotionParams mp;
  mp.v0_n = Vec3(200.0, 90.0, 0.0);
  mp.llh0 = Vec3(0.3, -1.2, 3000.0);
  const ExactMotion flight(mp);
  Scenario sc;
  sc.imu_dt = 0.01;
  sc.duration_s = 1370.0;
  sc.gnss_period_s = 2.0;
  const Generated g = Generate(flight, sc);
  const SmootherResult r = Smooth(g.input);
  const auto& a = g.truth.front().llh;
  const auto& b = g.truth.back().llh;
  const double km = earth::NedOffset(a, b).head<2>().norm() / 1000.0;
  const Errors en = NodeErrors(r, flight);
  std::printf("flight %.0f km, %zu nodes: max pos %.2e m, att %.2e deg (%.2f s)\n", km,
              r.nodes.size(), en.max_pos_m, en.max_att_rad * math::kRadToDeg, r.total_time_s);
  EXPECT_GT(km, 290.0);
  EXPECT_LT(en.max_pos_m, 0.01);
  EXPECT_LT(en.max_att_rad, kMilliDegree);
}

TEST(Smoother, NoisyGnssBeatsDeadReckoningAndStdIsConsistent) {
  Scenario sc;
  sc.duration_s = 180.0;
  sc.gnss_std_m = 0.5;
  sc.gnss_noise_m = 0.5;
  sc.add_imu_noise = true;
  sc.arw = Vec3::Constant(3e-4);  // 1 deg/sqrt(h)
  sc.vrw = Vec3::Constant(3e-3);
  sc.outage_start_s = 100.0;
  sc.outage_end_s = 130.0;
  sc.seed = 5;
  const Generated g = Generate(Drive(), sc);
  const SmootherResult r = Smooth(g.input);
  const Errors es = DenseErrors(r, g);

  // Dead reckoning from the (perturbed) first guess with the same biased, noisy IMU.
  const ins::Trajectory dr = ins::Integrate(g.input.initial_guess.front().state, g.input.imu);
  Errors ed;
  for (size_t k = 0; k < dr.size(); ++k) {
    Accumulate(dr[k], Drive().State(dr[k].t_s), &ed);
  }
  Finish(&ed);
  std::printf("smoother rms %.3f m max %.3f m; dead reckoning rms %.1f m; GNSS std %.2f m\n",
              es.rms_pos_m, es.max_pos_m, ed.rms_pos_m, sc.gnss_std_m);
  // 3D RMS against the fixes' own 3D RMS, sqrt(3) std.
  EXPECT_LT(es.rms_pos_m, 0.5 * std::sqrt(3.0) * sc.gnss_std_m);
  EXPECT_LT(es.rms_pos_m, 0.01 * ed.rms_pos_m);
  EXPECT_LT(es.max_pos_m, 2.0);  // including the 30 s outage

  // Consistency of the marginal std: normalized position errors per axis at the nodes.
  int inside = 0, total = 0;
  double nees = 0.0;
  for (const auto& n : r.nodes) {
    const Vec3 err = earth::NedOffset(Drive().State(n.state.t_s).llh, n.state.llh);
    const Vec3 z = err.cwiseQuotient(n.pos_std_ned_m);
    nees += z.squaredNorm();
    for (int a = 0; a < 3; ++a) inside += std::abs(z[a]) < 3.0 ? 1 : 0;
    total += 3;
  }
  nees /= static_cast<double>(r.nodes.size());
  std::printf("position NEES per node %.2f (3 expected), within 3 sigma %.3f\n", nees,
              static_cast<double>(inside) / total);
  EXPECT_GT(static_cast<double>(inside) / total, 0.95);
  EXPECT_LT(nees, 6.0);
  EXPECT_GT(nees, 1.0);
  // The std grows through the outage.
  double std_in = 0.0, std_out = 0.0;
  for (const auto& n : r.nodes) {
    const double rel = n.state.t_s - Drive().t0_s();
    if (std::abs(rel - 115.0) < 0.6) std_in = n.pos_std_ned_m.norm();
    if (std::abs(rel - 60.0) < 0.6) std_out = n.pos_std_ned_m.norm();
  }
  EXPECT_GT(std_in, 1.5 * std_out);
}

TEST(Smoother, BlockTridiagonalCovarianceMatchesCeres) {
  Scenario sc;
  sc.duration_s = 20.0;
  sc.gnss_std_m = 0.3;
  const Generated g = Generate(Drive(), sc);
  SmootherOptions opt;
  opt.dense_output = false;
  const SmootherResult a = Smooth(g.input, opt);
  opt.covariance = CovarianceMethod::kCeresSparseQr;
  const SmootherResult b = Smooth(g.input, opt);
  ASSERT_TRUE(a.covariance_ok);
  ASSERT_TRUE(b.covariance_ok);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  double worst = 0.0;
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    const auto rel = [&](const Vec3& x, const Vec3& y) {
      return ((x - y).cwiseAbs().array() / y.array()).maxCoeff();
    };
    worst = std::max({worst, rel(a.nodes[i].pos_std_ned_m, b.nodes[i].pos_std_ned_m),
                      rel(a.nodes[i].vel_std_ned_mps, b.nodes[i].vel_std_ned_mps),
                      rel(a.nodes[i].att_std_ned_rad, b.nodes[i].att_std_ned_rad),
                      rel(a.nodes[i].gyro_bias_std, b.nodes[i].gyro_bias_std),
                      rel(a.nodes[i].accel_bias_std, b.nodes[i].accel_bias_std)});
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(Smoother, RobustLossRejectsOutliers) {
  Scenario sc;
  sc.duration_s = 60.0;
  sc.gnss_std_m = 0.1;
  sc.gnss_noise_m = 0.1;
  sc.seed = 9;
  Generated g = Generate(Drive(), sc);
  for (size_t k = 10; k < g.input.gnss.size(); k += 12) {
    g.input.gnss[k].llh = earth::GeodeticAddNed(g.input.gnss[k].llh, Vec3(30.0, -20.0, 15.0));
  }
  SmootherOptions plain;
  const Errors e_plain = DenseErrors(Smooth(g.input, plain), g);
  for (RobustLoss loss : {RobustLoss::kHuber, RobustLoss::kCauchy}) {
    SmootherOptions robust;
    robust.gnss.loss.loss = loss;
    robust.gnss.loss.scale_sigma = 3.0;
    const Errors e = DenseErrors(Smooth(g.input, robust), g);
    std::printf("outliers: plain max %.2f m, robust (%d) max %.3f m\n", e_plain.max_pos_m,
                static_cast<int>(loss), e.max_pos_m);
    EXPECT_LT(e.max_pos_m, 0.25 * e_plain.max_pos_m);
  }
}

TEST(Smoother, IgnoringEarthRotationCostsAccuracy) {
  Scenario sc;
  sc.duration_s = 60.0;
  sc.gnss_period_s = 10.0;  // sparse fixes: the IMU must bridge 10 s
  SmootherOptions opt;
  opt.max_node_interval_s = 1.0;
  const Generated g = Generate(Drive(), sc);
  const Errors with = NodeErrors(Smooth(g.input, opt), Drive());
  opt.earth_rotation = false;
  const Errors without = NodeErrors(Smooth(g.input, opt), Drive());
  std::printf("Earth terms on: max pos %.2e m; off: %.2e m\n", with.max_pos_m, without.max_pos_m);
  EXPECT_LT(with.max_pos_m, 0.01);
  EXPECT_GT(without.max_pos_m, 10.0 * with.max_pos_m);
}

TEST(Smoother, RejectsUnusableInput) {
  Scenario sc;
  sc.duration_s = 5.0;
  const Generated g = Generate(Drive(), sc);
  {
    SmootherInput in = g.input;
    in.gnss[2].std_ned_m.y() = 0.0;  // the classic zero std
    EXPECT_THROW(Smooth(in), Error);
  }
  {
    SmootherInput in = g.input;
    in.imu[100].t_s = in.imu[99].t_s;
    EXPECT_THROW(Smooth(in), Error);
  }
  {
    SmootherInput in = g.input;
    for (auto& s : in.initial_guess) s.state.t_s += 1000.0;
    EXPECT_THROW(Smooth(in), Error);
  }
  {
    SmootherInput in = g.input;
    in.initial_guess.clear();
    EXPECT_THROW(Smooth(in), Error);
  }
  {
    SmootherInput in = g.input;
    in.noise.vrw.z() = 0.0;
    EXPECT_THROW(Smooth(in), Error);
  }
  {
    SmootherInput in = g.input;
    in.imu[10].dv_mps.x() = std::nan("");
    EXPECT_THROW(Smooth(in), Error);
  }
}

}  // namespace
}  // namespace memsgins::graph
