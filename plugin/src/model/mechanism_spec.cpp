#include "flexcrank/model/mechanism_spec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace flexcrank::model {

std::string format_significant(double value, int digits) {
  std::ostringstream os;
  os.precision(digits);
  os << value;
  return os.str();
}

std::string format_number(double value) {
  // Shortest %g form that reads back exactly; plain notation (no exponent)
  // for magnitudes in [1e-4, 1e16), where it is as short and easier to read.
  char buf[64];
  int prec = 1;
  for (; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  const double a = std::abs(value);
  if (std::strchr(buf, 'e') && a >= 1e-4 && a < 1e16) {
    const int exponent = static_cast<int>(std::floor(std::log10(a)));
    char plain[64];
    std::snprintf(plain, sizeof plain, "%.*f", std::max(0, prec - 1 - exponent), value);
    if (std::strtod(plain, nullptr) == value) return plain;
  }
  return buf;
}

std::string range_error(Param p, double v) {
  const char* range = nullptr;
  bool ok = std::isfinite(v);
  switch (p) {
    case Param::L:
    case Param::r:
    case Param::E:
    case Param::rho:
    case Param::A:
    case Param::I:
      range = "a finite number in [1e-12, 1e15]";
      ok = ok && v >= 1e-12 && v <= 1e15;
      break;
    case Param::nu:
      range = "in [0, 0.5)";
      ok = ok && v >= 0 && v < 0.5;
      break;
    case Param::kappa:
      range = "in (0, 1]";
      ok = ok && v > 0 && v <= 1;
      break;
    case Param::lambda:
      range = "lambda = r / L in (0, 0.95]";
      ok = ok && v > 0 && v <= 0.95;
      break;
    case Param::elements:
      range = "an integer in 1..1000";
      ok = ok && v >= 1 && v <= 1000 && v == std::floor(v);
      break;
    case Param::harmonics:
      range = "an integer in 1..64";
      ok = ok && v >= 1 && v <= 64 && v == std::floor(v);
      break;
    case Param::modes:
      range = "an integer in 0..2999";
      ok = ok && v >= 0 && v <= 2999 && v == std::floor(v);
      break;
    case Param::quasi_static:
      range = "0 (none) or in (0, 1e9] rad/s";
      ok = ok && v >= 0 && v <= 1e9;
      break;
    case Param::strain_limit:
      range = "in (0, 1]";
      ok = ok && v > 0 && v <= 1;
      break;
    case Param::Omega:
      range = "in (0, 1e6] rad/s";
      ok = ok && v > 0 && v <= 1e6;
      break;
    // Upper bounds far above any physical value that keep the arithmetic
    // finite (beta K Omega with the largest stiffness the other ranges allow
    // stays below 1e80).
    case Param::alpha:
      range = "in [0, 1e9] 1/s";
      ok = ok && v >= 0 && v <= 1e9;
      break;
    case Param::beta:
      range = "in [0, 1e3] s";
      ok = ok && v >= 0 && v <= 1e3;
      break;
    case Param::slider_mass:
      range = "in [0, 1e15] kg";
      ok = ok && v >= 0 && v <= 1e15;
      break;
  }
  if (ok) return "";
  return std::string("expected ") + range + ", got " + format_number(v);
}

void validate(const MechanismSpec& s, const std::string& where) {
  struct Item {
    Param p;
    const char* name;
    double v;
  };
  const Item items[] = {
      {Param::L, "rod length", s.L},
      {Param::r, "crank length", s.r},
      {Param::E, "youngs_modulus", s.E},
      {Param::rho, "density", s.rho},
      {Param::A, "area", s.A},
      {Param::I, "second_moment", s.I},
      {Param::nu, "poisson_ratio", s.nu},
      {Param::kappa, "shear_coefficient", s.kappa},
      {Param::elements, "elements", double(s.elements)},
      {Param::Omega, "drive speed", s.Omega},
      {Param::alpha, "rayleigh_alpha", s.rayleigh_alpha},
      {Param::beta, "rayleigh_beta", s.rayleigh_beta},
      {Param::slider_mass, "slider mass", s.slider_mass},
      {Param::lambda, "crank/rod ratio", s.r / s.L},
      {Param::strain_limit, "strain_limit", s.strain_limit},
  };
  for (const Item& it : items) {
    const std::string e = range_error(it.p, it.v);
    if (!e.empty()) throw InputError(where + ": " + it.name + ": " + e);
  }
  // Every mesh has 3 n - 1 interior dofs (slider: 3 n independent minus
  // u_B; pinned: 3 n - 1), the most fixed-interface modes it has.
  const int interior = 3 * s.elements - 1;
  if (!range_error(Param::modes, s.modes).empty() || s.modes > interior) {
    throw InputError(where + ": modes: expected an integer in 0.." + std::to_string(interior) + " for " +
                     std::to_string(s.elements) + " elements, got " + std::to_string(s.modes));
  }
  const std::string qs = range_error(Param::quasi_static, s.quasi_static_above);
  if (!qs.empty()) throw InputError(where + ": quasi_static_above: " + qs);
  if (s.quasi_static_above > 0 && s.modes == 0) {
    throw InputError(where + ": quasi_static_above: needs modal reduction (modes > 0), got " +
                     format_number(s.quasi_static_above) + " with modes 0");
  }
  if (s.quasi_static_above > 0 && !(s.rayleigh_alpha > 0 || s.rayleigh_beta > 0)) {
    throw InputError(where + ": quasi_static_above: needs Rayleigh damping (the shapes follow it), got " +
                     format_number(s.quasi_static_above) + " with rayleigh_alpha = rayleigh_beta = 0");
  }
}

fe::BeamSection make_section(const MechanismSpec& s) {
  const fe::BeamSection section(s.E, s.nu, s.kappa, s.rho, s.A, s.I);
  return s.shear_deformation ? section : section.without_shear();
}

int equation_size(const MechanismSpec& spec) {
  const bool slider = spec.bc == fe::BoundaryCondition::slider;
  if (spec.modes > 0) return spec.modes + (slider ? 1 : 0);
  return 3 * (spec.elements + 1) - (slider ? 3 : 4);
}

double model_memory_bytes(const MechanismSpec& spec) {
  const double N = 3.0 * (spec.elements + 1);
  return 40 * N * N * 8;
}

mechanism::PeriodicModel make_periodic_model(const MechanismSpec& s) {
  mechanism::PeriodicModelOptions o;
  o.mass = s.mass;
  o.bc = s.bc;
  o.geometric_stiffness = s.geometric_stiffness;
  o.rayleigh_alpha = s.rayleigh_alpha;
  o.rayleigh_beta = s.rayleigh_beta;
  o.slider_mass = s.slider_mass;
  o.modes = s.modes;
  o.quasi_static_above = s.quasi_static_above;
  return mechanism::PeriodicModel(fe::RodMesh(make_section(s), s.L, s.elements),
                                  mechanism::SliderCrankKinematics(s.r, s.L), o);
}

std::vector<std::string> ignored_by_corotational(const MechanismSpec& s) {
  std::vector<std::string> ignored;
  if (s.modes > 0) ignored.emplace_back("modes and quasi_static_above (the corotational beam is not reduced)");
  return ignored;
}

}  // namespace flexcrank::model
