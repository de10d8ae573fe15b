// flexcrank simulate: the periodic steady state by Simbody time integration
// (consistent-mass or node-body rod), period after period or by shooting.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <utility>

#include "commands.h"
#include "errors.h"
#include "flexcrank/simbody/time_domain.h"
#include "json_writer.h"
#include "options.h"
#include "output_files.h"
#include "parallel.h"
#include "svg_chart.h"
#include "target_error_options.h"

namespace flexcrank::cli {
namespace {

const char* kSchemaSimulate = "flexcrank.simulate/3";

struct SimulateOptions {
  std::string periods, steady, integrator, accuracy, fixed_step, max_cpu, out, harmonics, tolerance, animate,
      exaggerate, max_memory_gb, target_error;
};

struct SimulateRequest {
  model::MechanismSpec spec;
  simbody::TimeDomainOptions time_domain;
  hb::TargetChoice target;
  double tolerance = 0;   // > 0: --target-error was given
  double exaggerate = 0;  // 0: default
};

// The integrator, the steady-state method and the period count.
void parse_method(const SimulateOptions& options, simbody::TimeDomainOptions& to) {
  if (!options.integrator.empty()) {
    if (!simbody::is_integrator(options.integrator)) {
      throw model::InputError("option --integrator: expected " + simbody::integrator_names("|") + ", got '" +
                              options.integrator + "'");
    }
    to.integrator = options.integrator;
  }
  if (!options.steady.empty()) {
    if (options.steady == "shooting") {
      to.steady = simbody::SteadyMethod::shooting;
    } else if (options.steady != "periods") {
      throw model::InputError("option --steady: expected periods or shooting, got '" + options.steady + "'");
    }
  }
  if (to.steady == simbody::SteadyMethod::shooting && !options.periods.empty()) {
    throw model::InputError("options --periods and --steady shooting conflict: shooting chooses its own periods");
  }
  if (!options.periods.empty()) to.periods = parse_int_in("--periods", options.periods, 2, 1000000);
}

// Accuracy, step, caps, tolerance and the reported harmonics.
void parse_accuracy(const SimulateOptions& options, simbody::TimeDomainOptions& to) {
  if (!options.fixed_step.empty() && !options.accuracy.empty()) {
    throw model::InputError("options --fixed-step and --accuracy conflict: a fixed step has no error control");
  }
  if (!options.periods.empty() && !options.tolerance.empty()) {
    throw model::InputError("options --periods and --tolerance conflict: give a period count or a tolerance");
  }
  // Shooting's error estimate includes the integrator's error, amplified by
  // the periodicity solve (measured ~1e-8 at accuracy 1e-10 on the default
  // model): its defaults are a ten times finer accuracy, tolerance 1e-7.
  if (to.steady == simbody::SteadyMethod::shooting) {
    to.accuracy = 1e-10;
    to.tolerance = 1e-7;
  }
  if (!options.accuracy.empty()) to.accuracy = parse_positive("--accuracy", options.accuracy, 0.1);
  if (!options.fixed_step.empty()) to.fixed_step = parse_positive("--fixed-step", options.fixed_step, 1.0);
  if (!options.max_cpu.empty()) to.max_cpu_s = parse_positive("--max-cpu", options.max_cpu, 1e6);
  if (!options.tolerance.empty()) to.tolerance = parse_positive("--tolerance", options.tolerance, 0.1);
  if (!options.harmonics.empty()) {
    to.harmonics = parse_int("--harmonics", options.harmonics);
    check_range("--harmonics", model::Param::harmonics, to.harmonics);
    to.samples = std::max(64, 4 * to.harmonics);
  }
}

// --target-error: half the budget for the model (elements and modes, as hb
// chooses them), half for the time domain: the steady-state estimate to a
// quarter, the integrator's accuracy 100 times below the budget (its error
// on the steady state is up to ~20x the accuracy: README work-precision
// table). The reported harmonics cover the truncation hb would need.
void apply_simulate_target(const CommonOptions& common, const SimulateOptions& options, SimulateRequest& q) {
  std::vector<std::string> given;
  for (const auto& [name, text] : {std::pair<const char*, const std::string&>{"--elements", common.elements},
                                   {"--modes", common.modes},
                                   {"--quasi-static", common.quasi_static},
                                   {"--accuracy", options.accuracy},
                                   {"--tolerance", options.tolerance},
                                   {"--fixed-step", options.fixed_step},
                                   {"--periods", options.periods}}) {
    if (!text.empty()) given.push_back(name);
  }
  q.tolerance = parse_target_error(options.target_error);
  q.target = apply_target_error(q.tolerance, given, q.spec, mechanism::Kinematics::exact, {q.spec.Omega}, {}, {});
  q.time_domain.tolerance = q.tolerance / 4;
  q.time_domain.accuracy = q.tolerance / 100;
  if (options.harmonics.empty()) {
    q.time_domain.harmonics = std::max(q.time_domain.harmonics, q.target.harmonics);
    q.time_domain.samples = std::max(64, 4 * q.time_domain.harmonics);
  }
}

// Refuses up front what would exceed the memory limit, or, with a fixed
// step (which fixes the step count), what the CPU cap would stop anyway.
void check_simulate_cost(const SimulateOptions& options, const SimulateRequest& q) {
  const double limit_gb = parse_limit("--max-memory-gb", options.max_memory_gb, 4, 1e6);
  const double gb = simbody::estimate_memory_bytes(q.spec.elements) / 1e9;
  if (gb > limit_gb) {
    std::ostringstream os;
    os.precision(2);
    os << "option --elements " << q.spec.elements << ": the Simbody rod needs an estimated " << gb << " GB (limit "
       << model::format_number(limit_gb) << " GB; raise it with --max-memory-gb)";
    throw model::InputError(os.str());
  }
  const simbody::TimeDomainOptions& to = q.time_domain;
  if (to.fixed_step <= 0) return;
  const double T = 2 * M_PI / q.spec.Omega, periods = to.periods > 0 ? to.periods : 2;
  const double steps = periods * T / to.fixed_step;
  const double cpu = simbody::estimate_fixed_step_cpu_seconds(steps, model::equation_size(q.spec));
  if (cpu > to.max_cpu_s) {
    std::ostringstream os;
    os.precision(2);
    os << "options --fixed-step " << model::format_number(to.fixed_step) << ": " << steps << " steps for " << periods
       << " periods need at least an estimated " << cpu << " s of CPU (limit --max-cpu "
       << model::format_number(to.max_cpu_s) << " s)";
    throw model::InputError(os.str());
  }
}

SimulateRequest parse_simulate(const CommonOptions& common, const SimulateOptions& options) {
  SimulateRequest q;
  q.spec = load_with_overrides(common);
  parse_method(options, q.time_domain);
  parse_accuracy(options, q.time_domain);
  if (!options.target_error.empty()) apply_simulate_target(common, options, q);
  refuse_directory("--out", options.out);
  refuse_directory("--animate", options.animate);
  check_simulate_cost(options, q);
  if (!options.exaggerate.empty()) {
    if (options.animate.empty()) throw model::InputError("option --exaggerate: needs --animate FILE.svg");
    q.exaggerate = parse_positive("--exaggerate", options.exaggerate, 1e9);
  }
  return q;
}

void require_finite(const simbody::TimeDomainResult& r, const hb::PeriodicSolution& derived) {
  if (!r.steady.coefficients.allFinite() || !derived.coefficients.allFinite()) {
    throw NumericalFailure("simulate: NaN or Inf in the steady state");
  }
  if (!(r.crank_torque.allFinite() && r.slider_displacement.allFinite())) {
    throw NumericalFailure("simulate: NaN or Inf in the crank torque or the slider displacement");
  }
}

// The reported period: t, independent dofs, v_B (exact geometry), D_B and
// the physical crank torque, as Simbody computed them, and D_B_total from
// Simbody's dofs (hb::derived_at).
std::string simulate_csv(const mechanism::PeriodicModel& m, const simbody::TimeDomainResult& r,
                         const hb::PeriodicSolution& derived, double Omega) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "t_s";
  for (const std::string& d : m.dofs().names) csv << "," << d;
  csv << "," << derived.names[0] << ",D_B_m,crank_torque_Nm,D_B_total_m\n";
  const Eigen::MatrixXd samples = r.last_period.transpose();  // a sample per column
  for (int i = 0; i < r.last_period.rows(); ++i) {
    const double t = r.sample_times(i);
    const hb::DerivedAt d = hb::derived_at(m, samples.col(i), Omega * t);
    csv << t;
    for (int j = 0; j < r.last_period.cols(); ++j) csv << "," << r.last_period(i, j);
    csv << "," << d.v_B << "," << r.slider_displacement(i) << "," << r.crank_torque(i) << "," << d.D_B_total << "\n";
  }
  return csv.str();
}

// The nodal displacements of every sample of the reported period, and the
// largest |u|, |v| among them.
std::vector<Eigen::VectorXd> nodal_period(const mechanism::PeriodicModel& m, const simbody::TimeDomainResult& r,
                                          double Omega, double& largest) {
  const fe::RodMesh& mesh = m.mesh();
  std::vector<Eigen::VectorXd> q(static_cast<size_t>(r.last_period.rows()));
  largest = 0;
  for (Eigen::Index i = 0; i < r.last_period.rows(); ++i) {
    const mechanism::RigidMotion k = m.kinematics().exact(Omega * r.sample_times(i));
    Eigen::VectorXd& qi = q[static_cast<size_t>(i)];
    qi = m.dofs().expand(r.last_period.row(i).transpose(), mesh.dofs(), k.tau);
    for (int n = 0; n < mesh.nodes(); ++n) {
      largest = std::max({largest, std::abs(qi(fe::RodMesh::u(n))), std::abs(qi(fe::RodMesh::v(n)))});
    }
  }
  return q;
}

// The reported period as an animated SVG: rod positions A + (s + K u) e_i +
// K v e_j with the deformation exaggerated K times (default: the largest
// nodal displacement drawn at 5% of L).
std::string rod_animation(const mechanism::PeriodicModel& m, const simbody::TimeDomainResult& r, double Omega,
                          double K) {
  const fe::RodMesh& mesh = m.mesh();
  double largest = 0;
  const std::vector<Eigen::VectorXd> q = nodal_period(m, r, Omega, largest);
  if (K <= 0) K = largest > 0 ? 0.05 * mesh.length() / largest : 1.0;
  std::vector<chart::MechanismFrame> frames;
  for (Eigen::Index i = 0; i < r.last_period.rows(); ++i) {
    const double th = Omega * r.sample_times(i);
    const mechanism::RigidMotion k = m.kinematics().exact(th);
    chart::MechanismFrame f;
    f.Ax = m.kinematics().r() * std::cos(th);
    f.Ay = m.kinematics().r() * std::sin(th);
    const double c = std::cos(k.phi), sn = std::sin(k.phi);  // e_i = (c, -sn), e_j = (sn, c)
    const Eigen::VectorXd& qi = q[static_cast<size_t>(i)];
    for (int n = 1; n < mesh.nodes(); ++n) {
      const double a = mesh.node_position(n) + K * qi(fe::RodMesh::u(n)), b = K * qi(fe::RodMesh::v(n));
      f.nodes.emplace_back(f.Ax + a * c + b * sn, f.Ay - a * sn + b * c);
    }
    frames.push_back(std::move(f));
  }
  std::ostringstream title, foot;
  title << "Flexible connecting rod over one period at " << Omega << " rad/s, lambda " << m.kinematics().lambda()
        << ", " << fe::to_string(m.options().bc) << " end (deformation x" << std::setprecision(3) << K << ")";
  foot << "flexcrank simulate (Simbody, " << r.representation << "); slowed down " << std::setprecision(3)
       << 4.0 / (2 * M_PI / Omega) << " times";
  return chart::svg_mechanism_animation(title.str(), frames, 4.0, foot.str());
}

Json simulate_json(const SimulateRequest& q, const simbody::TimeDomainResult& r, const hb::PeriodicSolution& derived,
                   double max_slope) {
  const simbody::TimeDomainOptions& to = q.time_domain;
  Json j;
  j["schema"] = kSchemaSimulate;
  Json mj = model_json(q.spec);
  mj["kinematics"] = "exact";
  mj["harmonics"] = to.harmonics;
  j["model"] = mj;
  add_steady_state_json(j, r.steady, derived, max_slope);
  j["stats"] = Json{{"steps_taken", r.stats.steps_taken},
                    {"steps_attempted", r.stats.steps_attempted},
                    {"realizations", r.stats.realizations},
                    {"error_test_failures", r.stats.error_test_failures},
                    {"projections", r.stats.projections}};
  j["cpu_s"] = r.cpu_s;
  j["periods"] = r.periods;
  j["steady_method"] = simbody::to_string(r.method);
  j["steady_error_estimate"] = r.error_estimate;
  if (r.method == simbody::SteadyMethod::shooting) {
    j["newton_iterations"] = r.newton_iterations;
  } else {
    j["last_period_difference"] = r.difference;
  }
  j["floquet_max_multiplier"] = r.floquet_multiplier;
  j["stable"] = r.stable;
  Eigen::Index peak = 0;
  r.crank_torque.cwiseAbs().maxCoeff(&peak);
  j["crank_torque"] = Json{{"mean_Nm", r.crank_torque.mean()},
                           {"peak_abs_Nm", std::abs(r.crank_torque(peak))},
                           {"mean_power_W", r.crank_torque.mean() * q.spec.Omega}};
  j["representation"] = r.representation;
  j["integrator"] = to.integrator;
  j["accuracy"] = to.accuracy;
  if (q.tolerance > 0) j["target_error"] = target_json(q.tolerance, q.target);
  return j;
}

void print_amplitudes(const hb::PeriodicSolution& x) {
  const Eigen::VectorXd A = x.amplitude();
  for (int i = 0; i < x.size(); ++i) {
    std::cout << std::setw(10) << x.names[static_cast<size_t>(i)] << std::setw(15) << x.coefficients(0, i)
              << std::setw(15) << A(i) << "\n";
  }
}

void write_simulate_text(const SimulateRequest& q, const simbody::TimeDomainResult& r,
                         const hb::PeriodicSolution& derived) {
  const simbody::TimeDomainOptions& to = q.time_domain;
  if (q.tolerance > 0) {
    print_target(std::cout, q.tolerance, q.target, false);
    std::cout << "  time domain: accuracy " << to.accuracy << ", steady-state tolerance " << to.tolerance << "\n";
  }
  std::cout << "Simbody steady state at Omega = " << q.spec.Omega << " rad/s, lambda = " << q.spec.lambda() << ", "
            << fe::to_string(q.spec.bc) << " end, " << r.representation << ", integrator " << to.integrator << "\n  "
            << simbody::to_string(r.method) << ": " << r.periods << " periods";
  if (r.method == simbody::SteadyMethod::shooting) std::cout << " (" << r.newton_iterations << " Newton steps)";
  std::cout << ", estimated steady-state error " << r.error_estimate;
  if (r.method == simbody::SteadyMethod::periods) std::cout << " (last two periods differ by " << r.difference << ")";
  std::cout << ", largest Floquet multiplier " << r.floquet_multiplier << ", stable: " << (r.stable ? "true" : "false")
            << ", " << r.stats.steps_taken << " steps, " << r.cpu_s << " s CPU\n"
            << "  crank torque: mean " << r.crank_torque.mean() << " N m (power "
            << r.crank_torque.mean() * q.spec.Omega << " W), peak " << r.crank_torque.cwiseAbs().maxCoeff() << " N m\n";
  std::cout << std::setw(10) << "dof" << std::setw(15) << "c0" << std::setw(15) << "A_p"
            << "\n"
            << std::setprecision(6);
  print_amplitudes(r.steady);
  print_amplitudes(derived);
}

void run_simulate(const CommonOptions& common, const SimulateOptions& options) {
  SimulateRequest q = parse_simulate(common, options);
  const mechanism::PeriodicModel m = model::make_periodic_model(q.spec);
  Progress progress(1, "periods");
  q.time_domain.on_period = [&progress](int done, int most) { progress.set(done, most); };
  const simbody::TimeDomainResult r = simbody::time_domain_steady_state(m, q.spec.Omega, q.time_domain);
  progress.finish();
  if (r.status != simbody::TimeDomainResult::Status::ok) throw NumericalFailure("simulate: " + r.message);
  double max_slope = 0;
  const hb::PeriodicSolution derived = hb::derived_outputs(m, r.steady, &max_slope);
  require_finite(r, derived);
  if (!options.out.empty()) write_file_atomic(options.out, simulate_csv(m, r, derived, q.spec.Omega));
  if (!options.animate.empty()) {
    write_file_atomic(options.animate, rod_animation(m, r, q.spec.Omega, q.exaggerate));
  }
  if (!r.stable) {
    std::cerr << "flexcrank: warning: the periodic steady state is unstable (largest Floquet multiplier "
              << r.floquet_multiplier << " from Simbody's monodromy)\n";
  }
  warn_if_large_slope(max_slope, q.spec.Omega);
  if (common.json) {
    std::cout << simulate_json(q, r, derived, max_slope).dump(2) << "\n";
  } else {
    write_simulate_text(q, r, derived);
  }
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* c =
      app.add_subcommand("simulate", "steady state by Simbody time integration (consistent or node-body rod)");
  add_common_options(c, *common, false);
  c->add_option("--periods", options->periods, "integrate exactly this many periods (default: until converged)");
  c->add_option("--steady", options->steady,
                "periods (integrate until converged, default) or shooting (Newton on periodicity)");
  c->add_option("--integrator", options->integrator, simbody::integrator_names("|") + " (default cpodes)");
  c->add_option("--accuracy", options->accuracy, "integrator accuracy (default 1e-9; 1e-10 with --steady shooting)");
  c->add_option("--fixed-step", options->fixed_step, "fixed step size [s] (no error control)");
  c->add_option("--max-cpu", options->max_cpu, "CPU-time cap [s] (default 60)");
  c->add_option("--tolerance", options->tolerance,
                "steady-state error estimate to reach (default 1e-8; 1e-7 with --steady shooting)");
  c->add_option("--harmonics", options->harmonics, "harmonics of the reported steady state (default 12)");
  c->add_option("--out", options->out, "CSV of the reported period: t, dofs, v_B, D_B, crank torque, D_B_total");
  c->add_option("--animate", options->animate, "animated SVG of the deformed rod over the reported period");
  c->add_option("--max-memory-gb", options->max_memory_gb, "refuse up front above this memory estimate (default 4)");
  c->add_option("--exaggerate", options->exaggerate, "deformation scale of --animate (default: largest at 5% of L)");
  c->add_option("--target-error", options->target_error,
                "choose elements, modes, accuracy and tolerance for this error of the steady state (see README)");
  c->callback([common, options] { run_simulate(*common, *options); });
}

}  // namespace flexcrank::cli
