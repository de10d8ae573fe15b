#include "flexcrank/mechanism/periodic_model.h"

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

namespace flexcrank::mechanism {

const char* to_string(Kinematics k) {
  return k == Kinematics::exact ? "exact" : "linear";
}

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
void reduce(const Eigen::VectorXd& f, const fe::DofMap& d, Eigen::VectorXd& f0, Eigen::VectorXd& fE) {
  const int n = d.size();
  f0.resize(n);
  for (int i = 0; i < n; ++i) f0(i) = f(d.full_index[i]);
  fE.setZero(n);
  if (d.tip_u >= 0) fE(d.tip_u) = f(d.tip_v_full);
}

// The constant part (no kinematic factor, no Omega) of a term list: the
// coefficient at rest.
Eigen::MatrixXd at_rest(const std::vector<MatrixTerm>& terms, int n) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, n);
  for (const MatrixTerm& t : terms) {
    if (t.c.factors.empty() && t.c.omega_power == 0) X += t.c.prefactor * t.B;
  }
  return X;
}

// Craig-Bampton basis over the independent dofs (docs/model.md "Modal
// reduction"): `modes` fixed-interface modes (u_B = 0; mass-normalised
// eigenvectors of the interior block at rest), the fixed-interface static
// responses to the load vectors (the rigid motion's inertia loads, which
// excite every mode quasi-statically), mass-orthogonalised against the
// modes and each other, and, for the slider end, the static constraint mode
// of u_B, (-K_II^{-1} K_Ib, 1).
Eigen::MatrixXd craig_bampton(const Eigen::MatrixXd& M, const Eigen::MatrixXd& K, const std::vector<VectorTerm>& loads,
                              int tip, int modes) {
  const int n = static_cast<int>(M.rows());
  std::vector<int> interior;
  for (int i = 0; i < n; ++i) {
    if (i != tip) interior.push_back(i);
  }
  const int ni = static_cast<int>(interior.size());
  auto at = [&](int a) { return interior[static_cast<size_t>(a)]; };
  Eigen::MatrixXd MII(ni, ni), KII(ni, ni);
  Eigen::VectorXd KIb = Eigen::VectorXd::Zero(ni);
  for (int a = 0; a < ni; ++a) {
    for (int b = 0; b < ni; ++b) {
      MII(a, b) = M(at(a), at(b));
      KII(a, b) = K(at(a), at(b));
    }
    if (tip >= 0) KIb(a) = K(at(a), tip);
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(KII, MII);
  if (es.info() != Eigen::Success) throw std::runtime_error("modal reduction: interior eigenproblem failed");
  const Eigen::LDLT<Eigen::MatrixXd> Kf(KII);
  std::vector<Eigen::VectorXd> columns;  // interior parts, M_II-orthonormal
  for (int j = 0; j < modes; ++j) columns.push_back(es.eigenvectors().col(j));
  if (modes < ni) {
    for (const VectorTerm& load : loads) {
      Eigen::VectorXd f(ni);
      for (int a = 0; a < ni; ++a) f(a) = load.b(at(a));
      if (f.squaredNorm() == 0) continue;
      Eigen::VectorXd v = Kf.solve(f);
      const double before = std::sqrt(v.dot(MII * v));
      for (int pass = 0; pass < 2; ++pass) {  // Gram-Schmidt, twice is enough
        for (const Eigen::VectorXd& c : columns) v -= c.dot(MII * v) * c;
      }
      const double after = std::sqrt(v.dot(MII * v));
      if (after > 1e-8 * before && static_cast<int>(columns.size()) < ni) columns.push_back(v / after);
    }
  }
  const int nc = static_cast<int>(columns.size());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n, nc + (tip >= 0 ? 1 : 0));
  for (int j = 0; j < nc; ++j) {
    for (int a = 0; a < ni; ++a) T(at(a), j) = columns[static_cast<size_t>(j)](a);
  }
  if (tip >= 0) {
    const Eigen::VectorXd psi = -Kf.solve(KIb);
    for (int a = 0; a < ni; ++a) T(at(a), nc) = psi(a);
    T(tip, nc) = 1;
  }
  return T;
}

void require_nonnegative(double value, const char* name) {
  if (std::isfinite(value) && value >= 0) return;
  std::ostringstream os;
  os.precision(17);
  os << "periodic model: " << name << " must be finite and >= 0, got " << value;
  throw std::invalid_argument(os.str());
}

}  // namespace

int interior_dofs(const fe::RodMesh& mesh, fe::BoundaryCondition bc) {
  const fe::DofMap d = fe::make_dof_map(mesh, bc);
  return d.size() - (d.tip_u >= 0 ? 1 : 0);
}

namespace {

// Builds the reduced terms c * T^T X T of a full-space matrix X, and c * T^T f
// of a full-space vector, for T = T0 + tan(phi) E' (slider end) or T0.
class TermBuilder {
 public:
  using F = std::vector<int>;
  TermBuilder(const fe::DofMap& dofs, bool slider) : dofs_(dofs), slider_(slider) {}

  // Adds c * T^T X T = c * (X00 + tau (X0E + XE0) + tau^2 XEE) to a term list.
  void sandwich(std::vector<MatrixTerm>& list, double prefactor, F factors, int power, const Eigen::MatrixXd& X,
                bool inertia = false) const {
    const Reduced r = reduce(X, dofs_);
    list.push_back({{prefactor, factors, power}, r.X00, inertia});
    if (!slider_) return;
    F f1 = factors;
    f1.push_back(kTau);
    list.push_back({{prefactor, f1, power}, r.X0E + r.XE0, inertia});
    F f2 = f1;
    f2.push_back(kTau);
    list.push_back({{prefactor, f2, power}, r.XEE, inertia});
  }
  // Adds c * T^T X E' = c * (X0E + tau XEE) (terms of Tdot and Tddot).
  void right(std::vector<MatrixTerm>& list, double prefactor, F factors, int power, const Eigen::MatrixXd& X,
             bool inertia = false) const {
    if (!slider_) return;
    const Reduced r = reduce(X, dofs_);
    list.push_back({{prefactor, factors, power}, r.X0E, inertia});
    F f1 = factors;
    f1.push_back(kTau);
    list.push_back({{prefactor, f1, power}, r.XEE, inertia});
  }
  // Adds c * T^T f (an Omega^2 load).
  void force(std::vector<VectorTerm>& list, double prefactor, F factors, const Eigen::VectorXd& f) const {
    Eigen::VectorXd f0, fE;
    reduce(f, dofs_, f0, fE);
    list.push_back({{prefactor, factors, 2}, f0});
    if (!slider_) return;
    factors.push_back(kTau);
    list.push_back({{prefactor, factors, 2}, fE});
  }

 private:
  const fe::DofMap& dofs_;
  bool slider_;
};

}  // namespace

PeriodicModel::PeriodicModel(const fe::RodMesh& mesh, const SliderCrankKinematics& kinematics,
                             const PeriodicModelOptions& options)
    : mesh_(mesh), kin_(kinematics), options_(options), dofs_(fe::make_dof_map(mesh, options.bc)) {
  check_options();
  rod_ = mesh_.assemble(options.mass, options.slider_mass);
  Cd_ = options.rayleigh_alpha * rod_.M + options.rayleigh_beta * rod_.K;
  add_matrix_terms();
  add_force_terms();
  size_ = dofs_.size();
  if (options.modes > 0) {
    reduce_to_modes();
    if (options.quasi_static_above > 0) make_quasi_static(options.quasi_static_above);
  } else if (options.quasi_static_above != 0) {
    throw std::invalid_argument("periodic model: quasi-static shapes need modal reduction (modes > 0)");
  }
}

void PeriodicModel::check_options() const {
  require_nonnegative(options_.rayleigh_alpha, "rayleigh_alpha");
  require_nonnegative(options_.rayleigh_beta, "rayleigh_beta");
  require_nonnegative(options_.slider_mass, "slider_mass");
  if (std::abs(kin_.L() - mesh_.length()) > 1e-14 * mesh_.length()) {
    throw std::invalid_argument("periodic model: kinematics and mesh have different rod lengths");
  }
  const int interior = dofs_.size() - (dofs_.tip_u >= 0 ? 1 : 0);
  if (options_.modes < 0 || options_.modes > interior) {
    throw std::invalid_argument("periodic model: modes must be in [0, " + std::to_string(interior) + "] for " +
                                std::to_string(mesh_.elements()) + " elements, got " + std::to_string(options_.modes));
  }
}

// Full-space equation (docs/model.md):
//   M q'' + (2 phi_t S + Cd) q' + (K + K_G - phi_t^2 Mt + phi_tt S) q = F,
// with q = T(t) x, T = T0 + tan(phi) E', reduced by virtual work with T^T:
//   M_r = T^T M T
//   C_r = T^T (2 M Tdot + (2 phi_t S + Cd) T)
//   K_r = T^T (M Tddot + (2 phi_t S + Cd) Tdot + (K + K_G - phi_t^2 Mt + phi_tt S) T)
//   F_r = T^T F.
// Tdot = Omega tau1 E', Tddot = Omega^2 tau2 E', phi_t = Omega phi1, ...
// (inertia: the terms of M q'' = M (T x'' + 2 Tdot x' + Tddot x).)
void PeriodicModel::add_matrix_terms() {
  const TermBuilder b(dofs_, options_.bc == fe::BoundaryCondition::slider);
  b.sandwich(mass_, 1, {}, 0, rod_.M, true);

  b.sandwich(damping_, 1, {}, 0, Cd_);
  b.right(damping_, 2, {kTau1}, 1, rod_.M, true);
  b.sandwich(damping_, 2, {kPhi1}, 1, rod_.S);

  b.sandwich(stiffness_, 1, {}, 0, rod_.K);
  b.right(stiffness_, 1, {kTau1}, 1, Cd_);
  b.right(stiffness_, 1, {kTau2}, 2, rod_.M, true);
  b.right(stiffness_, 2, {kPhi1, kTau1}, 2, rod_.S);
  b.sandwich(stiffness_, -1, {kPhi1, kPhi1}, 2, rod_.Mt);
  b.sandwich(stiffness_, 1, {kPhi2}, 2, rod_.S);
  if (options_.geometric_stiffness) {
    // Rigid axial force N(s) = R_Bi - rhoA [a_i (L - s) - phi_t^2 (L^2 - s^2) / 2]
    // = R_Bi + a_i rhoA (s - L) + phi_t^2 rhoA (L^2 - s^2) / 2, and
    // K_G = int N N_v'^T N_v' ds (docs/model.md "Geometric stiffness").
    const double L = mesh_.length(), rhoA = mesh_.section().rhoA();
    b.sandwich(stiffness_, 1, {kRBi}, 2, rod_.G[0]);
    b.sandwich(stiffness_, rhoA, {kAi}, 2, rod_.G[1] - L * rod_.G[0]);
    b.sandwich(stiffness_, 0.5 * rhoA, {kPhi1, kPhi1}, 2, L * L * rod_.G[0] - rod_.G[2]);
  }
}

// F = -a_i f_u - a_j f_v + phi_t^2 f_us + phi_tt (f_vs + f_psi)  (all Omega^2).
void PeriodicModel::add_force_terms() {
  const TermBuilder b(dofs_, options_.bc == fe::BoundaryCondition::slider);
  b.force(force_, -1, {kAi}, rod_.f_u);
  b.force(force_, -1, {kAj}, rod_.f_v);
  b.force(force_, 1, {kPhi1, kPhi1}, rod_.f_us);
  b.force(force_, 1, {kPhi2}, rod_.f_vs + rod_.f_psi);
}

// x = T y: every term B -> T^T B T, b -> T^T b (T is constant, so the
// reduced equations keep the structure above). Loads of the interior: the
// load vectors, and (slider) the interior columns of the couplings to
// v_B = tan(phi) u_B (the terms with a tan(phi) factor): the moving end
// drags the interior quasi-statically.
void PeriodicModel::reduce_to_modes() {
  std::vector<VectorTerm> loads = force_;
  if (options_.bc == fe::BoundaryCondition::slider) {
    for (const auto* list : {&stiffness_, &mass_}) {
      for (const MatrixTerm& t : *list) {
        if (t.c.factors.size() == 1 && t.c.factors[0] == kTau) loads.push_back({t.c, t.B.col(dofs_.tip_u)});
      }
    }
  }
  basis_ = craig_bampton(at_rest(mass_, size_), at_rest(stiffness_, size_), loads, dofs_.tip_u, options_.modes);
  project(basis_);
  size_ = static_cast<int>(basis_.cols());
}

void PeriodicModel::project(const Eigen::MatrixXd& T) {
  for (auto* list : {&mass_, &damping_, &stiffness_}) {
    for (MatrixTerm& t : *list) t.B = T.transpose() * t.B * T;
  }
  for (VectorTerm& t : force_) t.b = T.transpose() * t.b;
}

// docs/model.md "Quasi-static shapes": the interior coordinates (u_B = 0:
// all but the slider-end constraint mode, the last one) are rotated into
// their Ritz vectors at rest; those above the cut go last and lose their
// inertia. They have u_B = 0, hence v_B = 0 and T(t) x_s = T0 x_s: the rows
// the Simbody force integrates as z states are exactly these.
void PeriodicModel::make_quasi_static(double cut) {
  if (!(std::isfinite(cut) && cut > 0)) {
    throw std::invalid_argument("periodic model: quasi_static_above must be finite and > 0");
  }
  if (!(options_.rayleigh_alpha > 0 || options_.rayleigh_beta > 0)) {
    throw std::invalid_argument("periodic model: quasi-static shapes need Rayleigh damping (alpha or beta > 0)");
  }
  const bool slider = dofs_.tip_u >= 0;
  const int n = size_, ni = slider ? n - 1 : n;
  const Eigen::MatrixXd M0 = at_rest(mass_, n), K0 = at_rest(stiffness_, n);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K0.topLeftCorner(ni, ni), M0.topLeftCorner(ni, ni));
  if (es.info() != Eigen::Success) throw std::runtime_error("quasi-static shapes: Ritz eigenproblem failed");
  int dynamic = 0;
  while (dynamic < ni && std::sqrt(std::max(0.0, es.eigenvalues()(dynamic))) <= cut) ++dynamic;
  quasi_static_ = ni - dynamic;
  // y = R y~, y~ = (dynamic Ritz, constraint mode, quasi-static Ritz).
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, n);
  R.topLeftCorner(ni, dynamic) = es.eigenvectors().leftCols(dynamic);
  if (slider) R(n - 1, dynamic) = 1;
  R.topRightCorner(ni, quasi_static_) = es.eigenvectors().rightCols(quasi_static_);
  project(R);
  basis_ = basis_ * R;
  for (auto* list : {&mass_, &damping_, &stiffness_}) {
    for (MatrixTerm& t : *list) {
      if (!t.inertia) continue;
      t.B.bottomRows(quasi_static_).setZero();
      if (list == &mass_) t.B.rightCols(quasi_static_).setZero();
    }
  }
}

Eigen::MatrixXd PeriodicModel::to_dofs(const Eigen::MatrixXd& y_rows) const {
  if (!reduced()) return y_rows;
  return y_rows * basis_.transpose();
}

Eigen::VectorXd PeriodicModel::to_coordinates(const Eigen::VectorXd& x) const {
  if (!reduced()) return x;
  return basis_.colPivHouseholderQr().solve(x);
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
  // Slider's force on the rod (docs/model.md): R_Bx = -M4 x_B'', R_Bj from the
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

void PeriodicModel::evaluate(double t, double Omega, Kinematics k, Eigen::MatrixXd& M, Eigen::MatrixXd& C,
                             Eigen::MatrixXd& K, Eigen::VectorXd& F) const {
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
  const int n = size(), ns = quasi_static_, nd = n - ns;
  // Rows d: M_dd x_d'' + C_d. x' + K_d. x = 0; rows s (no inertia):
  // C_s. x' + K_s. x = 0, so x_s' = -C_ss^{-1} (C_sd x_d' + K_s. x).
  // State (x_d, x_d', x_s); without quasi-static shapes, (x, x').
  const Eigen::PartialPivLU<Eigen::MatrixXd> cs(C.bottomRightCorner(ns, ns));
  // x_s' = P x + Q x_d' (P: ns x n over x, Q: ns x nd).
  const Eigen::MatrixXd P = ns ? Eigen::MatrixXd(-cs.solve(K.bottomRows(ns))) : Eigen::MatrixXd(0, n);
  const Eigen::MatrixXd Q = ns ? Eigen::MatrixXd(-cs.solve(C.bottomLeftCorner(ns, nd))) : Eigen::MatrixXd(0, nd);
  // M_dd x_d'' = -(K_d. + C_ds P) x - (C_dd + C_ds Q) x_d'.
  const Eigen::PartialPivLU<Eigen::MatrixXd> md(M.topLeftCorner(nd, nd));
  const Eigen::MatrixXd Cds = C.topRightCorner(nd, ns);
  const Eigen::MatrixXd Kx = K.topRows(nd) + Cds * P, Cv = C.topLeftCorner(nd, nd) + Cds * Q;
  // State z = (x_d, x_d', x_s): x = (z_d, z_s).
  const int N = 2 * nd + ns;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
  A.block(0, nd, nd, nd).setIdentity();
  const Eigen::MatrixXd Ax = -md.solve(Kx), Av = -md.solve(Cv);
  A.block(nd, 0, nd, nd) = Ax.leftCols(nd);
  A.block(nd, 2 * nd, nd, ns) = Ax.rightCols(ns);
  A.block(nd, nd, nd, nd) = Av;
  if (ns) {
    A.block(2 * nd, 0, ns, nd) = P.leftCols(nd);
    A.block(2 * nd, 2 * nd, ns, ns) = P.rightCols(ns);
    A.block(2 * nd, nd, ns, nd) = Q;
  }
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
  const int nd = size_ - quasi_static_;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(at_rest(stiffness_, size_).topLeftCorner(nd, nd),
                                                               at_rest(mass_, size_).topLeftCorner(nd, nd));
  if (es.info() != Eigen::Success) {
    throw std::runtime_error("natural frequencies: generalized eigenproblem failed");
  }
  if (shapes) *shapes = reduced() ? Eigen::MatrixXd(basis_.leftCols(nd) * es.eigenvectors()) : es.eigenvectors();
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

double PeriodicModelAtSpeed::period() const {
  return 2.0 * M_PI / Omega_;
}

void PeriodicModelAtSpeed::evaluate(double t, Eigen::MatrixXd& M, Eigen::MatrixXd& C, Eigen::MatrixXd& K,
                                    Eigen::VectorXd& F) const {
  model_.evaluate(t, Omega_, k_, M, C, K, F);
  if (homogeneous_) F.setZero();
}

PeriodicModelAtSpeed PeriodicModelAtSpeed::homogeneous() const {
  PeriodicModelAtSpeed h = *this;
  h.homogeneous_ = true;
  return h;
}

const char* to_string(ModeKind k) {
  return k == ModeKind::axial ? "axial" : "bending";
}

ModeKind classify_mode(const PeriodicModel& model, const Eigen::VectorXd& phi) {
  const Eigen::MatrixXd& M = model.rod().M;
  const fe::DofMap& d = model.dofs();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(M.rows());
  for (int i = 0; i < d.size(); ++i) q(d.full_index[static_cast<size_t>(i)]) = phi(i);
  const Eigen::VectorXd Mq = M * q;
  double axial = 0, total = 0;
  for (int i = 0; i < q.size(); ++i) {
    total += q(i) * Mq(i);
    if (i % 3 == 0) axial += q(i) * Mq(i);  // u_i (RodMesh::u)
  }
  return axial > 0.5 * total ? ModeKind::axial : ModeKind::bending;
}

}  // namespace flexcrank::mechanism
