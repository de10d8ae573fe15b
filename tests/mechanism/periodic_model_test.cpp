// The reduced periodic system against an independent computation from
// the kinetic energy of docs/model.md: absolute positions of the rod's material points
// (or the lumped node masses) and of the slider, differentiated numerically
// in time, give the generalised inertia forces; adding the elastic and
// Rayleigh forces and reducing with the slider condition must reproduce
// M_r x'' + C_r x' + K_r x - F_r for any motion x(t).
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::mechanism {
namespace {

const fe::BeamSection kSection(2.0684e11, 0.3, 0.85, 7747.96, 1.6129e-4, 1.35492e-10);
constexpr double kL = 0.254;

struct Case {
  fe::MassModel mass;
  fe::BoundaryCondition bc;
  double lambda, Omega, M4;
};

PeriodicModel make(const Case& s, bool geometric = false, int n = 3) {
  PeriodicModelOptions o;
  o.mass = s.mass;
  o.bc = s.bc;
  o.slider_mass = s.M4;
  o.rayleigh_alpha = 0.3;
  o.rayleigh_beta = 2e-6;
  o.geometric_stiffness = geometric;
  return PeriodicModel(fe::RodMesh(kSection, kL, n), SliderCrankKinematics(s.lambda * kL, kL), o);
}

// Full nodal dofs q(t) = T(t) x(t) for the motion x(t) = x0 + x1 dt + x2 dt^2 / 2.
struct Motion {
  Eigen::VectorXd x0, x1, x2;
  double t0;
  Eigen::VectorXd x(double t) const {
    const double d = t - t0;
    return x0 + d * x1 + 0.5 * d * d * x2;
  }
};

Eigen::VectorXd full_q(const PeriodicModel& m, const Eigen::VectorXd& x, double theta) {
  const fe::DofMap& d = m.dofs();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.mesh().dofs());
  for (int i = 0; i < d.size(); ++i) q(d.full_index[static_cast<size_t>(i)]) = x(i);
  if (d.tip_u >= 0) q(d.tip_v_full) = std::tan(m.kinematics().exact(theta).phi) * x(d.tip_u);
  return q;
}

// Material "points" carrying inertia: (element, xi, translational mass,
// rotary inertia) for the consistent model (4-point Gauss per element), or
// the node masses for the lumped one; plus the slider point mass at B.
struct Carrier {
  int element;
  double xi, m, J;
};

std::vector<Carrier> carriers(const PeriodicModel& m) {
  const int n = m.mesh().elements();
  const double l = m.mesh().length() / n, rhoA = kSection.rhoA(), rhoI = kSection.rhoI();
  std::vector<Carrier> c;
  if (m.options().mass == fe::MassModel::consistent) {
    const double g[4] = {0.861136311594052575224, 0.339981043584856264803, -0.339981043584856264803,
                         -0.861136311594052575224};
    const double w[4] = {0.347854845137453857373, 0.652145154862546142627, 0.652145154862546142627,
                         0.347854845137453857373};
    for (int e = 0; e < n; ++e) {
      for (int k = 0; k < 4; ++k) c.push_back({e, 0.5 + 0.5 * g[k], 0.5 * w[k] * l * rhoA, 0.5 * w[k] * l * rhoI});
    }
  } else {
    for (int e = 0; e < n; ++e) {
      c.push_back({e, 0.0, 0.5 * l * rhoA, 0.5 * l * rhoI});
      c.push_back({e, 1.0, 0.5 * l * rhoA, 0.5 * l * rhoI});
    }
  }
  if (m.options().slider_mass > 0) c.push_back({n - 1, 1.0, m.options().slider_mass, 0.0});
  return c;
}

// Absolute position (x, y) and angle of a carrier at time t.
Eigen::Vector3d absolute(const PeriodicModel& m, const Carrier& c, const Motion& mo, double Omega, double t) {
  const double th = Omega * t;
  const RigidMotion rm = m.kinematics().exact(th);
  const Eigen::VectorXd q = full_q(m, mo.x(t), th);
  const fe::ElementShape sh = m.mesh().element().shape(c.xi);
  const Eigen::Matrix<double, 6, 1> qe = q.segment<6>(3 * c.element);
  const double s = m.mesh().node_position(c.element) + c.xi * m.mesh().element().length();
  const double u = sh.Nu * qe, v = sh.Nv * qe, psi = sh.Npsi * qe;
  const Eigen::Vector2d A(m.kinematics().r() * std::cos(th), m.kinematics().r() * std::sin(th));
  const Eigen::Vector2d ei(std::cos(rm.phi), -std::sin(rm.phi)), ej(std::sin(rm.phi), std::cos(rm.phi));
  const Eigen::Vector2d P = A + (s + u) * ei + v * ej;
  return Eigen::Vector3d(P.x(), P.y(), psi - rm.phi);
}

// Generalised forces over the full dofs: inertia (from numerical
// accelerations, 4th-order stencil) + K q + Cd q'.
Eigen::VectorXd generalised_force(const PeriodicModel& m, const Motion& mo, double Omega) {
  // dtheta = 2e-3: stencil truncation dtheta^4 / 90 ~ 2e-13, rounding
  // ~ 5 eps / dtheta^2 ~ 3e-10 (relative to the accelerations).
  const double t = mo.t0, h = 2e-3 / Omega;
  const int N = m.mesh().dofs();
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(N);
  const RigidMotion rm = m.kinematics().exact(Omega * t);
  const Eigen::Vector2d ei(std::cos(rm.phi), -std::sin(rm.phi)), ej(std::sin(rm.phi), std::cos(rm.phi));
  for (const Carrier& c : carriers(m)) {
    Eigen::Vector3d p[5];
    for (int k = -2; k <= 2; ++k) p[k + 2] = absolute(m, c, mo, Omega, t + k * h);
    const Eigen::Vector3d acc = (-p[0] + 16 * p[1] - 30 * p[2] + 16 * p[3] - p[4]) / (12 * h * h);
    const fe::ElementShape sh = m.mesh().element().shape(c.xi);
    const double ai = acc.head<2>().dot(ei), aj = acc.head<2>().dot(ej);
    const Eigen::Matrix<double, 6, 1> g =
        c.m * (sh.Nu.transpose() * ai + sh.Nv.transpose() * aj) + c.J * sh.Npsi.transpose() * acc(2);
    Q.segment<6>(3 * c.element) += g;
  }
  // Deformation rate by a 4th-order central difference of q(t).
  Eigen::VectorXd qm2 = full_q(m, mo.x(t - 2 * h), Omega * (t - 2 * h));
  Eigen::VectorXd qm1 = full_q(m, mo.x(t - h), Omega * (t - h));
  Eigen::VectorXd qp1 = full_q(m, mo.x(t + h), Omega * (t + h));
  Eigen::VectorXd qp2 = full_q(m, mo.x(t + 2 * h), Omega * (t + 2 * h));
  const Eigen::VectorXd qdot = (qm2 - 8 * qm1 + 8 * qp1 - qp2) / (12 * h);
  Q += m.rod().K * full_q(m, mo.x(t), Omega * t) + m.rayleigh_damping() * qdot;
  return Q;
}

// Reduce with the virtual displacements dq = T dx (T = T0 + tan(phi) E').
Eigen::VectorXd reduce(const PeriodicModel& m, const Eigen::VectorXd& Q, double theta) {
  const fe::DofMap& d = m.dofs();
  Eigen::VectorXd r(d.size());
  for (int i = 0; i < d.size(); ++i) r(i) = Q(d.full_index[static_cast<size_t>(i)]);
  if (d.tip_u >= 0) r(d.tip_u) += std::tan(m.kinematics().exact(theta).phi) * Q(d.tip_v_full);
  return r;
}

class InertiaTerms : public ::testing::TestWithParam<Case> {};

TEST_P(InertiaTerms, ReducedSystemMatchesAbsoluteKinematics) {
  const Case s = GetParam();
  const PeriodicModel m = make(s);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (double th0 : {0.3, 1.9, 4.0}) {
    Motion mo;
    mo.t0 = th0 / s.Omega;
    const int n = m.size();
    mo.x0 = Eigen::VectorXd::NullaryExpr(n, [&] { return 1e-3 * U(rng); });
    mo.x1 = Eigen::VectorXd::NullaryExpr(n, [&] { return 1e-3 * s.Omega * U(rng); });
    mo.x2 = Eigen::VectorXd::NullaryExpr(n, [&] { return 1e-3 * s.Omega * s.Omega * U(rng); });
    Eigen::MatrixXd M, C, K;
    Eigen::VectorXd F;
    m.evaluate(mo.t0, s.Omega, Kinematics::exact, M, C, K, F);
    const Eigen::VectorXd lhs = M * mo.x2 + C * mo.x1 + K * mo.x0 - F;
    const Eigen::VectorXd rhs = reduce(m, generalised_force(m, mo, s.Omega), th0);
    // Scale: the largest single contribution. Tolerance: the stencils'
    // rounding (3e-10 of the accelerations, which include the rigid ones).
    const double scale = std::max({(M * mo.x2).norm(), (K * mo.x0).norm(), F.norm()});
    EXPECT_LT((lhs - rhs).norm(), 1e-8 * scale) << "theta = " << th0;
  }
}

INSTANTIATE_TEST_SUITE_P(
    MassAndBoundary, InertiaTerms,
    ::testing::Values(Case{fe::MassModel::consistent, fe::BoundaryCondition::slider, 0.5, 100, 0.0},
                      Case{fe::MassModel::consistent, fe::BoundaryCondition::slider, 0.3, 1000, 0.2},
                      Case{fe::MassModel::consistent, fe::BoundaryCondition::pinned, 0.5, 300, 0.0},
                      Case{fe::MassModel::lumped, fe::BoundaryCondition::slider, 0.5, 100, 0.1},
                      Case{fe::MassModel::lumped, fe::BoundaryCondition::pinned, 0.2, 1000, 0.0}));

TEST(GeometricStiffness, AxialForceMatchesRigidInverseDynamics) {
  // K_G = int N(s,t) N_v'^T N_v' ds with N from docs/model.md. Independent N: the
  // rigid rod's accelerations (numerical, from absolute positions), the
  // slider's force on the rod from the slider's X equation and the rod's
  // moment balance about A, and N(s) = R_B . e_i - int_s^L rhoA a . e_i.
  for (double M4 : {0.0, 0.3}) {
    const Case s{fe::MassModel::consistent, fe::BoundaryCondition::slider, 0.4, 500, M4};
    const PeriodicModel on = make(s, true, 4), off = make(s, false, 4);
    const double rhoA = kSection.rhoA(), rhoI = kSection.rhoI(), L = kL;
    for (double th : {0.4, 2.2, 5.1}) {
      const double t = th / s.Omega, h = 2e-3 / s.Omega;  // as above
      const SliderCrankKinematics& k = on.kinematics();
      auto point = [&](double sarc, double tt) {
        const RigidMotion r = k.exact(s.Omega * tt);
        return Eigen::Vector2d(k.r() * std::cos(s.Omega * tt) + sarc * std::cos(r.phi),
                               k.r() * std::sin(s.Omega * tt) - sarc * std::sin(r.phi));
      };
      auto accel = [&](double sarc) {
        return Eigen::Vector2d((-point(sarc, t - 2 * h) + 16 * point(sarc, t - h) - 30 * point(sarc, t) +
                                16 * point(sarc, t + h) - point(sarc, t + 2 * h)) /
                               (12 * h * h));
      };
      auto angle_acc = [&] {
        auto a = [&](double tt) { return -k.exact(s.Omega * tt).phi; };
        return (-a(t - 2 * h) + 16 * a(t - h) - 30 * a(t) + 16 * a(t + h) - a(t + 2 * h)) / (12 * h * h);
      };
      const RigidMotion r = k.exact(th);
      const Eigen::Vector2d ei(std::cos(r.phi), -std::sin(r.phi)), ej(std::sin(r.phi), std::cos(r.phi));
      // Gauss-Legendre on [0, L] with 40 points for the integrals of a.
      Eigen::VectorXd gx, gw;
      {
        const int G = 40;
        Eigen::MatrixXd J = Eigen::MatrixXd::Zero(G, G);
        for (int i = 1; i < G; ++i) J(i, i - 1) = J(i - 1, i) = i / std::sqrt(4.0 * i * i - 1);
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
        gx = 0.5 * L * (es.eigenvalues().array() + 1).matrix();
        gw = (L * es.eigenvectors().row(0).transpose().array().square()).matrix();
      }
      // Moment about A: L R_Bj = int s rhoA a_j ds + rhoI L (angle)''.
      double moment = 0;
      for (int g = 0; g < gx.size(); ++g) moment += gw(g) * gx(g) * rhoA * accel(gx(g)).dot(ej);
      const double RBj = (moment + rhoI * L * angle_acc()) / L;
      const double RBx = -M4 * accel(L).x();
      // R_B = (RBx, RBy) with R_B . e_j = RBj.
      const double RBy = (RBj - RBx * ej.x()) / ej.y();
      const Eigen::Vector2d RB(RBx, RBy);
      auto N = [&](double sarc) {
        double integral = 0;  // int_s^L rhoA a_i, by a 40-point rule on [s, L]
        for (int g = 0; g < gx.size(); ++g) {
          const double x = sarc + (L - sarc) * gx(g) / L;
          integral += (L - sarc) / L * gw(g) * rhoA * accel(x).dot(ei);
        }
        return RB.dot(ei) - integral;
      };
      // Energy of K_G for a random deformation: x^T (K_on - K_off) x against
      // int N v'^2 ds over the mesh (exact 4-point Gauss per element).
      Eigen::MatrixXd M, Con, Kon, Koff, C;
      Eigen::VectorXd F;
      on.evaluate(t, s.Omega, Kinematics::exact, M, Con, Kon, F);
      off.evaluate(t, s.Omega, Kinematics::exact, M, C, Koff, F);
      const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(on.size(), 0.3, -1.1).array().sin();
      const Eigen::VectorXd q = full_q(on, x, th);
      double energy = 0;
      const double l = L / 4;
      const double gp[4] = {0.861136311594052575224, 0.339981043584856264803, -0.339981043584856264803,
                            -0.861136311594052575224};
      const double gwt[4] = {0.347854845137453857373, 0.652145154862546142627, 0.652145154862546142627,
                             0.347854845137453857373};
      for (int e = 0; e < 4; ++e) {
        for (int g = 0; g < 4; ++g) {
          const double xi = 0.5 + 0.5 * gp[g];
          const double dv = on.mesh().element().shape(xi).dNv * q.segment<6>(3 * e);
          energy += 0.5 * gwt[g] * l * N(e * l + xi * l) * dv * dv;
        }
      }
      const double model_energy = x.dot((Kon - Koff) * x);
      // Tolerance: stencil rounding (3e-10 relative) of the accelerations.
      EXPECT_NEAR(model_energy, energy, 1e-8 * std::abs(energy)) << "theta " << th << " M4 " << M4;
      EXPECT_GT(std::abs(energy), 0.0);
    }
  }
}

TEST(LinearKinematics, IsValuePlusLambdaDerivativeOfEveryEntry) {
  // exact(lambda) - linear(lambda) = O(lambda^2) entry by entry, for each of
  // M, C, K and F: halving lambda divides each difference by 4 (within 10%:
  // the O(lambda^3) rest).
  for (bool geometric : {false, true}) {
    Eigen::Vector4d previous = Eigen::Vector4d::Zero();
    for (double lambda : {0.02, 0.01, 0.005}) {
      const Case s{fe::MassModel::consistent, fe::BoundaryCondition::slider, lambda, 700, 0.2};
      const PeriodicModel m = make(s, geometric);
      Eigen::MatrixXd Me, Ce, Ke, Ml, Cl, Kl;
      Eigen::VectorXd Fe, Fl;
      const double t = 1.3 / s.Omega;
      m.evaluate(t, s.Omega, Kinematics::exact, Me, Ce, Ke, Fe);
      m.evaluate(t, s.Omega, Kinematics::linear, Ml, Cl, Kl, Fl);
      const Eigen::Vector4d d((Me - Ml).norm(), (Ce - Cl).norm(), (Ke - Kl).norm(), (Fe - Fl).norm());
      if (previous(0) > 0) {
        for (int i = 0; i < 4; ++i) {
          EXPECT_NEAR(previous(i) / d(i), 4.0, 0.4) << "MCKF"[i] << " lambda " << lambda;
        }
      }
      previous = d;
    }
  }
}

}  // namespace
}  // namespace flexcrank::mechanism
