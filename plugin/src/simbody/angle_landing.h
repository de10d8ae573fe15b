#pragma once
// Landing a run's sample on a coordinate's value, a motor's crank angle,
// between two integrator reports (not installed: internal::Stepping's,
// stepping.h, which every run steps with).

#include <algorithm>
#include <cmath>
#include <utility>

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

// generalized-alpha's step towards a sample dth > 0 ahead in angle, at
// speed w and acceleration a, planned where it starts: `steps` equal steps
// (the run's steps per sample interval) across the time to turn dth and
// kAlphaLandingMargin of it more, taken until the angle passes the sample,
// which is interpolated between the last two (more of them if the plan
// falls short, fewer if it overshoots: far from the steady state only). The
// steps then keep their places in the angle turn after turn and a period
// is a smooth function of its start; steps of a fixed length shift
// against the angle from turn to turn as the speed does, and so does their
// discretization error (measured on the bundled compressor: the change
// between turns stopped at 8e-6 of a channel's swing at 800 steps a turn,
// above a steady state's tolerance), as does a step count per interval
// rounded from the span (4 or 5 there). 0 when dth is within a quarter of
// a step of the sample (the caller takes a whole step of h_max rather than
// a sliver).
inline constexpr double kAlphaLandingMargin = 1e-4;
inline double alpha_landing_step(double w, double a, double dth, int steps, double h_max) {
  if (!(dth > 0.25 * h_max * w)) return 0;
  return time_to_turn(w, a, dth * (1 + kAlphaLandingMargin)) / steps;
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

// The integrator's reports before its present one, for hermite_between:
// the last (`before`) and, kept for generalized-alpha, the two before it.
struct ReportTrail {
  Report before;
  Report earlier[2];  // oldest first

  // s (through Acceleration) becomes `before`; with keep_earlier the
  // older ones move back when s is later.
  void push(const SimTK::State& s, bool keep_earlier) {
    if (keep_earlier && before.t < s.getTime()) {
      earlier[0] = std::move(earlier[1]);
      earlier[1] = std::move(before);
    }
    before = report_of(s);
  }
  // Whether the two earlier reports and `before` are three in order.
  bool in_order() const {
    return earlier[0].y.size() > 0 && earlier[1].y.size() > 0 && earlier[0].t < earlier[1].t && earlier[1].t < before.t;
  }
};

// The state between trail.before and `now` where Y[iq] equals target, by
// cubic Hermite interpolation of every state variable, the place found by
// 60 bisections, into `out`: a copy of `fresh` (a state whose caches are
// trusted) with that Y and time, for the caller to realize. False when the
// two reports do not bracket target from below.
//
// With `smooth_speeds` (generalized-alpha's steps) and three reports in the
// trail, only the q are cubic Hermite from q and u: the method's udot is
// the equations' at its (q, u), where the stiff modes it damps leave terms
// omega^2 times their tiny amplitudes, far from the slope of its smooth u;
// so u and z are the cubic through their values at the trail's three
// steps and `now`.
inline bool hermite_between(const ReportTrail& trail, const SimTK::State& now, int iq, double target,
                            const SimTK::State& fresh, SimTK::State& out, bool smooth_speeds) {
  const Report& before = trail.before;
  const double t0 = before.t, h = now.getTime() - t0;
  const SimTK::Vector &y0 = before.y, &d0 = before.ydot, &y1 = now.getY(), &d1 = now.getYDot();
  const int cubic_end = smooth_speeds && trail.in_order() ? now.getNQ() : y0.size();
  auto at = [&](int i, double x) {
    if (i >= cubic_end) {
      const Report &a = trail.earlier[0], &b = trail.earlier[1];
      const double t[4] = {a.t, b.t, t0, now.getTime()};
      const double v[4] = {a.y[i], b.y[i], y0[i], y1[i]};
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
