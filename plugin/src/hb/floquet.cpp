#include "flexcrank/hb/floquet.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "flexcrank/hb/radau.h"

namespace flexcrank::hb {

FloquetResult floquet_fixed_steps(const mechanism::LinearPeriodicSystem& sys, int steps) {
  const double T = sys.period();
  if (!(std::isfinite(T) && T > 0)) {
    std::ostringstream os;
    os << "Floquet analysis needs a finite period, got T = " << T << " s (crank speed too small)";
    throw std::runtime_error(os.str());
  }
  const Eigen::MatrixXd Phi = monodromy(sys, steps);
  FloquetResult r;
  r.steps = steps;
  r.multipliers = monodromy_multipliers(Phi);
  r.max_multiplier = r.multipliers.cwiseAbs().maxCoeff();
  r.exponent = std::log(r.max_multiplier) / sys.period();
  r.stable = r.max_multiplier < 1.0;
  return r;
}

Eigen::VectorXcd monodromy_multipliers(const Eigen::MatrixXd& Phi, int real_iterations) {
  Eigen::EigenSolver<Eigen::MatrixXd> es;
  if (real_iterations > 0) es.setMaxIterations(real_iterations);
  es.compute(Phi, false);
  if (es.info() == Eigen::Success) return es.eigenvalues();
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> ces(Phi.cast<std::complex<double>>(), false);
  if (ces.info() != Eigen::Success) {
    throw std::runtime_error("floquet: the eigenvalues of the monodromy matrix did not converge");
  }
  return ces.eigenvalues();
}

int initial_floquet_steps(double omega, double T) {
  const double want = std::abs(omega) * T / 0.3;
  int steps = 32;
  while (steps < 4096 && steps < want) steps *= 2;
  return steps;
}

FloquetResult floquet(const mechanism::LinearPeriodicSystem& sys, int steps, double tolerance) {
  FloquetResult coarse = floquet_fixed_steps(sys, steps);
  while (true) {
    FloquetResult fine = floquet_fixed_steps(sys, 2 * coarse.steps);
    fine.error_estimate = std::abs(fine.max_multiplier - coarse.max_multiplier);
    fine.converged = fine.error_estimate <= tolerance * std::max(1.0, fine.max_multiplier);
    if (fine.converged || !std::isfinite(fine.error_estimate) || 2 * fine.steps > kMaxFloquetSteps) {
      return fine;
    }
    coarse = fine;
  }
}

}  // namespace flexcrank::hb
