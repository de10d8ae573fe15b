#include "flexcrank/simbody/corotational_run.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <stdexcept>

#include "flexcrank/simbody/integrators.h"

namespace flexcrank::simbody {

namespace {

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

// The energy ledger over a run: the largest residual of the balance and the
// largest gross work.
void account(const CorotationalSliderCrank& m, const SimTK::State& s, double E0, CorotationalRun& run) {
  const CorotationalSliderCrank::Work wk = m.work(s);
  run.gross_work =
      std::max(run.gross_work, std::abs(wk.drive) + std::abs(wk.gas) + std::abs(wk.friction) + wk.dissipation);
  run.energy_balance_residual =
      std::max(run.energy_balance_residual,
               std::abs(m.mechanical_energy(s) - E0 - (wk.drive + wk.gas + wk.friction - wk.dissipation)));
}

bool usable(const CorotationalSliderCrank::Sample& x, double t, CorotationalRun& run) {
  if (!std::isfinite(x.omega) || !std::isfinite(x.peak_stress) || !std::isfinite(x.crank_torque)) {
    run.status = CorotationalRun::Status::non_finite;
  } else if (x.omega <= 0) {
    run.status = CorotationalRun::Status::stalled;
    run.failure_speed = x.omega;
  } else {
    return true;
  }
  run.failure_time = t;
  return false;
}

void check(const CorotationalRunOptions& o) {
  if (o.periods < 1 || o.max_periods < 1 || o.samples < 2 || !(o.tolerance > 0) || !(o.accuracy > 0) ||
      !(o.max_cpu_s > 0)) {
    throw std::invalid_argument(
        "run_corotational: expected periods, max_periods >= 1, samples >= 2 and positive "
        "tolerance, accuracy and CPU limit");
  }
}

}  // namespace

CorotationalRun run_corotational(const CorotationalSliderCrank& m, const CorotationalRunOptions& o) {
  check(o);
  CorotationalRun run;
  const SimTK::MultibodySystem& sys = m.system();
  const std::unique_ptr<SimTK::CPodesIntegrator> integ = make_cpodes(sys, o.accuracy);
  integ->setInternalStepLimit(1000000);
  SimTK::TimeStepper ts(sys, *integ);
  const SimTK::State s0 = m.initial_state();
  const double E0 = m.mechanical_energy(s0);
  ts.initialize(s0);

  const double dt = 2 * M_PI / m.options().Omega / o.samples;
  const double c0 = cpu_seconds();
  std::vector<CorotationalSliderCrank::Sample> current;
  double mean = NAN, start_t = 0, prev_t = 0, prev_theta = 0;
  run.previous_mean_speed = NAN;
  for (long step = 1;; ++step) {
    if (cpu_seconds() - c0 > o.max_cpu_s) {
      run.status = CorotationalRun::Status::cpu_limit;
      break;
    }
    ts.stepTo(step * dt);
    SimTK::State s = integ->getState();
    sys.realize(s, SimTK::Stage::Acceleration);
    const CorotationalSliderCrank::Sample x = m.sample(s);
    if (!usable(x, s.getTime(), run)) break;
    account(m, s, E0, run);
    const int k = static_cast<int>(std::floor(x.theta / (2 * M_PI)));
    if (k > run.revolutions) {
      // Revolution `revolutions` ended between the last two samples.
      const double t_end = prev_t + (2 * M_PI * k - prev_theta) / (x.theta - prev_theta) * (s.getTime() - prev_t);
      run.previous_mean_speed = mean;
      mean = 2 * M_PI / (t_end - start_t);
      start_t = t_end;
      run.last_revolution = std::move(current);
      current.clear();
      run.revolutions = k;
      run.mean_speed = mean;
      if (o.on_revolution) o.on_revolution(run.revolutions, o.until_settled ? o.max_periods : o.periods);
      const bool settled = run.revolutions >= 2 && std::abs(mean - run.previous_mean_speed) <= o.tolerance * mean;
      if (o.until_settled ? settled : run.revolutions >= o.periods) break;
      if (o.until_settled && run.revolutions >= o.max_periods) {
        run.status = CorotationalRun::Status::not_settled;
        break;
      }
    }
    current.push_back(x);
    prev_t = s.getTime();
    prev_theta = x.theta;
  }
  run.cpu_s = cpu_seconds() - c0;
  return run;
}

TransientRun run_transient(const CorotationalSliderCrank& m, const SimTK::State& start, const TransientOptions& o) {
  if (!(o.t_end > start.getTime()) || !(o.dt > 0) || !(o.accuracy > 0) || !(o.max_cpu_s > 0)) {
    throw std::invalid_argument(
        "run_transient: expected t_end after the start, and positive dt, accuracy and CPU limit");
  }
  TransientRun run;
  CorotationalRun ledger;  // the energy account and failure flags, as for revolutions
  const SimTK::MultibodySystem& sys = m.system();
  const std::unique_ptr<SimTK::CPodesIntegrator> integ = make_cpodes(sys, o.accuracy);
  integ->setInternalStepLimit(1000000);
  SimTK::TimeStepper ts(sys, *integ);
  ts.initialize(start);
  const double E0 = m.mechanical_energy(integ->getState()), t0 = start.getTime(), c0 = cpu_seconds();
  const long steps = static_cast<long>(std::ceil((o.t_end - t0) / o.dt - 1e-9));
  for (long k = 0; k <= steps; ++k) {
    if (cpu_seconds() - c0 > o.max_cpu_s) {
      ledger.status = CorotationalRun::Status::cpu_limit;
      break;
    }
    if (k > 0) ts.stepTo(std::min(t0 + k * o.dt, o.t_end));
    SimTK::State s = integ->getState();
    sys.realize(s, SimTK::Stage::Acceleration);
    const CorotationalSliderCrank::Sample x = m.sample(s);
    if (!usable(x, s.getTime(), ledger)) break;
    account(m, s, E0, ledger);
    run.history.push_back(x);
    run.final_state = s;
  }
  // A copied State's cache is not trusted (its explicit prerequisites):
  // realize the kept one again.
  if (!run.history.empty()) sys.realize(run.final_state, SimTK::Stage::Acceleration);
  run.status = ledger.status;
  run.failure_time = ledger.failure_time;
  run.failure_speed = ledger.failure_speed;
  run.energy_balance_residual = ledger.energy_balance_residual;
  run.gross_work = ledger.gross_work;
  run.cpu_s = cpu_seconds() - c0;
  return run;
}

RevolutionSummary summarize_revolution(const std::vector<CorotationalSliderCrank::Sample>& samples) {
  if (samples.empty()) throw std::invalid_argument("summarize_revolution: no samples");
  RevolutionSummary r;
  r.speed_min = INFINITY;
  r.deflection_min = r.deflection_rigid_min = r.D_B_min = INFINITY;
  r.deflection_max = r.deflection_rigid_max = r.D_B_max = -INFINITY;
  for (const auto& x : samples) {
    r.deflection_min = std::min(r.deflection_min, x.midspan_deflection);
    r.deflection_max = std::max(r.deflection_max, x.midspan_deflection);
    r.deflection_rigid_min = std::min(r.deflection_rigid_min, x.midspan_deflection_rigid);
    r.deflection_rigid_max = std::max(r.deflection_rigid_max, x.midspan_deflection_rigid);
    r.D_B_min = std::min(r.D_B_min, x.D_B);
    r.D_B_max = std::max(r.D_B_max, x.D_B);
    r.speed_min = std::min(r.speed_min, x.omega);
    r.speed_max = std::max(r.speed_max, x.omega);
    r.torque_mean += x.crank_torque / samples.size();
    r.torque_peak = std::max(r.torque_peak, std::abs(x.crank_torque));
    r.reaction_A_max = std::max(r.reaction_A_max, x.reaction_A.norm());
    r.reaction_B_max = std::max(r.reaction_B_max, x.reaction_B.norm());
    r.guide_normal_max = std::max(r.guide_normal_max, std::abs(x.normal_force));
    for (const auto& e : x.resultants) {
      r.axial_max = std::max(r.axial_max, std::abs(e.N));
      r.shear_max = std::max(r.shear_max, std::abs(e.Q));
      r.moment_max = std::max({r.moment_max, std::abs(e.M_a), std::abs(e.M_b)});
    }
    if (x.peak_stress > r.peak_stress) {
      r.peak_stress = x.peak_stress;
      r.peak_stress_theta = x.theta;
      r.peak_stress_element = x.peak_element;
    }
  }
  return r;
}

}  // namespace flexcrank::simbody
