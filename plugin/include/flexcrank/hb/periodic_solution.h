#pragma once
/// @file
/// A periodic steady state as a truncated real Fourier series.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace flexcrank::hb {

/// x(theta) = c0 + sum_{k=1..H} (a_k sin(k theta) + b_k cos(k theta)),
/// theta = Omega t, per dof.
struct PeriodicSolution {
  int harmonics = 0;
  /// Rows c0, a1, b1, a2, b2, ..., aH, bH; one column per dof [SI].
  Eigen::MatrixXd coefficients;
  std::vector<std::string> names;  ///< column names

  int size() const { return static_cast<int>(coefficients.cols()); }
  /// A_p = sum_k sqrt(a_k^2 + b_k^2) per dof (c0 excluded).
  Eigen::VectorXd amplitude() const;
  /// sqrt(a_k^2 + b_k^2) per harmonic k = 1..H (rows) and dof (columns).
  /// Zero-padded to `rows` harmonics when that is more than H.
  Eigen::MatrixXd harmonic_amplitudes(int rows = 0) const;
  /// x(theta) for every dof.
  Eigen::VectorXd at(double theta) const;
  /// x at the n equally spaced angles 2 pi s / n (row s, one column per
  /// dof): the samples fit_periodic inverts, every sine and cosine taken
  /// from one table of the n angles. n >= 1.
  Eigen::MatrixXd at_samples(int n) const;
  /// Index of a column by name, or -1.
  int find(const std::string& name) const;
};

/// The error measure of every accuracy comparison: the largest difference of
/// per-harmonic amplitudes (every column, every harmonic k >= 1; the shorter
/// series zero-padded), relative to the largest harmonic amplitude of
/// `reference`. The columns must match.
double harmonic_error(const PeriodicSolution& s, const PeriodicSolution& reference);

/// Fourier coefficients (up to H) of equally spaced samples over one period:
/// row s of `samples` is x(2 pi s / n). Exact for band-limited series with
/// n > 2 H. The sines and cosines come from one table of the n angles
/// (sin(k theta_s) = sin(2 pi (k s mod n) / n)): no trigonometry per term.
PeriodicSolution fit_periodic(const Eigen::MatrixXd& samples, int H, std::vector<std::string> names);

}  // namespace flexcrank::hb
