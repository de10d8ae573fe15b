// Modal reduction (Craig-Bampton: fixed-interface modes plus the slider-end
// constraint mode): the basis, the change-of-basis limit, convergence in the
// number of modes, and the Floquet multiplier of the reduced model.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/model_loader.h"

namespace flexcrank::hb {
namespace {

using mechanism::Kinematics;

model::MechanismSpec seed(fe::BoundaryCondition bc, int elements, int modes) {
  model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  s.bc = bc;
  s.elements = elements;
  s.modes = modes;
  return s;
}

// Per-harmonic amplitude difference / largest harmonic, over all dofs.
double harmonic_error(const PeriodicSolution& a, const PeriodicSolution& b) {
  const Eigen::MatrixXd A = a.harmonic_amplitudes(), B = b.harmonic_amplitudes();
  return (A - B).cwiseAbs().maxCoeff() / B.cwiseAbs().maxCoeff();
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
  EXPECT_LT((ma.natural_frequencies() - mf.natural_frequencies()).cwiseAbs().maxCoeff() /
                mf.natural_frequencies().maxCoeff(),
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
  s.alpha = 0;
  s.beta = 1e-6;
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

INSTANTIATE_TEST_SUITE_P(BothEnds, ModalReduction,
                         ::testing::Values(fe::BoundaryCondition::slider, fe::BoundaryCondition::pinned),
                         [](const auto& p) { return std::string(fe::to_string(p.param)); });

TEST(ModalReductionInput, RejectsMoreModesThanTheMeshHas) {
  model::MechanismSpec s = seed(fe::BoundaryCondition::slider, 2, 6);
  EXPECT_THROW(model::make_periodic_model(s), std::invalid_argument);
  s.modes = 5;
  EXPECT_NO_THROW(model::make_periodic_model(s));
}

}  // namespace
}  // namespace flexcrank::hb
