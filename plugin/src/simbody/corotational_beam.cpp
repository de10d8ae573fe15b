#include "flexcrank/simbody/corotational_beam.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "flexcrank/fe/timoshenko_element.h"

namespace flexcrank::simbody {
namespace {

using namespace SimTK;

double wrap(double x) {
  return x - 2 * Pi * std::round(x / (2 * Pi));
}

double angle_of(const MobilizedBody& b, const State& s) {
  // The body's x axis in Ground (a UnitVec: indexing the Rotation's rows
  // trips GCC's -Warray-bounds inside SimTK's Row.h in sanitizer builds).
  const UnitVec3 x = b.getBodyRotation(s).x();
  return std::atan2(x[1], x[0]);
}

// One element's chord frame and natural deformations (and their rates).
struct Element {
  Vec3 e, n;   // chord tangent and normal (z = 0)
  double ell;  // chord length
  Vec3 d, dd;  // (ell - l, psi_a, psi_b) and rates
};

Element element(const MobilizedBody& a, const MobilizedBody& b, const State& s, double l, bool rates) {
  Element E;
  const Vec3 D = b.getBodyOriginLocation(s) - a.getBodyOriginLocation(s);
  E.ell = std::sqrt(D[0] * D[0] + D[1] * D[1]);
  E.e = Vec3(D[0] / E.ell, D[1] / E.ell, 0);
  E.n = Vec3(-E.e[1], E.e[0], 0);
  const double beta = std::atan2(E.e[1], E.e[0]);
  E.d = Vec3(E.ell - l, wrap(angle_of(a, s) - beta), wrap(angle_of(b, s) - beta));
  E.dd = Vec3(0);
  if (rates) {
    const Vec3 V = b.getBodyOriginVelocity(s) - a.getBodyOriginVelocity(s);
    const double beta_dot = dot(E.n, V) / E.ell;
    E.dd = Vec3(dot(E.e, V), a.getBodyAngularVelocity(s)[2] - beta_dot, b.getBodyAngularVelocity(s)[2] - beta_dot);
  }
  return E;
}

class BeamForce : public Force::Custom::Implementation {
 public:
  BeamForce(const SimbodyMatterSubsystem& matter, std::vector<MobilizedBodyIndex> nodes, const Mat33& Kn, double l,
            double beta)
      : matter_(matter), nodes_(std::move(nodes)), Kn_(Kn), l_(l), beta_(beta) {}

  void calcForce(const State& s, Vector_<SpatialVec>& bodyForces, Vector_<Vec3>&, Vector&) const override {
    for (size_t i = 0; i + 1 < nodes_.size(); ++i) {
      const MobilizedBody& a = matter_.getMobilizedBody(nodes_[i]);
      const MobilizedBody& b = matter_.getMobilizedBody(nodes_[i + 1]);
      const Element E = element(a, b, s, l_, beta_ > 0);
      const Vec3 f = Kn_ * (E.d + beta_ * E.dd);  // (N, M_a, M_b)
      const Vec3 Fa = f[0] * E.e - (f[1] + f[2]) / E.ell * E.n;
      a.applyBodyForce(s, SpatialVec(Vec3(0, 0, -f[1]), Fa), bodyForces);
      b.applyBodyForce(s, SpatialVec(Vec3(0, 0, -f[2]), -Fa), bodyForces);
    }
  }
  Real calcPotentialEnergy(const State& s) const override {
    double U = 0;
    for (size_t i = 0; i + 1 < nodes_.size(); ++i) {
      const Element E =
          element(matter_.getMobilizedBody(nodes_[i]), matter_.getMobilizedBody(nodes_[i + 1]), s, l_, false);
      U += 0.5 * dot(E.d, Kn_ * E.d);
    }
    return U;
  }

 private:
  const SimbodyMatterSubsystem& matter_;
  std::vector<MobilizedBodyIndex> nodes_;
  Mat33 Kn_;
  double l_, beta_;
};

}  // namespace

CorotationalBeam::CorotationalBeam(SimbodyMatterSubsystem& matter, GeneralForceSubsystem& forces,
                                   const fe::BeamSection& section, double L, int elements, const MobilizedBody& base,
                                   const Vec3& station, BeamAttachment attachment, double angle, double rayleigh_beta)
    : matter_(matter), forces_(forces), L_(L), beta_(rayleigh_beta) {
  if (!(std::isfinite(L) && L > 0) || elements < 1 || elements > 1000 ||
      !(std::isfinite(rayleigh_beta) && rayleigh_beta >= 0)) {
    std::ostringstream os;
    os << "corotational beam: expected L > 0, 1..1000 elements and rayleigh_beta >= 0, got " << L << ", " << elements
       << ", " << rayleigh_beta;
    throw std::invalid_argument(os.str());
  }
  const double l = L / elements;
  const fe::TimoshenkoElement el(section, l);
  const int idx[3] = {3, 2, 5};  // u_2, psi_1, psi_2 of (u1, v1, psi1, u2, v2, psi2)
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) Kn_(i, j) = el.stiffness()(idx[i], idx[j]);
  }
  for (int i = 0; i <= elements; ++i) {
    const double share = (i == 0 || i == elements) ? 0.5 : 1.0;
    const double m = share * section.rhoA() * l, J = share * section.rhoI() * l;
    Body::Rigid body(MassProperties(m, Vec3(0), Inertia(J, J, J)));
    if (i == 0) {
      // Built in place: Transform(Rotation(angle, ZAxis), station) trips GCC's
      // -Warray-bounds inside SimTK's Row.h in sanitizer builds.
      Transform X_PF;
      X_PF.updR().setRotationFromAngleAboutZ(angle);
      X_PF.updP() = station;
      if (attachment == BeamAttachment::pin) {
        nodes_.push_back(
            MobilizedBody::Pin(matter.updMobilizedBody(base.getMobilizedBodyIndex()), X_PF, body, Transform())
                .getMobilizedBodyIndex());
      } else {
        nodes_.push_back(
            MobilizedBody::Weld(matter.updMobilizedBody(base.getMobilizedBodyIndex()), X_PF, body, Transform())
                .getMobilizedBodyIndex());
      }
    } else {
      nodes_.push_back(MobilizedBody::Planar(matter.Ground(), Transform(), body, Transform()).getMobilizedBodyIndex());
    }
  }
  force_ = Force::Custom(forces, new BeamForce(matter, nodes_, Kn_, l, rayleigh_beta)).getForceIndex();
}

int CorotationalBeam::attach_end(MobilizedBody& body, const Vec3& station, EndAttachment kind,
                                 const UnitVec3& direction) {
  MobilizedBody& last = matter_.updMobilizedBody(nodes_.back());
  // The node's origin in the body's plane(s) through the station: the
  // line's normal for point_on_line, both in-plane axes for pin and weld.
  const UnitVec3 along = kind == EndAttachment::point_on_line ? direction : UnitVec3(1, 0, 0);
  const UnitVec3 normal(-along[1], along[0], 0);
  Constraint::PointInPlane(body, normal, dot(normal, station), last, Vec3(0));
  if (kind == EndAttachment::point_on_line) return 1;
  Constraint::PointInPlane(body, along, dot(along, station), last, Vec3(0));
  if (kind == EndAttachment::pin) return 2;
  // Weld: the node's y axis stays perpendicular to `direction` (the
  // ConstantAngle default, 90 degrees), so its x axis stays along it.
  Constraint::ConstantAngle(body, direction, last, UnitVec3(0, 1, 0));
  return 3;
}

CorotationalBeam::NodeState CorotationalBeam::node_state(const State& s, int i) const {
  const MobilizedBody& b = node(i);
  const Vec3 p = b.getBodyOriginLocation(s), v = b.getBodyOriginVelocity(s);
  return {Vec2(p[0], p[1]), Vec2(v[0], v[1]), angle_of(b, s), b.getBodyAngularVelocity(s)[2]};
}

const MobilizedBody& CorotationalBeam::node(int i) const {
  return matter_.getMobilizedBody(nodes_.at(static_cast<size_t>(i)));
}

const Force& CorotationalBeam::force() const {
  return forces_.getForce(force_);
}

void CorotationalBeam::set_rigid(State& s) const {
  const System& sys = matter_.getSystem();
  sys.realize(s, Stage::Velocity);
  const MobilizedBody& n0 = node(0);
  const Vec3 p0 = n0.getBodyOriginLocation(s), v0 = n0.getBodyOriginVelocity(s);
  const double th = angle_of(n0, s), w = n0.getBodyAngularVelocity(s)[2];
  const double l = L_ / (nodes() - 1);
  for (int i = 1; i < nodes(); ++i) {
    const Vec3 r(i * l * std::cos(th), i * l * std::sin(th), 0);
    const MobilizedBody& b = node(i);  // Planar: q = (angle, x, y), u = qdot
    b.setOneQ(s, 0, th);
    b.setOneQ(s, 1, p0[0] + r[0]);
    b.setOneQ(s, 2, p0[1] + r[1]);
    b.setOneU(s, 0, w);
    b.setOneU(s, 1, v0[0] - w * r[1]);
    b.setOneU(s, 2, v0[1] + w * r[0]);
  }
  sys.realize(s, Stage::Velocity);
}

Vec3 CorotationalBeam::deformation(const State& s, int e) const {
  return element(node(e), node(e + 1), s, L_ / (nodes() - 1), false).d;
}

double CorotationalBeam::strain_energy(const State& s) const {
  double U = 0;
  for (int e = 0; e + 1 < nodes(); ++e) {
    const Vec3 d = deformation(s, e);
    U += 0.5 * dot(d, Kn_ * d);
  }
  return U;
}

std::vector<CorotationalBeam::Resultants> CorotationalBeam::resultants(const State& s) const {
  std::vector<Resultants> r;
  const double l = L_ / (nodes() - 1);
  for (int e = 0; e + 1 < nodes(); ++e) {
    const Element E = element(node(e), node(e + 1), s, l, beta_ > 0);
    const Vec3 f = Kn_ * (E.d + beta_ * E.dd);
    r.push_back({f[0], -(f[1] + f[2]) / E.ell, f[1], f[2]});
  }
  return r;
}

}  // namespace flexcrank::simbody

namespace flexcrank::simbody {

SpatialVec CorotationalBeam::node_force(const State& s, int i) const {
  const double l = L_ / (nodes() - 1);
  SpatialVec F(Vec3(0), Vec3(0));
  for (int e = std::max(0, i - 1); e <= std::min(i, nodes() - 2); ++e) {
    const Element E = element(node(e), node(e + 1), s, l, beta_ > 0);
    const Vec3 f = Kn_ * (E.d + beta_ * E.dd);
    const Vec3 Fa = f[0] * E.e - (f[1] + f[2]) / E.ell * E.n;
    if (e == i)
      F += SpatialVec(Vec3(0, 0, -f[1]), Fa);  // i is node a of element e
    else
      F += SpatialVec(Vec3(0, 0, -f[2]), -Fa);  // i is node b
  }
  return F;
}

double CorotationalBeam::dissipation_rate(const State& s) const {
  if (beta_ == 0) return 0;
  const double l = L_ / (nodes() - 1);
  double P = 0;
  for (int e = 0; e + 1 < nodes(); ++e) {
    const Element E = element(node(e), node(e + 1), s, l, true);
    P += beta_ * dot(E.dd, Kn_ * E.dd);
  }
  return P;
}

}  // namespace flexcrank::simbody
