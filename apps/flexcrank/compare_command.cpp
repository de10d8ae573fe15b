// flexcrank compare: the amplitudes from simulate, hb exact and hb linear
// side by side.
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
  Eigen::VectorXd A;
  double cpu;
};

struct Comparison {
  int harmonics = 0;
  simbody::TimeDomainResult simulated;
  std::vector<Column> columns;  // simulate, hb exact, hb linear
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
  c.columns = {{"simulate", c.simulated.steady.amplitude(), c.simulated.cpu_s}};
  for (mechanism::Kinematics k : {mechanism::Kinematics::exact, mechanism::Kinematics::linear}) {
    const double c0 = cpu_now();
    const hb::HarmonicBalance solver(m, k, c.harmonics);
    const hb::HbResult r = solver.solve(spec.Omega);
    const double cpu = cpu_now() - c0;
    hb::SteadyState s;
    s.Omega = spec.Omega;
    s.hb = r;
    require_ok(s);
    c.columns.push_back({std::string("hb ") + mechanism::to_string(k), r.solution.amplitude(), cpu});
  }
  return c;
}

void write_compare_json(const model::MechanismSpec& spec, const mechanism::PeriodicModel& m, const Comparison& c) {
  const Eigen::VectorXd& ref = c.columns[1].A;  // hb exact
  Json j;
  j["schema"] = "flexcrank.compare/2";
  j["model"] = model_json(spec);
  j["dofs"] = m.dofs().names;
  j["harmonics"] = c.harmonics;
  for (const Column& col : c.columns) {
    Json amp, rel;
    for (int i = 0; i < m.size(); ++i) {
      amp[m.dofs().names[static_cast<size_t>(i)]] = col.A(i);
      rel[m.dofs().names[static_cast<size_t>(i)]] = (col.A(i) - ref(i)) / ref(i);
    }
    j["methods"][col.name] = Json{{"amplitude", amp}, {"relative_to_hb_exact", rel}, {"cpu_s", col.cpu}};
  }
  j["methods"]["simulate"]["representation"] = c.simulated.representation;
  j["methods"]["simulate"]["periods"] = c.simulated.periods;
  std::cout << j.dump(2) << "\n";
}

void write_compare_text(const model::MechanismSpec& spec, const mechanism::PeriodicModel& m, const Comparison& c) {
  const std::vector<Column>& cols = c.columns;
  const Eigen::VectorXd& ref = cols[1].A;  // hb exact
  std::cout << "Amplitudes A_p at Omega = " << spec.Omega << " rad/s, lambda = " << spec.lambda() << ", "
            << fe::to_string(spec.bc) << " end, " << fe::to_string(spec.mass) << " mass, H = " << c.harmonics << "\n";
  std::cout << std::setw(8) << "dof" << std::setw(15) << "simulate" << std::setw(15) << "hb exact" << std::setw(15)
            << "hb linear" << std::setw(13) << "sim/exact-1" << std::setw(13) << "lin/exact-1"
            << "\n"
            << std::setprecision(6);
  for (int i = 0; i < m.size(); ++i) {
    std::cout << std::setw(8) << m.dofs().names[static_cast<size_t>(i)] << std::setw(15) << cols[0].A(i)
              << std::setw(15) << cols[1].A(i) << std::setw(15) << cols[2].A(i) << std::setw(13)
              << cols[0].A(i) / ref(i) - 1 << std::setw(13) << cols[2].A(i) / ref(i) - 1 << "\n";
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
    write_compare_text(spec, m, c);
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
