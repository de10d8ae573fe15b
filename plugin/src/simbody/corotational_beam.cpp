#include "flexcrank/simbody/corotational_beam.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace flexcrank::simbody {
namespace {

using namespace SimTK;

double angle_of(const MobilizedBody& b, const State& s) {
  // The body's x axis in Ground (a UnitVec: indexing the Rotation's rows
  // trips GCC's -Warray-bounds inside SimTK's Row.h in sanitizer builds).
  const UnitVec3 x = b.getBodyRotation(s).x();
  return std::atan2(x[1], x[0]);
}

fe::PlanarNode gather(const MobilizedBody& b, const State& s, bool with_rates) {
  fe::PlanarNode p;
  const Vec3 r = b.getBodyOriginLocation(s);
  p.x = r[0];
  p.y = r[1];
  p.angle = angle_of(b, s);
  if (with_rates) {
    const Vec3 v = b.getBodyOriginVelocity(s);
    p.vx = v[0];
    p.vy = v[1];
    p.angular_velocity = b.getBodyAngularVelocity(s)[2];
  }
  return p;
}

std::vector<fe::PlanarNode> gather_all(const SimbodyMatterSubsystem& matter,
                                       const std::vector<MobilizedBodyIndex>& nodes, const State& s, bool with_rates) {
  std::vector<fe::PlanarNode> p;
  p.reserve(nodes.size());
  for (MobilizedBodyIndex i : nodes) p.push_back(gather(matter.getMobilizedBody(i), s, with_rates));
  return p;
}

// A node's q and u from its state in Ground (invalidates s's Position
// stage): a Planar node's q = (angle, x, y), u = q'; the tip on its line
// (a reversed BendStretch on the line's frame F) q = (line angle - angle,
// -s) for the point F + s d, u = q' (the normal offset and rate are the
// line's: zero).
void set_planar(const MobilizedBody& b, State& s, const fe::PlanarNode& p) {
  if (b.getNumQ(s) == 2) {
    const Transform& F = b.getDefaultInboardFrame();
    const Vec3 d = F.R().x();
    b.setOneQ(s, 0, std::atan2(d[1], d[0]) - p.angle);
    b.setOneQ(s, 1, -(d[0] * (p.x - F.p()[0]) + d[1] * (p.y - F.p()[1])));
    b.setOneU(s, 0, -p.angular_velocity);
    b.setOneU(s, 1, -(d[0] * p.vx + d[1] * p.vy));
    return;
  }
  b.setOneQ(s, 0, p.angle);
  b.setOneQ(s, 1, p.x);
  b.setOneQ(s, 2, p.y);
  b.setOneU(s, 0, p.angular_velocity);
  b.setOneU(s, 1, p.vx);
  b.setOneU(s, 2, p.vy);
}

SpatialVec spatial(const fe::PlanarLoad& f) {
  return SpatialVec(Vec3(0, 0, f.torque), Vec3(f.fx, f.fy, 0));
}

// Gathers the node states, evaluates the beam on plain numbers, scatters
// the node loads. The power its damping dissipates comes from the same
// evaluations, kept for dissipation() (a lazy cache entry of the state's
// q and u).
class BeamForce : public Force::Custom::Implementation {
 public:
  BeamForce(const SimbodyMatterSubsystem& matter, const GeneralForceSubsystem& forces,
            std::vector<MobilizedBodyIndex> nodes, const fe::CorotationalElement& sub,
            const fe::CorotationalLayout& layout, double alpha, fe::DampingFrame frame)
      : matter_(matter),
        forces_(forces),
        nodes_(std::move(nodes)),
        sub_(sub),
        layout_(layout),
        alpha_(alpha),
        frame_(frame) {}

  void realizeTopology(State& s) const override {
    dissipation_ = forces_.allocateLazyCacheEntry(s, Stage::Velocity, new Value<double>(0.0));
  }

  void calcForce(const State& s, Vector_<SpatialVec>& bodyForces, Vector_<Vec3>&, Vector&) const override {
    const bool rates = sub_.rayleigh_beta() > 0 || alpha_ > 0;
    const std::vector<fe::PlanarNode> p = gather_all(matter_, nodes_, s, rates);
    double P = 0;
    const std::vector<fe::PlanarLoad> f = fe::beam_loads(sub_, p, sub_.rayleigh_beta() > 0, &P);
    for (size_t i = 0; i < nodes_.size(); ++i) bodyForces[nodes_[i]] += spatial(f[i]);
    if (alpha_ > 0) {
      const std::vector<fe::PlanarLoad> d = fe::mass_damping_loads(layout_, p, alpha_, frame_);
      for (size_t i = 0; i < nodes_.size(); ++i) bodyForces[nodes_[i]] += spatial(d[i]);
      P += fe::mass_damping_power(layout_, p, alpha_, frame_);
    }
    Value<double>::updDowncast(forces_.updCacheEntry(s, dissipation_)) = P;
    forces_.markCacheValueRealized(s, dissipation_);
  }

  // The damping's power at s (through Velocity): calcForce's, or computed
  // in calcForce's order (the sub-elements', then alpha's) to the same bits.
  double dissipation(const State& s) const {
    if (forces_.isCacheValueRealized(s, dissipation_)) {
      return Value<double>::downcast(forces_.getCacheEntry(s, dissipation_));
    }
    const std::vector<fe::PlanarNode> p = gather_all(matter_, nodes_, s, true);
    double P = 0;
    for (size_t i = 0; i + 1 < p.size(); ++i) P += sub_.dissipation_rate(p[i], p[i + 1]);
    if (alpha_ > 0) P += fe::mass_damping_power(layout_, p, alpha_, frame_);
    return P;
  }
  Real calcPotentialEnergy(const State& s) const override {
    const std::vector<fe::PlanarNode> p = gather_all(matter_, nodes_, s, false);
    double U = 0;
    for (size_t i = 0; i + 1 < p.size(); ++i) U += sub_.strain_energy(p[i], p[i + 1]);
    return U;
  }

 private:
  const SimbodyMatterSubsystem& matter_;
  const GeneralForceSubsystem& forces_;
  std::vector<MobilizedBodyIndex> nodes_;
  fe::CorotationalElement sub_;
  fe::CorotationalLayout layout_;
  double alpha_;
  fe::DampingFrame frame_;
  mutable CacheEntryIndex dissipation_;
};

// Node 0's mobilizer on `parent`'s frame X_PF. The pin about -z turns
// both of its frames half a turn about x, and the slider turns them onto
// its line (Simbody's slider moves along x): the node's own frame keeps
// the parent frame's orientation, z up.
MobilizedBodyIndex attach_root(MobilizedBody& parent, const Transform& X_PF, const Body::Rigid& body,
                               BeamAttachment attachment, double slider_angle) {
  Transform turn;
  if (attachment == BeamAttachment::pin_about_minus_z) turn.updR().setRotationFromAngleAboutX(M_PI);
  if (attachment == BeamAttachment::slider) turn.updR().setRotationFromAngleAboutZ(slider_angle);
  switch (attachment) {
    case BeamAttachment::pin:
    case BeamAttachment::pin_about_minus_z:
      return MobilizedBody::Pin(parent, X_PF * turn, body, turn).getMobilizedBodyIndex();
    case BeamAttachment::slider:
      return MobilizedBody::Slider(parent, X_PF * turn, body, turn).getMobilizedBodyIndex();
    case BeamAttachment::weld:
      break;
  }
  return MobilizedBody::Weld(parent, X_PF, body, Transform()).getMobilizedBodyIndex();
}

}  // namespace

CorotationalBeam::CorotationalBeam(SimbodyMatterSubsystem& matter, GeneralForceSubsystem& forces,
                                   const fe::BeamSection& section, double L, int elements, const MobilizedBody& base,
                                   const Vec3& station, BeamAttachment attachment, double angle, double rayleigh_beta,
                                   fe::CorotationalElementKind element, double slider_angle, double rayleigh_alpha,
                                   const std::optional<TipLine>& tip_line)
    : matter_(matter),
      forces_(forces),
      layout_(fe::corotational_layout(section, L, elements, element)),
      sub_(section, layout_.sub_length, rayleigh_beta),
      alpha_(rayleigh_alpha),
      frame_(attachment == BeamAttachment::weld ? fe::DampingFrame::root : fe::DampingFrame::chord) {
  if (!(std::isfinite(rayleigh_alpha) && rayleigh_alpha >= 0)) {
    std::ostringstream os;
    os << "corotational beam: expected rayleigh_alpha >= 0, got " << rayleigh_alpha;
    throw std::invalid_argument(os.str());
  }
  for (int i = 0; i < layout_.nodes(); ++i) {
    const double m = layout_.mass[static_cast<size_t>(i)], J = layout_.rotary_inertia[static_cast<size_t>(i)];
    Body::Rigid body(MassProperties(m, Vec3(0), Inertia(J, J, J)));
    if (i > 0 && i + 1 == layout_.nodes() && tip_line) {
      // On the line: the line's frame F (x along it) turned by q0 about z,
      // then moved by -q1 along F's x (BendStretch reversed: its polar
      // coordinates read from the node back to F).
      Transform F;
      F.updR().setRotationFromAngleAboutZ(tip_line->angle);
      F.updP() = tip_line->point;
      nodes_.push_back(MobilizedBody::BendStretch(matter.Ground(), F, body, Transform(), MobilizedBody::Reverse)
                           .getMobilizedBodyIndex());
      continue;
    }
    if (i > 0) {
      nodes_.push_back(MobilizedBody::Planar(matter.Ground(), Transform(), body, Transform()).getMobilizedBodyIndex());
      continue;
    }
    // Built in place: Transform(Rotation(angle, ZAxis), station) trips GCC's
    // -Warray-bounds inside SimTK's Row.h in sanitizer builds.
    Transform X_PF;
    X_PF.updR().setRotationFromAngleAboutZ(angle);
    X_PF.updP() = station;
    nodes_.push_back(
        attach_root(matter.updMobilizedBody(base.getMobilizedBodyIndex()), X_PF, body, attachment, slider_angle));
  }
  auto* impl = new BeamForce(matter, forces, nodes_, sub_, layout_, alpha_, frame_);
  beam_force_ = impl;
  force_ = Force::Custom(forces, impl).getForceIndex();  // which owns impl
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
  const fe::PlanarNode p = gather(node(i), s, true);
  return {Vec2(p.x, p.y), Vec2(p.vx, p.vy), p.angle, p.angular_velocity};
}

std::vector<fe::PlanarNode> CorotationalBeam::planar_nodes(const State& s, bool with_rates) const {
  return gather_all(matter_, nodes_, s, with_rates);
}

const MobilizedBody& CorotationalBeam::node(int i) const {
  return matter_.getMobilizedBody(nodes_.at(static_cast<size_t>(i)));
}

const Force& CorotationalBeam::force() const {
  return forces_.getForce(force_);
}

double CorotationalBeam::deflection_from_chord(const State& s, double at) const {
  return fe::deflection_from_chord(layout_, planar_nodes(s, false), at);
}

void CorotationalBeam::set_node_state(State& s, int i, const fe::PlanarNode& p) const {
  const MobilizedBody& b = node(i);
  if (i > 0) {
    set_planar(b, s, p);
  } else if (b.getNumQ(s) == 1) {  // the Pin on the base: relative to its mobilizer frame F
    matter_.getSystem().realize(s, Stage::Velocity);
    const MobilizedBody& base = b.getParentMobilizedBody();
    const UnitVec3 fx = base.getBodyRotation(s) * b.getDefaultInboardFrame().R().x();
    const double w = base.getBodyAngularVelocity(s)[2];  // read before setting q invalidates it
    b.setOneQ(s, 0, p.angle - std::atan2(fx[1], fx[0]));
    b.setOneU(s, 0, p.angular_velocity - w);
  }
  matter_.getSystem().realize(s, Stage::Velocity);
}

void CorotationalBeam::set_rigid(State& s) const {
  const System& sys = matter_.getSystem();
  sys.realize(s, Stage::Velocity);
  const MobilizedBody& n0 = node(0);
  const Vec3 p0 = n0.getBodyOriginLocation(s), v0 = n0.getBodyOriginVelocity(s);
  const double th = angle_of(n0, s), w = n0.getBodyAngularVelocity(s)[2];
  for (int i = 1; i < nodes(); ++i) {
    const double x = layout_.station[static_cast<size_t>(i)];
    const double rx = x * std::cos(th), ry = x * std::sin(th);
    fe::PlanarNode p;  // along node 0's tangent, moving rigidly with it (v = v0 + w z x r)
    p.x = p0[0] + rx;
    p.y = p0[1] + ry;
    p.angle = th;
    p.vx = v0[0] - w * ry;
    p.vy = v0[1] + w * rx;
    p.angular_velocity = w;
    set_planar(node(i), s, p);
  }
  sys.realize(s, Stage::Velocity);
}

Vec3 CorotationalBeam::deformation(const State& s, int e) const {
  const ::Eigen::Vector3d d = sub_.evaluate(gather(node(e), s, false), gather(node(e + 1), s, false), false).d;
  return Vec3(d[0], d[1], d[2]);
}

double CorotationalBeam::strain_energy(const State& s) const {
  const std::vector<fe::PlanarNode> p = planar_nodes(s, false);
  double U = 0;
  for (size_t i = 0; i + 1 < p.size(); ++i) U += sub_.strain_energy(p[i], p[i + 1]);
  return U;
}

std::vector<CorotationalBeam::Resultants> CorotationalBeam::resultants(const State& s) const {
  const bool rates = sub_.rayleigh_beta() > 0;
  const std::vector<fe::PlanarNode> p = planar_nodes(s, rates);
  std::vector<Resultants> r;
  for (size_t i = 0; i + 1 < p.size(); ++i) {
    const fe::CorotationalEvaluation E = sub_.evaluate(p[i], p[i + 1], rates);
    r.push_back({E.natural[0], -(E.natural[1] + E.natural[2]) / E.ell, E.natural[1], E.natural[2]});
  }
  return r;
}

SpatialVec CorotationalBeam::node_force(const State& s, int i) const {
  const bool rates = sub_.rayleigh_beta() > 0;
  SpatialVec F(Vec3(0), Vec3(0));
  if (i > 0) F += spatial(sub_.evaluate(gather(node(i - 1), s, rates), gather(node(i), s, rates), rates).on_b);
  if (i + 1 < nodes())
    F += spatial(sub_.evaluate(gather(node(i), s, rates), gather(node(i + 1), s, rates), rates).on_a);
  if (alpha_ > 0)
    F += spatial(fe::mass_damping_loads(layout_, planar_nodes(s, true), alpha_, frame_)[static_cast<size_t>(i)]);
  return F;
}

double CorotationalBeam::dissipation_rate(const State& s) const {
  if (sub_.rayleigh_beta() == 0 && alpha_ == 0) return 0;
  return static_cast<const BeamForce*>(beam_force_)->dissipation(s);
}

PeakStress peak_stress(const fe::BeamSection& section, const std::vector<CorotationalBeam::Resultants>& r) {
  PeakStress p;
  const double c = std::sqrt(12 * section.I() / section.A()) / 2;
  for (size_t e = 0; e < r.size(); ++e) {
    const CorotationalBeam::Resultants& x = r[e];
    const double M = std::max(std::abs(x.M_a), std::abs(x.M_b));
    const double sigma = std::abs(x.N) / section.A() + M * c / section.I();
    const double strain = std::abs(x.N) / (section.E() * section.A()) + M * c / (section.E() * section.I());
    p.strain = std::max(p.strain, strain);
    if (sigma > p.stress) {
      p.stress = sigma;
      p.element = static_cast<int>(e) + 1;
    }
  }
  return p;
}

}  // namespace flexcrank::simbody
