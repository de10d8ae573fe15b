// Modal reduction (Craig-Bampton: fixed-interface modes plus the slider-end
// constraint mode): the basis, the change-of-basis limit, convergence in the
// number of modes, and the Floquet multiplier of the reduced model.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/radau.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/model_loader.h"
#include "support/bundled_models.h"

namespace flexcrank::hb {
namespace {

using mechanism::Kinematics;

model::MechanismSpec seed(fe::BoundaryCondition bc, int elements, int modes) {
  model::MechanismSpec s = flexcrank::testing::bundled();
  s.bc = bc;
  s.elements = elements;
  s.modes = modes;
  return s;
}

PeriodicSolution solve(const mechanism::PeriodicModel& m, double Omega, int H) {
  const HbResult r = HarmonicBalance(m, Kinematics::exact, H).solve(Omega);
  EXPECT_EQ(r.status, HbStatus::ok);
  return r.solution;
}

class ModalReduction : public ::testing::TestWithParam<fe::BoundaryCondition> {};

TEST_P(ModalReduction, BasisIsCraigBampton) {
  const bool slider = GetParam() == fe::BoundaryCondition::slider;
  const mechanism::PeriodicModel m = model::make_periodic_model(seed(GetParam(), 8, 5));
  ASSERT_TRUE(m.reduced());
  EXPECT_EQ(m.dofs().size(), 24 - (slider ? 0 : 1));
  const Eigen::MatrixXd& T = m.basis();
  ASSERT_EQ(T.rows(), m.dofs().size());
  ASSERT_EQ(T.cols(), m.size());
  // 5 modes, at most 4 load statics (+2 end couplings for the slider), the
  // slider-end constraint mode.
  std::printf("%s: 5 modes -> %d coordinates\n", fe::to_string(GetParam()), m.size());
  EXPECT_GT(m.size(), 5 + (slider ? 1 : 0));
  EXPECT_LE(m.size(), 5 + (slider ? 7 : 4));
  // The first columns are the fixed-interface modes at rest: K phi = w^2 M phi.
  const Eigen::VectorXd w = model::make_periodic_model(seed(GetParam(), 8, 0)).natural_frequencies();
  Eigen::MatrixXd M, C, K;
  Eigen::VectorXd F;
  const mechanism::PeriodicModel full = model::make_periodic_model(seed(GetParam(), 8, 0));
  full.evaluate(0, 1e-300, mechanism::Kinematics::exact, M, C, K, F);  // theta = 0, Omega -> 0: at rest
  for (int j = 0; j < 5; ++j) {
    const double w2 = T.col(j).dot(K * T.col(j)) / T.col(j).dot(M * T.col(j));
    Eigen::VectorXd residual = K * T.col(j) - w2 * (M * T.col(j));
    if (slider) residual(m.dofs().tip_u) = 0;  // the fixed interface carries a reaction
    EXPECT_LT(residual.norm(), 1e-8 * (K * T.col(j)).norm()) << j;
    EXPECT_GE(std::sqrt(w2), w(0) * (1 - 1e-12)) << j;  // fixed-interface modes are stiffer than the free ones
  }
  if (slider) {
    // Every column but the last has u_B = 0; the constraint mode has u_B = 1.
    for (int j = 0; j + 1 < m.size(); ++j) EXPECT_EQ(T(m.dofs().tip_u, j), 0.0);
    EXPECT_EQ(T(m.dofs().tip_u, m.size() - 1), 1.0);
  }
  // Round trip x = T y -> y (least squares is exact on the span).
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(m.size(), 1, 2);
  EXPECT_LT((m.to_coordinates(T * y) - y).norm(), 1e-12 * y.norm());
}

TEST_P(ModalReduction, AllModesIsAChangeOfBasis) {
  // Keeping every interior mode spans the whole space: the answer equals
  // the full model's to round-off (condition of the solve ~1e6 x 1e-16).
  const int n = 6;
  const model::MechanismSpec full = seed(GetParam(), n, 0), all = seed(GetParam(), n, 3 * n - 1);
  const mechanism::PeriodicModel mf = model::make_periodic_model(full), ma = model::make_periodic_model(all);
  const double err = harmonic_error(solve(ma, full.Omega, 12), solve(mf, full.Omega, 12));
  std::printf("%s: all %d modes against the full model: %.3g\n", fe::to_string(GetParam()), 3 * n - 1, err);
  EXPECT_LT(err, 1e-9);
  // The natural frequencies are the same too.
  EXPECT_LT(
      (ma.natural_frequencies() - mf.natural_frequencies()).cwiseAbs().maxCoeff() / mf.natural_frequencies().maxCoeff(),
      1e-10);
}

TEST_P(ModalReduction, ConvergesInTheNumberOfModes) {
  // The response is quasi-static for the modes far above the forcing
  // harmonics (k Omega, k <= 12, against the lowest interior mode at
  // ~ 700 rad/s): their static part is in the basis (load statics and the
  // end's constraint mode), what is left of mode j is its dynamic remainder,
  // (k Omega / w_j)^2 of its static share. So the error falls fast as modes
  // are added (measured 3e-6, 3e-7, 1e-8 for 1, 2, 4 modes on 16 elements,
  // 47 interior dofs) and 1e-6 takes 2 modes; down to round-off (~1e-11).
  const int n = 16;
  const model::MechanismSpec s = seed(GetParam(), n, 0);
  const PeriodicSolution ref = solve(model::make_periodic_model(s), s.Omega, 12);
  double previous = INFINITY;
  int reached = -1;
  for (int k : {1, 2, 4, 8, 16, 32}) {
    const PeriodicSolution r = solve(model::make_periodic_model(seed(GetParam(), n, k)), s.Omega, 12);
    const double err = harmonic_error(r, ref);
    std::printf("%s: %2d modes: %.3g\n", fe::to_string(GetParam()), k, err);
    EXPECT_LT(err, previous * 1.01) << k << " modes";
    previous = err;
    if (reached < 0 && err < 1e-6) reached = k;
  }
  EXPECT_GT(reached, 0);
  EXPECT_LE(reached, 2);
  EXPECT_LT(previous, 1e-10);
}

TEST_P(ModalReduction, FloquetMultiplierOfTheLightlyDampedRod) {
  // The largest multiplier belongs to the least-damped (lowest) mode: a
  // reduced model keeping it reproduces the full model's multiplier.
  model::MechanismSpec s = seed(GetParam(), 8, 0);
  s.rayleigh_alpha = 0;
  s.rayleigh_beta = 1e-6;
  const mechanism::PeriodicModel mf = model::make_periodic_model(s);
  s.modes = 4;
  const mechanism::PeriodicModel mr = model::make_periodic_model(s);
  SteadyStateOptions o;
  const SteadyState full = solve_steady_state(HarmonicBalance(mf, Kinematics::exact, 12), s.Omega, o);
  const SteadyState red = solve_steady_state(HarmonicBalance(mr, Kinematics::exact, 12), s.Omega, o);
  ASSERT_TRUE(full.has_floquet && red.has_floquet);
  std::printf("%s: largest Floquet multiplier full %.10g, 4 modes %.10g\n", fe::to_string(GetParam()),
              full.floquet.max_multiplier, red.floquet.max_multiplier);
  EXPECT_NEAR(red.floquet.max_multiplier, full.floquet.max_multiplier, 1e-4 * full.floquet.max_multiplier);
}

// Quasi-static shapes (docs/model.md "Quasi-static shapes"): 16 elements,
// 1 mode, the interior Ritz vectors above 2.5e4 rad/s lose their inertia
// (slider end: 3 of 7, at 9.9e4, 2.1e5, 2.6e5 rad/s; pinned: 2 of 5).
mechanism::PeriodicModel quasi_static(fe::BoundaryCondition bc, double cut) {
  model::MechanismSpec s = seed(bc, 16, 1);
  s.quasi_static_above = cut;
  return model::make_periodic_model(s);
}

TEST_P(ModalReduction, QuasiStaticShapesKeepTheReducedAnswer) {
  // What is dropped is the shapes' inertia, (k Omega / w)^2 <= (12 x 100 /
  // 9.9e4)^2 = 1.5e-4 of their own response, itself a small part of the
  // answer (the statics' correction to the 1-mode model is ~3e-6): measured
  // 3e-10. Bound 1e-8, 300 times below the 1-mode reduction's own error.
  const mechanism::PeriodicModel r = model::make_periodic_model(seed(GetParam(), 16, 1));
  const mechanism::PeriodicModel q = quasi_static(GetParam(), 2.5e4);
  ASSERT_EQ(q.size(), r.size());
  EXPECT_EQ(q.quasi_static(), GetParam() == fe::BoundaryCondition::slider ? 3 : 2);
  const int n = q.size(), ns = q.quasi_static();
  // The shapes have u_B = 0 and no mass rows or columns.
  if (GetParam() == fe::BoundaryCondition::slider) {
    EXPECT_EQ(q.basis().row(q.dofs().tip_u).tail(ns).cwiseAbs().maxCoeff(), 0.0);
  }
  for (const mechanism::MatrixTerm& t : q.mass_terms()) {
    EXPECT_EQ(t.B.bottomRows(ns).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(t.B.rightCols(ns).cwiseAbs().maxCoeff(), 0.0);
  }
  const Eigen::MatrixXd a = solve(q, 100, 16).harmonic_amplitudes(), b = solve(r, 100, 16).harmonic_amplitudes();
  const double d = (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
  std::printf("%s: %d of %d coordinates quasi-static, change %.3g\n", fe::to_string(GetParam()), ns, n, d);
  EXPECT_LT(d, 1e-8);
}

TEST_P(ModalReduction, QuasiStaticModelIntegratesToItsHarmonicBalance) {
  // The singular mass matrix in the time domain: Radau IIA (stiffly
  // accurate, so index-1 safe) on the same equations gives hb's steady
  // state to the integrator's error (2000 steps per period: ~1e-14).
  const mechanism::PeriodicModel q = quasi_static(GetParam(), 2.5e4);
  const PeriodicSolution h = solve(q, 100, 12);
  const mechanism::PeriodicModelAtSpeed sys(q, 100, Kinematics::exact);
  PeriodicSolution t = time_domain_steady_state(sys, 2000, 12, {});
  t.coefficients = q.to_dofs(t.coefficients);
  const double d = harmonic_error(t, h);
  std::printf("%s: Radau against hb %.3g\n", fe::to_string(GetParam()), d);
  EXPECT_LT(d, 1e-11);
}

TEST_P(ModalReduction, QuasiStaticShapesLiftTheExplicitStepLimit) {
  // The shapes relax at the damping's rate (~1/beta) instead of beta w^2:
  // the explicit Euler limit grows from 1.5e-8 s (the stiffest statics,
  // 2.6e5 rad/s) to what the kept shapes allow. Slider end: the constraint
  // mode (3.2e4 rad/s, u_B != 0, never quasi-static) sets 8.1e-7 s, the
  // overdamped 2 / (beta w^2) = 9.8e-7 s less its coupling (its frequency
  // with the shapes held, 3.5e4 rad/s); pinned: the kept Ritz vectors, below
  // the cut (2.3e-5 s).
  const mechanism::PeriodicModel r = model::make_periodic_model(seed(GetParam(), 16, 1));
  const mechanism::PeriodicModel q = quasi_static(GetParam(), 2.5e4);
  const double hr = r.explicit_euler_step_limit(0, 100, Kinematics::exact);
  const double hq = q.explicit_euler_step_limit(0, 100, Kinematics::exact);
  const double wmax = q.natural_frequencies().maxCoeff();
  std::printf("%s: explicit Euler limit %.3g s -> %.3g s (x %.0f); largest kept frequency %.4g rad/s\n",
              fe::to_string(GetParam()), hr, hq, hq / hr, wmax);
  EXPECT_GT(hq, 30 * hr);
  EXPECT_LT(wmax, GetParam() == fe::BoundaryCondition::slider ? 4e4 : 2.5e4);
  // The frozen eigenvalues of the (x_d, x_d', x_s) system: as many as states.
  EXPECT_EQ(q.frozen_eigenvalues(0, 100, Kinematics::exact).size(), 2 * q.size() - q.quasi_static());
}

INSTANTIATE_TEST_SUITE_P(BothEnds, ModalReduction,
                         ::testing::Values(fe::BoundaryCondition::slider, fe::BoundaryCondition::pinned),
                         [](const auto& p) { return std::string(fe::to_string(p.param)); });

TEST(ModalReductionInput, RejectsMoreModesThanTheMeshHas) {
  model::MechanismSpec s = seed(fe::BoundaryCondition::slider, 2, 6);
  EXPECT_THROW(model::make_periodic_model(s), std::invalid_argument);
  s.modes = 5;
  EXPECT_NO_THROW(model::make_periodic_model(s));
}

TEST(ModalReductionInput, QuasiStaticShapesNeedReductionAndDamping) {
  const mechanism::PeriodicModel r = model::make_periodic_model(seed(fe::BoundaryCondition::slider, 4, 1));
  mechanism::PeriodicModelOptions o = r.options();
  o.quasi_static_above = 3e4;
  EXPECT_NO_THROW(mechanism::PeriodicModel(r.mesh(), r.kinematics(), o));
  o.modes = 0;
  EXPECT_THROW(mechanism::PeriodicModel(r.mesh(), r.kinematics(), o), std::invalid_argument);
  o.modes = 1;
  o.rayleigh_alpha = o.rayleigh_beta = 0;
  EXPECT_THROW(mechanism::PeriodicModel(r.mesh(), r.kinematics(), o), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::hb
