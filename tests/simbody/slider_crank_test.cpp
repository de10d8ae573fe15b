// The Simbody slider-crank against harmonic balance of the same model:
// the node-body representation (Simbody computes every moving-frame inertia
// term of the lumped node masses), the consistent representation
// (mass-orthonormal carriers), the custom slider-end constraint against
// Simbody's PointInPlane, and its derivatives against finite differences.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include <gtest/gtest.h>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/consistent_slider_crank.h"
#include "flexcrank/simbody/node_body_slider_crank.h"
#include "support/bundled_models.h"

namespace flexcrank::simbody {
namespace {

struct Simulation {
  hb::PeriodicSolution steady;
  int steps;
};

// Integrates `periods` periods from the rigid motion at rest deformation and
// fits H harmonics to the last one (64 samples). With the default damping
// the largest Floquet multiplier is ~1e-14, so transients are gone after one
// period.
template <class System>
Simulation simulate(const System& sys, const mechanism::PeriodicModel& m, int periods, int H, double accuracy) {
  SimTK::CPodesIntegrator integ(sys.system(), SimTK::CPodes::BDF, SimTK::CPodes::Newton);
  integ.setAccuracy(accuracy);
  integ.setInternalStepLimit(1000000);  // no CPodes "mxstep" returns between samples
  SimTK::TimeStepper ts(sys.system(), integ);
  ts.initialize(sys.initial_state());
  const int samples = 64;
  const double T = sys.period(), t0 = (periods - 1) * T;
  ts.stepTo(t0);
  Eigen::MatrixXd x(samples, m.dofs().size());
  for (int i = 0; i < samples; ++i) {
    if (i > 0) ts.stepTo(t0 + T * i / samples);
    x.row(i) = sys.independent_dofs(integ.getState()).transpose();
  }
  return {hb::fit_periodic(x, H, m.dofs().names), integ.getNumStepsTaken()};
}

using flexcrank::testing::seed;

model::MechanismSpec lumped(fe::BoundaryCondition bc, double lambda) {
  return seed(fe::MassModel::lumped, bc, lambda);
}

// Per-harmonic amplitudes of a Simbody steady state against harmonic
// balance of the same model (exact kinematics), relative to the largest.
template <class System>
double harmonic_error(const mechanism::PeriodicModel& m, double Omega, const char* what) {
  const int H = 24;
  const hb::HbResult ref = hb::HarmonicBalance(m, mechanism::Kinematics::exact, H).solve(Omega);
  EXPECT_EQ(ref.status, hb::HbStatus::ok);
  const System sys(m, Omega);
  const Simulation run = simulate(sys, m, 3, H, 1e-10);
  const double err = hb::harmonic_error(run.steady, ref.solution);
  std::printf("%s, %s, lambda %.2f: max per-harmonic amplitude difference %.3g of the largest, %d CPodes steps\n", what,
              fe::to_string(m.options().bc), m.kinematics().lambda(), err, run.steps);
  return err;
}

class SteadyState : public ::testing::TestWithParam<fe::BoundaryCondition> {};

TEST_P(SteadyState, MatchesHarmonicBalanceOfTheLumpedModel) {
  for (double lambda : {0.2, 0.5}) {
    const model::MechanismSpec s = lumped(GetParam(), lambda);
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const int H = 24;
    const hb::HbResult ref = hb::HarmonicBalance(m, mechanism::Kinematics::exact, H).solve(s.Omega);
    ASSERT_EQ(ref.status, hb::HbStatus::ok);
    const NodeBodySliderCrank sys(m, s.Omega);
    const Simulation run = simulate(sys, m, 3, H, 1e-10);
    // Per-harmonic amplitudes within 1e-6 of the largest, from an
    // integrator accuracy of 1e-10 relative.
    const double scale = ref.solution.harmonic_amplitudes().cwiseAbs().maxCoeff();
    const double err = hb::harmonic_error(run.steady, ref.solution);
    RecordProperty("relative_error_lambda_" + std::to_string(lambda), std::to_string(err));
    std::printf("%s, lambda %.2f: max per-harmonic amplitude difference %.3g of the largest, %d CPodes steps\n",
                fe::to_string(GetParam()), lambda, err, run.steps);
    EXPECT_LT(err, 1e-6) << "lambda " << lambda << ", steps " << run.steps;
    // The mean (c0) too.
    EXPECT_LT((run.steady.coefficients.row(0) - ref.solution.coefficients.row(0)).cwiseAbs().maxCoeff(), 1e-6 * scale);
  }
}

INSTANTIATE_TEST_SUITE_P(BothEnds, SteadyState,
                         ::testing::Values(fe::BoundaryCondition::pinned, fe::BoundaryCondition::slider));

TEST_P(SteadyState, ConsistentMatchesHarmonicBalanceOfTheConsistentModel) {
  // per-harmonic amplitudes within 1e-6 of the largest; integrator
  // accuracy 1e-10.
  for (double lambda : {0.2, 0.5}) {
    const mechanism::PeriodicModel m = model::make_periodic_model(seed(fe::MassModel::consistent, GetParam(), lambda));
    EXPECT_LT(harmonic_error<ConsistentSliderCrank>(m, 100, "consistent"), 1e-6);
  }
}

TEST_P(SteadyState, ConsistentRepresentationWithLumpedMassIsTheNodeBodyModel) {
  // The mass-orthonormal representation fed the lumped mass matrix against
  // the node-body model (Simbody's own inertia terms): same motion from rest
  // over one period, to integrator tolerance (1e-10 -> 1e-7 of the response).
  const mechanism::PeriodicModel m = model::make_periodic_model(lumped(GetParam(), 0.5));
  const ConsistentSliderCrank carriers(m, 100);
  const NodeBodySliderCrank nodes(m, 100);
  const Simulation a = simulate(carriers, m, 1, 12, 1e-10), b = simulate(nodes, m, 1, 12, 1e-10);
  const double scale = b.steady.coefficients.cwiseAbs().maxCoeff();
  EXPECT_LT((a.steady.coefficients - b.steady.coefficients).cwiseAbs().maxCoeff(), 1e-7 * scale);
}

TEST_P(SteadyState, ModalMatchesHarmonicBalanceOfTheReducedModel) {
  // the reduced model (1 fixed-interface mode + load statics +
  // the slider-end mode, 16 elements) in Simbody's carriers against hb of
  // the same reduced model. Simbody against hb of the full models is
  // 5e-10 .. 1e-8 at accuracy 1e-10, so 1e-7 here; the reduction itself
  // changes the answer by more than 1e-6 (so the check sees which model
  // Simbody integrated). Consistent and lumped mass.
  for (fe::MassModel mass : {fe::MassModel::consistent, fe::MassModel::lumped}) {
    model::MechanismSpec s = seed(mass, GetParam(), 0.5);
    s.elements = 16;
    const mechanism::PeriodicModel full = model::make_periodic_model(s);
    s.modes = 1;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const std::unique_ptr<SliderCrankSystem> sys = make_slider_crank_system(m, 100);
    EXPECT_STREQ(sys->representation(), "modal (Craig-Bampton, mass-orthonormal carriers)");
    const int H = 24;
    const Eigen::MatrixXd ref =
        hb::HarmonicBalance(m, mechanism::Kinematics::exact, H).solve(100).solution.harmonic_amplitudes();
    const Eigen::MatrixXd unreduced =
        hb::HarmonicBalance(full, mechanism::Kinematics::exact, H).solve(100).solution.harmonic_amplitudes();
    const Simulation run = simulate(*sys, m, 3, H, 1e-10);
    const double scale = ref.cwiseAbs().maxCoeff();
    const double err = (run.steady.harmonic_amplitudes() - ref).cwiseAbs().maxCoeff() / scale;
    const double reduction = (unreduced - ref).cwiseAbs().maxCoeff() / scale;
    std::printf("modal %s, %s: %d coordinates; Simbody vs hb %.3g, reduced vs full %.3g, %d CPodes steps\n",
                fe::to_string(mass), fe::to_string(GetParam()), m.size(), err, reduction, run.steps);
    EXPECT_LT(err, 1e-7);
    EXPECT_GT(reduction, 1e-6);
  }
}

TEST_P(SteadyState, QuasiStaticMatchesHarmonicBalanceOfTheSameModel) {
  // The quasi-static shapes (docs/model.md) as z states of the carriers'
  // force: Simbody (CPodes) against hb of the same quasi-static model, to
  // the same 1e-7 as the reduced model above. Consistent and lumped mass.
  for (fe::MassModel mass : {fe::MassModel::consistent, fe::MassModel::lumped}) {
    model::MechanismSpec s = seed(mass, GetParam(), 0.5);
    s.elements = 16;
    s.modes = 1;
    s.quasi_static_above = 2.5e4;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    ASSERT_GT(m.quasi_static(), 0);
    const std::unique_ptr<SliderCrankSystem> sys = make_slider_crank_system(m, 100);
    EXPECT_STREQ(sys->representation(),
                 "modal (Craig-Bampton, mass-orthonormal carriers, quasi-static shapes as z states)");
    const int H = 24;
    const Eigen::MatrixXd ref =
        hb::HarmonicBalance(m, mechanism::Kinematics::exact, H).solve(100).solution.harmonic_amplitudes();
    const Simulation run = simulate(*sys, m, 3, H, 1e-10);
    const double err = (run.steady.harmonic_amplitudes() - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
    std::printf("quasi-static %s, %s: %d of %d coordinates; Simbody vs hb %.3g, %d CPodes steps\n", fe::to_string(mass),
                fe::to_string(GetParam()), m.quasi_static(), m.size(), err, run.steps);
    EXPECT_LT(err, 1e-7);
  }
}

TEST(NodeBodySimbody, RigidLimitFollowsTheRigidSliderCrank) {
  // A very stiff rod (E = 1e15 Pa, 5000 times steel): B's position in
  // Ground, as Simbody computes it from its bodies, is the rigid slider
  // position r cos(theta) + sqrt(L^2 - r^2 sin^2(theta)) to within the
  // rod's deformation at this stiffness (~1e-9 L), and stays on the axis to
  // the constraint tolerance (the integrator's accuracy 1e-10, times L).
  model::MechanismSpec s = lumped(fe::BoundaryCondition::slider, 0.3);
  s.E = 1e15;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const NodeBodySliderCrank sys(m, s.Omega);
  SimTK::CPodesIntegrator integ(sys.system(), SimTK::CPodes::BDF, SimTK::CPodes::Newton);
  integ.setAccuracy(1e-10);
  integ.setInternalStepLimit(1000000);
  SimTK::TimeStepper ts(sys.system(), integ);
  ts.initialize(sys.initial_state());
  const double r = s.r, L = s.L, T = sys.period();
  const int last = m.mesh().nodes() - 1;
  for (int i = 1; i <= 40; ++i) {
    ts.stepTo(T * i / 20);
    const double th = s.Omega * integ.getTime();
    const Eigen::Vector2d B = sys.node_position(integ.getState(), last);
    const double rigid = r * std::cos(th) + std::sqrt(L * L - r * r * std::sin(th) * std::sin(th));
    EXPECT_NEAR(B.x(), rigid, 1e-9 * L) << "theta " << th;
    EXPECT_NEAR(B.y(), 0.0, 1e-10 * L) << "theta " << th;
  }
}

TEST(SliderEndConstraint, DerivativesAreExactTimeDerivatives) {
  // Along u(t) = u0 + ud t + udd t^2 / 2 (likewise v, phi), central
  // differences of perr and pverr at t = 0 give pverr and paerr; error
  // O(h^2) ~ 1e-10 with h = 1e-5, rounding ~ 1e-16 / h ~ 1e-11.
  std::srand(3);
  auto U = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  for (int trial = 0; trial < 20; ++trial) {
    const double u0 = U(), v0 = U(), ud = U(), vd = U(), udd = U(), vdd = U();
    const double p0 = 0.5 * U(), pt = U(), ptt = U();
    auto at = [&](double t) {
      return slider_end_errors(u0 + ud * t + udd * t * t / 2, v0 + vd * t + vdd * t * t / 2, ud + udd * t, vd + vdd * t,
                               udd, vdd, p0 + pt * t + ptt * t * t / 2, pt + ptt * t, ptt);
    };
    const double h = 1e-5;
    const ConstraintErrors e = at(0), a = at(h), b = at(-h);
    EXPECT_NEAR(e.pverr, (a.perr - b.perr) / (2 * h), 1e-9);
    EXPECT_NEAR(e.paerr, (a.pverr - b.pverr) / (2 * h), 1e-9);
  }
}

TEST(SliderEndConstraint, CouplingDerivativesAreExactTimeDerivatives) {
  // The slider body's coupling D = u_B cos(phi) + v_B sin(phi) along
  // quadratic u, v, D(t) with the true rigid motion phi(Omega t): central
  // differences (h = 1e-7 s at Omega = 100, error ~(Omega h)^2 ~ 1e-10
  // relative to the second derivatives ~Omega^2 |u|).
  const mechanism::SliderCrankKinematics k(0.1, 0.25);
  const double Omega = 100;
  std::srand(5);
  auto U = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  for (int trial = 0; trial < 20; ++trial) {
    const double t0 = U() * 0.1;
    double c[3][3];
    for (auto& row : c) {
      row[0] = 1e-3 * U();
      row[1] = 0.1 * U();
      row[2] = 10 * U();
    }
    auto at = [&](double t) {
      double y[3][3];
      for (int j = 0; j < 3; ++j) {
        const double dt = t - t0;
        y[j][0] = c[j][0] + c[j][1] * dt + c[j][2] * dt * dt / 2;
        y[j][1] = c[j][1] + c[j][2] * dt;
        y[j][2] = c[j][2];
      }
      return slider_coupling_errors(y[0], y[1], y[2], k.exact(Omega * t), Omega);
    };
    const double h = 1e-7;
    const ConstraintErrors e = at(t0), a = at(t0 + h), b = at(t0 - h);
    EXPECT_NEAR(e.pverr, (a.perr - b.perr) / (2 * h), 1e-6 * Omega * 1e-3);
    EXPECT_NEAR(e.paerr, (a.pverr - b.pverr) / (2 * h), 1e-6 * Omega * Omega * 1e-3);
  }
}

TEST(SliderEndConstraint, SameTrajectoryAsSimbodysPointInPlane) {
  // The custom time-dependent constraint against Constraint::PointInPlane on
  // the same station (B's origin on Ground's y = 0): same motion over one
  // period from rest, to the integrators' tolerance (1e-10 -> 1e-7 of the
  // response's size).
  const model::MechanismSpec s = lumped(fe::BoundaryCondition::slider, 0.5);
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const NodeBodySliderCrank custom(m, s.Omega, SliderEndConstraint::custom);
  const NodeBodySliderCrank builtin(m, s.Omega, SliderEndConstraint::point_in_plane);
  const Simulation a = simulate(custom, m, 1, 12, 1e-10), b = simulate(builtin, m, 1, 12, 1e-10);
  const double scale = b.steady.coefficients.cwiseAbs().maxCoeff();
  EXPECT_LT((a.steady.coefficients - b.steady.coefficients).cwiseAbs().maxCoeff(), 1e-7 * scale);
}

TEST(NodeBodySimbody, RefusesWhatItDoesNotSupportYet) {
  const model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  const mechanism::PeriodicModel consistent = model::make_periodic_model(s);
  EXPECT_THROW(NodeBodySliderCrank(consistent, 100), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::simbody
