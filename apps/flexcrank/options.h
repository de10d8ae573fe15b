#pragma once
// Command-line options: their raw text, strict parsing of values, and the
// model with the options every subcommand shares applied. Every failure throws
// model::InputError "option --name: expected ..., got ...".

#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "flexcrank/fe/corotational_element.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::cli {

/// Raw option text as given on the command line (empty: not given).
struct CommonOptions {
  std::string model;
  std::string elements, lambda, omega, damping, bc, mass, modes, quasi_static, shear;
  bool json = false;
};
/// The harmonic-balance options of hb and sweep.
struct HbOptions {
  std::string harmonics, kinematics, geometric_stiffness, stability, floquet_steps;
  std::string max_memory_gb, max_cpu;
  std::string target_error;
};

/// Which of the common options a subcommand honours: all of them
/// (the prescribed-frame mechanism at speed), the corotational mechanism's
/// (no --bc, --mass, --modes, --quasi-static: hidden from the help and
/// refused with their reason by the subcommand), the rod at rest's (no
/// --omega, --lambda, --damping: not offered), or a study that varies the
/// mass model and the reduction itself (workprecision: no --mass, --modes,
/// --quasi-static).
enum class CommonSet { prescribed_frame, corotational, rod_at_rest, method_study };

/// The model file and the options every subcommand takes (list_options:
/// --lambda and --bc are lists, added by the subcommand).
void add_common_options(CLI::App* command, CommonOptions& options, bool list_options,
                        CommonSet set = CommonSet::prescribed_frame);
/// The harmonic-balance options (not --target-error: its help text differs).
void add_hb_options(CLI::App* command, HbOptions& options);

// Values.
double parse_double(const std::string& option, const std::string& text);
int parse_int(const std::string& option, const std::string& text);
/// An integer in lo..hi ("expected an integer in lo..hi, got TEXT").
int parse_int_in(const std::string& option, const std::string& text, int lo, int hi);
/// The same, `fallback` when text is empty.
int parse_int_in(const std::string& option, const std::string& text, int lo, int hi, int fallback);
/// A number in (0, hi] ("expected a number in (0, hi], got VALUE").
double parse_positive(const std::string& option, const std::string& text, double hi);
/// A resource limit (--max-cpu, --max-memory-gb): `fallback` when text is
/// empty, else a number in (0, hi], hi a power of ten.
double parse_limit(const std::string& option, const std::string& text, double fallback, double hi);
std::vector<std::string> split_list(const std::string& text);
/// The parts with `separator` between them.
std::string join(const std::vector<std::string>& parts, const std::string& separator);
void check_range(const std::string& option, model::Param p, double value);
fe::BoundaryCondition parse_bc(const std::string& option, const std::string& text);
/// --element: 2-node or 3-node (fe::parse_element_kind); the 3-node element
/// when text is empty.
fe::CorotationalElementKind parse_element(const std::string& text);
/// --damping ALPHA,BETA (Rayleigh, each in its range): (alpha, beta).
std::pair<double, double> parse_damping(const std::string& text);
fe::MassModel parse_mass(const std::string& option, const std::string& text);
bool parse_on_off(const std::string& option, const std::string& text);
/// Refuses an output file path that names a directory.
void refuse_directory(const std::string& option, const std::string& path);

/// The fixed-step methods' --steps (16..1e7, steps a period; radau's
/// default simbody::kRadauSteps, generalized-alpha's `steps` unchanged) and
/// generalized-alpha's --rho-inf ([0, 1]) into steps and rho when `method`
/// names one of them (simbody::is_fixed_step), which refuses --accuracy
/// (CPodes'); another method refuses them.
void parse_fixed_step_options(const std::string& method, const std::string& accuracy, const std::string& steps_text,
                              const std::string& rho_text, int& steps, double& rho);

/// Process CPU time [s].
double cpu_now();

/// Loads the model and applies the common overrides. Unless `corotational`,
/// refuses a model with a motor drive, piston load or gravity (the
/// prescribed-frame mechanism of docs/model.md, which hb and simulate solve,
/// has none).
model::MechanismSpec load_with_overrides(const CommonOptions& options, bool corotational = false);
/// Steady-state options from the hb flags (model values as defaults).
hb::SteadyStateOptions steady_options(const HbOptions& options, model::MechanismSpec& spec);

/// Refuses (InputError) a harmonic-balance size whose memory estimate
/// exceeds --max-memory-gb (default 4), before anything is allocated.
void check_memory(const HbOptions& options, const model::MechanismSpec& spec, const hb::SteadyStateOptions& steady);
/// Refuses up front (InputError naming `what`) when the CPU estimate [s]
/// exceeds --max-cpu (max_cpu_text; default one day).
void check_cpu_estimate(const std::string& max_cpu_text, const std::string& what, double estimate_s);

/// --omega conflicts with the --omega-min/--omega-max of sweep and stability.
void refuse_single_omega(const CommonOptions& options, const char* what);

/// Log-spaced crank speeds from --omega-min, --omega-max and --points (2 ..
/// max_points), shared by sweep and stability.
struct SpeedGrid {
  double lowest = 0, highest = 0;
  int points = 0;
  std::vector<double> omegas;
};
SpeedGrid parse_speed_grid(const std::string& omega_min, const std::string& omega_max, const std::string& points,
                           int max_points);
/// The --lambda list (default: the model's own lambda).
std::vector<double> parse_lambdas(const std::string& text, const model::MechanismSpec& base);

}  // namespace flexcrank::cli
