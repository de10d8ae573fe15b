#pragma once
/// @file
/// The mechanism as a plain struct: what a model file says, after defaults.
/// Nothing here depends on urdfdom or TinyXML.

#include <stdexcept>
#include <string>
#include <vector>

#include "flexcrank/fe/rod_mesh.h"
#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::model {

/// Bad input (model file, option, impossible parameter). The message is one
/// line naming the file/element/option and the offending value.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Every parameter of the seed's mechanism, SI units (docs/model.md).
struct MechanismSpec {
  std::string source;  ///< where it came from (file path), for messages
  // Rod (<flexible> in the rod link).
  double L = 0;      ///< rod length [m]
  int elements = 4;  ///< finite elements
  double E = 0;      ///< Young's modulus [Pa]
  double nu = 0.3;   ///< Poisson's ratio
  double kappa = 0.85;
  double rho = 0;             ///< density [kg/m^3]
  double A = 0;               ///< area [m^2]
  double I = 0;               ///< second moment of area [m^4]
  double rayleigh_alpha = 0;  ///< Rayleigh mass factor [1/s]
  double rayleigh_beta = 0;   ///< Rayleigh stiffness factor [s]
  bool geometric_stiffness = false;
  /// false: the Euler-Bernoulli limit (fe::BeamSection::without_shear).
  bool shear_deformation = true;
  fe::MassModel mass = fe::MassModel::consistent;
  /// Modal reduction: fixed-interface modes kept (0: none; at most
  /// 3 elements - 1; PeriodicModelOptions::modes).
  int modes = 0;
  /// Quasi-static shapes above this frequency [rad/s] (docs/model.md
  /// "Quasi-static shapes"); 0: none. Needs modes > 0 and damping.
  double quasi_static_above = 0;
  /// The small-strain bound of the linear material law (not a yield
  /// point): a corotational answer whose peak strain |N| / (E A) +
  /// |M| c / (E I) exceeds it is flagged outside the model.
  double strain_limit = 1e-2;
  // Crank, drive, slider, closure.
  double r = 0;            ///< crank length [m]
  double Omega = 0;        ///< crank speed [rad/s]
  double slider_mass = 0;  ///< M4 [kg]
  fe::BoundaryCondition bc = fe::BoundaryCondition::slider;

  // Loads and drive beyond docs/model.md, for the corotational mechanism only
  // (flexcrank corotational; README "Model file").
  struct Motor {
    bool torque_driven = false;   ///< torque-driven crank (else prescribed speed)
    double stall_torque = 0;      ///< T_stall [N m]: T(w) = T_stall (1 - w / w_free)
    double free_speed = 0;        ///< w_free [rad/s]
    double flywheel_inertia = 0;  ///< J [kg m^2]
  } motor;
  struct PistonLoad {
    /// Periodic table: crank angles [rad] in [0, 2 pi), ascending (the model
    /// file gives degrees), and forces [N] (towards the crank > 0).
    std::vector<double> gas_theta, gas_force;
    double friction = 0;           ///< Coulomb mu
    double friction_speed = 1e-3;  ///< [m/s] tanh regularisation
  } piston;
  bool gravity = false;
  double g = 9.80665;  ///< [m/s^2] along -Y

  double lambda() const { return r / L; }
  /// A motor drive, a piston load or gravity: what the prescribed-frame mechanism
  /// (and so hb and simulate) does not have.
  bool has_corotational_loads() const {
    return motor.torque_driven || !piston.gas_force.empty() || piston.friction > 0 || gravity;
  }
};

/// What a slider-crank file (MechanismSpec) says that the corotational
/// slider-crank does not model, one clause each: its modal reduction;
/// empty: nothing.
std::vector<std::string> ignored_by_corotational(const MechanismSpec& s);

/// A parameter with a valid range in docs/model.md.
enum class Param {
  L,
  r,
  E,
  rho,
  A,
  I,
  nu,
  kappa,
  lambda,
  elements,
  harmonics,
  Omega,
  alpha,
  beta,
  slider_mass,
  modes,
  quasi_static,
  strain_limit
};

/// "" if value is in the valid range of p, else "expected <range>, got <value>".
std::string range_error(Param p, double value);

/// Checks every parameter of the spec; @throws InputError naming `where`
/// (e.g. the file) and the parameter.
void validate(const MechanismSpec& spec, const std::string& where);

/// Number formatting used in every message: shortest round-trip form.
std::string format_number(double value);
/// `digits` significant digits, as an ostream prints them (charts, tables).
std::string format_significant(double value, int digits);

/// Number of coordinates of the spec's equations, without building them,
/// for cost estimates: without modal reduction exactly PeriodicModel::size(),
/// the independent dofs 3 (n + 1) less u_1, v_1 and v_B (slider) or u_B, v_B
/// (pinned); with it a lower bound, the kept modes (+1 for the slider end):
/// the load statics the reduction adds depend on the rank of the loads and
/// are known only once the model is built.
int equation_size(const MechanismSpec& spec);

/// Upper bound of the memory [bytes] of the spec's PeriodicModel: its terms
/// are dense matrices over the independent dofs (at most 40 of them, with
/// the full-space matrices and a modal basis), 40 N^2 doubles for N =
/// 3 (n + 1) nodal dofs; n = 1000 measured 2.7 GB. For refusing impossible
/// requests up front.
double model_memory_bytes(const MechanismSpec& spec);

/// The engine objects for a spec.
fe::BeamSection make_section(const MechanismSpec& spec);
mechanism::PeriodicModel make_periodic_model(const MechanismSpec& spec);

}  // namespace flexcrank::model
