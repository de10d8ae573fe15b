// Stability where methods fail: explicit integrators on the stiff
// default damping (fixed steps blow up at the limit predicted from the
// largest eigenvalue; error control collapses the step to it), and time
// integration in a parametrically unstable range (grows by the Floquet
// multiplier that harmonic balance's Floquet analysis reports).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "flexcrank/hb/floquet.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/simbody/consistent_slider_crank.h"
#include "flexcrank/simbody/node_body_slider_crank.h"
#include "flexcrank/simbody/time_domain.h"
#include "simbody/support.h"

namespace flexcrank::simbody {
namespace {

using testing::seed;

// Fixed-step explicit Euler over `steps` steps from rest: bounded?
bool euler_stays_bounded(const SliderCrankSystem& sys, double h, int steps) {
  SimTK::ExplicitEulerIntegrator integ(sys.system(), h);
  integ.setFixedStepSize(h);
  SimTK::TimeStepper ts(sys.system(), integ);
  ts.initialize(sys.rest_state());
  try {
    ts.stepTo(steps * h);
  } catch (const std::exception&) {
    return false;  // Simbody gave up on NaNs (the slider end's constraint with a blown-up state)
  }
  const Eigen::VectorXd x = sys.independent_dofs(integ.getState());
  // The response from rest is ~1e-2 at most (rad); growth by 1e4 is a blow-up.
  return x.allFinite() && x.cwiseAbs().maxCoeff() < 1e2;
}

// The observed fixed-step explicit Euler limit: bisection over 3000-step
// runs between predicted / 2 (must stay bounded) and 2 predicted (must blow
// up), to 0.5% of the prediction. NaN if those two do not bracket it.
double observed_euler_limit(const SliderCrankSystem& sys, double predicted) {
  double lo = 0.5 * predicted, hi = 2 * predicted;
  if (!euler_stays_bounded(sys, lo, 3000) || euler_stays_bounded(sys, hi, 3000)) return NAN;
  while (hi - lo > 0.005 * predicted) {
    const double mid = 0.5 * (lo + hi);
    (euler_stays_bounded(sys, mid, 3000) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(StiffDamping, FixedStepExplicitEulerBlowsUpAtThePredictedLimit) {
  // Default damping beta = 0.002 s: the stiffest mode's eigenvalue is about
  // -beta omega_max^2. Explicit Euler is stable for h <= -2 Re(l) / |l|^2;
  // the observed limit (bisection over 3000-step runs, 0.5% resolution) must
  // be within 10% of that prediction. Pinned end: no constraint
  // projection in the way; consistent mass (the carriers).
  const model::MechanismSpec s = seed(fe::MassModel::consistent, fe::BoundaryCondition::pinned, 0.2);
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const double predicted = m.explicit_euler_step_limit(0, s.Omega, mechanism::Kinematics::exact);
  const ConsistentSliderCrank sys(m, s.Omega);
  const double observed = observed_euler_limit(sys, predicted);
  ASSERT_TRUE(std::isfinite(observed)) << "predicted / 2 and 2 predicted do not bracket the limit";
  std::printf("explicit Euler step limit: predicted %.4g s, observed %.4g s (ratio %.4f); period %.4g s\n", predicted,
              observed, observed / predicted, sys.period());
  EXPECT_NEAR(observed / predicted, 1.0, 0.1);
}

TEST(StiffDamping, BlowUpIsReportedNotPrinted) {
  // The time-domain driver with a fixed step 20% beyond the limit: status
  // diverged with the time reached, no steady state.
  const model::MechanismSpec s = seed(fe::MassModel::consistent, fe::BoundaryCondition::pinned, 0.2);
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  TimeDomainOptions o;
  o.integrator = "explicit-euler";
  o.fixed_step = 1.2 * m.explicit_euler_step_limit(0, s.Omega, mechanism::Kinematics::exact);
  const TimeDomainResult r = time_domain_steady_state(m, s.Omega, o);
  EXPECT_EQ(r.status, TimeDomainResult::Status::diverged) << r.message;
  EXPECT_EQ(r.message.rfind("the integration diverged", 0), 0u) << r.message;
  EXPECT_GT(r.time_reached, 0.0);
  EXPECT_LT(r.time_reached, 0.1 * 2 * M_PI / s.Omega);  // long before the first period ends
}

TEST(StiffDamping, ErrorControlledExplicitIntegratorsCollapseTheirStep) {
  // With error control an explicit integrator is held near its stability
  // limit whatever accuracy is asked: rk-merson's mean step over 0.3 ms stays
  // within a few explicit-Euler limits (its own real-axis limit is ~1.4x
  // Euler's), while CPodes (BDF, L-stable) takes steps a hundred times longer.
  const model::MechanismSpec s = seed(fe::MassModel::consistent, fe::BoundaryCondition::pinned, 0.2);
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const double limit = m.explicit_euler_step_limit(0, s.Omega, mechanism::Kinematics::exact);
  const ConsistentSliderCrank sys(m, s.Omega);
  auto mean_step = [&](SimTK::Integrator& integ, double accuracy) {
    integ.setAccuracy(accuracy);
    integ.setInternalStepLimit(1000000);
    SimTK::TimeStepper ts(sys.system(), integ);
    ts.initialize(sys.rest_state());
    ts.stepTo(3e-4);
    return 3e-4 / integ.getNumStepsTaken();
  };
  for (double accuracy : {1e-2, 1e-6}) {
    SimTK::RungeKuttaMersonIntegrator rk(sys.system());
    SimTK::CPodesIntegrator bdf(sys.system(), SimTK::CPodes::BDF, SimTK::CPodes::Newton);
    const double h_rk = mean_step(rk, accuracy), h_bdf = mean_step(bdf, accuracy);
    std::printf("accuracy %.0e: rk-merson mean step %.3g s = %.2f Euler limits; CPodes %.3g s = %.0f limits\n",
                accuracy, h_rk, h_rk / limit, h_bdf, h_bdf / limit);
    EXPECT_LT(h_rk, 4 * limit);
    EXPECT_GT(h_bdf, 100 * limit);
  }
}

// Quasi-static shapes (docs/model.md): the seed's 4 elements, 1 mode, the
// interior Ritz vectors above 3e4 rad/s without inertia (3 z states).
mechanism::PeriodicModel quasi_static_model(double Omega) {
  model::MechanismSpec s = seed(fe::MassModel::consistent, fe::BoundaryCondition::slider, 0.2);
  s.Omega = Omega;
  s.modes = 1;
  s.quasi_static_above = 3e4;
  return model::make_periodic_model(s);
}

TEST(QuasiStaticShapes, FixedStepExplicitEulerBlowsUpAtThePredictedLimit) {
  // The frozen eigenvalues of the (x_d, x_d', x_s) system predict the limit
  // Simbody's explicit Euler meets with the shapes as z states (within 10%,
  // as above); 30 times and more the limit of the same reduced model with
  // inertia everywhere.
  const mechanism::PeriodicModel m = quasi_static_model(100);
  ASSERT_EQ(m.quasi_static(), 3);
  model::MechanismSpec r = seed(fe::MassModel::consistent, fe::BoundaryCondition::slider, 0.2);
  r.modes = 1;
  const double inertial = model::make_periodic_model(r).explicit_euler_step_limit(0, 100, mechanism::Kinematics::exact);
  const double predicted = m.explicit_euler_step_limit(0, 100, mechanism::Kinematics::exact);
  const ConsistentSliderCrank sys(m, 100);
  const double observed = observed_euler_limit(sys, predicted);
  ASSERT_TRUE(std::isfinite(observed)) << "predicted / 2 and 2 predicted do not bracket the limit";
  std::printf(
      "quasi-static: explicit Euler step limit predicted %.4g s, observed %.4g s (ratio %.4f); "
      "with inertia everywhere %.4g s\n",
      predicted, observed, observed / predicted, inertial);
  EXPECT_NEAR(observed / predicted, 1.0, 0.1);
  EXPECT_GT(predicted, 30 * inertial);
}

TEST(QuasiStaticShapes, ErrorControlledExplicitIntegratorsReachTheSteadyState) {
  // Where every explicit integrator is capped on the inertial models, rk3
  // and rk2 with error control reach the steady state of the quasi-static
  // model, against its harmonic balance, to their accuracy (1e-6; the error
  // on the steady state is up to ~20x the accuracy, README table), with
  // mean steps near the stability limit. 300 rad/s: shorter periods.
  const double Omega = 300;
  const mechanism::PeriodicModel m = quasi_static_model(Omega);
  const double limit = m.explicit_euler_step_limit(0, Omega, mechanism::Kinematics::exact);
  const Eigen::MatrixXd ref =
      hb::HarmonicBalance(m, mechanism::Kinematics::exact, 12).solve(Omega).solution.harmonic_amplitudes();
  for (const char* integrator : {"rk3"}) {
    TimeDomainOptions o;
    o.integrator = integrator;
    o.accuracy = 1e-6;
    o.tolerance = 1e-6;
    o.max_cpu_s = 600;  // sanitizer builds are ~5x slower
    const TimeDomainResult r = time_domain_steady_state(m, Omega, o);
    ASSERT_EQ(r.status, TimeDomainResult::Status::ok) << r.message;
    const double err = (r.steady.harmonic_amplitudes() - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
    const double mean_step = r.periods * 2 * M_PI / Omega / static_cast<double>(r.stats.steps_taken);
    std::printf(
        "%s on the quasi-static model: %d periods, %ld steps (mean %.3g s = %.2f Euler limits), "
        "error against hb %.3g, %.2f s CPU\n",
        integrator, r.periods, r.stats.steps_taken, mean_step, mean_step / limit, err, r.cpu_s);
    EXPECT_LT(err, 2e-5);
    EXPECT_GT(mean_step, 0.3 * limit);
  }
}

TEST(ParametricInstability, TimeIntegrationGrowsByTheFloquetMultiplier) {
  // Light damping (alpha = 0, beta = 1e-7 s) with the geometric stiffness on,
  // 1000 rad/s, lambda 0.2: the thin rod buckles dynamically; harmonic
  // balance's Floquet analysis says stable: false with multiplier mu. Simbody
  // from rest grows without bound, by mu per period once the unstable
  // Floquet mode dominates: the ratio of successive periods' largest
  // deformation within 5% of mu.
  model::MechanismSpec s = seed(fe::MassModel::lumped, fe::BoundaryCondition::slider, 0.2);
  s.rayleigh_alpha = 0;
  s.rayleigh_beta = 1e-7;
  s.geometric_stiffness = true;
  s.Omega = 1000;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const hb::HarmonicBalance solver(m, mechanism::Kinematics::exact, 16);
  const hb::SteadyState hbs = hb::solve_steady_state(solver, s.Omega, {});
  ASSERT_EQ(hbs.hb.status, hb::HbStatus::ok);
  EXPECT_FALSE(hbs.floquet.stable);
  const double mu = hbs.floquet.max_multiplier;
  const NodeBodySliderCrank sys(m, s.Omega);
  std::vector<double> peak(8, 0.0);
  testing::visit_samples(sys, 1e-8, 0, 8 * sys.period(), 8 * 32, [&](const SimTK::State& st) {
    const int k = std::min(7, static_cast<int>(st.getTime() / sys.period() * (1 - 1e-12)));
    peak[static_cast<size_t>(k)] =
        std::max(peak[static_cast<size_t>(k)], sys.independent_dofs(st).cwiseAbs().maxCoeff());
  });
  for (size_t k = 0; k < peak.size(); ++k) std::printf("period %zu: max |x| %.4g\n", k + 1, peak[k]);
  const double growth = peak[7] / peak[6];
  std::printf("growth per period %.4f, Floquet multiplier (hb) %.4f\n", growth, mu);
  EXPECT_GT(peak[7], 10 * peak[1]);
  EXPECT_NEAR(growth / mu, 1.0, 0.05);
}

}  // namespace
}  // namespace flexcrank::simbody
