#pragma once
/// @file
/// Discrete Fourier transforms of real periodic samples.

#include <complex>
#include <vector>

namespace flexcrank::hb {

/// In-place radix-2 FFT, forward sign exp(-2 pi i j s / n).
/// @throws std::invalid_argument unless the size is a power of two.
void fft(std::vector<std::complex<double>>& data);

/// Complex Fourier coefficients c_j, j = 0..J, of real samples f(2 pi s / n),
/// s = 0..n-1, so that f(theta) = c_0 + sum_j 2 Re(c_j e^{i j theta}).
/// n must be a power of two and > 2 J (no aliasing onto j <= J for a
/// band-limited f).
std::vector<std::complex<double>> real_harmonics(const std::vector<double>& samples, int J);

/// Smallest power of two >= n.
int next_power_of_two(int n);

}  // namespace flexcrank::hb
