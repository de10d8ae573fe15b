#pragma once
/// @file
/// The periodic steady state and transients of the flexible slider-crank
/// that `flexcrank corotational` runs (PlanarSliderCrank: the planar
/// mechanism of the slider-crank's joints, seen as a FlexibleSliderCrank).
/// Every integration is the planar mechanism's own (planar_mechanism.h),
/// measured and checked by the rod.
///
/// Samples by crank angle: every revolution k carries exactly `samples`
/// samples S, at theta = 2 pi (k + j / S), j = 0 .. S - 1 (the next
/// revolution's j = 0 closes it). At prescribed speed theta = Omega t, so
/// the integrator stops at those times; a torque-driven crank's angle is a
/// state: each target is approached by a quadratic prediction from the
/// crank's speed and acceleration, and an overshoot is undone by cubic
/// Hermite interpolation of the whole state between the integrator's last
/// two reports (the overshoot is ~1e-9 of a sample spacing). Generalized-
/// alpha keeps its whole steps and interpolates between the two that
/// bracket the target (the planar mechanism's landing, by the crank's
/// joint angle).
///
/// Two ways to the steady state (CorotationalRunOptions::steady):
/// - revolutions: from the rigid start, revolution after revolution: the
///   planar mechanism's steady state (run_planar_steady), its periods the
///   crank's turns, its change this measure (PlanarSteadyOptions::
///   by_measure). The per-revolution Fourier coefficients of every node's
///   displacement (u, v) in the rigid rod frame (and of the crank speed when
///   torque-driven, relative to the mean speed) change by d from one
///   revolution to the next; transients decay like mu^k, mu taken from the
///   observed contraction of successive differences (the larger of the
///   last two ratios d_k / d_(k-1)), so the distance left is about
///   d mu / (1 - mu): the steady-state error estimate.
/// - shooting: Newton on the periodicity of the independent coordinates
///   (FlexibleSliderCrank::independent_state) on the section theta =
///   0 mod 2 pi, for either drive (torque-driven: the crank speed is one of
///   them and the period is whatever the revolution takes; the section is
///   the phase condition). The monodromy comes from Simbody's integration
///   by differences (one revolution per coordinate, perturbations the size
///   of the first revolution's response; under generalized-alpha these
///   revolutions, and one more from the unperturbed start, iterate Newton
///   to 1e-3 of its tolerance instead of taking its fixed iterations,
///   whose error a difference quotient would see), once at the rigid
///   start; later
///   Newton steps reuse it (chord iterations: the beam is geometrically
///   nonlinear but its strains are small). The error estimate is the size
///   of the last correction relative to the coordinates' size; mu is the
///   monodromy's largest eigenvalue modulus. Every Newton step restarts the
///   integrator, and a restart's own error (measured ~1e-4 of the
///   deformation at accuracy 1e-8 on a lightly damped rod, ~1e-6 on a
///   heavily damped one) bounds what the corrections can reach: once they
///   stop shrinking (or after max_newton), revolutions from the last
///   iterate, in one continued integration, take it the rest of the way,
///   with the estimate d mu / (1 - mu) and the monodromy's mu (polished).
///
/// Every sample is checked (a node further than L from its rigid place:
/// diverged; the crank stopped: stalled; NaN or Inf: non_finite), the
/// energy balance is kept over the samples (PlanarRunOptions::every_step
/// false), and generalized-alpha's Jacobian keeps the rod's node blocks
/// (prescribed crank), its weights and Newton tolerance the planar
/// mechanism's (relative to its size). A change at most 100 times the
/// accuracy is taken as the distance itself (the integrator's own error,
/// where the observed contraction is noise). Shooting's revolutions are one
/// planar period each, its polishing revolutions the planar steady state
/// with the monodromy's mu (PlanarSteadyOptions::known_multiplier); its
/// Newton is the one above, on the rod's independent coordinates: the
/// planar mechanism's own shooting perturbs every coordinate and speed of
/// the system, the loop's dependent ones included, and takes the monodromy
/// again at the end (under generalized-alpha at 16 elements 196 s against
/// this one's 43 s, measured). Transients (run_transient) are the planar run's
/// (run_planar_mechanism) to t_end, with the same checks.
///
/// The same slider-crank as a Simbody system of its own (crank, rod and
/// slider as mobilizers with the slider end's constraint) is kept among the
/// tests as the reference this one is checked against.
///
/// Integrator warnings that CPodes prints on stderr are captured (Simbody
/// has no hook for them) and counted, never shown.

#include <functional>
#include <string>
#include <vector>

#include "flexcrank/simbody/flexible_slider_crank.h"
#include "flexcrank/simbody/generalized_alpha.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/planar_slider_crank.h"

namespace flexcrank::simbody {

enum class CorotationalSteady { revolutions, shooting };
const char* to_string(CorotationalSteady m);

/// The time integrator: CPodes (BDF, Newton, error-controlled by
/// `accuracy`; SimTK::CPodes driven with flexcrank's error weights),
/// generalized-alpha (generalized_alpha.h: fixed equal steps, second order,
/// a Newton matrix reused across steps) or Radau IIA (radau_iia.h: fixed
/// equal steps, fifth order, a Newton matrix per step of the revolution).
enum class CorotationalIntegrator { cpodes, generalized_alpha, radau };
const char* to_string(CorotationalIntegrator m);
/// Whether m takes fixed steps (AlphaStepping's settings).
bool is_fixed_step(CorotationalIntegrator m);
/// The integrator and the fixed-step methods' settings (AlphaStepping): its
/// period is a revolution at the speed Omega (torque-driven, at the initial
/// speed), and Newton's tolerance is relative to the rod length L.
struct CorotationalIntegration : AlphaStepping {
  CorotationalIntegrator method = CorotationalIntegrator::cpodes;
};

struct CorotationalRunOptions {
  CorotationalSteady steady = CorotationalSteady::revolutions;
  /// revolutions: > 0 exactly this many (the estimate is reported, not
  /// required); 0: until steady_error_estimate <= tolerance.
  int periods = 0;
  int max_periods = 500;    ///< cap on the revolutions integrated (either method)
  double tolerance = 1e-6;  ///< steady-state error estimate to reach (relative)
  int max_newton = 8;       ///< shooting: Newton corrections at most
  /// CPodes accuracy. CPodes measures it on the raw state, each component
  /// against the largest value it has had (docs/model.md, "Accuracy"),
  /// whose node positions are ~L while the deformation is ~1e-3 L: the
  /// change between revolutions stops falling at 9.7e-7 (1e-8), 7.0e-8
  /// (1e-9), 2.1e-8 (1e-10), measured on the compressor.
  double accuracy = 1e-10;
  CorotationalIntegration integration;  ///< CPodes (default) or generalized-alpha
  int samples = 200;                    ///< S samples per revolution, >= 4
  double max_cpu_s = 600;               ///< CPU-time cap [s] (process CPU time)
  /// Called after every integrated revolution with the revolutions so far
  /// and the most the run will make, e.g. for a progress bar. May be empty.
  std::function<void(int done, int most)> on_revolution;
};

struct CorotationalRun {
  enum class Status {
    ok,
    cpu_limit,          ///< max_cpu_s reached
    non_finite,         ///< NaN or Inf in the state
    diverged,           ///< a node left its rigid place by more than the rod's length
    stalled,            ///< the crank stopped or turned back (the motor cannot drive the load)
    not_converged,      ///< the tolerance not met within max_periods / max_newton
    integrator_failed,  ///< CPodes gave up
    singular,           ///< shooting: I - monodromy singular
    lost_freedom,       ///< the loop's Jacobian became singular (PlanarRunFailure)
    friction_locked,    ///< no guide normal force consistent with its friction
  } status = Status::ok;
  std::string message;       ///< one line for every status but ok
  double failure_time = 0;   ///< when the run stopped [s]
  double failure_speed = 0;  ///< stalled: the crank speed then [rad/s]
  CorotationalSteady method = CorotationalSteady::revolutions;
  int revolutions = 0;               ///< integrated (shooting: all of its revolutions)
  int newton_iterations = 0;         ///< shooting
  bool polished = false;             ///< shooting: finished by revolutions from its last iterate
  double mean_speed = 0;             ///< of the reported revolution: 2 pi / its duration [rad/s]
  double difference = 0;             ///< revolutions: d of the last two; shooting: the last correction
  double floquet_multiplier = 0;     ///< mu (NaN before two differences)
  std::string multiplier_source;     ///< "observed contraction" or "monodromy"
  double steady_error_estimate = 0;  ///< see the file comment (Inf when unknown)
  /// Energy balance over the reported revolution: the largest
  /// |E(t) - E(t0) - (W(t) - W(t0))| [J] (W = drive + gas + friction -
  /// dissipation, integrated with the motion), and the gross work, the
  /// integral of |drive| + |gas| + |friction| + dissipation power over it
  /// (trapezoidal over the samples) [J].
  double energy_balance_residual = 0, gross_work = 0;
  double cpu_s = 0;
  IntegratorStats stats;
  /// The reported revolution's samples (realized through Acceleration),
  /// exactly `samples` of them at theta = 2 pi (k + j / S).
  std::vector<FlexibleSliderCrank::Sample> last_revolution;
};

/// Runs the mechanism to its steady state. Never throws for a numerical
/// failure: the status and message say what happened.
/// @throws std::invalid_argument for impossible options.
CorotationalRun run_corotational(const PlanarSliderCrank& mechanism, const CorotationalRunOptions& options);

/// d between two revolutions sampled at the same crank angles: the largest
/// change of the Fourier coefficients (mean, cos, sin up to (S - 1) / 2) of
/// every node's (u, v), relative to the largest of a's; with_speed: also
/// of the crank speed, relative to a's mean speed.
/// @throws std::invalid_argument for different or empty sample sets.
double revolution_difference(const std::vector<FlexibleSliderCrank::Sample>& a,
                             const std::vector<FlexibleSliderCrank::Sample>& b, bool with_speed);

/// A transient: from `start` (any state of m, e.g. state_from() of a state
/// file, or m.initial_state()) to t_end, its samples equally spaced, at
/// most `dt` apart, the last at t_end.
struct TransientOptions {
  double t_end = 0;                     ///< > the start's time [s]
  double dt = 0;                        ///< sample spacing [s], > 0
  double accuracy = 1e-10;              ///< CPodes accuracy (as CorotationalRunOptions)
  CorotationalIntegration integration;  ///< as CorotationalRunOptions
  double max_cpu_s = 600;               ///< CPU-time cap [s]
};
struct TransientRun {
  CorotationalRun::Status status = CorotationalRun::Status::ok;  ///< ok, or a failure as for revolutions
  std::string message;                                           ///< one line for every status but ok
  double failure_time = 0, failure_speed = 0;
  /// Every sample from the start (included) to t_end, realized through
  /// Acceleration.
  std::vector<FlexibleSliderCrank::Sample> history;
  double energy_balance_residual = 0, gross_work = 0;  ///< as in CorotationalRun, from the start
  double cpu_s = 0;
  IntegratorStats stats;
  SimTK::State final_state;  ///< at the last sample
};
/// Never throws for a numerical failure: the status says what happened.
/// @throws std::invalid_argument for impossible options.
TransientRun run_transient(const PlanarSliderCrank& m, const SimTK::State& start, const TransientOptions& o);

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
  double peak_strain = 0;                                               ///< |N| / (E A) + |M| c / (E I)
  double peak_stress_theta = 0;                                         ///< crank angle of the peak (unwrapped) [rad]
  int peak_stress_element = 0;                                          ///< 1-based sub-element
};
/// @throws std::invalid_argument for no samples.
RevolutionSummary summarize_revolution(const std::vector<FlexibleSliderCrank::Sample>& samples);

}  // namespace flexcrank::simbody
