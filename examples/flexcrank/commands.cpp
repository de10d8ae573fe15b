#include "commands.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "cli_common.h"
#include "flexcrank/simbody/time_domain.h"
#include "svg_chart.h"

namespace flexcrank::cli {

void add_common(CLI::App* c, CommonOptions& o, bool list_options) {
  c->add_option("MODEL", o.model, "model file (URDF with flexcrank extensions)")->required();
  c->add_option("--elements", o.elements, "finite elements N (1..1000)");
  c->add_option("--omega", o.omega, "crank speed [rad/s] (0, 1e6]");
  if (!list_options) {
    c->add_option("--lambda", o.lambda, "crank/rod ratio r/L (0, 0.95]; changes the crank length");
    c->add_option("--bc", o.bc, "end condition at B: slider|pinned");
  }
  c->add_option("--damping", o.damping, "Rayleigh ALPHA,BETA [1/s, s]");
  c->add_option("--mass", o.mass, "consistent|lumped");
  c->add_option("--modes", o.modes,
                "modal reduction: keep K fixed-interface modes (+ the slider-end mode); 0: full model");
  c->add_option("--quasi-static", o.quasi_static,
                "with --modes: the reduced shapes above W rad/s lose their inertia (follow the damping); 0: none");
  c->add_flag("--json", o.json, "machine-readable JSON on stdout");
}

namespace {

const char* kSchemaModes = "flexcrank.modes/1";
const char* kSchemaHb = "flexcrank.hb/1";
const char* kSchemaSweep = "flexcrank.sweep/1";
const char* kSchemaSimulate = "flexcrank.simulate/1";

void add_hb(CLI::App* c, HbOptions& o) {
  c->add_option("--harmonics", o.harmonics, "harmonics H (1..64); default from lambda, see README");
  c->add_option("--kinematics", o.kinematics, "exact|linear (default exact)");
  c->add_option("--geometric-stiffness", o.geometric_stiffness, "on|off (default: model file)");
  c->add_option("--stability", o.stability, "on|off: Floquet check (default on)");
  c->add_option("--max-memory-gb", o.max_memory_gb, "refuse up front above this memory estimate (default 4)");
  c->add_option("--max-cpu", o.max_cpu, "refuse up front above this CPU estimate [s] (default 86400)");
  c->add_option("--floquet-steps", o.floquet_steps,
                "initial Radau IIA steps per period for Floquet, doubled until max|mu| changes by <= 1e-6 relative "
                "(default: resolve the lowest natural frequency)");
}

std::string mode_kind(const mechanism::PeriodicModel& m, const Eigen::VectorXd& phi) {
  // Share of the mode's kinetic energy in axial dofs.
  const Eigen::MatrixXd& M = m.rod().M;
  double axial = 0, total = 0;
  const fe::DofMap& d = m.dofs();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(M.rows());
  for (int i = 0; i < d.size(); ++i) q(d.full_index[static_cast<size_t>(i)]) = phi(i);
  const Eigen::VectorXd Mq = M * q;
  for (int i = 0; i < q.size(); ++i) {
    total += q(i) * Mq(i);
    if (i % 3 == 0) axial += q(i) * Mq(i);
  }
  return axial > 0.5 * total ? "axial" : "bending";
}

void run_modes(const CommonOptions& o) {
  const model::MechanismSpec spec = load_with_overrides(o, true);  // the rod at rest: loads do not matter
  const mechanism::PeriodicModel m = model::make_periodic_model(spec);
  Eigen::MatrixXd shapes;
  const Eigen::VectorXd w = m.natural_frequencies(&shapes);
  if (!w.allFinite()) throw NumericalFailure("natural frequencies are NaN or Inf");
  if (o.json) {
    Json j;
    j["schema"] = kSchemaModes;
    j["model"] = model_json(spec);
    Json f = Json::array(), k = Json::array();
    for (int i = 0; i < w.size(); ++i) {
      f.push_back(w(i));
      k.push_back(mode_kind(m, shapes.col(i)));
    }
    j["frequencies_rad_s"] = f;
    j["mode_kind"] = k;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "Natural frequencies at rest, " << fe::to_string(spec.bc) << " end, " << spec.elements << " elements, "
            << fe::to_string(spec.mass) << " mass\n";
  std::cout << "  mode   omega [rad/s]         f [Hz]  kind\n";
  for (int i = 0; i < w.size(); ++i) {
    std::cout << std::setw(6) << i + 1 << std::setw(16) << std::setprecision(8) << w(i) << std::setw(15)
              << w(i) / (2 * M_PI) << "  " << mode_kind(m, shapes.col(i)) << "\n";
  }
}

Json steady_json(const model::MechanismSpec& spec, const hb::SteadyStateOptions& so, const hb::HarmonicBalance& solver,
                 const hb::SteadyState& s) {
  Json j;
  j["schema"] = kSchemaHb;
  Json mj = model_json(spec);
  mj["kinematics"] = mechanism::to_string(so.kinematics);
  mj["harmonics"] = solver.harmonics();
  j["model"] = mj;
  add_steady_state_json(j, s.hb.solution, s.derived);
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
  return j;
}

// --target-error TOL (hb, sweep, simulate): refuses what it conflicts with
// (`given`: the options it chooses that were given), chooses the cheapest
// model meeting TOL at every speed in `omegas`, crank ratio in `lambdas` and
// end in `bcs` (empty: the spec's) (hb::choose_for_target_error) and
// applies it to spec.
hb::TargetChoice apply_target_error(const std::string& text, const std::vector<std::string>& given,
                                    model::MechanismSpec& spec, mechanism::Kinematics kinematics,
                                    const std::vector<double>& omegas, const std::vector<double>& lambdas,
                                    const std::vector<fe::BoundaryCondition>& bcs) {
  const double tolerance = parse_double("--target-error", text);
  if (!(tolerance >= 1e-12 && tolerance <= 0.1)) {
    throw model::InputError("option --target-error: expected a number in [1e-12, 0.1], got '" + text + "'");
  }
  if (!given.empty()) {
    std::string list;
    for (size_t i = 0; i < given.size(); ++i) list += (i == 0 ? "" : i + 1 == given.size() ? " and " : ", ") + given[i];
    throw model::InputError("option --target-error conflicts with " + list + ": it chooses them");
  }
  spec.modes = 0;
  spec.quasi_static_above = 0;
  std::vector<hb::TargetCase> cases;
  const std::vector<double> ls = lambdas.empty() ? std::vector<double>{-1} : lambdas;  // -1: the spec's
  const std::vector<fe::BoundaryCondition> ends = bcs.empty() ? std::vector<fe::BoundaryCondition>{spec.bc} : bcs;
  for (double l : ls) {
    for (fe::BoundaryCondition bc : ends) {
      model::MechanismSpec probe = spec;
      if (l > 0) probe.r = l * probe.L;
      probe.bc = bc;
      const mechanism::PeriodicModel m = model::make_periodic_model(probe);
      for (double W : omegas) cases.push_back({m.kinematics(), m.options(), W});
    }
  }
  const hb::TargetChoice c = hb::choose_for_target_error(model::make_section(spec), cases, kinematics, tolerance);
  if (!c.met) {
    std::ostringstream os;
    os << "option --target-error: " << tolerance << " is out of reach with up to 64 elements (estimated "
       << c.discretization_error << " at 64)";
    throw model::InputError(os.str());
  }
  spec.elements = c.elements;
  spec.modes = c.modes;
  return c;
}

// The options --target-error chooses for hb and sweep that were given.
std::vector<std::string> hb_choices_given(const CommonOptions& o, const HbOptions& h) {
  std::vector<std::string> given;
  if (!o.elements.empty()) given.push_back("--elements");
  if (!h.harmonics.empty()) given.push_back("--harmonics");
  if (!o.modes.empty()) given.push_back("--modes");
  if (!o.quasi_static.empty()) given.push_back("--quasi-static");
  return given;
}

Json target_json(double tolerance, const hb::TargetChoice& t) {
  return Json{{"requested", tolerance},
              {"elements", t.elements},
              {"harmonics", t.harmonics},
              {"modes", t.modes},
              {"coordinates", t.coordinates},
              {"discretization_estimate", t.discretization_error},
              {"reduction_error", t.reduction_error},
              {"truncation_estimate", t.truncation_error},
              {"convergence_order", t.order}};
}

void print_target(std::ostream& os, double tolerance, const hb::TargetChoice& t, bool harmonics) {
  os << "Target error " << tolerance << ": n = " << t.elements << " elements, ";
  if (harmonics) os << "H = " << t.harmonics << ", ";
  os << (t.modes > 0 ? std::to_string(t.modes) + " modes" : std::string("no reduction")) << " (" << t.coordinates
     << " coordinates; estimated discretisation " << t.discretization_error << ", order " << t.order << "; reduction "
     << t.reduction_error;
  if (harmonics) os << "; truncation " << t.truncation_error;
  os << ")\n";
}

void run_hb(const CommonOptions& o, const HbOptions& h) {
  model::MechanismSpec spec = load_with_overrides(o);
  hb::SteadyStateOptions so = steady_options(h, spec);
  hb::TargetChoice target;
  double tolerance = 0;
  if (!h.target_error.empty()) {
    target = apply_target_error(h.target_error, hb_choices_given(o, h), spec, so.kinematics, {spec.Omega}, {}, {});
    tolerance = parse_double("--target-error", h.target_error);
    so.harmonics = target.harmonics;
  }
  check_memory(h, spec, so);
  {
    const int H = so.harmonics > 0 ? so.harmonics : hb::default_harmonics(spec.lambda());
    check_cpu_estimate(h.max_cpu, "options --elements " + std::to_string(spec.elements),
                       hb::estimate_cpu_seconds(independent_dofs(spec), H, so.kinematics, so.stability));
  }
  const mechanism::PeriodicModel m = model::make_periodic_model(spec);
  const hb::HarmonicBalance solver(m, so.kinematics, hb::resolved_harmonics(m, so));
  const hb::SteadyState s = hb::solve_steady_state(solver, spec.Omega, so);
  require_ok(s);
  warn_if_unstable(s);
  if (o.json) {
    Json j = steady_json(spec, so, solver, s);
    if (tolerance > 0) j["target_error"] = target_json(tolerance, target);
    std::cout << j.dump(2) << "\n";
    return;
  }
  if (tolerance > 0) print_target(std::cout, tolerance, target, true);
  const hb::PeriodicSolution& x = s.hb.solution;
  std::cout << "Steady state at Omega = " << spec.Omega << " rad/s, lambda = " << spec.lambda() << ", "
            << fe::to_string(spec.bc) << " end, " << mechanism::to_string(so.kinematics)
            << " kinematics, H = " << x.harmonics << " (" << s.hb.method << ")";
  if (m.reduced()) std::cout << ", " << spec.modes << " modes (" << m.size() << " coordinates)";
  if (m.quasi_static() > 0) std::cout << ", " << m.quasi_static() << " quasi-static";
  std::cout << "\n";
  const Eigen::VectorXd A = x.amplitude();
  const Eigen::MatrixXd Hk = x.harmonic_amplitudes();
  const int show = std::min(3, x.harmonics);
  std::cout << std::setw(8) << "dof" << std::setw(15) << "c0" << std::setw(15) << "A_p";
  for (int k = 1; k <= show; ++k) std::cout << std::setw(14) << "|X_" + std::to_string(k) + "|";
  std::cout << "\n" << std::setprecision(6);
  auto row = [&](const std::string& name, double c0, double amp, const Eigen::MatrixXd& hk, int col) {
    std::cout << std::setw(8) << name << std::setw(15) << c0 << std::setw(15) << amp;
    for (int k = 1; k <= show; ++k) std::cout << std::setw(14) << hk(k - 1, col);
    std::cout << "\n";
  };
  for (int i = 0; i < x.size(); ++i) row(x.names[static_cast<size_t>(i)], x.coefficients(0, i), A(i), Hk, i);
  const Eigen::VectorXd Ad = s.derived.amplitude();
  const Eigen::MatrixXd Hd = s.derived.harmonic_amplitudes();
  for (int i = 0; i < s.derived.size(); ++i) {
    row(s.derived.names[static_cast<size_t>(i)], s.derived.coefficients(0, i), Ad(i), Hd, i);
  }
  std::cout << "(units: m for u, v, D_B; rad for psi; mid node " << m.mid_node() + 1 << ")\n";
  if (s.has_floquet) {
    std::cout << "Floquet: largest multiplier " << s.floquet.max_multiplier << ", exponent " << s.floquet.exponent
              << " 1/s, " << (s.floquet.stable ? "stable" : "UNSTABLE") << "\n";
  }
}

// --omega conflicts with the --omega-min/--omega-max of sweep and stability.
void refuse_single_omega(const CommonOptions& o, const char* what) {
  if (!o.omega.empty()) {
    throw model::InputError(std::string("option --omega conflicts with --omega-min/--omega-max: a ") + what +
                            " sets the crank speeds");
  }
}

// Log-spaced crank speeds from --omega-min, --omega-max and --points (2 ..
// max_points), shared by sweep and stability.
struct SpeedGrid {
  double w0, w1;
  int K;
  std::vector<double> omegas;
};

SpeedGrid parse_speed_grid(const std::string& omega_min, const std::string& omega_max, const std::string& points,
                           int max_points) {
  SpeedGrid g;
  g.w0 = parse_double("--omega-min", omega_min);
  check_range("--omega-min", model::Param::Omega, g.w0);
  g.w1 = parse_double("--omega-max", omega_max);
  check_range("--omega-max", model::Param::Omega, g.w1);
  if (!(g.w1 > g.w0)) {
    throw model::InputError("option --omega-max: expected a value > --omega-min = " + model::format_number(g.w0) +
                            ", got " + model::format_number(g.w1));
  }
  g.K = parse_int("--points", points);
  if (g.K < 2 || g.K > max_points) {
    throw model::InputError("option --points: expected an integer in 2.." + std::to_string(max_points) + ", got " +
                            points);
  }
  for (int i = 0; i < g.K; ++i) g.omegas.push_back(g.w0 * std::pow(g.w1 / g.w0, double(i) / (g.K - 1)));
  return g;
}

// The --lambda list (default: the model's own lambda).
std::vector<double> parse_lambdas(const std::string& text, const model::MechanismSpec& base) {
  if (text.empty()) return {base.lambda()};
  std::vector<double> lambdas;
  for (const std::string& t : split_list(text)) {
    const double l = parse_double("--lambda", t);
    check_range("--lambda", model::Param::lambda, l);
    lambdas.push_back(l);
  }
  return lambdas;
}

// ---------------------------------------------------------------- sweep ---

struct SweepOptions {
  std::string omega_min, omega_max, points, lambdas, bcs, out;
};

struct SweepCase {
  fe::BoundaryCondition bc;
  double lambda;
  std::vector<hb::SteadyState> points;
  std::vector<std::string> dofs, derived;
};

// File-name tag of a crank ratio: 12 significant digits, so the model
// file's r / L = 0.0508 / 0.254 = 0.19999999999999998 is "0.2".
std::string lambda_tag(double l) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", l);
  return buf;
}

class Progress {
 public:
  explicit Progress(long total) : total_(total), tty_(::isatty(2) && total >= 50) {}
  void step() {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (!tty_) return;
    const int pct = static_cast<int>(100 * done_ / total_);
    if (pct == last_ && done_ != total_) return;
    last_ = pct;
    const int bar = pct * 30 / 100;
    std::fprintf(stderr, "\r[%.*s%*s] %3d%% (%ld/%ld points)", bar, "##############################", 30 - bar, "", pct,
                 done_, total_);
    if (done_ == total_) std::fprintf(stderr, "\n");
  }

 private:
  long total_, done_ = 0;
  int last_ = -1;
  bool tty_;
  std::mutex mutex_;
};

// Runs fn(i) for i = 0..n-1 on every core; the first exception (in index
// order) is rethrown after all threads have joined.
template <class Fn>
void parallel_for(int n, Fn fn) {
  const int threads = std::max(1, std::min<int>(n, static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::exception_ptr> errors(static_cast<size_t>(n));
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i; (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        errors[static_cast<size_t>(i)] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

void run_sweep(const CommonOptions& o, const HbOptions& h, const SweepOptions& w) {
  refuse_single_omega(o, "sweep");
  model::MechanismSpec base = load_with_overrides(o);
  hb::SteadyStateOptions so = steady_options(h, base);
  hb::TargetChoice target;
  const SpeedGrid grid = parse_speed_grid(w.omega_min, w.omega_max, w.points, 100000);
  const int K = grid.K;
  const double half_cell = std::pow(grid.w1 / grid.w0, 0.5 / (K - 1));  // shading around a point
  const std::vector<double> lambdas = parse_lambdas(w.lambdas, base);
  std::vector<fe::BoundaryCondition> bcs;
  if (w.bcs.empty()) {
    bcs.push_back(base.bc);
  } else {
    for (const std::string& t : split_list(w.bcs)) bcs.push_back(parse_bc("--bc", t));
  }
  if (!h.target_error.empty()) {
    // One model for the whole sweep (the charts share its nodes), meeting
    // the target at the lowest, middle and highest speed of every case.
    const hb::TargetChoice best = apply_target_error(h.target_error, hb_choices_given(o, h), base, so.kinematics,
                                                     {grid.w0, std::sqrt(grid.w0 * grid.w1), grid.w1}, lambdas, bcs);
    base.elements = best.elements;
    base.modes = best.modes;
    so.harmonics = best.harmonics;
    target = best;
  }
  double cpu = 0;
  for (double l : lambdas) {
    model::MechanismSpec probe = base;
    probe.r = l * probe.L;
    for (fe::BoundaryCondition bc : bcs) {
      probe.bc = bc;
      check_memory(h, probe, so);
      const int H = so.harmonics > 0 ? so.harmonics : hb::default_harmonics(l);
      cpu += K * hb::estimate_cpu_seconds(independent_dofs(probe), H, so.kinematics, so.stability);
    }
  }
  check_cpu_estimate(h.max_cpu,
                     "options --elements " + std::to_string(base.elements) + " --points " + std::to_string(K) + " (" +
                         std::to_string(lambdas.size() * bcs.size()) + " curves)",
                     cpu);
  ensure_output_dir("--out", w.out);

  const std::vector<double>& omegas = grid.omegas;

  // Compute everything before writing anything: a failure leaves no output.
  std::vector<SweepCase> cases;
  Progress progress(static_cast<long>(K) * static_cast<long>(lambdas.size() * bcs.size()));
  for (fe::BoundaryCondition bc : bcs) {
    for (double l : lambdas) {
      model::MechanismSpec spec = base;
      spec.bc = bc;
      spec.r = l * spec.L;
      const mechanism::PeriodicModel m = model::make_periodic_model(spec);
      const hb::HarmonicBalance solver(m, so.kinematics, hb::resolved_harmonics(m, so));
      SweepCase c{bc, l, std::vector<hb::SteadyState>(omegas.size()), m.dofs().names, {}};
      parallel_for(K, [&](int i) {
        hb::SteadyState& p = c.points[static_cast<size_t>(i)];
        p = hb::solve_steady_state(solver, omegas[static_cast<size_t>(i)], so);
        require_ok(p);
        progress.step();
      });
      c.derived = c.points.front().derived.names;
      cases.push_back(std::move(c));
    }
  }

  // CSV per case.
  std::vector<std::string> written;
  long unstable = 0;
  for (const SweepCase& c : cases) {
    std::ostringstream csv;
    csv.precision(17);
    csv << "omega_rad_s";
    for (const std::string& d : c.dofs) csv << ",A_" << d;
    for (const std::string& d : c.derived) csv << ",A_" << d;
    csv << ",floquet_max_multiplier,stable\n";
    for (const hb::SteadyState& s : c.points) {
      csv << s.Omega;
      const Eigen::VectorXd a = s.hb.solution.amplitude(), ad = s.derived.amplitude();
      for (int i = 0; i < a.size(); ++i) csv << "," << a(i);
      for (int i = 0; i < ad.size(); ++i) csv << "," << ad(i);
      if (s.has_floquet) {
        csv << "," << s.floquet.max_multiplier << "," << (s.floquet.stable ? "true" : "false");
        unstable += s.floquet.stable ? 0 : 1;
      } else {
        csv << ",,";
      }
      csv << "\n";
    }
    const std::string path = w.out + "/sweep_" + fe::to_string(c.bc) + "_lambda_" + lambda_tag(c.lambda) + ".csv";
    write_file_atomic(path, csv.str());
    written.push_back(path);
  }

  // Charts in the form of the seed's Figures 4-6: amplitude against speed for
  // psi_A, u, v, psi at the mid node, u_B, psi_B.
  const int n_nodes = base.elements + 1, mid = base.elements / 2 + 1;
  struct Quantity {
    std::string dof, title;
  };
  const std::vector<Quantity> quantities = {{"psi_1", "psi_A [rad]"},
                                            {"u_" + std::to_string(mid), "u, mid node " + std::to_string(mid) + " [m]"},
                                            {"v_" + std::to_string(mid), "v, mid node [m]"},
                                            {"psi_" + std::to_string(mid), "psi, mid node [rad]"},
                                            {"u_" + std::to_string(n_nodes), "u_B [m]"},
                                            {"psi_" + std::to_string(n_nodes), "psi_B [rad]"}};
  auto chart = [&](const std::vector<const SweepCase*>& group, const std::string& title, const std::string& path,
                   bool label_by_bc) {
    std::vector<Panel> panels;
    for (const Quantity& q : quantities) {
      Panel p;
      p.title = q.title;
      p.xlabel = "crank speed Omega [rad/s]";
      p.ylabel = "amplitude A_p";
      for (const SweepCase* c : group) {
        int col = -1;
        for (size_t i = 0; i < c->dofs.size(); ++i)
          if (c->dofs[i] == q.dof) col = static_cast<int>(i);
        if (col < 0) continue;  // e.g. u_B under the pinned condition (zero)
        Series s;
        s.label = label_by_bc ? fe::to_string(c->bc) : "lambda " + lambda_tag(c->lambda);
        for (const hb::SteadyState& pt : c->points) {
          s.x.push_back(pt.Omega);
          s.y.push_back(pt.hb.solution.amplitude()(col));
          if (pt.has_floquet && !pt.floquet.stable) p.shaded.push_back({pt.Omega / half_cell, pt.Omega * half_cell});
        }
        p.series.push_back(std::move(s));
      }
      panels.push_back(std::move(p));
    }
    std::ostringstream foot;
    foot << base.source << ": " << base.elements << " elements, " << fe::to_string(base.mass)
         << " mass, damping alpha=" << base.alpha << " 1/s beta=" << base.beta << " s, "
         << mechanism::to_string(so.kinematics) << " kinematics, geometric stiffness "
         << (base.geometric_stiffness ? "on" : "off") << "; grey: unstable (Floquet) for at least one curve";
    write_file_atomic(path, svg_chart(title, panels, 3, foot.str()));
    written.push_back(path);
  };
  for (fe::BoundaryCondition bc : bcs) {
    std::vector<const SweepCase*> g;
    for (const SweepCase& c : cases)
      if (c.bc == bc) g.push_back(&c);
    chart(g, std::string("Amplitudes, ") + fe::to_string(bc) + " end (cf. Fung & Chen 1997 Fig. 4)",
          w.out + "/sweep_" + fe::to_string(bc) + ".svg", false);
  }
  if (bcs.size() > 1) {
    for (double l : lambdas) {
      std::vector<const SweepCase*> g;
      for (const SweepCase& c : cases)
        if (c.lambda == l) g.push_back(&c);
      chart(g, "Slider against pinned end, lambda = " + lambda_tag(l) + " (cf. Fung & Chen 1997 Figs. 5-6)",
            w.out + "/sweep_lambda_" + lambda_tag(l) + ".svg", true);
    }
  }
  if (unstable > 0) {
    std::cerr << "flexcrank: warning: " << unstable
              << " swept points have an unstable steady state (stable = false in the CSV, shaded in the charts)\n";
  }
  if (o.json) {
    Json j;
    j["schema"] = kSchemaSweep;
    j["model"] = model_json(base);
    if (target.elements > 0) j["target_error"] = target_json(parse_double("--target-error", h.target_error), target);
    j["files"] = written;
    j["unstable_points"] = unstable;
    std::cout << j.dump(2) << "\n";
  } else {
    if (target.elements > 0) print_target(std::cout, parse_double("--target-error", h.target_error), target, true);
    for (const std::string& f : written) std::cout << "wrote " << f << "\n";
  }
}

// ------------------------------------------------------------- simulate ---

struct SimulateOptions {
  std::string periods, steady, integrator, accuracy, fixed_step, max_cpu, out, harmonics, tolerance, animate,
      exaggerate, max_memory_gb, target_error;
};

// The reported period as an animated SVG: rod positions A + (s + K u) e_i +
// K v e_j with the deformation exaggerated K times (default: the largest
// nodal displacement drawn at 5% of L).
std::string rod_animation(const mechanism::PeriodicModel& m, const simbody::TimeDomainResult& r, double Omega,
                          double K) {
  const fe::DofMap& d = m.dofs();
  const fe::RodMesh& mesh = m.mesh();
  std::vector<Eigen::VectorXd> q(static_cast<size_t>(r.last_period.rows()));
  double largest = 0;
  for (Eigen::Index i = 0; i < r.last_period.rows(); ++i) {
    const mechanism::RigidMotion k = m.kinematics().exact(Omega * r.sample_times(i));
    Eigen::VectorXd& qi = q[static_cast<size_t>(i)];
    qi = d.expand(r.last_period.row(i).transpose(), mesh.dofs(), k.tau);
    for (int n = 0; n < mesh.nodes(); ++n) {
      largest = std::max({largest, std::abs(qi(fe::RodMesh::u(n))), std::abs(qi(fe::RodMesh::v(n)))});
    }
  }
  if (K <= 0) K = largest > 0 ? 0.05 * mesh.length() / largest : 1.0;
  std::vector<cli::MechanismFrame> frames;
  for (Eigen::Index i = 0; i < r.last_period.rows(); ++i) {
    const double th = Omega * r.sample_times(i);
    const mechanism::RigidMotion k = m.kinematics().exact(th);
    cli::MechanismFrame f;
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
  return cli::svg_mechanism_animation(title.str(), frames, 4.0, foot.str());
}

void run_simulate(const CommonOptions& o, const SimulateOptions& w) {
  model::MechanismSpec spec = load_with_overrides(o);
  simbody::TimeDomainOptions to;
  if (!w.integrator.empty()) {
    if (!simbody::is_integrator(w.integrator)) {
      throw model::InputError("option --integrator: expected " + simbody::integrator_names("|") + ", got '" +
                              w.integrator + "'");
    }
    to.integrator = w.integrator;
  }
  if (!w.steady.empty()) {
    if (w.steady == "shooting") {
      to.steady = simbody::SteadyMethod::shooting;
    } else if (w.steady != "periods") {
      throw model::InputError("option --steady: expected periods or shooting, got '" + w.steady + "'");
    }
  }
  if (to.steady == simbody::SteadyMethod::shooting && !w.periods.empty()) {
    throw model::InputError("options --periods and --steady shooting conflict: shooting chooses its own periods");
  }
  if (!w.periods.empty()) {
    to.periods = parse_int("--periods", w.periods);
    if (to.periods < 2 || to.periods > 1000000) {
      throw model::InputError("option --periods: expected an integer in 2..1000000, got " + w.periods);
    }
  }
  auto positive = [](const std::string& name, const std::string& text, double hi) {
    const double v = parse_double(name, text);
    if (!(v > 0 && v <= hi)) {
      throw model::InputError("option " + name + ": expected a number in (0, " + model::format_number(hi) + "], got " +
                              model::format_number(v));
    }
    return v;
  };
  if (!w.fixed_step.empty() && !w.accuracy.empty()) {
    throw model::InputError("options --fixed-step and --accuracy conflict: a fixed step has no error control");
  }
  if (!w.periods.empty() && !w.tolerance.empty()) {
    throw model::InputError("options --periods and --tolerance conflict: give a period count or a tolerance");
  }
  // Shooting's error estimate includes the integrator's error, amplified by
  // the periodicity solve (measured ~1e-8 at accuracy 1e-10 on the default
  // model): its defaults are a ten times finer accuracy, tolerance 1e-7.
  if (to.steady == simbody::SteadyMethod::shooting) {
    to.accuracy = 1e-10;
    to.tolerance = 1e-7;
  }
  if (!w.accuracy.empty()) to.accuracy = positive("--accuracy", w.accuracy, 0.1);
  if (!w.fixed_step.empty()) to.fixed_step = positive("--fixed-step", w.fixed_step, 1.0);
  if (!w.max_cpu.empty()) to.max_cpu_s = positive("--max-cpu", w.max_cpu, 1e6);
  if (!w.tolerance.empty()) to.tolerance = positive("--tolerance", w.tolerance, 0.1);
  if (!w.harmonics.empty()) {
    to.harmonics = parse_int("--harmonics", w.harmonics);
    check_range("--harmonics", model::Param::harmonics, to.harmonics);
    to.samples = std::max(64, 4 * to.harmonics);
  }
  hb::TargetChoice target;
  double target_tol = 0;
  if (!w.target_error.empty()) {
    // Half the budget for the model (elements and modes, as hb chooses
    // them), half for the time domain: the steady-state estimate to a
    // quarter, the integrator's accuracy 100 times below the budget (its
    // error on the steady state is up to ~20x the accuracy: README
    // work-precision table). The reported harmonics cover the truncation
    // hb would need.
    std::vector<std::string> given;
    for (const auto& [name, text] : {std::pair<const char*, const std::string&>{"--elements", o.elements},
                                     {"--modes", o.modes},
                                     {"--quasi-static", o.quasi_static},
                                     {"--accuracy", w.accuracy},
                                     {"--tolerance", w.tolerance},
                                     {"--fixed-step", w.fixed_step},
                                     {"--periods", w.periods}}) {
      if (!text.empty()) given.push_back(name);
    }
    target = apply_target_error(w.target_error, given, spec, mechanism::Kinematics::exact, {spec.Omega}, {}, {});
    target_tol = parse_double("--target-error", w.target_error);
    to.tolerance = target_tol / 4;
    to.accuracy = target_tol / 100;
    if (w.harmonics.empty()) {
      to.harmonics = std::max(to.harmonics, target.harmonics);
      to.samples = std::max(64, 4 * to.harmonics);
    }
  }
  for (const auto& [name, path] :
       {std::pair<const char*, const std::string&>{"--out", w.out}, {"--animate", w.animate}}) {
    struct stat st {};
    if (!path.empty() && ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
      throw model::InputError(std::string("option ") + name + ": '" + path + "' is a directory, expected a file path");
    }
  }
  {
    // Memory: ~24 dense matrices over the 3 (n + 1) nodal dofs (the rod's
    // full-space and free-dof copies, the carriers' factors), 8 bytes each.
    const double limit_gb = parse_limit("--max-memory-gb", w.max_memory_gb, 4, 1e6);
    const double nd = 3.0 * (spec.elements + 1), gb = 24 * nd * nd * 8 / 1e9;
    if (gb > limit_gb) {
      std::ostringstream os;
      os.precision(2);
      os << "option --elements " << spec.elements << ": the Simbody rod needs an estimated " << gb << " GB (limit "
         << model::format_number(limit_gb) << " GB; raise it with --max-memory-gb)";
      throw model::InputError(os.str());
    }
  }
  if (to.fixed_step > 0) {
    // A fixed step fixes the step count: refuse up front what the CPU cap
    // would stop anyway (a lower bound: one realization per step at the
    // 3e-5 s measured for n = 4, growing like N^2 for the dense rod force).
    const double T = 2 * M_PI / spec.Omega, periods = to.periods > 0 ? to.periods : 2;
    const double steps = periods * T / to.fixed_step, N = independent_dofs(spec);
    const double cpu = steps * 3e-5 * std::max(1.0, N * N / 144.0);
    if (cpu > to.max_cpu_s) {
      std::ostringstream os;
      os.precision(2);
      os << "options --fixed-step " << model::format_number(to.fixed_step) << ": " << steps << " steps for " << periods
         << " periods need at least an estimated " << cpu << " s of CPU (limit --max-cpu "
         << model::format_number(to.max_cpu_s) << " s)";
      throw model::InputError(os.str());
    }
  }
  double exaggerate = 0;
  if (!w.exaggerate.empty()) {
    if (w.animate.empty()) throw model::InputError("option --exaggerate: needs --animate FILE.svg");
    exaggerate = positive("--exaggerate", w.exaggerate, 1e9);
  }
  const mechanism::PeriodicModel m = model::make_periodic_model(spec);
  const simbody::TimeDomainResult r = simbody::time_domain_steady_state(m, spec.Omega, to);
  if (r.status != simbody::TimeDomainResult::Status::ok) throw NumericalFailure("simulate: " + r.message);
  const hb::PeriodicSolution derived = hb::derived_outputs(m, r.steady);
  if (!r.steady.coefficients.allFinite() || !derived.coefficients.allFinite()) {
    throw NumericalFailure("simulate: NaN or Inf in the steady state");
  }
  if (!(r.crank_torque.allFinite() && r.slider_displacement.allFinite())) {
    throw NumericalFailure("simulate: NaN or Inf in the crank torque or the slider displacement");
  }
  if (!w.out.empty()) {
    // The reported period: t, independent dofs, v_B (exact geometry), D_B
    // and the physical crank torque, as Simbody computed them.
    std::ostringstream csv;
    csv.precision(17);
    csv << "t_s";
    for (const std::string& d : m.dofs().names) csv << "," << d;
    csv << "," << derived.names[0] << ",D_B_m,crank_torque_Nm\n";
    const int tip = m.dofs().tip_u;
    for (int i = 0; i < r.last_period.rows(); ++i) {
      const double t = r.sample_times(i);
      const mechanism::RigidMotion k = m.kinematics().exact(spec.Omega * t);
      const double u = tip >= 0 ? r.last_period(i, tip) : 0.0;
      csv << t;
      for (int j = 0; j < r.last_period.cols(); ++j) csv << "," << r.last_period(i, j);
      csv << "," << k.tau * u << "," << r.slider_displacement(i) << "," << r.crank_torque(i) << "\n";
    }
    write_file_atomic(w.out, csv.str());
  }
  if (!w.animate.empty()) write_file_atomic(w.animate, rod_animation(m, r, spec.Omega, exaggerate));
  if (!r.stable) {
    std::cerr << "flexcrank: warning: the periodic steady state is unstable (largest Floquet multiplier "
              << r.floquet_multiplier << " from Simbody's monodromy)\n";
  }
  if (o.json) {
    Json j;
    j["schema"] = kSchemaSimulate;
    Json mj = model_json(spec);
    mj["kinematics"] = "exact";
    mj["harmonics"] = to.harmonics;
    j["model"] = mj;
    add_steady_state_json(j, r.steady, derived);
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
    const Eigen::Index peak = [&] {
      Eigen::Index i = 0;
      r.crank_torque.cwiseAbs().maxCoeff(&i);
      return i;
    }();
    j["crank_torque"] = Json{{"mean_Nm", r.crank_torque.mean()},
                             {"peak_abs_Nm", std::abs(r.crank_torque(peak))},
                             {"mean_power_W", r.crank_torque.mean() * spec.Omega}};
    j["representation"] = r.representation;
    j["integrator"] = to.integrator;
    j["accuracy"] = to.accuracy;
    if (target_tol > 0) j["target_error"] = target_json(target_tol, target);
    std::cout << j.dump(2) << "\n";
    return;
  }
  if (target_tol > 0) {
    print_target(std::cout, target_tol, target, false);
    std::cout << "  time domain: accuracy " << to.accuracy << ", steady-state tolerance " << to.tolerance << "\n";
  }
  std::cout << "Simbody steady state at Omega = " << spec.Omega << " rad/s, lambda = " << spec.lambda() << ", "
            << fe::to_string(spec.bc) << " end, " << r.representation << ", integrator " << to.integrator << "\n  "
            << simbody::to_string(r.method) << ": " << r.periods << " periods";
  if (r.method == simbody::SteadyMethod::shooting) {
    std::cout << " (" << r.newton_iterations << " Newton steps)";
  }
  std::cout << ", estimated steady-state error " << r.error_estimate;
  if (r.method == simbody::SteadyMethod::periods) std::cout << " (last two periods differ by " << r.difference << ")";
  std::cout << ", largest Floquet multiplier " << r.floquet_multiplier << ", stable: " << (r.stable ? "true" : "false")
            << ", " << r.stats.steps_taken << " steps, " << r.cpu_s << " s CPU\n"
            << "  crank torque: mean " << r.crank_torque.mean() << " N m (power " << r.crank_torque.mean() * spec.Omega
            << " W), peak " << r.crank_torque.cwiseAbs().maxCoeff() << " N m\n";
  const Eigen::VectorXd A = r.steady.amplitude();
  std::cout << std::setw(8) << "dof" << std::setw(15) << "c0" << std::setw(15) << "A_p"
            << "\n"
            << std::setprecision(6);
  for (int i = 0; i < r.steady.size(); ++i) {
    std::cout << std::setw(8) << r.steady.names[static_cast<size_t>(i)] << std::setw(15) << r.steady.coefficients(0, i)
              << std::setw(15) << A(i) << "\n";
  }
  const Eigen::VectorXd Ad = derived.amplitude();
  for (int i = 0; i < derived.size(); ++i) {
    std::cout << std::setw(8) << derived.names[static_cast<size_t>(i)] << std::setw(15) << derived.coefficients(0, i)
              << std::setw(15) << Ad(i) << "\n";
  }
}

// -------------------------------------------------------------- compare ---

void run_compare(const CommonOptions& o) {
  const model::MechanismSpec spec = load_with_overrides(o);
  const mechanism::PeriodicModel m = model::make_periodic_model(spec);
  const int H = hb::default_harmonics(spec.lambda());
  simbody::TimeDomainOptions to;
  to.harmonics = H;
  to.samples = std::max(64, 4 * H);
  const simbody::TimeDomainResult sim = simbody::time_domain_steady_state(m, spec.Omega, to);
  if (sim.status != simbody::TimeDomainResult::Status::ok) throw NumericalFailure("compare: " + sim.message);
  struct Column {
    std::string name;
    Eigen::VectorXd A;
    double cpu;
  };
  std::vector<Column> cols = {{"simulate", sim.steady.amplitude(), sim.cpu_s}};
  for (mechanism::Kinematics k : {mechanism::Kinematics::exact, mechanism::Kinematics::linear}) {
    const double c0 = cpu_now();
    const hb::HarmonicBalance solver(m, k, H);
    const hb::HbResult r = solver.solve(spec.Omega);
    const double cpu = cpu_now() - c0;
    hb::SteadyState s;
    s.Omega = spec.Omega;
    s.hb = r;
    require_ok(s);
    cols.push_back({std::string("hb ") + mechanism::to_string(k), r.solution.amplitude(), cpu});
  }
  const Eigen::VectorXd& ref = cols[1].A;  // hb exact
  if (o.json) {
    Json j;
    j["schema"] = "flexcrank.compare/1";
    j["model"] = model_json(spec);
    j["dofs"] = m.dofs().names;
    j["harmonics"] = H;
    for (const Column& c : cols) {
      Json amp, rel;
      for (int i = 0; i < m.size(); ++i) {
        amp[m.dofs().names[static_cast<size_t>(i)]] = c.A(i);
        rel[m.dofs().names[static_cast<size_t>(i)]] = (c.A(i) - ref(i)) / ref(i);
      }
      j["methods"][c.name] = Json{{"amplitude", amp}, {"relative_to_hb_exact", rel}, {"cpu_s", c.cpu}};
    }
    j["methods"]["simulate"]["representation"] = sim.representation;
    j["methods"]["simulate"]["periods"] = sim.periods;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "Amplitudes A_p at Omega = " << spec.Omega << " rad/s, lambda = " << spec.lambda() << ", "
            << fe::to_string(spec.bc) << " end, " << fe::to_string(spec.mass) << " mass, H = " << H << "\n";
  std::cout << std::setw(8) << "dof" << std::setw(15) << "simulate" << std::setw(15) << "hb exact" << std::setw(15)
            << "hb linear" << std::setw(13) << "sim/exact-1" << std::setw(13) << "lin/exact-1"
            << "\n"
            << std::setprecision(6);
  for (int i = 0; i < m.size(); ++i) {
    std::cout << std::setw(8) << m.dofs().names[static_cast<size_t>(i)] << std::setw(15) << cols[0].A(i)
              << std::setw(15) << cols[1].A(i) << std::setw(15) << cols[2].A(i) << std::setw(13)
              << cols[0].A(i) / ref(i) - 1 << std::setw(13) << cols[2].A(i) / ref(i) - 1 << "\n";
  }
  std::cout << "CPU s: simulate " << cols[0].cpu << " (" << sim.representation << ", cpodes, " << sim.periods
            << " periods), hb exact " << cols[1].cpu << ", hb linear " << cols[2].cpu << "\n";
}

// ------------------------------------------------------------ stability ---

// One CSV row of a stability map: the global index (its place in the full
// grid) and the row text, kept verbatim so that merged shards are
// byte-identical to an unsharded run.
struct MapRow {
  long index;
  std::string text;
};

const char* kMapHeader = "index,bc,damping,geometric_stiffness,lambda,omega_rad_s,floquet_max_multiplier,stable\n";

std::string shard_path(const std::string& dir, long k, long n) {
  return dir + "/stability.shard-" + std::to_string(k) + "-of-" + std::to_string(n) + ".csv";
}

// stability.csv and stability.svg from the complete set of rows.
std::vector<std::string> write_stability_outputs(const std::string& dir, std::vector<MapRow> rows,
                                                 const std::string& footnote) {
  std::sort(rows.begin(), rows.end(), [](const MapRow& a, const MapRow& b) { return a.index < b.index; });
  std::string csv = kMapHeader;
  // Panels by variant (bc, damping, geometric stiffness), rows by lambda.
  std::vector<std::string> variants;
  std::vector<double> lambdas, omegas;
  struct Cell {
    std::string variant;
    double lambda, omega;
    bool unstable;
  };
  std::vector<Cell> cells;
  for (const MapRow& r : rows) {
    csv += r.text + "\n";
    const std::vector<std::string> f = split_list(r.text);
    const std::string v = f[1] + ", " + f[2] + " damping, geometric stiffness " + f[3];
    if (std::find(variants.begin(), variants.end(), v) == variants.end()) variants.push_back(v);
    const double l = std::strtod(f[4].c_str(), nullptr), w = std::strtod(f[5].c_str(), nullptr);
    if (std::find(lambdas.begin(), lambdas.end(), l) == lambdas.end()) lambdas.push_back(l);
    if (std::find(omegas.begin(), omegas.end(), w) == omegas.end()) omegas.push_back(w);
    cells.push_back({v, l, w, f[7] == "false"});
  }
  std::sort(lambdas.begin(), lambdas.end());
  std::sort(omegas.begin(), omegas.end());
  std::vector<MapPanel> panels;
  for (const std::string& v : variants) {
    MapPanel p;
    p.title = v;
    p.xlabel = "crank speed Omega [rad/s]";
    p.ylabel = "lambda";
    p.x = omegas;
    for (double l : lambdas) p.rows.push_back(model::format_number(l));
    p.unstable.assign(lambdas.size(), std::vector<bool>(omegas.size(), false));
    for (const Cell& c : cells) {
      if (c.variant != v) continue;
      const size_t r = static_cast<size_t>(std::find(lambdas.begin(), lambdas.end(), c.lambda) - lambdas.begin());
      const size_t i = static_cast<size_t>(std::find(omegas.begin(), omegas.end(), c.omega) - omegas.begin());
      p.unstable[r][i] = c.unstable;
    }
    panels.push_back(std::move(p));
  }
  const std::string csv_path = dir + "/stability.csv", svg_path = dir + "/stability.svg";
  const std::string svg =
      svg_map("Floquet stability of the periodic steady state (red: largest multiplier > 1)", panels, 2, footnote);
  write_file_atomic(csv_path, csv);
  write_file_atomic(svg_path, svg);
  return {csv_path, svg_path};
}

struct StabilityOptions {
  std::string omega_min, omega_max, points, lambdas, out, shard, max_cpu;
};

void run_stability(const CommonOptions& o, const StabilityOptions& w) {
  refuse_single_omega(o, "map");
  const model::MechanismSpec base = load_with_overrides(o);
  const SpeedGrid grid = parse_speed_grid(w.omega_min, w.omega_max, w.points, 10000);
  const int K = grid.K;
  const std::vector<double> lambdas = parse_lambdas(w.lambdas, base);
  long shard = 1, shards = 1;
  if (!w.shard.empty()) {
    const size_t slash = w.shard.find('/');
    const std::string a = slash == std::string::npos ? "" : w.shard.substr(0, slash);
    const std::string b = slash == std::string::npos ? "" : w.shard.substr(slash + 1);
    char* e1 = nullptr;
    char* e2 = nullptr;
    shard = std::strtol(a.c_str(), &e1, 10);
    shards = std::strtol(b.c_str(), &e2, 10);
    if (a.empty() || b.empty() || *e1 || *e2 || shards < 1 || shards > 100000 || shard < 1 || shard > shards) {
      throw model::InputError("option --shard: expected K/N with 1 <= K <= N <= 100000, got '" + w.shard + "'");
    }
  }
  {
    // 8 variants (end, damping, geometric stiffness) x lambdas x speeds,
    // a Floquet analysis each (slider end: the larger system), this shard's share.
    model::MechanismSpec probe = base;
    probe.bc = fe::BoundaryCondition::slider;
    const double points = std::ceil(8.0 * lambdas.size() * K / shards);
    check_cpu_estimate(
        w.max_cpu,
        "options --elements " + std::to_string(base.elements) + " --points " + std::to_string(K) + " --lambda (" +
            std::to_string(lambdas.size()) + " values)",
        points * hb::estimate_cpu_seconds(independent_dofs(probe), 0, mechanism::Kinematics::linear, true));
  }
  ensure_output_dir("--out", w.out);

  // The grid: variants (end, damping, geometric stiffness) x lambda x Omega,
  // index = ((variant * lambdas) + lambda) * K + omega.
  struct Variant {
    fe::BoundaryCondition bc;
    bool light, geometric;
  };
  std::vector<Variant> variants;
  for (fe::BoundaryCondition bc : {fe::BoundaryCondition::slider, fe::BoundaryCondition::pinned}) {
    for (bool light : {false, true}) {
      for (bool g : {false, true}) variants.push_back({bc, light, g});
    }
  }
  const long L = static_cast<long>(lambdas.size());
  const long total = static_cast<long>(variants.size()) * L * K;
  std::vector<long> mine;
  for (long i = shard - 1; i < total; i += shards) mine.push_back(i);
  std::vector<MapRow> rows(mine.size());
  Progress progress(static_cast<long>(mine.size()));
  // One model per (variant, lambda), built once, shared by its points.
  std::vector<std::unique_ptr<mechanism::PeriodicModel>> models(static_cast<size_t>(variants.size() * L));
  for (long i : mine) {
    const size_t m = static_cast<size_t>(i / K);
    if (models[m]) continue;
    const Variant& v = variants[m / static_cast<size_t>(L)];
    model::MechanismSpec s = base;
    s.bc = v.bc;
    s.geometric_stiffness = v.geometric;
    if (v.light) {
      s.alpha = 0;
      s.beta = 1e-7;
    }
    s.r = lambdas[m % static_cast<size_t>(L)] * s.L;
    models[m] = std::make_unique<mechanism::PeriodicModel>(model::make_periodic_model(s));
  }
  parallel_for(static_cast<int>(mine.size()), [&](int j) {
    const long i = mine[static_cast<size_t>(j)];
    const size_t m = static_cast<size_t>(i / K);
    const int wi = static_cast<int>(i % K);
    const Variant& v = variants[m / static_cast<size_t>(L)];
    const double omega = grid.omegas[static_cast<size_t>(wi)];
    const mechanism::PeriodicModelAtSpeed sys(*models[m], omega, mechanism::Kinematics::exact);
    const hb::FloquetResult f = hb::floquet(sys.homogeneous(), hb::default_floquet_steps(*models[m], omega));
    if (!std::isfinite(f.max_multiplier)) {
      throw NumericalFailure("Floquet multipliers are NaN or Inf at Omega = " + model::format_number(omega) + " rad/s");
    }
    char buf[512];
    std::snprintf(buf, sizeof buf, "%ld,%s,%s,%s,%.17g,%.17g,%.17g,%s", i, fe::to_string(v.bc),
                  v.light ? "light" : "model", v.geometric ? "on" : "off", lambdas[m % static_cast<size_t>(L)], omega,
                  f.max_multiplier, f.stable ? "true" : "false");
    rows[static_cast<size_t>(j)] = {i, buf};
    progress.step();
  });
  std::ostringstream foot;
  foot << base.source << ": " << base.elements << " elements, " << fe::to_string(base.mass)
       << " mass, exact kinematics; model damping alpha=" << base.alpha << " beta=" << base.beta
       << ", light damping alpha=0 beta=1e-7";
  std::vector<std::string> written;
  if (shards == 1) {
    written = write_stability_outputs(w.out, rows, foot.str());
  } else {
    std::string csv = std::string("# flexcrank stability shard ") + std::to_string(shard) + "/" +
                      std::to_string(shards) + " of " + std::to_string(total) + " points; footnote: " + foot.str() +
                      "\n";
    for (const MapRow& r : rows) csv += r.text + "\n";
    const std::string path = shard_path(w.out, shard, shards);
    write_file_atomic(path, csv);
    written.push_back(path);
  }
  long unstable = 0;
  for (const MapRow& r : rows) unstable += r.text.size() > 6 && r.text.compare(r.text.size() - 6, 6, ",false") == 0;
  if (unstable > 0) {
    std::cerr << "flexcrank: warning: " << unstable << " map points have an unstable steady state (stable = false)\n";
  }
  for (const std::string& f : written) std::cout << "wrote " << f << "\n";
}

void run_stability_merge(const std::string& dir, long shards) {
  std::vector<MapRow> rows;
  std::string footnote;
  long total = -1;
  for (long k = 1; k <= shards; ++k) {
    const std::string path = shard_path(dir, k, shards);
    std::ifstream in(path);
    if (!in) throw model::InputError("stability-merge: missing shard " + path);
    std::string line;
    std::getline(in, line);
    const size_t of = line.find(" of "), pts = line.find(" points; footnote: ");
    if (line.rfind("# flexcrank stability shard ", 0) != 0 || of == std::string::npos || pts == std::string::npos) {
      throw model::InputError("stability-merge: " + path + ": not a flexcrank stability shard");
    }
    const long t = std::strtol(line.c_str() + of + 4, nullptr, 10);
    if (total >= 0 && t != total) throw model::InputError("stability-merge: " + path + ": shards of different maps");
    total = t;
    footnote = line.substr(pts + 19);
    while (std::getline(in, line)) {
      if (!line.empty()) rows.push_back({std::strtol(line.c_str(), nullptr, 10), line});
    }
  }
  std::sort(rows.begin(), rows.end(), [](const MapRow& a, const MapRow& b) { return a.index < b.index; });
  for (long i = 0; i < static_cast<long>(rows.size()); ++i) {
    if (rows[static_cast<size_t>(i)].index != i) {
      throw model::InputError("stability-merge: point " + std::to_string(i) + " is missing or duplicated");
    }
  }
  if (static_cast<long>(rows.size()) != total) {
    throw model::InputError("stability-merge: expected " + std::to_string(total) + " points, got " +
                            std::to_string(rows.size()));
  }
  for (const std::string& f : write_stability_outputs(dir, rows, footnote)) std::cout << "wrote " << f << "\n";
}

}  // namespace

void register_stability(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto w = std::make_shared<StabilityOptions>();
  CLI::App* c = app.add_subcommand("stability",
                                   "Floquet stability map over crank speed and lambda: both ends, model and light "
                                   "damping, geometric stiffness off and on");
  add_common(c, *o, true);
  c->add_option("--omega-min", w->omega_min, "lowest crank speed [rad/s]")->required();
  c->add_option("--omega-max", w->omega_max, "highest crank speed [rad/s]")->required();
  c->add_option("--points", w->points, "log-spaced crank speeds (2..10000)")->required();
  c->add_option("--lambda", w->lambdas, "comma-separated crank/rod ratios (default: the model's)");
  c->add_option("--shard", w->shard, "K/N: compute every N-th point from the K-th; merge with stability-merge");
  c->add_option("--max-cpu", w->max_cpu, "refuse up front above this CPU estimate [s] (default 86400)");
  c->add_option("--out", w->out, "output directory")->required();
  c->callback([o, w] { run_stability(*o, *w); });
  auto dir = std::make_shared<std::string>();
  auto n = std::make_shared<std::string>();
  CLI::App* m = app.add_subcommand("stability-merge", "merge the N shards of a stability map in DIR");
  m->add_option("DIR", *dir, "directory holding stability.shard-K-of-N.csv")->required();
  m->add_option("--shards", *n, "N")->required();
  m->callback([dir, n] {
    const int N = parse_int("--shards", *n);
    if (N < 1 || N > 100000) throw model::InputError("option --shards: expected an integer in 1..100000, got " + *n);
    run_stability_merge(*dir, N);
  });
}

void register_compare(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  CLI::App* c = app.add_subcommand("compare", "amplitudes from simulate, hb exact and hb linear side by side");
  add_common(c, *o, false);
  c->callback([o] { run_compare(*o); });
}

void register_simulate(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto w = std::make_shared<SimulateOptions>();
  CLI::App* c =
      app.add_subcommand("simulate", "steady state by Simbody time integration (consistent or node-body rod)");
  add_common(c, *o, false);
  c->add_option("--periods", w->periods, "integrate exactly this many periods (default: until converged)");
  c->add_option("--steady", w->steady,
                "periods (integrate until converged, default) or shooting (Newton on periodicity)");
  c->add_option("--integrator", w->integrator, simbody::integrator_names("|") + " (default cpodes)");
  c->add_option("--accuracy", w->accuracy, "integrator accuracy (default 1e-9; 1e-10 with --steady shooting)");
  c->add_option("--fixed-step", w->fixed_step, "fixed step size [s] (no error control)");
  c->add_option("--max-cpu", w->max_cpu, "CPU-time cap [s] (default 60)");
  c->add_option("--tolerance", w->tolerance,
                "steady-state error estimate to reach (default 1e-8; 1e-7 with --steady shooting)");
  c->add_option("--harmonics", w->harmonics, "harmonics of the reported steady state (default 12)");
  c->add_option("--out", w->out, "CSV of the reported period: t, dofs, v_B, D_B, crank torque");
  c->add_option("--animate", w->animate, "animated SVG of the deformed rod over the reported period");
  c->add_option("--max-memory-gb", w->max_memory_gb, "refuse up front above this memory estimate (default 4)");
  c->add_option("--exaggerate", w->exaggerate, "deformation scale of --animate (default: largest at 5% of L)");
  c->add_option("--target-error", w->target_error,
                "choose elements, modes, accuracy and tolerance for this error of the steady state (see README)");
  c->callback([o, w] { run_simulate(*o, *w); });
}

void register_modes(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  CLI::App* c = app.add_subcommand("modes", "natural frequencies of the rod at rest");
  add_common(c, *o, false);
  c->callback([o] { run_modes(*o); });
}

void register_hb(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto h = std::make_shared<HbOptions>();
  CLI::App* c = app.add_subcommand("hb", "periodic steady state by harmonic balance, with Floquet stability");
  add_common(c, *o, false);
  add_hb(c, *h);
  c->add_option("--target-error", h->target_error,
                "choose the cheapest elements, harmonics and modes for this error (psi_1 per harmonic; see README)");
  c->callback([o, h] { run_hb(*o, *h); });
}

void register_sweep(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto h = std::make_shared<HbOptions>();
  auto w = std::make_shared<SweepOptions>();
  CLI::App* c = app.add_subcommand("sweep", "frequency sweep: CSV per case and charts (seed's Figs. 4-6)");
  add_common(c, *o, true);
  add_hb(c, *h);
  c->add_option("--target-error", h->target_error,
                "choose the cheapest elements, harmonics and modes for this error over the sweep (see README)");
  c->add_option("--omega-min", w->omega_min, "lowest crank speed [rad/s]")->required();
  c->add_option("--omega-max", w->omega_max, "highest crank speed [rad/s]")->required();
  c->add_option("--points", w->points, "log-spaced points per case (2..100000)")->required();
  c->add_option("--lambda", w->lambdas, "comma-separated crank/rod ratios (default: the model's)");
  c->add_option("--bc", w->bcs, "comma-separated end conditions slider,pinned (default: the model's)");
  c->add_option("--out", w->out, "output directory (created if missing)")->required();
  c->callback([o, h, w] { run_sweep(*o, *h, *w); });
}

}  // namespace flexcrank::cli
