// PeriodicSolution, fit_periodic and harmonic_error: exact algebra.
#include <cmath>

#include <gtest/gtest.h>

#include "flexcrank/hb/periodic_solution.h"

namespace flexcrank::hb {
namespace {

// x(theta) = 1 + 2 sin(theta) + 3 cos(2 theta) in one column.
PeriodicSolution three_terms(int H) {
  PeriodicSolution s{H, Eigen::MatrixXd::Zero(2 * H + 1, 1), {"x"}};
  s.coefficients(0, 0) = 1;
  s.coefficients(1, 0) = 2;
  if (H >= 2) s.coefficients(4, 0) = 3;
  return s;
}

TEST(PeriodicSolution, AmplitudeAndFitAreExactForABandLimitedSeries) {
  const PeriodicSolution s = three_terms(3);
  EXPECT_DOUBLE_EQ(s.amplitude()(0), 5.0);  // c0 excluded
  const int n = 16;
  Eigen::MatrixXd samples(n, 1);
  for (int i = 0; i < n; ++i) samples(i, 0) = s.at(2 * M_PI * i / n)(0);
  const PeriodicSolution f = fit_periodic(samples, 3, {"x"});
  EXPECT_LT((f.coefficients - s.coefficients).cwiseAbs().maxCoeff(), 1e-14);  // rounding of 16 samples
  EXPECT_EQ(f.find("x"), 0);
  EXPECT_EQ(f.find("y"), -1);
}

TEST(PeriodicSolution, SamplesAreTheSeriesAtEquallySpacedAngles) {
  // at_samples takes its sines and cosines from a table of the n angles; it
  // agrees with at(theta) to rounding (terms of size 3, 1e-14), and
  // fit_periodic inverts it.
  const PeriodicSolution s = three_terms(3);
  const int n = 16;
  const Eigen::MatrixXd x = s.at_samples(n);
  ASSERT_EQ(x.rows(), n);
  ASSERT_EQ(x.cols(), 1);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(x(i, 0), s.at(2 * M_PI * i / n)(0), 1e-14) << "sample " << i;
  const PeriodicSolution f = fit_periodic(x, 3, {"x"});
  EXPECT_LT((f.coefficients - s.coefficients).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(PeriodicSolution, HarmonicErrorIsTheLargestPerHarmonicDifference) {
  const PeriodicSolution ref = three_terms(2);
  EXPECT_EQ(harmonic_error(ref, ref), 0.0);
  PeriodicSolution s = ref;
  s.coefficients(0, 0) = 100;  // c0 is not a harmonic
  EXPECT_EQ(harmonic_error(s, ref), 0.0);
  s.coefficients(2, 0) = 0.3;  // b1: |X_1| = sqrt(4 + 0.09)
  EXPECT_DOUBLE_EQ(harmonic_error(s, ref), (std::sqrt(4.09) - 2) / 3);
  // A longer series is compared with the shorter one zero-padded.
  PeriodicSolution longer = three_terms(4);
  longer.coefficients(7, 0) = 0.6;  // a4
  EXPECT_DOUBLE_EQ(harmonic_error(longer, ref), 0.6 / 3);
  EXPECT_DOUBLE_EQ(harmonic_error(ref, longer), 0.6 / 3);
  const PeriodicSolution two_columns{2, Eigen::MatrixXd::Zero(5, 2), {"x", "y"}};
  EXPECT_THROW(harmonic_error(two_columns, ref), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::hb
