#include "flexcrank/simbody/flexible_slider_crank.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace flexcrank::simbody {

using namespace SimTK;

namespace {

// v turned by angle a about Z.
Vec2 turned(double a, const Vec2& v) {
  return Vec2(std::cos(a) * v[0] - std::sin(a) * v[1], std::sin(a) * v[0] + std::cos(a) * v[1]);
}

}  // namespace

State FlexibleSliderCrank::initial_state() const {
  ::Eigen::VectorXd z = ::Eigen::VectorXd::Zero(independent_size());
  if (nominal_.torque_driven) z[z.size() - 1] = nominal_.Omega;
  return state_at(0, z);
}

FlexibleSliderCrank::RigidFrame FlexibleSliderCrank::rigid_frame(double theta, double w) const {
  RigidFrame f;
  const double lambda = nominal_.r / nominal_.L;
  f.phi = std::asin(lambda * std::sin(theta));
  f.angle = -f.phi;
  f.rate = -lambda * std::cos(theta) * w / std::cos(f.phi);
  f.A = Vec2(nominal_.r * std::cos(theta), nominal_.r * std::sin(theta));
  f.A_dot = Vec2(-nominal_.r * std::sin(theta) * w, nominal_.r * std::cos(theta) * w);
  return f;
}

int FlexibleSliderCrank::independent_size() const {
  return 2 * (3 * rod().nodes() - 3) + (nominal_.torque_driven ? 1 : 0);
}

// Per node i (rigid frame): q = (u, v, delta), dq their rates; node 0
// contributes delta only, node B (u, delta).
::Eigen::VectorXd FlexibleSliderCrank::independent_state(const State& s) const {
  const double theta = crank().getOneQ(s, 0), w = crank().getOneU(s, 0);
  const RigidFrame f = rigid_frame(theta, w);
  const std::vector<fe::PlanarNode> p = rod().planar_nodes(s, true);
  const int n = rod().nodes(), half = 3 * n - 3;
  ::Eigen::VectorXd z(independent_size());
  int k = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2 rel = turned(-f.angle, Vec2(p[i].x, p[i].y) - f.A);
    const Vec2 vel =
        turned(-f.angle, Vec2(p[i].vx, p[i].vy) - f.A_dot - f.rate * Vec2(-(p[i].y - f.A[1]), p[i].x - f.A[0]));
    const double q[3] = {rel[0] - rod().layout().station[i], rel[1], p[i].angle - f.angle};
    const double dq[3] = {vel[0], vel[1], p[i].angular_velocity - f.rate};
    for (int c = 0; c < 3; ++c) {
      if ((i == 0 && c < 2) || (i == n - 1 && c == 1)) continue;
      z[k] = q[c];
      z[half + k] = dq[c];
      ++k;
    }
  }
  if (nominal_.torque_driven) z[2 * half] = w;
  return z;
}

State FlexibleSliderCrank::state_at(double theta, const ::Eigen::VectorXd& z) const {
  if (z.size() != independent_size()) throw std::invalid_argument("state_at: wrong number of coordinates");
  const int n = rod().nodes(), half = 3 * n - 3;
  const double w = nominal_.torque_driven ? z[2 * half] : nominal_.Omega;
  const RigidFrame f = rigid_frame(theta, w);
  State s = system().getDefaultState();
  s.updTime() = theta / nominal_.Omega;
  crank().setOneQ(s, 0, theta);
  crank().setOneU(s, 0, w);
  system().realize(s, Stage::Velocity);
  int k = 0;
  Vec2 pB, vB;
  for (int i = 0; i < n; ++i) {
    double q[3] = {0, 0, 0}, dq[3] = {0, 0, 0};
    for (int c = 0; c < 3; ++c) {
      if ((i == 0 && c < 2) || (i == n - 1 && c == 1)) continue;
      q[c] = z[k];
      dq[c] = z[half + k];
      ++k;
    }
    if (i == n - 1) {
      // On the slider axis: y_B = 0 and its rate (the time-dependent condition).
      const double t = std::tan(f.phi), phi_t = -f.rate;
      q[1] = q[0] * t;
      dq[1] = (dq[0] * std::sin(f.phi) + (q[0] * std::cos(f.phi) + q[1] * std::sin(f.phi)) * phi_t) / std::cos(f.phi);
    }
    const Vec2 rel(rod().layout().station[i] + q[0], q[1]);
    const Vec2 p = f.A + turned(f.angle, rel);
    const Vec2 v = f.A_dot + f.rate * Vec2(-(p[1] - f.A[1]), p[0] - f.A[0]) + turned(f.angle, Vec2(dq[0], dq[1]));
    fe::PlanarNode node;
    node.x = p[0];
    node.y = p[1];
    node.angle = f.angle + q[2];
    node.vx = v[0];
    node.vy = v[1];
    node.angular_velocity = f.rate + dq[2];
    rod().set_node_state(s, i, node);
    pB = p;
    vB = v;
  }
  if (const MobilizedBody* sl = slider()) {
    sl->setOneQ(s, 0, pB[0] - slider_origin());
    sl->setOneU(s, 0, vB[0]);
  }
  system().realize(s, Stage::Velocity);
  return s;
}

}  // namespace flexcrank::simbody
