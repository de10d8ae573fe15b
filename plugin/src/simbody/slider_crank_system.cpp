#include "flexcrank/simbody/slider_crank_system.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "flexcrank/simbody/consistent_slider_crank.h"
#include "flexcrank/simbody/node_body_slider_crank.h"
#include "internal.h"

namespace flexcrank::simbody {

using namespace SimTK;

ConstraintErrors slider_end_errors(double u, double v, double ud, double vd, double udd, double vdd, double phi,
                                   double phi_t, double phi_tt) {
  const double c = std::cos(phi), s = std::sin(phi);
  ConstraintErrors e;
  e.perr = v * c - u * s;
  e.pverr = vd * c - ud * s - phi_t * (v * s + u * c);
  e.paerr =
      vdd * c - udd * s - 2 * phi_t * (vd * s + ud * c) - phi_tt * (v * s + u * c) - phi_t * phi_t * (v * c - u * s);
  return e;
}

ConstraintErrors slider_coupling_errors(const double u[3], const double v[3], const double D[3],
                                        const mechanism::RigidMotion& m, double Omega) {
  const double c = std::cos(m.phi), s = std::sin(m.phi);
  const double pt = Omega * m.phi1, ptt = Omega * Omega * m.phi2;
  ConstraintErrors e;
  e.perr = D[0] - u[0] * c - v[0] * s;
  e.pverr = D[1] - u[1] * c + u[0] * s * pt - v[1] * s - v[0] * c * pt;
  e.paerr = D[2] - u[2] * c + 2 * u[1] * s * pt + u[0] * (c * pt * pt + s * ptt) - v[2] * s - 2 * v[1] * c * pt +
            v[0] * (s * pt * pt - c * ptt);
  return e;
}

// ------------------------------------------------------------ constraint ---
namespace internal {

RodEndConstraint::RodEndConstraint(SimbodyMatterSubsystem& matter, const std::vector<EndCoordinate>& end,
                                   bool slider_end, const MobilizedBody* slider_body,
                                   const mechanism::SliderCrankKinematics& k, double Omega)
    : Implementation(matter, (slider_end ? 1 : 0) + (slider_body ? 1 : 0), 0, 0),
      k_(k),
      Omega_(Omega),
      slider_end_(slider_end) {
  for (const EndCoordinate& e : end) {
    if (e.a_u == 0.0 && e.a_v == 0.0) continue;
    // One mobilizer may carry several entries (a Planar node's x and y).
    ConstrainedMobilizerIndex cm;
    for (const Entry& prev : entries_) {
      if (getMobilizedBodyIndexOfConstrainedMobilizer(prev.cm) == e.mobod.getMobilizedBodyIndex()) {
        cm = prev.cm;
      }
    }
    if (!cm.isValid()) cm = addConstrainedMobilizer(e.mobod);
    entries_.push_back({cm, MobilizerQIndex(e.which), e.a_u, e.a_v});
  }
  if (slider_body) slider_ = addConstrainedMobilizer(*slider_body);
}

template <class Get>
void RodEndConstraint::end_values(Get get, double& u, double& v, double& x) const {
  u = v = x = 0;
  for (const Entry& e : entries_) {
    const double q = get(e.cm, e.which);
    u += e.a_u * q;
    v += e.a_v * q;
  }
  if (slider_.isValid()) x = get(slider_, MobilizerQIndex(0));
}

void RodEndConstraint::errors(int level, double u[3], double v[3], double x[3], const State& s,
                              Array_<Real>& err) const {
  const mechanism::RigidMotion m = k_.exact(Omega_ * s.getTime());
  auto pick = [level](const ConstraintErrors& e) { return level == 0 ? e.perr : level == 1 ? e.pverr : e.paerr; };
  int row = 0;
  if (slider_end_) {
    err[row++] =
        pick(slider_end_errors(u[0], v[0], u[1], v[1], u[2], v[2], m.phi, Omega_ * m.phi1, Omega_ * Omega_ * m.phi2));
  }
  if (slider_.isValid()) err[row++] = pick(slider_coupling_errors(u, v, x, m, Omega_));
}

void RodEndConstraint::calcPositionErrors(const State& s, const Array_<Transform, ConstrainedBodyIndex>&,
                                          const Array_<Real, ConstrainedQIndex>& q, Array_<Real>& perr) const {
  double u[3] = {}, v[3] = {}, x[3] = {};
  end_values([&](ConstrainedMobilizerIndex cm, MobilizerQIndex w) { return getOneQ(s, q, cm, w); }, u[0], v[0], x[0]);
  errors(0, u, v, x, s, perr);
}

void RodEndConstraint::calcPositionDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>&,
                                             const Array_<Real, ConstrainedQIndex>& qdot, Array_<Real>& pverr) const {
  double u[3] = {}, v[3] = {}, x[3] = {};
  end_values([&](ConstrainedMobilizerIndex cm, MobilizerQIndex w) { return getOneQFromState(s, cm, w); }, u[0], v[0],
             x[0]);
  end_values([&](ConstrainedMobilizerIndex cm, MobilizerQIndex w) { return getOneQDot(s, qdot, cm, w); }, u[1], v[1],
             x[1]);
  errors(1, u, v, x, s, pverr);
}

void RodEndConstraint::calcPositionDotDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>&,
                                                const Array_<Real, ConstrainedQIndex>& qdd, Array_<Real>& paerr) const {
  double u[3] = {}, v[3] = {}, x[3] = {};
  end_values([&](ConstrainedMobilizerIndex cm, MobilizerQIndex w) { return getOneQFromState(s, cm, w); }, u[0], v[0],
             x[0]);
  end_values([&](ConstrainedMobilizerIndex cm, MobilizerQIndex w) { return getOneQDotFromState(s, cm, w); }, u[1], v[1],
             x[1]);
  end_values([&](ConstrainedMobilizerIndex cm, MobilizerQIndex w) { return getOneQDotDot(s, qdd, cm, w); }, u[2], v[2],
             x[2]);
  errors(2, u, v, x, s, paerr);
}

void RodEndConstraint::addInPositionConstraintForces(const State& s, const Array_<Real>& lambda,
                                                     Array_<SpatialVec, ConstrainedBodyIndex>&,
                                                     Array_<Real, ConstrainedQIndex>& qForces) const {
  const double phi = k_.exact(Omega_ * s.getTime()).phi, c = std::cos(phi), sn = std::sin(phi);
  // G^T lambda: dg/d(u, v) = (-sin, cos); coupling d/d(u, v, x_s) = (-cos, -sin, 1).
  double fu = 0, fv = 0;
  int row = 0;
  if (slider_end_) {
    fu += -sn * lambda[row];
    fv += c * lambda[row];
    ++row;
  }
  if (slider_.isValid()) {
    fu += -c * lambda[row];
    fv += -sn * lambda[row];
    addInOneQForce(s, slider_, MobilizerQIndex(0), lambda[row], qForces);
  }
  for (const Entry& e : entries_) addInOneQForce(s, e.cm, e.which, e.a_u * fu + e.a_v * fv, qForces);
}

}  // namespace internal

// -------------------------------------------------------- the base class ---
namespace {
void check_speed(double Omega, const char* who) {
  if (!(std::isfinite(Omega) && Omega > 0)) {
    std::ostringstream os;
    os << who << " Simbody model: Omega must be > 0, got " << Omega;
    throw std::invalid_argument(os.str());
  }
}
}  // namespace

SliderCrankSystem::SliderCrankSystem(const mechanism::PeriodicModel& model, double Omega, const char* who)
    : model_(model),
      Omega_(Omega),
      slider_end_(model.options().bc == fe::BoundaryCondition::slider),
      own_system_(std::make_unique<MultibodySystem>()),
      own_matter_(std::make_unique<SimbodyMatterSubsystem>(*own_system_)),
      own_forces_(std::make_unique<GeneralForceSubsystem>(*own_system_)),
      system_(*own_system_),
      matter_(*own_matter_),
      forces_(*own_forces_) {
  check_speed(Omega, who);
}

SliderCrankSystem::SliderCrankSystem(MultibodySystem& system, SimbodyMatterSubsystem& matter,
                                     GeneralForceSubsystem& forces, const mechanism::PeriodicModel& model, double Omega,
                                     const char* who)
    : model_(model),
      Omega_(Omega),
      slider_end_(model.options().bc == fe::BoundaryCondition::slider),
      system_(system),
      matter_(matter),
      forces_(forces) {
  check_speed(Omega, who);
}

SliderCrankSystem::~SliderCrankSystem() = default;

MobilizedBody SliderCrankSystem::add_crank_and_rod_frame() {
  // Ground -Pin(Motion::Steady Omega)-> crank -Pin at A (prescribed -phi - theta)->
  // rod frame, both massless (their motion is prescribed).
  const mechanism::SliderCrankKinematics& k = model_.kinematics();
  Body::Rigid massless(MassProperties(0, Vec3(0), Inertia(0)));
  MobilizedBody::Pin crank(matter_.Ground(), Transform(), massless, Transform());
  Motion::Steady(crank, Omega_);
  MobilizedBody::Pin frame(crank, Transform(Vec3(k.r(), 0, 0)), massless, Transform());
  Motion::Custom(frame, new internal::RodFrameMotion(k, Omega_));
  return frame;
}

void SliderCrankSystem::add_slider_body() {
  const double M4 = model_.options().slider_mass;
  if (M4 == 0) return;
  // A point mass on Ground's X axis (a Slider mobilizer translates along x),
  // on a massless carrier of the rigid slider position.
  Body::Rigid massless(MassProperties(0, Vec3(0), Inertia(0)));
  MobilizedBody::Slider rigid(matter_.Ground(), Transform(), massless, Transform());
  Motion::Custom(rigid, new internal::RigidSliderMotion(model_.kinematics(), Omega_));
  Body::Rigid body(MassProperties(M4, Vec3(0), Inertia(0)));
  slider_body_ = MobilizedBody::Slider(rigid, Transform(), body, Transform()).getMobilizedBodyIndex();
}

void SliderCrankSystem::add_rod_force(Force::Custom::Implementation* impl) {
  rod_force_ = Force::Custom(forces_, impl).getForceIndex();
}

void SliderCrankSystem::finish() {
  if (!own_system_) return;
  system_.realizeTopology();
  initial_ = rest_state(0);
}

const State& SliderCrankSystem::initial_state() const {
  if (!own_system_) {
    throw std::logic_error("SliderCrankSystem::initial_state: the system is the caller's; use rest_state()");
  }
  return initial_;
}

State SliderCrankSystem::rest_state(double t) const {
  State s = system_.getDefaultState();
  const ::Eigen::VectorXd zero = ::Eigen::VectorXd::Zero(model_.dofs().size());
  set_state(s, t, zero, zero);
  return s;
}

::Eigen::VectorXd SliderCrankSystem::independent_part(const ::Eigen::VectorXd& full) const {
  ::Eigen::VectorXd x(model_.dofs().size());
  for (int i = 0; i < model_.dofs().size(); ++i) x(i) = full(model_.dofs().full_index[static_cast<size_t>(i)]);
  return x;
}

::Eigen::VectorXd SliderCrankSystem::independent_dofs(const State& s) const {
  ::Eigen::VectorXd q, qd;
  nodal_state(s, q, qd);
  return independent_part(q);
}

::Eigen::VectorXd SliderCrankSystem::independent_rates(const State& s) const {
  ::Eigen::VectorXd q, qd;
  nodal_state(s, q, qd);
  return independent_part(qd);
}

void SliderCrankSystem::set_state(State& s, double t, const ::Eigen::VectorXd& x, const ::Eigen::VectorXd& xd) const {
  if (x.size() != model_.dofs().size() || xd.size() != model_.dofs().size()) {
    throw std::invalid_argument("set_state: expected " + std::to_string(model_.dofs().size()) + " dofs and rates");
  }
  const fe::DofMap& dofs = model_.dofs();
  const int nd = model_.mesh().dofs(), last = model_.mesh().nodes() - 1;
  const mechanism::RigidMotion m = model_.kinematics().exact(Omega_ * t);
  // v_B = u_B tan(phi), exactly on the constraint, and its time derivative.
  const ::Eigen::VectorXd q = dofs.expand(x, nd, m.tau);
  ::Eigen::VectorXd qd = dofs.expand(xd, nd, m.tau);
  if (slider_end_) qd(dofs.tip_v_full) += x(dofs.tip_u) * Omega_ * m.tau1;
  s.updTime() = t;
  set_nodal_state(s, q, qd);
  if (has_slider_body()) {
    const double u[3] = {q(fe::RodMesh::u(last)), qd(fe::RodMesh::u(last)), 0};
    const double v[3] = {q(fe::RodMesh::v(last)), qd(fe::RodMesh::v(last)), 0};
    const double zero[3] = {0, 0, 0};
    // The coupling's errors at D = 0 are minus the D that satisfies it.
    const ConstraintErrors e = slider_coupling_errors(u, v, zero, m, Omega_);
    slider_body().setOneQ(s, 0, -e.perr);
    slider_body().setOneU(s, 0, -e.pverr);
  }
  system_.prescribe(s);
  system_.realize(s, Stage::Velocity);
}

double SliderCrankSystem::slider_displacement(const State& s) const {
  if (!slider_end_) return 0;
  ::Eigen::VectorXd q, qd;
  nodal_state(s, q, qd);
  return q(fe::RodMesh::u(model_.mesh().nodes() - 1)) / std::cos(model_.kinematics().exact(Omega_ * s.getTime()).phi);
}

double SliderCrankSystem::crank_torque(const State& s) const {
  const mechanism::SliderCrankKinematics& k = model_.kinematics();
  const double theta = Omega_ * s.getTime();
  const mechanism::RigidMotion m = k.exact(theta);
  ::Eigen::Vector2d F;
  double H = 0;
  rod_inertia_resultants(s, F, H);
  const ::Eigen::Vector2d A(k.r() * std::cos(theta), k.r() * std::sin(theta));
  if (has_slider_body()) {
    // Its inertia force less the body forces applied to it (a piston load),
    // along the axis only: across it the slider's own mobilizer (the guide)
    // carries them, not the rod.
    const Vec3 p = slider_body().getBodyOriginLocation(s);
    const double fx = model_.options().slider_mass * slider_body().getBodyOriginAcceleration(s)[0] -
                      system_.getRigidBodyForces(s, Stage::Dynamics)[slider_body_][1][0];
    F.x() += fx;
    H += -(p[1] - A.y()) * fx;
  }
  const ::Eigen::Vector2d A_theta(-A.y(), A.x());
  double tau = A_theta.dot(F) - m.phi1 * H;
  if (slider_end_) {
    ::Eigen::VectorXd q, qd;
    nodal_state(s, q, qd);
    const int last = model_.mesh().nodes() - 1;
    const double uB = q(fe::RodMesh::u(last)), vB = q(fe::RodMesh::v(last));
    const double dg_dtheta = -m.phi1 * (vB * std::sin(m.phi) + uB * std::cos(m.phi));
    const double lambda = matter_.getConstraint(slider_constraint_).getMultipliersAsVector(s)[0];
    tau += lambda * dg_dtheta;
  }
  return tau;
}

double SliderCrankSystem::strain_energy(const State& s) const {
  ::Eigen::VectorXd q, qd;
  nodal_state(s, q, qd);
  return 0.5 * q.dot(model_.rod().K * q);
}

double SliderCrankSystem::dissipation_rate(const State& s) const {
  ::Eigen::VectorXd q, qd;
  nodal_state(s, q, qd);
  return qd.dot(model_.rayleigh_damping() * qd);
}

std::unique_ptr<SliderCrankSystem> make_slider_crank_system(const mechanism::PeriodicModel& model, double Omega) {
  if (model.options().mass == fe::MassModel::lumped && !model.reduced()) {
    return std::make_unique<NodeBodySliderCrank>(model, Omega);
  }
  return std::make_unique<ConsistentSliderCrank>(model, Omega);
}

}  // namespace flexcrank::simbody
