// The node-body Simbody model (Simbody computes every moving-frame inertia
// term of the lumped node masses) against harmonic balance of the
// hand-derived lumped model, exact kinematics, pinned end.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/node_body_slider_crank.h"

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
Simulation simulate(const NodeBodySliderCrank& sys, const mechanism::PeriodicModel& m, int periods, int H,
             double accuracy) {
  SimTK::CPodesIntegrator integ(sys.system(), SimTK::CPodes::BDF, SimTK::CPodes::Newton);
  integ.setAccuracy(accuracy);
  integ.setInternalStepLimit(1000000);  // no CPodes "mxstep" returns between samples
  SimTK::TimeStepper ts(sys.system(), integ);
  ts.initialize(sys.initial_state());
  const int samples = 64;
  const double T = sys.period(), t0 = (periods - 1) * T;
  ts.stepTo(t0);
  Eigen::MatrixXd x(samples, m.size());
  for (int i = 0; i < samples; ++i) {
    if (i > 0) ts.stepTo(t0 + T * i / samples);
    x.row(i) = sys.independent_dofs(integ.getState()).transpose();
  }
  return {hb::fit_periodic(x, H, m.dofs().names), integ.getNumStepsTaken()};
}

TEST(NodeBodySimbody, SteadyStateMatchesHarmonicBalanceLumpedPinned) {
  for (double lambda : {0.2, 0.5}) {
    model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
    s.mass = fe::MassModel::lumped;
    s.bc = fe::BoundaryCondition::pinned;
    s.r = lambda * s.L;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const int H = 24;
    const hb::HbResult ref = hb::HarmonicBalance(m, mechanism::Kinematics::exact, H).solve(s.Omega);
    ASSERT_EQ(ref.status, hb::HbStatus::ok);
    const NodeBodySliderCrank sys(m, s.Omega);
    const Simulation run = simulate(sys, m, 3, H, 1e-10);
    // Per-harmonic amplitudes within 1e-6 of the largest (issue 3), from an
    // integrator accuracy of 1e-10 relative.
    const Eigen::MatrixXd a = run.steady.harmonic_amplitudes(), b = ref.solution.harmonic_amplitudes();
    const double scale = b.cwiseAbs().maxCoeff();
    const double err = (a - b).cwiseAbs().maxCoeff() / scale;
    RecordProperty("relative_error_lambda_" + std::to_string(lambda), std::to_string(err));
    std::printf("lambda %.2f: max per-harmonic amplitude difference %.3g of the largest, %d CPodes steps\n",
                lambda, err, run.steps);
    EXPECT_LT(err, 1e-6) << "lambda " << lambda << ", steps " << run.steps;
    // The mean (c0) too.
    EXPECT_LT((run.steady.coefficients.row(0) - ref.solution.coefficients.row(0)).cwiseAbs().maxCoeff(), 1e-6 * scale);
  }
}

TEST(NodeBodySimbody, RefusesWhatItDoesNotSupportYet) {
  const model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  const mechanism::PeriodicModel consistent_slider = model::make_periodic_model(s);
  EXPECT_THROW(NodeBodySliderCrank(consistent_slider, 100), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::simbody
