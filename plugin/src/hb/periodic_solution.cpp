#include "flexcrank/hb/periodic_solution.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flexcrank::hb {

namespace {

// The n x (2H + 1) basis [1, sin(k t_i), cos(k t_i)] at t_i = 2 pi i / n,
// columns in the order of the coefficient rows (c0, a_1, b_1, ...): samples
// are B c and the least-squares fit is a scaled B^T. Cached per thread for
// the last (n, H) asked for: a sweep asks for the same one at every point.
const Eigen::MatrixXd& sample_basis(int n, int H) {
  thread_local Eigen::MatrixXd B;
  thread_local int cached_n = -1, cached_H = -1;
  if (n == cached_n && H == cached_H) return B;
  Eigen::VectorXd c(n), s(n);
  for (int j = 0; j < n; ++j) {
    c(j) = std::cos(2.0 * M_PI * j / n);
    s(j) = std::sin(2.0 * M_PI * j / n);
  }
  B.resize(n, 2 * H + 1);
  for (int i = 0; i < n; ++i) {
    B(i, 0) = 1.0;
    for (int k = 1; k <= H; ++k) {
      const int j = static_cast<int>((static_cast<long>(k) * i) % n);  // k t_i mod 2 pi
      B(i, 2 * k - 1) = s(j);
      B(i, 2 * k) = c(j);
    }
  }
  cached_n = n;
  cached_H = H;
  return B;
}

}  // namespace

Eigen::MatrixXd PeriodicSolution::harmonic_amplitudes(int rows) const {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(std::max(rows, harmonics), size());
  for (int k = 1; k <= harmonics; ++k) {
    h.row(k - 1) =
        (coefficients.row(2 * k - 1).array().square() + coefficients.row(2 * k).array().square()).sqrt().matrix();
  }
  return h;
}

Eigen::VectorXd PeriodicSolution::amplitude() const {
  return harmonic_amplitudes().colwise().sum().transpose();
}

Eigen::VectorXd PeriodicSolution::at(double theta) const {
  Eigen::VectorXd x = coefficients.row(0).transpose();
  for (int k = 1; k <= harmonics; ++k) {
    x += std::sin(k * theta) * coefficients.row(2 * k - 1).transpose() +
         std::cos(k * theta) * coefficients.row(2 * k).transpose();
  }
  return x;
}

Eigen::MatrixXd PeriodicSolution::at_samples(int n) const {
  return sample_basis(n, harmonics) * coefficients;
}

int PeriodicSolution::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

PeriodicSolution fit_periodic(const Eigen::MatrixXd& samples, int H, std::vector<std::string> names) {
  const int n = static_cast<int>(samples.rows());
  if (n <= 2 * H) throw std::invalid_argument("fit_periodic: need more than 2 H samples");
  PeriodicSolution s;
  s.harmonics = H;
  s.names = std::move(names);
  s.coefficients.noalias() = (2.0 / n) * sample_basis(n, H).transpose() * samples;
  s.coefficients.row(0) *= 0.5;  // c0 is the mean
  return s;
}

double harmonic_error(const PeriodicSolution& s, const PeriodicSolution& reference) {
  if (s.size() != reference.size()) throw std::invalid_argument("harmonic_error: different columns");
  const int rows = std::max(s.harmonics, reference.harmonics);
  const Eigen::MatrixXd a = s.harmonic_amplitudes(rows), b = reference.harmonic_amplitudes(rows);
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace flexcrank::hb
