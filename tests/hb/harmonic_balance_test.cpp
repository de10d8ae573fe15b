// Harmonic balance against direct time integration of the same periodic ODE,
// convergence in H, the linearisation error, and singular systems.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/radau.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/model_loader.h"
#include "support/bundled_models.h"
#include "support/resonance.h"

namespace flexcrank::hb {
namespace {

using mechanism::Kinematics;

model::MechanismSpec seed(bool light = false) {
  return flexcrank::testing::bundled(light ? "fung_chen_1997_light.urdf" : "fung_chen_1997.urdf");
}

double max_rel_diff(const PeriodicSolution& a, const PeriodicSolution& b) {
  return (a.coefficients - b.coefficients).cwiseAbs().maxCoeff() / b.coefficients.cwiseAbs().maxCoeff();
}

struct TimeCase {
  Kinematics kinematics;
  bool geometric, light;
  double lambda;
  int H;  // harmonics used by HB (stated per case: lambda = 0.5 needs more than 8)
  fe::BoundaryCondition bc;
};

class AgainstTimeIntegration : public ::testing::TestWithParam<TimeCase> {};

TEST_P(AgainstTimeIntegration, AgreesBetterThan1e8) {
  const TimeCase c = GetParam();
  model::MechanismSpec s = seed(c.light);
  s.geometric_stiffness = c.geometric;
  s.r = c.lambda * s.L;
  s.bc = c.bc;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const HarmonicBalance hb(m, c.kinematics, c.H);
  const HbResult r = hb.solve(s.Omega);
  ASSERT_EQ(r.status, HbStatus::ok);
  // Reference: exact shooting with L-stable Radau IIA (order 5); its own
  // error is measured by halving the step and must be far below 1e-8.
  const mechanism::PeriodicModelAtSpeed sys(m, s.Omega, c.kinematics);
  const PeriodicSolution td = time_domain_steady_state(sys, 2000, c.H, m.dofs().names);
  const PeriodicSolution td2 = time_domain_steady_state(sys, 4000, c.H, m.dofs().names);
  ASSERT_LT(max_rel_diff(td, td2), 1e-10);
  EXPECT_LT(max_rel_diff(r.solution, td2), 1e-8) << r.method;
}

INSTANTIATE_TEST_SUITE_P(
    KinematicsAndGeometricStiffness, AgainstTimeIntegration,
    ::testing::Values(TimeCase{Kinematics::exact, false, false, 0.2, 16, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::exact, true, true, 0.2, 16, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::linear, false, false, 0.2, 12, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::linear, true, true, 0.2, 12, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::exact, false, true, 0.5, 24, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::exact, true, false, 0.5, 24, fe::BoundaryCondition::pinned},
                      TimeCase{Kinematics::linear, false, true, 0.5, 24, fe::BoundaryCondition::pinned}));

TEST(HarmonicBalance, ConvergesGeometricallyInHarmonics) {
  // At lambda = 0.5 the truncation error falls like rho^H, rho = 0.268: H = 8
  // is not enough for 1e-8, H = 24 is.
  model::MechanismSpec s = seed();
  s.r = 0.5 * s.L;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const PeriodicSolution ref = HarmonicBalance(m, Kinematics::exact, 40).solve(s.Omega).solution;
  auto error = [&](int H) {
    const PeriodicSolution x = HarmonicBalance(m, Kinematics::exact, H).solve(s.Omega).solution;
    // Compare the common harmonics and count the dropped ones as error.
    PeriodicSolution r = ref;
    r.harmonics = H;
    r.coefficients = ref.coefficients.topRows(2 * H + 1);
    const double dropped = ref.coefficients.bottomRows(2 * (40 - H)).cwiseAbs().maxCoeff();
    return std::max(max_rel_diff(x, r), dropped / ref.coefficients.cwiseAbs().maxCoeff());
  };
  EXPECT_GT(error(8), 1e-8);
  EXPECT_LT(error(24), 1e-10);
  // Measured rate against rho: slope of log(error) over H = 6..18.
  const double rho = coefficient_decay_rate(0.5);
  const double slope = std::log(error(18) / error(6)) / 12.0;
  EXPECT_NEAR(slope / std::log(rho), 1.0, 0.3);
}

TEST(HarmonicBalance, LinearMinusExactHalvesWithLambda) {
  // docs/model.md: the linearisation error is O(lambda) relative.
  model::MechanismSpec s = seed();
  std::vector<double> d;
  for (double lambda : {0.04, 0.02, 0.01}) {
    s.r = lambda * s.L;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const PeriodicSolution e = HarmonicBalance(m, Kinematics::exact, 8).solve(100).solution;
    const PeriodicSolution l = HarmonicBalance(m, Kinematics::linear, 8).solve(100).solution;
    d.push_back((l.coefficients - e.coefficients).norm() / e.coefficients.norm());
  }
  EXPECT_GT(d[0] / d[1], 1.7);
  EXPECT_LT(d[0] / d[1], 2.2);
  EXPECT_GT(d[1] / d[2], 1.7);
  EXPECT_LT(d[1] / d[2], 2.2);
}

TEST(HarmonicBalance, DefaultHarmonicsMeetTheTruncationTolerance) {
  for (double lambda : {0.01, 0.2, 0.5, 0.8}) {
    const int H = default_harmonics(lambda);
    const double rho = coefficient_decay_rate(lambda);
    EXPECT_LE(std::pow(rho, H + 1), kDefaultHarmonicTolerance);
    if (H > 2) {
      EXPECT_GT(std::pow(rho, H), kDefaultHarmonicTolerance);
    }
  }
  EXPECT_EQ(default_harmonics(0.2), 12);
  EXPECT_EQ(default_harmonics(0.95), 64);  // clamped: rho = 0.72
}

TEST(HarmonicBalance, UndampedResonanceIsReportedSingular) {
  // No damping, pinned end: the Galerkin matrix is singular where a harmonic
  // of the crank speed meets a (modulated) natural frequency; locate it near
  // the first bending frequency (tests/support/resonance.h).
  model::MechanismSpec s = seed();
  s.rayleigh_alpha = s.rayleigh_beta = 0;
  s.bc = fe::BoundaryCondition::pinned;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const HarmonicBalance hb(m, Kinematics::linear, 4);
  const double b = testing::find_resonance(hb, m.natural_frequencies()(0));
  const HbResult r = hb.solve(b);
  EXPECT_EQ(r.status, HbStatus::singular) << "Omega* = " << b << ", rcond " << r.rcond;
  EXPECT_LT(r.rcond, HarmonicBalance::kSingularRcond);
  // Slightly off the resonance the answer exists (and is large).
  EXPECT_EQ(hb.solve(b * (1 + 1e-6)).status, HbStatus::ok);
}

struct OrderingCase {
  Kinematics kinematics;
  fe::BoundaryCondition bc;
  bool geometric;
  double slider_mass;  // [kg]
};

class BothOrderings : public ::testing::TestWithParam<OrderingCase> {};

TEST_P(BothOrderings, GiveTheSameAnswerToRounding) {
  const OrderingCase c = GetParam();
  model::MechanismSpec s = seed();
  s.elements = 6;
  s.bc = c.bc;
  s.geometric_stiffness = c.geometric;
  s.slider_mass = c.slider_mass;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const HarmonicBalance harmonic(m, c.kinematics, 8, Ordering::harmonic_major);
  const HarmonicBalance node(m, c.kinematics, 8, Ordering::node_major);
  // At the bundled speed and near the first bending frequency, where the
  // response is ~1e3 larger and the system ~1e3 worse conditioned.
  for (double W : {s.Omega, 0.95 * m.natural_frequencies()(0)}) {
    const HbResult a = harmonic.solve(W), b = node.solve(W);
    ASSERT_EQ(a.status, HbStatus::ok);
    ASSERT_EQ(b.status, HbStatus::ok);
    EXPECT_EQ(b.method, "node-major");
    // Two backward-stable solves (the iteration converged to 1e-14) differ
    // by about eps / rcond: 1e-16 x 1e4 here, so 1e-11 leaves a margin.
    EXPECT_LT(max_rel_diff(b.solution, a.solution), 1e-11)
        << "Omega " << W << ", " << a.method << " rcond " << a.rcond << ", node-major " << b.rcond;
    EXPECT_EQ(b.solution.names, a.solution.names);
  }
}

INSTANTIATE_TEST_SUITE_P(EndsKinematicsGeometricStiffnessSliderMass, BothOrderings,
                         ::testing::Values(OrderingCase{Kinematics::exact, fe::BoundaryCondition::slider, false, 0},
                                           OrderingCase{Kinematics::exact, fe::BoundaryCondition::slider, true, 0.5},
                                           OrderingCase{Kinematics::exact, fe::BoundaryCondition::pinned, true, 0},
                                           OrderingCase{Kinematics::linear, fe::BoundaryCondition::slider, false, 0.5},
                                           OrderingCase{Kinematics::linear, fe::BoundaryCondition::slider, true, 0},
                                           OrderingCase{Kinematics::linear, fe::BoundaryCondition::pinned, false, 0}));

TEST(HarmonicBalance, NodeMajorReportsAnUndampedResonanceSingular) {
  model::MechanismSpec s = seed();
  s.rayleigh_alpha = s.rayleigh_beta = 0;
  s.bc = fe::BoundaryCondition::pinned;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const HarmonicBalance hb(m, Kinematics::linear, 4, Ordering::node_major);
  const double b = testing::find_resonance(hb, m.natural_frequencies()(0));
  const HbResult r = hb.solve(b);
  EXPECT_EQ(r.status, HbStatus::singular) << "Omega* = " << b << ", rcond " << r.rcond;
  EXPECT_EQ(hb.solve(b * (1 + 1e-6)).status, HbStatus::ok);
}

TEST(HarmonicBalance, ChoosesTheOrderingByItsCostEstimate) {
  model::MechanismSpec s = seed();
  s.elements = 64;
  const mechanism::PeriodicModel fine = model::make_periodic_model(s);
  const HarmonicBalance a(fine, Kinematics::exact, 8);
  EXPECT_EQ(a.ordering(), Ordering::node_major);
  // Node-major is linear in the elements, harmonic-major cubic: at n = 64
  // the estimates are more than an order apart (37x).
  EXPECT_LT(10 * a.plan().node_major_flops, a.plan().harmonic_major_flops);
  // The estimate made before the model is built (CLI limits) is the same.
  const SolvePlan before = plan_solve(model::equation_size(s), true, 8, Kinematics::exact);
  EXPECT_EQ(before.ordering, a.plan().ordering);
  EXPECT_DOUBLE_EQ(before.node_major_flops, a.plan().node_major_flops);
  EXPECT_DOUBLE_EQ(before.node_major_bytes, a.plan().node_major_bytes);
  // A modal model is dense in its coordinates: harmonic-major. (Its size
  // is known only once built: the reduction adds load statics.)
  s.modes = 4;
  const mechanism::PeriodicModel modal = model::make_periodic_model(s);
  const HarmonicBalance b(modal, Kinematics::exact, 8);
  EXPECT_EQ(b.ordering(), Ordering::harmonic_major);
  EXPECT_DOUBLE_EQ(plan_solve(modal.size(), false, 8, Kinematics::exact).harmonic_major_flops,
                   b.plan().harmonic_major_flops);
  // Memory follows the path that runs: O(n H^2) node-major, far below the
  // dense fallback's ((2H+1) N)^2 complex.
  EXPECT_LT(estimate_memory_bytes(3 * 512, true, 8, Kinematics::exact), 0.5e9);
  EXPECT_GT(plan_solve(3 * 512, true, 8, Kinematics::exact).harmonic_major_bytes, 10e9);
}

TEST(HarmonicBalance, RefusesInvalidArguments) {
  const mechanism::PeriodicModel m = model::make_periodic_model(seed());
  EXPECT_THROW(HarmonicBalance(m, Kinematics::exact, 0), std::invalid_argument);
  EXPECT_THROW(HarmonicBalance(m, Kinematics::exact, 65), std::invalid_argument);
  EXPECT_THROW(HarmonicBalance(m, Kinematics::exact, 4).solve(-1), std::invalid_argument);
}

// The derived series against the same quantities evaluated from the
// solution at angles between the fit's samples: the fit is alias-free and
// the truncation to H is the only difference. D_B_total's end shortening f
// is a product of the solution's harmonics, so it has content above H:
// measured 1e-10 of the largest derived amplitude at the default H = 12, and
// it falls by orders of magnitude when H doubles (a truncation, not an
// aliasing error). Also the definitions: D_B_total < D_B (f > 0 pulls B
// towards A), and the pinned end's outputs are zero.
double derived_series_error(fe::BoundaryCondition bc, int H) {
  model::MechanismSpec s = seed();
  s.bc = bc;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const HbResult r = HarmonicBalance(m, mechanism::Kinematics::exact, H).solve(s.Omega);
  EXPECT_EQ(r.status, HbStatus::ok);
  double max_slope = -1;
  const PeriodicSolution d = derived_outputs(m, r.solution, &max_slope);
  EXPECT_EQ(d.names, (std::vector<std::string>{"v_5", "D_B", "D_B_total"}));
  const double scale = bc == fe::BoundaryCondition::pinned ? 1.0 : d.amplitude().maxCoeff();
  double slope = 0, error = 0;
  for (int i = 0; i < 7; ++i) {
    const double theta = 0.37 + 0.9 * i;  // not on the fit's samples
    const DerivedAt p = derived_at(m, r.solution.at(theta), theta);
    const Eigen::VectorXd series = d.at(theta);
    const Eigen::Vector3d pointwise(p.v_B, p.D_B, p.D_B_total);
    slope = std::max(slope, p.max_slope);
    error = std::max(error, (series - pointwise).cwiseAbs().maxCoeff() / scale);
    if (bc == fe::BoundaryCondition::slider) {
      EXPECT_LT(p.D_B_total, p.D_B) << i;
    } else {
      EXPECT_EQ(pointwise.cwiseAbs().maxCoeff(), 0.0);
    }
  }
  // The sampled period's largest slope bounds these 7 angles' and is near them.
  EXPECT_GE(max_slope, slope);
  EXPECT_LT(max_slope, 1.5 * slope);
  return error;
}

TEST(DerivedOutputs, SeriesMatchTheirPointwiseDefinitions) {
  const int H = default_harmonics(seed().lambda());
  const double e1 = derived_series_error(fe::BoundaryCondition::slider, H);
  const double e2 = derived_series_error(fe::BoundaryCondition::slider, 2 * H);
  std::printf("derived series against pointwise values: %.3g at H = %d, %.3g at H = %d\n", e1, H, e2, 2 * H);
  EXPECT_LT(e1, 1e-9);  // 10x the measured 1e-10
  EXPECT_LT(e2, 1e-2 * e1);
  EXPECT_EQ(derived_series_error(fe::BoundaryCondition::pinned, H), 0.0);
}

}  // namespace
}  // namespace flexcrank::hb
