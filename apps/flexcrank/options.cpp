#include "options.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <sstream>
#include <tuple>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "flexcrank/simbody/radau_iia.h"

namespace flexcrank::cli {

using model::InputError;

namespace {

[[noreturn]] void bad(const std::string& option, const std::string& expected, const std::string& got) {
  const std::string shown = got.size() <= 40 ? got : got.substr(0, 40) + "...";
  throw InputError("option " + option + ": expected " + expected + ", got '" + shown + "'");
}

void apply_damping(const std::string& text, model::MechanismSpec& spec) {
  std::tie(spec.rayleigh_alpha, spec.rayleigh_beta) = parse_damping(text);
}

void apply_modes(const std::string& text, model::MechanismSpec& spec) {
  const int k = parse_int("--modes", text);
  const int interior = 3 * spec.elements - 1;
  if (k < 0 || k > interior) {
    throw InputError("option --modes: expected an integer in 0.." + std::to_string(interior) + " for " +
                     std::to_string(spec.elements) + " elements, got " + std::to_string(k));
  }
  spec.modes = k;
}

// A number option within the range of a model parameter.
double parse_param(const std::string& option, const std::string& text, model::Param p) {
  const double v = parse_double(option, text);
  check_range(option, p, v);
  return v;
}

}  // namespace

void add_common_options(CLI::App* command, CommonOptions& options, bool list_options, CommonSet set) {
  const bool moving = set != CommonSet::rod_at_rest;
  // The corotational beam's hidden ones are parsed only to be refused.
  const std::string group = set == CommonSet::corotational ? "" : "Options";
  command->add_option("MODEL", options.model, "model file (URDF with flexcrank extensions)")->required();
  command->add_option("--elements", options.elements, "finite elements N (1..1000)");
  if (moving) command->add_option("--omega", options.omega, "crank speed [rad/s] (0, 1e6]");
  if (!list_options) {
    if (moving) {
      command->add_option("--lambda", options.lambda, "crank/rod ratio r/L (0, 0.95]; changes the crank length");
    }
    command->add_option("--bc", options.bc, "end condition at B: slider|pinned")->group(group);
  }
  if (moving) command->add_option("--damping", options.damping, "Rayleigh ALPHA,BETA [1/s, s]");
  command->add_option("--shear", options.shear,
                      "on|off: shear deformation (off: the Euler-Bernoulli limit; default: model file, on)");
  if (set == CommonSet::method_study) {
    command->add_flag("--json", options.json, "machine-readable JSON on stdout");
    return;
  }
  command->add_option("--mass", options.mass, "consistent|lumped")->group(group);
  command
      ->add_option("--modes", options.modes,
                   "modal reduction: keep K fixed-interface modes (+ the slider-end mode); 0: full model")
      ->group(group);
  command
      ->add_option("--quasi-static", options.quasi_static,
                   "with --modes: the reduced shapes above W rad/s lose their inertia (follow the damping); 0: none")
      ->group(group);
  command->add_flag("--json", options.json, "machine-readable JSON on stdout");
}

void add_hb_options(CLI::App* command, HbOptions& options) {
  command->add_option("--harmonics", options.harmonics, "harmonics H (1..64); default from lambda, see README");
  command->add_option("--kinematics", options.kinematics, "exact|linear (default exact)");
  command->add_option("--geometric-stiffness", options.geometric_stiffness, "on|off (default: model file)");
  command->add_option("--stability", options.stability, "on|off: Floquet check (default on)");
  command->add_option("--max-memory-gb", options.max_memory_gb,
                      "refuse up front above this memory estimate (default 4)");
  command->add_option("--max-cpu", options.max_cpu, "refuse up front above this CPU estimate [s] (default 86400)");
  command->add_option("--floquet-steps", options.floquet_steps,
                      "initial Radau IIA steps per period for Floquet, doubled until max|mu| changes by <= 1e-6 "
                      "relative (default: resolve the lowest natural frequency)");
}

double parse_double(const std::string& option, const std::string& text) {
  const char* b = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(b, &end);
  if (text.empty() || end == b || *end != '\0' || std::isspace(static_cast<unsigned char>(text[0]))) {
    bad(option, "a number", text);
  }
  if (!std::isfinite(v)) bad(option, "a finite number", text);
  return v;
}

int parse_int(const std::string& option, const std::string& text) {
  const char* b = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(b, &end, 10);
  if (text.empty() || end == b || *end != '\0' || errno == ERANGE || v < -1000000000L || v > 1000000000L ||
      std::isspace(static_cast<unsigned char>(text[0]))) {
    bad(option, "an integer", text);
  }
  return static_cast<int>(v);
}

int parse_int_in(const std::string& option, const std::string& text, int lo, int hi) {
  const int v = parse_int(option, text);
  if (v < lo || v > hi) {
    throw InputError("option " + option + ": expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                     ", got " + text);
  }
  return v;
}

int parse_int_in(const std::string& option, const std::string& text, int lo, int hi, int fallback) {
  return text.empty() ? fallback : parse_int_in(option, text, lo, hi);
}

double parse_positive(const std::string& option, const std::string& text, double hi) {
  const double v = parse_double(option, text);
  if (!(v > 0 && v <= hi)) {
    throw InputError("option " + option + ": expected a number in (0, " + model::format_number(hi) + "], got " +
                     model::format_number(v));
  }
  return v;
}

double parse_limit(const std::string& option, const std::string& text, double fallback, double hi) {
  if (text.empty()) return fallback;
  const double v = parse_double(option, text);
  if (!(v > 0 && v <= hi)) {
    bad(option, "a number in (0, 1e" + std::to_string(static_cast<int>(std::lround(std::log10(hi)))) + "]", text);
  }
  return v;
}

std::pair<double, double> parse_damping(const std::string& text) {
  const std::vector<std::string> ab = split_list(text);
  if (ab.size() != 2) bad("--damping", "ALPHA,BETA", text);
  const double a = parse_double("--damping", ab[0]), b = parse_double("--damping", ab[1]);
  check_range("--damping (alpha)", model::Param::alpha, a);
  check_range("--damping (beta)", model::Param::beta, b);
  return {a, b};
}

fe::CorotationalElementKind parse_element(const std::string& text) {
  fe::CorotationalElementKind kind = fe::CorotationalElementKind::three_node_lobatto;
  if (!text.empty() && !fe::parse_element_kind(text, kind)) {
    throw InputError("option --element: expected 2-node or 3-node, got " + text);
  }
  return kind;
}

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t c = text.find(',', start);
    out.push_back(text.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return out;
}

void check_range(const std::string& option, model::Param p, double value) {
  const std::string e = model::range_error(p, value);
  if (!e.empty()) throw InputError("option " + option + ": " + e);
}

fe::BoundaryCondition parse_bc(const std::string& option, const std::string& text) {
  if (text == "slider") return fe::BoundaryCondition::slider;
  if (text == "pinned") return fe::BoundaryCondition::pinned;
  bad(option, "slider or pinned", text);
}

fe::MassModel parse_mass(const std::string& option, const std::string& text) {
  if (text == "consistent") return fe::MassModel::consistent;
  if (text == "lumped") return fe::MassModel::lumped;
  bad(option, "consistent or lumped", text);
}

bool parse_on_off(const std::string& option, const std::string& text) {
  if (text == "on") return true;
  if (text == "off") return false;
  bad(option, "on or off", text);
}

void refuse_directory(const std::string& option, const std::string& path) {
  struct stat st {};
  if (!path.empty() && ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw InputError("option " + option + ": '" + path + "' is a directory, expected a file path");
  }
}

void parse_fixed_step_options(const std::string& method, const std::string& accuracy, const std::string& steps_text,
                              const std::string& rho_text, int& steps, double& rho) {
  const bool fixed = simbody::is_fixed_step(method), alpha = method == simbody::kGeneralizedAlpha;
  if (fixed && !accuracy.empty()) {
    throw InputError("option --accuracy: not with " + method + " (it takes fixed steps: --steps), got " + accuracy);
  }
  if (!fixed && !steps_text.empty()) {
    throw InputError("option --steps: generalized-alpha's or radau's (--integrator generalized-alpha|radau), got " +
                     steps_text);
  }
  if (!alpha && !rho_text.empty()) {
    throw InputError("option --rho-inf: generalized-alpha's (--integrator generalized-alpha), got " + rho_text);
  }
  steps = parse_int_in("--steps", steps_text, 16, 10000000, method == simbody::kRadau ? simbody::kRadauSteps : steps);
  if (!rho_text.empty()) {
    rho = parse_double("--rho-inf", rho_text);
    if (!(rho >= 0 && rho <= 1)) throw InputError("option --rho-inf: expected a number in [0, 1], got " + rho_text);
  }
}

double cpu_now() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

model::MechanismSpec load_with_overrides(const CommonOptions& options, bool corotational) {
  model::MechanismSpec s = model::load_model(options.model);
  if (!corotational && s.has_corotational_loads()) {
    throw InputError(options.model +
                     ": its motor drive, <piston_load> or <gravity> are modelled by `flexcrank corotational` "
                     "only (the prescribed-frame mechanism, solved here, has none)");
  }
  if (!options.elements.empty()) {
    const int n = parse_int("--elements", options.elements);
    check_range("--elements", model::Param::elements, n);
    s.elements = n;
  }
  if (!options.lambda.empty()) s.r = parse_param("--lambda", options.lambda, model::Param::lambda) * s.L;
  if (!options.omega.empty()) s.Omega = parse_param("--omega", options.omega, model::Param::Omega);
  if (!options.damping.empty()) apply_damping(options.damping, s);
  if (!options.bc.empty()) s.bc = parse_bc("--bc", options.bc);
  if (!options.mass.empty()) s.mass = parse_mass("--mass", options.mass);
  if (!options.shear.empty()) s.shear_deformation = parse_on_off("--shear", options.shear);
  if (!options.modes.empty()) apply_modes(options.modes, s);
  if (!options.quasi_static.empty()) {
    s.quasi_static_above = parse_param("--quasi-static", options.quasi_static, model::Param::quasi_static);
  }
  model::validate(s, options.model + " (with options)");
  return s;
}

hb::SteadyStateOptions steady_options(const HbOptions& options, model::MechanismSpec& spec) {
  hb::SteadyStateOptions s;
  if (!options.harmonics.empty()) {
    const int H = parse_int("--harmonics", options.harmonics);
    check_range("--harmonics", model::Param::harmonics, H);
    s.harmonics = H;
  }
  if (!options.kinematics.empty()) {
    if (options.kinematics == "exact") {
      s.kinematics = mechanism::Kinematics::exact;
    } else if (options.kinematics == "linear") {
      s.kinematics = mechanism::Kinematics::linear;
    } else {
      bad("--kinematics", "exact or linear", options.kinematics);
    }
  }
  if (!options.geometric_stiffness.empty()) {
    spec.geometric_stiffness = parse_on_off("--geometric-stiffness", options.geometric_stiffness);
  }
  if (!options.stability.empty()) s.stability = parse_on_off("--stability", options.stability);
  if (!options.floquet_steps.empty()) {
    const int n = parse_int("--floquet-steps", options.floquet_steps);
    if (n < 4 || n > 100000) bad("--floquet-steps", "an integer in 4..100000", options.floquet_steps);
    s.floquet_steps = n;
  }
  return s;
}

void check_memory(const HbOptions& options, const model::MechanismSpec& spec, const hb::SteadyStateOptions& steady) {
  const double limit_gb = parse_limit("--max-memory-gb", options.max_memory_gb, 4, 1e6);
  const int N = model::equation_size(spec);
  const int H = steady.harmonics > 0 ? steady.harmonics : hb::default_harmonics(spec.lambda());
  const double gb =
      (model::model_memory_bytes(spec) + hb::estimate_memory_bytes(N, spec.modes == 0, H, steady.kinematics)) / 1e9;
  if (gb > limit_gb) {
    throw InputError("options --elements " + std::to_string(spec.elements) + " --harmonics " + std::to_string(H) +
                     ": harmonic balance needs an estimated " + model::format_number(std::round(gb * 10) / 10) +
                     " GB (limit " + model::format_number(limit_gb) + " GB; raise it with --max-memory-gb)");
  }
}

void check_cpu_estimate(const std::string& max_cpu_text, const std::string& what, double estimate_s) {
  const double limit = parse_limit("--max-cpu", max_cpu_text, 86400, 1e9);
  if (estimate_s > limit) {
    std::ostringstream os;
    os.precision(2);
    os << what << ": an estimated " << estimate_s << " s of CPU (limit " << model::format_number(limit)
       << " s; raise it with --max-cpu)";
    throw InputError(os.str());
  }
}

void refuse_single_omega(const CommonOptions& options, const char* what) {
  if (!options.omega.empty()) {
    throw InputError(std::string("option --omega conflicts with --omega-min/--omega-max: a ") + what +
                     " sets the crank speeds");
  }
}

SpeedGrid parse_speed_grid(const std::string& omega_min, const std::string& omega_max, const std::string& points,
                           int max_points) {
  SpeedGrid g;
  g.lowest = parse_param("--omega-min", omega_min, model::Param::Omega);
  g.highest = parse_param("--omega-max", omega_max, model::Param::Omega);
  if (!(g.highest > g.lowest)) {
    throw InputError("option --omega-max: expected a value > --omega-min = " + model::format_number(g.lowest) +
                     ", got " + model::format_number(g.highest));
  }
  g.points = parse_int_in("--points", points, 2, max_points);
  for (int i = 0; i < g.points; ++i) {
    g.omegas.push_back(g.lowest * std::pow(g.highest / g.lowest, double(i) / (g.points - 1)));
  }
  return g;
}

std::vector<double> parse_lambdas(const std::string& text, const model::MechanismSpec& base) {
  if (text.empty()) return {base.lambda()};
  std::vector<double> lambdas;
  for (const std::string& t : split_list(text)) lambdas.push_back(parse_param("--lambda", t, model::Param::lambda));
  return lambdas;
}

}  // namespace flexcrank::cli
