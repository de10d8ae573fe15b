// Natural frequencies of the rod at rest against closed forms, with the
// convergence order measured on n, 2n, 4n, ... elements.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "analytic/timoshenko_beam.h"
#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank {
namespace {

const fe::BeamSection kSection(2.0684e11, 0.3, 0.85, 7747.96, 1.6129e-4, 1.35492e-10);
constexpr double kL = 0.254, kR = 0.0508;

// Frequencies at rest split into axial and bending modes (by the share of
// kinetic energy in the u dofs: at rest the two families decouple exactly).
struct Modes {
  std::vector<double> axial, bending;
};

Modes modes(int n, fe::BoundaryCondition bc, fe::MassModel mass = fe::MassModel::consistent,
            const fe::BeamSection& section = kSection) {
  mechanism::PeriodicModelOptions o;
  o.bc = bc;
  o.mass = mass;
  const mechanism::PeriodicModel m(fe::RodMesh(section, kL, n), mechanism::SliderCrankKinematics(kR, kL), o);
  Eigen::MatrixXd shapes;
  const Eigen::VectorXd w = m.natural_frequencies(&shapes);
  Modes out;
  for (int i = 0; i < w.size(); ++i) {
    double axial = 0;
    for (int d = 0; d < m.size(); ++d) {
      if (m.dofs().names[static_cast<size_t>(d)][0] == 'u') axial += shapes(d, i) * shapes(d, i);
    }
    (axial > 0.5 * shapes.col(i).squaredNorm() ? out.axial : out.bending).push_back(w(i));
  }
  return out;
}

std::vector<double> orders(const std::vector<double>& errors) {
  std::vector<double> p;
  for (size_t i = 1; i < errors.size(); ++i) p.push_back(std::log2(errors[i - 1] / errors[i]));
  return p;
}

TEST(Modes, PinnedBendingConvergesToTimoshenkoWithFallingOrder) {
  // For elements much longer than the shear length sqrt(EI / kGA) = 1.6 mm
  // the element is the cubic Hermite (Euler-Bernoulli-like) element, whose
  // frequency error is O(l^4); as l approaches the shear length the
  // quadratic rotation / constant shear field takes over and the error is
  // O(l^2). So the measured order falls from about 4 towards 2.
  const std::vector<int> ns = {4, 8, 16, 32, 64, 128};
  for (int mode = 1; mode <= 2; ++mode) {
    const double exact = analytic::timoshenko_pinned_bending(kSection, kL, mode);
    std::vector<double> err;
    for (int n : ns) {
      const double w = modes(n, fe::BoundaryCondition::pinned).bending[static_cast<size_t>(mode - 1)];
      EXPECT_GT(w, exact) << "consistent mass converges from above, n = " << n;
      err.push_back((w - exact) / exact);
    }
    const std::vector<double> p = orders(err);
    EXPECT_GT(p.front(), 3.5) << "mode " << mode;
    EXPECT_LT(p.front(), 4.3) << "mode " << mode;
    EXPECT_GT(p.back(), 1.9) << "mode " << mode;
    EXPECT_LT(p.back(), 2.3) << "mode " << mode;
    for (size_t i = 1; i < p.size(); ++i) EXPECT_LT(p[i], p[i - 1] + 0.05) << "order falls, mode " << mode;
    EXPECT_LT(err.back(), 2e-7);
  }
  // The seed's default mesh (4 elements): within 3e-4 of the closed form.
  EXPECT_NEAR(modes(4, fe::BoundaryCondition::pinned).bending[0] / analytic::timoshenko_pinned_bending(kSection, kL, 1),
              1.0, 3e-4);
}

TEST(Modes, EulerBernoulliLimitMatchesItsClosedForm) {
  // Without shear deformation (Phi = 0) the element is the Hermite cubic
  // with psi = v', and the consistent mass keeps rhoI psi^2: the pinned
  // Rayleigh beam, w_m = k^2 sqrt(EI / rhoA) / sqrt(1 + (I / A) k^2),
  // k = m pi / L. Hermite elements converge like l^4; the shear-rigid beam
  // is stiffer than Timoshenko's by ~ EI k^2 / (2 kGA) (2e-4 for mode 1).
  const fe::BeamSection eb = kSection.without_shear();
  EXPECT_FALSE(eb.shear_deformation());
  for (int mode = 1; mode <= 2; ++mode) {
    const double k = mode * M_PI / kL;
    const double exact = k * k * std::sqrt(eb.EI() / eb.rhoA()) / std::sqrt(1 + eb.I() / eb.A() * k * k);
    std::vector<double> err;
    for (int n : {4, 8, 16, 32}) {
      const double w = modes(n, fe::BoundaryCondition::pinned, fe::MassModel::consistent, eb).bending[size_t(mode - 1)];
      err.push_back(w / exact - 1);
    }
    const std::vector<double> p = orders(err);
    std::printf("Euler-Bernoulli mode %d: errors %.3g %.3g %.3g %.3g, orders %.2f %.2f %.2f\n", mode, err[0], err[1],
                err[2], err[3], p[0], p[1], p[2]);
    EXPECT_NEAR(p.back(), 4, 0.1);  // the Hermite element's order, asymptotically
    // Mode m on n elements errs like mode 1 on n / m (6.5e-8 and 1.0e-6 on 32).
    EXPECT_LT(std::abs(err.back()), 1.5e-6 * std::pow(mode / 2.0, 4));
    const double timoshenko = modes(32, fe::BoundaryCondition::pinned).bending[size_t(mode - 1)];
    EXPECT_GT(exact / timoshenko - 1, 0.5 * eb.EI() * k * k / (2 * kSection.kGA()));  // shear softens
  }
}

TEST(Modes, AxialFixedFreeAndFixedFixedConvergeAtOrderTwo) {
  // Linear axial elements: frequency error O(l^2), from above with the
  // consistent mass and from below with the lumped mass (Cook et al.,
  // Concepts and Applications of FEA, 4th ed., sec. 11.5).
  const double E = kSection.E(), rho = kSection.rho();
  struct Case {
    fe::BoundaryCondition bc;
    double exact;
  };
  const Case cases[] = {{fe::BoundaryCondition::slider, analytic::axial_fixed_free(E, rho, kL, 1)},
                        {fe::BoundaryCondition::pinned, analytic::axial_fixed_fixed(E, rho, kL, 1)}};
  for (const Case& c : cases) {
    for (fe::MassModel mass : {fe::MassModel::consistent, fe::MassModel::lumped}) {
      std::vector<double> err;
      for (int n : {4, 8, 16, 32, 64}) {
        const double w = modes(n, c.bc, mass).axial.at(0);
        err.push_back(std::abs(w - c.exact) / c.exact);
        if (mass == fe::MassModel::consistent)
          EXPECT_GT(w, c.exact);
        else
          EXPECT_LT(w, c.exact);
      }
      for (double p : orders(err)) {
        EXPECT_NEAR(p, 2.0, 0.05) << fe::to_string(c.bc) << " " << fe::to_string(mass);
      }
    }
  }
}

TEST(Modes, SliderChangesAxialModesAndKeepsBending) {
  // At rest tan(phi) = 0, so the slider condition is v_B = 0 with u_B free:
  // bending sees the same supports as pinned (identical frequencies), while
  // the axial rod becomes fixed-free (about half the fixed-fixed frequency).
  const Modes slider = modes(8, fe::BoundaryCondition::slider);
  const Modes pinned = modes(8, fe::BoundaryCondition::pinned);
  ASSERT_GE(slider.bending.size(), 4u);
  // Equal up to the eigensolver's rounding on two problems of different size
  // (eps times the spread of the eigenvalues, ~ 1e-16 * (w_max / w_1)^2 ~ 1e-10).
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(slider.bending[i], pinned.bending[i], 1e-10 * pinned.bending[i]);
  }
  EXPECT_NEAR(slider.axial[0] / pinned.axial[0], 0.5, 0.01);
  EXPECT_EQ(slider.axial.size(), pinned.axial.size() + 1);  // u_B is a dof
}

}  // namespace
}  // namespace flexcrank
