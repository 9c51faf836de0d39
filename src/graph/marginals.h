// Marginal covariances of the smoother's nodes (and of the global vehicle blocks) at the
// solution, in the tangent space (factors.h): the exact marginals of the chain's
// block-tridiagonal J^T J, or Ceres' own covariance as a cross-check. Internal to graph/.
#pragma once

#include <ceres/problem.h>

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "memsgins/graph/smoother_problem.h"

namespace memsgins::graph::internal {

using Mat15 = Eigen::Matrix<double, 15, 15>;

// The information matrix J^T J of the problem in blocks: the chain of nodes (diagonal blocks
// D_n, upper blocks U_n = H(n, n+1)) and g global parameters shared by many nodes (the
// vehicle mounting and odometer scale): B_n = H(n, globals) (15 x g) and C = H(globals).
struct ChainInfo {
  std::vector<Mat15> D, U;
  std::vector<Eigen::MatrixXd> B;
  Eigen::MatrixXd C;
};

// Marginal covariances. For the chain alone (block tridiagonal): forward Schur complements
// S_0 = D_0, S_n = D_n - U_{n-1}^T S_{n-1}^-1 U_{n-1}, then backwards Sigma_N = S_N^-1,
// Sigma_n = S_n^-1 + G_n Sigma_{n+1} G_n^T with G_n = S_n^-1 U_n (the conditional x_n | x_{n+1}
// of the forward elimination). With globals, H = [[A, B], [B^T, C]] (A the chain): X = A^-1 B
// by the same elimination (y_0 = B_0, y_{n+1} = B_{n+1} - G_n^T y_n; X_N = S_N^-1 y_N,
// X_n = S_n^-1 y_n - G_n X_{n+1}), the globals' marginal Sigma_g = (C - B^T X)^-1 and the
// nodes' Sigma_n(A) + X_n Sigma_g X_n^T (the block inverse). Each node and the globals are
// first scaled to a unit diagonal. Returns false if a Schur complement is not positive
// definite.
bool ChainMarginals(ChainInfo info, std::vector<Mat15>* sigma, Eigen::MatrixXd* sigma_global);

// Accumulates J^T J (tangent space, robust loss applied) into ChainInfo. `blocks` lists the
// nodes' blocks (p, q, v, b) in node order, then the global blocks (Euclidean, total size
// num_global), so node n's columns are [15 n, 15 n + 15) and the globals' follow.
bool ChainInformation(ceres::Problem* problem, const std::vector<double*>& blocks, size_t num_nodes,
                      int num_global, ChainInfo* info);

// Ceres' own covariance (SPARSE_QR, SuiteSparse) of the four diagonal blocks of each node.
bool CeresMarginals(ceres::Problem* problem, std::vector<NodeBlocks>& nodes,
                    const std::vector<std::pair<double*, int>>& globals, std::vector<Mat15>* sigma,
                    Eigen::MatrixXd* sigma_global);

// Marginal std of a node in NED from its tangent covariance (p, delta, v, b in ECEF).
void FillStd(const Mat15& sigma, SmoothedState* out);

}  // namespace memsgins::graph::internal
