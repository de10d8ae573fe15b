#pragma once
/// @file
/// Any planar mechanism of rigid links as a plain struct: what a model file
/// for `flexcrank mechanism` says (docs/mechanism_file.md), after defaults.
/// Nothing here depends on urdfdom or TinyXML.

#include <string>
#include <vector>

#include "flexcrank/fe/beam_section.h"

namespace flexcrank::model {

struct MechanismSpec;
struct CorotationalStart;
struct MechanismState;

/// A flexible link's beam (<flexible>): a corotational Timoshenko beam
/// along the link's x axis from its origin (the parent joint) to (length, 0).
struct PlanarBeam {
  double length = 0;  ///< [m]
  int elements = 4;
  double E = 0, nu = 0.3, kappa = 0.85;  ///< [Pa], [-], [-]
  double rho = 0, A = 0, I = 0;          ///< [kg/m^3], [m^2], [m^4]
  double rayleigh_beta = 0;              ///< stiffness-proportional damping [s]
  /// Mass-proportional damping [1/s], of the node velocities relative to
  /// the beam's rigid frame (fe::mass_damping_loads).
  double rayleigh_alpha = 0;
  bool two_node = false;  ///< the 2-node lumped element instead of the 3-node one
};

/// A link. Positions are in the link's own frame, in the plane.
struct PlanarLink {
  std::string name;
  double mass = 0;              ///< [kg] (a flexible link: its beam's)
  double com_x = 0, com_y = 0;  ///< centre of mass [m]
  double izz = 0;               ///< about the centre of mass, normal to the plane [kg m^2]
  bool massless = true;         ///< no <inertial>, or mass and izz both zero
  bool flexible = false;        ///< a beam (below) instead of a rigid body
  PlanarBeam beam;
};

/// Makes l the flexible link of beam b: its mass, centre of mass and izz
/// are the uniform beam's (rho A L at L / 2, m L^2 / 12).
void make_flexible(PlanarLink& l, const PlanarBeam& b);
/// The beam's cross-section (its E, nu, kappa, rho, A and I).
fe::BeamSection make_section(const PlanarBeam& b);

enum class PlanarJointKind { pin, slider, weld };

/// A joint of the tree (a URDF <joint>): the child's frame is the parent's
/// frame moved by the origin, then by the joint coordinate.
struct PlanarJoint {
  std::string name;
  PlanarJointKind kind = PlanarJointKind::pin;
  std::string parent, child;
  double x = 0, y = 0, yaw = 0;  ///< origin in the parent's frame [m, m, rad]
  /// pin: +1 about +z, -1 about -z. slider: the unit axis (axis_x, axis_y)
  /// in the joint frame.
  double sign = 1, axis_x = 1, axis_y = 0;
  bool has_range = false;  ///< revolute or prismatic <limit lower upper>
  double lower = 0, upper = 0;
  double max_speed = 0;   ///< <limit velocity>; 0: none
  double max_effort = 0;  ///< <limit effort>; 0: none
  /// <dynamics>: viscous damping [N m s/rad or N s/m] and Coulomb friction
  /// [N m or N], regularised as friction tanh(u / friction_speed).
  double damping = 0, friction = 0;
  double friction_speed = 1e-3;  ///< [rad/s or m/s]
  /// A slider's Coulomb friction proportional to its guide's normal force
  /// N: friction_coefficient |N| tanh(u / friction_speed) (guide_group).
  double friction_coefficient = 0;
};

enum class PlanarLoopKind { pin, slider };

/// A loop closure (<loop_joint>): point 2 of link 2 coincides with point 1
/// of link 1 (pin), or stays on the line through point 1 along the axis,
/// both in link 1's frame (slider).
struct PlanarLoop {
  std::string name;
  PlanarLoopKind kind = PlanarLoopKind::pin;
  std::string link1, link2;
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;
  double axis_x = 1, axis_y = 0;
};

enum class PlanarDriveKind {
  speed,  ///< a prescribed constant speed
  motor   ///< a motor's law: effort stall_effort (1 - u / free_speed)
};

/// The driving joint (a tree joint): what the steady state's period and an
/// effort table by angle refer to.
struct PlanarDrive {
  std::string joint;
  PlanarDriveKind kind = PlanarDriveKind::speed;
  /// speed: the prescribed speed; motor: the initial speed (rad/s or m/s).
  double speed = 0;
  double stall_effort = 0;  ///< motor: at rest [N m or N], > 0
  double free_speed = 0;    ///< motor: where its effort falls to zero, > 0
};

enum class EffortIndex { angle, time };

/// A periodic effort on one tree joint (torque about a pin's axis, force
/// along a slider's), linear between the table's points: by the driving
/// joint's angle (period 2 pi) or by time (period `period`).
struct PlanarEffortTable {
  std::string joint;
  EffortIndex by = EffortIndex::time;
  double period = 0;               ///< [s] by time; 2 pi by angle
  std::vector<double> at, effort;  ///< at: ascending in [0, period) [rad or s]
  double value(double x) const;    ///< the effort at angle or time x
};

struct PlanarMechanismSpec {
  std::string source;               ///< the file, for messages
  std::string name;                 ///< <robot name>
  std::string root;                 ///< the link fixed to Ground
  std::vector<PlanarLink> links;    ///< in file order
  std::vector<PlanarJoint> joints;  ///< every parent before its children
  std::vector<PlanarLoop> loops;
  bool driven = false;  ///< whether drive holds one
  PlanarDrive drive;
  std::vector<PlanarEffortTable> efforts;  ///< at most one per joint
  bool gravity = false;
  double g = 9.80665;      ///< [m/s^2], standard gravity by default
  double gx = 0, gy = -1;  ///< unit direction in the plane
  double size = 0;         ///< largest distance in the file [m] (tolerances)
  /// What the file says that the mechanism does not model, one clause each
  /// (a slider-crank file's, planar_slider_crank); empty: nothing.
  std::vector<std::string> ignored;

  /// The link or joint called name; nullptr if there is none.
  const PlanarLink* find_link(const std::string& name) const;
  const PlanarJoint* find_joint(const std::string& name) const;
  /// The index in `joints` of the joint called name (what the runs' per-joint
  /// outputs and PlanarMechanism's joint methods take).
  /// @throws std::out_of_range if there is none.
  size_t joint_index(const std::string& name) const;
};

/// The period in time of a mechanism periodic in time [s]: a speed drive's
/// turn (2 pi / |speed| on a pin), or without a drive the common period of
/// its effort tables by time. 0 when it has none (a motor, a slider drive,
/// tables of different periods, nothing periodic), with the reason in why.
double time_period(const PlanarMechanismSpec& s, std::string& why);

/// Whether the mechanism is periodic in its driving joint's angle, turn
/// after turn, instead of in time: a motor on a pin (it turns its joint
/// the positive way, at a speed the load sets) and no effort table by time
/// (those by angle turn with it). False otherwise, with the reason in why.
bool turn_periodic(const PlanarMechanismSpec& s, std::string& why);

/// Whether point (x, y) of link l is at a flexible link's tip (else at its
/// node 0; the loader allows a flexible link no other points). False for a
/// rigid link.
bool at_tip(const PlanarLink& l, double x, double y);

/// The bodies that move with a fixed guide across it, for friction
/// proportional to its normal force: the slider joint's child link, and
/// the flexible links' ends pinned or welded to a rigid child (by tree
/// joints or pin loops). When nothing else joins them, none of them
/// accelerates across the guide, so the guide's normal force balances their
/// weights and the beams' forces on those ends, all known from positions
/// and speeds (`by_reaction` false). Otherwise (a rigid link, a slider or
/// anything else joins the group's bodies) the normal force is the joint's
/// reaction, which needs the accelerations (`by_reaction` true).
struct GuideGroup {
  bool rigid_child = false;  ///< the child is rigid (else flexible, its node 0 on the guide)
  /// Flexible links' ends in the group: link index, and whether the end is
  /// the tip (else node 0). Empty when by_reaction.
  std::vector<std::pair<size_t, bool>> beam_ends;
  bool by_reaction = false;
  std::string why_reaction;  ///< what joins the group, when by_reaction
};
/// joint's group; empty `why` when it has one, else the reason: the joint
/// is not a slider, or its guide is not fixed to the root.
GuideGroup guide_group(const PlanarMechanismSpec& s, size_t joint, std::string& why);

/// A slider-crank file (the seed's format: `corotational`'s) as a planar
/// mechanism: links world, crank (massless; under a motor, its flywheel a
/// disc of the crank's radius about the pivot), rod (flexible, the file's
/// section, elements, rayleigh_alpha and rayleigh_beta; two_node: the 2-node element) and
/// slider; joints crank_drive (the file's drive: a constant speed, or the
/// motor from its initial speed), crank_pin at (r, 0) and, with a slider
/// mass, slider_guide at (r + L, 0) along x carrying the piston's gas
/// table (negated: it pushes towards the crank) by the crank's angle and
/// its friction coefficient; the loop slider_end pins the rod's tip to the
/// slider, or without a slider mass keeps it on the x axis. Gravity as the
/// file's. docs/mechanism_file.md, "The slider-crank of `corotational` in
/// this format". @throws InputError for the pinned end, or a piston load
/// on a massless slider.
PlanarMechanismSpec planar_slider_crank(const MechanismSpec& s, const std::string& name, bool two_node = false);

/// The slider-crank of planar_slider_crank in p: the crank's pivot at the
/// origin (joint crank_drive, world to crank), the rod's pin at (r, 0) on
/// the crank (joint crank_pin, crank to the flexible link rod), and with a
/// slider body its guide along x through (x_guide, 0) (joint slider_guide,
/// world to slider). @throws InputError naming the first joint or link
/// that p lacks or places otherwise.
struct SliderCrankJoints {
  double r = 0;             ///< the crank pin's radius [m]
  bool has_slider = false;  ///< a slider body on slider_guide
  double x_guide = 0;       ///< slider_guide's origin x: its travel counts from there [m]
};
SliderCrankJoints slider_crank_joints(const PlanarMechanismSpec& p);

/// A corotational state file's record as the state of p (a mechanism
/// planar_slider_crank made, or a file with its joints and links): the
/// crank's angle and speed to crank_drive, node 0's angle and angular
/// velocity relative to the crank to crank_pin, the slider's x and speed to
/// slider_guide's travel from x_guide, every node to link rod's.
/// @throws InputError as slider_crank_joints, and "start state: ..." for a
/// slider the mechanism has not, or one it has and the record lacks.
MechanismState slider_crank_state(const CorotationalStart& c, const PlanarMechanismSpec& p);
/// The inverse: p's state as a corotational state file's record.
/// @throws InputError as slider_crank_joints, and "start state: ..." for a
/// joint or the rod missing from m.
CorotationalStart corotational_start(const MechanismState& m, const PlanarMechanismSpec& p);

/// Loads and validates a model file for `flexcrank mechanism` (a
/// slider-crank file, with <loop_joint type="slider_end">, through
/// load_model and planar_slider_crank).
/// @throws InputError with one line naming the file, element and value.
PlanarMechanismSpec load_planar_mechanism(const std::string& path);
/// The same for model text in memory; `source` names it in messages.
PlanarMechanismSpec parse_planar_mechanism(const std::string& xml, const std::string& source);

}  // namespace flexcrank::model
