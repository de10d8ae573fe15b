#pragma once
/// @file
/// The interface shared by every solver of a linear second-order ODE with
/// time-periodic coefficients, M(t) x'' + C(t) x' + K(t) x = F(t).

#include <Eigen/Core>

namespace flexcrank::mechanism {

/// A linear second-order system with T-periodic coefficients.
class LinearPeriodicSystem {
 public:
  virtual ~LinearPeriodicSystem() = default;
  /// Number of unknowns.
  virtual int size() const = 0;
  /// Period T [s].
  virtual double period() const = 0;
  /// Coefficients at time t. The outputs are resized as needed.
  virtual void evaluate(double t, Eigen::MatrixXd& M, Eigen::MatrixXd& C, Eigen::MatrixXd& K,
                        Eigen::VectorXd& F) const = 0;
};

}  // namespace flexcrank::mechanism
