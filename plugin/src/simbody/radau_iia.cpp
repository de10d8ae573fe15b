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

bool RadauIIA::iterate(double h, const NewtonMatrix& m) {
  const Tableau& t = tableau();
  const int nf = jacobian_.size(), nu = q0_.size();
  predict(h);
  Eigen::MatrixXd r(nf, kStages), d;
  double previous = 0;
  for (int it = 1;; ++it) {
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
    ++stats_.iterations;
    solve(m, r, d);
    // What the correction moves at the step's end: q by h^2 a^2 d, u by
    // h a d (a speed error e adds h e to the next step's positions).
    double dmax = 0;
    for (int k = 0; k < nf; ++k) {
      double dq = 0, du = 0;
      for (int j = 0; j < kStages; ++j) {
        stages_(jacobian_.index(k), j) += d(k, j);
        dq += t.a2(kStages - 1, j) * d(k, j);
        du += t.a(kStages - 1, j) * d(k, j);
      }
      dmax = std::max(dmax, h * h * std::max(std::abs(dq), std::abs(du)) * jacobian_.weight(k));
    }
    const double norm = dmax / o_.position_tolerance;
    if (!std::isfinite(norm)) return false;
    const NewtonVerdict v = newton_verdict(o_, it, norm, previous);
    if (v != NewtonVerdict::more) return v == NewtonVerdict::converged;
    previous = norm;
  }
}

bool RadauIIA::attempt(double h, bool whole) {
  NewtonMatrix& m = whole && !period_.empty() ? period_[planned_ % o_.period_steps] : loose_;
  ++attempts_;
  if (!(m.h > 0) || std::abs(h - m.h) > kStepMismatch * m.h) make(h, m);
  if (iterate(h, m)) return true;
  if (m.attempt == attempts_) return false;  // made for this very attempt
  make(h, m);
  return iterate(h, m);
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
  settle();
  h_previous_ = h;
}

}  // namespace flexcrank::simbody
