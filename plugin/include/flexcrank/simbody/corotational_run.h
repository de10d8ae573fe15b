#pragma once
/// @file
/// Running the corotational slider-crank revolution after revolution, and
/// what its last revolution shows.
///
/// From the rigid start (CorotationalSliderCrank::initial_state()), CPodes
/// steps in fixed time increments (a revolution at the initial speed over
/// `samples`); a revolution ends where the crank angle passes 2 pi k (linear
/// interpolation between samples, error O(dt^2)), and the revolution's mean
/// speed is 2 pi over its duration. The run stops after `periods`
/// revolutions, or, with `until_settled`, once two successive revolutions'
/// mean speeds differ by at most `tolerance` (relative) — the settled speed
/// of a torque-driven crank. Along the way the energy balance
/// (CorotationalSliderCrank::Work) is checked at every sample.

#include <functional>
#include <string>
#include <vector>

#include "flexcrank/simbody/corotational_slider_crank.h"

namespace flexcrank::simbody {

struct CorotationalRunOptions {
  int periods = 3;             ///< revolutions to run (without until_settled), >= 1
  bool until_settled = false;  ///< run until the mean speed settles (torque-driven)
  int max_periods = 500;       ///< until_settled: give up after this many
  double tolerance = 1e-6;     ///< until_settled: relative change of the mean speed
  double accuracy = 1e-8;      ///< CPodes accuracy (integrators.h)
  int samples = 200;           ///< samples per revolution at the initial speed, >= 2
  double max_cpu_s = 600;      ///< CPU-time cap [s] (process CPU time)
  /// Called after every completed revolution with the revolutions so far
  /// and the most the run will make (periods, or max_periods when
  /// until_settled), e.g. for a progress bar. May be empty.
  std::function<void(int done, int most)> on_revolution;
};

struct CorotationalRun {
  enum class Status {
    ok,
    cpu_limit,    ///< max_cpu_s reached
    non_finite,   ///< NaN or Inf in the state
    stalled,      ///< the crank stopped or turned back (the motor cannot drive the load)
    not_settled,  ///< until_settled: max_periods revolutions without settling
  } status = Status::ok;
  double failure_time = 0;             ///< non_finite, stalled: when [s]
  double failure_speed = 0;            ///< stalled: the crank speed then [rad/s]
  int revolutions = 0;                 ///< completed
  double mean_speed = 0;               ///< of the last revolution [rad/s]
  double previous_mean_speed = 0;      ///< of the one before (NaN if none)
  double energy_balance_residual = 0;  ///< max over the samples [J]
  double gross_work = 0;               ///< max of |drive| + |gas| + |friction| + dissipation [J]
  double cpu_s = 0;
  /// The samples of the last completed revolution (each realized through
  /// Acceleration), in time order.
  std::vector<CorotationalSliderCrank::Sample> last_revolution;
};

/// Runs the mechanism from its initial state. Never throws for a numerical
/// failure: the status says what happened.
/// @throws std::invalid_argument for impossible options.
CorotationalRun run_corotational(const CorotationalSliderCrank& mechanism, const CorotationalRunOptions& options);

/// A transient: from `start` (any state of m, e.g. state_from() of a state
/// file, or m.rest_state(t)) to t_end, a sample every `dt`.
struct TransientOptions {
  double t_end = 0;        ///< > the start's time [s]
  double dt = 0;           ///< sample spacing [s], > 0
  double accuracy = 1e-8;  ///< CPodes accuracy
  double max_cpu_s = 600;  ///< CPU-time cap [s]
};
struct TransientRun {
  CorotationalRun::Status status = CorotationalRun::Status::ok;  ///< ok, cpu_limit, non_finite or stalled
  double failure_time = 0, failure_speed = 0;
  /// Every sample from the start (included) to t_end, realized through
  /// Acceleration.
  std::vector<CorotationalSliderCrank::Sample> history;
  double energy_balance_residual = 0, gross_work = 0;  ///< as in CorotationalRun (from the start)
  double cpu_s = 0;
  SimTK::State final_state;  ///< at the last sample
};
/// Never throws for a numerical failure: the status says what happened.
/// @throws std::invalid_argument for impossible options.
TransientRun run_transient(const CorotationalSliderCrank& m, const SimTK::State& start, const TransientOptions& o);

/// Extremes and means over one revolution's samples.
struct RevolutionSummary {
  double speed_min = 0, speed_max = 0;                                  ///< [rad/s]
  double torque_mean = 0, torque_peak = 0;                              ///< mean, max |.| [N m]
  double reaction_A_max = 0, reaction_B_max = 0, guide_normal_max = 0;  ///< [N]
  double axial_max = 0, shear_max = 0, moment_max = 0;                  ///< |N|, |Q| [N]; |M| [N m]
  double deflection_min = 0, deflection_max = 0;                        ///< midspan, from the chord AB [m]
  double deflection_rigid_min = 0, deflection_rigid_max = 0;            ///< midspan, rigid rod frame [m]
  double D_B_min = 0, D_B_max = 0;                                      ///< slider displacement [m]
  double peak_stress = 0;                                               ///< [Pa]
  double peak_stress_theta = 0;                                         ///< crank angle of the peak (unwrapped) [rad]
  int peak_stress_element = 0;                                          ///< 1-based sub-element
};
/// @throws std::invalid_argument for no samples.
RevolutionSummary summarize_revolution(const std::vector<CorotationalSliderCrank::Sample>& samples);

}  // namespace flexcrank::simbody
