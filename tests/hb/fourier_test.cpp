// fft and real_harmonics against a band-limited series whose coefficients
// are known: exact but for rounding.
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include "flexcrank/hb/fourier.h"

namespace flexcrank::hb {
namespace {

TEST(Fourier, RealHarmonicsOfABandLimitedSeries) {
  // f = 0.5 + 2 cos(theta) - 3 sin(2 theta) + 0.25 cos(5 theta - 1):
  // c_0 = 0.5, c_1 = 1, c_2 = 1.5 i, c_5 = 0.125 e^{-i}, others 0.
  const int n = 32, J = 8;
  std::vector<double> f(n);
  for (int s = 0; s < n; ++s) {
    const double th = 2 * M_PI * s / n;
    f[static_cast<size_t>(s)] = 0.5 + 2 * std::cos(th) - 3 * std::sin(2 * th) + 0.25 * std::cos(5 * th - 1);
  }
  const std::vector<std::complex<double>> c = real_harmonics(f, J);
  ASSERT_EQ(c.size(), static_cast<size_t>(J + 1));
  std::vector<std::complex<double>> expected(J + 1, 0.0);
  expected[0] = 0.5;
  expected[1] = 1.0;
  expected[2] = std::complex<double>(0, 1.5);
  expected[5] = 0.125 * std::exp(std::complex<double>(0, -1));
  for (int j = 0; j <= J; ++j) {
    EXPECT_LT(std::abs(c[static_cast<size_t>(j)] - expected[static_cast<size_t>(j)]), 1e-14) << "j = " << j;
  }
}

TEST(Fourier, FftIsTheDefinitionAndRefusesOtherSizes) {
  const int n = 8;
  std::vector<std::complex<double>> x(n), X;
  for (int s = 0; s < n; ++s) x[static_cast<size_t>(s)] = {std::sin(1.0 + s), std::cos(0.3 * s * s)};
  X = x;
  fft(X);
  for (int j = 0; j < n; ++j) {
    std::complex<double> d = 0;
    for (int s = 0; s < n; ++s) d += x[static_cast<size_t>(s)] * std::polar(1.0, -2 * M_PI * j * s / n);
    EXPECT_LT(std::abs(X[static_cast<size_t>(j)] - d), 1e-13) << j;
  }
  std::vector<std::complex<double>> six(6);
  EXPECT_THROW(fft(six), std::invalid_argument);
  EXPECT_EQ(next_power_of_two(1), 1);
  EXPECT_EQ(next_power_of_two(17), 32);
  EXPECT_EQ(next_power_of_two(64), 64);
}

}  // namespace
}  // namespace flexcrank::hb
