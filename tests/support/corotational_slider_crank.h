#pragma once
/// @file
/// The slider-crank rebuilt on the corotational beam: no
/// prescribed rod frame, forces flow both ways. A Simbody system of its own
/// (crank, rod and slider as mobilizers, the slider end as its own
/// constraint), kept among the tests as the reference the product's
/// slider-crank (PlanarSliderCrank, the planar mechanism that `flexcrank
/// corotational` runs) is checked against: the same sample at the same
/// state, the same motion from the same start (integrate_to).
///
/// - Crank: a Pin on Ground at O carrying the flywheel inertia J about Z;
///   either at a prescribed constant speed (Motion::Steady) or driven by a
///   motor torque T(w) = T_stall (1 - w / w_free) (linear torque-speed law),
///   so the speed fluctuates as the rod and the slider load it.
/// - Rod: a CorotationalBeam of `elements` elements (of either kind), node 0
///   pinned to the crank at A = (r, 0) in the crank frame.
/// - Slider end B: the last node is kept on the X axis (PointInPlane); with a
///   slider mass M4 > 0 a slider body on a Slider mobilizer along X follows
///   it (a second PointInPlane: same x).
/// - Piston load on the slider: a gas force F(theta), periodic in the crank
///   angle, linear between the points of a table, pushing the piston towards
///   the crank (along -X) when positive; Coulomb friction
///   -mu |N| tanh(v / v_s) along X, N the guide's normal force (from the
///   y-forces on node B and the slider, which has no y-acceleration on its
///   line); gravity along -Y when on.
///
/// Outputs (sample()): crank angle and speed, the crank torque (the motor's,
/// or the prescribed motion's), the pin reactions at A (crank on rod) and B
/// (guide and slider on rod), the guide's normal force, N, Q and M along the
/// rod's sub-elements, the midspan deflection relative to the chord AB, and
/// the peak normal stress |N| / A + |M| c / I (c = h / 2 of the
/// rectangle with this A and I: h = sqrt(12 I / A)).

#include <functional>
#include <memory>
#include <vector>

#include <Simbody.h>
#include <Eigen/Core>

#include "flexcrank/fe/beam_section.h"
#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/simbody/corotational_beam.h"
#include "flexcrank/simbody/flexible_slider_crank.h"
#include "flexcrank/simbody/slider_crank_sample.h"

namespace flexcrank::simbody {

struct CorotationalSliderCrankOptions {
  double r = 0, L = 0;  ///< crank and rod length [m]
  int elements = 4;
  /// The rod's element (fe/corotational_element.h): 3-node with
  /// Gauss-Lobatto masses (2 elements + 1 node bodies), or 2-node lumped.
  fe::CorotationalElementKind element = fe::CorotationalElementKind::three_node_lobatto;
  double rayleigh_beta = 0;     ///< [s] (damps the natural deformation rates)
  double rayleigh_alpha = 0;    ///< [1/s] (damps the node velocities relative to the chord AB)
  bool torque_driven = false;   ///< false: prescribed speed Omega
  double Omega = 100;           ///< prescribed speed, or the initial speed [rad/s]
  double flywheel_inertia = 0;  ///< J [kg m^2] (> 0 when torque-driven)
  double stall_torque = 0;      ///< T_stall [N m]
  double free_speed = 0;        ///< w_free [rad/s] (> 0 when torque-driven)
  double slider_mass = 0;       ///< M4 [kg]
  /// Gas force table (theta [rad] in [0, 2 pi), ascending; F [N]); empty:
  /// none. Periodic, linear in between.
  std::vector<double> gas_theta, gas_force;
  double friction = 0;           ///< Coulomb coefficient mu >= 0
  double friction_speed = 1e-3;  ///< v_s [m/s] of the tanh regularisation
  bool gravity = false;
  double g = 9.80665;  ///< [m/s^2], along -Y
};

/// The options a model file's spec gives: rod and its damping, drive
/// (prescribed speed or its motor), slider mass, piston load (its table in
/// radians), gravity. Its mass model, modal reduction and end condition
/// have no counterpart here (the caller decides what to do about them).
CorotationalSliderCrankOptions corotational_options(const model::MechanismSpec& spec);

class CorotationalSliderCrank final : public FlexibleSliderCrank {
 public:
  /// @throws std::invalid_argument for impossible options.
  CorotationalSliderCrank(const fe::BeamSection& section, const CorotationalSliderCrankOptions& options);
  /// Its forces hold a reference to it: neither copyable nor movable
  /// (FlexibleSliderCrank).

  const SimTK::MultibodySystem& system() const override { return system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const override { return matter_; }
  const CorotationalBeam& rod() const override { return *rod_; }
  const SimTK::MobilizedBody& crank() const override { return matter_.getMobilizedBody(crank_); }
  const SimTK::MobilizedBody* slider() const override {
    return has_slider_body() ? &matter_.getMobilizedBody(slider_) : nullptr;
  }
  double slider_origin() const override { return 0; }  ///< its q is B's x
  bool has_slider_body() const { return slider_.isValid(); }
  /// The slider (a Slider mobilizer along X, q = x of B [m]).
  /// @throws std::logic_error without one (slider_mass 0: node B carries
  /// the piston load).
  const SimTK::MobilizedBody& slider_body() const;
  const CorotationalSliderCrankOptions& options() const { return o_; }

  /// The rigid mechanism at crank angle 0 and speed Omega, undeformed,
  /// exactly on the constraints (realized through Velocity): rest_state(0).
  SimTK::State initial_state() const override;
  /// The same at time t: crank angle Omega t and speed Omega, the rod along
  /// its rigid position (angle -phi, sin phi = lambda sin theta) turning at
  /// -phi', every node on it undeformed and moving rigidly, the slider at
  /// x_B = r cos theta + L cos phi with its rigid speed. Then set node states
  /// (CorotationalBeam::set_node_state) for a deformed start.
  SimTK::State rest_state(double t) const;

  /// Gas force F(theta) [N] (periodic table; 0 without one).
  double gas_force(double theta) const;
  /// The guide's normal force on node B and the slider, +Y [N] (s through
  /// Velocity).
  double normal_force(const SimTK::State& s) const;
  /// Motor torque at crank speed w (torque-driven), else 0.
  double motor_torque(double w) const;

  /// The slider-crank's outputs (slider_crank_sample.h): everything above at a state realized through Acceleration.
  Sample sample(const SimTK::State& s) const override;

  /// Kinetic + strain + gravity energy [J] (s through Velocity).
  double mechanical_energy(const SimTK::State& s) const override;
  /// work()'s drive + gas + friction - dissipation.
  double net_work(const SimTK::State& s) const override;
  /// powers()' |drive| + |gas| + |friction| + dissipation.
  double gross_power(const SimTK::State& s) const override;
  /// Power into the mechanism from the motor or the prescribed motion,
  /// the gas force and the friction, and the beam's dissipation [W]
  /// (s through Acceleration).
  struct Powers {
    double drive, gas, friction, dissipation;
  };
  Powers powers(const SimTK::State& s) const;
  /// The same integrated since the initial state (z states, integrated
  /// with the motion): drive, gas and friction work, dissipated energy [J].
  /// Energy balance: mechanical_energy(t) - mechanical_energy(0)
  /// = drive + gas + friction - dissipation.
  struct Work {
    double drive, gas, friction, dissipation;
  };
  Work work(const SimTK::State& s) const;

 private:
  CorotationalSliderCrankOptions o_;
  fe::BeamSection section_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::MobilizedBodyIndex crank_, slider_;
  std::unique_ptr<CorotationalBeam> rod_;
  double prescribed_torque(const SimTK::State& s) const;  ///< through Acceleration
  RodOutputs rod_outputs() const;                         ///< the crank radius, gravity and slider mass
  /// The body the piston load acts on: the slider, or node B without one.
  const SimTK::MobilizedBody& piston() const;
  SimTK::ZIndex ledger_;  ///< first of the 4 work z states
};

/// CPodes (integrators.h, at `accuracy`) on sys from `start` through each
/// of `times` (increasing, none before the start; Simbody's TimeStepper,
/// its reports interpolated), calling visit with the state there realized
/// through Acceleration. A plain loop of its own, which shares no stepping,
/// landing or checks with the product's runs.
void visit_times(const SimTK::MultibodySystem& sys, const SimTK::State& start, const std::vector<double>& times,
                 double accuracy, const std::function<void(const SimTK::State&)>& visit);
/// The same on a slider-crank, its states kept (each realized through
/// Acceleration): the reference's own integration.
std::vector<SimTK::State> integrate_to(const FlexibleSliderCrank& m, const SimTK::State& start,
                                       const std::vector<double>& times, double accuracy);

}  // namespace flexcrank::simbody
