#include "flexcrank/simbody/consistent_slider_crank.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "flexcrank/simbody/node_body_slider_crank.h"  // slider_end_errors
#include "internal.h"

namespace flexcrank::simbody {
namespace {

using namespace SimTK;

// What the force and the constraint need over the free dofs.
struct FreeSystem {
  Eigen::MatrixXd K, Cd, S, Mt;
  Eigen::VectorXd f_u, f_v, f_us, f_vpsi;
  Eigen::MatrixXd L;       // Cholesky factor R of M (lower)
  Eigen::MatrixXd Rt_inv;  // R^{-T}
};

// R^{-1} Q on the carriers; Q from the moving-frame equations (docs/model.md).
class CarrierForce : public Force::Custom::Implementation {
 public:
  CarrierForce(const SimbodyMatterSubsystem& matter, std::vector<MobilizedBodyIndex> carriers,
               FreeSystem sys, const mechanism::SliderCrankKinematics& k, double Omega)
      : matter_(matter), carriers_(std::move(carriers)), s_(std::move(sys)), k_(k), Omega_(Omega) {}

  void gather(const State& s, Eigen::VectorXd& p, Eigen::VectorXd& pd) const {
    const int n = static_cast<int>(carriers_.size());
    p.resize(n);
    pd.resize(n);
    for (int j = 0; j < n; ++j) {
      const MobilizedBody& mb = matter_.getMobilizedBody(carriers_[static_cast<size_t>(j)]);
      p(j) = mb.getOneQ(s, 0);
      pd(j) = mb.getOneU(s, 0);
    }
  }
  void calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&, Vector& mobility) const override {
    // TODO(issue 3): scratch in a Simbody cache entry (this allocates).
    Eigen::VectorXd p, pd;
    gather(s, p, pd);
    const Eigen::VectorXd q = s_.Rt_inv * p, qd = s_.Rt_inv * pd;
    const mechanism::RigidMotion m = k_.exact(Omega_ * s.getTime());
    const double W2 = Omega_ * Omega_, pt = Omega_ * m.phi1, ptt = W2 * m.phi2;
    const Eigen::VectorXd Q = -W2 * m.a_i * s_.f_u - W2 * m.a_j * s_.f_v + pt * pt * s_.f_us +
                              ptt * s_.f_vpsi - (s_.K * q - pt * pt * (s_.Mt * q) + ptt * (s_.S * q)) -
                              (2 * pt * (s_.S * qd) + s_.Cd * qd);
    const Eigen::VectorXd f = s_.L.triangularView<Eigen::Lower>().solve(Q);  // R^{-1} Q
    for (size_t j = 0; j < carriers_.size(); ++j) {
      matter_.getMobilizedBody(carriers_[j]).applyOneMobilityForce(s, 0, f(static_cast<Eigen::Index>(j)), mobility);
    }
  }
  Real calcPotentialEnergy(const State& s) const override {
    Eigen::VectorXd p, pd;
    gather(s, p, pd);
    const Eigen::VectorXd q = s_.Rt_inv * p;
    return 0.5 * q.dot(s_.K * q);
  }

 private:
  const SimbodyMatterSubsystem& matter_;
  std::vector<MobilizedBodyIndex> carriers_;
  FreeSystem s_;
  mechanism::SliderCrankKinematics k_;
  double Omega_;
};

// The slider condition on the carriers: u_B = a_u . p, v_B = a_v . p with
// a_u, a_v the rows of R^{-T} for u_B, v_B (nonzero only from those dofs on,
// R^{-T} being upper triangular); forces G^T lambda, G = -sin a_u + cos a_v.
class CarrierSliderEnd : public Constraint::Custom::Implementation {
 public:
  CarrierSliderEnd(SimbodyMatterSubsystem& matter, const std::vector<MobilizedBody>& carriers,
                   const Eigen::VectorXd& a_u, const Eigen::VectorXd& a_v,
                   const mechanism::SliderCrankKinematics& k, double Omega)
      : Implementation(matter, 1, 0, 0), k_(k), Omega_(Omega) {
    for (size_t j = 0; j < carriers.size(); ++j) {
      const Eigen::Index i = static_cast<Eigen::Index>(j);
      if (a_u(i) == 0.0 && a_v(i) == 0.0) continue;
      cm_.push_back(addConstrainedMobilizer(carriers[j]));
      au_.push_back(a_u(i));
      av_.push_back(a_v(i));
    }
  }
  Implementation* clone() const override { return new CarrierSliderEnd(*this); }

  void calcPositionErrors(const State& s, const Array_<Transform, ConstrainedBodyIndex>&,
                          const Array_<Real, ConstrainedQIndex>& q, Array_<Real>& perr) const override {
    const auto [u, v] = end_values([&](size_t j) { return getOneQ(s, q, cm_[j], kQ); });
    perr[0] = slider_end_errors(u, v, 0, 0, 0, 0, motion(s).phi, 0, 0).perr;
  }
  void calcPositionDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>&,
                             const Array_<Real, ConstrainedQIndex>& qd, Array_<Real>& pverr) const override {
    const auto [u, v] = end_values([&](size_t j) { return getOneQFromState(s, cm_[j], kQ); });
    const auto [ud, vd] = end_values([&](size_t j) { return getOneQDot(s, qd, cm_[j], kQ); });
    const mechanism::RigidMotion m = motion(s);
    pverr[0] = slider_end_errors(u, v, ud, vd, 0, 0, m.phi, Omega_ * m.phi1, 0).pverr;
  }
  void calcPositionDotDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>&,
                                const Array_<Real, ConstrainedQIndex>& qdd, Array_<Real>& paerr) const override {
    const auto [u, v] = end_values([&](size_t j) { return getOneQFromState(s, cm_[j], kQ); });
    const auto [ud, vd] = end_values([&](size_t j) { return getOneQDotFromState(s, cm_[j], kQ); });
    const auto [udd, vdd] = end_values([&](size_t j) { return getOneQDotDot(s, qdd, cm_[j], kQ); });
    const mechanism::RigidMotion m = motion(s);
    paerr[0] = slider_end_errors(u, v, ud, vd, udd, vdd, m.phi, Omega_ * m.phi1, Omega_ * Omega_ * m.phi2).paerr;
  }
  void addInPositionConstraintForces(const State& s, const Array_<Real>& lambda,
                                     Array_<SpatialVec, ConstrainedBodyIndex>&,
                                     Array_<Real, ConstrainedQIndex>& qForces) const override {
    const double phi = motion(s).phi, c = std::cos(phi), sn = std::sin(phi);
    for (size_t j = 0; j < cm_.size(); ++j) {
      addInOneQForce(s, cm_[j], kQ, (-sn * au_[j] + c * av_[j]) * lambda[0], qForces);
    }
  }

 private:
  inline static const MobilizerQIndex kQ{0};
  // (a_u . x, a_v . x) for x_j = carrier(j): u_B, v_B or their derivatives.
  template <class Carrier>
  std::pair<double, double> end_values(Carrier carrier) const {
    double u = 0, v = 0;
    for (size_t j = 0; j < cm_.size(); ++j) {
      const double x = carrier(j);
      u += au_[j] * x;
      v += av_[j] * x;
    }
    return {u, v};
  }
  mechanism::RigidMotion motion(const State& s) const { return k_.exact(Omega_ * s.getTime()); }
  mechanism::SliderCrankKinematics k_;
  double Omega_;
  std::vector<ConstrainedMobilizerIndex> cm_;
  std::vector<double> au_, av_;
};

}  // namespace

ConsistentSliderCrank::ConsistentSliderCrank(const mechanism::PeriodicModel& model, double Omega)
    : model_(model), Omega_(Omega), matter_(system_), forces_(system_) {
  const mechanism::PeriodicModelOptions& o = model.options();
  if (o.slider_mass != 0 || o.geometric_stiffness) {
    throw std::invalid_argument(
        "consistent Simbody model: supports no slider mass and no geometric stiffness so far");
  }
  if (!(std::isfinite(Omega) && Omega > 0)) {
    std::ostringstream os;
    os << "consistent Simbody model: Omega must be > 0, got " << Omega;
    throw std::invalid_argument(os.str());
  }
  const bool slider = o.bc == fe::BoundaryCondition::slider;
  const fe::RodMesh& mesh = model.mesh();
  const int last = mesh.nodes() - 1;
  // Free dofs: everything but u_1, v_1 (and u_B, v_B when pinned), in order.
  std::vector<int> free;
  for (int d = 0; d < mesh.dofs(); ++d) {
    const bool fixed = d == fe::RodMesh::u(0) || d == fe::RodMesh::v(0) ||
                       (!slider && (d == fe::RodMesh::u(last) || d == fe::RodMesh::v(last)));
    if (!fixed) free.push_back(d);
  }
  const int nf = static_cast<int>(free.size());
  auto sub = [&](const Eigen::MatrixXd& X) {
    Eigen::MatrixXd Y(nf, nf);
    for (int i = 0; i < nf; ++i) {
      for (int j = 0; j < nf; ++j) Y(i, j) = X(free[static_cast<size_t>(i)], free[static_cast<size_t>(j)]);
    }
    return Y;
  };
  auto subv = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd y(nf);
    for (int i = 0; i < nf; ++i) y(i) = x(free[static_cast<size_t>(i)]);
    return y;
  };
  const fe::RodMatrices& rod = model.rod();
  FreeSystem fs;
  fs.K = sub(rod.K);
  fs.Cd = sub(model.rayleigh_damping());
  fs.S = sub(rod.S);
  fs.Mt = sub(rod.Mt);
  fs.f_u = subv(rod.f_u);
  fs.f_v = subv(rod.f_v);
  fs.f_us = subv(rod.f_us);
  fs.f_vpsi = subv(rod.f_vs + rod.f_psi);
  Eigen::LLT<Eigen::MatrixXd> llt(sub(rod.M));
  if (llt.info() != Eigen::Success) throw std::runtime_error("consistent Simbody model: mass matrix not positive definite");
  fs.L = llt.matrixL();
  fs.Rt_inv = fs.L.transpose().triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(nf, nf));
  Rt_inv_ = fs.Rt_inv;

  for (int full : model.dofs().full_index) {
    for (int i = 0; i < nf; ++i) {
      if (free[static_cast<size_t>(i)] == full) independent_.push_back(i);
    }
  }

  internal::add_crank_and_rod_frame(matter_, model.kinematics(), Omega);
  // Unit-mass carriers on Ground: Simbody's mass matrix for p is I.
  Body::Rigid unit(MassProperties(1, Vec3(0), Inertia(1)));
  std::vector<MobilizedBody> carriers;
  for (int i = 0; i < nf; ++i) {
    MobilizedBody::Slider c(matter_.Ground(), Transform(), unit, Transform());
    carriers.push_back(c);
    carriers_.push_back(c.getMobilizedBodyIndex());
  }
  if (slider) {
    int iu = -1, iv = -1;
    for (int i = 0; i < nf; ++i) {
      if (free[static_cast<size_t>(i)] == fe::RodMesh::u(last)) iu = i;
      if (free[static_cast<size_t>(i)] == fe::RodMesh::v(last)) iv = i;
    }
    Constraint::Custom(new CarrierSliderEnd(matter_, carriers, Rt_inv_.row(iu).transpose(),
                                            Rt_inv_.row(iv).transpose(), model.kinematics(), Omega));
  }
  Force::Custom(forces_, new CarrierForce(matter_, carriers_, std::move(fs), model.kinematics(), Omega));

  system_.realizeTopology();
  initial_ = system_.getDefaultState();
  system_.realize(initial_, Stage::Velocity);
}

Eigen::VectorXd ConsistentSliderCrank::independent_dofs(const SimTK::State& s) const {
  Eigen::VectorXd p(static_cast<Eigen::Index>(carriers_.size()));
  for (size_t j = 0; j < carriers_.size(); ++j) {
    p(static_cast<Eigen::Index>(j)) = matter_.getMobilizedBody(carriers_[j]).getOneQ(s, 0);
  }
  const Eigen::VectorXd q = Rt_inv_ * p;
  Eigen::VectorXd x(static_cast<Eigen::Index>(independent_.size()));
  for (size_t i = 0; i < independent_.size(); ++i) x(static_cast<Eigen::Index>(i)) = q(independent_[i]);
  return x;
}

}  // namespace flexcrank::simbody
