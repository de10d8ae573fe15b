// flexcrank hb: the periodic steady state by harmonic balance, with its
// Floquet stability.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.h"
#include "errors.h"
#include "json_writer.h"
#include "options.h"
#include "target_error_options.h"

namespace flexcrank::cli {
namespace {

const char* kSchemaHb = "flexcrank.hb/3";

struct HbRequest {
  model::MechanismSpec spec;
  hb::SteadyStateOptions steady;
  hb::TargetChoice target;
  double tolerance = 0;  // > 0: --target-error was given
};

HbRequest parse_hb(const CommonOptions& common, const HbOptions& options) {
  HbRequest q;
  q.spec = load_with_overrides(common);
  q.steady = steady_options(options, q.spec);
  if (!options.target_error.empty()) {
    q.tolerance = parse_target_error(options.target_error);
    q.target = apply_target_error(q.tolerance, hb_choices_given(common, options), q.spec, q.steady.kinematics,
                                  {q.spec.Omega}, {}, {});
    q.steady.harmonics = q.target.harmonics;
  }
  check_memory(options, q.spec, q.steady);
  const int H = q.steady.harmonics > 0 ? q.steady.harmonics : hb::default_harmonics(q.spec.lambda());
  check_cpu_estimate(options.max_cpu, "options --elements " + std::to_string(q.spec.elements),
                     hb::estimate_cpu_seconds(model::equation_size(q.spec), q.spec.modes == 0, H, q.steady.kinematics,
                                              q.steady.stability));
  return q;
}

Json steady_json(const HbRequest& q, const hb::HarmonicBalance& solver, const hb::SteadyState& s) {
  Json j;
  j["schema"] = kSchemaHb;
  Json mj = model_json(q.spec);
  mj["kinematics"] = mechanism::to_string(q.steady.kinematics);
  mj["harmonics"] = solver.harmonics();
  j["model"] = mj;
  add_steady_state_json(j, s.hb.solution, s.derived, s.max_slope);
  j["mid_node"] = solver.model().mid_node() + 1;
  if (s.has_floquet) {
    j["floquet_max_multiplier"] = s.floquet.max_multiplier;
    j["floquet_exponent"] = s.floquet.exponent;
    j["stable"] = s.floquet.stable;
    j["floquet_steps"] = s.floquet.steps;
    j["floquet_error_estimate"] = s.floquet.error_estimate;
  } else {
    j["floquet_max_multiplier"] = nullptr;
    j["floquet_exponent"] = nullptr;
    j["stable"] = nullptr;
  }
  j["solver"] = Json{{"method", s.hb.method},
                     {"iterations", s.hb.iterations},
                     {"reciprocal_condition", s.hb.rcond},
                     {"coefficient_samples", solver.samples()}};
  if (q.tolerance > 0) j["target_error"] = target_json(q.tolerance, q.target);
  return j;
}

// A table row: c0, A_p and the first `show` harmonic amplitudes of a column.
void print_row(const std::string& name, double c0, double amplitude, const Eigen::MatrixXd& harmonics, int col,
               int show) {
  std::cout << std::setw(10) << name << std::setw(15) << c0 << std::setw(15) << amplitude;
  for (int k = 1; k <= show; ++k) std::cout << std::setw(14) << harmonics(k - 1, col);
  std::cout << "\n";
}

void print_rows(const hb::PeriodicSolution& x, int show) {
  const Eigen::VectorXd A = x.amplitude();
  const Eigen::MatrixXd Hk = x.harmonic_amplitudes();
  for (int i = 0; i < x.size(); ++i)
    print_row(x.names[static_cast<size_t>(i)], x.coefficients(0, i), A(i), Hk, i, show);
}

void write_hb_text(const HbRequest& q, const mechanism::PeriodicModel& m, const hb::SteadyState& s) {
  if (q.tolerance > 0) print_target(std::cout, q.tolerance, q.target, true);
  const hb::PeriodicSolution& x = s.hb.solution;
  std::cout << "Steady state at Omega = " << q.spec.Omega << " rad/s, lambda = " << q.spec.lambda() << ", "
            << fe::to_string(q.spec.bc) << " end, " << mechanism::to_string(q.steady.kinematics)
            << " kinematics, H = " << x.harmonics << " (" << s.hb.method << ")";
  if (m.reduced()) std::cout << ", " << q.spec.modes << " modes (" << m.size() << " coordinates)";
  if (m.quasi_static() > 0) std::cout << ", " << m.quasi_static() << " quasi-static";
  std::cout << "\n";
  const int show = std::min(3, x.harmonics);
  std::cout << std::setw(10) << "dof" << std::setw(15) << "c0" << std::setw(15) << "A_p";
  for (int k = 1; k <= show; ++k) std::cout << std::setw(14) << "|X_" + std::to_string(k) + "|";
  std::cout << "\n" << std::setprecision(6);
  print_rows(x, show);
  print_rows(s.derived, show);
  std::cout << "(units: m for u, v, D_B; rad for psi; mid node " << m.mid_node() + 1
            << "; D_B is the axial stretch's part, D_B_total adds the bent rod's end shortening)\n"
            << "largest slope of the rod: " << s.max_slope << " rad\n";
  if (s.has_floquet) {
    std::cout << "Floquet: largest multiplier " << s.floquet.max_multiplier << ", exponent " << s.floquet.exponent
              << " 1/s, " << (s.floquet.stable ? "stable" : "UNSTABLE") << "\n";
  }
}

void run_hb(const CommonOptions& common, const HbOptions& options) {
  const HbRequest q = parse_hb(common, options);
  const mechanism::PeriodicModel m = model::make_periodic_model(q.spec);
  const hb::HarmonicBalance solver(m, q.steady.kinematics, hb::resolved_harmonics(m, q.steady));
  const hb::SteadyState s = hb::solve_steady_state(solver, q.spec.Omega, q.steady);
  require_ok(s);
  warn_if_unstable(s);
  warn_if_large_slope(s.max_slope, q.spec.Omega);
  if (common.json) {
    std::cout << steady_json(q, solver, s).dump(2) << "\n";
  } else {
    write_hb_text(q, m, s);
  }
}

}  // namespace

void register_hb(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<HbOptions>();
  CLI::App* c = app.add_subcommand("hb", "periodic steady state by harmonic balance, with Floquet stability");
  add_common_options(c, *common, false);
  add_hb_options(c, *options);
  c->add_option("--target-error", options->target_error,
                "choose the cheapest elements, harmonics and modes for this error (psi_1 per harmonic; see README)");
  c->callback([common, options] { run_hb(*common, *options); });
}

}  // namespace flexcrank::cli
