#pragma once
// Systems for the fixed-step integrators' tests: a mass m on a slider with
// a spring k, x(0) = 1, v(0) = 0, whose solution x = cos(w t) is known
// (their order and damping are measured on it); a damped pendulum whose
// pivot is shaken sideways at a prescribed sinusoid, nonlinear and with a
// periodic steady state; and a body on a ball joint, whose quaternion (4 q
// for 3 u) they refuse.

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

// A 1 m pendulum of 1 kg (point mass) under gravity, damped by c = 5 N m s
// at its pin, its pivot's sideways motion prescribed as 0.2 sin(w t) m at
// w = 10 rad/s (off its natural 3.13 rad/s): after the start's swing dies
// out (by about exp(-c T / (m l^2)) = 0.04 a period), it swings
// periodically with the pivot, about 0.2 rad each way, where sin(angle) is
// not the angle.
struct ShakenPendulum {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::MobilizedBody::Slider pivot;
  SimTK::MobilizedBody::Pin bob;
  double w = 10;
  ShakenPendulum()
      : pivot(matter.Ground(), SimTK::Transform(),
              SimTK::Body::Rigid(SimTK::MassProperties(0.1, SimTK::Vec3(0), SimTK::Inertia(0.01))), SimTK::Transform()),
        bob(pivot, SimTK::Transform(), SimTK::Body::Rigid(SimTK::MassProperties(1, SimTK::Vec3(0), SimTK::Inertia(0))),
            SimTK::Vec3(0, 1, 0)) {
    SimTK::Motion::Sinusoid(pivot, SimTK::Motion::Position, 0.2, w, 0);
    SimTK::Force::Gravity(forces, matter, -SimTK::YAxis, 9.81);
    SimTK::Force::MobilityLinearDamper(forces, bob, SimTK::MobilizerUIndex(0), 5.0);
    system.realizeTopology();
  }
  double period() const { return 2 * M_PI / w; }
  SimTK::State start() const {
    SimTK::State s = system.getDefaultState();
    bob.setOneQ(s, 0, 0.3);
    return s;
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
