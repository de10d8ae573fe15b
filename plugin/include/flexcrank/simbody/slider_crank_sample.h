#pragma once
/// @file
/// What the flexible slider-crank reports at an instant, from a system that
/// models it (flexible_slider_crank.h): the planar mechanism of
/// model::planar_slider_crank's joints (PlanarSliderCrank::sample), and the
/// tests' reference system of its own. At the same state
/// (model::slider_crank_state maps one's state onto the other's) both give
/// the same numbers to rounding.

#include <vector>

#include <Simbody.h>

#include "flexcrank/fe/beam_section.h"
#include "flexcrank/simbody/corotational_beam.h"

namespace flexcrank::simbody {

struct SliderCrankSample {
  double t, theta, omega;                                ///< crank angle (unwrapped) and speed
  double crank_torque;                                   ///< motor or prescribed-motion torque [N m]
  SimTK::Vec2 reaction_A;                                ///< crank's force on the rod at A (Ground) [N]
  SimTK::Vec2 reaction_B;                                ///< guide's and slider's force on the rod at B [N]
  double normal_force;                                   ///< guide's normal force N (+Y on the piston) [N]
  double slider_x, slider_v;                             ///< B along X [m], [m/s]
  std::vector<CorotationalBeam::Resultants> resultants;  ///< per sub-element, from A
  double midspan_deflection;                             ///< at L / 2 from the chord AB, to its left [m]
  /// In the rigid rod frame (origin A, e_i = (cos phi, -sin phi) towards
  /// the rigid B, e_j = (sin phi, cos phi); sin phi = lambda sin theta of
  /// the crank angle): the midspan point's v [m], each node's (u, v)
  /// displacement from its rigid place [m], summed from the chords so
  /// that no two rod-length numbers are subtracted.
  double midspan_deflection_rigid;
  std::vector<SimTK::Vec2> node_displacement;
  double rod_angle;  ///< of the chord AB in Ground [rad]
  /// Slider displacement from its rigid position, x_B - (r cos theta + L
  /// cos phi): the X component of B's (u, v) above [m].
  double D_B;
  double peak_stress;  ///< max over the rod's sub-element ends [Pa]
  double peak_strain;  ///< the same for |N| / (E A) + |M| c / (E I)
  int peak_element;    ///< where (1-based sub-element)
};

/// What the rod gives of `sample` at s (realized through Acceleration),
/// at its crank angle sample.theta: the reactions at its ends from Newton
/// on the end nodes (R = m a - the beam's force - m g), the guide's normal
/// force (balancing every other force across the guide on node B and the
/// slider body of mass slider_mass, neither accelerating across it), B's x
/// and speed, the resultants and midspan deflection, the rigid-frame fields
/// and the peak stress in `section`. r is the crank's radius, gravity the
/// acceleration vector in the plane (zero without gravity) [m/s^2].
struct RodOutputs {
  double r = 0;
  SimTK::Vec2 gravity{0, 0};
  double slider_mass = 0;
};
void set_rod_outputs(const CorotationalBeam& rod, const fe::BeamSection& section, const SimTK::State& s,
                     const RodOutputs& o, SliderCrankSample& sample);
/// The guide's normal force alone, +Y on the piston [N] (s through
/// Velocity).
double guide_normal_force(const CorotationalBeam& rod, const SimTK::State& s, const RodOutputs& o);

}  // namespace flexcrank::simbody
