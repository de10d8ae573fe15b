#pragma once
// A planar mechanism's steady-state period and its channels (not
// installed): shared by run_planar_steady's periods (planar_run.cpp) and
// its shooting (planar_shooting.cpp).

#include <vector>

#include <Simbody.h>

#include "flexcrank/simbody/planar_mechanism.h"

namespace flexcrank::simbody::internal {

// Per q of the state (by q index): Newton's weight, what a unit of it
// moves (a pin's angle spec().size, a beam node's angle its sub-element,
// a length 1), and whether it is an angle.
struct CoordinateScales {
  std::vector<double> weight;
  std::vector<bool> angle;
};
CoordinateScales coordinate_scales(const PlanarMechanism& m, const SimTK::State& s);

// The steady state's period from s: a period in time from s's time, or a
// turn of its motor from its angle (run_planar_steady). Its o.samples + 1
// samples, the first s, its end in final_state, steady.by_angle and
// steady.period set; the CPU cap counts from cpu0 (process CPU time).
PlanarRun steady_period_from(const PlanarMechanism& m, const PlanarRunOptions& o, const SimTK::State& s, double cpu0);

// The largest change over the channels (run_planar_steady) from `before`
// to `now` (equal sample counts), each relative to its swing over the
// samples of `swings`.
double channel_change(const PlanarMechanism& m, const PlanarRun& before, const PlanarRun& now, const PlanarRun& swings);

// The largest of s's loop residuals [m] (Position stage).
double largest_loop_residual(const PlanarMechanism& m, const SimTK::State& s);

// s as a one-sample run (the channels of one state; s through Acceleration).
PlanarRun state_sample(const PlanarMechanism& m, const SimTK::State& s);

// run_planar_steady by shooting (so.shooting).
PlanarRun planar_shooting(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so,
                          const SimTK::State& s0);

}  // namespace flexcrank::simbody::internal
