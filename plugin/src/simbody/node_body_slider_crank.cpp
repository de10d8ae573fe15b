#include "flexcrank/simbody/node_body_slider_crank.h"

#include <stdexcept>

#include "internal.h"

namespace flexcrank::simbody {
namespace {

using namespace SimTK;
using Slot = NodeBodySliderCrank::Slot;

// Elastic, geometric-stiffness and Rayleigh forces -((K + K_G(t)) q + Cd q')
// over the full nodal dofs, applied as mobility forces on the node mobilizers.
class RodForce : public Force::Custom::Implementation {
 public:
  struct Scratch {
    ::Eigen::VectorXd q, u, f;
  };
  RodForce(const SimbodyMatterSubsystem& matter, const GeneralForceSubsystem& forces,
           const mechanism::PeriodicModel& model, double Omega, std::vector<Slot> slots)
      : matter_(matter),
        forces_(forces),
        model_(model),
        Omega_(Omega),
        slots_(std::move(slots)),
        scratch_(Scratch{::Eigen::VectorXd::Zero(model.mesh().dofs()), ::Eigen::VectorXd::Zero(model.mesh().dofs()),
                         ::Eigen::VectorXd::Zero(model.mesh().dofs())}) {}

  void realizeTopology(State& s) const override { scratch_.allocate(forces_, s); }

  void calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&, Vector& mobility) const override {
    Scratch& w = scratch_.get(forces_, s);
    gather(s, w.q, w.u);
    const fe::RodMatrices& rod = model_.rod();
    w.f.noalias() = rod.K * w.q;
    w.f.noalias() += model_.rayleigh_damping() * w.u;
    if (model_.options().geometric_stiffness) {
      const std::array<double, 3> N = model_.axial_force(s.getTime(), Omega_, mechanism::Kinematics::exact);
      for (int k = 0; k < 3; ++k) w.f.noalias() += N[static_cast<size_t>(k)] * (rod.G[k] * w.q);
    }
    for (const Slot& sl : slots_) {
      matter_.getMobilizedBody(sl.mobod).applyOneMobilityForce(s, sl.which, -w.f(sl.full), mobility);
    }
  }
  Real calcPotentialEnergy(const State& s) const override {
    Scratch& w = scratch_.get(forces_, s);
    gather(s, w.q, w.u);
    return 0.5 * w.q.dot(model_.rod().K * w.q);
  }

 private:
  void gather(const State& s, ::Eigen::VectorXd& q, ::Eigen::VectorXd& u) const {
    for (const Slot& sl : slots_) {
      const MobilizedBody& mb = matter_.getMobilizedBody(sl.mobod);
      q(sl.full) = mb.getOneQ(s, sl.which);
      u(sl.full) = mb.getOneU(s, sl.which);
    }
  }
  const SimbodyMatterSubsystem& matter_;
  const GeneralForceSubsystem& forces_;
  const mechanism::PeriodicModel& model_;
  double Omega_;
  std::vector<Slot> slots_;
  internal::ScratchSpace<Scratch> scratch_;
};

}  // namespace

NodeBodySliderCrank::NodeBodySliderCrank(const mechanism::PeriodicModel& model, double Omega,
                                         SliderEndConstraint constraint)
    : SliderCrankSystem(model, Omega, "node-body") {
  build(constraint);
  finish();
}

NodeBodySliderCrank::NodeBodySliderCrank(MultibodySystem& system, SimbodyMatterSubsystem& matter,
                                         GeneralForceSubsystem& forces, const mechanism::PeriodicModel& model,
                                         double Omega, SliderEndConstraint constraint)
    : SliderCrankSystem(system, matter, forces, model, Omega, "node-body") {
  build(constraint);
}

void NodeBodySliderCrank::build(SliderEndConstraint constraint) {
  const mechanism::PeriodicModel& model = model_;
  if (model.reduced()) {
    throw std::invalid_argument(
        "node-body Simbody model: the nodes are bodies, a modally reduced model cannot be "
        "represented (use ConsistentSliderCrank)");
  }
  const double Omega = Omega_;
  const mechanism::PeriodicModelOptions& o = model.options();
  if (o.mass != fe::MassModel::lumped) {
    throw std::invalid_argument("node-body Simbody model: needs the lumped mass model");
  }
  if (constraint == SliderEndConstraint::point_in_plane && o.slider_mass != 0) {
    throw std::invalid_argument("node-body Simbody model: PointInPlane slider end only without slider mass");
  }
  const fe::RodMesh& mesh = model.mesh();
  const int n = mesh.elements();
  const double l = mesh.length() / n, rhoA = mesh.section().rhoA(), rhoI = mesh.section().rhoI();

  MobilizedBody frame = add_crank_and_rod_frame();
  add_slider_body();

  // Node bodies with the lumped masses (docs/model.md, mass models: lumped).
  std::vector<internal::EndCoordinate> end;
  for (int i = 0; i <= n; ++i) {
    const bool tip = i == 0 || i == n;
    const double m = (tip ? 0.5 : 1.0) * rhoA * l, J = (tip ? 0.5 : 1.0) * rhoI * l;
    // Only Izz acts in the plane; Ixx = Iyy = Izz keeps the inertia valid.
    Body::Rigid body(MassProperties(m, Vec3(0), Inertia(J, J, J)));
    const Transform X_PF(Vec3(mesh.node_position(i), 0, 0));
    const bool planar = !tip || (i == n && slider_end_);
    if (planar) {
      MobilizedBody::Planar node(frame, X_PF, body, Transform());
      nodes_.push_back(node.getMobilizedBodyIndex());
      slots_.push_back({node.getMobilizedBodyIndex(), 0, fe::RodMesh::psi(i)});
      slots_.push_back({node.getMobilizedBodyIndex(), 1, fe::RodMesh::u(i)});
      slots_.push_back({node.getMobilizedBodyIndex(), 2, fe::RodMesh::v(i)});
      if (i == n) end = {{node, 1, 1.0, 0.0}, {node, 2, 0.0, 1.0}};  // Planar q = (angle, x, y)
    } else {
      MobilizedBody::Pin node(frame, X_PF, body, Transform());
      nodes_.push_back(node.getMobilizedBodyIndex());
      slots_.push_back({node.getMobilizedBodyIndex(), 0, fe::RodMesh::psi(i)});
    }
  }
  if (constraint == SliderEndConstraint::point_in_plane && slider_end_) {
    // B's origin stays in Ground's plane y = 0 (normal +Y, height 0).
    slider_constraint_ = Constraint::PointInPlane(matter_.Ground(), UnitVec3(0, 1, 0), 0,
                                                  matter_.updMobilizedBody(nodes_.back()), Vec3(0))
                             .getConstraintIndex();
  } else if (slider_end_ || has_slider_body()) {
    const MobilizedBody* sb = has_slider_body() ? &slider_body() : nullptr;
    Constraint::Custom c(new internal::RodEndConstraint(matter_, end, slider_end_, sb, model.kinematics(), Omega));
    if (slider_end_) slider_constraint_ = c.getConstraintIndex();
  }
  add_rod_force(new RodForce(matter_, forces_, model, Omega, slots_));
}

void NodeBodySliderCrank::nodal_state(const State& s, ::Eigen::VectorXd& q, ::Eigen::VectorXd& qd,
                                      ::Eigen::VectorXd* qdd) const {
  const int nd = model_.mesh().dofs();
  q.setZero(nd);
  qd.setZero(nd);
  if (qdd) qdd->setZero(nd);
  for (const Slot& sl : slots_) {
    const MobilizedBody& mb = matter_.getMobilizedBody(sl.mobod);
    q(sl.full) = mb.getOneQ(s, sl.which);
    qd(sl.full) = mb.getOneU(s, sl.which);
    if (qdd) (*qdd)(sl.full) = mb.getOneUDot(s, sl.which);
  }
}

void NodeBodySliderCrank::set_nodal_state(State& s, const ::Eigen::VectorXd& q, const ::Eigen::VectorXd& qd) const {
  for (const Slot& sl : slots_) {
    const MobilizedBody& mb = matter_.getMobilizedBody(sl.mobod);
    mb.setOneQ(s, sl.which, q(sl.full));
    mb.setOneU(s, sl.which, qd(sl.full));
  }
}

double NodeBodySliderCrank::kinetic_energy(const State& s) const {
  return matter_.calcKineticEnergy(s);  // crank and rod frame are massless
}

void NodeBodySliderCrank::rod_inertia_resultants(const State& s, ::Eigen::Vector2d& F, double& H_A) const {
  // From Simbody's own body accelerations and applied body forces (f, t):
  // F = sum (m a - f), H_A = sum (r - A) x (m a - f) + J alpha - t.
  const double th = Omega_ * s.getTime(), r = model_.kinematics().r();
  const double Ax = r * std::cos(th), Ay = r * std::sin(th);
  F.setZero();
  H_A = 0;
  for (MobilizedBodyIndex i : nodes_) {
    const MobilizedBody& b = matter_.getMobilizedBody(i);
    const double m = b.getBodyMass(s), J = m > 0 ? m * b.getBodyUnitInertiaAboutBodyOrigin(s).getMoments()[2] : 0.0;
    const Vec3 p = b.getBodyOriginLocation(s);
    const SpatialVec& applied = system_.getRigidBodyForces(s, Stage::Dynamics)[i];
    const Vec3 f = m * b.getBodyOriginAcceleration(s) - applied[1];
    F += ::Eigen::Vector2d(f[0], f[1]);
    H_A += (p[0] - Ax) * f[1] - (p[1] - Ay) * f[0] + J * b.getBodyAngularAcceleration(s)[2] - applied[0][2];
  }
}

const MobilizedBody& NodeBodySliderCrank::node(int i) const {
  return matter_.getMobilizedBody(nodes_.at(static_cast<size_t>(i)));
}

::Eigen::Vector2d NodeBodySliderCrank::node_position(const SimTK::State& s, int i) const {
  const SimTK::Vec3 p = matter_.getMobilizedBody(nodes_.at(static_cast<size_t>(i))).getBodyOriginLocation(s);
  return ::Eigen::Vector2d(p[0], p[1]);
}

}  // namespace flexcrank::simbody
