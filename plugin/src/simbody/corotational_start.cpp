#include "flexcrank/simbody/corotational_start.h"

#include <cmath>
#include <sstream>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::simbody {
namespace {

using model::InputError;
using namespace SimTK;

constexpr double kPositionTolerance = 1e-9, kSpeedTolerance = 1e-6;

std::string num(double v) {
  return model::format_number(v);
}

void require_near(double got, double want, double tolerance, const std::string& what) {
  if (!(std::abs(got - want) <= tolerance)) {
    throw InputError("start state: " + what + " is off by " + num(got - want) + " (tolerance " + num(tolerance) + ")");
  }
}

// Node 0 on the crank pin, B on the X axis, the slider at B: positions and
// speeds. B's are the file's (a tip mobilized on the axis was put on it).
void check_constraints(const FlexibleSliderCrank& m, const State& s, const CorotationalStart& start) {
  const std::vector<fe::PlanarNode> p = m.rod().planar_nodes(s);
  const fe::PlanarNode &A = start.nodes.front(), &a = p.front(), &B = start.nodes.back();
  require_near(A.x, a.x, kPositionTolerance, "node 0's x (the crank pin's)");
  require_near(A.y, a.y, kPositionTolerance, "node 0's y (the crank pin's)");
  require_near(A.vx, a.vx, kSpeedTolerance, "node 0's vx (the crank pin's)");
  require_near(A.vy, a.vy, kSpeedTolerance, "node 0's vy (the crank pin's)");
  require_near(B.y, 0, kPositionTolerance, "node B's y (the slider axis is y = 0)");
  require_near(B.vy, 0, kSpeedTolerance, "node B's vy (the slider axis is y = 0)");
  if (start.has_slider) {
    require_near(start.slider_x, B.x, kPositionTolerance, "the slider's x (node B's)");
    require_near(start.slider_v, B.vx, kSpeedTolerance, "the slider's speed (node B's vx)");
  }
}

}  // namespace

CorotationalStart start_of(const FlexibleSliderCrank& m, const State& s) {
  CorotationalStart r;
  r.t = s.getTime();
  r.theta = m.crank().getOneQ(s, 0);
  r.omega = m.crank().getOneU(s, 0);
  r.nodes = m.rod().planar_nodes(s);
  const MobilizedBody* slider = m.slider();
  r.has_slider = slider != nullptr;
  if (r.has_slider) {
    r.slider_x = slider->getOneQ(s, 0) + m.slider_origin();
    r.slider_v = slider->getOneU(s, 0);
  }
  return r;
}

State state_from(const FlexibleSliderCrank& m, const CorotationalStart& start) {
  const int n = m.rod().nodes();
  if (static_cast<int>(start.nodes.size()) != n) {
    throw InputError("start state: " + std::to_string(start.nodes.size()) + " nodes for a rod of " + std::to_string(n) +
                     " (" + fe::element_name(m.rod().element_kind()) + " elements)");
  }
  const MobilizedBody* slider = m.slider();
  if (start.has_slider != (slider != nullptr)) {
    throw InputError(std::string("start state: ") +
                     (start.has_slider ? "a slider record, but" : "no slider record, but") + " the mechanism has " +
                     (slider != nullptr ? "a slider body" : "none (slider mass 0)"));
  }
  if (!m.nominal().torque_driven) {
    require_near(start.omega, m.nominal().Omega, 1e-12 * m.nominal().Omega, "the crank speed (prescribed Omega)");
  }
  State s = m.system().getDefaultState();
  s.updTime() = start.t;
  m.crank().setOneQ(s, 0, start.theta);
  m.crank().setOneU(s, 0, start.omega);
  for (int i = 0; i < n; ++i) m.rod().set_node_state(s, i, start.nodes[static_cast<size_t>(i)]);
  if (start.has_slider) {
    slider->setOneQ(s, 0, start.slider_x - m.slider_origin());
    slider->setOneU(s, 0, start.slider_v);
  }
  m.system().realize(s, Stage::Velocity);
  check_constraints(m, s, start);
  return s;
}

}  // namespace flexcrank::simbody
