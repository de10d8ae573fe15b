#pragma once
// Landing a run's sample on a coordinate's value, a motor's crank angle,
// between two integrator reports (not installed: shared by the corotational
// slider-crank's run and the planar mechanism's run).

#include <algorithm>
#include <cmath>

#include <Simbody.h>

namespace flexcrank::simbody::internal {

// The time to turn dth > 0 at speed w and acceleration a: the positive
// root of w tau + a tau^2 / 2 = dth; where the quadratic says the joint
// never gets there while turning forwards, 4/3 of dth / w. Infinite when
// it neither turns nor accelerates forwards.
inline double time_to_turn(double w, double a, double dth) {
  const double disc = std::max(w * w + 2 * a * dth, w > 0 ? 0.25 * w * w : 0.0);
  const double den = w + std::sqrt(disc);
  return den > 0 ? 2 * dth / den : INFINITY;
}

// An integrator report kept for the interpolation: time, Y, Y'.
struct Report {
  double t = 0;
  SimTK::Vector y, ydot;
};

// s realized through Acceleration.
inline Report report_of(const SimTK::State& s) {
  return {s.getTime(), s.getY(), s.getYDot()};
}

// Generalized-alpha's steps for hermite_between: its q are cubic Hermite
// from q and u, but its udot is the equations' at its (q, u), where the
// stiff modes it damps leave terms omega^2 times their tiny amplitudes, far
// from the slope of its smooth u; so u and z are the cubic through their
// values at the two steps before `before`, `before` and `now`.
struct EarlierSteps {
  int nq = 0;                    // Y's q part: [0, nq)
  const Report *first, *second;  // the two reports before `before`, oldest first
};

// Lagrange's cubic through (t[k], v[k]), k < 4, at tx.
inline double lagrange4(const double (&t)[4], const double (&v)[4], double tx) {
  double sum = 0;
  for (int a = 0; a < 4; ++a) {
    double w = 1;
    for (int b = 0; b < 4; ++b)
      if (b != a) w *= (tx - t[b]) / (t[a] - t[b]);
    sum += w * v[a];
  }
  return sum;
}

// Whether first, second and before are three reports in order.
inline bool in_order(const Report& first, const Report& second, const Report& before) {
  return first.y.size() > 0 && second.y.size() > 0 && first.t < second.t && second.t < before.t;
}

// The state between `before` and `now` where Y[iq] equals target, by cubic
// Hermite interpolation of every state variable (with `steps`, of the q
// only, EarlierSteps), the place found by 60 bisections, into `out`: a copy
// of `fresh` (a state whose caches are trusted) with that Y and time, for
// the caller to realize. False when the two reports do not bracket target
// from below.
inline bool hermite_between(const Report& before, const SimTK::State& now, int iq, double target,
                            const SimTK::State& fresh, SimTK::State& out, const EarlierSteps* steps = nullptr) {
  const double t0 = before.t, h = now.getTime() - t0;
  const SimTK::Vector &y0 = before.y, &d0 = before.ydot, &y1 = now.getY(), &d1 = now.getYDot();
  auto at = [&](int i, double x) {
    if (steps && i >= steps->nq) {
      const double t[4] = {steps->first->t, steps->second->t, t0, now.getTime()};
      const double v[4] = {steps->first->y[i], steps->second->y[i], y0[i], y1[i]};
      return lagrange4(t, v, t0 + x * h);
    }
    const double x2 = x * x, x3 = x2 * x;
    return (2 * x3 - 3 * x2 + 1) * y0[i] + (x3 - 2 * x2 + x) * h * d0[i] + (-2 * x3 + 3 * x2) * y1[i] +
           (x3 - x2) * h * d1[i];
  };
  if (!(h > 0) || !(at(iq, 0) <= target)) return false;
  double lo = 0, hi = 1;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (at(iq, mid) < target ? lo : hi) = mid;
  }
  const double x = 0.5 * (lo + hi);
  out = fresh;
  SimTK::Vector y(y0.size());
  for (int i = 0; i < y.size(); ++i) y[i] = at(i, x);
  out.updY() = y;
  out.updTime() = t0 + x * h;
  return true;
}

}  // namespace flexcrank::simbody::internal
