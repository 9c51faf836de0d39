#include "marginals.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>

#include "memsgins/earth/earth.h"

namespace memsgins::graph::internal {

bool ChainMarginals(ChainInfo info, std::vector<Mat15>* sigma, Eigen::MatrixXd* sigma_global) {
  std::vector<Mat15>& D = info.D;
  std::vector<Mat15>& U = info.U;
  const size_t n = D.size();
  const int g = static_cast<int>(info.C.rows());
  std::vector<Eigen::Matrix<double, 15, 1>> s(n);
  for (size_t i = 0; i < n; ++i) {
    const auto d = D[i].diagonal().array();
    if (!(d > 0.0).all() || !D[i].allFinite()) return false;
    s[i] = d.rsqrt().matrix();
  }
  Eigen::VectorXd s_g(g);
  if (g > 0) {
    const auto d = info.C.diagonal().array();
    if (!(d > 0.0).all() || !info.C.allFinite()) return false;
    s_g = d.rsqrt().matrix();
    info.C = s_g.asDiagonal() * info.C * s_g.asDiagonal();
  }
  for (size_t i = 0; i < n; ++i) {
    D[i] = s[i].asDiagonal() * D[i] * s[i].asDiagonal();
    if (i + 1 < n) U[i] = s[i].asDiagonal() * U[i] * s[i + 1].asDiagonal();
    if (g > 0) info.B[i] = s[i].asDiagonal() * info.B[i] * s_g.asDiagonal();
  }
  std::vector<Mat15> S_inv(n), G(n > 0 ? n - 1 : 0);
  std::vector<Eigen::MatrixXd> X(g > 0 ? n : 0);
  Mat15 S = D[0];
  Eigen::MatrixXd y = g > 0 ? info.B[0] : Eigen::MatrixXd();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::LLT<Mat15> llt(S);
    if (llt.info() != Eigen::Success) return false;
    S_inv[i] = llt.solve(Mat15::Identity());
    if (g > 0) X[i] = y;  // y_i, turned into X_i below
    if (i + 1 < n) {
      G[i] = llt.solve(U[i]);
      S = D[i + 1] - U[i].transpose() * G[i];
      if (g > 0) y = info.B[i + 1] - G[i].transpose() * y;
    }
  }
  sigma->assign(n, Mat15::Zero());
  (*sigma)[n - 1] = S_inv[n - 1];
  if (g > 0) X[n - 1] = S_inv[n - 1] * X[n - 1];
  for (size_t i = n - 1; i-- > 0;) {
    (*sigma)[i] = S_inv[i] + G[i] * (*sigma)[i + 1] * G[i].transpose();
    if (g > 0) X[i] = S_inv[i] * X[i] - G[i] * X[i + 1];
  }
  if (g > 0) {
    Eigen::MatrixXd schur = info.C;
    for (size_t i = 0; i < n; ++i) schur -= info.B[i].transpose() * X[i];
    schur = 0.5 * (schur + schur.transpose()).eval();
    const Eigen::LLT<Eigen::MatrixXd> llt(schur);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::MatrixXd sg = llt.solve(Eigen::MatrixXd::Identity(g, g));
    for (size_t i = 0; i < n; ++i) (*sigma)[i] += X[i] * sg * X[i].transpose();
    *sigma_global = s_g.asDiagonal() * sg * s_g.asDiagonal();
    if (!sigma_global->allFinite() || !(sigma_global->diagonal().array() >= 0.0).all())
      return false;
  } else {
    sigma_global->resize(0, 0);
  }
  for (size_t i = 0; i < n; ++i) {
    (*sigma)[i] = s[i].asDiagonal() * (*sigma)[i] * s[i].asDiagonal();
    if (!(*sigma)[i].allFinite() || !((*sigma)[i].diagonal().array() >= 0.0).all()) return false;
  }
  return true;
}

bool ChainInformation(ceres::Problem* problem, const std::vector<double*>& blocks, size_t num_nodes,
                      int num_global, ChainInfo* info) {
  ceres::Problem::EvaluateOptions eopt;
  eopt.parameter_blocks = blocks;
  eopt.apply_loss_function = true;
  ceres::CRSMatrix J;
  double cost = 0.0;
  if (!problem->Evaluate(eopt, &cost, nullptr, nullptr, &J)) return false;
  const int chain_cols = static_cast<int>(15 * num_nodes);
  if (J.num_cols != chain_cols + num_global) return false;
  info->D.assign(num_nodes, Mat15::Zero());
  info->U.assign(num_nodes > 0 ? num_nodes - 1 : 0, Mat15::Zero());
  info->B.assign(num_global > 0 ? num_nodes : 0, Eigen::MatrixXd::Zero(15, num_global));
  info->C = Eigen::MatrixXd::Zero(num_global, num_global);
  for (int r = 0; r < J.num_rows; ++r) {
    const int begin = J.rows[r], end = J.rows[r + 1];
    for (int a = begin; a < end; ++a) {
      const int ca = J.cols[a];
      for (int b = begin; b < end; ++b) {
        const int cb = J.cols[b];
        const double prod = J.values[a] * J.values[b];
        if (ca >= chain_cols) {
          if (cb >= chain_cols) info->C(ca - chain_cols, cb - chain_cols) += prod;
          continue;  // (global, node) is the transpose of (node, global)
        }
        const int na = ca / 15;
        if (cb >= chain_cols) {
          info->B[na](ca % 15, cb - chain_cols) += prod;
          continue;
        }
        const int nb = cb / 15;
        if (na == nb) {
          info->D[na](ca % 15, cb % 15) += prod;
        } else if (nb == na + 1) {
          info->U[na](ca % 15, cb % 15) += prod;
        } else if (na != nb + 1) {
          return false;  // not a chain
        }
      }
    }
  }
  return true;
}

bool CeresMarginals(ceres::Problem* problem, std::vector<NodeBlocks>& nodes,
                    const std::vector<std::pair<double*, int>>& globals, std::vector<Mat15>* sigma,
                    Eigen::MatrixXd* sigma_global) {
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::SPARSE_QR;
  copt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  copt.apply_loss_function = true;
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (NodeBlocks& nb : nodes) {
    for (const double* blk : {static_cast<const double*>(nb.p), static_cast<const double*>(nb.q),
                              static_cast<const double*>(nb.v), static_cast<const double*>(nb.b)}) {
      pairs.emplace_back(blk, blk);
    }
  }
  for (size_t a = 0; a < globals.size(); ++a) {
    for (size_t b = a; b < globals.size(); ++b)
      pairs.emplace_back(globals[a].first, globals[b].first);
  }
  if (!covariance.Compute(pairs, problem)) return false;
  int g = 0;
  for (const auto& gb : globals) g += gb.second;
  sigma_global->setZero(g, g);
  for (size_t a = 0, oa = 0; a < globals.size(); oa += globals[a].second, ++a) {
    for (size_t b = 0, ob = 0; b < globals.size(); ob += globals[b].second, ++b) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(globals[a].second,
                                                                               globals[b].second);
      covariance.GetCovarianceBlock(globals[a].first, globals[b].first, c.data());
      sigma_global->block(oa, ob, globals[a].second, globals[b].second) = c;
    }
  }
  sigma->assign(nodes.size(), Mat15::Zero());
  for (size_t i = 0; i < nodes.size(); ++i) {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> c3;
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c6;
    Mat15& s = (*sigma)[i];
    covariance.GetCovarianceBlockInTangentSpace(nodes[i].p, nodes[i].p, c3.data());
    s.block<3, 3>(0, 0) = c3;
    covariance.GetCovarianceBlockInTangentSpace(nodes[i].q, nodes[i].q, c3.data());
    s.block<3, 3>(3, 3) = c3;
    covariance.GetCovarianceBlockInTangentSpace(nodes[i].v, nodes[i].v, c3.data());
    s.block<3, 3>(6, 6) = c3;
    covariance.GetCovarianceBlockInTangentSpace(nodes[i].b, nodes[i].b, c6.data());
    s.block<6, 6>(9, 9) = c6;
  }
  return true;
}

namespace {

Vec3 StdOf(const Mat3& cov) { return cov.diagonal().cwiseMax(0.0).cwiseSqrt(); }

}  // namespace

void FillStd(const Mat15& sigma, SmoothedState* out) {
  const Mat3 R_ne = earth::RotationEcefFromNed(out->state.llh.x(), out->state.llh.y()).transpose();
  out->pos_std_ned_m = StdOf(R_ne * sigma.block<3, 3>(0, 0) * R_ne.transpose());
  out->att_std_ned_rad = StdOf(R_ne * sigma.block<3, 3>(3, 3) * R_ne.transpose());
  out->vel_std_ned_mps = StdOf(R_ne * sigma.block<3, 3>(6, 6) * R_ne.transpose());
  out->gyro_bias_std = StdOf(sigma.block<3, 3>(9, 9));
  out->accel_bias_std = StdOf(sigma.block<3, 3>(12, 12));
}

}  // namespace memsgins::graph::internal
