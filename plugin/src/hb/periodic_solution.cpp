#include "flexcrank/hb/periodic_solution.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flexcrank::hb {

namespace {

// cos and sin of the n angles 2 pi j / n: harmonic k at sample s is entry
// (k s) mod n.
struct SampleTable {
  Eigen::VectorXd c, s;
  int n;
  explicit SampleTable(int samples) : c(samples), s(samples), n(samples) {
    for (int j = 0; j < n; ++j) {
      c(j) = std::cos(2.0 * M_PI * j / n);
      s(j) = std::sin(2.0 * M_PI * j / n);
    }
  }
  int index(int k, int sample) const { return static_cast<int>((static_cast<long>(k) * sample) % n); }
};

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
  const SampleTable t(n);
  Eigen::MatrixXd x = coefficients.row(0).replicate(n, 1);
  for (int i = 0; i < n; ++i) {
    for (int k = 1; k <= harmonics; ++k) {
      const int j = t.index(k, i);
      x.row(i) += t.s(j) * coefficients.row(2 * k - 1) + t.c(j) * coefficients.row(2 * k);
    }
  }
  return x;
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
  const SampleTable t(n);
  PeriodicSolution s;
  s.harmonics = H;
  s.names = std::move(names);
  s.coefficients.setZero(2 * H + 1, samples.cols());
  s.coefficients.row(0) = samples.colwise().mean();
  for (int k = 1; k <= H; ++k) {
    for (int i = 0; i < n; ++i) {
      const int j = t.index(k, i);
      s.coefficients.row(2 * k - 1) += (2.0 / n) * t.s(j) * samples.row(i);
      s.coefficients.row(2 * k) += (2.0 / n) * t.c(j) * samples.row(i);
    }
  }
  return s;
}

double harmonic_error(const PeriodicSolution& s, const PeriodicSolution& reference) {
  if (s.size() != reference.size()) throw std::invalid_argument("harmonic_error: different columns");
  const int rows = std::max(s.harmonics, reference.harmonics);
  const Eigen::MatrixXd a = s.harmonic_amplitudes(rows), b = reference.harmonic_amplitudes(rows);
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace flexcrank::hb
