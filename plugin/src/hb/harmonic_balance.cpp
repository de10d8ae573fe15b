#include "flexcrank/hb/harmonic_balance.h"

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

#include "flexcrank/hb/fourier.h"
#include "internal.h"

namespace flexcrank::hb {

using cd = std::complex<double>;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using mechanism::Kinematics;

double coefficient_decay_rate(double lambda) {
  return lambda / (1.0 + std::sqrt(1.0 - lambda * lambda));
}

int alias_free_samples(double lambda, int J, int minimum) {
  const double rho = coefficient_decay_rate(lambda);
  const int margin = static_cast<int>(std::ceil(std::log(1e-17) / std::log(rho))) + 1;
  return next_power_of_two(std::max({minimum, 2 * J + 2, J + margin}));
}

int default_harmonics(double lambda, double tolerance) {
  const double rho = coefficient_decay_rate(lambda);
  if (!(rho > 0 && rho < 1) || !(tolerance > 0 && tolerance < 1)) return 64;
  const int H = static_cast<int>(std::ceil(std::log(tolerance) / std::log(rho))) - 1;
  return std::min(64, std::max(2, H));
}

SolvePlan plan_solve(const std::vector<int>& group_sizes, int entries, int H, Kinematics k) {
  double N = 0, cubes = 0, squares = 0, largest = 0;
  const double R = 2.0 * H + 1;
  for (int n : group_sizes) {
    const double b = R * n;
    N += n;
    cubes += b * b * b;
    squares += b * b;
    largest = std::max(largest, b);
  }
  const bool exact = k == Kinematics::exact;
  const double J1 = exact ? 2.0 * H + 1 : 2.0;  // coefficient harmonics 0..J
  const double nnz = entries;
  // Both: combining the coefficients' powers of Omega (9 series, complex).
  const double combine = 9 * 8 * J1 * nnz;
  SolvePlan p;
  p.harmonic_major_flops = combine + 19.0 * H * N * N * N + 6 * J1 * N * N + (exact ? 7 * 24 * R * (H + 1) * N * N : 0);
  const double coupled = exact ? R : 3.0;  // harmonics m coupled to each k
  p.node_major_flops = combine + 5.0 * cubes + nnz * (H + 1) * coupled * 40;
  const double c = 16, d = 8;                          // bytes per complex and per real
  const double coefficients = (9 + 3) * J1 * nnz * c;  // stored, and per Omega
  p.harmonic_major_bytes = coefficients + 3 * J1 * N * N * c + 3 * (H + 1) * N * N * c + std::pow(R * N, 2) * c;
  p.node_major_bytes = coefficients + (3 + 4) * squares * d + 6 * largest * largest * d;
  p.ordering = p.node_major_flops < p.harmonic_major_flops ? Ordering::node_major : Ordering::harmonic_major;
  return p;
}

SolvePlan plan_solve(int N, bool nodal, int H, Kinematics k) {
  // The groups HarmonicBalance finds (find_pattern): the first coordinate
  // alone, then whatever it couples to, and so on: a node's three dofs for
  // nodal coordinates, all the rest for modal ones.
  std::vector<int> sizes;
  if (N > 0) sizes.push_back(1);
  for (int left = N - 1; left > 0; left -= sizes.back()) sizes.push_back(nodal ? std::min(3, left) : left);
  double entries = 0;
  for (size_t g = 0; g < sizes.size(); ++g) {
    entries += double(sizes[g]) * sizes[g] + (g + 1 < sizes.size() ? 2.0 * sizes[g] * sizes[g + 1] : 0.0);
  }
  return plan_solve(sizes, static_cast<int>(std::min(entries, 2e9)), H, k);
}

double estimate_memory_bytes(int N, bool nodal, int H, Kinematics k) {
  return plan_solve(N, nodal, H, k).bytes();
}

double estimate_cpu_seconds(int N, bool nodal, int H, Kinematics k, bool floquet) {
  constexpr double kFlopRate = 3e9;  // [flop/s] the lowest rate bench_hb measures (docs/benchmarks.md)
  const double n3 = std::max(1.0, std::pow(N / 12.0, 3));
  const double hb = H > 0 ? plan_solve(N, nodal, H, k).flops() / kFlopRate : 0.0;  // H = 0: Floquet only
  return 2 * (hb + (floquet ? 2.3e-3 * n3 : 0.0));
}

const char* to_string(Ordering o) {
  switch (o) {
    case Ordering::automatic:
      return "automatic";
    case Ordering::harmonic_major:
      return "harmonic-major";
    case Ordering::node_major:
      return "node-major";
  }
  return "?";
}

const char* to_string(HbStatus s) {
  switch (s) {
    case HbStatus::ok:
      return "ok";
    case HbStatus::singular:
      return "singular";
    case HbStatus::non_finite:
      return "non-finite";
  }
  return "?";
}

HarmonicBalance::HarmonicBalance(const mechanism::PeriodicModel& model, Kinematics k, int harmonics, Ordering ordering)
    : model_(model), k_(k), H_(harmonics), J_(0), N_(model.size()), samples_(0) {
  if (harmonics < 1 || harmonics > 64) {
    throw std::invalid_argument("harmonic balance: harmonics must be in 1..64, got " + std::to_string(harmonics));
  }
  // Coefficient harmonics needed: |k - m| <= 2H (exact); 1 (linear: the
  // first-order coefficients are c + d cos(theta) + e sin(theta)).
  J_ = k == Kinematics::linear ? 1 : 2 * H_;
  samples_ = alias_free_samples(model.kinematics().lambda(), J_, 16);
  find_pattern();
  transform_coefficients();
  std::vector<int> sizes;
  for (size_t g = 0; g + 1 < group_start_.size(); ++g) sizes.push_back(group_start_[g + 1] - group_start_[g]);
  plan_ = plan_solve(sizes, static_cast<int>(entries_.size()), H_, k_);
  if (ordering != Ordering::automatic) plan_.ordering = ordering;
}

// entries_ and group_start_ from the terms' non-zeros (made symmetric).
// Groups: the first coordinate alone; each next group ends past the last
// column any earlier row couples to, so that every coupling lies within a
// group or between neighbouring groups.
void HarmonicBalance::find_pattern() {
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> nz =
      Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(N_, N_, false);
  for (const auto* group : {&model_.mass_terms(), &model_.damping_terms(), &model_.stiffness_terms()}) {
    for (const mechanism::MatrixTerm& term : *group) nz = nz || (term.B.array() != 0.0);
  }
  nz = nz || nz.transpose();
  entries_.clear();
  std::vector<int> last(static_cast<size_t>(N_), 0);
  for (int i = 0; i < N_; ++i) {
    for (int j = 0; j < N_; ++j) {
      if (!nz(i, j)) continue;
      entries_.push_back({i, j});
      last[static_cast<size_t>(i)] = j;
    }
  }
  group_start_ = {0};
  int reach = 0;
  while (group_start_.back() < N_) {
    const int from = group_start_.size() == 1 ? 0 : group_start_[group_start_.size() - 2];
    for (int i = from; i < group_start_.back(); ++i) reach = std::max(reach, last[static_cast<size_t>(i)] + 1);
    group_start_.push_back(std::min(N_, std::max(group_start_.back() + 1, reach)));
  }
}

// Samples every scalar coefficient once and transforms it.
void HarmonicBalance::transform_coefficients() {
  std::vector<mechanism::KinematicScalars> s(static_cast<size_t>(samples_));
  for (int i = 0; i < samples_; ++i) {
    s[static_cast<size_t>(i)] = model_.scalars(2.0 * M_PI * i / samples_, k_);
  }
  auto harmonics_of = [&](const mechanism::Coefficient& c) {
    std::vector<double> v(static_cast<size_t>(samples_));
    for (int i = 0; i < samples_; ++i) v[static_cast<size_t>(i)] = c.value(s[static_cast<size_t>(i)], k_);
    const std::vector<cd> h = real_harmonics(v, J_);
    return Eigen::Map<const VectorXcd>(h.data(), static_cast<Eigen::Index>(h.size())).eval();
  };
  const Eigen::Index nnz = static_cast<Eigen::Index>(entries_.size());
  const std::vector<mechanism::MatrixTerm>* groups[3] = {&model_.mass_terms(), &model_.damping_terms(),
                                                         &model_.stiffness_terms()};
  VectorXd values(nnz);
  for (int g = 0; g < 3; ++g) {
    for (const mechanism::MatrixTerm& term : *groups[g]) {
      MatrixXcd& dst = coef_[g][static_cast<size_t>(term.c.omega_power)];
      if (dst.size() == 0) dst.setZero(J_ + 1, nnz);
      for (Eigen::Index e = 0; e < nnz; ++e)
        values(e) = term.B(entries_[static_cast<size_t>(e)][0], entries_[static_cast<size_t>(e)][1]);
      dst.noalias() += harmonics_of(term.c) * values.transpose().cast<cd>();
    }
  }
  force_.assign(static_cast<size_t>(H_) + 1, VectorXcd::Zero(N_));
  for (const mechanism::VectorTerm& term : model_.force_terms()) {
    if (term.c.omega_power != 2) throw std::logic_error("harmonic balance: force not ~ Omega^2");
    const VectorXcd h = harmonics_of(term.c);
    for (int j = 0; j <= std::min(H_, J_); ++j) force_[static_cast<size_t>(j)] += h(j) * term.b.cast<cd>();
  }
}

HarmonicBalance::Blocks HarmonicBalance::combine(double Omega) const {
  Blocks b;
  b.Omega = Omega;
  const double pw[3] = {1.0, Omega, Omega * Omega};
  MatrixXcd* out[3] = {&b.M, &b.C, &b.K};
  for (int g = 0; g < 3; ++g) {
    out[g]->setZero(J_ + 1, static_cast<Eigen::Index>(entries_.size()));
    for (int p = 0; p < 3; ++p) {
      const MatrixXcd& c = coef_[g][static_cast<size_t>(p)];
      if (c.size() != 0) *out[g] += pw[p] * c;
    }
  }
  b.F.resize(static_cast<size_t>(H_) + 1);
  for (int k = 0; k <= H_; ++k) b.F[static_cast<size_t>(k)] = pw[2] * force_[static_cast<size_t>(k)];
  return b;
}

Eigen::MatrixXd rows_of(const std::vector<VectorXcd>& X) {
  const Eigen::Index H = static_cast<Eigen::Index>(X.size()) - 1, N = X[0].size();
  MatrixXd rows(2 * H + 1, N);
  rows.row(0) = X[0].real().transpose();
  for (Eigen::Index k = 1; k <= H; ++k) {
    rows.row(2 * k - 1) = -2.0 * X[static_cast<size_t>(k)].imag().transpose();
    rows.row(2 * k) = 2.0 * X[static_cast<size_t>(k)].real().transpose();
  }
  return rows;
}

HbResult HarmonicBalance::solve(double Omega) const {
  if (!(std::isfinite(Omega) && Omega > 0)) {
    std::ostringstream os;
    os.precision(17);
    os << "harmonic balance: Omega must be finite and > 0, got " << Omega;
    throw std::invalid_argument(os.str());
  }
  const Blocks b = combine(Omega);
  HbResult result;
  MatrixXd rows;
  if (plan_.ordering == Ordering::node_major) {
    result = solve_node_major(b, rows);
  } else {
    std::vector<VectorXcd> X;
    result = solve_harmonic_major(b, X);
    if (result.status == HbStatus::ok) rows = rows_of(X);
  }
  if (result.status == HbStatus::ok) report(result, rows);
  return result;
}

void HarmonicBalance::report(HbResult& result, const MatrixXd& rows) const {
  PeriodicSolution& s = result.solution;
  s.harmonics = H_;
  s.names = model_.dofs().names;
  s.coefficients = model_.reduced() ? model_.to_dofs(rows) : rows;  // reduced coordinates -> dofs x
  if (!s.coefficients.allFinite()) result.status = HbStatus::non_finite;
}

}  // namespace flexcrank::hb
