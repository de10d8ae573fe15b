// The corotational element on plain numbers: rigid motions carry no
// strain, the node loads are the energy's gradient and do the power the
// damping takes, the two elements' masses, and how the inertia load they
// carry converges: the 2-node lumped element like l^2 with the closed-form
// error of the trapezoidal rule, the 3-node Gauss-Lobatto element like l^4.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "flexcrank/fe/corotational_element.h"

namespace flexcrank::fe {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The seed's strip (docs/model.md): steel, 2 in x 1/8 in, L = 0.254 m.
const BeamSection kSection(2.0684e11, 0.3, 0.85, 7747.96, 1.6129e-4, 1.35492e-10);
constexpr double kL = 0.254;

PlanarNode node(double x, double y, double angle) {
  PlanarNode p;
  p.x = x;
  p.y = y;
  p.angle = angle;
  return p;
}

TEST(CorotationalElement, RigidMotionsCarryNoStrainAndNoLoad) {
  // A rigid placement (turned by 217 degrees, moved) spinning at w about a
  // point: d and d' vanish to rounding, so do the loads.
  const double l = 0.05, w = 3.0, turn = 217 * kPi / 180;
  const CorotationalElement el(kSection, l, 1e-4);
  PlanarNode a = node(0.3, -0.1, turn), b = node(0.3 + l * std::cos(turn), -0.1 + l * std::sin(turn), turn);
  for (PlanarNode* p : {&a, &b}) {  // v = w z x (p - (0.1, 0.2))
    p->vx = -w * (p->y - 0.2);
    p->vy = w * (p->x - 0.1);
    p->angular_velocity = w;
  }
  const CorotationalEvaluation E = el.evaluate(a, b, true);
  EXPECT_LT(E.d.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(E.d_rate.cwiseAbs().maxCoeff(), 1e-14);
  // Loads ~ K_n * rounding: EA / l * 1e-17 m ~ 1e-6 N.
  EXPECT_LT(std::abs(E.on_a.fx) + std::abs(E.on_a.fy) + std::abs(E.on_b.torque), 1e-5);
  EXPECT_EQ(el.dissipation_rate(a, b) >= 0, true);
  EXPECT_LT(el.strain_energy(a, b), 1e-20);
}

// A deformed 4-element 3-node beam (9 nodes) turned and moved, with
// `motion`'s velocities.
template <class Motion>
std::vector<PlanarNode> moving_beam(const CorotationalLayout& layout, Motion motion) {
  std::vector<PlanarNode> p;
  for (int i = 0; i < layout.nodes(); ++i) {
    const double s = layout.station[static_cast<size_t>(i)], bend = 0.01 * std::sin(kPi * s / kL);
    const double x = 0.2 + s * std::cos(0.4) - bend * std::sin(0.4),
                 y = -0.1 + s * std::sin(0.4) + bend * std::cos(0.4);
    p.push_back(node(x, y, 0.4 + 0.03 * std::cos(kPi * s / kL)));
    motion(p.back(), i);
  }
  return p;
}

// Mass-proportional damping acts on the velocities relative to the beam's
// rigid frame: under a rigid motion (any point, any spin) its loads and
// power vanish to rounding in either frame; under any motion its loads
// have no net force or moment (they do no work on a rigid motion), and
// the power they take, -sum f . v, is alpha w^T M w >= 0.
TEST(CorotationalElement, MassDampingSparesRigidMotion) {
  const CorotationalLayout layout = corotational_layout(kSection, kL, 4, CorotationalElementKind::three_node_lobatto);
  const double alpha = 3, w = 7;
  const std::vector<PlanarNode> rigid = moving_beam(layout, [&](PlanarNode& p, int) {
    p.vx = 1.5 - w * (p.y - 0.3);
    p.vy = -0.5 + w * (p.x + 0.2);
    p.angular_velocity = w;
  });
  const std::vector<PlanarNode> any = moving_beam(layout, [&](PlanarNode& p, int i) {
    p.vx = 1.5 - w * (p.y - 0.3) + 0.3 * std::sin(1.7 * i);
    p.vy = -0.5 + w * (p.x + 0.2) + 0.2 * std::cos(2.3 * i);
    p.angular_velocity = w + 4 * std::sin(0.9 * i);
  });
  const double m = layout.mass[1];
  for (DampingFrame frame : {DampingFrame::chord, DampingFrame::root}) {
    const std::vector<PlanarLoad> f0 = mass_damping_loads(layout, rigid, alpha, frame);
    // Loads ~ alpha m |v| rounding: 1e-15 of alpha m 3 m/s.
    for (const PlanarLoad& f : f0) EXPECT_LT(std::abs(f.fx) + std::abs(f.fy) + std::abs(f.torque), 1e-13 * alpha * m);
    EXPECT_LT(mass_damping_power(layout, rigid, alpha, frame), 1e-13 * alpha * m);
    const std::vector<PlanarLoad> f = mass_damping_loads(layout, any, alpha, frame);
    double Fx = 0, Fy = 0, Mz = 0, power = 0;
    for (size_t i = 0; i < f.size(); ++i) {
      Fx += f[i].fx;
      Fy += f[i].fy;
      Mz += any[i].x * f[i].fy - any[i].y * f[i].fx + f[i].torque;
      power -= f[i].fx * any[i].vx + f[i].fy * any[i].vy + f[i].torque * any[i].angular_velocity;
    }
    const double scale = alpha * m * 0.3;  // the relative velocities' loads
    EXPECT_LT(std::abs(Fx) + std::abs(Fy), 1e-13 * scale);
    EXPECT_LT(std::abs(Mz), 1e-13 * scale);
    const double P = mass_damping_power(layout, any, alpha, frame);
    EXPECT_GT(P, 0);
    EXPECT_NEAR(power, P, 1e-12 * P);
  }
}

TEST(CorotationalElement, LoadsAreTheNegativeEnergyGradient) {
  // Central differences of 1/2 d^T K_n d in the six node coordinates of a
  // deformed, rotated element; error O(h^2 U''') ~ 1e-9 of the load scale.
  const double l = 0.05;
  const CorotationalElement el(kSection, l);
  const PlanarNode a = node(0.01, 0.02, 0.7 + 1e-3),
                   b = node(0.01 + 1.0002 * l * std::cos(0.7) - 2e-4, 0.02 + 1.0002 * l * std::sin(0.7), 0.7 - 2e-3);
  const CorotationalEvaluation E = el.evaluate(a, b, false);
  const double loads[6] = {E.on_a.fx, E.on_a.fy, E.on_a.torque, E.on_b.fx, E.on_b.fy, E.on_b.torque};
  const double scale = std::abs(E.natural[0]) + std::abs(E.natural[1] / l) + std::abs(E.natural[2] / l);
  const double h = 1e-8;
  for (int k = 0; k < 6; ++k) {
    PlanarNode ap = a, am = a, bp = b, bm = b;
    double* plus[6] = {&ap.x, &ap.y, &ap.angle, &bp.x, &bp.y, &bp.angle};
    double* minus[6] = {&am.x, &am.y, &am.angle, &bm.x, &bm.y, &bm.angle};
    *plus[k] += h;
    *minus[k] -= h;
    const double grad = (el.strain_energy(ap, bp) - el.strain_energy(am, bm)) / (2 * h);
    EXPECT_NEAR(loads[k], -grad, 1e-6 * scale) << k;
  }
}

TEST(CorotationalElement, LoadsDoThePowerTheEnergyAndDampingTake) {
  // sum load . velocity = -(dU/dt) - beta d'^T K_n d' for any motion;
  // dU/dt = f_elastic . d'.
  const double l = 0.05, beta = 2e-5;
  const CorotationalElement damped(kSection, l, beta), elastic(kSection, l);
  PlanarNode a = node(0, 0, 0.01), b = node(l * 1.001, 0.002, -0.02);
  a.vx = 0.3;
  a.vy = -0.2;
  a.angular_velocity = 4;
  b.vx = -0.1;
  b.vy = 0.5;
  b.angular_velocity = -7;
  const CorotationalEvaluation E = damped.evaluate(a, b, true);
  const double power = E.on_a.fx * a.vx + E.on_a.fy * a.vy + E.on_a.torque * a.angular_velocity + E.on_b.fx * b.vx +
                       E.on_b.fy * b.vy + E.on_b.torque * b.angular_velocity;
  const Eigen::Vector3d f = elastic.natural_stiffness() * E.d;
  const double expected = -f.dot(E.d_rate) - damped.dissipation_rate(a, b);
  EXPECT_NEAR(power, expected, 1e-12 * (std::abs(expected) + f.norm()));
}

TEST(CorotationalLayout, MassesFollowTheQuadratureRules) {
  for (CorotationalElementKind kind :
       {CorotationalElementKind::two_node_lumped, CorotationalElementKind::three_node_lobatto}) {
    const CorotationalLayout c = corotational_layout(kSection, kL, 4, kind);
    const bool three = kind == CorotationalElementKind::three_node_lobatto;
    ASSERT_EQ(c.nodes(), three ? 9 : 5);
    EXPECT_DOUBLE_EQ(c.sub_length, kL / (three ? 8 : 4));
    EXPECT_DOUBLE_EQ(c.station.back(), kL);
    double m = 0, J = 0;
    for (int i = 0; i < c.nodes(); ++i) {
      m += c.mass[static_cast<size_t>(i)];
      J += c.rotary_inertia[static_cast<size_t>(i)];
    }
    EXPECT_NEAR(m, kSection.rhoA() * kL, 1e-15);
    EXPECT_NEAR(J, kSection.rhoI() * kL, 1e-20);
    const double l = kL / 4 * kSection.rhoA();
    // End, interior: 1/2, 1 (trapezoid); 1/6, 4/6 at midpoints, 2/6 at joints (Simpson).
    EXPECT_NEAR(c.mass[0], (three ? 1.0 / 6 : 0.5) * l, 1e-15);
    EXPECT_NEAR(c.mass[1], (three ? 4.0 / 6 : 1.0) * l, 1e-15);
    if (three) {
      EXPECT_NEAR(c.mass[2], 2.0 / 6 * l, 1e-15);
    }
  }
  EXPECT_THROW(corotational_layout(kSection, kL, 0, CorotationalElementKind::two_node_lumped), std::invalid_argument);
  CorotationalElementKind k{};
  EXPECT_TRUE(parse_element_kind("2-node", k));
  EXPECT_EQ(k, CorotationalElementKind::two_node_lumped);
  EXPECT_FALSE(parse_element_kind("quadratic", k));
}

// Simply supported beam (node 0: x, y fixed; last node: y fixed) under the
// inertia load of a transverse acceleration field a(x): node forces m_i
// a(x_i), solved with the element's linearization at the straight state
// (d = T u: ell - l = u_b - u_a, beta = (v_b - v_a) / l, psi = theta - beta;
// K = T^T K_n T). Returns the midspan deflection [m].
double midspan_under_load(CorotationalElementKind kind, int elements, double (*a)(double)) {
  const CorotationalLayout c = corotational_layout(kSection, kL, elements, kind);
  const CorotationalElement sub(kSection, c.sub_length);
  const int n = 3 * c.nodes();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
  const double l = c.sub_length;
  Eigen::Matrix<double, 3, 6> T;
  T << -1, 0, 0, 1, 0, 0, 0, 1 / l, 1, 0, -1 / l, 0, 0, 1 / l, 0, 0, -1 / l, 1;
  const Eigen::Matrix<double, 6, 6> Ke = T.transpose() * sub.natural_stiffness() * T;
  for (int i = 0; i + 1 < c.nodes(); ++i) K.block<6, 6>(3 * i, 3 * i) += Ke;
  for (int i = 0; i < c.nodes(); ++i)
    f[3 * i + 1] = c.mass[static_cast<size_t>(i)] * a(c.station[static_cast<size_t>(i)]);
  std::vector<int> free;
  for (int k = 0; k < n; ++k) {
    if (k != 0 && k != 1 && k != n - 2) free.push_back(k);
  }
  Eigen::MatrixXd Kf(free.size(), free.size());
  Eigen::VectorXd ff(free.size());
  for (size_t i = 0; i < free.size(); ++i) {
    ff[static_cast<Eigen::Index>(i)] = f[free[i]];
    for (size_t j = 0; j < free.size(); ++j)
      Kf(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = K(free[i], free[j]);
  }
  const Eigen::VectorXd u = Kf.ldlt().solve(ff);
  const int mid = (c.nodes() - 1) / 2;  // an even number of sub-elements below
  EXPECT_EQ(2 * mid, c.nodes() - 1);
  for (size_t i = 0; i < free.size(); ++i) {
    if (free[i] == 3 * mid + 1) return u[static_cast<Eigen::Index>(i)];
  }
  return NAN;
}

double uniform(double) {
  return 1.0;
}
double exponential(double x) {
  return std::exp(x / kL);
}

// Midspan deflection of the simply supported Timoshenko beam under the load
// rhoA a(x): the integral of its Green's function x (3 L^2 - 4 x^2) /
// (48 EI) + x / (2 kappa G A) (mirrored for x > L / 2) times the load, by
// composite Simpson on 2 x 20000 panels (error ~ 1e-19 relative).
double exact_midspan(double (*a)(double)) {
  auto green = [](double x) {
    const double s = std::min(x, kL - x);
    return s * (3 * kL * kL - 4 * s * s) / (48 * kSection.EI()) + s / (2 * kSection.kGA());
  };
  const int m = 20000;  // per half
  const double h = kL / (2 * m);
  double sum = 0;
  for (int half = 0; half < 2; ++half) {
    for (int k = 0; k <= m; ++k) {
      const double x = half * kL / 2 + k * h, w = (k == 0 || k == m) ? 1 : (k % 2 ? 4 : 2);
      sum += w * green(x) * kSection.rhoA() * a(x);
    }
  }
  return sum * h / 3;
}

TEST(CorotationalLoads, LumpingErrorOfTheTwoNodeElementIsTheTrapezoidRule) {
  // Uniform load q: the exact Timoshenko elements are nodally exact under
  // point loads, so the midspan deflection is the trapezoidal rule of the
  // Green's function, x (3 L^2 - 4 x^2) / (48 EI) + x / (2 kappa G A) on each
  // half. Euler-Maclaurin (f''' constant: the h^2 term only):
  // w_h - w = -q h^2 L^2 / (96 EI) exactly; the shear part is linear, exact.
  // The 3-node element's Simpson rule is exact for this cubic: w_h = w.
  const double q = kSection.rhoA(), EI = kSection.EI();
  const double exact = 5 * q * std::pow(kL, 4) / (384 * EI) + q * kL * kL / (8 * kSection.kGA());
  EXPECT_NEAR(exact_midspan(uniform), exact, 1e-14 * exact);  // the quadrature below
  for (int n : {2, 4, 8, 16}) {
    const double h = kL / n;
    const double lumped = midspan_under_load(CorotationalElementKind::two_node_lumped, n, uniform);
    const double lobatto = midspan_under_load(CorotationalElementKind::three_node_lobatto, n, uniform);
    // Rounding of the solve: cond(K) eps ~ 1e-10 relative at n = 16.
    EXPECT_NEAR(lumped - exact, -q * h * h * kL * kL / (96 * EI), 1e-10 * exact) << n;
    EXPECT_NEAR(lobatto, exact, 1e-10 * exact) << n;
  }
}

// Least-squares slope of log(error) against log(n).
double fitted_order(const std::vector<int>& n, const std::vector<double>& e, double* spread) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double m = static_cast<double>(n.size());
  for (size_t i = 0; i < n.size(); ++i) {
    const double x = std::log(n[i]), y = std::log(std::abs(e[i]));
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double slope = -(m * sxy - sx * sy) / (m * sxx - sx * sx);
  *spread = 0;  // largest departure of a local order from the fit
  for (size_t i = 0; i + 1 < n.size(); ++i) {
    const double local = std::log(std::abs(e[i] / e[i + 1])) / std::log(static_cast<double>(n[i + 1]) / n[i]);
    *spread = std::max(*spread, std::abs(local - slope));
  }
  return slope;
}

TEST(CorotationalLoads, ConvergenceOrderOfBothElements) {
  // A load rhoA exp(x / L), neither symmetric nor zero at the ends: the
  // trapezoid converges like h^2, Simpson like h^4 (Euler-Maclaurin); the
  // fitted order must be within the spread of the local orders (the share
  // of the next terms) of 2 and 4, and that spread small.
  const double exact = exact_midspan(exponential);
  const std::vector<int> n = {4, 8, 16, 32};
  for (CorotationalElementKind kind :
       {CorotationalElementKind::two_node_lumped, CorotationalElementKind::three_node_lobatto}) {
    std::vector<double> e;
    for (int k : n) e.push_back(midspan_under_load(kind, k, exponential) / exact - 1);
    double spread = 0;
    const double p = fitted_order(n, e, &spread);
    const double expected = kind == CorotationalElementKind::two_node_lumped ? 2 : 4;
    std::printf("%s: errors %.3g %.3g %.3g %.3g, order %.4f (local orders within %.2g)\n", element_name(kind).c_str(),
                e[0], e[1], e[2], e[3], p, spread);
    EXPECT_NEAR(p, expected, std::max(spread, 0.02));
    EXPECT_LT(spread, 0.1);  // in the asymptotic range
  }
}

TEST(CorotationalDeflection, FromTheChordAtNodesAndBetween) {
  // A beam bent into the cubic v = c x^2 (L - x) / L^2 relative to the
  // x axis, then turned and moved rigidly: the deflection from the chord is
  // the node's at a node, and the Hermite cubic is exact between nodes
  // (v is cubic) up to second order in the slopes (|v'|^2 ~ 2e-7 relative).
  const double c = 1e-4, turn = 0.6;
  auto v = [&](double x) { return c * x * x * (kL - x) / (kL * kL); };
  auto dv = [&](double x) { return c * (2 * x * kL - 3 * x * x) / (kL * kL); };
  const CorotationalLayout lay = corotational_layout(kSection, kL, 3, CorotationalElementKind::two_node_lumped);
  std::vector<PlanarNode> nodes;
  for (int i = 0; i < lay.nodes(); ++i) {
    const double x = lay.station[static_cast<size_t>(i)], y = v(x);
    nodes.push_back(node(1 + std::cos(turn) * x - std::sin(turn) * y, 2 + std::sin(turn) * x + std::cos(turn) * y,
                         turn + std::atan(dv(x))));
  }
  EXPECT_NEAR(deflection_from_chord(lay, nodes, lay.station[1]), v(lay.station[1]), 1e-15);
  EXPECT_NEAR(deflection_from_chord(lay, nodes, kL / 2), v(kL / 2), 1e-6 * c);
  EXPECT_THROW(deflection_from_chord(lay, nodes, 2 * kL), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::fe
