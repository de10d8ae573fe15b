#pragma once
/// @file
/// A slider-crank with a flexible rod as the corotational runs
/// (corotational_run.h) see it, whichever Simbody system models it:
/// - the crank, a Pin on Ground at the origin O about +Z whose coordinate
///   is the crank angle theta, prescribed at the speed Omega or driven by a
///   torque from the initial speed Omega;
/// - the rod, a CorotationalBeam of length L whose node 0 is pinned to the
///   crank at A = (r, 0) in the crank frame and whose last node B stays on
///   the X axis;
/// - a slider body on a Slider along X that follows B, or none.
///
/// PlanarSliderCrank implements it (a planar mechanism of
/// model::planar_slider_crank's joints, the path every mechanism file
/// takes, and what the runs of corotational_run.h take); the tests keep a
/// second implementation, the same slider-crank as a Simbody system of its
/// own, as the reference it is checked against. This class gives both the
/// rod's independent coordinates in its rigid frame and their inverse.

#include <Simbody.h>
#include <Eigen/Core>

#include "flexcrank/simbody/corotational_beam.h"
#include "flexcrank/simbody/slider_crank_sample.h"

namespace flexcrank::simbody {

class FlexibleSliderCrank {
 public:
  using Sample = SliderCrankSample;
  /// The crank radius r and rod length L [m], and the drive: a prescribed
  /// speed Omega, or a torque-driven crank that starts at Omega [rad/s].
  struct Nominal {
    double r = 0, L = 0, Omega = 0;
    bool torque_driven = false;
  };

  virtual ~FlexibleSliderCrank() = default;
  FlexibleSliderCrank(const FlexibleSliderCrank&) = delete;
  FlexibleSliderCrank& operator=(const FlexibleSliderCrank&) = delete;

  virtual const SimTK::MultibodySystem& system() const = 0;
  virtual const SimTK::SimbodyMatterSubsystem& matter() const = 0;
  virtual const CorotationalBeam& rod() const = 0;
  /// The crank's Pin: its q is theta, its u the crank speed.
  virtual const SimTK::MobilizedBody& crank() const = 0;
  /// The slider body (a Slider along X whose q is B's x - slider_origin()),
  /// or nullptr without one.
  virtual const SimTK::MobilizedBody* slider() const = 0;
  virtual double slider_origin() const = 0;
  const Nominal& nominal() const { return nominal_; }

  /// The rigid mechanism at theta = 0 turning at Omega, undeformed,
  /// exactly on the constraints, its energy ledger at zero (realized
  /// through Velocity). By default state_at(0, z) of the rigid z.
  virtual SimTK::State initial_state() const;

  /// The state's independent coordinates (s through Velocity): in the
  /// rigid rod frame at its crank angle (origin A, axis towards the rigid
  /// B), per node the displacement (u, v) from its rigid place and the
  /// rotation delta of its tangent, then the rates of all of them (as seen
  /// in that turning frame), and for a torque-driven crank its speed last.
  /// The constraints fix node 0's (u, v) (pinned at A) and node B's v
  /// (v_B = u_B tan phi on the slider axis): these are left out, so the
  /// size is 2 (3 nodes - 3) (+ 1), and state_at() is its inverse.
  Eigen::VectorXd independent_state(const SimTK::State& s) const;
  int independent_size() const;
  /// The state at crank angle theta (time theta / Omega) whose independent
  /// coordinates are z (the slider body, if any, follows B), its energy
  /// ledger at zero, realized through Velocity.
  /// @throws std::invalid_argument for a wrong size.
  SimTK::State state_at(double theta, const Eigen::VectorXd& z) const;

  /// The slider-crank's outputs (slider_crank_sample.h) at a state
  /// realized through Acceleration.
  virtual Sample sample(const SimTK::State& s) const = 0;
  /// Kinetic + strain + gravity's potential energy [J] (s through Velocity).
  virtual double mechanical_energy(const SimTK::State& s) const = 0;
  /// The work done on the mechanism since its ledger's zero: the drive's
  /// and the piston loads' (gas, friction) less what the rod dissipates [J].
  /// Energy balance: mechanical_energy(t) - mechanical_energy(0) = net_work(t).
  virtual double net_work(const SimTK::State& s) const = 0;
  /// The powers' magnitudes summed: |drive| + |gas| + |friction| + the
  /// rod's dissipation [W] (s through Acceleration).
  virtual double gross_power(const SimTK::State& s) const = 0;

 protected:
  FlexibleSliderCrank() = default;
  Nominal nominal_;

 private:
  /// The rigid rod frame at crank angle theta and speed w: A, its velocity,
  /// the frame's angle -phi and rate.
  struct RigidFrame {
    SimTK::Vec2 A, A_dot;
    double angle, rate, phi;
  };
  RigidFrame rigid_frame(double theta, double w) const;
};

}  // namespace flexcrank::simbody
