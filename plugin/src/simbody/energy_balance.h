#pragma once
// The energy balance of a run from a first state on (not installed: shared
// by the corotational slider-crank's run and the planar mechanism's): the
// largest residual of E(t) - E(t0) = W(t) - W(t0), with E the mechanical
// energy and W the net work of the ledger (work in minus what is
// dissipated), and the gross work, the integral of the powers' magnitudes
// (trapezoidal over the states added). Plain numbers: each path says what
// E, W and the gross power are.

#include <algorithm>
#include <cmath>

namespace flexcrank::simbody::internal {

class EnergyBalance {
 public:
  EnergyBalance(double t0, double E0, double W0, double gross_power0) : E0_(E0), W0_(W0), t_(t0), p_(gross_power0) {}
  void add(double t, double E, double W, double gross_power) {
    residual_ = std::max(residual_, std::abs(E - E0_ - (W - W0_)));
    gross_ += 0.5 * (gross_power + p_) * (t - t_);
    t_ = t;
    p_ = gross_power;
  }
  double residual() const { return residual_; }
  double gross() const { return gross_; }

 private:
  double E0_, W0_, t_, p_, residual_ = 0, gross_ = 0;
};

}  // namespace flexcrank::simbody::internal
