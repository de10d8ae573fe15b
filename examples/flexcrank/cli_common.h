#pragma once
// Shared by the flexcrank subcommands: option values, model overrides,
// errors with exit codes, atomic output files.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::cli {

using Json = nlohmann::ordered_json;

/// Exit statuses (README "Exit status").
enum Exit : int { kOk = 0, kBadInput = 2, kNumericalFailure = 3 };

/// A numerical failure: reported in one line, exit status 3.
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Raw option text as given on the command line (empty: not given).
struct CommonOptions {
  std::string model;
  std::string elements, lambda, omega, damping, bc, mass, modes, quasi_static;
  bool json = false;
};
struct HbOptions {
  std::string harmonics, kinematics, geometric_stiffness, stability, floquet_steps;
  std::string max_memory_gb, max_cpu;
  std::string target_error;  ///< hb only
};

// Strict parsing of option values; every failure throws model::InputError
// "option --name: expected ..., got '...'".
double parse_double(const std::string& option, const std::string& text);
int parse_int(const std::string& option, const std::string& text);
std::vector<std::string> split_list(const std::string& text);
void check_range(const std::string& option, model::Param p, double value);
fe::BoundaryCondition parse_bc(const std::string& option, const std::string& text);
fe::MassModel parse_mass(const std::string& option, const std::string& text);
bool parse_on_off(const std::string& option, const std::string& text);
/// A resource limit (--max-cpu, --max-memory-gb): `fallback` when text is
/// empty, else a number in (0, hi], hi a power of ten.
double parse_limit(const std::string& option, const std::string& text, double fallback, double hi);
/// Process CPU time [s].
double cpu_now();

/// Loads the model and applies the common overrides. Unless `corotational`,
/// refuses a model with a motor drive, piston load or gravity (MODEL.md's
/// mechanism, which hb and simulate solve, has none).
model::MechanismSpec load_with_overrides(const CommonOptions& o, bool corotational = false);
/// Steady-state options from the hb flags (model values as defaults).
hb::SteadyStateOptions steady_options(const HbOptions& o, model::MechanismSpec& spec);

/// Refuses (InputError) a harmonic-balance size whose memory estimate
/// exceeds --max-memory-gb (default 4), before anything is allocated.
void check_memory(const HbOptions& o, const model::MechanismSpec& spec, const hb::SteadyStateOptions& so);
/// Refuses up front (InputError naming `what`) when the CPU estimate [s]
/// exceeds --max-cpu (max_cpu_text; default one day).
void check_cpu_estimate(const std::string& max_cpu_text, const std::string& what, double estimate_s);
/// Coordinates of the spec's equations: the independent dofs of its mesh and
/// end condition, or with modal reduction the kept modes (+1 slider end).
int independent_dofs(const model::MechanismSpec& spec);

/// Every resolved model parameter, SI.
Json model_json(const model::MechanismSpec& s);
Json solution_json(const hb::PeriodicSolution& s);  // {"rows", "values"}
Json amplitude_json(const hb::PeriodicSolution& s);
/// The keys dofs, coefficients, amplitude and derived of a steady state.
void add_steady_state_json(Json& j, const hb::PeriodicSolution& x, const hb::PeriodicSolution& derived);

/// Throws NumericalFailure unless the steady state is usable.
void require_ok(const hb::SteadyState& s);
/// One-line warning on stderr for an unstable steady state.
void warn_if_unstable(const hb::SteadyState& s);

/// Writes text to path atomically (temporary file in the same directory,
/// then rename): a failure leaves no partial file and keeps an old one.
void write_file_atomic(const std::string& path, const std::string& text);
/// Creates dir (and parents) if missing. @throws model::InputError if it is
/// a file or cannot be created or written.
void ensure_output_dir(const std::string& option, const std::string& dir);

}  // namespace flexcrank::cli
