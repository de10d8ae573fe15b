#pragma once
/// @file
/// Simbody's integrators by name, and the settings every flexcrank run gives
/// them: the accuracy, and a constraint tolerance tied to it.
///
/// Simbody's constraint tolerance is absolute (metres for the slider and pin
/// conditions here) while the rod's deformation is ~1e-6 of its length:
/// with the default (tolerance = accuracy) the constraint drift is a fair part
/// of the deformation and CPodes fails its error test once a slider body is
/// coupled. So the tolerance is kConstraintToleranceFactor * accuracy.

#include <cstdio>
#include <memory>
#include <string>

#include <Simbody.h>

namespace flexcrank::simbody {

/// Names accepted by make_integrator().
inline constexpr const char* kIntegrators[] = {"rk-merson", "rk3",    "rk-feldberg",          "rk2",
                                               "cpodes",    "verlet", "semi-explicit-euler2", "explicit-euler"};

/// Whether name is one of kIntegrators.
bool is_integrator(const std::string& name);
/// The names of kIntegrators joined by sep.
std::string integrator_names(const char* sep);

/// Constraint tolerance [m] per unit of integrator accuracy (file comment).
inline constexpr double kConstraintToleranceFactor = 1e-4;

/// The integrator called `name` (one of kIntegrators; CPodes as BDF with
/// Newton iterations, Simbody's only stiff integrator) on sys, not yet
/// initialized. @throws std::invalid_argument for another name.
std::unique_ptr<SimTK::Integrator> make_integrator(const std::string& name, const SimTK::System& sys);

/// Error-controlled stepping at `accuracy` (relative), with the constraint
/// tolerance kConstraintToleranceFactor * accuracy.
void set_accuracy(SimTK::Integrator& integrator, double accuracy);

/// CPodes (BDF, Newton) at `accuracy`, as set_accuracy() sets it.
std::unique_ptr<SimTK::CPodesIntegrator> make_cpodes(const SimTK::System& sys, double accuracy);

/// Integrator work over a run (all its integrations).
struct IntegratorStats {
  long steps = 0, attempts = 0, realizations = 0, error_test_failures = 0, projections = 0;
  /// The integrator's corrector (Newton) iterations and the steps its
  /// corrector failed to converge on (rejected steps are attempts - steps).
  long iterations = 0, convergence_failures = 0;
  /// Finite-difference Jacobians (generalized-alpha's, and CPodes' in the
  /// planar runs, which drive it directly); generalized-alpha only: its
  /// Newton-matrix factorizations and halved steps. -1 where the integrator
  /// does not say (Simbody's integrators).
  long jacobians = -1, factorizations = -1, halvings = -1;
  int warnings = 0;           ///< lines CPodes printed (captured)
  std::string first_warning;  ///< the first of them, if any
};
/// Adds a Simbody integrator's counts since its initialize() to st.
void add_stats(IntegratorStats& st, const SimTK::Integrator& integrator);
/// Adds another run's counts to st (the first warning kept).
void add_stats(IntegratorStats& st, const IntegratorStats& more);

/// Keeps what the process writes on stderr (file descriptor 2) while
/// capturing: CPodes prints its warnings there and Simbody offers no hook
/// for them. Wrap each integrator call in start() / stop() and nothing
/// else (a progress bar drawn in between still reaches the terminal).
/// Not thread-safe across threads writing stderr; one capture at a time.
/// A crash inside a capture (a sanitizer's report, say) would lose its
/// message: with FLEXCRANK_KEEP_STDERR set in the environment nothing is
/// captured.
class StderrCapture {
 public:
  StderrCapture();
  ~StderrCapture();
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;
  void start();
  void stop();
  /// Lines captured so far, and the first of them (without its newline).
  int lines() const;
  std::string first_line() const;

 private:
  std::FILE* file_ = nullptr;
  int saved_ = -1;
  bool on_ = false, keep_ = false;
};

}  // namespace flexcrank::simbody
