// The flexible slider-crank's outputs at an instant, from the rod and the
// state (SliderCrankSample), for either FlexibleSliderCrank.
#include "flexcrank/simbody/slider_crank_sample.h"

#include <array>
#include <cmath>

namespace flexcrank::simbody {

using SimTK::State;
using SimTK::Vec2;
using SimTK::Vec3;

namespace {

// The rigid-frame fields of r from the rod's node positions p (from A) at
// the crank angle r.theta.
void set_rigid_frame(double crank, const fe::CorotationalLayout& lay, const std::vector<fe::PlanarNode>& p,
                     SliderCrankSample& r) {
  const double L = lay.length;
  const double phi = std::asin(crank / L * std::sin(r.theta)), a = -phi;  // the rigid rod's angle
  r.rod_angle = std::atan2(p.back().y - p.front().y, p.back().x - p.front().x);
  const std::array<double, 2> mid = fe::point_at(lay, p, L / 2);
  r.midspan_deflection_rigid = (mid[0] - p[0].x) * std::sin(phi) + (mid[1] - p[0].y) * std::cos(phi);
  // u_i, v_i: sums over the chords up to node i of their turn d = beta - a.
  r.node_displacement.assign(p.size(), Vec2(0, 0));
  double u = 0, v = 0;
  for (size_t k = 0; k + 1 < p.size(); ++k) {
    const double dx = p[k + 1].x - p[k].x, dy = p[k + 1].y - p[k].y;
    const double ell = std::hypot(dx, dy), d = std::remainder(std::atan2(dy, dx) - a, 2 * M_PI);
    const double half = std::sin(d / 2);
    u += (ell - lay.sub_length) * std::cos(d) - 2 * lay.sub_length * half * half;
    v += ell * std::sin(d);
    r.node_displacement[k + 1] = Vec2(u, v);
  }
  // B moved by u e_i + v e_j from its rigid place: its X component.
  r.D_B = u * std::cos(phi) + v * std::sin(phi);
}

// The force on node i besides the beam's and gravity's: Newton on the
// node (lumped, its centre at the origin), R = m a - (the beam's force + m g).
Vec2 end_reaction(const CorotationalBeam& rod, const State& s, const Vec2& gravity, int i) {
  const SimTK::MobilizedBody& b = rod.node(i);
  const double m = b.getBodyMass(s);
  const Vec3 R = m * b.getBodyOriginAcceleration(s) - rod.node_force(s, i)[1];
  return Vec2(R[0] - m * gravity[0], R[1] - m * gravity[1]);
}

}  // namespace

double guide_normal_force(const CorotationalBeam& rod, const State& s, const RodOutputs& o) {
  // Node B and the slider have no y-acceleration on the line: the guide's
  // normal force balances every other y-force on them.
  const double mass = rod.last_node().getBodyMass(s) + o.slider_mass;
  return -(rod.node_force(s, rod.nodes() - 1)[1][1] + mass * o.gravity[1]);
}

void set_rod_outputs(const CorotationalBeam& rod, const fe::BeamSection& section, const State& s, const RodOutputs& o,
                     SliderCrankSample& r) {
  r.reaction_A = end_reaction(rod, s, o.gravity, 0);
  r.reaction_B = end_reaction(rod, s, o.gravity, rod.nodes() - 1);
  r.slider_x = rod.last_node().getBodyOriginLocation(s)[0];
  r.slider_v = rod.last_node().getBodyOriginVelocity(s)[0];
  r.normal_force = guide_normal_force(rod, s, o);
  r.resultants = rod.resultants(s);
  r.midspan_deflection = rod.deflection_from_chord(s, rod.length() / 2);
  set_rigid_frame(o.r, rod.layout(), rod.planar_nodes(s, false), r);
  const PeakStress peak = peak_stress(section, r.resultants);
  r.peak_stress = peak.stress;
  r.peak_element = peak.element;
  r.peak_strain = peak.strain;
}

}  // namespace flexcrank::simbody
