#include "flexcrank/mechanism/periodic_model.h"

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace flexcrank::mechanism {

const char* to_string(Kinematics k) { return k == Kinematics::exact ? "exact" : "linear"; }

double Coefficient::value(const KinematicScalars& s, Kinematics k) const {
  if (k == Kinematics::linear && factors.size() > 1) return 0.0;
  double v = prefactor;
  for (int f : factors) v *= s[static_cast<size_t>(f)];
  return v;
}

namespace {

// Pieces of a full-space matrix X under q = (T0 + tau E') x, where T0 selects
// the independent dofs and E' = e_{v_B} e_{u_B}^T carries the slider
// condition v_B = tan(phi) u_B:  T^T X T = X00 + tau (X0E + XE0) + tau^2 XEE.
struct Reduced {
  Eigen::MatrixXd X00, X0E, XE0, XEE;
};

Reduced reduce(const Eigen::MatrixXd& X, const fe::DofMap& d) {
  const int n = d.size();
  Reduced r;
  r.X00.resize(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) r.X00(i, j) = X(d.full_index[i], d.full_index[j]);
  }
  r.X0E.setZero(n, n);
  r.XE0.setZero(n, n);
  r.XEE.setZero(n, n);
  if (d.tip_u >= 0) {
    for (int i = 0; i < n; ++i) {
      r.X0E(i, d.tip_u) = X(d.full_index[i], d.tip_v_full);
      r.XE0(d.tip_u, i) = X(d.tip_v_full, d.full_index[i]);
    }
    r.XEE(d.tip_u, d.tip_u) = X(d.tip_v_full, d.tip_v_full);
  }
  return r;
}

// Reduced load pieces: T^T f = f(idx) + tau e_{u_B} f(v_B).
void reduce(const Eigen::VectorXd& f, const fe::DofMap& d, Eigen::VectorXd& f0,
            Eigen::VectorXd& fE) {
  const int n = d.size();
  f0.resize(n);
  for (int i = 0; i < n; ++i) f0(i) = f(d.full_index[i]);
  fE.setZero(n);
  if (d.tip_u >= 0) fE(d.tip_u) = f(d.tip_v_full);
}

void require_nonnegative(double value, const char* name) {
  if (std::isfinite(value) && value >= 0) return;
  std::ostringstream os;
  os.precision(17);
  os << "periodic model: " << name << " must be finite and >= 0, got " << value;
  throw std::invalid_argument(os.str());
}

}  // namespace

PeriodicModel::PeriodicModel(const fe::RodMesh& mesh, const SliderCrankKinematics& kinematics,
                             const PeriodicModelOptions& options)
    : mesh_(mesh), kin_(kinematics), options_(options), dofs_(fe::make_dof_map(mesh, options.bc)) {
  require_nonnegative(options.rayleigh_alpha, "rayleigh_alpha");
  require_nonnegative(options.rayleigh_beta, "rayleigh_beta");
  require_nonnegative(options.slider_mass, "slider_mass");
  if (std::abs(kinematics.L() - mesh.length()) > 1e-14 * mesh.length()) {
    throw std::invalid_argument("periodic model: kinematics and mesh have different rod lengths");
  }
  rod_ = mesh_.assemble(options.mass, options.slider_mass);
  Cd_ = options.rayleigh_alpha * rod_.M + options.rayleigh_beta * rod_.K;

  const bool slider = options.bc == fe::BoundaryCondition::slider;
  using F = std::vector<int>;
  // Adds c * T^T X T = c * (X00 + tau (X0E + XE0) + tau^2 XEE) to a term list.
  auto add_sandwich = [&](std::vector<MatrixTerm>& list, double prefactor, F factors, int power,
                          const Eigen::MatrixXd& X) {
    const Reduced r = reduce(X, dofs_);
    list.push_back({{prefactor, factors, power}, r.X00});
    if (!slider) return;
    F f1 = factors;
    f1.push_back(kTau);
    list.push_back({{prefactor, f1, power}, r.X0E + r.XE0});
    F f2 = f1;
    f2.push_back(kTau);
    list.push_back({{prefactor, f2, power}, r.XEE});
  };
  // Adds c * T^T X E' = c * (X0E + tau XEE) (terms of Tdot and Tddot).
  auto add_right = [&](std::vector<MatrixTerm>& list, double prefactor, F factors, int power,
                       const Eigen::MatrixXd& X) {
    if (!slider) return;
    const Reduced r = reduce(X, dofs_);
    list.push_back({{prefactor, factors, power}, r.X0E});
    F f1 = factors;
    f1.push_back(kTau);
    list.push_back({{prefactor, f1, power}, r.XEE});
  };

  // Full-space equation (docs/model.md):
  //   M q'' + (2 phi_t S + Cd) q' + (K + K_G - phi_t^2 Mt + phi_tt S) q = F,
  // with q = T(t) x, T = T0 + tan(phi) E', reduced by virtual work with T^T:
  //   M_r = T^T M T
  //   C_r = T^T (2 M Tdot + (2 phi_t S + Cd) T)
  //   K_r = T^T (M Tddot + (2 phi_t S + Cd) Tdot + (K + K_G - phi_t^2 Mt + phi_tt S) T)
  //   F_r = T^T F.
  // Tdot = Omega tau1 E', Tddot = Omega^2 tau2 E', phi_t = Omega phi1, ...
  add_sandwich(mass_, 1, {}, 0, rod_.M);

  add_sandwich(damping_, 1, {}, 0, Cd_);
  add_right(damping_, 2, {kTau1}, 1, rod_.M);
  add_sandwich(damping_, 2, {kPhi1}, 1, rod_.S);

  add_sandwich(stiffness_, 1, {}, 0, rod_.K);
  add_right(stiffness_, 1, {kTau1}, 1, Cd_);
  add_right(stiffness_, 1, {kTau2}, 2, rod_.M);
  add_right(stiffness_, 2, {kPhi1, kTau1}, 2, rod_.S);
  add_sandwich(stiffness_, -1, {kPhi1, kPhi1}, 2, rod_.Mt);
  add_sandwich(stiffness_, 1, {kPhi2}, 2, rod_.S);
  if (options.geometric_stiffness) {
    // Rigid axial force N(s) = R_Bi - rhoA [a_i (L - s) - phi_t^2 (L^2 - s^2) / 2]
    // = R_Bi + a_i rhoA (s - L) + phi_t^2 rhoA (L^2 - s^2) / 2, and
    // K_G = int N N_v'^T N_v' ds (MODEL.md "Geometric stiffness").
    const double L = mesh.length(), rhoA = mesh.section().rhoA();
    add_sandwich(stiffness_, 1, {kRBi}, 2, rod_.G[0]);
    add_sandwich(stiffness_, rhoA, {kAi}, 2, rod_.G[1] - L * rod_.G[0]);
    add_sandwich(stiffness_, 0.5 * rhoA, {kPhi1, kPhi1}, 2, L * L * rod_.G[0] - rod_.G[2]);
  }

  // F = -a_i f_u - a_j f_v + phi_t^2 f_us + phi_tt (f_vs + f_psi)  (all Omega^2).
  auto add_force = [&](double prefactor, F factors, const Eigen::VectorXd& f) {
    Eigen::VectorXd f0, fE;
    reduce(f, dofs_, f0, fE);
    force_.push_back({{prefactor, factors, 2}, f0});
    if (!slider) return;
    factors.push_back(kTau);
    force_.push_back({{prefactor, factors, 2}, fE});
  };
  add_force(-1, {kAi}, rod_.f_u);
  add_force(-1, {kAj}, rod_.f_v);
  add_force(1, {kPhi1, kPhi1}, rod_.f_us);
  add_force(1, {kPhi2}, rod_.f_vs + rod_.f_psi);
}

KinematicScalars PeriodicModel::scalars(double theta, Kinematics k) const {
  const RigidMotion m = k == Kinematics::exact ? kin_.exact(theta) : kin_.first_order(theta);
  KinematicScalars s{};
  s[kTau] = m.tau;
  s[kTau1] = m.tau1;
  s[kTau2] = m.tau2;
  s[kPhi1] = m.phi1;
  s[kPhi2] = m.phi2;
  s[kAi] = m.a_i;
  s[kAj] = m.a_j;
  // Slider's force on the rod (MODEL.md): R_Bx = -M4 x_B'', R_Bj from the
  // moments about A, R_Bi = R_Bx / cos(phi) - R_Bj tan(phi). R_Bj tan(phi)
  // is of second order and cos(phi) = 1 + O(lambda^2).
  const double L = mesh_.length(), rhoA = mesh_.section().rhoA(), rhoI = mesh_.section().rhoI();
  const double RBx = -options_.slider_mass * m.x_B2;
  if (k == Kinematics::exact) {
    const double RBj = (rhoA * (m.a_j * L * L / 2 - m.phi2 * L * L * L / 3) - rhoI * L * m.phi2) / L;
    s[kRBi] = RBx / std::cos(m.phi) - RBj * m.tau;
  } else {
    s[kRBi] = RBx;
  }
  return s;
}

std::array<double, 3> PeriodicModel::axial_force(double t, double Omega, Kinematics k) const {
  // N(s) = R_Bi + a_i rhoA (s - L) + phi_t^2 rhoA (L^2 - s^2) / 2, every term
  // Omega^2; `linear` drops the phi_t^2 term (degree 2, as its stiffness
  // term). No allocation: the Simbody forces call this in calcForce.
  const KinematicScalars s = scalars(Omega * t, k);
  const double L = mesh_.length(), rhoA = mesh_.section().rhoA(), W2 = Omega * Omega;
  const double p11 = k == Kinematics::linear ? 0.0 : s[kPhi1] * s[kPhi1];
  return {W2 * (s[kRBi] - s[kAi] * rhoA * L + 0.5 * rhoA * p11 * L * L), W2 * s[kAi] * rhoA, -0.5 * W2 * rhoA * p11};
}

void PeriodicModel::evaluate(double t, double Omega, Kinematics k, Eigen::MatrixXd& M,
                             Eigen::MatrixXd& C, Eigen::MatrixXd& K, Eigen::VectorXd& F) const {
  const KinematicScalars s = scalars(Omega * t, k);
  const double pw[3] = {1.0, Omega, Omega * Omega};
  const int n = size();
  auto sum = [&](const std::vector<MatrixTerm>& terms, Eigen::MatrixXd& X) {
    X.setZero(n, n);
    for (const MatrixTerm& term : terms) {
      const double c = term.c.value(s, k);
      if (c != 0.0) X.noalias() += (c * pw[term.c.omega_power]) * term.B;
    }
  };
  sum(mass_, M);
  sum(damping_, C);
  sum(stiffness_, K);
  F.setZero(n);
  for (const VectorTerm& term : force_) {
    const double c = term.c.value(s, k);
    if (c != 0.0) F.noalias() += (c * pw[term.c.omega_power]) * term.b;
  }
}

Eigen::VectorXcd PeriodicModel::frozen_eigenvalues(double t, double Omega, Kinematics k) const {
  Eigen::MatrixXd M, C, K;
  Eigen::VectorXd F;
  evaluate(t, Omega, k, M, C, K, F);
  const int n = size();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  A.topRightCorner(n, n).setIdentity();
  A.bottomLeftCorner(n, n) = -lu.solve(K);
  A.bottomRightCorner(n, n) = -lu.solve(C);
  return A.eigenvalues();
}

double PeriodicModel::explicit_euler_step_limit(double t, double Omega, Kinematics k) const {
  double h = INFINITY;
  for (const std::complex<double>& l : frozen_eigenvalues(t, Omega, k)) {
    if (l.real() < 0) h = std::min(h, -2 * l.real() / std::norm(l));
  }
  return h;
}

Eigen::VectorXd PeriodicModel::natural_frequencies(Eigen::MatrixXd* shapes) const {
  // At rest theta = 0 and tan(phi) = 0: only the constant terms remain.
  const Eigen::MatrixXd M = reduce(rod_.M, dofs_).X00;
  const Eigen::MatrixXd K = reduce(rod_.K, dofs_).X00;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
  if (es.info() != Eigen::Success) {
    throw std::runtime_error("natural frequencies: generalized eigenproblem failed");
  }
  if (shapes) *shapes = es.eigenvectors();
  return es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
}

PeriodicModelAtSpeed::PeriodicModelAtSpeed(const PeriodicModel& model, double Omega, Kinematics k)
    : model_(model), Omega_(Omega), k_(k) {
  if (!(std::isfinite(Omega) && Omega > 0)) {
    std::ostringstream os;
    os.precision(17);
    os << "periodic model: Omega must be finite and > 0, got " << Omega;
    throw std::invalid_argument(os.str());
  }
}

double PeriodicModelAtSpeed::period() const { return 2.0 * M_PI / Omega_; }

void PeriodicModelAtSpeed::evaluate(double t, Eigen::MatrixXd& M, Eigen::MatrixXd& C,
                                    Eigen::MatrixXd& K, Eigen::VectorXd& F) const {
  model_.evaluate(t, Omega_, k_, M, C, K, F);
  if (homogeneous_) F.setZero();
}

PeriodicModelAtSpeed PeriodicModelAtSpeed::homogeneous() const {
  PeriodicModelAtSpeed h = *this;
  h.homogeneous_ = true;
  return h;
}

}  // namespace flexcrank::mechanism
