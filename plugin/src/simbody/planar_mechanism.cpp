#include "flexcrank/simbody/planar_mechanism.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "energy_balance.h"
#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/simbody/integrators.h"
#include "steady_estimate.h"

namespace flexcrank::simbody {

using model::InputError;
using model::PlanarJointKind;
using SimTK::MobilizedBody;
using SimTK::State;
using SimTK::Transform;
using SimTK::Vec3;

namespace {

// Loops close to this fraction of the mechanism's size (docs/mechanism_file.md).
constexpr double kAssemblyTolerance = 1e-10;
// Singular values below this fraction of the largest count as zero in the
// rank checks at the assembled pose.
constexpr double kRankTolerance = 1e-9;
// A mass matrix whose reciprocal condition number is below this is
// singular (masses may differ by many orders, rounding may not).
constexpr double kSingularMass = 1e-14;

std::string fmt(double v) {
  return model::format_number(v);
}

// Built in place: Transform(Rotation(angle, axis), p) trips GCC's
// -Warray-bounds inside SimTK's Row.h in sanitizer builds.
Transform planar(double x, double y, double yaw) {
  Transform X;
  X.updR().setRotationFromAngleAboutZ(yaw);
  X.updP() = Vec3(x, y, 0);
  return X;
}

Transform turned_about_x(double angle) {
  Transform X;
  X.updR().setRotationFromAngleAboutX(angle);
  return X;
}

SimTK::Body::Rigid rigid_body(const model::PlanarLink& l) {
  if (l.massless) return SimTK::Body::Rigid(SimTK::MassProperties(0, Vec3(0), SimTK::Inertia(0)));
  // Out-of-plane moments do not act on planar motion: izz about each axis
  // keeps the inertia physical.
  const Vec3 com(l.com_x, l.com_y, 0);
  const SimTK::Inertia about_com(l.izz, l.izz, l.izz);
  return SimTK::Body::Rigid(SimTK::MassProperties(l.mass, com, about_com.shiftFromMassCenter(-com, l.mass)));
}

Eigen::MatrixXd to_eigen(const SimTK::Matrix& m) {
  Eigen::MatrixXd out(m.nrow(), m.ncol());
  for (int i = 0; i < m.nrow(); ++i)
    for (int k = 0; k < m.ncol(); ++k) out(i, k) = m(i, k);
  return out;
}

int rank(const Eigen::MatrixXd& a, double tolerance = kRankTolerance) {
  if (a.rows() == 0 || a.cols() == 0) return 0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a);
  const Eigen::VectorXd& s = svd.singularValues();
  int r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s(i) > tolerance * s(0)) ++r;
  return r;
}

// The normal forces N = N0 + K F across guides whose frictions F follow
// F_i = -(f_i + mu_i |N_i|) t_i: the signs of N guessed from N0, the law
// solved as linear for them, and a sign that comes out wrong flipped until
// all agree. False when none do or the system is singular (the frictions
// would lock or drive the guides: too large a coefficient for the pose);
// `failing` is then the first guide whose sign disagreed last, or -1 for a
// singular system (no one guide to name).
bool solve_friction_signs(const Eigen::VectorXd& N0, const Eigen::MatrixXd& K, const Eigen::VectorXd& t,
                          const Eigen::VectorXd& f, const Eigen::VectorXd& mu, Eigen::VectorXd& N,
                          Eigen::Index& failing) {
  const Eigen::Index n = N0.size();
  Eigen::VectorXd sigma = N0.unaryExpr([](double v) { return v < 0 ? -1.0 : 1.0; });
  for (int attempt = 0; attempt <= 4 * n; ++attempt) {
    failing = -1;
    const Eigen::VectorXd d = t.cwiseProduct(mu).cwiseProduct(sigma);
    const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(n, n) + d.asDiagonal() * K;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
    if (!lu.isInvertible()) return false;
    const Eigen::VectorXd F = lu.solve(-t.cwiseProduct(f + mu.cwiseProduct(sigma).cwiseProduct(N0)));
    N = N0 + K * F;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (sigma(i) * N(i) < -1e-12 * (1 + std::abs(N0(i)))) {
        sigma(i) = -sigma(i);
        if (failing < 0) failing = i;
      }
    }
    if (failing < 0) return true;
  }
  return false;
}

}  // namespace

namespace {

// Every joint's motor, effort table, damping and friction as mobility
// forces (PlanarMechanism::joint_load).
class JointLoads : public SimTK::Force::Custom::Implementation {
 public:
  JointLoads(const PlanarMechanism& m, std::vector<MobilizedBody> bodies, const SimTK::GeneralForceSubsystem& forces,
             SimTK::CacheEntryIndex& normals)
      : m_(m), bodies_(std::move(bodies)), forces_(forces), normals_(normals) {}
  void realizeTopology(State& s) const override {
    normals_ = forces_.allocateLazyCacheEntry(s, SimTK::Stage::Velocity, new SimTK::Value<std::vector<double>>());
  }
  // Before Dynamics: the normal forces realize copies of the state, and the
  // force subsystem's realization of Dynamics is not reentrant.
  void realizeVelocity(const State& s) const override { m_.cache_guide_normals(s); }
  void calcForce(const State& s, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobility) const override {
    for (size_t j = 0; j < bodies_.size(); ++j) {
      if (m_.spec().joints[j].kind == PlanarJointKind::weld) continue;
      const PlanarMechanism::JointLoad l = m_.joint_load(s, j);
      bodies_[j].applyOneMobilityForce(s, 0, l.motor + l.table + l.damping + l.friction, mobility);
    }
  }
  SimTK::Real calcPotentialEnergy(const State&) const override { return 0; }

 private:
  const PlanarMechanism& m_;
  std::vector<MobilizedBody> bodies_;
  const SimTK::GeneralForceSubsystem& forces_;
  SimTK::CacheEntryIndex& normals_;
};

// Integrates the powers into five z states with the integrator's own error
// control (PlanarMechanism::work).
class WorkLedger : public SimTK::Force::Custom::Implementation {
 public:
  WorkLedger(const PlanarMechanism& m, const SimTK::GeneralForceSubsystem& forces, SimTK::ZIndex& z)
      : m_(m), forces_(forces), z_(z) {}
  void calcForce(const State&, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<Vec3>&,
                 SimTK::Vector&) const override {}
  SimTK::Real calcPotentialEnergy(const State&) const override { return 0; }
  void realizeTopology(State& s) const override { z_ = forces_.allocateZ(s, SimTK::Vector(5, 0.0)); }
  void realizeAcceleration(const State& s) const override {
    const PlanarMechanism::Powers p = m_.powers(s);
    SimTK::Vector& zdot = forces_.updZDot(s);
    const int i = z_;
    zdot[i] = p.drive;
    zdot[i + 1] = p.effort;
    zdot[i + 2] = p.damping;
    zdot[i + 3] = p.friction;
    zdot[i + 4] = p.structural;
  }

 private:
  const PlanarMechanism& m_;
  const SimTK::GeneralForceSubsystem& forces_;
  SimTK::ZIndex& z_;
};

}  // namespace

PlanarMechanism::PlanarMechanism(model::PlanarMechanismSpec spec, GuideNormal normal)
    : spec_(std::move(spec)), matter_(system_), forces_(system_) {
  add_bodies();
  add_loops();
  add_guides(normal);
  if (spec_.gravity) {
    SimTK::Force::Gravity(forces_, matter_, SimTK::UnitVec3(spec_.gx, spec_.gy, 0), spec_.g);
  }
  SimTK::Force::Custom(forces_, new JointLoads(*this, joint_bodies_, forces_, normals_));
  SimTK::Force::Custom(forces_, new WorkLedger(*this, forces_, ledger_));
  system_.realizeTopology();
}

PlanarMechanism::~PlanarMechanism() = default;

size_t PlanarMechanism::beam_of(size_t link) const {
  return static_cast<size_t>(std::find(beam_links_.begin(), beam_links_.end(), link) - beam_links_.begin());
}

size_t PlanarMechanism::link_index(const std::string& link) const {
  for (size_t i = 0; i < spec_.links.size(); ++i)
    if (spec_.links[i].name == link) return i;
  throw InputError(spec_.source + ": no link named '" + link + "'");
}

void PlanarMechanism::add_bodies() {
  bodies_.resize(spec_.links.size());
  mobilized_loops_.assign(spec_.loops.size(), false);
  bodies_[link_index(spec_.root)] = matter_.Ground();
  for (size_t k = 0; k < spec_.joints.size(); ++k) {
    const model::PlanarJoint& j = spec_.joints[k];
    const size_t link = link_index(j.child);
    Transform X_PJ;
    MobilizedBody& parent = parent_of(j, X_PJ);
    MobilizedBody child;
    if (spec_.links[link].flexible) {
      child = add_flexible(j, parent, link);
    } else {
      const SimTK::Body::Rigid body = rigid_body(spec_.links[link]);
      if (j.kind == PlanarJointKind::pin) {
        // About -z: both frames turned half a turn about x, so that the
        // coordinate turns the child about -z.
        const Transform flip = turned_about_x(j.sign > 0 ? 0.0 : M_PI);
        child = MobilizedBody::Pin(parent, X_PJ * flip, body, flip);
      } else if (j.kind == PlanarJointKind::slider) {
        // Simbody's slider moves along x of its frames: turn them onto the axis.
        const Transform onto = planar(0, 0, std::atan2(j.axis_y, j.axis_x));
        child = MobilizedBody::Slider(parent, X_PJ * onto, body, onto);
      } else {
        child = MobilizedBody::Weld(parent, X_PJ, body, planar(0, 0, 0));
      }
    }
    bodies_[link] = child;
    joint_bodies_.push_back(child);
    if (spec_.driven && spec_.drive.joint == j.name) {
      drive_joint_ = static_cast<int>(k);
      if (prescribed()) SimTK::Motion::Steady(child, spec_.drive.speed);
    }
  }
}

MobilizedBody& PlanarMechanism::parent_of(const model::PlanarJoint& j, Transform& X_PJ) {
  Vec3 station;
  MobilizedBody& body = point_body(link_index(j.parent), j.x, j.y, station);
  X_PJ = planar(station[0], station[1], j.yaw);
  return body;
}

MobilizedBody& PlanarMechanism::point_body(size_t link, double x, double y, Vec3& station) {
  station = Vec3(x, y, 0);
  if (!spec_.links[link].flexible) return bodies_[link];
  // The beam's root (node 0, the link's frame) or its tip (the last node,
  // whose frame is the link's frame moved to the tip while the beam is
  // straight): the loader allows nothing else.
  const CorotationalBeam& beam = *beams_[beam_of(link)];
  station = Vec3(0);
  const bool tip = model::at_tip(spec_.links[link], x, y);
  return matter_.updMobilizedBody((tip ? beam.last_node() : beam.node(0)).getMobilizedBodyIndex());
}

MobilizedBody PlanarMechanism::add_flexible(const model::PlanarJoint& j, MobilizedBody& parent, size_t link) {
  const model::PlanarBeam& b = spec_.links[link].beam;
  const fe::BeamSection section = model::make_section(b);
  const Transform X_PJ = planar(j.x, j.y, j.yaw);
  // Node 0 at the joint on the parent, the beam along the joint frame's x.
  const BeamAttachment attachment = j.kind == PlanarJointKind::weld     ? BeamAttachment::weld
                                    : j.kind == PlanarJointKind::slider ? BeamAttachment::slider
                                    : j.sign > 0                        ? BeamAttachment::pin
                                                                        : BeamAttachment::pin_about_minus_z;
  // The first slider loop holding the tip on a line of the root (Ground)
  // is the tip's mobilizer instead of a constraint.
  std::optional<TipLine> tip;
  for (size_t i = 0; i < spec_.loops.size() && !tip; ++i) {
    const model::PlanarLoop& l = spec_.loops[i];
    if (l.kind != model::PlanarLoopKind::slider || l.link1 != spec_.root || l.link2 != spec_.links[link].name ||
        !model::at_tip(spec_.links[link], l.x2, l.y2)) {
      continue;
    }
    tip = TipLine{Vec3(l.x1, l.y1, 0), std::atan2(l.axis_y, l.axis_x)};
    mobilized_loops_[i] = true;
  }
  // A slider's axis is in the joint frame, along whose x the beam lies.
  beams_.push_back(std::make_unique<CorotationalBeam>(
      matter_, forces_, section, b.length, b.elements, parent, X_PJ.p(), attachment, j.yaw, b.rayleigh_beta,
      b.two_node ? fe::CorotationalElementKind::two_node_lumped : fe::CorotationalElementKind::three_node_lobatto,
      std::atan2(j.axis_y, j.axis_x), b.rayleigh_alpha, tip));
  beam_links_.push_back(link);
  return beams_.back()->node(0);
}

void PlanarMechanism::add_loops() {
  for (size_t i = 0; i < spec_.loops.size(); ++i) {
    const model::PlanarLoop& l = spec_.loops[i];
    Vec3 p1, p2;
    MobilizedBody& b1 = point_body(link_index(l.link1), l.x1, l.y1, p1);
    MobilizedBody& b2 = point_body(link_index(l.link2), l.x2, l.y2, p2);
    std::vector<SimTK::Constraint> c;
    if (mobilized_loops_[i]) {
      // The beam tip's mobilizer keeps it on the line: no constraint.
    } else if (l.kind == model::PlanarLoopKind::pin) {
      c.push_back(SimTK::Constraint::PointInPlane(b1, SimTK::UnitVec3(1, 0, 0), p1[0], b2, p2));
      c.push_back(SimTK::Constraint::PointInPlane(b1, SimTK::UnitVec3(0, 1, 0), p1[1], b2, p2));
    } else {
      const SimTK::UnitVec3 n(-l.axis_y, l.axis_x, 0);
      c.push_back(SimTK::Constraint::PointInPlane(b1, n, -l.axis_y * p1[0] + l.axis_x * p1[1], b2, p2));
    }
    loops_.push_back(c);
    loop_bodies_.push_back(b2.getMobilizedBodyIndex());
  }
  if (spec_.loops.empty()) return;
  // Assembly treats every beam as its chord: its last node held in the
  // plane where the straight beam puts it on node 0 (its point on two
  // lines, its x axis along node 0's), enabled only while assembling. A
  // weld would be six equations, three of them out of the plane, and the
  // assembler refuses more equations than coordinates (one 2-node element
  // closing a four-bar has five of each).
  for (const std::unique_ptr<CorotationalBeam>& b : beams_) {
    SimTK::MobilizedBody& root = matter_.updMobilizedBody(b->node(0).getMobilizedBodyIndex());
    SimTK::MobilizedBody& tip = matter_.updMobilizedBody(b->last_node().getMobilizedBodyIndex());
    const SimTK::Vec3 at(b->length(), 0, 0);
    for (const SimTK::UnitVec3& n : {SimTK::UnitVec3(1, 0, 0), SimTK::UnitVec3(0, 1, 0)}) {
      chords_.push_back(SimTK::Constraint::PointInPlane(root, n, ~n * at, tip, SimTK::Vec3(0)));
    }
    chords_.push_back(SimTK::Constraint::ConstantAngle(root, SimTK::UnitVec3(1, 0, 0), tip, SimTK::UnitVec3(0, 1, 0)));
  }
  for (SimTK::Constraint& c : chords_) c.setDisabledByDefault(true);
}

void PlanarMechanism::add_guides(GuideNormal normal) {
  guides_.resize(spec_.joints.size());
  for (size_t k = 0; k < spec_.joints.size(); ++k) {
    const model::PlanarJoint& j = spec_.joints[k];
    if (j.friction_coefficient == 0) continue;
    std::string why;
    const model::GuideGroup g = model::guide_group(spec_, k, why);
    if (!why.empty()) throw InputError(spec_.source + ": joint '" + j.name + "' friction_coefficient: " + why);
    Guide& G = guides_[k];
    G.by_reaction = g.by_reaction || normal == GuideNormal::reaction;
    if (G.by_reaction) reacting_.push_back(k);
    if (g.rigid_child) G.mass = spec_.links[link_index(j.child)].mass;
    // The axis in Ground: the joint frame's (the guide is on the root).
    const double c = std::cos(j.yaw), s = std::sin(j.yaw);
    const double ax = c * j.axis_x - s * j.axis_y, ay = s * j.axis_x + c * j.axis_y;
    G.normal = Vec3(-ay, ax, 0);
    for (const auto& [link, tip] : g.beam_ends) {
      const size_t b = beam_of(link);
      const int node = tip ? beams_[b]->nodes() - 1 : 0;
      G.nodes.emplace_back(b, node);
      G.mass += beams_[b]->node(node).getBody().getDefaultRigidBodyMassProperties().getMass();
    }
  }
}

const MobilizedBody& PlanarMechanism::body(const std::string& link) const {
  return bodies_[link_index(link)];
}

double PlanarMechanism::q(const State& s, size_t j) const {
  return spec_.joints[j].kind == PlanarJointKind::weld ? 0.0 : joint_bodies_[j].getOneQ(s, 0);
}

double PlanarMechanism::u(const State& s, size_t j) const {
  return spec_.joints[j].kind == PlanarJointKind::weld ? 0.0 : joint_bodies_[j].getOneU(s, 0);
}

double PlanarMechanism::udot(const State& s, size_t j) const {
  return spec_.joints[j].kind == PlanarJointKind::weld ? 0.0 : joint_bodies_[j].getOneUDot(s, 0);
}

int PlanarMechanism::y_index(const State& s, size_t j) const {
  return s.getQStart(matter_.getMySubsystemIndex()) + joint_bodies_[j].getFirstQIndex(s);
}

bool PlanarMechanism::prescribed() const {
  return spec_.driven && spec_.drive.kind == model::PlanarDriveKind::speed;
}

double PlanarMechanism::drive_force(const State& s) const {
  if (drive_joint_ < 0) return 0;
  if (!prescribed()) return joint_load(s, static_cast<size_t>(drive_joint_)).motor;
  // The motion's multipliers carry a reaction's sign: the force the drive
  // applies is their negative.
  SimTK::Vector f;
  matter_.findMotionForces(s, f);
  return -joint_bodies_[static_cast<size_t>(drive_joint_)].getOneFromUPartition(s, 0, f);
}

SimTK::Vec2 PlanarMechanism::joint_reaction(const State& s, size_t j) const {
  const SimTK::SpatialVec R = joint_bodies_[j].findMobilizerReactionOnBodyAtMInGround(s);
  return SimTK::Vec2(R[1][0], R[1][1]);
}

SimTK::Vec2 PlanarMechanism::loop_reaction(const State& s, size_t i) const {
  if (mobilized_loops_[i]) {
    // The tip's mobilizer on the line: what it applies to the node (the
    // node's origin is the loop's point).
    const SimTK::SpatialVec R = matter_.getMobilizedBody(loop_bodies_[i]).findMobilizerReactionOnBodyAtMInGround(s);
    return SimTK::Vec2(R[1][0], R[1][1]);
  }
  // Constraint forces carry the sign opposite to applied forces'.
  Vec3 f(0);
  for (const SimTK::Constraint& c : loops_[i]) {
    const SimTK::Vector_<SimTK::SpatialVec> F = c.getConstrainedBodyForcesAsVector(s);
    for (SimTK::ConstrainedBodyIndex k(0); k < c.getNumConstrainedBodies(); ++k) {
      if (c.getMobilizedBodyFromConstrainedBody(k).getMobilizedBodyIndex() == loop_bodies_[i]) f -= F[k][1];
    }
  }
  return SimTK::Vec2(f[0], f[1]);
}

double PlanarMechanism::guide_normal_force(const State& s, size_t j) const {
  if (spec_.joints[j].friction_coefficient == 0) return 0;
  const Guide& g = guides_[j];
  if (g.by_reaction) return reacting_normals(s)[j];
  Vec3 F(0);
  for (const auto& [b, i] : g.nodes) F += beams_[b]->node_force(s, i)[1];
  if (spec_.gravity) F += g.mass * spec_.g * Vec3(spec_.gx, spec_.gy, 0);
  return -SimTK::dot(F, g.normal);
}

PlanarMechanism::JointLoad PlanarMechanism::joint_load(const State& s, size_t j) const {
  const model::PlanarJoint& J = spec_.joints[j];
  JointLoad l;
  if (J.kind == PlanarJointKind::weld) return l;
  const double w = u(s, j);
  if (static_cast<int>(j) == drive_joint_ && !prescribed()) {
    l.motor = spec_.drive.stall_effort * (1 - w / spec_.drive.free_speed);
  }
  for (const model::PlanarEffortTable& t : spec_.efforts) {
    if (t.joint != J.name) continue;
    const bool by_angle = t.by == model::EffortIndex::angle;
    l.table = t.value(by_angle ? q(s, static_cast<size_t>(drive_joint_)) : s.getTime());
  }
  l.damping = -J.damping * w;
  if (trial_ && guides_[j].by_reaction) {
    l.friction = (*trial_)[j];
  } else {
    l.friction = friction_law(s, j, guide_normal_force(s, j));
  }
  return l;
}

double PlanarMechanism::friction_law(const State& s, size_t j, double normal) const {
  const model::PlanarJoint& J = spec_.joints[j];
  const double friction = J.friction + J.friction_coefficient * std::abs(normal);
  return friction > 0 ? -friction * std::tanh(u(s, j) / J.friction_speed) : 0.0;
}

double PlanarMechanism::reaction_across(const State& s, size_t j) const {
  return SimTK::dot(joint_bodies_[j].findMobilizerReactionOnBodyAtMInGround(s)[1], guides_[j].normal);
}

void PlanarMechanism::cache_guide_normals(const State& s) const {
  if (!reacting_.empty() && !trial_) (void)reacting_normals(s);
}

const std::vector<double>& PlanarMechanism::reacting_normals(const State& s) const {
  using Normals = SimTK::Value<std::vector<double>>;
  if (trial_) throw std::logic_error("PlanarMechanism: a reacting guide's normal force asked for on a trial state");
  if (forces_.isCacheValueRealized(s, normals_)) return Normals::downcast(forces_.getCacheEntry(s, normals_)).get();
  if (s.getSystemStage() >= SimTK::Stage::Velocity) {
    throw std::logic_error("PlanarMechanism: the guides' normal forces were not cached while realizing Velocity");
  }
  // Below Velocity a cache entry that depends on it can be written, not read.
  std::vector<double>& normals = Normals::updDowncast(forces_.updCacheEntry(s, normals_)).upd();
  normals = solve_reacting_normals(s);
  forces_.markCacheValueRealized(s, normals_);
  return normals;
}

std::vector<double> PlanarMechanism::solve_reacting_normals(const State& s) const {
  // The reactions across the reacting guides are affine in their frictions
  // F: N = N0 + K F, measured on a trial state (realizing it runs
  // JointLoads with the trial frictions). The regularised law
  // F_i = -(f_i + mu_i sigma_i N_i) t_i, sigma_i the sign of N_i and
  // t_i = tanh(u_i / friction_speed_i), is then linear in F for given signs.
  const Eigen::Index n = static_cast<Eigen::Index>(reacting_.size());
  std::vector<double> trial(spec_.joints.size(), 0.0);
  struct Reset {
    const std::vector<double>*& p;
    ~Reset() { p = nullptr; }
  } reset{trial_};
  trial_ = &trial;
  // The trial state: the system's default (its discrete variables, the
  // constraints' switches, are the run's) with this time, q, u and z; kept
  // between calls, which saves allocating a copy of the state each time
  // (measured on a cart under a pendulum: the run's CPU from 0.40 to 0.19 s).
  if (!scratch_) scratch_ = std::make_unique<State>(system_.getDefaultState());
  State& c = *scratch_;
  c.setTime(s.getTime());
  c.updY() = s.getY();
  system_.realize(c, SimTK::Stage::Acceleration);
  Eigen::VectorXd N0(n), t(n), f(n), mu(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const size_t j = reacting_[static_cast<size_t>(i)];
    const model::PlanarJoint& J = spec_.joints[j];
    N0(i) = reaction_across(c, j);
    t(i) = std::tanh(u(s, j) / J.friction_speed);
    f(i) = J.friction;
    mu(i) = J.friction_coefficient;
  }
  Eigen::MatrixXd K(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const size_t j = reacting_[static_cast<size_t>(k)];
    const double unit = 1 + std::abs(N0(k));
    trial[j] = unit;
    c.invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
    system_.realize(c, SimTK::Stage::Acceleration);
    for (Eigen::Index i = 0; i < n; ++i)
      K(i, k) = (reaction_across(c, reacting_[static_cast<size_t>(i)]) - N0(i)) / unit;
    trial[j] = 0;
  }
  Eigen::VectorXd N;
  Eigen::Index failing = -1;
  if (!solve_friction_signs(N0, K, t, f, mu, N, failing)) {
    std::string who;
    if (reacting_.size() == 1) failing = 0;
    if (failing >= 0) {
      who = "the guide of joint '" + spec_.joints[reacting_[static_cast<size_t>(failing)]].name + "'";
    } else {
      for (size_t j : reacting_) who += (who.empty() ? "the guides of joints '" : "', '") + spec_.joints[j].name;
      who += "'";
    }
    throw PlanarRunFailure(PlanarRunFailure::Kind::friction_locked,
                           who + ": no normal force is consistent with " + (failing >= 0 ? "its" : "their") +
                               " friction at t = " + fmt(s.getTime()) +
                               " s (friction_coefficient too large for the mechanism's pose)",
                           s.getTime());
  }
  std::vector<double> normals(spec_.joints.size(), 0.0);
  for (Eigen::Index i = 0; i < n; ++i) normals[reacting_[static_cast<size_t>(i)]] = N(i);
  return normals;
}

PlanarMechanism::Powers PlanarMechanism::powers(const State& s) const {
  Powers p;
  for (size_t j = 0; j < joint_bodies_.size(); ++j) {
    const JointLoad l = joint_load(s, j);
    const double w = u(s, j);
    p.drive += l.motor * w;
    p.effort += l.table * w;
    p.damping -= l.damping * w;
    p.friction -= l.friction * w;
  }
  if (prescribed()) p.drive = drive_force(s) * u(s, static_cast<size_t>(drive_joint_));
  for (const std::unique_ptr<CorotationalBeam>& b : beams_) p.structural += b->dissipation_rate(s);
  return p;
}

PlanarMechanism::Powers PlanarMechanism::work(const State& s) const {
  const SimTK::Vector& z = forces_.getZ(s);
  const int i = ledger_;
  return {z[i], z[i + 1], z[i + 2], z[i + 3], z[i + 4]};
}

double PlanarMechanism::mechanical_energy(const State& s) const {
  return system_.calcKineticEnergy(s) + system_.calcPotentialEnergy(s);
}

std::vector<double> PlanarMechanism::loop_residuals(const State& s) const {
  std::vector<double> r;
  for (const std::vector<SimTK::Constraint>& loop : loops_) {
    double sum = 0;
    for (const SimTK::Constraint& c : loop) sum += c.getPositionErrorsAsVector(s).normSqr();
    r.push_back(std::sqrt(sum));
  }
  return r;
}

int PlanarMechanism::drive_u_index(const State& s) const {
  return drive_joint_ < 0 ? -1 : joint_bodies_[static_cast<size_t>(drive_joint_)].getFirstUIndex(s);
}

int PlanarMechanism::prescribed_u_index(const State& s) const {
  return prescribed() ? drive_u_index(s) : -1;
}

Eigen::MatrixXd PlanarMechanism::free_jacobian(const State& s, bool without_drive) const {
  SimTK::Matrix G;
  matter_.calcG(s, G);
  // Pin columns are metres per radian: per unit of the mechanism's size
  // they are dimensionless, like the slider columns.
  std::vector<double> scale(static_cast<size_t>(G.ncol()), 1.0);
  const int skip = without_drive ? drive_u_index(s) : prescribed_u_index(s);
  for (size_t j = 0; j < joint_bodies_.size(); ++j) {
    if (spec_.joints[j].kind != PlanarJointKind::pin) continue;
    scale[static_cast<size_t>(joint_bodies_[j].getFirstUIndex(s))] = 1 / spec_.size;
  }
  Eigen::MatrixXd out(G.nrow(), G.ncol() - (skip < 0 ? 0 : 1));
  for (int i = 0; i < G.nrow(); ++i) {
    int c = 0;
    for (int k = 0; k < G.ncol(); ++k)
      if (k != skip) out(i, c++) = G(i, k) * scale[static_cast<size_t>(k)];
  }
  return out;
}

// A motor's initial speed on its joint, the others the least-norm speeds
// that keep the loops closed (G u = 0).
void PlanarMechanism::set_motor_speeds(State& s) const {
  if (drive_joint_ < 0 || prescribed() || spec_.drive.speed == 0) return;
  joint_bodies_[static_cast<size_t>(drive_joint_)].setOneU(s, 0, spec_.drive.speed);
  system_.realize(s, SimTK::Stage::Position);
  if (!loops_.empty()) {
    SimTK::Matrix G;
    matter_.calcG(s, G);
    const Eigen::MatrixXd g = to_eigen(G);
    const int d = drive_u_index(s);
    std::vector<int> rest;
    for (int k = 0; k < g.cols(); ++k)
      if (k != d) rest.push_back(k);
    Eigen::MatrixXd gf(g.rows(), static_cast<Eigen::Index>(rest.size()));
    for (size_t c = 0; c < rest.size(); ++c) gf.col(static_cast<Eigen::Index>(c)) = g.col(rest[c]);
    const Eigen::VectorXd uf =
        gf.completeOrthogonalDecomposition().solve(Eigen::VectorXd(-g.col(d) * spec_.drive.speed));
    SimTK::Vector& uu = s.updU();
    for (size_t c = 0; c < rest.size(); ++c) uu[rest[c]] = uf(static_cast<Eigen::Index>(c));
  }
}

State PlanarMechanism::assembled_state() const {
  State s = system_.getDefaultState();
  const double tolerance = kAssemblyTolerance * spec_.size;
  // The beams are their chords until the speeds are set.
  for (const SimTK::Constraint& c : chords_) c.enable(s);
  if (!loops_.empty()) {
    SimTK::Assembler assembler(system_);
    assembler.setAccuracy(1e-14).setErrorTolerance(tolerance / 10);
    if (drive_joint_ >= 0) {
      assembler.lockMobilizer(joint_bodies_[static_cast<size_t>(drive_joint_)].getMobilizedBodyIndex());
    }
    try {
      assembler.assemble(s);
    } catch (const std::exception&) {
      // Reported below, naming the loop that stays open.
    }
  }
  system_.realize(s, SimTK::Stage::Position);
  const std::vector<double> r = loop_residuals(s);
  for (size_t i = 0; i < r.size(); ++i) {
    if (!(r[i] <= tolerance)) {
      throw InputError(spec_.source + ": loop_joint '" + spec_.loops[i].name +
                       "': the mechanism cannot be assembled, the loop stays open by " + fmt(r[i]) +
                       " m at the drive's start (the links' lengths do not close it, or the file's pose is too far "
                       "from a closed one)");
    }
  }
  set_motor_speeds(s);
  system_.prescribeU(s);
  // With the chords on, the speeds of the beams' last nodes. A rigid
  // mechanism is projected once, below the rank checks: Simbody 3.7
  // crashes projecting a loop that has no free speed (a locked drive).
  if (!chords_.empty()) system_.projectU(s, 1e-12);
  // The beams straight and moving rigidly with their root nodes, parents'
  // first (beams_ is in joint order); the chords held their last nodes there.
  for (const std::unique_ptr<CorotationalBeam>& b : beams_) b->set_rigid(s);
  for (const SimTK::Constraint& c : chords_) c.disable(s);
  system_.realize(s, SimTK::Stage::Position);
  check_ranks(s);
  check_mass_matrix(s);
  system_.projectU(s, 1e-12);
  system_.realize(s, SimTK::Stage::Acceleration);
  return s;
}

void PlanarMechanism::check_ranks(const State& s) const {
  SimTK::Matrix G;
  matter_.calcG(s, G);
  const Eigen::MatrixXd g = to_eigen(G);
  // Rows in loop order (each loop's constraints were added together).
  int row = 0, reached = 0;
  for (size_t i = 0; i < loops_.size(); ++i) {
    row += static_cast<int>(loops_[i].size());
    const int now = rank(g.topRows(row));
    if (now < row) {
      throw InputError(spec_.source + ": loop_joint '" + spec_.loops[i].name + "': " + std::to_string(row - now) +
                       " of its closure equations repeat what the tree and the loops before it fix already "
                       "(redundant loops are refused)");
    }
    reached = now;
  }
  // A loop through a beam moves its free nodes (node 0 is a joint's); a
  // beam tip mobilized on its loop's line closes that loop through the beam.
  flexible_loops_ = std::find(mobilized_loops_.begin(), mobilized_loops_.end(), true) != mobilized_loops_.end();
  for (const std::unique_ptr<CorotationalBeam>& b : beams_) {
    for (int i = 1; i < b->nodes(); ++i) {
      const int k = b->node(i).getFirstUIndex(s);
      flexible_loops_ = flexible_loops_ || g.middleCols(k, b->node(i).getNumU(s)).norm() > 0;
    }
  }
  const Eigen::MatrixXd free = free_jacobian(s);
  if (drive_joint_ >= 0 && rank(free_jacobian(s, true)) < reached) {
    throw InputError(spec_.source + ": joint '" + spec_.drive.joint +
                     "': the loops lock the driven joint (it cannot move at the assembled pose)");
  }
  dof_ = static_cast<int>(free.cols()) - reached;
}

void PlanarMechanism::check_mass_matrix(const State& s) const {
  SimTK::Matrix M;
  matter_.calcM(s, M);
  const int skip = prescribed_u_index(s);
  double largest = 0;
  for (int i = 0; i < M.nrow(); ++i) largest = std::max(largest, M(i, i));
  for (size_t j = 0; j < joint_bodies_.size(); ++j) {
    if (spec_.joints[j].kind == PlanarJointKind::weld) continue;
    const int k = joint_bodies_[j].getFirstUIndex(s);
    if (k == skip) continue;
    if (!(M(k, k) > kSingularMass * largest) || largest == 0) {
      throw InputError(spec_.source + ": joint '" + spec_.joints[j].name +
                       "': nothing with mass moves with it (link '" + spec_.joints[j].child +
                       "' and what it carries are massless), so the mass matrix is singular: give the link an "
                       "<inertial>");
    }
  }
  // A combination of free joints that moves no mass, though each one does.
  std::vector<int> free;
  for (int i = 0; i < M.nrow(); ++i)
    if (i != skip) free.push_back(i);
  const Eigen::Index nf = static_cast<Eigen::Index>(free.size());
  const Eigen::MatrixXd all = to_eigen(M);
  Eigen::MatrixXd mf(nf, nf);
  for (Eigen::Index a = 0; a < nf; ++a)
    for (Eigen::Index b = 0; b < nf; ++b) mf(a, b) = all(free[static_cast<size_t>(a)], free[static_cast<size_t>(b)]);
  if (nf > 0 && rank(mf, kSingularMass) < nf) {
    throw InputError(spec_.source +
                     ": the mass matrix of the free joints is singular (massless links whose motion moves no "
                     "mass): give them an <inertial>");
  }
}

}  // namespace flexcrank::simbody
