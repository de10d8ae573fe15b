#include "flexcrank/simbody/node_body_slider_crank.h"

#include "internal.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flexcrank::simbody {
namespace {

using namespace SimTK;
using internal::RodFrameMotion;

// Elastic and Rayleigh forces -(K q + Cd q') over the full nodal dofs, applied
// as mobility forces on the node mobilizers. q, q' are the mobilizers' q, u
// (for Pin and Planar, u = qdot).
class RodForce : public Force::Custom::Implementation {
 public:
  struct Slot {
    MobilizedBodyIndex mobod;
    int which;  // q index in the mobilizer
    int full;   // full-space dof index
  };
  RodForce(const SimbodyMatterSubsystem& matter, Eigen::MatrixXd K, Eigen::MatrixXd C,
           std::vector<Slot> slots)
      : matter_(matter), K_(std::move(K)), C_(std::move(C)), slots_(std::move(slots)) {}

  void gather(const State& s, Eigen::VectorXd& q, Eigen::VectorXd& u) const {
    q.setZero(K_.rows());
    u.setZero(K_.rows());
    for (const Slot& sl : slots_) {
      const MobilizedBody& mb = matter_.getMobilizedBody(sl.mobod);
      q(sl.full) = mb.getOneQ(s, sl.which);
      u(sl.full) = mb.getOneU(s, sl.which);
    }
  }
  void calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&, Vector& mobility) const override {
    // TODO(issue 3): precomputed scratch in a Simbody cache entry; this
    // allocates two vectors per call.
    Eigen::VectorXd q, u;
    gather(s, q, u);
    const Eigen::VectorXd f = -(K_ * q + C_ * u);
    for (const Slot& sl : slots_) {
      matter_.getMobilizedBody(sl.mobod).applyOneMobilityForce(s, sl.which, f(sl.full), mobility);
    }
  }
  Real calcPotentialEnergy(const State& s) const override {
    Eigen::VectorXd q, u;
    gather(s, q, u);
    return 0.5 * q.dot(K_ * q);
  }

 private:
  const SimbodyMatterSubsystem& matter_;
  Eigen::MatrixXd K_, C_;
  std::vector<Slot> slots_;
};

// v_B cos(phi(t)) - u_B sin(phi(t)) = 0 on the last node's Planar
// mobilizer (q1 = u_B, q2 = v_B), with its exact first and second total time
// derivatives; force G^T lambda with G = (-sin phi, cos phi).
class SliderEnd : public Constraint::Custom::Implementation {
 public:
  SliderEnd(SimbodyMatterSubsystem& matter, const MobilizedBody& tip,
            const mechanism::SliderCrankKinematics& k, double Omega)
      : Implementation(matter, 1, 0, 0), k_(k), Omega_(Omega) {
    tip_ = addConstrainedMobilizer(tip);
  }
  Implementation* clone() const override { return new SliderEnd(*this); }

  void calcPositionErrors(const State& s, const Array_<Transform, ConstrainedBodyIndex>&,
                          const Array_<Real, ConstrainedQIndex>& q, Array_<Real>& perr) const override {
    const mechanism::RigidMotion m = motion(s);
    perr[0] = slider_end_errors(getOneQ(s, q, tip_, kU), getOneQ(s, q, tip_, kV), 0, 0, 0, 0, m.phi, 0, 0).perr;
  }
  void calcPositionDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>&,
                             const Array_<Real, ConstrainedQIndex>& qdot, Array_<Real>& pverr) const override {
    const mechanism::RigidMotion m = motion(s);
    pverr[0] = slider_end_errors(getOneQFromState(s, tip_, kU), getOneQFromState(s, tip_, kV),
                                 getOneQDot(s, qdot, tip_, kU), getOneQDot(s, qdot, tip_, kV), 0, 0, m.phi,
                                 Omega_ * m.phi1, 0).pverr;
  }
  void calcPositionDotDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>&,
                                const Array_<Real, ConstrainedQIndex>& qdd, Array_<Real>& paerr) const override {
    const mechanism::RigidMotion m = motion(s);
    paerr[0] = slider_end_errors(getOneQFromState(s, tip_, kU), getOneQFromState(s, tip_, kV),
                                 getOneQDotFromState(s, tip_, kU), getOneQDotFromState(s, tip_, kV),
                                 getOneQDotDot(s, qdd, tip_, kU), getOneQDotDot(s, qdd, tip_, kV), m.phi,
                                 Omega_ * m.phi1, Omega_ * Omega_ * m.phi2).paerr;
  }
  void addInPositionConstraintForces(const State& s, const Array_<Real>& lambda,
                                     Array_<SpatialVec, ConstrainedBodyIndex>&,
                                     Array_<Real, ConstrainedQIndex>& qForces) const override {
    const double phi = motion(s).phi;
    addInOneQForce(s, tip_, kU, -std::sin(phi) * lambda[0], qForces);
    addInOneQForce(s, tip_, kV, std::cos(phi) * lambda[0], qForces);
  }

 private:
  inline static const MobilizerQIndex kU{1}, kV{2};  // Planar q: (angle, x, y)
  mechanism::RigidMotion motion(const State& s) const { return k_.exact(Omega_ * s.getTime()); }
  mechanism::SliderCrankKinematics k_;
  double Omega_;
  ConstrainedMobilizerIndex tip_;
};

}  // namespace

SliderEndErrors slider_end_errors(double u, double v, double ud, double vd, double udd, double vdd,
                                  double phi, double phi_t, double phi_tt) {
  const double c = std::cos(phi), s = std::sin(phi);
  SliderEndErrors e;
  e.perr = v * c - u * s;
  e.pverr = vd * c - ud * s - phi_t * (v * s + u * c);
  e.paerr = vdd * c - udd * s - 2 * phi_t * (vd * s + ud * c) - phi_tt * (v * s + u * c) -
            phi_t * phi_t * (v * c - u * s);
  return e;
}

NodeBodySliderCrank::NodeBodySliderCrank(const mechanism::PeriodicModel& model, double Omega,
                                         SliderEndConstraint constraint)
    : model_(model), Omega_(Omega), matter_(system_), forces_(system_) {
  const mechanism::PeriodicModelOptions& o = model.options();
  if (o.mass != fe::MassModel::lumped || o.slider_mass != 0 || o.geometric_stiffness) {
    throw std::invalid_argument(
        "node-body Simbody model: supports lumped mass, no slider mass and no geometric stiffness so far");
  }
  const bool slider = o.bc == fe::BoundaryCondition::slider;
  if (!(std::isfinite(Omega) && Omega > 0)) {
    std::ostringstream os;
    os << "node-body Simbody model: Omega must be > 0, got " << Omega;
    throw std::invalid_argument(os.str());
  }
  const fe::RodMesh& mesh = model.mesh();
  const int n = mesh.elements();
  const double l = mesh.length() / n, rhoA = mesh.section().rhoA(), rhoI = mesh.section().rhoI();

  MobilizedBody frame = internal::add_crank_and_rod_frame(matter_, model.kinematics(), Omega);

  // Node bodies with the lumped masses (MODEL.md "lumped").
  std::vector<RodForce::Slot> slots;
  for (int i = 0; i <= n; ++i) {
    const bool end = i == 0 || i == n;
    const double m = (end ? 0.5 : 1.0) * rhoA * l, J = (end ? 0.5 : 1.0) * rhoI * l;
    // Only Izz acts in the plane; Ixx = Iyy = Izz keeps the inertia valid.
    Body::Rigid body(MassProperties(m, Vec3(0), Inertia(J, J, J)));
    const Transform X_PF(Vec3(mesh.node_position(i), 0, 0));
    const bool planar = !end || (i == n && slider);
    if (planar) {
      MobilizedBody::Planar node(frame, X_PF, body, Transform());
      nodes_.push_back(node.getMobilizedBodyIndex());
      slots.push_back({node.getMobilizedBodyIndex(), 0, fe::RodMesh::psi(i)});
      slots.push_back({node.getMobilizedBodyIndex(), 1, fe::RodMesh::u(i)});
      slots.push_back({node.getMobilizedBodyIndex(), 2, fe::RodMesh::v(i)});
      if (i == n) {
        if (constraint == SliderEndConstraint::custom) {
          Constraint::Custom(new SliderEnd(matter_, node, model.kinematics(), Omega));
        } else {
          // B's origin stays in Ground's plane y = 0 (normal +Y, height 0).
          Constraint::PointInPlane(matter_.Ground(), UnitVec3(0, 1, 0), 0, node, Vec3(0));
        }
      }
    } else {
      MobilizedBody::Pin node(frame, X_PF, body, Transform());
      nodes_.push_back(node.getMobilizedBodyIndex());
      slots.push_back({node.getMobilizedBodyIndex(), 0, fe::RodMesh::psi(i)});
    }
  }
  // Map the independent dofs (model order) to the mobilizer q's.
  for (int full : model.dofs().full_index) {
    for (const RodForce::Slot& sl : slots) {
      if (sl.full == full) dof_q_.emplace_back(sl.mobod, sl.which);
    }
  }
  Force::Custom(forces_, new RodForce(matter_, model.rod().K, model.rayleigh_damping(), slots));

  system_.realizeTopology();
  initial_ = system_.getDefaultState();
  system_.realize(initial_, Stage::Velocity);
}

NodeBodySliderCrank::~NodeBodySliderCrank() = default;

Eigen::Vector2d NodeBodySliderCrank::node_position(const SimTK::State& s, int i) const {
  const SimTK::Vec3 p = matter_.getMobilizedBody(nodes_.at(static_cast<size_t>(i))).getBodyOriginLocation(s);
  return Eigen::Vector2d(p[0], p[1]);
}

Eigen::VectorXd NodeBodySliderCrank::independent_dofs(const SimTK::State& s) const {
  Eigen::VectorXd x(static_cast<Eigen::Index>(dof_q_.size()));
  for (size_t i = 0; i < dof_q_.size(); ++i) {
    x(static_cast<Eigen::Index>(i)) = matter_.getMobilizedBody(dof_q_[i].first).getOneQ(s, dof_q_[i].second);
  }
  return x;
}

}  // namespace flexcrank::simbody
