// flexcrank compare: the amplitudes from simulate, hb exact and hb linear
// side by side, the dofs' and the derived outputs' (v_B, D_B, D_B_total).
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.h"
#include "errors.h"
#include "flexcrank/simbody/time_domain.h"
#include "json_writer.h"
#include "options.h"

namespace flexcrank::cli {
namespace {

struct Column {
  std::string name;
  Eigen::VectorXd A;  // the dofs' amplitudes, then the derived outputs'
  double cpu;
};

struct Comparison {
  int harmonics = 0;
  simbody::TimeDomainResult simulated;
  std::vector<Column> columns;     // simulate, hb exact, hb linear
  std::vector<std::string> names;  // the rows of Column::A
  std::vector<std::string> derived;
};

Comparison compute_comparison(const model::MechanismSpec& spec, const mechanism::PeriodicModel& m) {
  Comparison c;
  c.harmonics = hb::default_harmonics(spec.lambda());
  simbody::TimeDomainOptions to;
  to.harmonics = c.harmonics;
  to.samples = std::max(64, 4 * c.harmonics);
  c.simulated = simbody::time_domain_steady_state(m, spec.Omega, to);
  if (c.simulated.status != simbody::TimeDomainResult::Status::ok) {
    throw NumericalFailure("compare: " + c.simulated.message);
  }
  const hb::PeriodicSolution derived = hb::derived_outputs(m, c.simulated.steady);
  c.derived = derived.names;
  c.columns = {{"simulate", hb::amplitudes(c.simulated.steady, derived), c.simulated.cpu_s}};
  for (mechanism::Kinematics k : {mechanism::Kinematics::exact, mechanism::Kinematics::linear}) {
    const double c0 = cpu_now();
    const hb::HarmonicBalance solver(m, k, c.harmonics);
    const hb::HbResult r = solver.solve(spec.Omega);
    const double cpu = cpu_now() - c0;
    hb::SteadyState s;
    s.Omega = spec.Omega;
    s.hb = r;
    require_ok(s);
    c.columns.push_back({std::string("hb ") + mechanism::to_string(k),
                         hb::amplitudes(r.solution, hb::derived_outputs(m, r.solution)), cpu});
  }
  c.names = m.dofs().names;
  c.names.insert(c.names.end(), c.derived.begin(), c.derived.end());
  return c;
}

void write_compare_json(const model::MechanismSpec& spec, const mechanism::PeriodicModel& m, const Comparison& c) {
  const Eigen::VectorXd& ref = c.columns[1].A;  // hb exact
  Json j;
  j["schema"] = "flexcrank.compare/3";
  j["model"] = model_json(spec);
  j["dofs"] = m.dofs().names;
  j["derived"] = c.derived;
  j["harmonics"] = c.harmonics;
  for (const Column& col : c.columns) {
    Json amp, rel;
    for (size_t i = 0; i < c.names.size(); ++i) {
      const Eigen::Index r = static_cast<Eigen::Index>(i);
      amp[c.names[i]] = col.A(r);
      rel[c.names[i]] = ref(r) != 0 ? Json((col.A(r) - ref(r)) / ref(r)) : Json(nullptr);  // pinned: D_B = 0
    }
    j["methods"][col.name] = Json{{"amplitude", amp}, {"relative_to_hb_exact", rel}, {"cpu_s", col.cpu}};
  }
  j["methods"]["simulate"]["representation"] = c.simulated.representation;
  j["methods"]["simulate"]["periods"] = c.simulated.periods;
  std::cout << j.dump(2) << "\n";
}

void write_compare_text(const model::MechanismSpec& spec, const Comparison& c) {
  const std::vector<Column>& cols = c.columns;
  const Eigen::VectorXd& ref = cols[1].A;  // hb exact
  std::cout << "Amplitudes A_p at Omega = " << spec.Omega << " rad/s, lambda = " << spec.lambda() << ", "
            << fe::to_string(spec.bc) << " end, " << fe::to_string(spec.mass) << " mass, H = " << c.harmonics << "\n";
  std::cout << std::setw(10) << "dof" << std::setw(15) << "simulate" << std::setw(15) << "hb exact" << std::setw(15)
            << "hb linear" << std::setw(13) << "sim/exact-1" << std::setw(13) << "lin/exact-1"
            << "\n"
            << std::setprecision(6);
  for (size_t i = 0; i < c.names.size(); ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    std::cout << std::setw(10) << c.names[i] << std::setw(15) << cols[0].A(r) << std::setw(15) << cols[1].A(r)
              << std::setw(15) << cols[2].A(r);
    if (ref(r) != 0)
      std::cout << std::setw(13) << cols[0].A(r) / ref(r) - 1 << std::setw(13) << cols[2].A(r) / ref(r) - 1;
    std::cout << "\n";
  }
  std::cout << "CPU s: simulate " << cols[0].cpu << " (" << c.simulated.representation << ", cpodes, "
            << c.simulated.periods << " periods), hb exact " << cols[1].cpu << ", hb linear " << cols[2].cpu << "\n";
}

void run_compare(const CommonOptions& common) {
  const model::MechanismSpec spec = load_with_overrides(common);
  const mechanism::PeriodicModel m = model::make_periodic_model(spec);
  const Comparison c = compute_comparison(spec, m);
  if (common.json) {
    write_compare_json(spec, m, c);
  } else {
    write_compare_text(spec, c);
  }
}

}  // namespace

void register_compare(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  CLI::App* c = app.add_subcommand("compare", "amplitudes from simulate, hb exact and hb linear side by side");
  add_common_options(c, *common, false);
  c->callback([common] { run_compare(*common); });
}

}  // namespace flexcrank::cli
