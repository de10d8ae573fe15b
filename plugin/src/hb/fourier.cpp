#include "flexcrank/hb/fourier.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace flexcrank::hb {

int next_power_of_two(int n) {
  int p = 1;
  while (p < n) p *= 2;
  return p;
}

void fft(std::vector<std::complex<double>>& a) {
  const size_t n = a.size();
  if (n == 0 || (n & (n - 1)) != 0) {
    throw std::invalid_argument("fft: size must be a power of two, got " + std::to_string(n));
  }
  for (size_t i = 1, j = 0; i < n; ++i) {  // bit reversal
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * M_PI / static_cast<double>(len);
    for (size_t i = 0; i < n; i += len) {
      for (size_t k = 0; k < len / 2; ++k) {
        // Twiddles computed directly (not by recurrence) for full accuracy.
        const std::complex<double> w(std::cos(ang * static_cast<double>(k)), std::sin(ang * static_cast<double>(k)));
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
      }
    }
  }
}

std::vector<std::complex<double>> real_harmonics(const std::vector<double>& samples, int J) {
  const int n = static_cast<int>(samples.size());
  if (2 * J >= n) {
    throw std::invalid_argument("real_harmonics: need more than 2 J samples");
  }
  std::vector<std::complex<double>> a(samples.begin(), samples.end());
  fft(a);
  std::vector<std::complex<double>> c(static_cast<size_t>(J) + 1);
  for (int j = 0; j <= J; ++j) c[static_cast<size_t>(j)] = a[static_cast<size_t>(j)] / double(n);
  c[0] = c[0].real();
  return c;
}

}  // namespace flexcrank::hb
