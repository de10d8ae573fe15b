#include "support/corotational_slider_crank.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "flexcrank/simbody/integrators.h"

namespace flexcrank::simbody {

using namespace SimTK;

namespace {

// The piston load on the slider (or on node B without a slider body): gas
// force and Coulomb friction (header).
class PistonForce : public Force::Custom::Implementation {
 public:
  PistonForce(const CorotationalSliderCrank& m, const MobilizedBody& piston) : m_(m), piston_(piston) {}
  void calcForce(const State& s, Vector_<SpatialVec>& bodyForces, Vector_<Vec3>&, Vector&) const override {
    const MobilizedBody& P = piston_;
    const double theta = m_.crank().getOneQ(s, 0);
    const double v = P.getBodyOriginVelocity(s)[0];
    double F = -m_.gas_force(theta);
    const CorotationalSliderCrankOptions& o = m_.options();
    if (o.friction > 0) F += -o.friction * std::abs(m_.normal_force(s)) * std::tanh(v / o.friction_speed);
    P.applyBodyForce(s, SpatialVec(Vec3(0), Vec3(F, 0, 0)), bodyForces);
  }
  Real calcPotentialEnergy(const State&) const override { return 0; }

 private:
  const CorotationalSliderCrank& m_;
  MobilizedBody piston_;
};

// Integrates the powers into four z states (drive, gas, friction work and
// the dissipated energy) with the integrator's own error control.
class WorkLedger : public Force::Custom::Implementation {
 public:
  WorkLedger(const CorotationalSliderCrank& m, const GeneralForceSubsystem& forces, ZIndex& z)
      : m_(m), forces_(forces), z_(z) {}
  void calcForce(const State&, Vector_<SpatialVec>&, Vector_<Vec3>&, Vector&) const override {}
  Real calcPotentialEnergy(const State&) const override { return 0; }
  void realizeTopology(State& s) const override { z_ = forces_.allocateZ(s, Vector(4, 0.0)); }
  void realizeAcceleration(const State& s) const override {
    const CorotationalSliderCrank::Powers p = m_.powers(s);
    Vector& zdot = forces_.updZDot(s);
    const int i = z_;
    zdot[i] = p.drive;
    zdot[i + 1] = p.gas;
    zdot[i + 2] = p.friction;
    zdot[i + 3] = p.dissipation;
  }

 private:
  const CorotationalSliderCrank& m_;
  const GeneralForceSubsystem& forces_;
  ZIndex& z_;
};

}  // namespace

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("corotational slider-crank: " + what);
}

}  // namespace

CorotationalSliderCrank::CorotationalSliderCrank(const fe::BeamSection& section,
                                                 const CorotationalSliderCrankOptions& o)
    : o_(o), section_(section), matter_(system_), forces_(system_) {
  nominal_ = {o.r, o.L, o.Omega, o.torque_driven};
  require(std::isfinite(o.r) && std::isfinite(o.L) && o.r > 0 && o.L > 0 && o.r / o.L <= 0.95,
          "expected 0 < r <= 0.95 L");
  require(std::isfinite(o.Omega) && o.Omega > 0, "expected Omega > 0");
  require(o.slider_mass >= 0 && o.friction >= 0 && o.friction_speed > 0 && o.flywheel_inertia >= 0,
          "expected slider_mass, friction, flywheel_inertia >= 0 and friction_speed > 0");
  require(!o.torque_driven || (o.flywheel_inertia > 0 && o.free_speed > 0),
          "a torque-driven crank needs flywheel_inertia > 0 and free_speed > 0");
  require(o.gas_theta.size() == o.gas_force.size(), "gas force table: theta and force differ in length");
  for (size_t i = 0; i < o.gas_theta.size(); ++i) {
    require(o.gas_theta[i] >= 0 && o.gas_theta[i] < 2 * Pi && (i == 0 || o.gas_theta[i] > o.gas_theta[i - 1]) &&
                std::isfinite(o.gas_force[i]),
            "gas force table: theta must ascend in [0, 2 pi), forces finite");
  }

  // Crank with the flywheel; a massless crank is fine when its motion is
  // prescribed (it carries the rod's pin). Simbody wants a mass with an
  // inertia: 1 kg at the pivot O, which neither moves nor has a moment.
  const double J = o.flywheel_inertia;
  const MassProperties crank_mass =
      J > 0 ? MassProperties(1, Vec3(0), Inertia(J / 2, J / 2, J)) : MassProperties(0, Vec3(0), Inertia(0));
  MobilizedBody::Pin crank(matter_.Ground(), Transform(), Body::Rigid(crank_mass), Transform());
  crank_ = crank.getMobilizedBodyIndex();
  if (o.torque_driven) {
    // T(w) = T_stall - (T_stall / w_free) w: a constant torque and a damper.
    Force::MobilityConstantForce(forces_, crank, 0, o.stall_torque);
    Force::MobilityLinearDamper(forces_, crank, 0, o.stall_torque / o.free_speed);
  } else {
    Motion::Steady(crank, o.Omega);
  }
  rod_ =
      std::make_unique<CorotationalBeam>(matter_, forces_, section, o.L, o.elements, crank, Vec3(o.r, 0, 0),
                                         BeamAttachment::pin, 0.0, o.rayleigh_beta, o.element, 0.0, o.rayleigh_alpha);
  const MobilizedBody& B = rod_->node(rod_->nodes() - 1);
  // B on the X axis.
  rod_->attach_end(matter_.updGround(), Vec3(0), EndAttachment::point_on_line, UnitVec3(1, 0, 0));
  if (o.slider_mass > 0) {
    MobilizedBody::Slider slider(matter_.Ground(), Transform(),
                                 Body::Rigid(MassProperties(o.slider_mass, Vec3(0), Inertia(0))), Transform());
    slider_ = slider.getMobilizedBodyIndex();
    // Same x as B: B's origin in the slider's plane x = 0.
    Constraint::PointInPlane(slider, UnitVec3(1, 0, 0), 0, matter_.updMobilizedBody(B.getMobilizedBodyIndex()),
                             Vec3(0));
  }
  if (o.gravity) Force::Gravity(forces_, matter_, -YAxis, o.g);
  if (!o.gas_theta.empty() || o.friction > 0) Force::Custom(forces_, new PistonForce(*this, piston()));
  Force::Custom(forces_, new WorkLedger(*this, forces_, ledger_));
  system_.realizeTopology();
}

CorotationalSliderCrankOptions corotational_options(const model::MechanismSpec& s) {
  CorotationalSliderCrankOptions o;
  o.r = s.r;
  o.L = s.L;
  o.elements = s.elements;
  o.rayleigh_beta = s.rayleigh_beta;
  o.rayleigh_alpha = s.rayleigh_alpha;
  o.Omega = s.Omega;
  o.torque_driven = s.motor.torque_driven;
  o.flywheel_inertia = s.motor.flywheel_inertia;
  o.stall_torque = s.motor.stall_torque;
  o.free_speed = s.motor.free_speed;
  o.slider_mass = s.slider_mass;
  o.gas_theta = s.piston.gas_theta;
  o.gas_force = s.piston.gas_force;
  o.friction = s.piston.friction;
  o.friction_speed = s.piston.friction_speed;
  o.gravity = s.gravity;
  o.g = s.g;
  return o;
}

double CorotationalSliderCrank::gas_force(double theta) const {
  const std::vector<double>& th = o_.gas_theta;
  const std::vector<double>& F = o_.gas_force;
  if (th.empty()) return 0;
  if (th.size() == 1) return F[0];
  const double x = theta - 2 * Pi * std::floor(theta / (2 * Pi));  // [0, 2 pi)
  // Segment [th[i], th[i+1]], the last one wrapping to th[0] + 2 pi.
  const size_t n = th.size();
  size_t i = static_cast<size_t>(std::upper_bound(th.begin(), th.end(), x) - th.begin());
  i = (i + n - 1) % n;  // th[i] <= x (or x < th[0]: the wrap segment)
  const double a = th[i], b = i + 1 < n ? th[i + 1] : th[0] + 2 * Pi;
  const double xx = x < a ? x + 2 * Pi : x;
  return F[i] + (F[(i + 1) % n] - F[i]) * (xx - a) / (b - a);
}

const MobilizedBody& CorotationalSliderCrank::piston() const {
  return has_slider_body() ? matter_.getMobilizedBody(slider_) : rod_->node(rod_->nodes() - 1);
}

RodOutputs CorotationalSliderCrank::rod_outputs() const {
  RodOutputs o;
  o.r = o_.r;
  if (o_.gravity) o.gravity = Vec2(0, -o_.g);
  o.slider_mass = o_.slider_mass;
  return o;
}

double CorotationalSliderCrank::normal_force(const State& s) const {
  return guide_normal_force(*rod_, s, rod_outputs());
}

double CorotationalSliderCrank::prescribed_torque(const State& s) const {
  // Simbody's motion "forces" are the multipliers, with the sign of a
  // reaction: the torque the prescribed motion applies to the crank is
  // their negative (checked by the energy balance test).
  Vector f;
  matter_.findMotionForces(s, f);
  return -crank().getOneFromUPartition(s, 0, f);
}

double CorotationalSliderCrank::motor_torque(double w) const {
  return o_.torque_driven ? o_.stall_torque * (1 - w / o_.free_speed) : 0.0;
}

State CorotationalSliderCrank::initial_state() const {
  return rest_state(0);
}

State CorotationalSliderCrank::rest_state(double t) const {
  State s = system_.getDefaultState();
  s.updTime() = t;
  const double W = o_.Omega, lambda = o_.r / o_.L, theta = W * t;
  const double phi = std::asin(lambda * std::sin(theta)), phi_t = lambda * std::cos(theta) * W / std::cos(phi);
  crank().setOneQ(s, 0, theta);
  crank().setOneU(s, 0, W);
  // The rod at -phi turning at -phi'; node 0's Pin angle is relative to the crank.
  const MobilizedBody& n0 = rod_->node(0);
  n0.setOneQ(s, 0, -phi - theta);
  n0.setOneU(s, 0, -phi_t - W);
  system_.realize(s, Stage::Velocity);
  rod_->set_rigid(s);
  if (has_slider_body()) {
    const MobilizedBody& sl = slider_body();
    sl.setOneQ(s, 0, o_.r * std::cos(theta) + o_.L * std::cos(phi));
    sl.setOneU(s, 0, -o_.r * std::sin(theta) * W - o_.L * std::sin(phi) * phi_t);
  }
  system_.realize(s, Stage::Velocity);
  return s;
}

const MobilizedBody& CorotationalSliderCrank::slider_body() const {
  if (!has_slider_body()) throw std::logic_error("corotational slider-crank: no slider body (slider_mass is 0)");
  return matter_.getMobilizedBody(slider_);
}

CorotationalSliderCrank::Sample CorotationalSliderCrank::sample(const State& s) const {
  Sample r;
  r.t = s.getTime();
  r.theta = crank().getOneQ(s, 0);
  r.omega = crank().getOneU(s, 0);
  if (o_.torque_driven) {
    r.crank_torque = motor_torque(r.omega);
  } else {
    r.crank_torque = prescribed_torque(s);
  }
  set_rod_outputs(*rod_, section_, s, rod_outputs(), r);
  return r;
}

double CorotationalSliderCrank::mechanical_energy(const State& s) const {
  return system_.calcEnergy(s);
}

CorotationalSliderCrank::Work CorotationalSliderCrank::work(const State& s) const {
  const Vector& z = forces_.getZ(s);
  const int i = ledger_;
  return {z[i], z[i + 1], z[i + 2], z[i + 3]};
}

double CorotationalSliderCrank::net_work(const State& s) const {
  const Work w = work(s);
  return w.drive + w.gas + w.friction - w.dissipation;
}

double CorotationalSliderCrank::gross_power(const State& s) const {
  const Powers p = powers(s);
  return std::abs(p.drive) + std::abs(p.gas) + std::abs(p.friction) + p.dissipation;
}

CorotationalSliderCrank::Powers CorotationalSliderCrank::powers(const State& s) const {
  Powers p{};
  const double w = crank().getOneU(s, 0);
  if (o_.torque_driven) {
    p.drive = motor_torque(w) * w;
  } else {
    p.drive = prescribed_torque(s) * w;
  }
  const double v = piston().getBodyOriginVelocity(s)[0];
  p.gas = -gas_force(crank().getOneQ(s, 0)) * v;
  if (o_.friction > 0) p.friction = -o_.friction * std::abs(normal_force(s)) * std::tanh(v / o_.friction_speed) * v;
  p.dissipation = rod_->dissipation_rate(s);
  return p;
}

void visit_times(const SimTK::MultibodySystem& sys, const SimTK::State& start, const std::vector<double>& times,
                 double accuracy, const std::function<void(const SimTK::State&)>& visit) {
  const std::unique_ptr<SimTK::CPodesIntegrator> cpodes = make_cpodes(sys, accuracy);
  cpodes->setInternalStepLimit(1000000);
  SimTK::TimeStepper ts(sys, *cpodes);
  ts.initialize(start);
  for (const double t : times) {
    if (t > cpodes->getTime()) ts.stepTo(t);
    SimTK::State s = cpodes->getState();
    sys.realize(s, SimTK::Stage::Acceleration);
    visit(s);
  }
}

std::vector<SimTK::State> integrate_to(const FlexibleSliderCrank& m, const SimTK::State& start,
                                       const std::vector<double>& times, double accuracy) {
  std::vector<SimTK::State> states;
  states.reserve(times.size());
  visit_times(m.system(), start, times, accuracy, [&](const SimTK::State& s) { states.push_back(s); });
  for (SimTK::State& s : states) m.system().realize(s, SimTK::Stage::Acceleration);  // copies: realized again
  return states;
}

}  // namespace flexcrank::simbody
