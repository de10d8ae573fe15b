// flexcrank mechanism: any planar mechanism, rigid and flexible links, from its model
// file (docs/mechanism_file.md), integrated in Simbody.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <tuple>

#include "commands.h"
#include "errors.h"
#include "flexcrank/fe/corotational_element.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "json_writer.h"
#include "options.h"
#include "output_files.h"
#include "parallel.h"

namespace flexcrank::cli {
namespace {

const char* kSchemaMechanism = "flexcrank.mechanism/10";

struct MechanismOptions {
  std::string model, periods, t_end, samples, accuracy, max_cpu, out, integrator, tolerance, max_periods;
  std::string steps, rho_inf;                       // the fixed-step methods'
  std::string elements, element, damping, gravity;  // overrides of the file's
  std::string start, save_state;                    // state files
  bool json = false, steady = false, shooting = false;
};

struct MechanismRequest {
  model::PlanarMechanismSpec spec;
  simbody::PlanarRunOptions run;
  double periods = 0;   // > 0: the run is this many periods (turns of the drive, or of the time tables)
  bool steady = false;  // to the periodic steady state (run.samples per period)
  simbody::PlanarSteadyOptions steady_options;
  bool has_start = false;  // from the --start file's state instead of the assembled one
  std::string start_file;
  model::MechanismState start;
};

const char* kind_name(model::PlanarJointKind k) {
  return k == model::PlanarJointKind::pin ? "pin" : k == model::PlanarJointKind::slider ? "slider" : "weld";
}

// --steady: until --tolerance (periods or shooting), or exactly --periods
// periods with the estimate reported.
void parse_steady(const MechanismOptions& o, MechanismRequest& q) {
  if (!o.t_end.empty()) {
    throw model::InputError("options --steady and --t-end conflict: the steady state runs whole periods");
  }
  if (!o.periods.empty() && (!o.tolerance.empty() || !o.max_periods.empty())) {
    throw model::InputError("options --periods and --tolerance/--max-periods conflict: give a count or a tolerance");
  }
  if (!o.periods.empty() && o.shooting) {
    throw model::InputError("option --periods: not with --shooting (Newton runs to the tolerance), got " + o.periods);
  }
  q.steady = true;
  q.steady_options.shooting = o.shooting;
  if (!o.tolerance.empty()) q.steady_options.tolerance = parse_positive("--tolerance", o.tolerance, 1);
  q.steady_options.max_periods = parse_int_in("--max-periods", o.max_periods, 2, 1000000, 500);
  if (!o.periods.empty()) q.steady_options.periods = parse_int_in("--periods", o.periods, 1, 1000000);
  q.run.t_end = 0;
}

// --periods needs a period: in time (model::time_period) or a motor's turn
// (model::turn_periodic); --t-end works for any mechanism.
void parse_duration(const MechanismOptions& o, MechanismRequest& q) {
  if (!o.periods.empty() && !o.t_end.empty()) {
    throw model::InputError("options --periods and --t-end conflict: give one");
  }
  if (o.steady) {
    parse_steady(o, q);
    return;
  }
  for (const auto& [name, value] : {std::pair{"--tolerance", &o.tolerance}, {"--max-periods", &o.max_periods}}) {
    if (!value->empty()) throw model::InputError(std::string("option ") + name + " needs --steady");
  }
  if (o.shooting) throw model::InputError("option --shooting needs --steady");
  if (!o.t_end.empty()) {
    q.run.t_end = parse_positive("--t-end", o.t_end, 1e6);
    if (q.has_start && !(q.run.t_end > q.start.t)) {
      throw model::InputError("option --t-end: " + o.t_end + " s is not after the start state's t = " +
                              model::format_number(q.start.t) + " s (" + o.start + ")");
    }
    return;
  }
  std::string why, why_not_turns;
  const double period = model::time_period(q.spec, why);
  const bool turns = period == 0 && model::turn_periodic(q.spec, why_not_turns);
  if (period == 0 && !turns) {
    const bool motor = q.spec.driven && q.spec.drive.kind == model::PlanarDriveKind::motor;
    throw model::InputError(q.spec.source + ": " + (motor ? why_not_turns : why) +
                            ": give the run's length with --t-end");
  }
  const int n = o.periods.empty() ? 1 : parse_int_in("--periods", o.periods, 1, 1000000);
  q.periods = n;
  if (turns) q.run.turns = n;
  q.run.t_end = turns ? 0 : q.start.t + n * period;
}

// --start's state file, and --save-state's names (every joint's and
// flexible link's must fit in the file before the run).
void parse_state_files(const MechanismOptions& o, MechanismRequest& q) {
  if (!o.start.empty()) {
    q.has_start = true;
    q.start_file = o.start;
    // A corotational state file carries on a slider-crank file's run.
    q.start = from_input_file("--start", o.start, [&](const std::string& text) {
      if (!model::is_corotational_state(text)) return model::parse_mechanism_state(text, o.start);
      return model::slider_crank_state(model::parse_start(text, o.start), q.spec);
    });
  }
  if (o.save_state.empty()) return;
  refuse_directory("--save-state", o.save_state);
  auto refuse = [](const char* what, const std::string& name) {
    throw model::InputError(std::string("option --save-state: ") + what + " '" + name +
                            "': a name with a comma, '#', a control character or a blank at an end cannot be "
                            "written to a state file");
  };
  for (const model::PlanarJoint& j : q.spec.joints) {
    if (j.kind != model::PlanarJointKind::weld && !model::state_file_name(j.name)) refuse("joint", j.name);
  }
  for (const model::PlanarLink& l : q.spec.links) {
    if (l.flexible && !model::state_file_name(l.name)) refuse("link", l.name);
  }
}

// --elements, --element and --damping on every flexible link, --gravity on
// the mechanism.
void apply_overrides(const MechanismOptions& o, model::PlanarMechanismSpec& s) {
  const bool flexible = std::any_of(s.links.begin(), s.links.end(), [](const auto& l) { return l.flexible; });
  for (const auto& [name, text] :
       {std::pair{"--elements", &o.elements}, {"--element", &o.element}, {"--damping", &o.damping}}) {
    if (!text->empty() && !flexible) {
      throw model::InputError(std::string("option ") + name + ": " + s.source + " has no flexible link, got '" + *text +
                              "'");
    }
  }
  int elements = 0;
  if (!o.elements.empty()) {
    elements = parse_int("--elements", o.elements);
    check_range("--elements", model::Param::elements, elements);
  }
  const fe::CorotationalElementKind kind = parse_element(o.element);
  double alpha = -1, beta = -1;
  if (!o.damping.empty()) std::tie(alpha, beta) = parse_damping(o.damping);
  for (model::PlanarLink& l : s.links) {
    if (!l.flexible) continue;
    if (elements > 0) l.beam.elements = elements;
    if (!o.element.empty()) l.beam.two_node = kind == fe::CorotationalElementKind::two_node_lumped;
    if (beta >= 0) l.beam.rayleigh_beta = beta;
    if (alpha >= 0) l.beam.rayleigh_alpha = alpha;
  }
  if (!o.gravity.empty()) s.gravity = parse_on_off("--gravity", o.gravity);
}

MechanismRequest parse_mechanism(const MechanismOptions& o) {
  MechanismRequest q;
  q.spec = model::load_planar_mechanism(o.model);
  apply_overrides(o, q.spec);
  parse_state_files(o, q);
  parse_duration(o, q);
  const int per = q.periods > 0 || q.steady ? 360 : 1000;
  q.run.samples =
      parse_int_in("--samples", o.samples, 1, 10000000, q.periods > 0 ? static_cast<int>(per * q.periods) : per);
  if (!o.integrator.empty() && !simbody::is_fixed_step(o.integrator) && !simbody::is_integrator(o.integrator)) {
    throw model::InputError("option --integrator: expected one of " + simbody::integrator_names(", ") + ", " +
                            simbody::kGeneralizedAlpha + ", " + simbody::kRadau + ", got '" + o.integrator + "'");
  }
  parse_fixed_step_options(o.integrator, o.accuracy, o.steps, o.rho_inf, q.run.alpha.steps_per_period,
                           q.run.alpha.rho_infinity);
  if (!o.accuracy.empty()) q.run.accuracy = parse_positive("--accuracy", o.accuracy, 0.1);
  q.run.integrator = o.integrator;
  q.run.max_cpu_s = parse_limit("--max-cpu", o.max_cpu, 600, 1e6);
  refuse_directory("--out", o.out);
  return q;
}

Json drive_json(const model::PlanarDrive& d) {
  if (d.kind == model::PlanarDriveKind::speed) return {{"joint", d.joint}, {"kind", "speed"}, {"speed", d.speed}};
  return {{"joint", d.joint},
          {"kind", "motor"},
          {"initial_speed", d.speed},
          {"stall_effort", d.stall_effort},
          {"free_speed", d.free_speed}};
}

Json beam_json(const model::PlanarBeam& b) {
  return {{"length_m", b.length},
          {"elements", b.elements},
          {"element", b.two_node ? "2-node" : "3-node"},
          {"youngs_modulus_Pa", b.E},
          {"poisson_ratio", b.nu},
          {"shear_coefficient", b.kappa},
          {"density_kg_m3", b.rho},
          {"area_m2", b.A},
          {"second_moment_m4", b.I},
          {"rayleigh_alpha_1_s", b.rayleigh_alpha},
          {"rayleigh_beta_s", b.rayleigh_beta}};
}

Json spec_json(const simbody::PlanarMechanism& mechanism) {
  const model::PlanarMechanismSpec& s = mechanism.spec();
  Json m;
  m["source"] = s.source;
  m["name"] = s.name;
  m["root"] = s.root;
  Json links = Json::array(), joints = Json::array(), loops = Json::array();
  for (const model::PlanarLink& l : s.links) {
    if (l.name == s.root) continue;  // Ground: its inertial has no effect
    Json jl = {{"name", l.name},
               {"mass_kg", l.mass},
               {"com_m", {l.com_x, l.com_y}},
               {"izz_kg_m2", l.izz},
               {"massless", l.massless}};
    if (l.flexible) jl["flexible"] = beam_json(l.beam);
    links.push_back(jl);
  }
  for (size_t k = 0; k < s.joints.size(); ++k) {
    const model::PlanarJoint& j = s.joints[k];
    Json jj = {{"name", j.name},   {"kind", kind_name(j.kind)}, {"parent", j.parent},
               {"child", j.child}, {"origin_m", {j.x, j.y}},    {"yaw_rad", j.yaw}};
    if (j.kind == model::PlanarJointKind::pin) jj["axis_sign"] = j.sign;
    if (j.kind == model::PlanarJointKind::slider) jj["axis"] = {j.axis_x, j.axis_y};
    if (j.has_range) jj["range"] = {j.lower, j.upper};
    if (j.damping > 0) jj["damping"] = j.damping;
    if (j.friction > 0) jj["friction"] = {{"value", j.friction}, {"friction_speed", j.friction_speed}};
    if (j.friction_coefficient > 0) {
      jj["friction_coefficient"] = {{"value", j.friction_coefficient},
                                    {"friction_speed", j.friction_speed},
                                    {"normal_force", mechanism.guide_by_reaction(k) ? "reaction" : "balance"}};
    }
    joints.push_back(jj);
  }
  for (const model::PlanarLoop& l : s.loops) {
    Json jl = {{"name", l.name},   {"kind", l.kind == model::PlanarLoopKind::pin ? "pin" : "slider"},
               {"link1", l.link1}, {"point1_m", {l.x1, l.y1}},
               {"link2", l.link2}, {"point2_m", {l.x2, l.y2}}};
    if (l.kind == model::PlanarLoopKind::slider) jl["axis"] = {l.axis_x, l.axis_y};
    loops.push_back(jl);
  }
  m["links"] = links;
  m["joints"] = joints;
  m["loops"] = loops;
  m["drive"] = s.driven ? drive_json(s.drive) : Json();
  Json efforts = Json::array();
  for (const model::PlanarEffortTable& t : s.efforts) {
    const bool angle = t.by == model::EffortIndex::angle;
    efforts.push_back({{"joint", t.joint},
                       {"by", angle ? "angle" : "time"},
                       {angle ? "period_rad" : "period_s", t.period},
                       {angle ? "at_rad" : "at_s", t.at},
                       {"effort", t.effort}});
  }
  m["effort_tables"] = efforts;
  m["gravity"] = s.gravity ? Json{{"g_m_s2", s.g}, {"direction", {s.gx, s.gy}}} : Json();
  m["degrees_of_freedom"] = mechanism.degrees_of_freedom();
  m["ignored"] = s.ignored.empty() ? Json() : Json(join(s.ignored, "; "));
  return m;
}

std::string count(size_t n, const char* noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string crossing_text(const simbody::LimitCrossing& c) {
  std::ostringstream os;
  os << "joint '" << c.joint << "' crosses its " << c.what << " limit " << c.limit << " at t = " << c.t << " s (value "
     << c.value << ")";
  return os.str();
}

// The ledger's five works over the samples reported (the last period of a
// steady run; from the start otherwise).
Eigen::VectorXd work_over_samples(const simbody::PlanarRun& r) {
  return (r.ledger.row(r.ledger.rows() - 1) - r.ledger.row(0)).transpose();
}

// Whether the steady state is stable: reached by periods (polished
// shooting's too) it attracts them; by shooting, its monodromy's largest
// multiplier is below 1.
bool steady_stable(const simbody::PlanarRun::Steady& st) {
  return !st.shooting || st.polished || st.monodromy_multiplier < 1;
}

Json steady_json(const simbody::PlanarRun::Steady& st, const simbody::PlanarSteadyOptions& o) {
  return {{"period_s", st.period},
          {"periods", st.periods},
          {"change", st.change},
          {"multiplier", st.multiplier},
          {"error_estimate", st.error_estimate},
          {"tolerance", o.periods > 0 ? Json() : Json(o.tolerance)},
          {"method", st.shooting ? "shooting" : "periods"},
          {"newton_iterations", st.shooting ? Json(st.newton_iterations) : Json()},
          {"polished", st.shooting ? Json(st.polished) : Json()},
          {"monodromy_multiplier", st.shooting ? Json(st.monodromy_multiplier) : Json()},
          {"converged_monodromies", st.shooting ? Json(st.converged_monodromies) : Json()},
          {"stable", steady_stable(st)}};
}

Json run_json(const MechanismRequest& q, const simbody::PlanarMechanism& m, const simbody::PlanarRun& r) {
  Json j;
  j["start"] = q.has_start ? Json(q.start_file) : Json();
  j["t_start_s"] = r.t(0);
  j["t_end_s"] = r.t(r.t.size() - 1);
  if (q.periods > 0) j["periods"] = q.periods;
  // What the periods are: time, or the motor's angle (its turns' durations
  // vary with the load).
  const bool by_angle = q.run.turns > 0 || (q.steady && r.steady.by_angle);
  j["periodic_in"] = q.periods > 0 || q.steady ? Json(by_angle ? "angle" : "time") : Json();
  j["samples"] = q.run.samples;
  const bool alpha = q.run.integrator == simbody::kGeneralizedAlpha;
  const bool fixed = simbody::is_fixed_step(q.run.integrator);
  j["integrator"] = simbody::planar_integrator(m, q.run);
  j["accuracy"] = fixed ? Json() : Json(q.run.accuracy);
  j["steps_per_period"] = fixed ? Json(q.run.alpha.steps_per_period) : Json();
  j["rho_infinity"] = alpha ? Json(q.run.alpha.rho_infinity) : Json();
  j["steps"] = r.stats.steps;
  j["attempts"] = r.stats.attempts;
  j["realizations"] = r.stats.realizations;
  j["jacobians"] =
      r.stats.jacobians >= 0 ? Json(r.stats.jacobians) : Json();  // both generalized-alpha and CPodes count them
  j["factorizations"] = fixed ? Json(r.stats.factorizations) : Json();
  j["halved_steps"] = fixed ? Json(r.stats.halvings) : Json();
  j["cpu_s"] = r.cpu_s;
  j["assembly_residual_m"] = r.assembly_residual;
  j["max_loop_residual_m"] = r.max_loop_residual;
  // Over the samples reported (the last period of a steady run).
  const Eigen::Index last = r.t.size() - 1;
  const Eigen::VectorXd w = work_over_samples(r);
  j["steady"] = q.steady ? steady_json(r.steady, q.steady_options) : Json();
  j["energy"] = {{"drive_work_J", w(0)},
                 {"effort_work_J", w(1)},
                 {"damping_dissipation_J", w(2)},
                 {"friction_dissipation_J", w(3)},
                 {"structural_dissipation_J", w(4)},
                 {"mechanical_energy_change_J", r.energy(last) - r.energy(0)},
                 {"balance_residual_J", r.energy_balance_residual},
                 {"gross_work_J", r.gross_work}};
  return j;
}

// The largest magnitude of the reactions (x, y) in column c.
double largest_reaction(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, Eigen::Index c) {
  return (x.col(c).array().square() + y.col(c).array().square()).sqrt().maxCoeff();
}

Json joints_json(const model::PlanarMechanismSpec& s, const simbody::PlanarRun& r) {
  Json out = Json::array();
  for (size_t k = 0; k < s.joints.size(); ++k) {
    const Eigen::Index c = static_cast<Eigen::Index>(k);
    Json j = {{"name", s.joints[k].name}, {"reaction_max_N", largest_reaction(r.reaction_x, r.reaction_y, c)}};
    if (s.joints[k].kind != model::PlanarJointKind::weld) {
      j["q_min"] = r.q.col(c).minCoeff();
      j["q_max"] = r.q.col(c).maxCoeff();
      j["u_min"] = r.u.col(c).minCoeff();
      j["u_max"] = r.u.col(c).maxCoeff();
    }
    out.push_back(j);
  }
  return out;
}

// The driving joint's speed over the samples: its time average (the net
// travel over the time: 2 pi / T over a turn), extremes, and (max - min) /
// |mean|.
struct DriveSpeed {
  double mean = 0, min = 0, max = 0, fluctuation = 0;
};

DriveSpeed drive_speed(const simbody::PlanarMechanism& m, const simbody::PlanarRun& r) {
  const Eigen::Index c = m.drive_joint(), last = r.t.size() - 1;
  DriveSpeed w;
  w.mean = last > 0 ? (r.q(last, c) - r.q(0, c)) / (r.t(last) - r.t(0)) : r.u(0, c);
  w.min = r.u.col(c).minCoeff();
  w.max = r.u.col(c).maxCoeff();
  w.fluctuation = w.mean != 0 ? (w.max - w.min) / std::abs(w.mean) : 0;
  return w;
}

void write_json(const MechanismRequest& q, const simbody::PlanarMechanism& m, const simbody::PlanarRun& r) {
  Json j;
  j["schema"] = kSchemaMechanism;
  j["model"] = spec_json(m);
  j["run"] = run_json(q, m, r);
  j["joints"] = joints_json(q.spec, r);
  Json loops = Json::array();
  for (size_t k = 0; k < q.spec.loops.size(); ++k) {
    loops.push_back(
        {{"name", q.spec.loops[k].name},
         {"reaction_max_N", largest_reaction(r.loop_reaction_x, r.loop_reaction_y, static_cast<Eigen::Index>(k))}});
  }
  j["loops"] = loops;
  if (q.spec.driven) {
    const Eigen::VectorXd& f = r.drive_force;
    j["drive_force"] = {{"min", f.minCoeff()}, {"max", f.maxCoeff()}, {"rms", std::sqrt(f.squaredNorm() / f.size())}};
    const DriveSpeed w = drive_speed(m, r);
    j["drive_speed"] = {{"mean", w.mean}, {"min", w.min}, {"max", w.max}, {"fluctuation", w.fluctuation}};
  }
  Json crossings = Json::array();
  for (const simbody::LimitCrossing& c : r.crossings) {
    crossings.push_back({{"joint", c.joint}, {"limit", c.what}, {"t_s", c.t}, {"value", c.value}, {"bound", c.limit}});
  }
  j["limit_crossings"] = crossings;
  Json beams = Json::array();
  for (size_t k = 0; k < m.beams().size(); ++k) {
    const simbody::PlanarRun::BeamPeaks& p = r.beams[k];
    beams.push_back({{"link", q.spec.links[m.beam_links()[k]].name},
                     {"peak_stress_Pa", p.stress},
                     {"peak_stress_t_s", p.t_stress},
                     {"peak_stress_element", p.element},
                     {"peak_strain", p.strain},
                     {"max_axial_force_N", p.N},
                     {"max_shear_force_N", p.Q},
                     {"max_bending_moment_N_m", p.M},
                     {"max_midspan_deflection_m", p.deflection}});
  }
  j["flexible_links"] = beams;
  j["valid"] = r.crossings.empty();
  std::cout << j.dump(2) << "\n";
}

void write_text(const MechanismRequest& q, const simbody::PlanarMechanism& m, const simbody::PlanarRun& r) {
  const model::PlanarMechanismSpec& s = q.spec;
  std::cout << "Mechanism " << s.name << " (" << s.source << "): " << count(s.links.size(), "link") << ", "
            << count(s.joints.size(), "joint") << ", " << count(s.loops.size(), "loop") << "; "
            << count(static_cast<size_t>(m.degrees_of_freedom()), "degree") << " of freedom"
            << (s.driven ? " besides the drive\n" : "\n");
  std::cout << std::setprecision(6);
  if (!s.ignored.empty()) std::cout << "  note: ignored " << join(s.ignored, "; ") << "\n";
  if (s.driven && s.drive.kind == model::PlanarDriveKind::speed) {
    std::cout << "  drive: joint " << s.drive.joint << " at " << s.drive.speed << "\n";
  } else if (s.driven) {
    std::cout << "  drive: joint " << s.drive.joint << ", a motor: stall " << s.drive.stall_effort << ", free speed "
              << s.drive.free_speed << ", from " << s.drive.speed << "\n";
  }
  std::cout << "  run: t = " << r.t(0) << " .. " << r.t(r.t.size() - 1) << " s";
  if (q.has_start) std::cout << " from " << q.start_file;
  if (q.steady) {
    const char* period = r.steady.by_angle ? "turn" : "period";
    std::cout << " (" << count(static_cast<size_t>(r.steady.periods), period)
              << (q.steady_options.periods > 0 ? ", as --periods asks" : " to the steady state");
    if (r.steady.shooting) {
      std::cout << " by shooting, " << count(static_cast<size_t>(r.steady.newton_iterations), "Newton correction")
                << ", monodromy multiplier " << r.steady.monodromy_multiplier
                << (r.steady.polished ? ", polished by periods" : "");
      if (r.steady.converged_monodromies > 0) {
        const int n = r.steady.converged_monodromies;
        std::cout << ", " << n << (n == 1 ? " monodromy" : " monodromies")
                  << " by Newton steps to convergence (smooth ones failed)";
      }
    }
    if (std::isfinite(r.steady.change)) {
      std::cout << ": estimated error " << r.steady.error_estimate << ", change " << r.steady.change << " per "
                << period << ", contraction " << r.steady.multiplier;
    } else {
      std::cout << ": no estimate from a single " << period;
    }
    std::cout << "; the last " << period << " reported, " << r.steady.period << " s)";
  } else if (q.periods > 0) {
    std::cout << " (" << count(static_cast<size_t>(q.periods), q.spec.driven ? "turn" : "period")
              << (q.spec.driven ? " of the drive)" : " of the effort tables)");
  }
  std::cout << ", " << r.stats.steps << " steps of " << simbody::planar_integrator(m, q.run) << ", " << r.cpu_s
            << " s CPU; loop residual " << r.max_loop_residual << " m\n";
  for (size_t k = 0; k < s.joints.size(); ++k) {
    if (s.joints[k].kind == model::PlanarJointKind::weld) continue;
    const Eigen::Index c = static_cast<Eigen::Index>(k);
    std::cout << "  joint " << s.joints[k].name << ": q " << r.q.col(c).minCoeff() << " .. " << r.q.col(c).maxCoeff()
              << ", speed " << r.u.col(c).minCoeff() << " .. " << r.u.col(c).maxCoeff() << "\n";
  }
  if (s.driven) {
    const DriveSpeed w = drive_speed(m, r);
    std::cout << "  drive force: " << r.drive_force.minCoeff() << " .. " << r.drive_force.maxCoeff() << "; speed: mean "
              << w.mean << ", " << w.min << " .. " << w.max << ", fluctuation " << w.fluctuation << "\n";
  }
  const Eigen::Index last = r.t.size() - 1;
  const Eigen::VectorXd w = work_over_samples(r);
  std::cout << "  energy: drive " << w(0) << " J, efforts " << w(1) << " J, damping -" << w(2) << " J, friction -"
            << w(3) << " J, beams -" << w(4) << " J; mechanical energy change " << r.energy(last) - r.energy(0)
            << " J, balance residual " << r.energy_balance_residual << " J of " << r.gross_work << " J gross\n";
  for (size_t k = 0; k < m.beams().size(); ++k) {
    const simbody::PlanarRun::BeamPeaks& p = r.beams[k];
    std::cout << "  flexible link " << s.links[m.beam_links()[k]].name << ": peak stress " << p.stress
              << " Pa at t = " << p.t_stress << " s in sub-element " << p.element << ", peak strain " << p.strain
              << ", |N| <= " << p.N << " N, |M| <= " << p.M << " N m, midspan deflection <= " << p.deflection << " m\n";
  }
  for (size_t k = 0; k < s.loops.size(); ++k) {
    std::cout << "  loop " << s.loops[k].name << ": reaction <= "
              << largest_reaction(r.loop_reaction_x, r.loop_reaction_y, static_cast<Eigen::Index>(k)) << " N\n";
  }
  for (const simbody::LimitCrossing& c : r.crossings) std::cout << "  valid: false: " << crossing_text(c) << "\n";
}

// The header: joints' coordinates and speeds, the joints' and the loops'
// reactions, the drive, the ledger, then per flexible link its midspan
// deflection, largest stress and the resultants per sub-element.
std::string samples_csv_header(const model::PlanarMechanismSpec& s, const simbody::PlanarMechanism& m,
                               const simbody::PlanarRun& r) {
  std::ostringstream csv;
  csv << "t_s";
  for (const model::PlanarJoint& j : s.joints) {
    if (j.kind != model::PlanarJointKind::weld) csv << ",q_" << j.name << ",u_" << j.name;
  }
  for (const model::PlanarJoint& j : s.joints) csv << ",Rx_" << j.name << ",Ry_" << j.name;
  for (const model::PlanarLoop& l : s.loops) csv << ",Rx_" << l.name << ",Ry_" << l.name;
  csv << ",drive_force,energy_J,drive_work_J,effort_work_J,damping_dissipation_J,friction_dissipation_J,"
         "structural_dissipation_J";
  for (size_t k = 0; k < m.beam_links().size(); ++k) {
    const std::string& name = s.links[m.beam_links()[k]].name;
    csv << ",defl_" << name << ",stress_" << name;
    for (const char* x : {"N", "Q", "M_a", "M_b"}) {
      for (Eigen::Index e = 1; e <= r.sections[k].N.cols(); ++e) csv << "," << x << "_" << name << "_" << e;
    }
  }
  csv << "\n";
  return csv.str();
}

std::string samples_csv(const model::PlanarMechanismSpec& s, const simbody::PlanarMechanism& m,
                        const simbody::PlanarRun& r) {
  std::ostringstream csv;
  csv.precision(17);
  csv << samples_csv_header(s, m, r);
  auto row = [&csv](const Eigen::MatrixXd& x, Eigen::Index i) {
    for (Eigen::Index k = 0; k < x.cols(); ++k) csv << "," << x(i, k);
  };
  auto pairs = [&csv](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, Eigen::Index i) {
    for (Eigen::Index k = 0; k < x.cols(); ++k) csv << "," << x(i, k) << "," << y(i, k);
  };
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    csv << r.t(i);
    for (size_t k = 0; k < s.joints.size(); ++k) {
      if (s.joints[k].kind == model::PlanarJointKind::weld) continue;
      csv << "," << r.q(i, static_cast<Eigen::Index>(k)) << "," << r.u(i, static_cast<Eigen::Index>(k));
    }
    pairs(r.reaction_x, r.reaction_y, i);
    pairs(r.loop_reaction_x, r.loop_reaction_y, i);
    csv << "," << r.drive_force(i) << "," << r.energy(i);
    row(r.ledger, i);
    for (size_t k = 0; k < r.sections.size(); ++k) {
      const simbody::PlanarRun::BeamSamples& b = r.sections[k];
      csv << "," << r.deflection(i, static_cast<Eigen::Index>(k)) << "," << b.stress(i);
      for (const Eigen::MatrixXd* x : {&b.N, &b.Q, &b.M_a, &b.M_b}) row(*x, i);
    }
    csv << "\n";
  }
  return csv.str();
}

// The --start file's state, or the assembled one.
SimTK::State start_state(const MechanismRequest& q, const simbody::PlanarMechanism& m) {
  if (!q.has_start) return m.assembled_state();
  try {
    return m.state_from(q.start);
  } catch (const model::InputError& e) {
    throw naming_file(q.start_file, e);
  }
}

// The run q asks for, a progress bar on a terminal over a steady state's
// periods; a numerical failure is one line.
simbody::PlanarRun run_or_fail(const MechanismRequest& q, const simbody::PlanarMechanism& m,
                               const SimTK::State& start) {
  try {
    if (!q.steady) return simbody::run_planar_mechanism(m, q.run, start);
    simbody::PlanarSteadyOptions so = q.steady_options;
    Progress progress(so.periods > 0 ? so.periods : so.max_periods, "periods");
    so.on_period = [&progress](int done, int most) { progress.set(done, most); };
    simbody::PlanarRun r = simbody::run_planar_steady(m, q.run, so, start);
    progress.finish();
    return r;
  } catch (const model::InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw NumericalFailure(std::string("mechanism: ") + e.what());
  }
}

void run_mechanism(const MechanismOptions& o) {
  const MechanismRequest q = parse_mechanism(o);
  const simbody::PlanarMechanism m(q.spec);
  const SimTK::State start = start_state(q, m);
  const simbody::PlanarRun r = run_or_fail(q, m, start);
  if (!o.out.empty()) write_file_atomic(o.out, samples_csv(q.spec, m, r));
  if (!o.save_state.empty())
    write_file_atomic(o.save_state, model::format_mechanism_state(m.state_record(r.final_state)));
  if (o.json) {
    write_json(q, m, r);
  } else {
    write_text(q, m, r);
    if (!o.out.empty()) std::cout << "wrote " << o.out << "\n";
    if (!o.save_state.empty()) std::cout << "wrote " << o.save_state << "\n";
  }
  for (const simbody::LimitCrossing& c : r.crossings) std::cerr << "flexcrank: warning: " << crossing_text(c) << "\n";
  const simbody::PlanarSteadyOptions& so = q.steady_options;
  if (q.steady && so.periods > 0) {
    warn_if_short_of_steady(r.steady.periods, r.steady.by_angle ? "turn" : "period", r.steady.error_estimate,
                            so.tolerance);
  }
  if (q.steady && !steady_stable(r.steady)) {
    std::cerr << "flexcrank: warning: the steady state is unstable (monodromy multiplier "
              << r.steady.monodromy_multiplier << " >= 1): a small disturbance grows\n";
  }
}

}  // namespace

void register_mechanism(CLI::App& app) {
  auto o = std::make_shared<MechanismOptions>();
  CLI::App* c = app.add_subcommand(
      "mechanism",
      "any planar mechanism (rigid and flexible links) from its model file (docs/mechanism_file.md), in Simbody");
  c->add_option("MODEL", o->model, "model file (URDF with flexcrank's extensions)")->required();
  c->add_option(
      "--periods", o->periods,
      "periods: turns of the drive (a motor's sampled in its angle), or of the effort tables by time (default "
      "1); with --steady exactly this many, the last reported with its steady-state error estimate");
  c->add_option("--t-end", o->t_end, "run to this time [s] instead (any mechanism)");
  c->add_flag("--steady", o->steady,
              "run period after period to the periodic steady state and report its last period (a turn of the "
              "drive, a motor's periodic in its angle, or the effort tables' period)");
  c->add_flag("--shooting", o->shooting,
              "with --steady: Newton on the state's periodicity (a monodromy by differences, one period per "
              "coordinate and speed, then corrections) instead of period after period");
  c->add_option("--tolerance", o->tolerance, "with --steady: the steady-state error estimate to reach (default 1e-6)");
  c->add_option("--max-periods", o->max_periods, "with --steady: give up after this many periods (default 500)");
  c->add_option("--samples", o->samples,
                "samples after t = 0, or per period with --steady (default 360 a turn or period, or 1000)");
  c->add_option("--elements", o->elements, "elements of every flexible link (1..1000; default the file's)");
  c->add_option("--element", o->element, "element of every flexible link: 3-node or 2-node (default the file's)");
  c->add_option("--damping", o->damping,
                "ALPHA,BETA: every flexible link's Rayleigh alpha [1/s] and beta [s] (default the file's)");
  c->add_option("--gravity", o->gravity, "on|off (default: the model file's <gravity>; on: 9.80665 along -y)");
  c->add_option("--accuracy", o->accuracy,
                "the integrator's relative accuracy (default 1e-10; not the fixed-step methods')");
  c->add_option("--integrator", o->integrator,
                "integrator (default rk-merson, or cpodes with a flexible link): " + simbody::integrator_names(", ") +
                    ", " + simbody::kGeneralizedAlpha + " (fixed steps, second order, reused Newton matrix) or " +
                    simbody::kRadau +
                    " (fixed steps, Radau IIA of fifth order, a Newton matrix per step of the period)");
  c->add_option("--steps", o->steps,
                "generalized-alpha and radau: steps per period (a motor's turn at its start speed, the drive's turn "
                "or the tables' period, else the run; default 800 and 200; rounded up to a whole number per sample)");
  c->add_option("--rho-inf", o->rho_inf,
                "generalized-alpha: spectral radius at high frequency, [0, 1] (default 0.8; 1: no numerical damping)");
  c->add_option("--max-cpu", o->max_cpu, "CPU-time cap [s] (default 600)");
  c->add_option("--out", o->out,
                "CSV of every sample: t, each joint's q, speed and reaction, drive force, energy and its ledger");
  c->add_option("--start", o->start,
                "start from this state file (docs/mechanism_file.md, \"State files\"; default: the assembled pose at "
                "t = 0); --t-end is then an end time after the file's t, --periods and --steady count from it");
  c->add_option("--save-state", o->save_state, "write the final state as a state file (for --start)");
  c->add_flag("--json", o->json, "machine-readable JSON on stdout");
  c->callback([o] { run_mechanism(*o); });
}

}  // namespace flexcrank::cli
