#pragma once
/// @file
/// Any planar mechanism (model::PlanarMechanismSpec) as a
/// Simbody system: a mobilized body per link of the tree (Pin about z,
/// Slider in the plane, Weld), the loops as point-in-plane constraints
/// (two for a pin, one for a slider; a slider loop holding a beam's tip on
/// a line of the root is instead the tip node's mobilizer, TipLine: the
/// same motion with no multiplier to solve for), a speed drive as Motion::Steady, a
/// motor, effort tables, joint damping and friction as one custom force,
/// gravity as Force::Gravity, and an energy ledger in five z states.
/// A flexible link is a CorotationalBeam whose node 0 hangs from the parent
/// joint. Assembly and the checks before a run are
/// docs/mechanism_file.md's "Checks before anything runs".

#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Simbody.h>
#include <Eigen/Dense>

#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/model/state_file.h"
#include "flexcrank/simbody/corotational_beam.h"
#include "flexcrank/simbody/generalized_alpha.h"
#include "flexcrank/simbody/integrators.h"

namespace flexcrank::simbody {

/// How a guide's normal force, which its friction_coefficient scales, is
/// found (PlanarMechanism::guide_normal_force).
enum class GuideNormal {
  /// From the group's weights and beam forces where model::guide_group
  /// allows it (positions and speeds suffice), else from the reaction.
  balance,
  /// Always from the joint's reaction (tests compare the two).
  reaction,
};

class PlanarMechanism {
 public:
  /// Builds the system. @throws model::InputError for a spec Simbody
  /// cannot take (it names the link or joint).
  explicit PlanarMechanism(model::PlanarMechanismSpec spec, GuideNormal normal = GuideNormal::balance);
  ~PlanarMechanism();
  PlanarMechanism(const PlanarMechanism&) = delete;
  PlanarMechanism& operator=(const PlanarMechanism&) = delete;

  const model::PlanarMechanismSpec& spec() const { return spec_; }
  const SimTK::MultibodySystem& system() const { return system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return matter_; }

  /// The link's body (the root link is Ground; a flexible link: its
  /// beam's node 0, at the parent joint).
  const SimTK::MobilizedBody& body(const std::string& link) const;
  /// The flexible links' beams, in spec().links order of the flexible
  /// links, and each one's link index.
  const std::vector<std::unique_ptr<CorotationalBeam>>& beams() const { return beams_; }
  const std::vector<size_t>& beam_links() const { return beam_links_; }
  /// The coordinate and speed of tree joint j (spec().joints[j]; 0 for a
  /// weld): the pin's angle about its axis [rad], the slider's travel [m].
  double q(const SimTK::State& s, size_t j) const;
  double u(const SimTK::State& s, size_t j) const;
  /// Its acceleration (Acceleration stage; 0 for a weld).
  double udot(const SimTK::State& s, size_t j) const;
  /// The place of tree joint j's coordinate in the state's Y = (q, u, z)
  /// (not a weld's; Model stage).
  int y_index(const SimTK::State& s, size_t j) const;
  /// The generalized force the drive applies to its joint [N m or N]: a
  /// speed drive's through Acceleration, a motor's through Velocity. 0
  /// without a drive.
  double drive_force(const SimTK::State& s) const;
  /// The force tree joint j's parent applies to its child across the joint,
  /// (x, y) in Ground [N] (the mobilizer's reaction; Acceleration stage).
  /// For a flexible child, on its beam's node 0.
  SimTK::Vec2 joint_reaction(const SimTK::State& s, size_t j) const;
  /// The force loop i's link1 applies to its link2 at the loop's point,
  /// (x, y) in Ground [N] (from the loop's multipliers, or a mobilized
  /// tip's mobilizer reaction; Acceleration stage). A slider loop's is
  /// normal to its line.
  SimTK::Vec2 loop_reaction(const SimTK::State& s, size_t i) const;

  /// The normal force of slider joint j's guide on the bodies that move
  /// with it (model::guide_group), along the guide's left normal in Ground
  /// [N] (Velocity stage); 0 for a joint without a friction_coefficient.
  /// Balanced: minus their weights' and the beams' forces on their nodes'
  /// component across the guide, none of them accelerating across it. By
  /// reaction: the joint's reaction across the guide with every guide's
  /// friction acting, which scales with the normal forces it changes: the
  /// accelerations are affine in the frictions, so the normal forces are
  /// found from realizations of a trial state with this one's time, q, u
  /// and z and trial frictions (one without, one per such guide), and the
  /// friction law is solved for the signs of the normal forces. Cached per
  /// state.
  double guide_normal_force(const SimTK::State& s, size_t j) const;
  /// Finds the reacting guides' normal forces into the state's cache: its
  /// force element calls it while Simbody realizes Velocity (Dynamics is
  /// not reentrant). Nothing without reacting guides or on a trial state.
  void cache_guide_normals(const SimTK::State& s) const;
  /// Whether joint j's guide's normal force is its reaction (else its
  /// group's balance, or the joint has no friction_coefficient).
  bool guide_by_reaction(size_t j) const { return guides_[j].by_reaction; }

  /// The generalized forces on tree joint j other than a speed drive's and
  /// the loops' (Velocity stage) [N m or N].
  struct JointLoad {
    double motor = 0;    ///< the motor's law, on the driving joint
    double table = 0;    ///< the joint's effort table
    double damping = 0;  ///< -damping u
    /// -(friction + friction_coefficient |guide_normal_force|) tanh(u / friction_speed)
    double friction = 0;
  };
  JointLoad joint_load(const SimTK::State& s, size_t j) const;

  /// The powers into the mechanism [W] (through Acceleration for a speed
  /// drive): the drive's, the effort tables', and what damping and friction
  /// dissipate (both >= 0).
  struct Powers {
    double drive = 0, effort = 0, damping = 0, friction = 0;
    double structural = 0;  ///< the beams' Rayleigh damping (>= 0)
  };
  Powers powers(const SimTK::State& s) const;
  /// The same integrated from t = 0 [J] (the ledger's z states).
  Powers work(const SimTK::State& s) const;
  /// Kinetic plus gravity's potential plus the beams' strain energy [J].
  /// Energy balance: mechanical_energy(t) - mechanical_energy(0) = drive +
  /// effort - damping - friction - structural of work(t).
  double mechanical_energy(const SimTK::State& s) const;
  /// Each loop's closure error [m] (Position stage): the norm of its
  /// point-in-plane errors, in spec().loops order.
  std::vector<double> loop_residuals(const SimTK::State& s) const;
  /// The loops' velocity Jacobian on the joints the drive leaves free
  /// (rows: closure equations, columns: free mobilities in Simbody's order),
  /// pin columns divided by spec().size so that every entry is
  /// dimensionless; Position stage.
  /// A speed drive's column is left out; without_drive leaves out a
  /// motor's too.
  Eigen::MatrixXd free_jacobian(const SimTK::State& s, bool without_drive = false) const;
  /// The driving joint's index in spec().joints, or -1.
  int drive_joint() const { return drive_joint_; }

  /// The state at t = 0: the drive's coordinate at 0, the other joints from
  /// the file's pose, the loops closed to 1e-10 of spec().size, the speeds
  /// consistent with the drive (a motor's initial speed; at rest when it is
  /// 0). Realized through Acceleration.
  /// @throws model::InputError naming the loop that does not close (and its
  /// residual), a loop that repeats another, a drive the loops lock, or a
  /// massless link the mass matrix cannot do without.
  SimTK::State assembled_state() const;
  /// The state file's record of s (model::MechanismState; s through
  /// Velocity): its time, every tree joint's q and u but a weld's, every
  /// flexible link's nodes in Ground.
  model::MechanismState state_record(const SimTK::State& s) const;
  /// The state `record` describes, its energy ledger at zero, realized
  /// through Acceleration (docs/mechanism_file.md, "State files"). Every
  /// tree joint but a weld is given once and every flexible link with its
  /// node count; node 0 of each follows its joint and is checked, not set;
  /// the loops must be closed and their velocity errors zero, a speed drive
  /// at its speed (positions to 1e-9 of spec().size, angles to 1e-9 rad,
  /// speeds to 1e-6 of the size per second).
  /// @throws model::InputError "start state: ..." naming what does not fit
  /// and by how much.
  SimTK::State state_from(const model::MechanismState& record) const;
  /// Degrees of freedom the drive and the loops leave (after assembly).
  int degrees_of_freedom() const { return dof_; }
  /// Whether a loop closes through a flexible link (after assembly): then
  /// the loops cannot lose rank, since the beam's free nodes move with them,
  /// and the run does not watch for it.
  bool loops_through_beams() const { return flexible_loops_; }

 private:
  size_t link_index(const std::string& link) const;
  size_t beam_of(size_t link) const;  // the index in beams_ of flexible link `link`
  void add_bodies();
  SimTK::MobilizedBody add_flexible(const model::PlanarJoint& j, SimTK::MobilizedBody& parent, size_t link);
  // The body a child joint of `link` hangs from, and its frame there.
  SimTK::MobilizedBody& parent_of(const model::PlanarJoint& j, SimTK::Transform& X_PJ);
  // The body point (x, y) of a link sits on, and its station there.
  SimTK::MobilizedBody& point_body(size_t link, double x, double y, SimTK::Vec3& station);
  void add_loops();
  void add_guides(GuideNormal normal);
  const std::vector<double>& reacting_normals(const SimTK::State& s) const;
  std::vector<double> solve_reacting_normals(const SimTK::State& s) const;
  double reaction_across(const SimTK::State& s, size_t j) const;  // Acceleration stage
  double friction_law(const SimTK::State& s, size_t j, double normal) const;
  int drive_u_index(const SimTK::State& s) const;       // -1 without a drive
  int prescribed_u_index(const SimTK::State& s) const;  // -1 without a speed drive
  bool prescribed() const;
  void set_motor_speeds(SimTK::State& s) const;
  void check_ranks(const SimTK::State& s) const;
  void set_joints(SimTK::State& s, const model::MechanismState& record) const;
  void set_nodes(SimTK::State& s, const model::MechanismState& record) const;
  void check_closed(const SimTK::State& s, const model::MechanismState& record) const;
  void check_mass_matrix(const SimTK::State& s) const;

  model::PlanarMechanismSpec spec_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  std::vector<SimTK::MobilizedBody> bodies_;            // per spec_.links; Ground for the root
  std::vector<SimTK::MobilizedBody> joint_bodies_;      // per spec_.joints: the child's
  std::vector<std::vector<SimTK::Constraint>> loops_;   // per spec_.loops
  std::vector<SimTK::MobilizedBodyIndex> loop_bodies_;  // per spec_.loops: link2's body
  std::vector<bool> mobilized_loops_;                   // per spec_.loops: a beam tip's mobilizer, no constraint
  std::vector<SimTK::Constraint> chords_;               // three per beam, with loops: enabled while assembling
  // Per joint with a friction coefficient: the group's mass (the rigid
  // child's and the nodes'), the guide's normal and the beams' nodes in the
  // group (beam, node).
  struct Guide {
    double mass = 0;
    SimTK::Vec3 normal{0};
    std::vector<std::pair<size_t, int>> nodes;
    bool by_reaction = false;
  };
  std::vector<Guide> guides_;     // per spec_.joints
  std::vector<size_t> reacting_;  // the joints whose guides' normal forces are reactions
  // The reacting guides' normal forces, per state (Velocity stage).
  SimTK::CacheEntryIndex normals_;
  // While set, the reacting guides' frictions (per spec_.joints) that
  // realizations of a trial state apply.
  mutable const std::vector<double>* trial_ = nullptr;
  mutable std::unique_ptr<SimTK::State> scratch_;  // the trial state
  int drive_joint_ = -1;
  SimTK::ZIndex ledger_;  // first of the five work z states
  std::vector<std::unique_ptr<CorotationalBeam>> beams_;
  std::vector<size_t> beam_links_;
  mutable int dof_ = 0;
  mutable bool flexible_loops_ = false;
};

/// PlanarRunOptions::integrator's name for GeneralizedAlpha.
inline constexpr const char* kGeneralizedAlpha = "generalized-alpha";
/// PlanarRunOptions::integrator's name for RadauIIA.
inline constexpr const char* kRadau = "radau";
/// Whether `integrator` names one of the fixed-step methods (kGeneralizedAlpha,
/// kRadau), which take PlanarRunOptions::alpha's steps.
bool is_fixed_step(const std::string& integrator);

struct PlanarRunOptions {
  double t_end = 0;  ///< the end time [s], after the start's (unless turns)
  /// > 0: the run is this many turns of a motor's joint instead
  /// (model::turn_periodic), its samples equally spaced in the joint's
  /// angle from the start's; t_end unused.
  int turns = 0;
  int samples = 360;        ///< reported samples after t = 0, equally spaced
  double accuracy = 1e-10;  ///< the integrator's relative accuracy
  /// An integrator name (integrators.h), kGeneralizedAlpha or kRadau; empty:
  /// RK-Merson for rigid links, CPodes (BDF, for the beams' stiff axial and
  /// high bending modes; driven with flexcrank's own error weights,
  /// docs/mechanism_file.md) when a link is flexible.
  std::string integrator;
  /// The fixed-step methods' settings (accuracy unused). Their period is the
  /// mechanism's: a turn of a motor on a pin at the start's speed (at its
  /// free speed from rest), else model::time_period, else the run's span.
  /// Newton's tolerance is relative to spec().size; an angle counts as the
  /// displacement it makes over spec().size (a beam node's: over its
  /// sub-element). The Jacobian is dense (the loops couple every body)
  /// unless alpha_blocks says otherwise.
  AlphaStepping alpha;
  /// The fixed-step methods' Jacobian sparsity (FixedStepOptions::blocks
  /// and bandwidth, over the state's q), for a caller who knows which
  /// coordinates couple (the slider-crank's rod nodes: run_corotational);
  /// empty: dense.
  std::vector<int> alpha_blocks;
  int alpha_bandwidth = 0;
  double max_cpu_s = 600;
  /// A measure of the caller's, evaluated at every sample (its state
  /// realized through Acceleration), equally long each time, into
  /// PlanarRun::measured; e.g. the slider-crank's rod in its rigid frame
  /// for the steady state's change (PlanarSteadyOptions::by_measure). May
  /// be empty.
  std::function<Eigen::VectorXd(const SimTK::State&)> measure;
  /// Keep what CPodes prints on stderr during the integrator's calls
  /// (StderrCapture), counted in PlanarRun::stats (warnings, first_warning)
  /// instead of shown.
  bool capture_warnings = false;
  /// Check the integrator's every internal step (the rank watch for a lost
  /// degree of freedom, the energy balance's residual and its trapezoidal
  /// gross work), each realized through Acceleration; false: only the
  /// samples, one realization a step cheaper (checking every step took 21%
  /// more realizations and 24% more CPU on the bundled compressor under
  /// CPodes; under generalized-alpha at 1,000 steps a revolution, 32% more
  /// realizations on the slider-crank, measured), the residual then the
  /// samples' and the gross work trapezoidal over them. Generalized-alpha
  /// landing on a motor's angles checks every step either way (its landing
  /// realizes them).
  bool every_step = true;
};

/// A planar run's numerical failure (run_planar_mechanism,
/// run_planar_steady): what() is its one line (no command's name before it:
/// each command that runs it adds its own), `kind` what happened and `t`
/// when.
class PlanarRunFailure : public std::runtime_error {
 public:
  enum class Kind {
    lost_freedom,       ///< the loops' Jacobian became singular (a change point or toggle driven through)
    integrator_failed,  ///< the integrator gave up
    non_finite,         ///< NaN or Inf in the state, or in PlanarRunOptions::measure's values
    stalled,            ///< the motor's joint neither turns nor accelerates forwards
    cpu_limit,          ///< PlanarRunOptions::max_cpu_s reached
    friction_locked,    ///< no guide normal force is consistent with its friction (Painleve)
    not_converged,      ///< the steady state's tolerance not met within its periods
    singular,           ///< shooting: I - dP/dx singular
    diverged,           ///< the caller's measure found the motion diverged (thrown by PlanarRunOptions::measure)
  };
  PlanarRunFailure(Kind k, const std::string& what, double at) : std::runtime_error(what), kind(k), t(at) {}
  Kind kind;
  double t;  ///< [s]: when (not_converged, singular: the last period's end)
};

/// The integrator a run with options o uses: o.integrator, or its default.
std::string planar_integrator(const PlanarMechanism& m, const PlanarRunOptions& o);

/// A joint limit the run crossed (the first time, per joint and kind).
struct LimitCrossing {
  std::string joint, what;  ///< what: "range", "velocity" or "effort"
  double t = 0, value = 0, limit = 0;
};

struct PlanarRun {
  Eigen::VectorXd t;            ///< sample times, t(0) the start's
  Eigen::MatrixXd q, u;         ///< per sample (rows) and tree joint (columns)
  Eigen::VectorXd drive_force;  ///< per sample
  /// Per sample (rows) and tree joint (columns): joint_reaction's x and y [N].
  Eigen::MatrixXd reaction_x, reaction_y;
  /// Per sample (rows) and loop (columns): loop_reaction's x and y [N].
  Eigen::MatrixXd loop_reaction_x, loop_reaction_y;
  Eigen::VectorXd energy;  ///< mechanical_energy: kinetic, gravity's potential and strain [J]
  /// Per sample: drive work, effort tables' work, damping's, friction's and
  /// the beams' dissipation [J] from t = 0 (PlanarMechanism::work).
  Eigen::MatrixXd ledger;
  /// Per flexible link (PlanarMechanism::beam_links order), over the samples.
  struct BeamPeaks {
    double stress = 0, strain = 0, t_stress = 0;  ///< peak [Pa], [-], when [s]
    int element = 0;                              ///< the peak stress's sub-element, 1-based from node 0
    double N = 0, Q = 0, M = 0;                   ///< largest |N|, |Q| [N], |M| [N m]
    double deflection = 0;                        ///< largest |midspan deflection| from the chord [m]
  };
  std::vector<BeamPeaks> beams;
  /// Per sample (rows) and flexible link (columns): the midspan deflection
  /// from the chord [m].
  Eigen::MatrixXd deflection;
  /// Per sample (rows): PlanarRunOptions::measure's values (no columns
  /// without a measure).
  Eigen::MatrixXd measured;
  /// Per flexible link, per sample (rows) and sub-element (columns, from
  /// node 0; a 3-node element has two): CorotationalBeam::Resultants, the
  /// axial force N (tension > 0) and shear force Q [N] and the end moments
  /// M_a, M_b acting on the sub-element [N m]; and per sample the largest
  /// normal stress along the beam, |N| / A + |M| c / I [Pa].
  struct BeamSamples {
    Eigen::MatrixXd N, Q, M_a, M_b;
    Eigen::VectorXd stress;
  };
  std::vector<BeamSamples> sections;
  SimTK::State final_state;  ///< at t_end, realized through Acceleration
  /// Largest |E(t) - E(0) - (W_drive + W_effort - D_damping - D_friction)|
  /// over every internal step, and the gross work: the integral of the
  /// powers' magnitudes (trapezoidal over the steps) [J]. A steady state's
  /// (run_planar_steady): over its last period, from that period's start.
  double energy_balance_residual = 0, gross_work = 0;
  double assembly_residual = 0;  ///< largest loop residual after assembly [m]
  double max_loop_residual = 0;  ///< largest over the samples [m]
  IntegratorStats stats;         ///< the integrator's work
  double cpu_s = 0;
  std::vector<LimitCrossing> crossings;
  /// run_planar_steady's outcome (zeros from run_planar_mechanism).
  struct Steady {
    int periods = 0;  ///< periods integrated; the samples are the last one's
    /// Whether the periods are turns of a motor's joint
    /// (model::turn_periodic), sampled in its angle; else in time.
    bool by_angle = false;
    double period = 0;          ///< [s]: the last period's duration
    double change = 0;          ///< the last period's change (see run_planar_steady)
    double multiplier = 0;      ///< mu, the observed contraction of the changes
    double error_estimate = 0;  ///< change mu / (1 - mu), or see run_planar_steady
    bool shooting = false;      ///< reached by shooting (PlanarSteadyOptions::shooting)
    int newton_iterations = 0;  ///< shooting: its corrections
    /// shooting: finished by periods from its last iterate (the change,
    /// error estimate and observed multiplier are then theirs).
    bool polished = false;
    /// shooting: the largest eigenvalue modulus of the steady state's
    /// monodromy (its Floquet multiplier; stable below 1); polished: the
    /// periods' observed contraction.
    double monodromy_multiplier = 0;
    /// shooting under generalized-alpha: monodromies taken again with
    /// Newton iterated to convergence because a smooth period failed
    /// (run_planar_steady).
    int converged_monodromies = 0;
  } steady;
};

/// Integrates the assembled mechanism (o.integrator, every internal step
/// checked) to o.t_end, or o.turns turns of its motor's joint (a sample at
/// an angle lies between two of the integrator's reports, where Newton's
/// steps in time bring the angle to 1e-12 rad, and an overshoot is
/// interpolated by cubic Hermite between the last two).
/// @throws model::InputError for turns without a motor on a pin,
/// PlanarRunFailure naming the time reached when the mechanism loses a
/// degree of freedom (the loops' Jacobian becomes singular: a change point
/// or a toggle driven through), the integrator fails, a value is not
/// finite, the motor's joint stalls, a guide's friction has no consistent
/// normal force, or the CPU cap is reached.
PlanarRun run_planar_mechanism(const PlanarMechanism& m, const PlanarRunOptions& o);
/// The same from `start` (a state of m through Acceleration, such as
/// PlanarMechanism::state_from's) instead of the assembled state at t = 0.
/// The ledger counts from the start's z states.
PlanarRun run_planar_mechanism(const PlanarMechanism& m, const PlanarRunOptions& o, const SimTK::State& start);

struct PlanarSteadyOptions {
  double tolerance = 1e-6;  ///< the steady-state error estimate to reach
  int max_periods = 500;    ///< give up after this many periods (shooting: all it integrates)
  /// > 0: exactly this many periods, the estimate reported, not required
  /// (Inf with a single period); not with shooting. 0: until the tolerance.
  int periods = 0;
  /// Called after every period with the periods so far and the most the run
  /// makes (periods, or max_periods), e.g. for a progress bar; not by
  /// shooting. May be empty.
  std::function<void(int done, int most)> on_period;
  /// Newton on the periodicity of the state at the period's start (the
  /// section) instead of period after period; see run_planar_steady.
  bool shooting = false;
  int max_newton = 8;  ///< shooting: corrections at most before periods polish
  /// The periods' change from PlanarRunOptions::measure instead of the
  /// channels: the Fourier coefficients (mean, cos and sin up to harmonic
  /// (S - 1) / 2) of its values at a period's S samples (its end left out),
  /// their largest change from the period before, the first columns
  /// (displacements) relative to the largest of the period's coefficients
  /// over them, each of the last measure_speeds columns relative to its
  /// mean. Shooting's corrections keep the channels; its polishing periods
  /// take the measure.
  bool by_measure = false;
  int measure_speeds = 0;
  /// What the failures' lines call a period ("revolutions": the
  /// slider-crank's runs).
  std::string period_noun = "periods";
  /// A contraction known beforehand (a monodromy's largest multiplier) for
  /// the estimate change mu / (1 - mu) instead of the observed one; NaN:
  /// observed. Shooting ignores it.
  double known_multiplier = NAN;
};

/// The periodic steady state of a mechanism periodic in time
/// (model::time_period: a speed drive's turn, or the effort tables' common
/// period) or in its motor's angle (model::turn_periodic: turn after turn,
/// sampled in the angle as run_planar_mechanism's turns), period after
/// period from the assembled start; o.samples per period, o.t_end and
/// o.turns unused. Each period's change is the largest, over the
/// channels, of its samples' change from the period before relative to the
/// channel's swing (largest distance from its mean) over the period; the
/// channels are every joint's coordinate (a pin's change taken modulo
/// 2 pi) and speed but a speed drive's, and every flexible link's midspan
/// deflection from its chord. Transients decay like mu^k; mu is the
/// observed contraction of the changes, and the error estimate
/// change mu / (1 - mu). Without a degree of freedom besides the drive, or
/// with a change below 100 times o.accuracy (the integrator's own error,
/// where mu is noise; generalized-alpha's fixed iterations make a smooth
/// map whose changes fall to round-off, and it keeps the default's 1e-8), the estimate is the change itself. Returns
/// the last period's samples and its energy balance (every step of it);
/// steps and CPU over the whole run.
/// @throws model::InputError when the mechanism is periodic in neither,
/// PlanarRunFailure as run_planar_mechanism, and when the estimate does
/// not reach the tolerance in max_periods periods or the changes stop
/// falling (over 16 periods) above it.
///
/// Shooting (so.shooting): x, the state's coordinates and speeds but the
/// driving joint's coordinate (and a speed drive's speed), on the section
/// at the start's time (periodic in time) or its motor's angle (the phase
/// condition: a turn takes what it takes); P(x), x one period later; Newton
/// on x = P(x), a pin's and a beam node's angle taken modulo 2 pi. Every
/// x is projected onto the loops (Simbody's projection) and its period
/// starts at the start's time. The Jacobian I - dP/dx comes by differences
/// at the start (one period per entry of x, each perturbed by 1e-6 of
/// spec().size, or of size / period for a speed; an angle counts over
/// spec().size or its beam's sub-element) and is Broyden-updated after every correction (in
/// that scaled norm). The error estimate is the next correction's change
/// of the channels (as the periods' change, at the section) relative to
/// their swing over the period. At the tolerance the steady state's own
/// monodromy is taken by differences (as many periods again), for its
/// multiplier. Corrections that stop shrinking to half (or after
/// max_newton) hand over to periods from the last iterate, as above
/// (polished). Under generalized-alpha a monodromy's periods (and the one
/// it is taken around) take smooth steps (AlphaStepping::smooth: never
/// redone, a Jacobian every sample interval), so that the map is smooth;
/// where one of those fails (Newton diverges on a step it may not redo:
/// beams of 16 elements, or few samples), the monodromy is taken again
/// with periods whose Newton iterates to 1e-5 of its tolerance (slower:
/// 58 s against smooth steps' 33 s for a whole run on the seed's
/// slider-crank at 8 elements, measured; docs/mechanism_file.md).
/// CPodes' error control makes the map smooth only to its accuracy.
/// Returns the last period integrated (its times from the start's).
/// @throws PlanarRunFailure also when I - dP/dx is singular (a
/// coordinate nothing holds, e.g. a free slider periodic in time).
PlanarRun run_planar_steady(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so);
/// The same from `start` (as run_planar_mechanism's): the periods from its
/// time, or its motor's turns from its angle.
PlanarRun run_planar_steady(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so,
                            const SimTK::State& start);

}  // namespace flexcrank::simbody
