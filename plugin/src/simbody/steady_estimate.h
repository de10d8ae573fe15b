#pragma once
// The steady-state error estimate from the changes between successive
// periods (not installed: shared by the corotational slider-crank's run and
// the planar mechanism's, through PeriodChanges). Transients decay like mu^k; mu is taken from the
// observed contraction of the changes d_k, so the distance left is about
// d mu / (1 - mu).

#include <algorithm>
#include <cmath>
#include <vector>

namespace flexcrank::simbody::internal {

// The slowest decay the changes show: the largest of (d_n / d_(n-w))^(1/w)
// over windows w = 1, 2, 4, ... (two close modes beat, so one ratio can
// hide a slow decay; a window that shows none, a ratio >= 1, means the
// changes have stopped falling).
inline double observed_contraction(const std::vector<double>& d) {
  const size_t n = d.size();
  double mu = 0;
  for (size_t w = 1; w < n; w *= 2) {
    mu = std::max(mu, std::pow(d[n - 1] / d[n - 1 - w], 1.0 / static_cast<double>(w)));
  }
  return mu;
}

// The distance left to the steady state, d mu / (1 - mu); Inf when the
// changes do not fall.
inline double steady_error_estimate(double d, double mu) {
  return mu < 1 ? d * mu / (1 - mu) : INFINITY;
}

// Periods over which the changes must fall (they do by mu^16, 0.5 even at
// mu = 0.96) before a run counts as stalled at the integrator's floor.
constexpr size_t kStallWindow = 16;

// Whether the changes stopped falling over the last kStallWindow periods.
inline bool stalled(const std::vector<double>& d) {
  const size_t n = d.size();
  return n > kStallWindow && !(d[n - 1] < d[n - 1 - kStallWindow]);
}

// The changes between a run's successive periods and what they say of its
// steady state, one home for both runs' period-after-period loops.
class PeriodChanges {
 public:
  /// known_mu: a multiplier known beforehand (a monodromy's), NaN to take
  /// the changes' observed contraction.
  explicit PeriodChanges(double known_mu = NAN) : known_(known_mu) {}
  /// Adds the change of a period from the one before.
  void add(double d) { d_.push_back(d); }
  size_t size() const { return d_.size(); }
  /// The last change (NaN before the first).
  double change() const { return d_.empty() ? NAN : d_.back(); }
  /// The known multiplier, or the observed contraction (NaN before two
  /// changes).
  double multiplier() const {
    if (std::isfinite(known_)) return known_;
    return d_.size() >= 2 ? observed_contraction(d_) : NAN;
  }
  /// The distance left after the last change (steady_error_estimate); Inf
  /// while the multiplier is unknown.
  double estimate() const {
    const double mu = multiplier();
    return d_.empty() || !std::isfinite(mu) ? INFINITY : steady_error_estimate(d_.back(), mu);
  }
  /// Whether the changes stopped falling (internal::stalled).
  bool stalled() const { return internal::stalled(d_); }

 private:
  double known_;
  std::vector<double> d_;
};

}  // namespace flexcrank::simbody::internal
