#include "flexcrank/simbody/consistent_slider_crank.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "internal.h"

namespace flexcrank::simbody {
namespace {

using namespace SimTK;

// What the force needs, projected on the generalized coordinates
// g = (p, b): the carriers' p and the quasi-static shapes' b (z states),
// q = G g over the free dofs, G = [B, T_s] (rod without the slider mass).
struct CarrierSystem {
  ::Eigen::MatrixXd K, Cd, S, Mt, G[3];
  ::Eigen::VectorXd f_u, f_v, f_us, f_vpsi;
};
}  // namespace

// G^T Q on the carriers; Q from the moving-frame equations (docs/model.md).
// The quasi-static shapes (docs/model.md "Quasi-static shapes") have no
// inertia, so their rows of G^T Q vanish: with Q0 = Q at b' = 0,
//   (2 phi_t S_bb + Cd_bb) b' = Q0_b,  and the carriers get Q0_p - (2 phi_t S_pb + Cd_pb) b'.
class ConsistentSliderCrank::CarrierForce : public Force::Custom::Implementation {
 public:
  struct Scratch {
    ::Eigen::VectorXd g, gd, Q, bdot;
    ::Eigen::MatrixXd Cbb;
    ::Eigen::PartialPivLU<::Eigen::MatrixXd> lu;
    // What Q and bdot were evaluated at (realizeAcceleration reuses
    // calcForce's evaluation of the same state).
    double t = NAN;
    ::Eigen::VectorXd at_g, at_gd;
  };
  CarrierForce(const SimbodyMatterSubsystem& matter, const GeneralForceSubsystem& forces,
               std::vector<MobilizedBodyIndex> carriers, int quasi_static, CarrierSystem sys,
               const mechanism::PeriodicModel& model, double Omega)
      : matter_(matter),
        forces_(forces),
        carriers_(std::move(carriers)),
        nc_(static_cast<int>(carriers_.size())),
        ns_(quasi_static),
        s_(std::move(sys)),
        model_(model),
        Omega_(Omega),
        scratch_(make_scratch(nc_, ns_)) {}

  void realizeTopology(State& s) const override {
    scratch_.allocate(forces_, s);
    if (ns_ > 0) z_ = forces_.allocateZ(s, Vector(ns_, 0.0));
  }
  void realizeAcceleration(const State& s) const override {
    if (ns_ == 0) return;
    Scratch& w = scratch_.get(forces_, s);
    gather(s, w);
    if (!(w.t == s.getTime() && w.g == w.at_g && w.gd == w.at_gd)) evaluate(s, w);
    Vector& zdot = forces_.updZDot(s);
    for (int i = 0; i < ns_; ++i) zdot[z_ + i] = w.bdot(i);
  }

  void calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&, Vector& mobility) const override {
    Scratch& w = scratch_.get(forces_, s);
    evaluate(s, w);
    for (int j = 0; j < nc_; ++j) {
      matter_.getMobilizedBody(carriers_[static_cast<size_t>(j)]).applyOneMobilityForce(s, 0, w.Q(j), mobility);
    }
  }
  Real calcPotentialEnergy(const State& s) const override {
    Scratch& w = scratch_.get(forces_, s);
    gather(s, w);
    return 0.5 * w.g.dot(s_.K * w.g);
  }
  /// b and b' of a state (positions and velocities set).
  void quasi_static_state(const State& s, ::Eigen::VectorXd& b, ::Eigen::VectorXd& bdot) const {
    Scratch& w = scratch_.get(forces_, s);
    evaluate(s, w);
    b = w.g.tail(ns_);
    bdot = w.bdot;
  }
  void set_quasi_static(State& s, const ::Eigen::VectorXd& b) const {
    Vector& z = forces_.updZ(s);
    for (int i = 0; i < ns_; ++i) z[z_ + i] = b(i);
  }

 private:
  static Scratch make_scratch(int nc, int ns) {
    const ::Eigen::VectorXd z = ::Eigen::VectorXd::Zero(nc + ns);
    Scratch w;
    w.g = w.gd = w.Q = w.at_g = w.at_gd = z;
    w.bdot = ::Eigen::VectorXd::Zero(ns);
    w.Cbb = ::Eigen::MatrixXd::Zero(ns, ns);
    w.lu = ::Eigen::PartialPivLU<::Eigen::MatrixXd>(ns);
    return w;
  }
  void gather(const State& s, Scratch& w) const {
    for (int j = 0; j < nc_; ++j) {
      const MobilizedBody& mb = matter_.getMobilizedBody(carriers_[static_cast<size_t>(j)]);
      w.g(j) = mb.getOneQ(s, 0);
      w.gd(j) = mb.getOneU(s, 0);
    }
    if (ns_ > 0) {
      const Vector& z = forces_.getZ(s);
      for (int i = 0; i < ns_; ++i) {
        w.g(nc_ + i) = z[z_ + i];
        w.gd(nc_ + i) = 0;
      }
    }
  }
  // w.Q: the carriers' generalized forces (head nc), w.bdot.
  void evaluate(const State& s, Scratch& w) const {
    gather(s, w);
    const mechanism::RigidMotion m = model_.kinematics().exact(Omega_ * s.getTime());
    const double W2 = Omega_ * Omega_, pt = Omega_ * m.phi1, ptt = W2 * m.phi2;
    ::Eigen::VectorXd& Q = w.Q;
    Q.noalias() = (-W2 * m.a_i) * s_.f_u;
    Q.noalias() += (-W2 * m.a_j) * s_.f_v;
    Q.noalias() += (pt * pt) * s_.f_us;
    Q.noalias() += ptt * s_.f_vpsi;
    Q.noalias() -= s_.K * w.g;
    Q.noalias() += (pt * pt) * (s_.Mt * w.g);
    Q.noalias() -= ptt * (s_.S * w.g);
    Q.noalias() -= (2 * pt) * (s_.S * w.gd);
    Q.noalias() -= s_.Cd * w.gd;
    if (model_.options().geometric_stiffness) {
      const std::array<double, 3> N = model_.axial_force(s.getTime(), Omega_, mechanism::Kinematics::exact);
      for (int k = 0; k < 3; ++k) Q.noalias() -= N[static_cast<size_t>(k)] * (s_.G[k] * w.g);
    }
    if (ns_ == 0) return;
    w.Cbb = (2 * pt) * s_.S.bottomRightCorner(ns_, ns_) + s_.Cd.bottomRightCorner(ns_, ns_);
    w.lu.compute(w.Cbb);
    w.bdot = w.lu.solve(Q.tail(ns_));
    Q.head(nc_).noalias() -= (2 * pt) * (s_.S.topRightCorner(nc_, ns_) * w.bdot);
    Q.head(nc_).noalias() -= s_.Cd.topRightCorner(nc_, ns_) * w.bdot;
    w.t = s.getTime();
    w.at_g = w.g;
    w.at_gd = w.gd;
  }

  const SimbodyMatterSubsystem& matter_;
  const GeneralForceSubsystem& forces_;
  std::vector<MobilizedBodyIndex> carriers_;
  int nc_, ns_;
  CarrierSystem s_;
  const mechanism::PeriodicModel& model_;
  double Omega_;
  internal::ScratchSpace<Scratch> scratch_;
  mutable ZIndex z_;
};

namespace {

// Rows and columns of the free dofs.
::Eigen::MatrixXd free_part(const ::Eigen::MatrixXd& X, const std::vector<int>& free) {
  const int nf = static_cast<int>(free.size());
  ::Eigen::MatrixXd Y(nf, nf);
  for (int i = 0; i < nf; ++i) {
    for (int j = 0; j < nf; ++j) Y(i, j) = X(free[static_cast<size_t>(i)], free[static_cast<size_t>(j)]);
  }
  return Y;
}
::Eigen::VectorXd free_part(const ::Eigen::VectorXd& x, const std::vector<int>& free) {
  ::Eigen::VectorXd y(static_cast<::Eigen::Index>(free.size()));
  for (size_t i = 0; i < free.size(); ++i) y(static_cast<::Eigen::Index>(i)) = x(free[i]);
  return y;
}

// The rod's matrices and loads on the carriers and shapes G = [B, T_s].
CarrierSystem project_rod(const fe::RodMatrices& rod, const mechanism::PeriodicModel& model,
                          const std::vector<int>& free, const ::Eigen::MatrixXd& G) {
  auto proj = [&](const ::Eigen::MatrixXd& X) -> ::Eigen::MatrixXd { return G.transpose() * free_part(X, free) * G; };
  auto projv = [&](const ::Eigen::VectorXd& x) -> ::Eigen::VectorXd { return G.transpose() * free_part(x, free); };
  CarrierSystem cs;
  cs.K = proj(rod.K);
  cs.Cd = proj(model.rayleigh_damping());  // alpha M with the slider mass (docs/model.md "Damping")
  cs.S = proj(rod.S);
  cs.Mt = proj(rod.Mt);
  for (int k = 0; k < 3; ++k) cs.G[k] = proj(rod.G[k]);
  cs.f_u = projv(rod.f_u);
  cs.f_v = projv(rod.f_v);
  cs.f_us = projv(rod.f_us);
  cs.f_vpsi = projv(rod.f_vs + rod.f_psi);
  return cs;
}

}  // namespace

ConsistentSliderCrank::ConsistentSliderCrank(const mechanism::PeriodicModel& model, double Omega)
    : SliderCrankSystem(model, Omega, "consistent"), rod_(model.mesh().assemble(model.options().mass, 0.0)) {
  const fe::RodMesh& mesh = model.mesh();
  const int last = mesh.nodes() - 1;
  // Free dofs: everything but u_1, v_1 (and u_B, v_B when pinned), in order.
  for (int d = 0; d < mesh.dofs(); ++d) {
    const bool fixed = d == fe::RodMesh::u(0) || d == fe::RodMesh::v(0) ||
                       (!slider_end_ && (d == fe::RodMesh::u(last) || d == fe::RodMesh::v(last)));
    if (!fixed) free_.push_back(d);
  }
  const ::Eigen::MatrixXd G = build_carrier_basis(model);
  CarrierSystem cs = project_rod(rod_, model, free_, G);
  ::Eigen::VectorXd rot = ::Eigen::VectorXd::Zero(mesh.dofs());
  for (int i = 0; i <= last; ++i) {
    rot(fe::RodMesh::v(i)) = mesh.node_position(i);
    rot(fe::RodMesh::psi(i)) = 1;
  }
  rotary_ = rod_.f_psi.dot(rot);

  add_crank_and_rod_frame();
  add_slider_body();
  add_carriers(model, Omega);
  CarrierForce* force =
      new CarrierForce(matter_, forces_, carriers_, model.quasi_static(), std::move(cs), model, Omega);
  force_ = force;
  add_rod_force(force);
  finish();
}

// Carrier coordinates p: q_free = B p with B^T M B = I. Full model:
// B = R^{-T} (M = R R^T, Cholesky). Reduced model (docs/model.md "Modal
// reduction"): the model's basis over the independent dofs with v_B = 0,
// plus the unit v_B column for the slider end (v_B = tan(phi) u_B is the
// constraint, as in the full model), mass-orthonormalised.
// The quasi-static shapes (the model's last coordinates, u_B = v_B = 0)
// are z states: q_free = B p + T_s b (docs/model.md "Quasi-static shapes").
::Eigen::MatrixXd ConsistentSliderCrank::build_carrier_basis(const mechanism::PeriodicModel& model) {
  const int nf = static_cast<int>(free_.size());
  const ::Eigen::MatrixXd Mf = free_part(rod_.M, free_);
  const int ns = model.quasi_static(), nd = model.size() - ns;
  ::Eigen::MatrixXd B0;
  if (model.reduced()) {
    const fe::DofMap& d = model.dofs();
    const int extra = slider_end_ ? 1 : 0;
    B0.setZero(nf, nd + extra);
    quasi_static_.setZero(nf, ns);
    for (int i = 0; i < nf; ++i) {
      const int full = free_[static_cast<size_t>(i)];
      for (int a = 0; a < d.size(); ++a) {
        if (d.full_index[static_cast<size_t>(a)] != full) continue;
        B0.row(i).head(nd) = model.basis().row(a).head(nd);
        // Not a row of an empty matrix: its data is null (an offset on it is undefined).
        if (ns > 0) quasi_static_.row(i) = model.basis().row(a).tail(ns);
      }
      if (slider_end_ && full == d.tip_v_full) B0(i, nd) = 1;
    }
  } else {
    B0.setIdentity(nf, nf);
    quasi_static_.setZero(nf, 0);
  }
  ::Eigen::LLT<::Eigen::MatrixXd> llt(B0.transpose() * Mf * B0);
  if (llt.info() != ::Eigen::Success) {
    throw std::runtime_error("consistent Simbody model: mass matrix not positive definite");
  }
  basis_ = llt.matrixU().solve<::Eigen::OnTheRight>(B0);  // B0 U^{-1}, U = L^T
  ::Eigen::MatrixXd G(nf, basis_.cols() + ns);
  G << basis_, quasi_static_;
  // (p, b) = (G^T M G)^{-1} G^T M q (exact for q in the span; p = B^T M q without b).
  project_ = (G.transpose() * Mf * G).ldlt().solve(G.transpose() * Mf);
  return G;
}

// Unit-mass carriers on Ground (Simbody's mass matrix for p is I), and the
// slider end's constraint on them.
void ConsistentSliderCrank::add_carriers(const mechanism::PeriodicModel& model, double Omega) {
  const int last = model.mesh().nodes() - 1, nf = static_cast<int>(free_.size());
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
}

const char* ConsistentSliderCrank::representation() const {
  if (model_.quasi_static() > 0)
    return "modal (Craig-Bampton, mass-orthonormal carriers, quasi-static shapes as z states)";
  return model_.reduced() ? "modal (Craig-Bampton, mass-orthonormal carriers)"
                          : "consistent (mass-orthonormal carriers)";
}

void ConsistentSliderCrank::nodal_state(const State& s, ::Eigen::VectorXd& q, ::Eigen::VectorXd& qd,
                                        ::Eigen::VectorXd* qdd) const {
  const ::Eigen::Index nc = static_cast<::Eigen::Index>(carriers_.size());
  ::Eigen::VectorXd p(nc), pd(nc), pdd(nc);
  for (::Eigen::Index j = 0; j < nc; ++j) {
    const MobilizedBody& mb = matter_.getMobilizedBody(carriers_[static_cast<size_t>(j)]);
    p(j) = mb.getOneQ(s, 0);
    pd(j) = mb.getOneU(s, 0);
    if (qdd) pdd(j) = mb.getOneUDot(s, 0);
  }
  const int nd = model_.mesh().dofs();
  q.setZero(nd);
  qd.setZero(nd);
  ::Eigen::VectorXd x = basis_ * p, xd = basis_ * pd;
  if (quasi_static_.cols() > 0) {
    // The quasi-static shapes carry no acceleration (their inertia is dropped).
    ::Eigen::VectorXd b, bdot;
    force_->quasi_static_state(s, b, bdot);
    x.noalias() += quasi_static_ * b;
    xd.noalias() += quasi_static_ * bdot;
  }
  for (size_t j = 0; j < free_.size(); ++j) {
    q(free_[j]) = x(static_cast<::Eigen::Index>(j));
    qd(free_[j]) = xd(static_cast<::Eigen::Index>(j));
  }
  if (qdd) {
    qdd->setZero(nd);
    const ::Eigen::VectorXd xdd = basis_ * pdd;
    for (size_t j = 0; j < free_.size(); ++j) (*qdd)(free_[j]) = xdd(static_cast<::Eigen::Index>(j));
  }
}

void ConsistentSliderCrank::set_nodal_state(State& s, const ::Eigen::VectorXd& q, const ::Eigen::VectorXd& qd) const {
  const ::Eigen::Index nf = static_cast<::Eigen::Index>(free_.size());
  ::Eigen::VectorXd x(nf), xd(nf);
  for (::Eigen::Index j = 0; j < nf; ++j) {
    x(j) = q(free_[static_cast<size_t>(j)]);
    xd(j) = qd(free_[static_cast<size_t>(j)]);
  }
  // (p, b) from q; the shapes' rates are not states (they follow from the rest).
  const ::Eigen::VectorXd g = project_ * x, gd = project_ * xd;
  const ::Eigen::Index nc = static_cast<::Eigen::Index>(carriers_.size());
  for (::Eigen::Index j = 0; j < nc; ++j) {
    const MobilizedBody& mb = matter_.getMobilizedBody(carriers_[static_cast<size_t>(j)]);
    mb.setOneQ(s, 0, g(j));
    mb.setOneU(s, 0, gd(j));
  }
  if (quasi_static_.cols() > 0) force_->set_quasi_static(s, g.tail(quasi_static_.cols()));
}

::Eigen::VectorXd ConsistentSliderCrank::with_rigid_positions(const ::Eigen::VectorXd& q) const {
  ::Eigen::VectorXd qbar = q;
  for (int i = 0; i < model_.mesh().nodes(); ++i) qbar(fe::RodMesh::u(i)) += model_.mesh().node_position(i);
  return qbar;
}

void ConsistentSliderCrank::rod_inertia_resultants(const State& s, ::Eigen::Vector2d& F, double& H_A) const {
  // Material point A + rho(s), rho = (s + u) e_i + v e_j, frame angular
  // velocity -phi_t: r'' = a_A + rho'' + 2 w x rho' + w' x rho + w x (w x rho)
  // (frame components), integrated with the rod's own matrices (docs/model.md).
  ::Eigen::VectorXd q, qd, qdd;
  nodal_state(s, q, qd, &qdd);
  const ::Eigen::VectorXd qbar = with_rigid_positions(q);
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
  F = ::Eigen::Vector2d(Fi * c + Fj * sn, -Fi * sn + Fj * c);
  H_A = (Pi * aj - Pj * ai) + qbar.dot(rod_.S * qdd) - 2 * pt * qbar.dot(rod_.Mt * qd) -
        ptt * qbar.dot(rod_.Mt * qbar) + rod_.f_psi.dot(qdd) - ptt * rotary_;
}

double ConsistentSliderCrank::kinetic_energy(const State& s) const {
  ::Eigen::VectorXd q, qd;
  nodal_state(s, q, qd);
  const ::Eigen::VectorXd qbar = with_rigid_positions(q);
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
