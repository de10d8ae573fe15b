#include "flexcrank/simbody/consistent_slider_crank.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "internal.h"

namespace flexcrank::simbody {
namespace {

using namespace SimTK;

// What the force needs, projected on the carriers' coordinates p (q = B p
// over the free dofs, B^T M B = I; rod without the slider mass).
struct CarrierSystem {
  Eigen::MatrixXd K, Cd, S, Mt, G[3];
  Eigen::VectorXd f_u, f_v, f_us, f_vpsi;
};
// B^T Q on the carriers; Q from the moving-frame equations (docs/model.md).
class CarrierForce : public Force::Custom::Implementation {
 public:
  struct Scratch {
    Eigen::VectorXd p, pd, Q;
  };
  CarrierForce(const SimbodyMatterSubsystem& matter, const GeneralForceSubsystem& forces,
               std::vector<MobilizedBodyIndex> carriers, CarrierSystem sys, const mechanism::PeriodicModel& model,
               double Omega)
      : matter_(matter),
        forces_(forces),
        carriers_(std::move(carriers)),
        s_(std::move(sys)),
        model_(model),
        Omega_(Omega),
        scratch_(make_scratch(static_cast<int>(carriers_.size()))) {}

  void realizeTopology(State& s) const override { scratch_.allocate(forces_, s); }

  void calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&, Vector& mobility) const override {
    Scratch& w = scratch_.get(forces_, s);
    gather(s, w);
    const mechanism::RigidMotion m = model_.kinematics().exact(Omega_ * s.getTime());
    const double W2 = Omega_ * Omega_, pt = Omega_ * m.phi1, ptt = W2 * m.phi2;
    Eigen::VectorXd& Q = w.Q;
    Q.noalias() = (-W2 * m.a_i) * s_.f_u;
    Q.noalias() += (-W2 * m.a_j) * s_.f_v;
    Q.noalias() += (pt * pt) * s_.f_us;
    Q.noalias() += ptt * s_.f_vpsi;
    Q.noalias() -= s_.K * w.p;
    Q.noalias() += (pt * pt) * (s_.Mt * w.p);
    Q.noalias() -= ptt * (s_.S * w.p);
    Q.noalias() -= (2 * pt) * (s_.S * w.pd);
    Q.noalias() -= s_.Cd * w.pd;
    if (model_.options().geometric_stiffness) {
      const std::array<double, 3> N = model_.axial_force(s.getTime(), Omega_, mechanism::Kinematics::exact);
      for (int k = 0; k < 3; ++k) Q.noalias() -= N[static_cast<size_t>(k)] * (s_.G[k] * w.p);
    }
    for (size_t j = 0; j < carriers_.size(); ++j) {
      matter_.getMobilizedBody(carriers_[j]).applyOneMobilityForce(s, 0, Q(static_cast<Eigen::Index>(j)), mobility);
    }
  }
  Real calcPotentialEnergy(const State& s) const override {
    Scratch& w = scratch_.get(forces_, s);
    gather(s, w);
    return 0.5 * w.p.dot(s_.K * w.p);
  }

 private:
  static Scratch make_scratch(int n) {
    const Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    return {z, z, z};
  }
  void gather(const State& s, Scratch& w) const {
    for (size_t j = 0; j < carriers_.size(); ++j) {
      const MobilizedBody& mb = matter_.getMobilizedBody(carriers_[j]);
      w.p(static_cast<Eigen::Index>(j)) = mb.getOneQ(s, 0);
      w.pd(static_cast<Eigen::Index>(j)) = mb.getOneU(s, 0);
    }
  }

  const SimbodyMatterSubsystem& matter_;
  const GeneralForceSubsystem& forces_;
  std::vector<MobilizedBodyIndex> carriers_;
  CarrierSystem s_;
  const mechanism::PeriodicModel& model_;
  double Omega_;
  internal::ScratchSpace<Scratch> scratch_;
};

}  // namespace

ConsistentSliderCrank::ConsistentSliderCrank(const mechanism::PeriodicModel& model, double Omega)
    : SliderCrankSystem(model, Omega, "consistent"),
      rod_(model.mesh().assemble(model.options().mass, 0.0)) {
  const fe::RodMesh& mesh = model.mesh();
  const int last = mesh.nodes() - 1;
  // Free dofs: everything but u_1, v_1 (and u_B, v_B when pinned), in order.
  for (int d = 0; d < mesh.dofs(); ++d) {
    const bool fixed = d == fe::RodMesh::u(0) || d == fe::RodMesh::v(0) ||
                       (!slider_end_ && (d == fe::RodMesh::u(last) || d == fe::RodMesh::v(last)));
    if (!fixed) free_.push_back(d);
  }
  const int nf = static_cast<int>(free_.size());
  auto sub = [&](const Eigen::MatrixXd& X) {
    Eigen::MatrixXd Y(nf, nf);
    for (int i = 0; i < nf; ++i) {
      for (int j = 0; j < nf; ++j) Y(i, j) = X(free_[static_cast<size_t>(i)], free_[static_cast<size_t>(j)]);
    }
    return Y;
  };
  auto subv = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd y(nf);
    for (int i = 0; i < nf; ++i) y(i) = x(free_[static_cast<size_t>(i)]);
    return y;
  };
  // Carrier coordinates p: q_free = B p with B^T M B = I. Full model:
  // B = R^{-T} (M = R R^T, Cholesky). Reduced model (docs/model.md "Modal
  // reduction"): the model's basis over the independent dofs with v_B = 0,
  // plus the unit v_B column for the slider end (v_B = tan(phi) u_B is the
  // constraint, as in the full model), mass-orthonormalised.
  const Eigen::MatrixXd Mf = sub(rod_.M);
  Eigen::MatrixXd B0;
  if (model.reduced()) {
    const fe::DofMap& d = model.dofs();
    const int extra = slider_end_ ? 1 : 0;
    B0.setZero(nf, model.size() + extra);
    for (int i = 0; i < nf; ++i) {
      const int full = free_[static_cast<size_t>(i)];
      for (int a = 0; a < d.size(); ++a) {
        if (d.full_index[static_cast<size_t>(a)] == full) B0.row(i).head(model.size()) = model.basis().row(a);
      }
      if (slider_end_ && full == d.tip_v_full) B0(i, model.size()) = 1;
    }
  } else {
    B0.setIdentity(nf, nf);
  }
  Eigen::LLT<Eigen::MatrixXd> llt(B0.transpose() * Mf * B0);
  if (llt.info() != Eigen::Success) throw std::runtime_error("consistent Simbody model: mass matrix not positive definite");
  basis_ = llt.matrixU().solve<Eigen::OnTheRight>(B0);  // B0 U^{-1}, U = L^T
  project_ = basis_.transpose() * Mf;                   // p = B^T M q
  auto proj = [&](const Eigen::MatrixXd& X) -> Eigen::MatrixXd { return basis_.transpose() * sub(X) * basis_; };
  auto projv = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return basis_.transpose() * subv(x); };
  CarrierSystem cs;
  cs.K = proj(rod_.K);
  cs.Cd = proj(model.rayleigh_damping());  // alpha M with the slider mass (MODEL.md "Damping")
  cs.S = proj(rod_.S);
  cs.Mt = proj(rod_.Mt);
  for (int k = 0; k < 3; ++k) cs.G[k] = proj(rod_.G[k]);
  cs.f_u = projv(rod_.f_u);
  cs.f_v = projv(rod_.f_v);
  cs.f_us = projv(rod_.f_us);
  cs.f_vpsi = projv(rod_.f_vs + rod_.f_psi);
  Eigen::VectorXd rot = Eigen::VectorXd::Zero(mesh.dofs());
  for (int i = 0; i <= last; ++i) {
    rot(fe::RodMesh::v(i)) = mesh.node_position(i);
    rot(fe::RodMesh::psi(i)) = 1;
  }
  rotary_ = rod_.f_psi.dot(rot);

  add_crank_and_rod_frame();
  add_slider_body();
  // Unit-mass carriers on Ground: Simbody's mass matrix for p is I.
  Body::Rigid unit(MassProperties(1, Vec3(0), Inertia(1)));
  std::vector<internal::EndCoordinate> end;
  int iu = -1, iv = -1;
  for (int i = 0; i < nf; ++i) {
    if (free_[static_cast<size_t>(i)] == fe::RodMesh::u(last)) iu = i;
    if (free_[static_cast<size_t>(i)] == fe::RodMesh::v(last)) iv = i;
  }
  for (int i = 0; i < basis_.cols(); ++i) {
    MobilizedBody::Slider c(matter_.Ground(), Transform(), unit, Transform());
    carriers_.push_back(c.getMobilizedBodyIndex());
    // u_B = a_u . p, v_B = a_v . p: the rows of B for u_B, v_B.
    if (slider_end_) end.push_back({c, 0, basis_(iu, i), basis_(iv, i)});
  }
  if (slider_end_ || has_slider_body()) {
    const MobilizedBody* sb = has_slider_body() ? &slider_body() : nullptr;
    Constraint::Custom c(new internal::RodEndConstraint(matter_, end, slider_end_, sb, model.kinematics(), Omega));
    if (slider_end_) slider_constraint_ = c.getConstraintIndex();
  }
  add_rod_force(new CarrierForce(matter_, forces_, carriers_, std::move(cs), model, Omega));
  finish();
}

void ConsistentSliderCrank::nodal_state(const State& s, Eigen::VectorXd& q, Eigen::VectorXd& qd,
                                        Eigen::VectorXd* qdd) const {
  const Eigen::Index nc = static_cast<Eigen::Index>(carriers_.size());
  Eigen::VectorXd p(nc), pd(nc), pdd(nc);
  for (Eigen::Index j = 0; j < nc; ++j) {
    const MobilizedBody& mb = matter_.getMobilizedBody(carriers_[static_cast<size_t>(j)]);
    p(j) = mb.getOneQ(s, 0);
    pd(j) = mb.getOneU(s, 0);
    if (qdd) pdd(j) = mb.getOneUDot(s, 0);
  }
  const int nd = model_.mesh().dofs();
  q.setZero(nd);
  qd.setZero(nd);
  const Eigen::VectorXd x = basis_ * p, xd = basis_ * pd;
  for (size_t j = 0; j < free_.size(); ++j) {
    q(free_[j]) = x(static_cast<Eigen::Index>(j));
    qd(free_[j]) = xd(static_cast<Eigen::Index>(j));
  }
  if (qdd) {
    qdd->setZero(nd);
    const Eigen::VectorXd xdd = basis_ * pdd;
    for (size_t j = 0; j < free_.size(); ++j) (*qdd)(free_[j]) = xdd(static_cast<Eigen::Index>(j));
  }
}

void ConsistentSliderCrank::set_nodal_state(State& s, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
  const Eigen::Index nf = static_cast<Eigen::Index>(free_.size());
  Eigen::VectorXd x(nf), xd(nf);
  for (Eigen::Index j = 0; j < nf; ++j) {
    x(j) = q(free_[static_cast<size_t>(j)]);
    xd(j) = qd(free_[static_cast<size_t>(j)]);
  }
  const Eigen::VectorXd p = project_ * x, pd = project_ * xd;  // p = B^T M q (exact for q = B p)
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(carriers_.size()); ++j) {
    const MobilizedBody& mb = matter_.getMobilizedBody(carriers_[static_cast<size_t>(j)]);
    mb.setOneQ(s, 0, p(j));
    mb.setOneU(s, 0, pd(j));
  }
}

Eigen::VectorXd ConsistentSliderCrank::with_rigid_positions(const Eigen::VectorXd& q) const {
  Eigen::VectorXd qbar = q;
  for (int i = 0; i < model_.mesh().nodes(); ++i) qbar(fe::RodMesh::u(i)) += model_.mesh().node_position(i);
  return qbar;
}

void ConsistentSliderCrank::rod_inertia_resultants(const State& s, Eigen::Vector2d& F, double& H_A) const {
  // Material point A + rho(s), rho = (s + u) e_i + v e_j, frame angular
  // velocity -phi_t: r'' = a_A + rho'' + 2 w x rho' + w' x rho + w x (w x rho)
  // (frame components), integrated with the rod's own matrices (docs/model.md).
  Eigen::VectorXd q, qd, qdd;
  nodal_state(s, q, qd, &qdd);
  const Eigen::VectorXd qbar = with_rigid_positions(q);
  const mechanism::RigidMotion m = model_.kinematics().exact(Omega_ * s.getTime());
  const double W2 = Omega_ * Omega_, pt = Omega_ * m.phi1, ptt = W2 * m.phi2;
  const double mass = rod_.f_u.sum();
  const double Pi = rod_.f_u.dot(qbar), Pj = rod_.f_v.dot(q);
  const double Pdi = rod_.f_u.dot(qd), Pdj = rod_.f_v.dot(qd);
  const double Pddi = rod_.f_u.dot(qdd), Pddj = rod_.f_v.dot(qdd);
  const double ai = W2 * m.a_i, aj = W2 * m.a_j;
  const double Fi = mass * ai + Pddi + 2 * pt * Pdj + ptt * Pj - pt * pt * Pi;
  const double Fj = mass * aj + Pddj - 2 * pt * Pdi - ptt * Pi - pt * pt * Pj;
  const double c = std::cos(m.phi), sn = std::sin(m.phi);  // e_i = (c, -sn), e_j = (sn, c)
  F = Eigen::Vector2d(Fi * c + Fj * sn, -Fi * sn + Fj * c);
  H_A = (Pi * aj - Pj * ai) + qbar.dot(rod_.S * qdd) - 2 * pt * qbar.dot(rod_.Mt * qd) -
        ptt * qbar.dot(rod_.Mt * qbar) + rod_.f_psi.dot(qdd) - ptt * rotary_;
}

double ConsistentSliderCrank::kinetic_energy(const State& s) const {
  Eigen::VectorXd q, qd;
  nodal_state(s, q, qd);
  const Eigen::VectorXd qbar = with_rigid_positions(q);
  const double th = Omega_ * s.getTime();
  const mechanism::RigidMotion m = model_.kinematics().exact(th);
  const double pt = Omega_ * m.phi1, r = model_.kinematics().r();
  const double c = std::cos(m.phi), sn = std::sin(m.phi);
  const double vx = -r * Omega_ * std::sin(th), vy = r * Omega_ * std::cos(th);  // A's velocity
  const double vi = vx * c - vy * sn, vj = vx * sn + vy * c;
  const double mass = rod_.f_u.sum();
  const double Pi = rod_.f_u.dot(qbar), Pj = rod_.f_v.dot(q), Pdi = rod_.f_u.dot(qd), Pdj = rod_.f_v.dot(qd);
  double T = 0.5 * mass * (vi * vi + vj * vj) + vi * (Pdi + pt * Pj) + vj * (Pdj - pt * Pi) +
             0.5 * qd.dot(rod_.M * qd) - pt * qbar.dot(rod_.S * qd) + 0.5 * pt * pt * qbar.dot(rod_.Mt * qbar) -
             pt * rod_.f_psi.dot(qd) + 0.5 * rotary_ * pt * pt;
  if (has_slider_body()) {
    const double xs_dot = slider_body().getBodyOriginVelocity(s)[0];
    T += 0.5 * model_.options().slider_mass * xs_dot * xs_dot;
  }
  return T;
}

}  // namespace flexcrank::simbody
