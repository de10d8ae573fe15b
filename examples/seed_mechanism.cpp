// The seed's mechanism end to end with the library (README "Using the
// library"): load the model file, harmonic balance with Floquet, then the
// same steady state from Simbody time integration, side by side.
//   ./build/bin/seed_mechanism models/fung_chen_1997.urdf
#include <cstdio>

#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/time_domain.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: seed_mechanism MODEL.urdf\n");
    return 2;
  }
  using namespace flexcrank;
  try {
    const model::MechanismSpec spec = model::load_model(argv[1]);
    const mechanism::PeriodicModel rod = model::make_periodic_model(spec);  // M(t), C(t), K(t), F(t)

    // Frequency domain: harmonic balance and Floquet stability.
    const hb::HarmonicBalance solver(rod, mechanism::Kinematics::exact, 12);
    const hb::SteadyState hbs = hb::solve_steady_state(solver, spec.Omega, {});
    if (hbs.hb.status != hb::HbStatus::ok) return 3;

    // Time domain: the Simbody system (consistent mass, custom slider-end
    // constraint), integrated period by period with CPodes.
    const simbody::TimeDomainResult sim = simbody::time_domain_steady_state(rod, spec.Omega, {});
    if (sim.status != simbody::TimeDomainResult::Status::ok) {
      std::fprintf(stderr, "%s\n", sim.message.c_str());
      return 3;
    }

    const Eigen::VectorXd a = hbs.hb.solution.amplitude(), b = sim.steady.amplitude();
    std::printf("%-8s %14s %14s\n", "dof", "A_p (hb)", "A_p (Simbody)");
    for (int i = 0; i < rod.size(); ++i) {
      std::printf("%-8s %14.8g %14.8g\n", rod.dofs().names[static_cast<size_t>(i)].c_str(), a(i), b(i));
    }
    std::printf("stable: %s (largest Floquet multiplier %.3g); Simbody: %d periods, %.3g s CPU\n",
                hbs.floquet.stable ? "true" : "false", hbs.floquet.max_multiplier, sim.periods, sim.cpu_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "seed_mechanism: %s\n", e.what());
    return 2;
  }
  return 0;
}
