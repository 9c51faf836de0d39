// What the forward KF's likelihood is made of, recorded along one run so that the likelihood
// can be re-evaluated for other noise settings without re-running the filter
// (tune/noise_likelihood.h).
//
// The KF's GNSS innovations are Gaussian with covariance S = H P- H^T + R; their log
// likelihood (the prediction-error decomposition) is
//   log L = -1/2 sum_k [ nu_k^T S_k^-1 nu_k + log det S_k + 3 log(2 pi) ].
// The process noise enters P- linearly: each covariance step adds Qd = (Phi Qi Phi^T + Qi) / 2,
// and Qi is block diagonal by noise source (error_state.h: gyro white noise on the attitude
// block, accelerometer white noise on the velocity block, the sensor-error driving densities on
// their diagonals). The trace keeps, per GNSS epoch k, the transition from the previous epoch
// Phi_k (the product of the covariance steps between them) and, per noise source g, the
// process noise it accumulated over that span, Q_k,g (each source propagated by the same
// recursion), so that for multipliers theta_g on the sources' densities
//   P-_k = Phi_k P+_k-1 Phi_k^T + sum_g theta_g Q_k,g
// is exact along the recorded nominal trajectory. It keeps the measurement too: the residual y_k
// of the fix against the nominal antenna position (the innovation, as the error state is zero
// before an update), H_k, the std used, and the feedback dx_k the run applied after its update,
// which moves the nominal (the linear model subtracts it: x-_k+1 = Phi (x+_k - dx_k)).
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace memsgins::filter {

// The noise sources whose densities the trace separates.
enum NoiseSource : int {
  kSourceGyroWhite = 0,   // ARW^2 (attitude block)
  kSourceAccelWhite,      // VRW^2 (velocity block)
  kSourceGyroBias,        // gyro-bias driving density (Gauss-Markov 2 sigma^2 / tau + rw^2)
  kSourceAccelBias,
  kSourceGyroScale,       // scale-factor driving densities (21+ states)
  kSourceAccelScale,
  kNumNoiseSources
};
const char* NoiseSourceName(int source);

struct TraceEpoch {
  double t_s = 0.0;
  int quality = 0;              // the fix's quality class (RTKLIB Q, 0 when unknown)
  bool used = false;            // updated (false: rejected by the gate; propagated only)
  Eigen::MatrixXd phi;          // N x N, from the previous trace epoch (or the start)
  std::array<Eigen::MatrixXd, kNumNoiseSources> q;  // N x N each (empty: zero)
  Eigen::Matrix<double, 3, Eigen::Dynamic> h;       // 3 x N
  Eigen::Vector3d y = Eigen::Vector3d::Zero();      // residual, NED [m]
  Eigen::Vector3d std_ned_m = Eigen::Vector3d::Ones();  // the std the update used
  Eigen::VectorXd feedback;     // dx applied after the update (N; zero when not used)
};

struct InnovationTrace {
  int state_size = 0;
  Eigen::MatrixXd p0;                // initial covariance (N x N)
  std::vector<TraceEpoch> epochs;    // in time order
  double log_likelihood = 0.0;       // of the run's own innovations over the used epochs
  size_t Bytes() const;
};

}  // namespace memsgins::filter
