#include "flexcrank/fe/beam_section.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace flexcrank::fe {
namespace {

void require(bool ok, const char* name, double value, const char* range) {
  if (ok) return;
  std::ostringstream os;
  os.precision(17);
  os << "beam section: " << name << " must be " << range << ", got " << value;
  throw std::invalid_argument(os.str());
}

}  // namespace

BeamSection::BeamSection(double E, double nu, double kappa, double rho, double A, double I)
    : E_(E), nu_(nu), kappa_(kappa), rho_(rho), A_(A), I_(I), G_(E / (2.0 * (1.0 + nu))) {
  require(std::isfinite(E) && E > 0, "E", E, "finite and > 0");
  require(std::isfinite(nu) && nu >= 0 && nu < 0.5, "nu", nu, "in [0, 0.5)");
  require(std::isfinite(kappa) && kappa > 0 && kappa <= 1, "kappa", kappa, "in (0, 1]");
  require(std::isfinite(rho) && rho > 0, "rho", rho, "finite and > 0");
  require(std::isfinite(A) && A > 0, "A", A, "finite and > 0");
  require(std::isfinite(I) && I > 0, "I", I, "finite and > 0");
}

double BeamSection::kGA() const {
  return shear_ ? kappa_ * G_ * A_ : std::numeric_limits<double>::infinity();
}

BeamSection BeamSection::without_shear() const {
  BeamSection s = *this;
  s.shear_ = false;
  return s;
}

}  // namespace flexcrank::fe
