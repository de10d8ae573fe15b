// The accuracy charts (issue 4):
// - flexcrank workprecision: CPU time against the error of the steady state,
//   one curve per method ("chart one against the other");
// - flexcrank linearization: the seed's `linear` model's error against
//   `exact` over lambda.
//
// Error measure: the largest per-harmonic amplitude difference (every
// independent dof, every harmonic k >= 1) from a reference,
// relative to the largest harmonic amplitude of the reference. References:
// - methods that solve the model as given (Simbody integrators, shooting,
//   hb exact and linear over H): hb exact of the same model with H = 32
//   (spectral convergence: rho^33 < 1e-20 for lambda <= 0.5), the lumped
//   model's own for the node-body representation;
// - the element count: psi_1 (the rotation at A, a dof of every mesh) from
//   hb exact on n = 16, 32, 64, Richardson-extrapolated with the order the
//   three meshes show.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/simbody/time_domain.h"
#include "svg_chart.h"

namespace flexcrank::cli {
namespace {

struct Row {
  std::string method, parameter;
  double cpu_s = 0, error = NAN;
  std::string status = "ok";
};

// Per-harmonic amplitudes, zero-padded to `rows` harmonics.
Eigen::MatrixXd padded(const hb::PeriodicSolution& s, Eigen::Index rows) {
  const Eigen::MatrixXd a = s.harmonic_amplitudes();
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(std::max(rows, a.rows()), a.cols());
  p.topRows(a.rows()) = a;
  return p;
}

double harmonic_error(const hb::PeriodicSolution& s, const hb::PeriodicSolution& ref) {
  const Eigen::Index rows = std::max(s.harmonic_amplitudes().rows(), ref.harmonic_amplitudes().rows());
  const Eigen::MatrixXd a = padded(s, rows), b = padded(ref, rows);
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

hb::PeriodicSolution hb_solve(const mechanism::PeriodicModel& m, mechanism::Kinematics k, int H, double Omega,
                              double& cpu) {
  const double c0 = cpu_now();
  const hb::HarmonicBalance solver(m, k, H);
  const hb::HbResult r = solver.solve(Omega);
  cpu = cpu_now() - c0;
  if (r.status != hb::HbStatus::ok)
    throw NumericalFailure("workprecision: harmonic balance failed at H = " + std::to_string(H));
  return r.solution;
}

std::string sci(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

struct WorkPrecisionOptions {
  std::string out, max_cpu;
};

void run_workprecision(const CommonOptions& o, const WorkPrecisionOptions& w) {
  model::MechanismSpec spec = load_with_overrides(o);
  const double cap = parse_limit("--max-cpu", w.max_cpu, 1, 1e5);
  // The explicit runs on the quasi-static model finish (~3 s each here):
  // they get 60 s unless a cap is given.
  const double cap_qs = w.max_cpu.empty() ? 60.0 : cap;
  ensure_output_dir("--out", w.out);
  const double Omega = spec.Omega;
  using mechanism::Kinematics;
  std::vector<Row> rows;

  // References.
  model::MechanismSpec cs = spec, ls = spec;
  cs.mass = fe::MassModel::consistent;
  ls.mass = fe::MassModel::lumped;
  const mechanism::PeriodicModel mc = model::make_periodic_model(cs), ml = model::make_periodic_model(ls);
  double cpu = 0;
  const hb::PeriodicSolution ref_c = hb_solve(mc, Kinematics::exact, 32, Omega, cpu);
  const hb::PeriodicSolution ref_l = hb_solve(ml, Kinematics::exact, 32, Omega, cpu);

  // Harmonic balance over H.
  for (Kinematics k : {Kinematics::exact, Kinematics::linear}) {
    for (int H = 1; H <= 16; ++H) {
      const hb::PeriodicSolution s = hb_solve(mc, k, H, Omega, cpu);
      rows.push_back(
          {std::string("hb ") + mechanism::to_string(k), "H=" + std::to_string(H), cpu, harmonic_error(s, ref_c)});
    }
  }

  // Simbody: CPodes over accuracies (both representations, and the reduced
  // model below), each run's error against `ref`.
  const int H = 24;
  auto cpodes_rows = [&](const mechanism::PeriodicModel& m, const std::string& method, const std::string& tag,
                         const hb::PeriodicSolution& ref) {
    for (int e = 2; e <= 10; ++e) {
      simbody::TimeDomainOptions to;
      to.accuracy = std::pow(10.0, -e);
      to.harmonics = H;
      to.samples = 4 * H;
      to.max_cpu_s = std::max(cap, 30.0);  // CPodes is the method that works: let it finish
      const simbody::TimeDomainResult r = simbody::time_domain_steady_state(m, Omega, to);
      Row row{method, "accuracy=1e-" + std::to_string(e) + tag, r.cpu_s};
      row.status = simbody::to_string(r.status);
      if (r.status == simbody::TimeDomainResult::Status::ok) row.error = harmonic_error(r.steady, ref);
      rows.push_back(row);
    }
  };
  // Explicit integrators: each once, under the cap (they cannot finish);
  // rows "<prefix> (capped)", or "<prefix> NAME" should one finish.
  auto explicit_rows = [&](const mechanism::PeriodicModel& m, const std::string& prefix, const std::string& tag) {
    for (const char* name : simbody::kIntegrators) {
      if (std::string(name) == "cpodes") continue;
      simbody::TimeDomainOptions to;
      to.integrator = name;
      to.accuracy = 1e-4;
      to.max_cpu_s = cap;
      const simbody::TimeDomainResult r = simbody::time_domain_steady_state(m, Omega, to);
      Row row{prefix + " (capped)", name + tag, r.cpu_s};
      row.status = std::string(simbody::to_string(r.status)) + " at t=" + sci(r.time_reached) + " s";
      if (r.status == simbody::TimeDomainResult::Status::ok) {
        row.error = harmonic_error(r.steady, ref_c);
        row.method = prefix + " " + name;
      }
      rows.push_back(row);
    }
  };
  cpodes_rows(mc, "cpodes consistent", "", ref_c);
  cpodes_rows(ml, "cpodes node-body", "", ref_l);
  for (int e : {6, 8, 10}) {
    simbody::TimeDomainOptions to;
    to.steady = simbody::SteadyMethod::shooting;
    to.accuracy = std::pow(10.0, -e);
    to.tolerance = 1e-3;  // one Newton step: the model is linear, the rest is integrator error
    to.harmonics = H;
    to.samples = 4 * H;
    to.max_cpu_s = std::max(cap, 60.0);
    const simbody::TimeDomainResult r = simbody::time_domain_steady_state(mc, Omega, to);
    Row row{"shooting consistent", "accuracy=1e-" + std::to_string(e), r.cpu_s};
    row.status = simbody::to_string(r.status);
    if (r.status == simbody::TimeDomainResult::Status::ok) row.error = harmonic_error(r.steady, ref_c);
    rows.push_back(row);
  }
  const double h_limit = mc.explicit_euler_step_limit(0, Omega, Kinematics::exact);
  explicit_rows(mc, "explicit", "");

  // Modal reduction (docs/model.md "Modal reduction") on this mesh, against
  // the same reference: hb exact H = 16 over the kept modes; CPodes and the
  // explicit integrators on the smallest reduced model within 1e-8 of it.
  const int interior = mechanism::interior_dofs(mc.mesh(), cs.bc);
  int modal_k = 0, last_size = 0;
  for (int k = 1; k <= interior; k = k < 4 ? k + 1 : 2 * k) {
    model::MechanismSpec s = cs;
    s.modes = k;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    if (m.size() >= mc.size() || m.size() == last_size) break;  // no smaller than the full model, or no bigger
    last_size = m.size();
    const double err = harmonic_error(hb_solve(m, Kinematics::exact, 16, Omega, cpu), ref_c);
    rows.push_back({"hb modal", "modes=" + std::to_string(k) + " (" + std::to_string(m.size()) + " coords)", cpu, err});
    if (modal_k == 0 && err <= 1e-8) modal_k = k;
  }
  double h_modal = NAN;
  if (modal_k > 0) {
    model::MechanismSpec s = cs;
    s.modes = modal_k;
    const mechanism::PeriodicModel mm = model::make_periodic_model(s);
    h_modal = mm.explicit_euler_step_limit(0, Omega, Kinematics::exact);
    const std::string tag = " (" + std::to_string(modal_k) + " modes)";
    cpodes_rows(mm, "cpodes modal", tag, ref_c);
    explicit_rows(mm, "explicit modal", tag);
  }

  // Quasi-static shapes (docs/model.md): on the 1-mode model, the lowest
  // cut (between successive Ritz frequencies) that changes its answer by at
  // most 1e-9; then rk3 and rk-merson at accuracies 1e-4 and 1e-8 (they
  // finish: the shapes no longer set the step; the cost is the stable step's).
  double h_qs = NAN, qs_cut = 0;
  if (cs.alpha > 0 || cs.beta > 0) {
    model::MechanismSpec s = cs;
    s.modes = 1;
    s.quasi_static_above = 0;
    const mechanism::PeriodicModel m1 = model::make_periodic_model(s);
    const hb::PeriodicSolution a1 = hb_solve(m1, Kinematics::exact, 16, Omega, cpu);
    const Eigen::VectorXd wr = m1.natural_frequencies();
    for (Eigen::Index i = wr.size() - 1; i >= 1; --i) {
      model::MechanismSpec t = s;
      t.quasi_static_above = std::sqrt(wr(i - 1) * wr(i));
      const mechanism::PeriodicModel mq = model::make_periodic_model(t);
      if (mq.quasi_static() == 0) continue;
      if (harmonic_error(hb_solve(mq, Kinematics::exact, 16, Omega, cpu), a1) > 1e-9) break;
      qs_cut = t.quasi_static_above;
    }
    if (qs_cut > 0) {
      s.quasi_static_above = qs_cut;
      const mechanism::PeriodicModel mq = model::make_periodic_model(s);
      h_qs = mq.explicit_euler_step_limit(0, Omega, Kinematics::exact);
      const std::string tag = " (1 mode + " + std::to_string(mq.quasi_static()) + " quasi-static)";
      rows.push_back({"hb quasi-static", "H=16" + tag, cpu,
                      harmonic_error(hb_solve(mq, Kinematics::exact, 16, Omega, cpu), ref_c)});
      for (const char* name : {"rk3", "rk-merson"}) {
        for (int e : {4, 8}) {
          simbody::TimeDomainOptions to;
          to.integrator = name;
          to.accuracy = std::pow(10.0, -e);
          to.harmonics = H;
          to.samples = 4 * H;
          to.max_cpu_s = cap_qs;
          const simbody::TimeDomainResult r = simbody::time_domain_steady_state(mq, Omega, to);
          Row row{std::string("quasi-static ") + name, "accuracy=1e-" + std::to_string(e) + tag, r.cpu_s};
          row.status = std::string(simbody::to_string(r.status)) + " at t=" + sci(r.time_reached) + " s";
          if (r.status == simbody::TimeDomainResult::Status::ok) row.error = harmonic_error(r.steady, ref_c);
          rows.push_back(row);
        }
      }
    }
  }

  // Element count: psi_1 against the Richardson extrapolation of n = 16, 32, 64.
  std::vector<std::pair<int, hb::PeriodicSolution>> meshes;
  std::vector<double> mesh_cpu;
  for (int n : {1, 2, 4, 8, 16, 32, 64}) {
    model::MechanismSpec s = cs;
    s.elements = n;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const hb::PeriodicSolution x = hb_solve(m, Kinematics::exact, hb::default_harmonics(spec.lambda()), Omega, cpu);
    const int j = x.find("psi_1");
    meshes.emplace_back(n, hb::PeriodicSolution{x.harmonics, x.coefficients.col(j), {"psi_1"}});
    mesh_cpu.push_back(cpu);
  }
  const Eigen::Index R = meshes.back().second.harmonic_amplitudes().rows();
  const Eigen::MatrixXd a16 = padded(meshes[4].second, R), a32 = padded(meshes[5].second, R),
                        a64 = padded(meshes[6].second, R);
  const double ratio = (a16 - a32).cwiseAbs().maxCoeff() / (a32 - a64).cwiseAbs().maxCoeff();
  const double order = std::log2(ratio);
  const Eigen::MatrixXd ref_n = a64 + (a64 - a32) / (std::pow(2.0, order) - 1);
  for (size_t i = 0; i + 1 < meshes.size(); ++i) {
    const Eigen::MatrixXd a = padded(meshes[i].second, R);
    rows.push_back({"elements (psi_1)", "n=" + std::to_string(meshes[i].first), mesh_cpu[i],
                    (a - ref_n).cwiseAbs().maxCoeff() / ref_n.cwiseAbs().maxCoeff()});
  }

  // CSV, chart, conclusions.
  std::ostringstream csv;
  csv.precision(6);
  csv << "method,parameter,cpu_s,error,status\n";
  for (const Row& r : rows)
    csv << r.method << "," << r.parameter << "," << r.cpu_s << "," << r.error << "," << r.status << "\n";
  // Two panels: frequency domain and mesh; Simbody time domain.
  Panel fd, td;
  fd.title = "harmonic balance (H) and elements (n)";
  td.title = "Simbody time domain (integrator accuracy)";
  for (Panel* p : {&fd, &td}) {
    p->xlabel = "CPU seconds";
    p->ylabel = "error";
  }
  for (const Row& r : rows) {
    const bool capped_row = r.method == "explicit (capped)" || r.method == "explicit modal (capped)";
    if (!(r.error > 0) && !capped_row) continue;
    Panel& p = (r.method.rfind("hb", 0) == 0 || r.method == "elements (psi_1)") ? fd : td;
    Series* s = nullptr;
    for (Series& t : p.series) {
      if (t.label == r.method) s = &t;
    }
    if (!s) {
      p.series.push_back({r.method, {}, {}});
      s = &p.series.back();
    }
    s->x.push_back(std::max(r.cpu_s, 1e-6));
    s->y.push_back(r.error > 0 ? std::max(r.error, 1e-16) : 1.0);  // capped runs drawn at error 1
  }
  std::ostringstream title, foot;
  title << "Work-precision: steady state at " << sci(Omega) << " rad/s, lambda " << sci(spec.lambda()) << ", "
        << fe::to_string(spec.bc) << " end, n = " << spec.elements;
  foot << "reference hb exact H = 32; n: psi_1 vs Richardson(16,32,64), order " << std::setprecision(3) << order
       << "; explicit: " << cap << " s cap, drawn at 1 (stable step ~" << sci(h_limit) << " s; modal ~" << sci(h_modal)
       << " s; quasi-static above " << sci(qs_cut) << " rad/s ~" << sci(h_qs) << " s)";
  write_file_atomic(w.out + "/workprecision.csv", csv.str());
  write_file_atomic(w.out + "/workprecision.svg", svg_chart(title.str(), {fd, td}, 2, foot.str()));

  std::cout << std::left << std::setw(26) << "method" << std::setw(28) << "parameter" << std::right << std::setw(12)
            << "cpu_s" << std::setw(12) << "error"
            << "  status\n";
  for (const Row& r : rows) {
    std::cout << std::left << std::setw(26) << r.method << std::setw(28) << r.parameter << std::right << std::setw(12)
              << sci(r.cpu_s) << std::setw(12) << sci(r.error) << "  " << r.status << "\n";
  }
  // The cheapest run that meets each target: overall, and in the time domain.
  for (double target : {1e-4, 1e-8}) {
    for (bool time_domain : {false, true}) {
      const Row* best = nullptr;
      for (const Row& r : rows) {
        const bool in_time = r.method.rfind("hb", 0) != 0 && r.method != "elements (psi_1)";
        if (r.error <= target && r.method != "elements (psi_1)" && (!time_domain || in_time) &&
            (!best || r.cpu_s < best->cpu_s)) {
          best = &r;
        }
      }
      std::cout << "for " << sci(target) << (time_domain ? " in the time domain: " : ": ");
      if (best) {
        std::cout << best->method << " " << best->parameter << " (" << sci(best->cpu_s) << " s, error "
                  << sci(best->error) << ")\n";
      } else {
        std::cout << "no method reached it\n";
      }
    }
  }
  std::cout << "wrote " << w.out << "/workprecision.csv and " << w.out << "/workprecision.svg\n";
}

struct LinearizationOptions {
  std::string out, lambda_max, points;
};

void run_linearization(const CommonOptions& o, const LinearizationOptions& w) {
  const model::MechanismSpec base = load_with_overrides(o);
  double lmax = 0.5;
  if (!w.lambda_max.empty()) {
    lmax = parse_double("--lambda-max", w.lambda_max);
    check_range("--lambda-max", model::Param::lambda, lmax);
  }
  int K = 24;
  if (!w.points.empty()) {
    K = parse_int("--points", w.points);
    if (K < 2 || K > 1000) throw model::InputError("option --points: expected an integer in 2..1000, got " + w.points);
  }
  ensure_output_dir("--out", w.out);
  // Log-spaced lambda from lmax / 100 to lmax; per-harmonic error of linear
  // against exact (as workprecision), and the amplitude ratio of psi_1.
  std::ostringstream csv;
  csv.precision(8);
  csv << "lambda,error,psi_1_linear_over_exact,error_over_lambda\n";
  Series err{"linear vs exact (per-harmonic, all dofs)", {}, {}}, slope{"lambda (slope 1)", {}, {}};
  double first_ratio = 0;
  for (int i = 0; i < K; ++i) {
    model::MechanismSpec s = base;
    const double l = lmax * std::pow(100.0, double(i) / (K - 1) - 1.0);
    s.r = l * s.L;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const int H = hb::default_harmonics(l);
    double cpu = 0;
    const hb::PeriodicSolution ex = hb_solve(m, mechanism::Kinematics::exact, H, s.Omega, cpu);
    const hb::PeriodicSolution li = hb_solve(m, mechanism::Kinematics::linear, H, s.Omega, cpu);
    const double e = harmonic_error(li, ex);
    const int j = ex.find("psi_1");
    csv << l << "," << e << "," << li.amplitude()(j) / ex.amplitude()(j) << "," << e / l << "\n";
    err.x.push_back(l);
    err.y.push_back(e);
    if (i == 0) first_ratio = e / l;
    slope.x.push_back(l);
    slope.y.push_back(first_ratio * l);
  }
  Panel p;
  p.title = "error of the linear model";
  p.xlabel = "lambda = r / L";
  p.ylabel = "largest per-harmonic difference / largest harmonic";
  p.series = {err, slope};
  std::ostringstream title;
  title << "Linearisation error at " << sci(base.Omega) << " rad/s, " << fe::to_string(base.bc) << " end, "
        << fe::to_string(base.mass) << " mass";
  write_file_atomic(w.out + "/linearization.csv", csv.str());
  write_file_atomic(w.out + "/linearization.svg",
                    svg_chart(title.str(), {p}, 1, "exact: hb exact; linear: the seed's first-order model (MODEL.md)"));
  std::cout << "lambda " << sci(err.x.back()) << ": error " << sci(err.y.back()) << "; lambda " << sci(err.x.front())
            << ": error " << sci(err.y.front()) << " (error / lambda " << sci(first_ratio) << ")\n"
            << "wrote " << w.out << "/linearization.csv and " << w.out << "/linearization.svg\n";
}

}  // namespace

void register_linearization(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto w = std::make_shared<LinearizationOptions>();
  CLI::App* c = app.add_subcommand("linearization", "the linear model's error against exact over lambda");
  add_common(c, *o, true);
  c->add_option("--out", w->out, "directory for linearization.csv and linearization.svg")->required();
  c->add_option("--lambda-max", w->lambda_max, "largest lambda (default 0.5); the chart spans two decades below");
  c->add_option("--points", w->points, "log-spaced lambda values (default 24)");
  c->callback([o, w] { run_linearization(*o, *w); });
}

void register_workprecision(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto w = std::make_shared<WorkPrecisionOptions>();
  CLI::App* c = app.add_subcommand("workprecision", "CPU time against steady-state error, one curve per method");
  add_common(c, *o, false);
  c->add_option("--out", w->out, "directory for workprecision.csv and workprecision.svg")->required();
  c->add_option("--max-cpu", w->max_cpu,
                "CPU cap [s] per explicit-integrator run (default 1; 60 on the quasi-static model)");
  c->callback([o, w] { run_workprecision(*o, *w); });
}

}  // namespace flexcrank::cli
