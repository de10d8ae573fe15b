#include "flexcrank/simbody/time_domain.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <Simbody.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "flexcrank/hb/floquet.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/slider_crank_system.h"
#include "run_support.h"

namespace flexcrank::simbody {
namespace {

using internal::cpu_seconds;
using internal::fmt;

// One time-domain run: integrators (one per start, for shooting), the caps
// on CPU time and steps over all of them, sampling, failure reports.
class TimeDomainRun {
 public:
  using Status = TimeDomainResult::Status;
  TimeDomainRun(const SliderCrankSystem& rep, const TimeDomainOptions& o, TimeDomainResult& r)
      : rep_(rep), o_(o), r_(r), cpu0_(cpu_seconds()), scale_limit_(1e3 * rep.model().mesh().length()) {}

  void start(const SimTK::State& s) {
    add_stats();
    integ_ = make_integrator(o_.integrator, rep_.system());
    if (o_.fixed_step > 0) {
      // No error control; the projection keeps the constraint tolerance.
      integ_->setFixedStepSize(o_.fixed_step);
      integ_->setConstraintTolerance(kConstraintToleranceFactor * o_.accuracy);
    } else {
      set_accuracy(*integ_, o_.accuracy);  // and the constraint tolerance (integrators.h)
    }
    // Return often enough to check the caps: advance() steps at most T/64
    // (CPodes T/8) at a time, and the explicit integrators return quietly
    // every 2000 steps. CPodes prints a line each time it hits the limit
    // (thousands of lines on a lightly damped model), so it gets the chunks.
    const bool cpodes = o_.integrator == "cpodes";
    integ_->setInternalStepLimit(cpodes ? 1000000 : 2000);
    chunk_ = rep_.period() / (cpodes ? 8 : 64);  // each stop costs CPodes a restart of its step size
    capture_.start();
    integ_->initialize(s);
    capture_.stop();
  }

  /// Integrates to t; false (and r's status and message set) on failure.
  bool advance(double t) {
    while (integ_->getTime() < t * (1 - 1e-14) - 1e-300) {
      SimTK::Integrator::SuccessfulStepStatus st;
      capture_.start();  // CPodes prints its warnings on stderr: kept, counted, not shown
      try {
        st = integ_->stepTo(std::min(t, integ_->getTime() + chunk_));
        capture_.stop();
      } catch (const std::exception& e) {
        capture_.stop();
        std::string w = e.what();
        for (char& c : w) {
          if (c == '\n') c = ' ';
        }
        return fail(Status::integrator_failed, "integrator " + o_.integrator + " failed (" + w.substr(0, 200) + ")");
      }
      if (st == SimTK::Integrator::EndOfSimulation) {
        return fail(Status::integrator_failed, "integrator " + o_.integrator + " ended the simulation");
      }
      if (cpu_seconds() - cpu0_ > o_.max_cpu_s) {
        return fail(Status::cpu_limit, "CPU limit of " + fmt(o_.max_cpu_s) + " s reached");
      }
      if (total_steps() > o_.max_steps) {
        return fail(Status::step_limit, "step limit of " + std::to_string(o_.max_steps) + " reached");
      }
      const SimTK::Vector& y = integ_->getState().getY();
      for (int j = 0; j < y.size(); ++j) {
        if (!std::isfinite(y[j]) || std::abs(y[j]) > scale_limit_ * rep_.Omega() * 1e3) {
          return fail(Status::diverged, "the integration diverged (state " + fmt(y[j]) + ")");
        }
      }
    }
    return true;
  }

  /// Samples the period starting at t0 (not before the current time) into r.
  bool sample_period(double t0) {
    const int S = o_.samples, N = rep_.model().dofs().size();
    const double T = rep_.period();
    r_.last_period.resize(S, N);
    r_.sample_times.resize(S);
    r_.slider_displacement.resize(S);
    r_.crank_torque.resize(S);
    for (int i = 0; i < S; ++i) {
      const double t = t0 + i * T / S;
      if (!advance(t)) return false;
      SimTK::State s = integ_->getState();
      rep_.system().realize(s, SimTK::Stage::Acceleration);
      const Eigen::VectorXd x = rep_.independent_dofs(s);
      if (!x.allFinite() || x.cwiseAbs().maxCoeff() > scale_limit_) {
        return fail(Status::diverged,
                    "the integration diverged (deformation " + fmt(x.cwiseAbs().maxCoeff()) + " m or rad)");
      }
      r_.last_period.row(i) = x.transpose();
      r_.sample_times(i) = t;
      r_.slider_displacement(i) = rep_.slider_displacement(s);
      r_.crank_torque(i) = rep_.crank_torque(s);
    }
    r_.steady = hb::fit_periodic(r_.last_period, o_.harmonics, rep_.model().dofs().names);
    return true;
  }

  const SimTK::State& state() const { return integ_->getState(); }

  bool fail(Status s, const std::string& why) {
    finish();
    r_.status = s;
    r_.message = why + " at t = " + fmt(r_.time_reached) + " s (" + std::to_string(r_.periods) + " periods, " +
                 std::to_string(r_.stats.steps_taken) + " steps, " + fmt(r_.cpu_s) + " s CPU)";
    return false;
  }

  void finish() {
    add_stats();
    r_.stats = totals_;
    r_.time_reached = time_reached_;
    r_.cpu_s = cpu_seconds() - cpu0_;
    r_.stats.integrator_warnings = capture_.lines();
  }

 private:
  long total_steps() const { return totals_.steps_taken + (integ_ ? integ_->getNumStepsTaken() : 0); }
  void add_stats() {
    if (!integ_) return;
    totals_.steps_taken += integ_->getNumStepsTaken();
    totals_.steps_attempted += integ_->getNumStepsAttempted();
    totals_.realizations += integ_->getNumRealizations();
    totals_.error_test_failures += integ_->getNumErrorTestFailures();
    totals_.projections += integ_->getNumProjections();
    time_reached_ = integ_->getTime();
    integ_.reset();
  }

  const SliderCrankSystem& rep_;
  const TimeDomainOptions& o_;
  TimeDomainResult& r_;
  double cpu0_, scale_limit_, chunk_ = 0;
  std::unique_ptr<SimTK::Integrator> integ_;
  TimeDomainStats totals_;
  double time_reached_ = 0;
  StderrCapture capture_;
};

void by_periods(const SliderCrankSystem& rep, const TimeDomainOptions& o, TimeDomainResult& r) {
  const mechanism::PeriodicModel& model = rep.model();
  // Largest Floquet multiplier of the same model (the transient's decay).
  const mechanism::PeriodicModelAtSpeed sys(model, rep.Omega(), mechanism::Kinematics::exact);
  r.floquet_multiplier = hb::floquet(sys.homogeneous(), hb::default_floquet_steps(model, rep.Omega())).max_multiplier;
  TimeDomainRun run(rep, o, r);
  run.start(rep.initial_state());
  hb::PeriodicSolution previous;
  const int last = o.periods > 0 ? o.periods : o.max_periods;
  for (int k = 0; k < last; ++k) {
    if (!run.sample_period(k * rep.period())) return;
    r.periods = k + 1;
    if (o.on_period) o.on_period(r.periods, last);
    if (k > 0) {
      const double big = std::max(r.steady.coefficients.cwiseAbs().maxCoeff(), 1e-300);
      r.difference = (r.steady.coefficients - previous.coefficients).cwiseAbs().maxCoeff() / big;
      const double mu = std::min(r.floquet_multiplier, 1.0);
      r.error_estimate = mu < 1 ? r.difference * mu / (1 - mu) : INFINITY;
      if (o.periods == 0 && r.error_estimate <= o.tolerance) break;
    }
    previous = r.steady;
  }
  run.finish();
  if (o.periods == 0 && !(r.error_estimate <= o.tolerance)) {
    r.status = TimeDomainResult::Status::not_converged;
    r.message = "steady state not reached in " + std::to_string(r.periods) + " periods (estimated error " +
                fmt(r.error_estimate) + ", largest Floquet multiplier " + fmt(r.floquet_multiplier) + ")";
  }
}

void by_shooting(const SliderCrankSystem& rep, const TimeDomainOptions& o, TimeDomainResult& r) {
  // z = (y, y') at theta = 0 -> the same one period later (y the model's
  // coordinates: the dofs x, or the modal coordinates of a reduced model);
  // samples the period on request.
  const mechanism::PeriodicModel& model = rep.model();
  const int N = model.size();
  const double T = rep.period();
  TimeDomainRun run(rep, o, r);
  auto to_x = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
    return model.reduced() ? Eigen::VectorXd(model.basis() * y) : y;
  };
  auto propagate = [&](const Eigen::VectorXd& z, bool sample, Eigen::VectorXd& zT) {
    SimTK::State s = rep.initial_state();
    rep.set_state(s, 0, to_x(z.head(N)), to_x(z.tail(N)));
    run.start(s);
    if (sample && !run.sample_period(0)) return false;
    if (!run.advance(T)) return false;
    zT.resize(2 * N);
    zT << model.to_coordinates(rep.independent_dofs(run.state())),
        model.to_coordinates(rep.independent_rates(run.state()));
    ++r.periods;
    if (o.on_period) o.on_period(r.periods, 2 * N + 2 + o.max_newton);
    return true;
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2 * N);
  Eigen::VectorXd b, zT;
  if (!propagate(zero, false, b)) return;
  // Monodromy by differences, with perturbations the size of the response.
  const double hx = std::max(b.head(N).cwiseAbs().maxCoeff(), 1e-12);
  const double hv = std::max(b.tail(N).cwiseAbs().maxCoeff(), 1e-12 * rep.Omega());
  Eigen::MatrixXd Psi(2 * N, 2 * N);
  for (int j = 0; j < 2 * N; ++j) {
    const double h = j < N ? hx : hv;
    Eigen::VectorXd z = zero;
    z(j) = h;
    if (!propagate(z, false, zT)) return;
    Psi.col(j) = (zT - b) / h;
  }
  r.floquet_multiplier = Psi.eigenvalues().cwiseAbs().maxCoeff();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Eigen::MatrixXd::Identity(2 * N, 2 * N) - Psi);
  if (!(lu.rcond() > 1e-13)) {
    run.fail(TimeDomainResult::Status::singular,
             "shooting: I - monodromy is singular (a Floquet multiplier at 1; rcond " + fmt(lu.rcond()) + ")");
    return;
  }
  Eigen::VectorXd z = lu.solve(b);  // z = Psi z + b
  bool stalled = false;
  for (int it = 0;; ++it) {
    if (!propagate(z, true, zT)) return;
    const Eigen::VectorXd dz = lu.solve(zT - z);
    const double X = std::max(r.last_period.cwiseAbs().maxCoeff(), 1e-300);
    const double previous = r.error_estimate;
    r.error_estimate = to_x(dz.head(N)).cwiseAbs().maxCoeff() / X;
    r.newton_iterations = it + 1;
    if (!std::isfinite(r.error_estimate)) {
      run.fail(TimeDomainResult::Status::diverged, "shooting: NaN in the periodicity residual");
      return;
    }
    if (r.error_estimate <= o.tolerance || it + 1 >= o.max_newton) break;
    // The model is linear: a correction that does not shrink is the
    // integrator's error, which more Newton steps cannot remove.
    if (it > 0 && r.error_estimate > 0.5 * previous) {
      stalled = true;
      break;
    }
    z += dz;
  }
  run.finish();
  if (!(r.error_estimate <= o.tolerance)) {
    r.status = TimeDomainResult::Status::not_converged;
    r.message = "shooting: steady state not reached in " + std::to_string(r.newton_iterations) +
                " Newton steps (estimated error " + fmt(r.error_estimate) + " > tolerance " + fmt(o.tolerance) +
                (stalled ? "; the corrections stopped shrinking at the integrator's error: lower the accuracy)" : ")");
  }
}

}  // namespace

const char* to_string(TimeDomainResult::Status s) {
  using Status = TimeDomainResult::Status;
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::not_converged:
      return "not-converged";
    case Status::cpu_limit:
      return "cpu-limit";
    case Status::step_limit:
      return "step-limit";
    case Status::integrator_failed:
      return "integrator-failed";
    case Status::diverged:
      return "diverged";
    case Status::singular:
      return "singular";
  }
  return "?";
}

double estimate_memory_bytes(int elements) {
  const double nd = 3.0 * (elements + 1);
  return 24 * nd * nd * 8;
}

double estimate_fixed_step_cpu_seconds(double steps, int coordinates) {
  const double N = coordinates;
  return steps * 3e-5 * std::max(1.0, N * N / 144.0);
}

const char* to_string(SteadyMethod m) {
  return m == SteadyMethod::shooting ? "shooting" : "periods";
}

TimeDomainResult time_domain_steady_state(const mechanism::PeriodicModel& model, double Omega,
                                          const TimeDomainOptions& o) {
  if (o.samples <= 2 * o.harmonics) throw std::invalid_argument("time domain: need samples > 2 harmonics");
  if (!is_integrator(o.integrator)) {
    throw std::invalid_argument("expected an integrator among " + integrator_names(", ") + ", got '" + o.integrator +
                                "'");
  }
  const std::unique_ptr<SliderCrankSystem> rep = make_slider_crank_system(model, Omega);
  TimeDomainResult r;
  r.method = o.steady;
  r.representation = rep->representation();
  if (o.steady == SteadyMethod::shooting) {
    by_shooting(*rep, o, r);
  } else {
    by_periods(*rep, o, r);
  }
  r.stable = r.floquet_multiplier < 1;
  return r;
}

}  // namespace flexcrank::simbody
