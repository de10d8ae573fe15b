// flexcrank modes: the natural frequencies of the rod at rest.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.h"
#include "errors.h"
#include "json_writer.h"
#include "options.h"

namespace flexcrank::cli {
namespace {

const char* kSchemaModes = "flexcrank.modes/2";

struct Modes {
  Eigen::VectorXd frequencies;  // [rad/s]
  std::vector<mechanism::ModeKind> kinds;
};

Modes compute_modes(const mechanism::PeriodicModel& m) {
  Modes r;
  Eigen::MatrixXd shapes;
  r.frequencies = m.natural_frequencies(&shapes);
  if (!r.frequencies.allFinite()) throw NumericalFailure("natural frequencies are NaN or Inf");
  for (int i = 0; i < r.frequencies.size(); ++i) r.kinds.push_back(mechanism::classify_mode(m, shapes.col(i)));
  return r;
}

void write_modes_json(const model::MechanismSpec& spec, const Modes& r) {
  Json j;
  j["schema"] = kSchemaModes;
  j["model"] = model_json(spec);
  Json f = Json::array(), k = Json::array();
  for (int i = 0; i < r.frequencies.size(); ++i) {
    f.push_back(r.frequencies(i));
    k.push_back(mechanism::to_string(r.kinds[static_cast<size_t>(i)]));
  }
  j["frequencies_rad_s"] = f;
  j["mode_kind"] = k;
  std::cout << j.dump(2) << "\n";
}

void write_modes_text(const model::MechanismSpec& spec, const Modes& r) {
  std::cout << "Natural frequencies at rest, " << fe::to_string(spec.bc) << " end, " << spec.elements << " elements, "
            << fe::to_string(spec.mass) << " mass\n";
  std::cout << "  mode   omega [rad/s]         f [Hz]  kind\n";
  for (int i = 0; i < r.frequencies.size(); ++i) {
    const double w = r.frequencies(i);
    std::cout << std::setw(6) << i + 1 << std::setw(16) << std::setprecision(8) << w << std::setw(15) << w / (2 * M_PI)
              << "  " << mechanism::to_string(r.kinds[static_cast<size_t>(i)]) << "\n";
  }
}

void run_modes(const CommonOptions& common) {
  const model::MechanismSpec spec = load_with_overrides(common, true);  // the rod at rest: loads do not matter
  const Modes r = compute_modes(model::make_periodic_model(spec));
  if (common.json) {
    write_modes_json(spec, r);
  } else {
    write_modes_text(spec, r);
  }
}

}  // namespace

void register_modes(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  CLI::App* c = app.add_subcommand("modes", "natural frequencies of the rod at rest");
  add_common_options(c, *common, false, CommonSet::rod_at_rest);
  c->callback([common] { run_modes(*common); });
}

}  // namespace flexcrank::cli
