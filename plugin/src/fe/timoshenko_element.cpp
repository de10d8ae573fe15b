#include "flexcrank/fe/timoshenko_element.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flexcrank::fe {
namespace {

// 4-point Gauss-Legendre rule on [0, 1]: exact for polynomials of degree 7,
// which covers every integrand here (mass: degree 6; geometric stiffness with a
// quadratic axial force: degree 6).
constexpr int kGaussPoints = 4;
const double kGaussXi[kGaussPoints] = {0.5 - 0.5 * 0.861136311594052575224, 0.5 - 0.5 * 0.339981043584856264803,
                                       0.5 + 0.5 * 0.339981043584856264803, 0.5 + 0.5 * 0.861136311594052575224};
const double kGaussW[kGaussPoints] = {0.5 * 0.347854845137453857373, 0.5 * 0.652145154862546142627,
                                      0.5 * 0.652145154862546142627, 0.5 * 0.347854845137453857373};

// Element dof indices.
constexpr int U1 = 0, V1 = 1, P1 = 2, U2 = 3, V2 = 4, P2 = 5;

}  // namespace

TimoshenkoElement::TimoshenkoElement(const BeamSection& section, double length)
    : section_(section), l_(length), Phi_(0) {
  if (!(std::isfinite(length) && length > 0)) {
    std::ostringstream os;
    os.precision(17);
    os << "Timoshenko element: length must be finite and > 0, got " << length;
    throw std::invalid_argument(os.str());
  }
  // Without shear deformation Phi = 0: the Hermite cubic, psi = v' exactly.
  Phi_ = section.shear_deformation() ? 12.0 * section.EI() / (section.kGA() * l_ * l_) : 0.0;
  const double kGA = section.shear_deformation() ? section.kGA() : 0.0;

  const double rhoA = section.rhoA(), rhoI = section.rhoI();
  K_.setZero();
  ElementInertia& c = consistent_;
  c.mass.setZero();
  c.translational.setZero();
  c.skew.setZero();
  c.f_u.setZero();
  c.f_v.setZero();
  c.g_u.setZero();
  c.g_v.setZero();
  c.f_psi.setZero();
  for (int g = 0; g < kGaussPoints; ++g) {
    const ElementShape s = shape(kGaussXi[g]);
    const double w = kGaussW[g] * l_;
    const double x = kGaussXi[g] * l_;
    const Row6 gamma = s.dNv - s.Npsi;  // shear strain v' - psi
    K_ += w * (section.EA() * s.dNu.transpose() * s.dNu + section.EI() * s.dNpsi.transpose() * s.dNpsi +
               kGA * gamma.transpose() * gamma);
    const Mat6 trans = rhoA * (s.Nu.transpose() * s.Nu + s.Nv.transpose() * s.Nv);
    c.translational += w * trans;
    c.mass += w * (trans + rhoI * s.Npsi.transpose() * s.Npsi);
    c.skew += w * rhoA * (s.Nu.transpose() * s.Nv - s.Nv.transpose() * s.Nu);
    c.f_u += w * rhoA * s.Nu.transpose();
    c.f_v += w * rhoA * s.Nv.transpose();
    c.g_u += w * rhoA * x * s.Nu.transpose();
    c.g_v += w * rhoA * x * s.Nv.transpose();
    c.f_psi += w * rhoI * s.Npsi.transpose();
  }
  // Exact symmetry (the quadrature sums are symmetric only to rounding).
  K_ = 0.5 * (K_ + K_.transpose()).eval();
  c.mass = 0.5 * (c.mass + c.mass.transpose()).eval();
  c.translational = 0.5 * (c.translational + c.translational.transpose()).eval();
  c.skew = 0.5 * (c.skew - c.skew.transpose()).eval();

  // Lumped: point masses rhoA l / 2 and rotary inertias rhoI l / 2 at the
  // nodes; every inertial integral is then the point-mass sum (docs/model.md).
  const double m = 0.5 * rhoA * l_, J = 0.5 * rhoI * l_;
  ElementInertia& p = lumped_;
  p.mass.setZero();
  p.translational.setZero();
  p.skew.setZero();
  p.f_u.setZero();
  p.f_v.setZero();
  p.g_u.setZero();
  p.g_v.setZero();
  p.f_psi.setZero();
  for (int node = 0; node < 2; ++node) {
    const int u = node == 0 ? U1 : U2, v = node == 0 ? V1 : V2, q = node == 0 ? P1 : P2;
    const double x = node == 0 ? 0.0 : l_;
    p.mass(u, u) = p.mass(v, v) = m;
    p.mass(q, q) = J;
    p.translational(u, u) = p.translational(v, v) = m;
    p.skew(u, v) = m;
    p.skew(v, u) = -m;
    p.f_u(u) = m;
    p.f_v(v) = m;
    p.g_u(u) = m * x;
    p.g_v(v) = m * x;
    p.f_psi(q) = J;
  }
}

ElementShape TimoshenkoElement::shape(double xi) const {
  const double l = l_, P = Phi_, d = 1.0 / (1.0 + P);
  const double x2 = xi * xi, x3 = x2 * xi;
  ElementShape s;
  s.Nu.setZero();
  s.Nv.setZero();
  s.Npsi.setZero();
  s.dNu.setZero();
  s.dNv.setZero();
  s.dNpsi.setZero();
  // Axial: linear.
  s.Nu(U1) = 1.0 - xi;
  s.Nu(U2) = xi;
  s.dNu(U1) = -1.0 / l;
  s.dNu(U2) = 1.0 / l;
  // Transverse displacement (Fung & Chen 1997 App. A, corrected).
  s.Nv(V1) = d * (2 * x3 - 3 * x2 + 1 + P * (1 - xi));
  s.Nv(P1) = d * l * (x3 - (2 + P / 2) * x2 + (1 + P / 2) * xi);
  s.Nv(V2) = d * (-2 * x3 + 3 * x2 + P * xi);
  s.Nv(P2) = d * l * (x3 - (1 - P / 2) * x2 - (P / 2) * xi);
  s.dNv(V1) = d * (6 * x2 - 6 * xi - P) / l;
  s.dNv(P1) = d * (3 * x2 - (4 + P) * xi + (1 + P / 2));
  s.dNv(V2) = d * (-6 * x2 + 6 * xi + P) / l;
  s.dNv(P2) = d * (3 * x2 - (2 - P) * xi - P / 2);
  // Cross-section rotation.
  s.Npsi(V1) = d * 6 * (x2 - xi) / l;
  s.Npsi(P1) = d * (3 * x2 - (4 + P) * xi + 1 + P);
  s.Npsi(V2) = -d * 6 * (x2 - xi) / l;
  s.Npsi(P2) = d * (3 * x2 - (2 - P) * xi);
  s.dNpsi(V1) = d * 6 * (2 * xi - 1) / (l * l);
  s.dNpsi(P1) = d * (6 * xi - (4 + P)) / l;
  s.dNpsi(V2) = -d * 6 * (2 * xi - 1) / (l * l);
  s.dNpsi(P2) = d * (6 * xi - (2 - P)) / l;
  return s;
}

Mat6 TimoshenkoElement::geometric_stiffness(double w0, double w1, double w2) const {
  Mat6 KG = Mat6::Zero();
  for (int g = 0; g < kGaussPoints; ++g) {
    const ElementShape s = shape(kGaussXi[g]);
    const double x = kGaussXi[g] * l_;
    KG += kGaussW[g] * l_ * (w0 + w1 * x + w2 * x * x) * s.dNv.transpose() * s.dNv;
  }
  return 0.5 * (KG + KG.transpose());
}

}  // namespace flexcrank::fe
