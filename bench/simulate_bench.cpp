// Simbody steady state per integrator (the speed goal in docs/benchmarks.md): default model,
// Omega = 100 rad/s, lambda = 0.2, both representations. Prints CPU seconds,
// realizations and the amplitude error against harmonic balance (exact), and
// the HB cost at the same accuracy.
//   ./build/bin/bench_simulate [max_cpu_s = 2]
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/time_domain.h"

int main(int argc, char** argv) {
  using namespace flexcrank;
  const double cap = argc > 1 ? std::atof(argv[1]) : 2.0;
  std::printf("%-12s %-22s %9s %10s %12s %12s  %s\n", "mass", "integrator", "accuracy", "cpu_s", "realizations",
              "error", "status");
  for (fe::MassModel mass : {fe::MassModel::consistent, fe::MassModel::lumped}) {
    model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
    s.mass = mass;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const clock_t c0 = std::clock();
    const hb::HarmonicBalance hbs(m, mechanism::Kinematics::exact, 12);
    const hb::HbResult ref = hbs.solve(s.Omega);
    const double hb_cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const hb::PeriodicSolution& b = ref.solution;
    for (const char* integ : simbody::kIntegrators) {
      for (double acc : {1e-6, 1e-8}) {
        simbody::TimeDomainOptions o;
        o.integrator = integ;
        o.accuracy = acc;
        o.max_cpu_s = cap;
        const simbody::TimeDomainResult r = simbody::time_domain_steady_state(m, s.Omega, o);
        double err = NAN;
        if (r.status == simbody::TimeDomainResult::Status::ok) {
          err = hb::harmonic_error(r.steady, b);
        }
        std::printf("%-12s %-22s %9.0e %10.3f %12ld %12.3g  %s%s\n", fe::to_string(mass), integ, acc, r.cpu_s,
                    r.stats.realizations, err, simbody::to_string(r.status),
                    r.status == simbody::TimeDomainResult::Status::ok
                        ? ""
                        : (" (t = " + std::to_string(r.time_reached) + " s)").c_str());
      }
    }
    {
      simbody::TimeDomainOptions o;  // shooting with the CLI's defaults for it
      o.steady = simbody::SteadyMethod::shooting;
      o.accuracy = 1e-10;
      o.tolerance = 1e-7;
      o.max_cpu_s = 10 * cap;
      const simbody::TimeDomainResult r = simbody::time_domain_steady_state(m, s.Omega, o);
      double err = NAN;
      if (r.status == simbody::TimeDomainResult::Status::ok) {
        err = hb::harmonic_error(r.steady, b);
      }
      std::printf("%-12s %-22s %9.0e %10.3f %12ld %12.3g  %s (%d periods)\n", fe::to_string(mass), "cpodes shooting",
                  o.accuracy, r.cpu_s, r.stats.realizations, err, simbody::to_string(r.status), r.periods);
    }
    std::printf("%-12s hb exact (H = 12): %.4f s CPU (one point, including the Fourier transform)\n",
                fe::to_string(mass), hb_cpu);
  }
  // Quasi-static shapes (docs/model.md): 1 mode, the shapes above 3e4 rad/s
  // without inertia; error against hb of the same model. The explicit
  // integrators finish here (cap 30 x the above).
  model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  s.modes = 1;
  s.quasi_static_above = 3e4;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const hb::PeriodicSolution b = hb::HarmonicBalance(m, mechanism::Kinematics::exact, 12).solve(s.Omega).solution;
  std::printf("quasi-static (1 mode + %d shapes): explicit Euler limit %.3g s\n", m.quasi_static(),
              m.explicit_euler_step_limit(0, s.Omega, mechanism::Kinematics::exact));
  for (const char* integ : simbody::kIntegrators) {
    simbody::TimeDomainOptions o;
    o.integrator = integ;
    o.accuracy = 1e-6;
    o.max_cpu_s = 30 * cap;
    const simbody::TimeDomainResult r = simbody::time_domain_steady_state(m, s.Omega, o);
    double err = NAN;
    if (r.status == simbody::TimeDomainResult::Status::ok) {
      err = hb::harmonic_error(r.steady, b);
    }
    std::printf("%-12s %-22s %9.0e %10.3f %12ld %12.3g  %s\n", "quasi-static", integ, o.accuracy, r.cpu_s,
                r.stats.realizations, err, simbody::to_string(r.status));
  }
}
