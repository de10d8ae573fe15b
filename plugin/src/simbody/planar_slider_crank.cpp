#include "flexcrank/simbody/planar_slider_crank.h"

#include <cmath>
#include <string>
#include <utility>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::simbody {
namespace {

using model::InputError;
using SimTK::State;
using SimTK::Vec2;

std::string num(double v) {
  return model::format_number(v);
}

// The slider-crank's one loop: the rod's end B = (L, 0) pinned to the
// slider's origin, or (without a slider) on the root's X axis.
void check_end(const model::PlanarMechanismSpec& p, const model::SliderCrankJoints& k, double L) {
  const std::string head = p.source + ": a flexible slider-crank needs one loop, the rod's end (" + num(L) + ", 0) " +
                           (k.has_slider ? "pinned to the slider's origin" : "on the x axis of " + p.root);
  if (p.loops.size() != 1) throw InputError(head + " (it has " + std::to_string(p.loops.size()) + " loops)");
  const model::PlanarLoop& l = p.loops.front();
  const bool end = l.link2 == "rod" && std::abs(l.x2 - L) <= 1e-12 * L && l.y2 == 0;
  const bool other =
      k.has_slider
          ? l.kind == model::PlanarLoopKind::pin && l.link1 == "slider" && l.x1 == 0 && l.y1 == 0
          : l.kind == model::PlanarLoopKind::slider && l.link1 == p.root && l.y1 == 0 && l.axis_x == 1 && l.axis_y == 0;
  if (!end || !other) throw InputError(head + ": loop '" + l.name + "' is another");
}

// p, checked for what a FlexibleSliderCrank is; its r and L into nominal.
model::PlanarMechanismSpec checked(model::PlanarMechanismSpec p, FlexibleSliderCrank::Nominal& nominal) {
  const model::SliderCrankJoints k = model::slider_crank_joints(p);
  const double L = p.find_link("rod")->beam.length;
  if (!(k.r > 0 && k.r < L)) {
    throw InputError(p.source + ": a flexible slider-crank needs 0 < r < L (crank_pin at r = " + num(k.r) +
                     ", the rod's length " + num(L) + ")");
  }
  check_end(p, k, L);
  if (!p.driven || p.drive.joint != "crank_drive" || !(p.drive.speed > 0)) {
    throw InputError(p.source +
                     ": a flexible slider-crank needs its drive on crank_drive with a speed > 0 (prescribed, or a "
                     "motor's initial speed)");
  }
  nominal = {k.r, L, p.drive.speed, p.drive.kind == model::PlanarDriveKind::motor};
  return p;
}

}  // namespace

PlanarSliderCrank::PlanarSliderCrank(model::PlanarMechanismSpec spec)
    : m_(checked(std::move(spec), nominal_)), section_(model::make_section(m_.spec().find_link("rod")->beam)) {
  const model::PlanarMechanismSpec& p = m_.spec();
  const model::SliderCrankJoints k = model::slider_crank_joints(p);
  while (p.links[m_.beam_links()[beam_]].name != "rod") ++beam_;
  while (p.joints[crank_joint_].name != "crank_drive") ++crank_joint_;
  crank_ = &m_.body("crank");
  if (k.has_slider) {
    slider_ = &m_.body("slider");
    origin_ = k.x_guide;
    outputs_.slider_mass = p.find_link("slider")->mass;
  }
  outputs_.r = k.r;
  if (p.gravity) outputs_.gravity = p.g * Vec2(p.gx, p.gy);
}

FlexibleSliderCrank::Sample PlanarSliderCrank::sample(const State& s) const {
  Sample r;
  r.t = s.getTime();
  r.theta = m_.q(s, crank_joint_);
  r.omega = m_.u(s, crank_joint_);
  r.crank_torque = m_.drive_force(s);
  set_rod_outputs(rod(), section_, s, outputs_, r);
  return r;
}

double PlanarSliderCrank::net_work(const State& s) const {
  const PlanarMechanism::Powers w = m_.work(s);
  return w.drive + w.effort - w.damping - w.friction - w.structural;
}

double PlanarSliderCrank::gross_power(const State& s) const {
  const PlanarMechanism::Powers p = m_.powers(s);
  return std::abs(p.drive) + std::abs(p.effort) + p.damping + p.friction + p.structural;
}

}  // namespace flexcrank::simbody
