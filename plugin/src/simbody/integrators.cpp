#include "flexcrank/simbody/integrators.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace flexcrank::simbody {

bool is_integrator(const std::string& name) {
  for (const char* n : kIntegrators) {
    if (name == n) return true;
  }
  return false;
}

std::string integrator_names(const char* sep) {
  std::string list;
  for (const char* n : kIntegrators) list += (list.empty() ? "" : sep) + std::string(n);
  return list;
}

std::unique_ptr<SimTK::Integrator> make_integrator(const std::string& name, const SimTK::System& sys) {
  using namespace SimTK;
  if (name == "rk-merson") return std::make_unique<RungeKuttaMersonIntegrator>(sys);
  if (name == "rk3") return std::make_unique<RungeKutta3Integrator>(sys);
  if (name == "rk-feldberg") return std::make_unique<RungeKuttaFeldbergIntegrator>(sys);
  if (name == "rk2") return std::make_unique<RungeKutta2Integrator>(sys);
  if (name == "cpodes") return std::make_unique<CPodesIntegrator>(sys, CPodes::BDF, CPodes::Newton);
  if (name == "verlet") return std::make_unique<VerletIntegrator>(sys);
  if (name == "semi-explicit-euler2") return std::make_unique<SemiExplicitEuler2Integrator>(sys);
  if (name == "explicit-euler") return std::make_unique<ExplicitEulerIntegrator>(sys);
  throw std::invalid_argument("expected an integrator among " + integrator_names(", ") + ", got '" + name + "'");
}

void add_stats(IntegratorStats& st, const SimTK::Integrator& integrator) {
  st.steps += integrator.getNumStepsTaken();
  st.attempts += integrator.getNumStepsAttempted();
  st.realizations += integrator.getNumRealizations();
  st.error_test_failures += integrator.getNumErrorTestFailures();
  st.projections += integrator.getNumProjections();
  st.iterations += integrator.getNumIterations();
  st.convergence_failures += integrator.getNumConvergenceTestFailures();
}

void add_stats(IntegratorStats& st, const IntegratorStats& more) {
  st.steps += more.steps;
  st.attempts += more.attempts;
  st.realizations += more.realizations;
  st.error_test_failures += more.error_test_failures;
  st.projections += more.projections;
  st.iterations += more.iterations;
  st.convergence_failures += more.convergence_failures;
  for (auto [total, part] : {std::pair{&st.jacobians, more.jacobians},
                             {&st.factorizations, more.factorizations},
                             {&st.halvings, more.halvings}}) {
    if (part >= 0) *total = std::max(*total, 0L) + part;
  }
  if (st.warnings == 0) st.first_warning = more.first_warning;
  st.warnings += more.warnings;
}

void set_accuracy(SimTK::Integrator& integrator, double accuracy) {
  integrator.setAccuracy(accuracy);
  integrator.setConstraintTolerance(kConstraintToleranceFactor * accuracy);
}

std::unique_ptr<SimTK::CPodesIntegrator> make_cpodes(const SimTK::System& sys, double accuracy) {
  auto integrator = std::make_unique<SimTK::CPodesIntegrator>(sys, SimTK::CPodes::BDF, SimTK::CPodes::Newton);
  set_accuracy(*integrator, accuracy);
  return integrator;
}

StderrCapture::StderrCapture() : file_(std::tmpfile()), keep_(std::getenv("FLEXCRANK_KEEP_STDERR") != nullptr) {}

StderrCapture::~StderrCapture() {
  stop();
  if (file_) std::fclose(file_);
}

void StderrCapture::start() {
  if (on_ || !file_ || keep_) return;
  std::fflush(stderr);
  saved_ = ::dup(2);
  if (saved_ < 0) return;
  ::dup2(::fileno(file_), 2);
  on_ = true;
}

void StderrCapture::stop() {
  if (!on_) return;
  std::fflush(stderr);
  ::dup2(saved_, 2);
  ::close(saved_);
  saved_ = -1;
  on_ = false;
}

int StderrCapture::lines() const {
  if (!file_) return 0;
  std::fflush(file_);
  std::rewind(file_);
  int n = 0, c, last = '\n';
  while ((c = std::fgetc(file_)) != EOF) {
    if (c == '\n') ++n;
    last = c;
  }
  std::fseek(file_, 0, SEEK_END);
  return n + (last != '\n' ? 1 : 0);
}

std::string StderrCapture::first_line() const {
  if (!file_) return "";
  std::fflush(file_);
  std::rewind(file_);
  std::string line;
  int c;
  while ((c = std::fgetc(file_)) != EOF && c != '\n') line += static_cast<char>(c);
  std::fseek(file_, 0, SEEK_END);
  return line;
}

}  // namespace flexcrank::simbody
