#pragma once
// A period's Fourier coefficients and their change from one period to the
// next (not installed): the steady-state measure of the slider-crank's
// revolutions (corotational_run.cpp) and of a planar mechanism's periods
// by a measure of the caller's (planar_run.cpp, PlanarSteadyOptions::
// by_measure).

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace flexcrank::simbody::internal {

// The Fourier coefficients of S equally spaced samples of a period (rows of
// X, one column per channel): the mean, then cos and sin of every harmonic
// up to (S - 1) / 2, one row each.
inline Eigen::MatrixXd period_coefficients(const Eigen::MatrixXd& X) {
  const Eigen::Index S = X.rows(), H = (S - 1) / 2;
  Eigen::MatrixXd F(2 * H + 1, S);
  for (Eigen::Index j = 0; j < S; ++j) {
    F(0, j) = 1.0 / static_cast<double>(S);
    for (Eigen::Index h = 1; h <= H; ++h) {
      const double a = 2 * M_PI * static_cast<double>(h * j) / static_cast<double>(S);
      F(2 * h - 1, j) = 2.0 / static_cast<double>(S) * std::cos(a);
      F(2 * h, j) = 2.0 / static_cast<double>(S) * std::sin(a);
    }
  }
  return F * X;
}

// The relative change from a's coefficients to b's (period_coefficients of
// equal sample counts): the first columns, displacements, against the
// largest of a's coefficients over them; the last `speeds` columns each
// against the magnitude of its mean in a.
inline double coefficient_change(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index speeds) {
  const Eigen::Index n = a.cols() - speeds;
  double d = 0;
  if (n > 0) {
    const double big = std::max(a.leftCols(n).cwiseAbs().maxCoeff(), 1e-300);
    d = (a.leftCols(n) - b.leftCols(n)).cwiseAbs().maxCoeff() / big;
  }
  for (Eigen::Index c = n; c < a.cols(); ++c) {
    d = std::max(d, (a.col(c) - b.col(c)).cwiseAbs().maxCoeff() / std::abs(a(0, c)));
  }
  return d;
}

}  // namespace flexcrank::simbody::internal
