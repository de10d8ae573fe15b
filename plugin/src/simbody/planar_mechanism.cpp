#include "flexcrank/simbody/planar_mechanism.h"

#include <algorithm>
#include <cmath>
#include <ctime>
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
// The free Jacobian's reciprocal condition number below this is a lost
// degree of freedom.
constexpr double kSingularDet = 1e-9;
// An integrator that fails after a step with a reciprocal condition number
// below this failed on the singular pose (it falls like the distance).
constexpr double kNearSingularDet = 1e-2;

std::string fmt(double v) {
  return model::format_number(v);
}

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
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

}  // namespace

namespace {

// Every joint's motor, effort table, damping and friction as mobility
// forces (PlanarMechanism::joint_load).
class JointLoads : public SimTK::Force::Custom::Implementation {
 public:
  JointLoads(const PlanarMechanism& m, std::vector<MobilizedBody> bodies) : m_(m), bodies_(std::move(bodies)) {}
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

PlanarMechanism::PlanarMechanism(model::PlanarMechanismSpec spec)
    : spec_(std::move(spec)), matter_(system_), forces_(system_) {
  add_bodies();
  add_loops();
  add_guides();
  if (spec_.gravity) {
    SimTK::Force::Gravity(forces_, matter_, SimTK::UnitVec3(spec_.gx, spec_.gy, 0), spec_.g);
  }
  SimTK::Force::Custom(forces_, new JointLoads(*this, joint_bodies_));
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
  const fe::BeamSection section(b.E, b.nu, b.kappa, b.rho, b.A, b.I);
  const Transform X_PJ = planar(j.x, j.y, j.yaw);
  // Node 0 at the joint on the parent, the beam along the joint frame's x.
  const BeamAttachment attachment = j.kind == PlanarJointKind::weld     ? BeamAttachment::weld
                                    : j.kind == PlanarJointKind::slider ? BeamAttachment::slider
                                    : j.sign > 0                        ? BeamAttachment::pin
                                                                        : BeamAttachment::pin_about_minus_z;
  // A slider's axis is in the joint frame, along whose x the beam lies.
  beams_.push_back(std::make_unique<CorotationalBeam>(
      matter_, forces_, section, b.length, b.elements, parent, X_PJ.p(), attachment, j.yaw, b.rayleigh_beta,
      b.two_node ? fe::CorotationalElementKind::two_node_lumped : fe::CorotationalElementKind::three_node_lobatto,
      std::atan2(j.axis_y, j.axis_x)));
  beam_links_.push_back(link);
  return beams_.back()->node(0);
}

void PlanarMechanism::add_loops() {
  for (const model::PlanarLoop& l : spec_.loops) {
    Vec3 p1, p2;
    MobilizedBody& b1 = point_body(link_index(l.link1), l.x1, l.y1, p1);
    MobilizedBody& b2 = point_body(link_index(l.link2), l.x2, l.y2, p2);
    std::vector<SimTK::Constraint> c;
    if (l.kind == model::PlanarLoopKind::pin) {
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
  // Assembly treats every beam as its chord: a weld of the last node to
  // node 0 where the straight beam puts it, enabled only while assembling.
  for (const std::unique_ptr<CorotationalBeam>& b : beams_) {
    SimTK::Constraint::Weld chord(matter_.updMobilizedBody(b->node(0).getMobilizedBodyIndex()),
                                  planar(b->length(), 0, 0),
                                  matter_.updMobilizedBody(b->last_node().getMobilizedBodyIndex()), planar(0, 0, 0));
    chord.setDisabledByDefault(true);
    chords_.push_back(chord);
  }
}

void PlanarMechanism::add_guides() {
  guides_.resize(spec_.joints.size());
  for (size_t k = 0; k < spec_.joints.size(); ++k) {
    const model::PlanarJoint& j = spec_.joints[k];
    if (j.friction_coefficient == 0) continue;
    std::string why;
    const model::GuideGroup g = model::guide_group(spec_, k, why);
    if (!why.empty()) throw InputError(spec_.source + ": joint '" + j.name + "' friction_coefficient: " + why);
    Guide& G = guides_[k];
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
  const double friction = J.friction + J.friction_coefficient * std::abs(guide_normal_force(s, j));
  l.friction = friction > 0 ? -friction * std::tanh(w / J.friction_speed) : 0.0;
  return l;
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
  // A loop through a beam moves its free nodes (node 0 is a joint's).
  flexible_loops_ = false;
  for (const std::unique_ptr<CorotationalBeam>& b : beams_) {
    for (int i = 1; i < b->nodes(); ++i) {
      const int k = b->node(i).getFirstUIndex(s);
      flexible_loops_ = flexible_loops_ || g.middleCols(k, 3).norm() > 0;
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

namespace {

// Watches every step for a lost degree of freedom: while the loops keep
// their rank, the free Jacobian's reciprocal condition number stays away
// from zero and the determinant of the Jacobian completed by an orthonormal
// basis of the free directions (carried along from the step before) keeps
// its sign.
class RankWatch {
 public:
  RankWatch(const PlanarMechanism& m, const State& s) : m_(m) {
    // Through a beam a loop keeps its rank: the beam's compliance carries
    // the rigid mechanism's toggle (its axial stiffness, its load).
    if (m.loops_through_beams()) return;
    const Eigen::MatrixXd g = m.free_jacobian(s);
    if (g.rows() == 0) return;
    active_ = true;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(g, Eigen::ComputeFullV);
    z_ = svd.matrixV().rightCols(g.cols() - g.rows());
    sign_ = det(g) > 0 ? 1 : -1;
  }

  // Throws when the step to s lost a degree of freedom.
  void check(const State& s) {
    if (!active_) return;
    const Eigen::MatrixXd g = m_.free_jacobian(s);
    const double d = det(g);
    last_ = std::abs(d);
    if (m_.drive_joint() >= 0) drive_q_ = m_.q(s, static_cast<size_t>(m_.drive_joint()));
    if (!(std::abs(d) > kSingularDet) || (d > 0 ? 1 : -1) != sign_) {
      fail(s.getTime(), std::abs(d) > kSingularDet ? " after a change of sign" : "");
    }
    // Carry the free directions along: project onto the new null space and
    // orthonormalise in order (small steps keep their orientation).
    const Eigen::MatrixXd p =
        Eigen::MatrixXd::Identity(g.cols(), g.cols()) - g.transpose() * (g * g.transpose()).ldlt().solve(g);
    Eigen::MatrixXd z = p * z_;
    for (Eigen::Index c = 0; c < z.cols(); ++c) {
      for (Eigen::Index k = 0; k < c; ++k) z.col(c) -= z.col(k).dot(z.col(c)) * z.col(k);
      z.col(c).normalize();
    }
    z_ = z;
  }

  // An integrator failure at t: a lost degree of freedom when the last step
  // came close to one (the step onto the singular pose is what fails).
  [[noreturn]] void integrator_failed(double t, const std::string& what) const {
    if (active_ && last_ < kNearSingularDet) fail(t, ", where the integrator failed");
    std::string line = "mechanism: the integrator failed at t = " + std::to_string(t) + " s: " + what;
    for (char& c : line)
      if (c == '\n') c = ' ';
    throw std::runtime_error(line);
  }

 private:
  [[noreturn]] void fail(double t, const char* how) const {
    std::ostringstream os;
    os << "mechanism: loses a degree of freedom at t = " << t << " s";
    const model::PlanarMechanismSpec& spec = m_.spec();
    if (spec.driven) os << " (joint '" << spec.drive.joint << "' driven to " << drive_q_ << ")";
    os << ": the loops' Jacobian became singular (a change point or a toggle position driven through), "
          "reciprocal condition number "
       << last_ << how;
    throw std::runtime_error(os.str());
  }

  // The free Jacobian's reciprocal condition number, with the sign of the
  // determinant of [g; z^T] (the orientation of its rows).
  double det(const Eigen::MatrixXd& g) const {
    Eigen::MatrixXd a(g.cols(), g.cols());
    a.topRows(g.rows()) = g;
    a.bottomRows(z_.cols()) = z_.transpose();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(g);
    const Eigen::VectorXd& sv = svd.singularValues();
    const double rcond = sv(0) > 0 ? sv(sv.size() - 1) / sv(0) : 0;
    return a.determinant() < 0 ? -rcond : rcond;
  }

  const PlanarMechanism& m_;
  bool active_ = false;
  Eigen::MatrixXd z_;
  int sign_ = 1;
  double last_ = 1;     // the reciprocal condition number at the last step checked
  double drive_q_ = 0;  // the driving joint's coordinate there
};

// The energy balance (internal::EnergyBalance) over every internal step,
// PlanarRun's energy_balance_residual and gross_work: W is the ledger's
// drive + effort - damping - friction - structural (0 at the start).
class EnergyAccount {
 public:
  EnergyAccount(const PlanarMechanism& m, const State& s0)
      : m_(m), balance_(s0.getTime(), m.mechanical_energy(s0), work(s0), power(s0)) {}
  void add(const State& s) { balance_.add(s.getTime(), m_.mechanical_energy(s), work(s), power(s)); }
  double residual() const { return balance_.residual(); }
  double gross() const { return balance_.gross(); }

 private:
  double work(const State& s) const {
    const PlanarMechanism::Powers w = m_.work(s);
    return w.drive + w.effort - w.damping - w.friction - w.structural;
  }
  double power(const State& s) const {
    const PlanarMechanism::Powers p = m_.powers(s);
    return std::abs(p.drive) + std::abs(p.effort) + p.damping + p.friction + p.structural;
  }
  const PlanarMechanism& m_;
  internal::EnergyBalance balance_;
};

// The first crossing of each joint limit.
void check_limits(const PlanarMechanism& m, const State& s, double force, PlanarRun& r) {
  const model::PlanarMechanismSpec& spec = m.spec();
  auto cross = [&r, &s](const std::string& joint, const char* what, double value, double limit) {
    for (const LimitCrossing& c : r.crossings)
      if (c.joint == joint && c.what == what) return;
    r.crossings.push_back({joint, what, s.getTime(), value, limit});
  };
  for (size_t j = 0; j < spec.joints.size(); ++j) {
    const model::PlanarJoint& J = spec.joints[j];
    const double q = m.q(s, j), u = m.u(s, j);
    if (J.has_range && q < J.lower) cross(J.name, "range", q, J.lower);
    if (J.has_range && q > J.upper) cross(J.name, "range", q, J.upper);
    if (J.max_speed > 0 && std::abs(u) > J.max_speed) cross(J.name, "velocity", u, J.max_speed);
    // The actuator's effort: the drive's and the effort table's.
    const bool driving = static_cast<int>(j) == m.drive_joint();
    const bool tabled = std::any_of(spec.efforts.begin(), spec.efforts.end(),
                                    [&J](const model::PlanarEffortTable& t) { return t.joint == J.name; });
    const double effort = (driving ? force : 0.0) + m.joint_load(s, j).table;
    if (J.max_effort > 0 && (driving || tabled) && std::abs(effort) > J.max_effort) {
      cross(J.name, "effort", effort, J.max_effort);
    }
  }
}

// The beams' resultants at sample i, and their peaks so far.
void record_beams(const PlanarMechanism& m, const State& s, Eigen::Index i, PlanarRun& r) {
  for (size_t k = 0; k < m.beams().size(); ++k) {
    const CorotationalBeam& b = *m.beams()[k];
    const model::PlanarBeam& spec = m.spec().links[m.beam_links()[k]].beam;
    const std::vector<CorotationalBeam::Resultants> x = b.resultants(s);
    const PeakStress peak = peak_stress(fe::BeamSection(spec.E, spec.nu, spec.kappa, spec.rho, spec.A, spec.I), x);
    PlanarRun::BeamSamples& at = r.sections[k];
    for (size_t e = 0; e < x.size(); ++e) {
      const Eigen::Index c = static_cast<Eigen::Index>(e);
      at.N(i, c) = x[e].N;
      at.Q(i, c) = x[e].Q;
      at.M_a(i, c) = x[e].M_a;
      at.M_b(i, c) = x[e].M_b;
    }
    at.stress(i) = peak.stress;
    PlanarRun::BeamPeaks& p = r.beams[k];
    if (peak.stress > p.stress) {
      p.stress = peak.stress;
      p.t_stress = s.getTime();
      p.element = peak.element;
    }
    p.strain = std::max(p.strain, peak.strain);
    p.N = std::max(p.N, at.N.row(i).cwiseAbs().maxCoeff());
    p.Q = std::max(p.Q, at.Q.row(i).cwiseAbs().maxCoeff());
    p.M = std::max({p.M, at.M_a.row(i).cwiseAbs().maxCoeff(), at.M_b.row(i).cwiseAbs().maxCoeff()});
    r.deflection(i, static_cast<Eigen::Index>(k)) = b.deflection_from_chord(s, b.length() / 2);
    p.deflection = std::max(p.deflection, std::abs(r.deflection(i, static_cast<Eigen::Index>(k))));
  }
}

void record(const PlanarMechanism& m, const State& s, Eigen::Index i, PlanarRun& r) {
  r.t(i) = s.getTime();
  for (size_t j = 0; j < m.spec().joints.size(); ++j) {
    r.q(i, static_cast<Eigen::Index>(j)) = m.q(s, j);
    r.u(i, static_cast<Eigen::Index>(j)) = m.u(s, j);
  }
  r.drive_force(i) = m.drive_force(s);
  for (size_t j = 0; j < m.spec().joints.size(); ++j) {
    const SimTK::Vec2 R = m.joint_reaction(s, j);
    r.reaction_x(i, static_cast<Eigen::Index>(j)) = R[0];
    r.reaction_y(i, static_cast<Eigen::Index>(j)) = R[1];
  }
  for (size_t l = 0; l < m.spec().loops.size(); ++l) {
    const SimTK::Vec2 R = m.loop_reaction(s, l);
    r.loop_reaction_x(i, static_cast<Eigen::Index>(l)) = R[0];
    r.loop_reaction_y(i, static_cast<Eigen::Index>(l)) = R[1];
  }
  r.energy(i) = m.mechanical_energy(s);
  const PlanarMechanism::Powers w = m.work(s);
  r.ledger.row(i) << w.drive, w.effort, w.damping, w.friction, w.structural;
  record_beams(m, s, i, r);
  for (double e : m.loop_residuals(s)) r.max_loop_residual = std::max(r.max_loop_residual, e);
  if (!r.q.row(i).allFinite() || !r.u.row(i).allFinite() || !std::isfinite(r.drive_force(i)) ||
      !std::isfinite(r.energy(i)) || !r.ledger.row(i).allFinite() || !r.reaction_x.row(i).allFinite() ||
      !r.reaction_y.row(i).allFinite() || !r.loop_reaction_x.row(i).allFinite() ||
      !r.loop_reaction_y.row(i).allFinite()) {
    std::ostringstream os;
    os << "mechanism: NaN or Inf in the state at t = " << s.getTime() << " s";
    throw std::runtime_error(os.str());
  }
  check_limits(m, s, r.drive_force(i), r);
}

}  // namespace

namespace {

// The run's integrator with the checks of every internal step (the rank
// watch, the energy account, the CPU cap), stopping at report times.
class Integration {
 public:
  Integration(const PlanarMechanism& m, const PlanarRunOptions& o, const State& s0, double cpu0)
      : m_(m), o_(o), cpu0_(cpu0), watch_(m, s0), energy_(m, s0) {
    const std::string name = !o.integrator.empty() ? o.integrator : m.beams().empty() ? "rk-merson" : "cpodes";
    integ_ = name == "cpodes" ? make_cpodes(m.system(), o.accuracy) : make_integrator(name, m.system());
    if (name != "cpodes") set_accuracy(*integ_, o.accuracy);
    integ_->setReturnEveryInternalStep(true);
    integ_->initialize(s0);
  }

  const State& state() const { return integ_->getState(); }

  // Integrates to the report time `target`; the state there (through
  // Acceleration).
  const State& to(double target) {
    for (;;) {
      SimTK::Integrator::SuccessfulStepStatus status;
      try {
        status = integ_->stepTo(target);
      } catch (const std::exception& e) {
        watch_.integrator_failed(integ_->getTime(), e.what());
      }
      if (status == SimTK::Integrator::EndOfSimulation) {
        std::ostringstream os;
        os << "mechanism: the integrator stopped at t = " << integ_->getTime()
           << " s: " << SimTK::Integrator::getTerminationReasonString(integ_->getTerminationReason());
        throw std::runtime_error(os.str());
      }
      const State& s = integ_->getState();
      m_.system().realize(s, SimTK::Stage::Acceleration);
      watch_.check(s);
      energy_.add(s);
      if (cpu_seconds() - cpu0_ > o_.max_cpu_s) {
        std::ostringstream os;
        os << "mechanism: CPU limit of " << o_.max_cpu_s << " s reached at t = " << integ_->getTime() << " s";
        throw std::runtime_error(os.str());
      }
      if (status == SimTK::Integrator::ReachedReportTime) return s;
    }
  }

  // The run's totals into r.
  void finish(PlanarRun& r) const {
    r.final_state = integ_->getState();
    m_.system().realize(r.final_state, SimTK::Stage::Acceleration);
    r.energy_balance_residual = energy_.residual();
    r.gross_work = energy_.gross();
    r.steps = integ_->getNumStepsTaken();
    r.cpu_s = cpu_seconds() - cpu0_;
  }

 private:
  const PlanarMechanism& m_;
  const PlanarRunOptions& o_;
  double cpu0_;
  RankWatch watch_;
  EnergyAccount energy_;
  std::unique_ptr<SimTK::Integrator> integ_;
};

// Samples t0 .. t1 into r: samples + 1 rows, the first the integration's
// present state. The beams' peaks start again; crossings and the largest
// loop residual carry on.
void sample(const PlanarMechanism& m, Integration& in, double t0, double t1, int samples, PlanarRun& r) {
  const Eigen::Index n = samples + 1, nj = static_cast<Eigen::Index>(m.spec().joints.size());
  r.t.resize(n);
  r.q.resize(n, nj);
  r.u.resize(n, nj);
  r.drive_force.resize(n);
  r.reaction_x.resize(n, nj);
  r.reaction_y.resize(n, nj);
  r.energy.resize(n);
  r.ledger.resize(n, 5);
  r.loop_reaction_x.resize(n, static_cast<Eigen::Index>(m.spec().loops.size()));
  r.loop_reaction_y.resize(n, static_cast<Eigen::Index>(m.spec().loops.size()));
  r.deflection.resize(n, static_cast<Eigen::Index>(m.beams().size()));
  r.beams.assign(m.beams().size(), PlanarRun::BeamPeaks());
  r.sections.assign(m.beams().size(), PlanarRun::BeamSamples());
  for (size_t k = 0; k < m.beams().size(); ++k) {
    const Eigen::Index subs = m.beams()[k]->nodes() - 1;  // a sub-element between each two nodes
    for (Eigen::MatrixXd* x : {&r.sections[k].N, &r.sections[k].Q, &r.sections[k].M_a, &r.sections[k].M_b})
      x->resize(n, subs);
    r.sections[k].stress.resize(n);
  }
  record(m, in.state(), 0, r);
  for (Eigen::Index i = 1; i < n; ++i) {
    record(m, in.to(t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(samples)), i, r);
  }
}

void check_options(const PlanarRunOptions& o) {
  if (o.samples < 1 || !(o.accuracy > 0) || !(o.max_cpu_s > 0)) {
    throw std::invalid_argument("run_planar_mechanism: samples, accuracy and max_cpu_s must be positive");
  }
}

}  // namespace

PlanarRun run_planar_mechanism(const PlanarMechanism& m, const PlanarRunOptions& o) {
  check_options(o);
  if (!(o.t_end > 0)) throw std::invalid_argument("run_planar_mechanism: t_end must be positive");
  const double cpu0 = cpu_seconds();
  const State s0 = m.assembled_state();
  Integration in(m, o, s0, cpu0);
  PlanarRun r;
  for (double e : m.loop_residuals(s0)) r.assembly_residual = std::max(r.assembly_residual, e);
  sample(m, in, 0, o.t_end, o.samples, r);
  in.finish(r);
  return r;
}

namespace {

// The period of a mechanism periodic in time; refuses one that is not.
double steady_period(const model::PlanarMechanismSpec& spec) {
  std::string why;
  const double T = model::time_period(spec, why);
  if (T == 0) throw InputError(spec.source + ": no periodic steady state: " + why);
  for (const model::PlanarEffortTable& t : spec.efforts) {
    if (t.by == model::EffortIndex::time && std::abs(t.period - T) > 1e-12 * T) {
      throw InputError(spec.source + ": no periodic steady state: the effort table by time on joint '" + t.joint +
                       "' has period " + fmt(t.period) + " s, the drive's turn " + fmt(T) + " s");
    }
  }
  return T;
}

// One channel's change between two periods relative to its swing (its
// largest distance from its mean over the later one, at least `floor`).
double relative_change(const Eigen::VectorXd& before, const Eigen::VectorXd& now, bool angle, double floor) {
  Eigen::VectorXd d = now - before;
  if (angle)
    for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = std::remainder(d(i), 2 * M_PI);
  const double swing = (now.array() - now.mean()).abs().maxCoeff();
  return d.cwiseAbs().maxCoeff() / std::max(swing, floor);
}

// The largest relative change over the channels (run_planar_steady).
double period_change(const PlanarMechanism& m, const PlanarRun& before, const PlanarRun& now, double period) {
  const model::PlanarMechanismSpec& spec = m.spec();
  double change = 0;
  for (size_t j = 0; j < spec.joints.size(); ++j) {
    const model::PlanarJoint& J = spec.joints[j];
    const bool prescribed = static_cast<int>(j) == m.drive_joint() && spec.drive.kind == model::PlanarDriveKind::speed;
    if (J.kind == PlanarJointKind::weld || prescribed) continue;
    const bool pin = J.kind == PlanarJointKind::pin;
    // Floors far below any motion: 1e-9 of a half turn or of the size.
    const double q_floor = 1e-9 * (pin ? M_PI : spec.size), u_floor = q_floor / period;
    const Eigen::Index c = static_cast<Eigen::Index>(j);
    change = std::max(change, relative_change(before.q.col(c), now.q.col(c), pin, q_floor));
    change = std::max(change, relative_change(before.u.col(c), now.u.col(c), false, u_floor));
  }
  for (Eigen::Index b = 0; b < now.deflection.cols(); ++b) {
    change =
        std::max(change, relative_change(before.deflection.col(b), now.deflection.col(b), false, 1e-12 * spec.size));
  }
  return change;
}

}  // namespace

PlanarRun run_planar_steady(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so) {
  check_options(o);
  if (!(so.tolerance > 0) || so.max_periods < 2) {
    throw std::invalid_argument("run_planar_steady: expected a positive tolerance and max_periods >= 2");
  }
  const double T = steady_period(m.spec());
  const double cpu0 = cpu_seconds();
  const State s0 = m.assembled_state();
  Integration in(m, o, s0, cpu0);
  PlanarRun r, before;
  for (double e : m.loop_residuals(s0)) r.assembly_residual = std::max(r.assembly_residual, e);
  r.steady.period = T;
  std::vector<double> d;
  for (int k = 0; k < so.max_periods; ++k) {
    sample(m, in, k * T, (k + 1) * T, o.samples, r);
    r.steady.periods = k + 1;
    if (k > 0) {
      d.push_back(period_change(m, before, r, T));
      PlanarRun::Steady& st = r.steady;
      st.change = d.back();
      st.multiplier = d.size() >= 2 ? internal::observed_contraction(d) : 0.0;
      const bool floor = m.degrees_of_freedom() == 0 || st.change <= 100 * o.accuracy;
      st.error_estimate = floor           ? st.change
                          : d.size() >= 2 ? internal::steady_error_estimate(st.change, st.multiplier)
                                          : INFINITY;
      if (st.error_estimate <= so.tolerance || internal::stalled(d)) break;
    }
    before.q = r.q;
    before.u = r.u;
    before.deflection = r.deflection;
  }
  in.finish(r);
  if (!(r.steady.error_estimate <= so.tolerance)) {
    std::ostringstream os;
    os << "mechanism: steady state not reached in " << r.steady.periods << " periods (estimated error "
       << r.steady.error_estimate << " > tolerance " << so.tolerance << ", change " << r.steady.change
       << " per period, contraction " << r.steady.multiplier
       << (internal::stalled(d) ? "; the change stopped falling, at the integrator's error: lower --accuracy)" : ")");
    throw std::runtime_error(os.str());
  }
  return r;
}

}  // namespace flexcrank::simbody
