#include "flexcrank/simbody/time_domain.h"

#include <cmath>
#include <ctime>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <Simbody.h>

#include "flexcrank/hb/floquet.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/simbody/consistent_slider_crank.h"
#include "flexcrank/simbody/node_body_slider_crank.h"

namespace flexcrank::simbody {
namespace {

std::unique_ptr<SimTK::Integrator> make_integrator(const std::string& name, const SimTK::System& sys) {
  using namespace SimTK;
  if (name == "rk-merson") return std::make_unique<RungeKuttaMersonIntegrator>(sys);
  if (name == "rk3") return std::make_unique<RungeKutta3Integrator>(sys);
  if (name == "rk-feldberg") return std::make_unique<RungeKuttaFeldbergIntegrator>(sys);
  if (name == "rk2") return std::make_unique<RungeKutta2Integrator>(sys);
  if (name == "cpodes") return std::make_unique<CPodesIntegrator>(sys, CPodes::BDF, CPodes::Newton);
  if (name == "verlet") return std::make_unique<VerletIntegrator>(sys);
  if (name == "semi-explicit-euler2") return std::make_unique<SemiExplicitEuler2Integrator>(sys);
  if (name == "explicit-euler") return std::make_unique<ExplicitEulerIntegrator>(sys);
  throw std::logic_error("unknown integrator " + name);  // names are checked by the caller
}

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

template <class Representation>
TimeDomainResult run(const Representation& rep, const mechanism::PeriodicModel& model, double Omega,
                     const TimeDomainOptions& o) {
  using Status = TimeDomainResult::Status;
  TimeDomainResult r;
  const double cpu0 = cpu_seconds();
  std::unique_ptr<SimTK::Integrator> integ = make_integrator(o.integrator, rep.system());
  if (o.fixed_step > 0) {
    integ->setFixedStepSize(o.fixed_step);
  } else {
    integ->setAccuracy(o.accuracy);
  }
  integ->setInternalStepLimit(2000);  // return often enough to check the caps
  integ->initialize(rep.initial_state());

  // Largest Floquet multiplier of the same model (the transient's decay).
  const mechanism::PeriodicModelAtSpeed sys(model, Omega, mechanism::Kinematics::exact);
  r.floquet_multiplier = hb::floquet(sys.homogeneous(), hb::default_floquet_steps(model, Omega)).max_multiplier;

  const double T = rep.period();
  const double scale_limit = 1e3 * model.mesh().length();  // "diverged": |x| beyond 1000 L
  const int N = model.size();
  Eigen::MatrixXd samples(o.samples, N);
  hb::PeriodicSolution previous;
  auto stats = [&] {
    r.stats = {integ->getNumStepsTaken(), integ->getNumStepsAttempted(), integ->getNumRealizations(),
               integ->getNumErrorTestFailures(), integ->getNumProjections()};
    r.time_reached = integ->getTime();
    r.cpu_s = cpu_seconds() - cpu0;
  };
  auto fail = [&](Status s, const std::string& why) {
    stats();
    r.status = s;
    r.message = why + " at t = " + fmt(r.time_reached) + " s (" + std::to_string(r.periods) + " periods, " +
                std::to_string(r.stats.steps_taken) + " steps, " + fmt(r.cpu_s) + " s CPU)";
    return r;
  };
  const int last = o.periods > 0 ? o.periods : o.max_periods;
  for (int k = 0; k < last; ++k) {
    for (int i = 0; i < o.samples; ++i) {
      const double t = (k * o.samples + i) * T / o.samples;
      while (integ->getTime() < t * (1 - 1e-14) - 1e-300) {
        SimTK::Integrator::SuccessfulStepStatus st;
        try {
          st = integ->stepTo(t);
        } catch (const std::exception& e) {
          std::string w = e.what();
          for (char& c : w) if (c == '\n') c = ' ';
          return fail(Status::integrator_failed, "integrator " + o.integrator + " failed (" + w.substr(0, 200) + ")");
        }
        if (st == SimTK::Integrator::EndOfSimulation) {
          return fail(Status::integrator_failed, "integrator " + o.integrator + " ended the simulation");
        }
        if (cpu_seconds() - cpu0 > o.max_cpu_s) {
          return fail(Status::cpu_limit, "CPU limit of " + fmt(o.max_cpu_s) + " s reached");
        }
        if (integ->getNumStepsTaken() > o.max_steps) {
          return fail(Status::step_limit, "step limit of " + std::to_string(o.max_steps) + " reached");
        }
        const SimTK::Vector& y = integ->getState().getY();
        for (int j = 0; j < y.size(); ++j) {
          if (!std::isfinite(y[j]) || std::abs(y[j]) > scale_limit * Omega * 1e3) {
            return fail(Status::diverged, "the integration diverged (state " + fmt(y[j]) + ")");
          }
        }
      }
      const Eigen::VectorXd x = rep.independent_dofs(integ->getState());
      if (!x.allFinite() || x.cwiseAbs().maxCoeff() > scale_limit) {
        return fail(Status::diverged, "the integration diverged (deformation " + fmt(x.cwiseAbs().maxCoeff()) + " m or rad)");
      }
      samples.row(i) = x.transpose();
    }
    r.periods = k + 1;
    r.steady = hb::fit_periodic(samples, o.harmonics, model.dofs().names);
    r.last_period = samples;
    if (k > 0) {
      const double big = std::max(r.steady.coefficients.cwiseAbs().maxCoeff(), 1e-300);
      r.difference = (r.steady.coefficients - previous.coefficients).cwiseAbs().maxCoeff() / big;
      const double mu = std::min(r.floquet_multiplier, 1.0);
      r.error_estimate = mu < 1 ? r.difference * mu / (1 - mu) : INFINITY;
      if (o.periods == 0 && r.error_estimate <= o.tolerance) break;
    }
    previous = r.steady;
  }
  stats();
  if (o.periods == 0 && !(r.error_estimate <= o.tolerance)) {
    r.status = Status::not_converged;
    r.message = "steady state not reached in " + std::to_string(r.periods) + " periods (estimated error " +
                fmt(r.error_estimate) + ", largest Floquet multiplier " + fmt(r.floquet_multiplier) + ")";
  }
  return r;
}

}  // namespace

bool is_integrator(const std::string& name) {
  for (const char* n : kIntegrators) {
    if (name == n) return true;
  }
  return false;
}

std::string integrator_names(const char* sep) {
  std::string list;
  for (const char* n : kIntegrators) list += (list.empty() ? "" : sep) + std::string(n);
  return list;
}

const char* to_string(TimeDomainResult::Status s) {
  using Status = TimeDomainResult::Status;
  switch (s) {
    case Status::ok: return "ok";
    case Status::not_converged: return "not-converged";
    case Status::cpu_limit: return "cpu-limit";
    case Status::step_limit: return "step-limit";
    case Status::integrator_failed: return "integrator-failed";
    case Status::diverged: return "diverged";
  }
  return "?";
}

TimeDomainResult time_domain_steady_state(const mechanism::PeriodicModel& model, double Omega,
                                          const TimeDomainOptions& o) {
  if (o.samples <= 2 * o.harmonics) throw std::invalid_argument("time domain: need samples > 2 harmonics");
  if (!is_integrator(o.integrator)) {
    throw std::invalid_argument("expected an integrator among " + integrator_names(", ") + ", got '" +
                                o.integrator + "'");
  }
  if (model.options().mass == fe::MassModel::lumped) {
    const NodeBodySliderCrank rep(model, Omega);
    TimeDomainResult r = run(rep, model, Omega, o);
    r.representation = "node-body (lumped masses as Simbody bodies)";
    return r;
  }
  const ConsistentSliderCrank rep(model, Omega);
  TimeDomainResult r = run(rep, model, Omega, o);
  r.representation = "consistent (mass-orthonormal carriers)";
  return r;
}

}  // namespace flexcrank::simbody
