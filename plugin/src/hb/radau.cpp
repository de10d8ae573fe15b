#include "flexcrank/hb/radau.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace flexcrank::hb {
namespace {

// Radau IIA, s = 3 (Hairer & Wanner II, Table 5.6).
const double kS6 = std::sqrt(6.0);
const double kC[3] = {(4 - kS6) / 10, (4 + kS6) / 10, 1.0};
const double kA[3][3] = {{(88 - 7 * kS6) / 360, (296 - 169 * kS6) / 1800, (-2 + 3 * kS6) / 225},
                         {(296 + 169 * kS6) / 1800, (88 + 7 * kS6) / 360, (-2 - 3 * kS6) / 225},
                         {(16 - kS6) / 36, (16 + kS6) / 36, 1.0 / 9}};

}  // namespace

StepMap radau_step(const mechanism::LinearPeriodicSystem& sys, double t, double h, bool with_forcing) {
  const int N = sys.size();
  double A2[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      A2[i][j] = 0;
      for (int l = 0; l < 3; ++l) A2[i][j] += kA[i][l] * kA[l][j];
    }
  }
  // Stage equations for the accelerations W_j (x_i = x_n + h c_i v_n + h^2 (A^2 W)_i,
  // v_i = v_n + h (A W)_i):
  //   sum_j [d_ij M_i + h a_ij C_i + h^2 (A^2)_ij K_i] W_j
  //     = F_i - C_i v_n - K_i (x_n + h c_i v_n).
  Eigen::MatrixXd G(3 * N, 3 * N);
  const int cols = 2 * N + 1;
  Eigen::MatrixXd R(3 * N, cols);
  Eigen::MatrixXd M, C, K;
  Eigen::VectorXd F;
  for (int i = 0; i < 3; ++i) {
    sys.evaluate(t + kC[i] * h, M, C, K, F);
    for (int j = 0; j < 3; ++j) {
      G.block(i * N, j * N, N, N) = h * kA[i][j] * C + h * h * A2[i][j] * K;
      if (i == j) G.block(i * N, j * N, N, N) += M;
    }
    R.block(i * N, 0, N, N) = -K;                    // columns for x_n
    R.block(i * N, N, N, N) = -C - (h * kC[i]) * K;  // columns for v_n
    R.block(i * N, 2 * N, N, 1) = with_forcing ? F : Eigen::VectorXd::Zero(N);
  }
  const Eigen::MatrixXd W = Eigen::PartialPivLU<Eigen::MatrixXd>(G).solve(R);
  // x_{n+1} = x_n + h v_n + h^2 (A^2 W)_3, v_{n+1} = v_n + h (A W)_3 (c_3 = 1).
  Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(2 * N, cols);
  Y.block(0, 0, N, N).setIdentity();
  Y.block(0, N, N, N).diagonal().setConstant(h);
  Y.block(N, N, N, N).setIdentity();
  for (int j = 0; j < 3; ++j) {
    Y.topRows(N) += (h * h * A2[2][j]) * W.middleRows(j * N, N);
    Y.bottomRows(N) += (h * kA[2][j]) * W.middleRows(j * N, N);
  }
  return {Y.leftCols(2 * N), Y.col(2 * N)};
}

Eigen::MatrixXd monodromy(const mechanism::LinearPeriodicSystem& sys, int steps) {
  if (steps < 1) throw std::invalid_argument("monodromy: steps must be >= 1");
  const double h = sys.period() / steps;
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(2 * sys.size(), 2 * sys.size());
  for (int n = 0; n < steps; ++n) Phi = radau_step(sys, n * h, h, false).Phi * Phi;
  return Phi;
}

PeriodicSolution time_domain_steady_state(const mechanism::LinearPeriodicSystem& sys, int steps, int H,
                                          std::vector<std::string> names) {
  if (steps <= 2 * H) throw std::invalid_argument("time-domain steady state: need steps > 2 H");
  const int N = sys.size();
  const double h = sys.period() / steps;
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(2 * N, 2 * N);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(2 * N);
  for (int n = 0; n < steps; ++n) {
    const StepMap s = radau_step(sys, n * h, h, true);
    Phi = s.Phi * Phi;
    p = s.Phi * p + s.p;
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(2 * N, 2 * N);
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(I - Phi);
  if (!(lu.rcond() > 1e-14)) {
    throw std::runtime_error("time-domain steady state: I - monodromy is singular");
  }
  Eigen::VectorXd y = lu.solve(p);
  Eigen::MatrixXd samples(steps, N);
  for (int n = 0; n < steps; ++n) {
    samples.row(n) = y.head(N).transpose();
    const StepMap s = radau_step(sys, n * h, h, true);
    y = s.Phi * y + s.p;
  }
  return fit_periodic(samples, H, std::move(names));
}

}  // namespace flexcrank::hb
