// flexcrank workprecision: CPU time against the error of the steady state,
// one curve per method ("chart one against the other").
//
// Error measure: hb::harmonic_error (the largest per-harmonic amplitude
// difference, every independent dof, every harmonic k >= 1, relative to the
// largest harmonic amplitude of the reference). References:
// - methods that solve the model as given (Simbody integrators, shooting,
//   hb exact and linear over H): hb exact of the same model with H = 32
//   (spectral convergence: rho^33 < 1e-20 for lambda <= 0.5), the lumped
//   model's own for the node-body representation;
// - the element count: psi_1 (the rotation at A, a dof of every mesh) from
//   hb exact on n = 16, 32, 64, Richardson-extrapolated with the order the
//   three meshes show.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "errors.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/simbody/time_domain.h"
#include "options.h"
#include "output_files.h"
#include "parallel.h"
#include "svg_chart.h"

namespace flexcrank::cli {
namespace {

using mechanism::Kinematics;

struct Row {
  std::string method, parameter;
  double cpu_s = 0, error = NAN;
  std::string status = "ok";
  bool finished = true;  // a time-domain run that reached its steady state
};

// Harmonic balance, timed (CPU seconds into `cpu`).
hb::PeriodicSolution hb_solve(const mechanism::PeriodicModel& m, Kinematics k, int H, double Omega, double& cpu) {
  const double c0 = cpu_now();
  hb::PeriodicSolution s = solve_or_fail(m, k, H, Omega, "workprecision");
  cpu = cpu_now() - c0;
  return s;
}

// What the rows are measured against, and what the footnote reports.
struct Study {
  model::MechanismSpec spec;  // the consistent-mass model
  double Omega = 0, cap = 0, cap_qs = 0;
  std::unique_ptr<mechanism::PeriodicModel> consistent, lumped;
  hb::PeriodicSolution ref_consistent, ref_lumped;
  double h_limit = NAN, h_modal = NAN, h_qs = NAN, qs_cut = 0, order = NAN;
  std::vector<Row> rows;
};

const int kTimeDomainHarmonics = 24;

// A Simbody run's row: status, and the error when it finished.
Row time_domain_row(const mechanism::PeriodicModel& m, const Study& st, const simbody::TimeDomainOptions& to,
                    const std::string& method, const std::string& parameter, const hb::PeriodicSolution& ref,
                    bool with_time) {
  const simbody::TimeDomainResult r = simbody::time_domain_steady_state(m, st.Omega, to);
  Row row{method, parameter, r.cpu_s};
  row.status = simbody::to_string(r.status);
  if (with_time) row.status += " at t=" + sci(r.time_reached) + " s";
  row.finished = r.status == simbody::TimeDomainResult::Status::ok;
  if (row.finished) row.error = hb::harmonic_error(r.steady, ref);
  return row;
}

simbody::TimeDomainOptions time_domain_options(const std::string& integrator, double accuracy, double cap) {
  simbody::TimeDomainOptions to;
  to.integrator = integrator;
  to.accuracy = accuracy;
  to.harmonics = kTimeDomainHarmonics;
  to.samples = 4 * kTimeDomainHarmonics;
  to.max_cpu_s = cap;
  return to;
}

// CPodes over accuracies 1e-2 .. 1e-10.
void cpodes_rows(Study& st, const mechanism::PeriodicModel& m, const std::string& method, const std::string& tag,
                 const hb::PeriodicSolution& ref) {
  for (int e = 2; e <= 10; ++e) {
    // CPodes is the method that works: let it finish.
    const simbody::TimeDomainOptions to = time_domain_options("cpodes", std::pow(10.0, -e), std::max(st.cap, 30.0));
    st.rows.push_back(time_domain_row(m, st, to, method, "accuracy=1e-" + std::to_string(e) + tag, ref, false));
  }
}

// Explicit integrators: each once, under the cap (they cannot finish);
// rows "<prefix> (capped)", or "<prefix> NAME" should one finish.
void explicit_rows(Study& st, const mechanism::PeriodicModel& m, const std::string& prefix, const std::string& tag) {
  for (const char* name : simbody::kIntegrators) {
    if (std::string(name) == "cpodes") continue;
    simbody::TimeDomainOptions to;
    to.integrator = name;
    to.accuracy = 1e-4;
    to.max_cpu_s = st.cap;
    Row row = time_domain_row(m, st, to, prefix + " (capped)", name + tag, st.ref_consistent, true);
    if (row.finished) row.method = prefix + " " + name;
    st.rows.push_back(row);
  }
}

void hb_rows(Study& st) {
  double cpu = 0;
  for (Kinematics k : {Kinematics::exact, Kinematics::linear}) {
    for (int H = 1; H <= 16; ++H) {
      const hb::PeriodicSolution s = hb_solve(*st.consistent, k, H, st.Omega, cpu);
      st.rows.push_back({std::string("hb ") + mechanism::to_string(k), "H=" + std::to_string(H), cpu,
                         hb::harmonic_error(s, st.ref_consistent)});
    }
  }
}

void shooting_rows(Study& st) {
  for (int e : {6, 8, 10}) {
    simbody::TimeDomainOptions to = time_domain_options("cpodes", std::pow(10.0, -e), std::max(st.cap, 60.0));
    to.steady = simbody::SteadyMethod::shooting;
    to.tolerance = 1e-3;  // one Newton step: the model is linear, the rest is integrator error
    st.rows.push_back(time_domain_row(*st.consistent, st, to, "shooting consistent", "accuracy=1e-" + std::to_string(e),
                                      st.ref_consistent, false));
  }
}

// Modal reduction (docs/model.md "Modal reduction") on this mesh, against
// the same reference: hb exact H = 16 over the kept modes; CPodes and the
// explicit integrators on the smallest reduced model within 1e-8 of it.
void modal_rows(Study& st) {
  const int interior = mechanism::interior_dofs(st.consistent->mesh(), st.spec.bc);
  int modal_k = 0, last_size = 0;
  double cpu = 0;
  for (int k = 1; k <= interior; k = k < 4 ? k + 1 : 2 * k) {
    model::MechanismSpec s = st.spec;
    s.modes = k;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    if (m.size() >= st.consistent->size() || m.size() == last_size) break;  // no smaller than the full model
    last_size = m.size();
    const double err = hb::harmonic_error(hb_solve(m, Kinematics::exact, 16, st.Omega, cpu), st.ref_consistent);
    st.rows.push_back(
        {"hb modal", "modes=" + std::to_string(k) + " (" + std::to_string(m.size()) + " coords)", cpu, err});
    if (modal_k == 0 && err <= 1e-8) modal_k = k;
  }
  if (modal_k == 0) return;
  model::MechanismSpec s = st.spec;
  s.modes = modal_k;
  const mechanism::PeriodicModel mm = model::make_periodic_model(s);
  st.h_modal = mm.explicit_euler_step_limit(0, st.Omega, Kinematics::exact);
  const std::string tag = " (" + std::to_string(modal_k) + " modes)";
  cpodes_rows(st, mm, "cpodes modal", tag, st.ref_consistent);
  explicit_rows(st, mm, "explicit modal", tag);
}

// On the 1-mode model, the lowest cut (between successive Ritz frequencies)
// that changes its answer by at most 1e-9; 0 if none.
double quasi_static_cut(const model::MechanismSpec& one_mode, double Omega) {
  double cpu = 0, cut = 0;
  const mechanism::PeriodicModel m1 = model::make_periodic_model(one_mode);
  const hb::PeriodicSolution a1 = hb_solve(m1, Kinematics::exact, 16, Omega, cpu);
  const Eigen::VectorXd wr = m1.natural_frequencies();
  for (Eigen::Index i = wr.size() - 1; i >= 1; --i) {
    model::MechanismSpec t = one_mode;
    t.quasi_static_above = std::sqrt(wr(i - 1) * wr(i));
    const mechanism::PeriodicModel mq = model::make_periodic_model(t);
    if (mq.quasi_static() == 0) continue;
    if (hb::harmonic_error(hb_solve(mq, Kinematics::exact, 16, Omega, cpu), a1) > 1e-9) break;
    cut = t.quasi_static_above;
  }
  return cut;
}

// Quasi-static shapes (docs/model.md): hb and rk3, rk-merson at accuracies
// 1e-4 and 1e-8 on the 1-mode model with the cut above (they finish: the
// shapes no longer set the step; the cost is the stable step's).
void quasi_static_rows(Study& st) {
  if (!(st.spec.rayleigh_alpha > 0 || st.spec.rayleigh_beta > 0)) return;
  model::MechanismSpec s = st.spec;
  s.modes = 1;
  s.quasi_static_above = 0;
  st.qs_cut = quasi_static_cut(s, st.Omega);
  if (st.qs_cut <= 0) return;
  s.quasi_static_above = st.qs_cut;
  const mechanism::PeriodicModel mq = model::make_periodic_model(s);
  st.h_qs = mq.explicit_euler_step_limit(0, st.Omega, Kinematics::exact);
  const std::string tag = " (1 mode + " + std::to_string(mq.quasi_static()) + " quasi-static)";
  double cpu = 0;
  const hb::PeriodicSolution x = hb_solve(mq, Kinematics::exact, 16, st.Omega, cpu);
  st.rows.push_back({"hb quasi-static", "H=16" + tag, cpu, hb::harmonic_error(x, st.ref_consistent)});
  for (const char* name : {"rk3", "rk-merson"}) {
    for (int e : {4, 8}) {
      const simbody::TimeDomainOptions to = time_domain_options(name, std::pow(10.0, -e), st.cap_qs);
      st.rows.push_back(time_domain_row(mq, st, to, std::string("quasi-static ") + name,
                                        "accuracy=1e-" + std::to_string(e) + tag, st.ref_consistent, true));
    }
  }
}

// Element count: psi_1 against the Richardson extrapolation of n = 16, 32, 64.
void mesh_rows(Study& st) {
  std::vector<std::pair<int, hb::PeriodicSolution>> meshes;
  std::vector<double> mesh_cpu;
  for (int n : {1, 2, 4, 8, 16, 32, 64}) {
    model::MechanismSpec s = st.spec;
    s.elements = n;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    double cpu = 0;
    const hb::PeriodicSolution x =
        hb_solve(m, Kinematics::exact, hb::default_harmonics(st.spec.lambda()), st.Omega, cpu);
    const int j = x.find("psi_1");
    meshes.emplace_back(n, hb::PeriodicSolution{x.harmonics, x.coefficients.col(j), {"psi_1"}});
    mesh_cpu.push_back(cpu);
  }
  const int R = meshes.back().second.harmonics;
  const Eigen::MatrixXd a16 = meshes[4].second.harmonic_amplitudes(R), a32 = meshes[5].second.harmonic_amplitudes(R),
                        a64 = meshes[6].second.harmonic_amplitudes(R);
  const double ratio = (a16 - a32).cwiseAbs().maxCoeff() / (a32 - a64).cwiseAbs().maxCoeff();
  st.order = std::log2(ratio);
  const Eigen::MatrixXd ref_n = a64 + (a64 - a32) / (std::pow(2.0, st.order) - 1);
  for (size_t i = 0; i + 1 < meshes.size(); ++i) {
    const Eigen::MatrixXd a = meshes[i].second.harmonic_amplitudes(R);
    st.rows.push_back({"elements (psi_1)", "n=" + std::to_string(meshes[i].first), mesh_cpu[i],
                       (a - ref_n).cwiseAbs().maxCoeff() / ref_n.cwiseAbs().maxCoeff()});
  }
}

Study make_study(const CommonOptions& common, const std::string& max_cpu) {
  Study st;
  st.spec = load_with_overrides(common);
  st.spec.mass = fe::MassModel::consistent;
  st.Omega = st.spec.Omega;
  st.cap = parse_limit("--max-cpu", max_cpu, 1, 1e5);
  // The explicit runs on the quasi-static model finish (~3 s each here):
  // they get 60 s unless a cap is given.
  st.cap_qs = max_cpu.empty() ? 60.0 : st.cap;
  return st;
}

void compute_study(Study& st) {
  model::MechanismSpec ls = st.spec;
  ls.mass = fe::MassModel::lumped;
  st.consistent = std::make_unique<mechanism::PeriodicModel>(model::make_periodic_model(st.spec));
  st.lumped = std::make_unique<mechanism::PeriodicModel>(model::make_periodic_model(ls));
  double cpu = 0;
  st.ref_consistent = hb_solve(*st.consistent, Kinematics::exact, 32, st.Omega, cpu);
  st.ref_lumped = hb_solve(*st.lumped, Kinematics::exact, 32, st.Omega, cpu);
  Progress progress(8, "method groups");
  hb_rows(st);
  progress.step();
  cpodes_rows(st, *st.consistent, "cpodes consistent", "", st.ref_consistent);
  progress.step();
  cpodes_rows(st, *st.lumped, "cpodes node-body", "", st.ref_lumped);
  progress.step();
  shooting_rows(st);
  progress.step();
  st.h_limit = st.consistent->explicit_euler_step_limit(0, st.Omega, Kinematics::exact);
  explicit_rows(st, *st.consistent, "explicit", "");
  progress.step();
  modal_rows(st);
  progress.step();
  quasi_static_rows(st);
  progress.step();
  mesh_rows(st);
  progress.step();
  progress.finish();
}

std::string workprecision_csv(const std::vector<Row>& rows) {
  std::ostringstream csv;
  csv.precision(6);
  csv << "method,parameter,cpu_s,error,status\n";
  for (const Row& r : rows) {
    csv << r.method << "," << r.parameter << "," << r.cpu_s << "," << r.error << "," << r.status << "\n";
  }
  return csv.str();
}

// Every method on one set of axes (the comparison the chart is for), then
// the same curves in two detail panels: frequency domain and mesh; Simbody
// time domain. A method has one colour and marker in every panel.
std::string workprecision_chart(const Study& st) {
  chart::Panel all, fd, td;
  all.title = "every method";
  fd.title = "harmonic balance (H) and elements (n)";
  td.title = "Simbody time domain (integrator accuracy)";
  for (chart::Panel* p : {&all, &fd, &td}) {
    p->xlabel = "CPU seconds";
    p->ylabel = "error";
  }
  std::vector<std::string> methods;
  auto add = [](chart::Panel& p, const std::string& method, int style, double x, double y) {
    chart::Series* s = nullptr;
    for (chart::Series& t : p.series) {
      if (t.label == method) s = &t;
    }
    if (!s) {
      p.series.push_back({method, {}, {}, style});
      s = &p.series.back();
    }
    s->x.push_back(x);
    s->y.push_back(y);
  };
  for (const Row& r : st.rows) {
    const bool capped_row = r.method == "explicit (capped)" || r.method == "explicit modal (capped)";
    if (!(r.error > 0) && !capped_row) continue;
    auto found = std::find(methods.begin(), methods.end(), r.method);
    if (found == methods.end()) found = methods.insert(methods.end(), r.method);
    const int style = static_cast<int>(found - methods.begin());
    const double x = std::max(r.cpu_s, 1e-6);
    const double y = r.error > 0 ? std::max(r.error, 1e-16) : 1.0;  // capped runs drawn at error 1
    add(all, r.method, style, x, y);
    add((r.method.rfind("hb", 0) == 0 || r.method == "elements (psi_1)") ? fd : td, r.method, style, x, y);
  }
  std::ostringstream title, foot;
  title << "Work-precision: steady state at " << sci(st.Omega) << " rad/s, lambda " << sci(st.spec.lambda()) << ", "
        << fe::to_string(st.spec.bc) << " end, n = " << st.spec.elements;
  foot << "reference hb exact H = 32; n: psi_1 vs Richardson(16,32,64), order " << std::setprecision(3) << st.order
       << "; explicit: " << st.cap << " s cap, drawn at 1 (stable step ~" << sci(st.h_limit) << " s; modal ~"
       << sci(st.h_modal) << " s; quasi-static above " << sci(st.qs_cut) << " rad/s ~" << sci(st.h_qs) << " s)";
  return chart::svg_chart(title.str(), {all, fd, td}, 2, foot.str());
}

// The table, then the cheapest run that meets each target: overall, and in
// the time domain.
void print_workprecision(const std::vector<Row>& rows) {
  std::cout << std::left << std::setw(26) << "method" << std::setw(28) << "parameter" << std::right << std::setw(12)
            << "cpu_s" << std::setw(12) << "error"
            << "  status\n";
  for (const Row& r : rows) {
    std::cout << std::left << std::setw(26) << r.method << std::setw(28) << r.parameter << std::right << std::setw(12)
              << sci(r.cpu_s) << std::setw(12) << sci(r.error) << "  " << r.status << "\n";
  }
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
}

struct WorkPrecisionOptions {
  std::string out, max_cpu;
};

void run_workprecision(const CommonOptions& common, const WorkPrecisionOptions& options) {
  Study st = make_study(common, options.max_cpu);
  ensure_output_dir("--out", options.out);
  compute_study(st);
  write_file_atomic(options.out + "/workprecision.csv", workprecision_csv(st.rows));
  write_file_atomic(options.out + "/workprecision.svg", workprecision_chart(st));
  print_workprecision(st.rows);
  std::cout << "wrote " << options.out << "/workprecision.csv and " << options.out << "/workprecision.svg\n";
}

}  // namespace

void register_workprecision(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<WorkPrecisionOptions>();
  CLI::App* c = app.add_subcommand("workprecision", "CPU time against steady-state error, one curve per method");
  add_common_options(c, *common, false, CommonSet::method_study);
  c->add_option("--out", options->out, "directory for workprecision.csv and workprecision.svg")->required();
  c->add_option("--max-cpu", options->max_cpu,
                "CPU cap [s] per explicit-integrator run (default 1; 60 on the quasi-static model)");
  c->callback([common, options] { run_workprecision(*common, *options); });
}

}  // namespace flexcrank::cli
