// Radau IIA on a damped oscillator with constant coefficients, whose
// monodromy and forced steady state are closed forms: order 5 and the
// exact steady state in the limit.
#include <cmath>
#include <complex>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "flexcrank/hb/radau.h"

namespace flexcrank::hb {
namespace {

// x'' + c x' + k x = F cos(w t), period 2 pi / w.
class Oscillator : public mechanism::LinearPeriodicSystem {
 public:
  static constexpr double c = 0.4, k = 9.0, F = 2.0, w = 2.0;
  int size() const override { return 1; }
  double period() const override { return 2 * M_PI / w; }
  void evaluate(double t, Eigen::MatrixXd& M, Eigen::MatrixXd& C, Eigen::MatrixXd& K,
                Eigen::VectorXd& f) const override {
    M = Eigen::MatrixXd::Constant(1, 1, 1.0);
    C = Eigen::MatrixXd::Constant(1, 1, c);
    K = Eigen::MatrixXd::Constant(1, 1, k);
    f = Eigen::VectorXd::Constant(1, F * std::cos(w * t));
  }
};

// Largest |mu| of the monodromy against exp(Re(lambda) T), lambda the roots
// of s^2 + c s + k.
double multiplier_error(int steps) {
  const Oscillator o;
  const Eigen::MatrixXd Phi = monodromy(o, steps);
  const double exact = std::exp(-Oscillator::c / 2 * o.period());
  return std::abs(Phi.eigenvalues().cwiseAbs().maxCoeff() - exact) / exact;
}

TEST(Radau, MonodromyConvergesWithOrderFive) {
  const double e1 = multiplier_error(8), e2 = multiplier_error(16), e3 = multiplier_error(32);
  // Radau IIA with 3 stages has order 5: each halving divides the error by
  // ~32; allow the pre-asymptotic range half an order.
  EXPECT_GT(std::log2(e1 / e2), 4.5);
  EXPECT_GT(std::log2(e2 / e3), 4.5);
  // Its stability function misses e^z by z^6 / 7200 (error constant
  // s! (s-1)! / ((2s)! (2s-1)!), s = 3) per step: over N = 32 steps of
  // |z| = 3 T / 32 (natural frequency 3 rad/s) that is N |z|^6 / 7200 =
  // 2.9e-6 relative.
  const double z = 3 * Oscillator().period() / 32;
  EXPECT_LT(e3, 32 * std::pow(z, 6) / 7200);
}

TEST(Radau, SteadyStateIsTheClosedForm) {
  const Oscillator o;
  // X = F / (k - w^2 + i c w): x = Re(X e^{i w t}) = Re(X) cos - Im(X) sin.
  const std::complex<double> X = Oscillator::F / std::complex<double>(Oscillator::k - Oscillator::w * Oscillator::w,
                                                                      Oscillator::c * Oscillator::w);
  const PeriodicSolution s = time_domain_steady_state(o, 256, 4, {"x"});
  // Rows c0, a1 (sin), b1 (cos), ...; 256 steps of order 5: ~1e-10.
  EXPECT_NEAR(s.coefficients(0, 0), 0.0, 1e-10);
  EXPECT_NEAR(s.coefficients(1, 0), -X.imag(), 1e-9 * std::abs(X));
  EXPECT_NEAR(s.coefficients(2, 0), X.real(), 1e-9 * std::abs(X));
  EXPECT_NEAR(s.coefficients.bottomRows(6).cwiseAbs().maxCoeff(), 0.0, 1e-9 * std::abs(X));
}

}  // namespace
}  // namespace flexcrank::hb
