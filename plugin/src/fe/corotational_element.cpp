#include "flexcrank/fe/corotational_element.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "flexcrank/fe/timoshenko_element.h"

namespace flexcrank::fe {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double x) {
  return x - 2 * kPi * std::round(x / (2 * kPi));
}

}  // namespace

CorotationalElement::CorotationalElement(const BeamSection& section, double length, double rayleigh_beta)
    : l_(length), beta_(rayleigh_beta) {
  if (!(std::isfinite(length) && length > 0) || !(std::isfinite(rayleigh_beta) && rayleigh_beta >= 0)) {
    std::ostringstream os;
    os << "corotational element: expected length > 0 and rayleigh_beta >= 0, got " << length << ", " << rayleigh_beta;
    throw std::invalid_argument(os.str());
  }
  const TimoshenkoElement el(section, length);
  const int idx[3] = {3, 2, 5};  // u_2, psi_1, psi_2 of (u1, v1, psi1, u2, v2, psi2)
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) Kn_(i, j) = el.stiffness()(idx[i], idx[j]);
  }
}

CorotationalEvaluation CorotationalElement::evaluate(const PlanarNode& a, const PlanarNode& b, bool with_rates) const {
  CorotationalEvaluation E;
  const double Dx = b.x - a.x, Dy = b.y - a.y;
  E.ell = std::hypot(Dx, Dy);
  E.ex = Dx / E.ell;
  E.ey = Dy / E.ell;
  const double nx = -E.ey, ny = E.ex;
  const double beta = std::atan2(E.ey, E.ex);
  E.d = Eigen::Vector3d(E.ell - l_, wrap(a.angle - beta), wrap(b.angle - beta));
  E.d_rate.setZero();
  if (with_rates) {
    const double Vx = b.vx - a.vx, Vy = b.vy - a.vy;
    const double beta_dot = (nx * Vx + ny * Vy) / E.ell;
    E.d_rate = Eigen::Vector3d(E.ex * Vx + E.ey * Vy, a.angular_velocity - beta_dot, b.angular_velocity - beta_dot);
  }
  E.natural = Kn_ * (with_rates ? Eigen::Vector3d(E.d + beta_ * E.d_rate) : E.d);
  const double N = E.natural[0], shear = (E.natural[1] + E.natural[2]) / E.ell;
  const double Fx = N * E.ex - shear * nx, Fy = N * E.ey - shear * ny;
  E.on_a = {Fx, Fy, -E.natural[1]};
  E.on_b = {-Fx, -Fy, -E.natural[2]};
  return E;
}

double CorotationalElement::strain_energy(const PlanarNode& a, const PlanarNode& b) const {
  const Eigen::Vector3d d = evaluate(a, b, false).d;
  return 0.5 * d.dot(Kn_ * d);
}

double CorotationalElement::dissipation_rate(const PlanarNode& a, const PlanarNode& b) const {
  if (beta_ == 0) return 0;
  return dissipation_rate(evaluate(a, b, true));
}

double CorotationalElement::dissipation_rate(const CorotationalEvaluation& e) const {
  if (beta_ == 0) return 0;
  const Eigen::Vector3d& dd = e.d_rate;
  return beta_ * dd.dot(Kn_ * dd);
}

std::string element_name(CorotationalElementKind kind) {
  return kind == CorotationalElementKind::two_node_lumped ? "2-node" : "3-node";
}

std::string mass_representation(CorotationalElementKind kind) {
  return kind == CorotationalElementKind::two_node_lumped ? "lumped" : "gauss-lobatto";
}

bool parse_element_kind(const std::string& name, CorotationalElementKind& kind) {
  for (CorotationalElementKind k :
       {CorotationalElementKind::two_node_lumped, CorotationalElementKind::three_node_lobatto}) {
    if (name == element_name(k)) {
      kind = k;
      return true;
    }
  }
  return false;
}

CorotationalLayout corotational_layout(const BeamSection& section, double L, int elements,
                                       CorotationalElementKind kind) {
  if (!(std::isfinite(L) && L > 0) || elements < 1 || elements > 1000) {
    std::ostringstream os;
    os << "corotational beam: expected L > 0 and 1..1000 elements, got " << L << ", " << elements;
    throw std::invalid_argument(os.str());
  }
  CorotationalLayout c;
  c.kind = kind;
  c.elements = elements;
  c.length = L;
  const double l = L / elements;
  // Per element: the node weights of its quadrature rule, in units of l.
  const bool three = kind == CorotationalElementKind::three_node_lobatto;
  const std::vector<double> weights =
      three ? std::vector<double>{1.0 / 6, 4.0 / 6, 1.0 / 6} : std::vector<double>{0.5, 0.5};
  const int per = static_cast<int>(weights.size()) - 1;  // sub-elements per element
  c.sub_length = l / per;
  const int nodes = elements * per + 1;
  c.station.resize(static_cast<size_t>(nodes));
  c.mass.assign(static_cast<size_t>(nodes), 0.0);
  c.rotary_inertia.assign(static_cast<size_t>(nodes), 0.0);
  for (int i = 0; i < nodes; ++i) c.station[static_cast<size_t>(i)] = L * i / (nodes - 1);
  for (int e = 0; e < elements; ++e) {
    for (int k = 0; k <= per; ++k) {
      const size_t i = static_cast<size_t>(e * per + k);
      c.mass[i] += weights[static_cast<size_t>(k)] * section.rhoA() * l;
      c.rotary_inertia[i] += weights[static_cast<size_t>(k)] * section.rhoI() * l;
    }
  }
  return c;
}

std::vector<PlanarLoad> beam_loads(const CorotationalElement& sub, const std::vector<PlanarNode>& nodes,
                                   bool with_rates, double* dissipation) {
  std::vector<PlanarLoad> loads(nodes.size());
  for (size_t i = 0; i + 1 < nodes.size(); ++i) {
    const CorotationalEvaluation E = sub.evaluate(nodes[i], nodes[i + 1], with_rates);
    if (dissipation != nullptr && with_rates) *dissipation += sub.dissipation_rate(E);
    loads[i].fx += E.on_a.fx;
    loads[i].fy += E.on_a.fy;
    loads[i].torque += E.on_a.torque;
    loads[i + 1].fx += E.on_b.fx;
    loads[i + 1].fy += E.on_b.fy;
    loads[i + 1].torque += E.on_b.torque;
  }
  return loads;
}

namespace {

// The node velocities relative to `frame`'s rigid motion (w = (I - P) v),
// and the chord's c = (-d_y, d_x) / |d|^2 (omega_chord = c . (v_last - v_0)).
struct RelativeRates {
  std::vector<PlanarLoad> w;  // (vx, vy, angular) in the load's slots
  double cx = 0, cy = 0;
};

RelativeRates relative_rates(const std::vector<PlanarNode>& p, DampingFrame frame) {
  RelativeRates r;
  const PlanarNode &a = p.front(), &b = p.back();
  double omega = a.angular_velocity;
  if (frame == DampingFrame::chord) {
    const double dx = b.x - a.x, dy = b.y - a.y, d2 = dx * dx + dy * dy;
    r.cx = -dy / d2;
    r.cy = dx / d2;
    omega = r.cx * (b.vx - a.vx) + r.cy * (b.vy - a.vy);
  }
  r.w.resize(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const double rx = p[i].x - a.x, ry = p[i].y - a.y;
    r.w[i] = {p[i].vx - (a.vx - omega * ry), p[i].vy - (a.vy + omega * rx), p[i].angular_velocity - omega};
  }
  return r;
}

void check_mass_damping(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes, double alpha) {
  if (static_cast<int>(nodes.size()) != layout.nodes() || nodes.size() < 2 || !(std::isfinite(alpha) && alpha >= 0)) {
    throw std::invalid_argument("corotational beam: expected one node state per node and alpha >= 0");
  }
}

}  // namespace

std::vector<PlanarLoad> mass_damping_loads(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes,
                                           double alpha, DampingFrame frame) {
  check_mass_damping(layout, nodes, alpha);
  const RelativeRates r = relative_rates(nodes, frame);
  // g = M w, and P^T g: its net force G and moment H about node 0 go to
  // node 0 (the root's frame), or through the chord's angular velocity to
  // both ends (G - H c at node 0, H c at the last).
  std::vector<PlanarLoad> f(nodes.size());
  double Gx = 0, Gy = 0, H = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const double m = layout.mass[i], J = layout.rotary_inertia[i];
    const PlanarLoad g{m * r.w[i].fx, m * r.w[i].fy, J * r.w[i].torque};
    Gx += g.fx;
    Gy += g.fy;
    H += (nodes[i].x - nodes[0].x) * g.fy - (nodes[i].y - nodes[0].y) * g.fx + g.torque;
    f[i] = {-alpha * g.fx, -alpha * g.fy, -alpha * g.torque};
  }
  PlanarLoad &first = f.front(), &last = f.back();
  first.fx += alpha * Gx;
  first.fy += alpha * Gy;
  if (frame == DampingFrame::root) {
    first.torque += alpha * H;
  } else {
    first.fx -= alpha * H * r.cx;
    first.fy -= alpha * H * r.cy;
    last.fx += alpha * H * r.cx;
    last.fy += alpha * H * r.cy;
  }
  return f;
}

double mass_damping_power(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes, double alpha,
                          DampingFrame frame) {
  check_mass_damping(layout, nodes, alpha);
  const RelativeRates r = relative_rates(nodes, frame);
  double P = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const PlanarLoad& w = r.w[i];
    P += layout.mass[i] * (w.fx * w.fx + w.fy * w.fy) + layout.rotary_inertia[i] * w.torque * w.torque;
  }
  return alpha * P;
}

std::array<double, 2> point_at(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes, double at) {
  if (static_cast<int>(nodes.size()) != layout.nodes() || !(at >= 0 && at <= layout.length)) {
    throw std::invalid_argument("corotational beam: expected one node state per node and 0 <= at <= L");
  }
  const double h = layout.sub_length;
  const int k = std::min(static_cast<int>(at / h), layout.nodes() - 2);
  const double xi = (at - layout.station[static_cast<size_t>(k)]) / h;
  const PlanarNode &a = nodes[static_cast<size_t>(k)], &b = nodes[static_cast<size_t>(k) + 1];
  if (std::abs(xi) < 1e-12) return {a.x, a.y};
  if (std::abs(xi - 1) < 1e-12) return {b.x, b.y};
  // Hermite cubic relative to the sub-element's chord: v(0) = v(1) = 0,
  // dv/dx = psi_a, psi_b at the ends.
  const double cx = b.x - a.x, cy = b.y - a.y, c = std::hypot(cx, cy);
  const double beta = std::atan2(cy, cx);
  const double v = c * (xi * (1 - xi) * (1 - xi) * wrap(a.angle - beta) - xi * xi * (1 - xi) * wrap(b.angle - beta));
  return {a.x + xi * cx - v * cy / c, a.y + xi * cy + v * cx / c};
}

double deflection_from_chord(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes, double at) {
  const std::array<double, 2> p = point_at(layout, nodes, at);
  const PlanarNode &A = nodes.front(), &B = nodes.back();
  const double ell = std::hypot(B.x - A.x, B.y - A.y);
  return ((p[0] - A.x) * -(B.y - A.y) + (p[1] - A.y) * (B.x - A.x)) / ell;
}

}  // namespace flexcrank::fe
