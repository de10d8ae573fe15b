#include "flexcrank/hb/target_error.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "flexcrank/hb/harmonic_balance.h"

namespace flexcrank::hb {

namespace {

// The response's harmonics fall in pairs like ~1.7 rho^(2 ceil(H/2))
// (measured: flexcrank workprecision), so truncation after H costs about
// 2 rho^H: smallest H with that below tolerance / 2 (the largest lambda
// decides).
void choose_harmonics(const std::vector<TargetCase>& cases, double tolerance, TargetChoice& c) {
  for (const TargetCase& tc : cases) {
    const double lambda = tc.kinematics.lambda(), rho = lambda / (1 + std::sqrt(1 - lambda * lambda));
    const int H = default_harmonics(lambda, rho * tolerance / 4);
    if (H >= c.harmonics) {
      c.harmonics = H;
      c.truncation_error = std::max(c.truncation_error, 2 * std::pow(rho, H));
    }
  }
}

// What a joint choice solves: the models of the cases and psi_1's harmonic
// amplitudes of their steady states.
class CaseSolver {
 public:
  CaseSolver(const fe::BeamSection& section, mechanism::Kinematics kinematics, int harmonics)
      : section_(section), kinematics_(kinematics), harmonics_(harmonics) {}

  mechanism::PeriodicModel model(const TargetCase& tc, int elements, int modes) const {
    mechanism::PeriodicModelOptions mo = tc.options;
    mo.modes = modes;
    return mechanism::PeriodicModel(fe::RodMesh(section_, tc.kinematics.L(), elements), tc.kinematics, mo);
  }
  Eigen::VectorXd psi1(const mechanism::PeriodicModel& m, double Omega) const {
    const HbResult r = HarmonicBalance(m, kinematics_, harmonics_).solve(Omega);
    if (r.status != HbStatus::ok) {
      throw std::runtime_error("target error: harmonic balance failed on " + std::to_string(m.mesh().elements()) +
                               " elements");
    }
    return Eigen::VectorXd(r.solution.harmonic_amplitudes().col(r.solution.find("psi_1")));
  }

 private:
  const fe::BeamSection& section_;
  mechanism::Kinematics kinematics_;
  int harmonics_;
};

// The cheapest mesh of one case meeting tolerance / 2 (met), or the last
// one tried. a[j] is mesh 2^j. Each solved triple (m, 2m, 4m) gives the
// order p and the error C n^-p of all three meshes: m: d1 / (1 - 2^-p),
// 2m: d1 / (2^p - 1), 4m: d2 / (2^p - 1) (d1 = |a_m - a_2m|,
// d2 = |a_2m - a_4m|).
struct MeshEstimate {
  int elements = 0;
  double error = 0, order = 0;  // of `elements`
  bool met = false;
};
MeshEstimate cheapest_mesh(const CaseSolver& solver, const TargetCase& tc, double tolerance) {
  MeshEstimate best;
  std::vector<Eigen::VectorXd> a = {solver.psi1(solver.model(tc, 1, 0), tc.Omega),
                                    solver.psi1(solver.model(tc, 2, 0), tc.Omega)};
  for (int M = 4; M <= 64 && !best.met; M *= 2) {
    a.push_back(solver.psi1(solver.model(tc, M, 0), tc.Omega));
    const size_t j = a.size() - 3;
    const double d1 = (a[j] - a[j + 1]).cwiseAbs().maxCoeff(), d2 = (a[j + 1] - a[j + 2]).cwiseAbs().maxCoeff();
    const double scale = a[j + 2].cwiseAbs().maxCoeff();
    const double p = d2 > 0 && d1 > 0 ? std::clamp(std::log2(d1 / d2), 1.0, 6.0) : 6.0;
    const double q = std::pow(2.0, p);
    const double estimate[3] = {d1 / (1 - 1 / q) / scale, d1 / (q - 1) / scale, d2 / (q - 1) / scale};
    for (int i = 0; i < 3 && !best.met; ++i) {
      best = {(M / 4) << i, estimate[i], p, estimate[i] <= tolerance / 2};
    }
  }
  return best;
}

// Modal reduction: the fewest modes meeting every case's slack, if that
// model has fewer coordinates than the full one (in every case).
void choose_modes(const CaseSolver& solver, const std::vector<TargetCase>& cases, const std::vector<double>& slack,
                  TargetChoice& c) {
  std::vector<Eigen::VectorXd> reference;
  std::vector<int> full_size;
  for (const TargetCase& tc : cases) {
    const mechanism::PeriodicModel full = solver.model(tc, c.elements, 0);
    full_size.push_back(full.size());
    reference.push_back(solver.psi1(full, tc.Omega));
  }
  c.coordinates = *std::max_element(full_size.begin(), full_size.end());
  for (int modes = 1; modes < 3 * c.elements - 1; ++modes) {
    bool ok = true, smaller = true;
    double worst = 0;
    int size = 0;
    for (size_t w = 0; w < cases.size() && ok && smaller; ++w) {
      const mechanism::PeriodicModel m = solver.model(cases[w], c.elements, modes);
      size = std::max(size, m.size());
      smaller = m.size() < full_size[w];
      if (!smaller) break;
      const double err =
          (solver.psi1(m, cases[w].Omega) - reference[w]).cwiseAbs().maxCoeff() / reference[w].cwiseAbs().maxCoeff();
      worst = std::max(worst, err);
      ok = err <= slack[w];
    }
    if (!smaller) break;
    if (ok) {
      c.modes = modes;
      c.reduction_error = worst;
      c.coordinates = size;
      break;
    }
  }
}

}  // namespace

TargetChoice choose_for_target_error(const fe::BeamSection& section, const mechanism::SliderCrankKinematics& k,
                                     const mechanism::PeriodicModelOptions& options, double Omega,
                                     mechanism::Kinematics kinematics, double tolerance) {
  return choose_for_target_error(section, {TargetCase{k, options, Omega}}, kinematics, tolerance);
}

TargetChoice choose_for_target_error(const fe::BeamSection& section, const std::vector<TargetCase>& cases,
                                     mechanism::Kinematics kinematics, double tolerance) {
  if (cases.empty()) throw std::invalid_argument("target error: no case");
  TargetChoice c;
  choose_harmonics(cases, tolerance, c);
  const CaseSolver solver(section, kinematics, c.harmonics);
  // The cheapest mesh that passes wins; over the cases, the finest of those.
  std::vector<MeshEstimate> per(cases.size());
  for (size_t w = 0; w < cases.size(); ++w) {
    per[w] = cheapest_mesh(solver, cases[w], tolerance);
    if (!per[w].met) {
      c.elements = per[w].elements;
      c.discretization_error = per[w].error;
      c.order = per[w].order;
      return c;  // met = false
    }
    if (per[w].elements >= c.elements) {
      c.elements = per[w].elements;
      c.order = per[w].order;
    }
  }
  c.met = true;
  // Each case's estimate carried to the common (finest) mesh: C n^-p.
  std::vector<double> slack(cases.size());
  for (size_t w = 0; w < cases.size(); ++w) {
    const double e = per[w].error * std::pow(double(per[w].elements) / c.elements, per[w].order);
    c.discretization_error = std::max(c.discretization_error, e);
    slack[w] = tolerance / 2 - e;
  }
  choose_modes(solver, cases, slack, c);
  return c;
}

std::vector<TargetCase> target_cases(const mechanism::SliderCrankKinematics& kinematics,
                                     const mechanism::PeriodicModelOptions& options, const std::vector<double>& omegas,
                                     const std::vector<double>& lambdas,
                                     const std::vector<fe::BoundaryCondition>& ends) {
  const std::vector<double> ls = lambdas.empty() ? std::vector<double>{kinematics.lambda()} : lambdas;
  const std::vector<fe::BoundaryCondition> bcs = ends.empty() ? std::vector<fe::BoundaryCondition>{options.bc} : ends;
  std::vector<TargetCase> cases;
  for (double l : ls) {
    const mechanism::SliderCrankKinematics k =
        lambdas.empty() ? kinematics : mechanism::SliderCrankKinematics(l * kinematics.L(), kinematics.L());
    for (fe::BoundaryCondition bc : bcs) {
      mechanism::PeriodicModelOptions o = options;
      o.bc = bc;
      for (double W : omegas) cases.push_back({k, o, W});
    }
  }
  return cases;
}

}  // namespace flexcrank::hb
