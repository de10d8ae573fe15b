#include "cli_common.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>

#include "flexcrank/model/model_loader.h"

namespace flexcrank::cli {

using model::InputError;

namespace {
[[noreturn]] void bad(const std::string& option, const std::string& expected, const std::string& got) {
  const std::string shown = got.size() <= 40 ? got : got.substr(0, 40) + "...";
  throw InputError("option " + option + ": expected " + expected + ", got '" + shown + "'");
}
}  // namespace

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

fe::BoundaryCondition parse_bc(const std::string& option, const std::string& t) {
  if (t == "slider") return fe::BoundaryCondition::slider;
  if (t == "pinned") return fe::BoundaryCondition::pinned;
  bad(option, "slider or pinned", t);
}

fe::MassModel parse_mass(const std::string& option, const std::string& t) {
  if (t == "consistent") return fe::MassModel::consistent;
  if (t == "lumped") return fe::MassModel::lumped;
  bad(option, "consistent or lumped", t);
}

bool parse_on_off(const std::string& option, const std::string& t) {
  if (t == "on") return true;
  if (t == "off") return false;
  bad(option, "on or off", t);
}

double parse_limit(const std::string& option, const std::string& text, double fallback, double hi) {
  if (text.empty()) return fallback;
  const double v = parse_double(option, text);
  if (!(v > 0 && v <= hi)) {
    bad(option, "a number in (0, 1e" + std::to_string(static_cast<int>(std::lround(std::log10(hi)))) + "]", text);
  }
  return v;
}

double cpu_now() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

model::MechanismSpec load_with_overrides(const CommonOptions& o, bool corotational) {
  model::MechanismSpec s = model::load_model(o.model);
  if (!corotational && s.has_corotational_loads()) {
    throw InputError(o.model +
                     ": its motor drive, <piston_load> or <gravity> are modelled by `flexcrank corotational` "
                     "only (MODEL.md's mechanism, solved here, has none)");
  }
  if (!o.elements.empty()) {
    const int n = parse_int("--elements", o.elements);
    check_range("--elements", model::Param::elements, n);
    s.elements = n;
  }
  if (!o.lambda.empty()) {
    const double l = parse_double("--lambda", o.lambda);
    check_range("--lambda", model::Param::lambda, l);
    s.r = l * s.L;
  }
  if (!o.omega.empty()) {
    const double w = parse_double("--omega", o.omega);
    check_range("--omega", model::Param::Omega, w);
    s.Omega = w;
  }
  if (!o.damping.empty()) {
    const std::vector<std::string> ab = split_list(o.damping);
    if (ab.size() != 2) bad("--damping", "ALPHA,BETA", o.damping);
    const double a = parse_double("--damping", ab[0]), b = parse_double("--damping", ab[1]);
    check_range("--damping (alpha)", model::Param::alpha, a);
    check_range("--damping (beta)", model::Param::beta, b);
    s.alpha = a;
    s.beta = b;
  }
  if (!o.bc.empty()) s.bc = parse_bc("--bc", o.bc);
  if (!o.mass.empty()) s.mass = parse_mass("--mass", o.mass);
  if (!o.modes.empty()) {
    const int k = parse_int("--modes", o.modes);
    const int interior = 3 * s.elements - 1;
    if (k < 0 || k > interior) {
      throw InputError("option --modes: expected an integer in 0.." + std::to_string(interior) + " for " +
                       std::to_string(s.elements) + " elements, got " + std::to_string(k));
    }
    s.modes = k;
  }
  if (!o.quasi_static.empty()) {
    const double w = parse_double("--quasi-static", o.quasi_static);
    check_range("--quasi-static", model::Param::quasi_static, w);
    s.quasi_static_above = w;
  }
  model::validate(s, o.model + " (with options)");
  return s;
}

hb::SteadyStateOptions steady_options(const HbOptions& o, model::MechanismSpec& spec) {
  hb::SteadyStateOptions s;
  if (!o.harmonics.empty()) {
    const int H = parse_int("--harmonics", o.harmonics);
    check_range("--harmonics", model::Param::harmonics, H);
    s.harmonics = H;
  }
  if (!o.kinematics.empty()) {
    if (o.kinematics == "exact")
      s.kinematics = mechanism::Kinematics::exact;
    else if (o.kinematics == "linear")
      s.kinematics = mechanism::Kinematics::linear;
    else
      bad("--kinematics", "exact or linear", o.kinematics);
  }
  if (!o.geometric_stiffness.empty()) {
    spec.geometric_stiffness = parse_on_off("--geometric-stiffness", o.geometric_stiffness);
  }
  if (!o.stability.empty()) s.stability = parse_on_off("--stability", o.stability);
  if (!o.floquet_steps.empty()) {
    const int n = parse_int("--floquet-steps", o.floquet_steps);
    if (n < 4 || n > 100000) bad("--floquet-steps", "an integer in 4..100000", o.floquet_steps);
    s.floquet_steps = n;
  }
  return s;
}

void check_memory(const HbOptions& o, const model::MechanismSpec& spec, const hb::SteadyStateOptions& so) {
  const double limit_gb = parse_limit("--max-memory-gb", o.max_memory_gb, 4, 1e6);
  const int N = independent_dofs(spec);
  const int H = so.harmonics > 0 ? so.harmonics : hb::default_harmonics(spec.lambda());
  const double gb = hb::estimate_memory_bytes(N, H, so.kinematics) / 1e9;
  if (gb > limit_gb) {
    throw InputError("options --elements " + std::to_string(spec.elements) + " --harmonics " + std::to_string(H) +
                     ": harmonic balance needs an estimated " + model::format_number(std::round(gb * 10) / 10) +
                     " GB (limit " + model::format_number(limit_gb) + " GB; raise it with --max-memory-gb)");
  }
}

int independent_dofs(const model::MechanismSpec& spec) {
  const bool slider = spec.bc == fe::BoundaryCondition::slider;
  if (spec.modes > 0) return spec.modes + (slider ? 1 : 0);
  // 3 (n+1) nodal dofs less u_1, v_1 and v_B (slider) or u_B, v_B (pinned).
  return 3 * (spec.elements + 1) - (spec.bc == fe::BoundaryCondition::slider ? 3 : 4);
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

Json model_json(const model::MechanismSpec& s) {
  const fe::BeamSection section = model::make_section(s);
  Json j;
  j["source"] = s.source;
  j["rod_length_m"] = s.L;
  j["crank_length_m"] = s.r;
  j["lambda"] = s.lambda();
  j["omega_rad_s"] = s.Omega;
  j["youngs_modulus_pa"] = s.E;
  j["poisson_ratio"] = s.nu;
  j["shear_modulus_pa"] = section.G();
  j["shear_coefficient"] = s.kappa;
  j["density_kg_m3"] = s.rho;
  j["area_m2"] = s.A;
  j["second_moment_m4"] = s.I;
  j["elements"] = s.elements;
  j["modes"] = s.modes;
  j["quasi_static_above_rad_s"] = s.quasi_static_above;
  j["rayleigh_alpha_1_s"] = s.alpha;
  j["rayleigh_beta_s"] = s.beta;
  j["slider_mass_kg"] = s.slider_mass;
  j["boundary"] = fe::to_string(s.bc);
  j["mass_model"] = fe::to_string(s.mass);
  j["geometric_stiffness"] = s.geometric_stiffness;
  return j;
}

Json solution_json(const hb::PeriodicSolution& s) {
  Json rows = Json::array(), values = Json::array();
  for (int r = 0; r < s.coefficients.rows(); ++r) {
    rows.push_back(r == 0 ? std::string("c0") : std::string(r % 2 ? "a" : "b") + std::to_string((r + 1) / 2));
    Json row = Json::array();
    for (int c = 0; c < s.coefficients.cols(); ++c) row.push_back(s.coefficients(r, c));
    values.push_back(row);
  }
  return Json{{"rows", rows}, {"values", values}};
}

Json amplitude_json(const hb::PeriodicSolution& s) {
  const Eigen::VectorXd a = s.amplitude();
  Json j;
  for (int i = 0; i < s.size(); ++i) j[s.names[static_cast<size_t>(i)]] = a(i);
  return j;
}

void add_steady_state_json(Json& j, const hb::PeriodicSolution& x, const hb::PeriodicSolution& derived) {
  j["dofs"] = x.names;
  j["coefficients"] = solution_json(x);
  j["amplitude"] = amplitude_json(x);
  j["derived"] =
      Json{{"dofs", derived.names}, {"coefficients", solution_json(derived)}, {"amplitude", amplitude_json(derived)}};
}

void require_ok(const hb::SteadyState& s) {
  const std::string w = model::format_number(s.Omega);
  switch (s.hb.status) {
    case hb::HbStatus::ok:
      break;
    case hb::HbStatus::singular:
      throw NumericalFailure("harmonic-balance system is singular at Omega = " + w + " rad/s (reciprocal condition " +
                             model::format_number(s.hb.rcond) + "): an undamped resonance");
    case hb::HbStatus::non_finite:
      throw NumericalFailure("harmonic balance produced NaN or Inf at Omega = " + w + " rad/s");
  }
  if (!s.derived.coefficients.allFinite()) {
    throw NumericalFailure("derived outputs are NaN or Inf at Omega = " + w + " rad/s");
  }
  if (s.has_floquet && !std::isfinite(s.floquet.max_multiplier)) {
    throw NumericalFailure("Floquet multipliers are NaN or Inf at Omega = " + w + " rad/s");
  }
}

void warn_if_unstable(const hb::SteadyState& s) {
  if (s.has_floquet && !s.floquet.stable) {
    std::cerr << "flexcrank: warning: the periodic steady state at Omega = " << model::format_number(s.Omega)
              << " rad/s is unstable (largest Floquet multiplier " << model::format_number(s.floquet.max_multiplier)
              << " > 1)\n";
  }
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError("cannot write " + path + ": " + std::strerror(errno));
  const bool ok =
      std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InputError("cannot write " + path + ": " + why);
  }
}

void ensure_output_dir(const std::string& option, const std::string& dir) {
  if (dir.empty()) throw InputError("option " + option + ": expected a directory, got ''");
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) {
      throw InputError("option " + option + ": '" + dir + "' exists and is not a directory");
    }
  } else {
    // mkdir -p
    std::string partial;
    for (size_t i = 0; i <= dir.size(); ++i) {
      if (i == dir.size() || (dir[i] == '/' && i > 0)) {
        partial = dir.substr(0, i);
        if (::stat(partial.c_str(), &st) != 0 && ::mkdir(partial.c_str(), 0777) != 0) {
          throw InputError("option " + option + ": cannot create '" + partial + "': " + std::strerror(errno));
        }
      }
    }
  }
  // Probe by creating a file: permission bits do not stop root, but a
  // read-only or virtual file system (/sys, /proc) still does.
  std::string probe = dir + "/.flexcrank-probe-XXXXXX";
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) throw InputError("option " + option + ": directory '" + dir + "' is not writable");
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace flexcrank::cli
