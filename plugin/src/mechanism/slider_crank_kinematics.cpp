#include "flexcrank/mechanism/slider_crank_kinematics.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flexcrank::mechanism {

SliderCrankKinematics::SliderCrankKinematics(double r, double L) : r_(r), L_(L) {
  std::ostringstream os;
  os.precision(17);
  if (!(std::isfinite(L) && L > 0)) {
    os << "slider-crank: rod length L must be finite and > 0, got " << L;
  } else if (!(std::isfinite(r) && r > 0 && r < L)) {
    os << "slider-crank: crank length r must satisfy 0 < r < L = " << L << ", got " << r;
  } else {
    return;
  }
  throw std::invalid_argument(os.str());
}

RigidMotion SliderCrankKinematics::exact(double theta) const {
  const double lam = lambda();
  const double st = std::sin(theta), ct = std::cos(theta);
  RigidMotion m;
  m.theta = theta;
  const double sp = lam * st;
  const double cp = std::sqrt(1.0 - sp * sp);
  m.phi = std::asin(sp);
  // cos(phi) phi' = lambda cos(theta); differentiate once more.
  m.phi1 = lam * ct / cp;
  m.phi2 = (sp * m.phi1 * m.phi1 - lam * st) / cp;
  m.tau = sp / cp;
  const double sec2 = 1.0 / (cp * cp);
  m.tau1 = m.phi1 * sec2;
  m.tau2 = (m.phi2 + 2.0 * m.tau * m.phi1 * m.phi1) * sec2;
  // A = r (cos theta, sin theta): a_A = -r (cos theta, sin theta) (Omega = 1);
  // e_i = (cos phi, -sin phi), e_j = (sin phi, cos phi).
  m.a_i = -r_ * (ct * cp - st * sp);  // -r cos(theta + phi)
  m.a_j = -r_ * (ct * sp + st * cp);  // -r sin(theta + phi)
  m.x_B = r_ * ct + L_ * cp;
  m.x_B2 = -r_ * ct - L_ * (cp * m.phi1 * m.phi1 + sp * m.phi2);
  return m;
}

RigidMotion SliderCrankKinematics::first_order(double theta) const {
  const double lam = lambda();
  const double st = std::sin(theta), ct = std::cos(theta);
  RigidMotion m;
  m.theta = theta;
  m.phi = lam * st;
  m.phi1 = lam * ct;
  m.phi2 = -lam * st;
  m.tau = lam * st;
  m.tau1 = lam * ct;
  m.tau2 = -lam * st;
  m.a_i = -r_ * ct;
  m.a_j = -r_ * st;
  m.x_B = r_ * ct + L_ * std::sqrt(1.0 - lam * lam * st * st);
  m.x_B2 = -r_ * ct;
  return m;
}

}  // namespace flexcrank::mechanism
