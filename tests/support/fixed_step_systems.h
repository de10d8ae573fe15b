#pragma once
// Systems for the fixed-step integrators' tests: a mass m on a slider with
// a spring k, x(0) = 1, v(0) = 0, whose solution x = cos(w t) is known
// (their order and damping are measured on it), and a body on a ball joint,
// whose quaternion (4 q for 3 u) they refuse.

#include <cmath>

#include <Simbody.h>
#include <gtest/gtest.h>

#include "flexcrank/simbody/fixed_step.h"

namespace flexcrank::testing {

struct Oscillator {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Slider body;
  double m = 2, k = 800;  // w = 20 rad/s
  explicit Oscillator(double stiffness = 800)
      : body(matter.Ground(), SimTK::Transform(),
             SimTK::Body::Rigid(SimTK::MassProperties(2, SimTK::Vec3(0), SimTK::Inertia(1))), SimTK::Transform()),
        k(stiffness) {
    SimTK::Force::MobilityLinearSpring(forces, body, SimTK::MobilizerQIndex(0), k, 0);
    system.realizeTopology();
  }
  double w() const { return std::sqrt(k / m); }
  double period() const { return 2 * M_PI / w(); }
  SimTK::State start() const {
    SimTK::State s = system.getDefaultState();
    body.setOneQ(s, 0, 1);
    return s;
  }
  // |(x, v / w) - (cos w t, -sin w t)| at the integrator's state.
  double error(simbody::FixedStepIntegrator& integrator) const {
    const SimTK::State& s = integrator.state();
    const double t = s.getTime(), x = body.getOneQ(s, 0), v = body.getOneU(s, 0);
    return std::hypot(x - std::cos(w() * t), v / w() + std::sin(w() * t));
  }
  // The error at t = 5 T / 4 (x = 0: the phase error shows) after steps of
  // T / n from the start.
  double error_after_a_period(simbody::FixedStepIntegrator& integrator, int n) const {
    integrator.initialize(start());
    EXPECT_TRUE(integrator.step_to(1.25 * period(), period() / n)) << integrator.message();
    EXPECT_EQ(integrator.stats().steps, 5 * n / 4);
    return error(integrator);
  }
};

struct BallJoint {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::MobilizedBody::Ball ball;
  BallJoint()
      : ball(matter.Ground(), SimTK::Transform(),
             SimTK::Body::Rigid(SimTK::MassProperties(1, SimTK::Vec3(0, -1, 0), SimTK::Inertia(2))),
             SimTK::Transform()) {
    system.realizeTopology();
  }
};

}  // namespace flexcrank::testing
