#include "flexcrank/simbody/radau_iia.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

#include "run_support.h"

namespace flexcrank::simbody {

namespace {

using internal::finite;
using Complex = std::complex<double>;

constexpr int kStages = 3;
// A period's matrix serves a step within this fraction of the step it was
// made for (a motor's planned steps move a little from turn to turn while
// its speed settles); a simplified Newton iteration's contraction grows by
// about as much.
constexpr double kStepMismatch = 1e-2;

// Whether what was made for a step of `made_for` (0: nothing yet) serves a
// step of h: a period's matrix, or a lead.
bool serves(double made_for, double h) {
  return made_for > 0 && std::abs(h - made_for) <= kStepMismatch * made_for;
}
// A step from its lead ends after one iteration only with a matrix whose
// last second correction was at most this fraction of its first: what
// that one iteration leaves, and what it carries from one period into the
// next, is then this fraction of a tolerance, well below any period's
// physical contraction (0.5-0.75 on the bundled lightly damped models:
// 0.1 slowed the flexible four-bar's approach by 7 periods, 0.03 by 1).
constexpr double kLeadContraction = 0.03;

// The method's constants: its nodes, its matrix a and a^2, and a's
// eigen-decomposition a = V diag(lambda) V^-1 with lambda_0 real, lambda_2
// = conj(lambda_1) and V's columns likewise.
struct Tableau {
  Eigen::Vector3d c;
  Eigen::Matrix3d a, a2, ainv;
  double lambda0 = 0;
  Complex lambda1;
  Eigen::Matrix3cd V, Vinv;
};

Tableau make_tableau() {
  Tableau t;
  const double r6 = std::sqrt(6.0);
  t.c << (4 - r6) / 10, (4 + r6) / 10, 1;
  t.a << (88 - 7 * r6) / 360, (296 - 169 * r6) / 1800, (-2 + 3 * r6) / 225,  //
      (296 + 169 * r6) / 1800, (88 + 7 * r6) / 360, (-2 - 3 * r6) / 225,     //
      (16 - r6) / 36, (16 + r6) / 36, 1.0 / 9;
  t.a2 = t.a * t.a;
  t.ainv = t.a.inverse();
  const Eigen::EigenSolver<Eigen::Matrix3d> es(t.a);
  int real = 0, upper = 0;
  for (int k = 0; k < kStages; ++k) {
    if (std::abs(es.eigenvalues()[k].imag()) < 1e-12) real = k;
    if (es.eigenvalues()[k].imag() > 1e-12) upper = k;
  }
  t.lambda0 = es.eigenvalues()[real].real();
  t.lambda1 = es.eigenvalues()[upper];
  t.V.col(0) = es.eigenvectors().col(real).real().cast<Complex>();
  t.V.col(1) = es.eigenvectors().col(upper);
  t.V.col(2) = t.V.col(1).conjugate();
  t.Vinv = t.V.inverse();
  return t;
}

const Tableau& tableau() {
  static const Tableau t = make_tableau();
  return t;
}

}  // namespace

RadauIIA::RadauIIA(const SimTK::MultibodySystem& system, const RadauOptions& options)
    : FixedStepIntegrator(system, "Radau IIA", options), o_(options) {
  if (o_.period_steps < 0 || !(o_.max_matrix_bytes > 0)) {
    throw std::invalid_argument("RadauIIA: expected no negative period steps and a positive matrix budget");
  }
}

void RadauIIA::initialize(const SimTK::State& start) {
  begin(start, o_.weights, o_.blocks, o_.bandwidth, "RadauIIA");
  const int nf = jacobian_.size();
  const double bytes = 3.0 * nf * nf * sizeof(double) * o_.period_steps;
  if (bytes > o_.max_matrix_bytes) {
    throw std::invalid_argument(
        "RadauIIA: the Newton matrices of " + std::to_string(o_.period_steps) + " steps at " + std::to_string(nf) +
        " free speeds would take " + std::to_string(static_cast<long>(bytes / (1 << 20))) + " MiB, more than " +
        std::to_string(static_cast<long>(o_.max_matrix_bytes / (1 << 20))) + " MiB: take fewer steps a period");
  }
  period_.assign(o_.period_steps, NewtonMatrix{});
  loose_ = NewtonMatrix{};
  leads_.assign(o_.period_lead && !o_.smooth ? o_.period_steps : 0, Lead{});
  lead_ = nullptr;
  const int nu = s_.getNU(), nz = s_.getNZ();
  stages_.resize(nu, kStages);
  for (int i = 0; i < nu; ++i) stages_.row(i).setConstant(jacobian_.is_free(i) ? 0.0 : s_.getUDot()[i]);
  zdots_.resize(nz, kStages);
  for (int i = 0; i < nz; ++i) zdots_.row(i).setConstant(s_.getZDot()[i]);
  first_stages_ = stages_;
  h_previous_ = 0;
  attempts_ = 0;
}

void RadauIIA::set_stage(double h, int i) {
  const Tableau& t = tableau();
  const int nu = q0_.size();
  SimTK::Vector& q = s_.updQ();
  SimTK::Vector& u = s_.updU();
  for (int k = 0; k < nu; ++k) {
    double dq = 0, du = 0;
    for (int j = 0; j < kStages; ++j) {
      dq += t.a2(i, j) * stages_(k, j);
      du += t.a(i, j) * stages_(k, j);
    }
    q[k] = q0_[k] + t.c[i] * h * u0_[k] + h * h * dq;
    u[k] = u0_[k] + h * du;
  }
  s_.updTime() = t0_ + t.c[i] * h;
}

void RadauIIA::place(double h, int i) {
  set_stage(h, i);
  system_.prescribe(s_);
}

void RadauIIA::predict(double h) {
  if (!(h_previous_ > 0)) {
    stages_ = first_stages_;
    return;
  }
  // The previous step's collocation polynomial of the speeds, through its
  // start and its stages at -h_previous and (c_j - 1) h_previous from this
  // step's start, at c_i h; the accelerations that give those speeds. (The
  // speeds are smooth where the stiff components' accelerations are not.)
  const Tableau& t = tableau();
  double at[kStages + 1];
  at[0] = -h_previous_;
  for (int j = 0; j < kStages; ++j) at[j + 1] = (t.c[j] - 1) * h_previous_;
  const int nu = q0_.size();
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(nu, kStages);
  for (int i = 0; i < kStages; ++i) {
    const double x = t.c[i] * h;
    for (int j = 0; j <= kStages; ++j) {
      double l = 1;
      for (int m = 0; m <= kStages; ++m) {
        if (m != j) l *= (x - at[m]) / (at[j] - at[m]);
      }
      U.col(i) += l * previous_speeds_.col(j);
    }
  }
  for (int k = 0; k < nu; ++k) U.row(k).array() -= u0_[k];
  stages_ = U * t.ainv.transpose() / h;
}

void RadauIIA::make(double h, NewtonMatrix& m) {
  const Tableau& t = tableau();
  predict(h);
  if (h_previous_ > 0) {
    place(h, 1);  // the middle stage: the stiff directions' turn is shared by both ends
  } else {
    // The first step has no polynomial to predict its stages from (they
    // start at no acceleration): its matrix is the start's.
    s_.updTime() = t0_;
    s_.updQ() = q0_;
    s_.updU() = u0_;
    system_.prescribe(s_);
  }
  stats_.realizations += jacobian_.compute(system_, s_, Jq_, Ju_);
  ++stats_.jacobians;
  realized_ = false;
  const int nf = jacobian_.size();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(nf, nf);
  const double l0 = t.lambda0 * h;
  m.real.compute(I - l0 * l0 * Jq_ - l0 * Ju_);
  const Complex l1 = t.lambda1 * h;
  m.complex.compute(I.cast<Complex>() - (l1 * l1) * Jq_.cast<Complex>() - l1 * Ju_.cast<Complex>());
  stats_.factorizations += 2;
  m.h = h;
  m.attempt = attempts_;
  m.theta = 1;  // not seen yet
}

// d = the Newton correction for the residuals r (nf x 3, a column per
// stage): the blocks of (V^-1 (x) I) r solved, transformed back.
void RadauIIA::solve(const NewtonMatrix& m, const Eigen::MatrixXd& r, Eigen::MatrixXd& d) const {
  const Tableau& t = tableau();
  const Eigen::MatrixXcd rho = r.cast<Complex>() * t.Vinv.transpose();
  const Eigen::VectorXd w0 = m.real.solve(rho.col(0).real());
  const Eigen::VectorXcd w1 = m.complex.solve(rho.col(1));
  d.resize(r.rows(), kStages);
  for (int i = 0; i < kStages; ++i) {
    d.col(i) = t.V(i, 0).real() * w0 + 2 * (t.V(i, 1) * w1).real();
  }
}

// How far a change d of the free speeds' stage accelerations (nf x 3)
// moves the step's end, in tolerances: q by h^2 a^2 d, u by h a d (a speed
// error e adds h e to the next step's positions), each weighted.
double RadauIIA::end_move(double h, const Eigen::MatrixXd& d) const {
  const Tableau& t = tableau();
  double dmax = 0;
  for (int k = 0; k < d.rows(); ++k) {
    const double dq = t.a2.row(kStages - 1).dot(d.row(k)), du = t.a.row(kStages - 1).dot(d.row(k));
    dmax = std::max(dmax, h * h * std::max(std::abs(dq), std::abs(du)) * jacobian_.weight(k));
  }
  return dmax / o_.position_tolerance;
}

// The residuals r (nf x 3) of the stages_ at a step of h, every stage
// realized; the prescribed speeds' and the z states' derivatives kept.
bool RadauIIA::residuals(double h, Eigen::MatrixXd& r) {
  const int nf = jacobian_.size(), nu = q0_.size();
  r.resize(nf, kStages);
  for (int i = 0; i < kStages; ++i) {
    place(h, i);
    system_.realize(s_, SimTK::Stage::Acceleration);
    ++stats_.realizations;
    const SimTK::Vector& ud = s_.getUDot();
    if (!finite(ud)) return false;
    for (int k = 0; k < nf; ++k) r(k, i) = ud[jacobian_.index(k)] - stages_(jacobian_.index(k), i);
    for (int k = 0; k < nu; ++k) {
      if (!jacobian_.is_free(k)) stages_(k, i) = ud[k];  // prescribed speeds: their known udot
    }
    const SimTK::Vector& zd = s_.getZDot();
    for (int k = 0; k < zd.size(); ++k) zdots_(k, i) = zd[k];
  }
  realized_ = false;
  return true;
}

bool RadauIIA::iterate(double h, NewtonMatrix& m, const Lead* lead) {
  from_lead_ = lead != nullptr;
  if (lead) {
    stages_ = lead->stages;
  } else {
    predict(h);
  }
  Eigen::MatrixXd r, d;
  double previous = 0;
  for (int it = 1;; ++it) {
    if (!residuals(h, r)) return false;
    ++stats_.iterations;
    solve(m, r, d);
    for (int k = 0; k < d.rows(); ++k) stages_.row(jacobian_.index(k)) += d.row(k);
    const double norm = end_move(h, d);
    if (!std::isfinite(norm)) return false;
    if (it == 1) first_move_ = norm;
    if (it == 2) m.theta = norm / previous;
    // From the lead, a first correction within the tolerance ends the
    // iteration when the matrix contracts fast: near a periodic steady
    // state the lead is the step's own solution, and where corrections
    // vanish the collocation equations hold.
    if (lead && it == 1 && norm <= 1 && m.theta <= kLeadContraction) return true;
    const NewtonVerdict v = newton_verdict(o_, it, norm, previous);
    if (v != NewtonVerdict::more) return v == NewtonVerdict::converged;
    previous = norm;
  }
}

bool RadauIIA::attempt(double h, bool whole) {
  NewtonMatrix& m = whole && !period_.empty() ? period_[planned_ % o_.period_steps] : loose_;
  lead_ = whole && !leads_.empty() ? &leads_[planned_ % o_.period_steps] : nullptr;
  ++attempts_;
  if (!serves(m.h, h)) make(h, m);
  // The lead when it moved less between its last two visits than the
  // extrapolation missed by at its last (a transient far from periodic
  // keeps the extrapolation).
  if (lead_ && serves(lead_->h, h) && lead_->change < lead_->miss) {
    if (iterate(h, m, lead_)) return true;
  }
  if (iterate(h, m, nullptr)) return true;
  if (m.attempt == attempts_) return false;  // made for this very attempt
  make(h, m);
  return iterate(h, m, nullptr);
}

// The accepted step's stages as its lead for the next period, with how far
// they moved since the last and, from the extrapolation, how far it missed.
void RadauIIA::remember(double h, Lead& lead) const {
  if (lead.h > 0) {
    Eigen::MatrixXd d(jacobian_.size(), kStages);
    for (int k = 0; k < d.rows(); ++k) d.row(k) = stages_.row(jacobian_.index(k)) - lead.stages.row(jacobian_.index(k));
    lead.change = end_move(h, d);
  }
  if (!from_lead_) lead.miss = first_move_;
  lead.stages = stages_;
  lead.h = h;
}

void RadauIIA::accept(double h) {
  const Tableau& t = tableau();
  set_stage(h, kStages - 1);
  SimTK::Vector& z = s_.updZ();
  for (int i = 0; i < z.size(); ++i) z[i] = z0_[i] + h * t.a.row(kStages - 1).dot(zdots_.row(i));
  previous_speeds_.resize(u0_.size(), kStages + 1);
  for (int k = 0; k < u0_.size(); ++k) {
    previous_speeds_(k, 0) = u0_[k];
    for (int i = 0; i < kStages; ++i) previous_speeds_(k, i + 1) = u0_[k] + h * t.a.row(i).dot(stages_.row(k));
  }
  if (lead_) remember(h, *lead_);
  settle();
  h_previous_ = h;
}

}  // namespace flexcrank::simbody
