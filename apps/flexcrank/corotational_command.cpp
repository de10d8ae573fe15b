// flexcrank corotational: the slider-crank on the corotational beam, with
// the model file's motor drive, piston load and gravity; outputs over the
// last crank revolution.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "errors.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/corotational_start.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "json_writer.h"
#include "options.h"
#include "output_files.h"
#include "parallel.h"
#include "svg_chart.h"

namespace flexcrank::cli {
namespace {

const char* kSchemaCorotational = "flexcrank.corotational/5";

// Energy-balance residual, relative to the gross work, above which an
// answer is flagged outside the model (its integration is not to be
// trusted).
constexpr double kEnergyTolerance = 1e-6;

struct CorotationalOptions {
  std::string periods, max_periods, tolerance, accuracy, samples, gravity, out, chart, max_cpu, element, steady;
  std::string integrator, steps, rho_inf;  // the time integrator
  std::string t_end, start, save_state;    // a transient instead of revolutions
};

// Its beam is node bodies, never reduced, its masses come with its element:
// the command line does not offer the reduction and mass options (a model
// file's are noted as ignored).
model::MechanismSpec corotational_spec(const CommonOptions& common, const CorotationalOptions& options) {
  model::MechanismSpec spec = load_with_overrides(common, true);
  if (spec.bc != fe::BoundaryCondition::slider) {
    throw model::InputError(common.model +
                            ": the corotational mechanism has the slider end only (got boundary pinned)");
  }
  for (const auto& [name, text] :
       {std::pair<const char*, const std::string&>{"--modes", common.modes}, {"--quasi-static", common.quasi_static}}) {
    if (!text.empty()) {
      throw model::InputError(std::string("option ") + name +
                              ": the corotational beam is not reduced (its node bodies carry every dof), got " + text);
    }
  }
  if (!common.mass.empty()) {
    throw model::InputError(
        "option --mass: the corotational beam's masses come with its element (--element 2-node|3-node), got " +
        common.mass);
  }
  if (!options.gravity.empty()) spec.gravity = parse_on_off("--gravity", options.gravity);
  return spec;
}

double peak_stress_degrees(const simbody::RevolutionSummary& sum) {
  return std::fmod(sum.peak_stress_theta, 2 * M_PI) * 180 / M_PI;
}

// CPodes with its --accuracy, or a fixed-step method with its steps a
// revolution and spectral radius; each refuses the other's options.
simbody::CorotationalIntegration integration_options(const CorotationalOptions& options) {
  simbody::CorotationalIntegration in;
  if (options.integrator == simbody::kGeneralizedAlpha) {
    in.method = simbody::CorotationalIntegrator::generalized_alpha;
  } else if (options.integrator == simbody::kRadau) {
    in.method = simbody::CorotationalIntegrator::radau;
  } else if (!options.integrator.empty() && options.integrator != "cpodes") {
    throw model::InputError("option --integrator: expected cpodes, generalized-alpha or radau, got " +
                            options.integrator);
  }
  parse_fixed_step_options(simbody::to_string(in.method), options.accuracy, options.steps, options.rho_inf,
                           in.steps_per_period, in.rho_infinity);
  return in;
}

// Until the steady-state error estimate meets the tolerance, or a count.
simbody::CorotationalRunOptions run_options(const CorotationalOptions& options) {
  if (!options.periods.empty() && (!options.tolerance.empty() || !options.max_periods.empty())) {
    throw model::InputError("options --periods and --tolerance/--max-periods conflict: give a count or a tolerance");
  }
  simbody::CorotationalRunOptions o;
  if (options.steady == "shooting") {
    o.steady = simbody::CorotationalSteady::shooting;
    if (!options.periods.empty()) {
      throw model::InputError("option --periods: not with --steady shooting (Newton runs to the tolerance), got " +
                              options.periods);
    }
  } else if (!options.steady.empty() && options.steady != "revolutions") {
    throw model::InputError("option --steady: expected revolutions or shooting, got " + options.steady);
  }
  o.periods = options.periods.empty() ? 0 : parse_int_in("--periods", options.periods, 1, 100000, 1);
  o.max_periods = parse_int_in("--max-periods", options.max_periods, 2, 100000, 500);
  o.samples = parse_int_in("--samples", options.samples, 16, 100000, 200);
  if (!options.tolerance.empty()) o.tolerance = parse_positive("--tolerance", options.tolerance, 0.1);
  if (!options.accuracy.empty()) o.accuracy = parse_positive("--accuracy", options.accuracy, 0.1);
  o.integration = integration_options(options);
  o.max_cpu_s = parse_limit("--max-cpu", options.max_cpu, 600, 1e6);
  refuse_directory("--out", options.out);
  refuse_directory("--chart", options.chart);
  return o;
}

// A failed run as one line (exit status 3).
template <class Run>
void require_ok(const Run& run) {
  if (run.status == simbody::CorotationalRun::Status::ok) return;
  const bool cpu = run.status == simbody::CorotationalRun::Status::cpu_limit;
  throw NumericalFailure("corotational: " + run.message + (cpu ? " (raise it with --max-cpu)" : ""));
}

// What makes an answer outside the model: its peak strain above the
// model's strain_limit, its energy balance off by more than
// kEnergyTolerance of the gross work. Empty: valid.
std::string validity(const model::MechanismSpec& spec, const simbody::CorotationalIntegration& in, double peak_strain,
                     double residual, double gross) {
  const char* finer = simbody::is_fixed_step(in.method) ? "more --steps" : "lower --accuracy";
  std::ostringstream why;
  why.precision(3);
  if (peak_strain > spec.strain_limit) {
    why << "peak strain " << peak_strain << " > strain_limit " << spec.strain_limit
        << " (the linear material law's small-strain bound)";
  }
  if (!(residual <= kEnergyTolerance * gross)) {
    why << (why.tellp() > 0 ? "; " : "") << "energy balance off by " << residual / gross << " of the gross work (> "
        << kEnergyTolerance << ": " << finer << ")";
  }
  return why.str();
}

void warn_invalid(const std::string& why) {
  if (!why.empty()) std::cerr << "flexcrank: warning: outside the model: " << why << "\n";
}

// N, Q, M_a, M_b per sub-element (the rod's nodes from A: 2-node elements
// have one sub-element each, 3-node elements two).
std::string corotational_csv(const std::vector<simbody::SliderCrankSample>& samples) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "t_s,theta_rad,omega_rad_s,crank_torque_Nm,R_Ax_N,R_Ay_N,R_Bx_N,R_By_N,guide_normal_N,slider_x_m,"
         "midspan_deflection_m,peak_stress_Pa,rod_angle_rad,D_B_m,midspan_v_rigid_m";
  const size_t subs = samples.front().resultants.size(), nodes = samples.front().node_displacement.size();
  for (const char* q : {"u", "v"}) {
    for (size_t i = 0; i < nodes; ++i) csv << "," << q << "_" << i << "_m";
  }
  for (const char* q : {"N", "Q", "M_a", "M_b"}) {
    for (size_t e = 1; e <= subs; ++e) csv << "," << q << "_" << e;
  }
  csv << "\n";
  for (const auto& x : samples) {
    csv << x.t << "," << x.theta << "," << x.omega << "," << x.crank_torque << "," << x.reaction_A[0] << ","
        << x.reaction_A[1] << "," << x.reaction_B[0] << "," << x.reaction_B[1] << "," << x.normal_force << ","
        << x.slider_x << "," << x.midspan_deflection << "," << x.peak_stress << "," << x.rod_angle << "," << x.D_B
        << "," << x.midspan_deflection_rigid;
    for (int q = 0; q < 2; ++q) {
      for (const SimTK::Vec2& d : x.node_displacement) csv << "," << d[q];
    }
    for (int q = 0; q < 4; ++q) {
      for (const auto& r : x.resultants) csv << "," << (q == 0 ? r.N : q == 1 ? r.Q : q == 2 ? r.M_a : r.M_b);
    }
    csv << "\n";
  }
  return csv.str();
}

chart::Panel angle_panel(const std::string& title, const std::string& ylabel) {
  chart::Panel p;
  p.title = title;
  p.xlabel = "crank angle [deg]";
  p.ylabel = ylabel;
  p.logx = p.logy = false;
  return p;
}

// N, Q and M along the rod at one instant.
chart::Panel rod_panel(const simbody::SliderCrankSample& x, double L) {
  chart::Panel rod = angle_panel("along the rod at the peak stress", "");
  rod.xlabel = "s [m]";
  rod.series = {{"N / 100 [N]", {}, {}}, {"Q [N]", {}, {}}, {"M x 10 [N m]", {}, {}}};
  const double l = L / static_cast<double>(x.resultants.size());
  for (size_t e = 0; e < x.resultants.size(); ++e) {
    const auto& r = x.resultants[e];
    for (int end = 0; end < 2; ++end) {
      const double sx = (static_cast<double>(e) + end) * l;
      rod.series[0].x.push_back(sx);
      rod.series[0].y.push_back(r.N / 100);
      rod.series[1].x.push_back(sx);
      rod.series[1].y.push_back(r.Q);
      rod.series[2].x.push_back(sx);
      rod.series[2].y.push_back(10 * (end == 0 ? -r.M_a : r.M_b));  // the moment in the rod: continuous at nodes
    }
  }
  return rod;
}

// Over the last revolution against the crank angle; along the rod at the
// instant of the peak stress.
std::string corotational_chart(const model::MechanismSpec& spec, const simbody::PlanarSliderCrank& m,
                               const simbody::CorotationalRun& run, const simbody::RevolutionSummary& sum) {
  chart::Panel speed = angle_panel("crank speed", "rad/s"), torque = angle_panel("crank torque", "N m"),
               forces = angle_panel("pin reactions and guide force", "N");
  speed.series.push_back({"omega", {}, {}});
  torque.series.push_back({spec.motor.torque_driven ? "motor" : "prescribed motion", {}, {}});
  forces.series = {{"|R_A|", {}, {}}, {"|R_B|", {}, {}}, {"guide N", {}, {}}};
  const double turn = run.last_revolution.front().theta;  // 2 pi k: the reported revolution starts there
  const simbody::SliderCrankSample* at_peak = &run.last_revolution.front();
  for (const auto& x : run.last_revolution) {
    const double deg = (x.theta - turn) * 180 / M_PI;
    speed.series[0].x.push_back(deg);
    speed.series[0].y.push_back(x.omega);
    torque.series[0].x.push_back(deg);
    torque.series[0].y.push_back(x.crank_torque);
    const double v[3] = {x.reaction_A.norm(), x.reaction_B.norm(), x.normal_force};
    for (int k = 0; k < 3; ++k) {
      forces.series[static_cast<size_t>(k)].x.push_back(deg);
      forces.series[static_cast<size_t>(k)].y.push_back(v[k]);
    }
    if (x.peak_stress >= at_peak->peak_stress) at_peak = &x;
  }
  const chart::Panel rod = rod_panel(*at_peak, spec.L);
  std::ostringstream title, foot;
  title.precision(4);
  title << "Corotational slider-crank (" << spec.elements << " " << fe::element_name(m.rod().element_kind())
        << " elements, " << (spec.motor.torque_driven ? "motor + flywheel" : "prescribed speed") << "): last of "
        << run.revolutions << " revolutions";
  foot.precision(4);
  foot << "mean speed " << run.mean_speed << " rad/s, fluctuation " << (sum.speed_max - sum.speed_min) / run.mean_speed
       << "; peak stress " << sum.peak_stress / 1e6 << " MPa at " << peak_stress_degrees(sum) << " deg (sub-element "
       << sum.peak_stress_element << "); energy balance " << run.energy_balance_residual << " J of " << run.gross_work
       << " J; steady-state error estimate " << run.steady_error_estimate << " (" << simbody::to_string(run.method)
       << ")";
  return chart::svg_chart(title.str(), {speed, torque, forces, rod}, 2, foot.str());
}

// The rod's shape over the samples: the midspan deflection from the chord
// and in the rigid rod frame, the slider displacement D_B.
void add_shape_outputs(Json& j, const simbody::RevolutionSummary& sum) {
  j["midspan_deflection"] = Json{{"min_m", sum.deflection_min},
                                 {"max_m", sum.deflection_max},
                                 {"swing_m", sum.deflection_max - sum.deflection_min}};
  j["midspan_deflection_rigid_frame"] = Json{{"min_m", sum.deflection_rigid_min},
                                             {"max_m", sum.deflection_rigid_max},
                                             {"swing_m", sum.deflection_rigid_max - sum.deflection_rigid_min}};
  j["D_B"] = Json{{"min_m", sum.D_B_min}, {"max_m", sum.D_B_max}};
}

// The rod as it runs: the element, where its masses sit, its node bodies.
// Its stiffening by the axial force is geometric (the chord rotation), so
// the model's mass_model and geometric_stiffness say what runs here.
Json rod_json(const model::MechanismSpec& spec, const simbody::CorotationalBeam& rod) {
  Json j = model_json(spec);
  j["strain_limit"] = spec.strain_limit;
  j["mass_model"] = fe::mass_representation(rod.element_kind());
  j["geometric_stiffness"] = true;
  j["element"] = fe::element_name(rod.element_kind());
  j["node_bodies"] = rod.nodes();
  return j;
}

// What every corotational JSON opens with: schema, the rod as it runs, the drive.
Json corotational_json_head(const model::MechanismSpec& spec, const simbody::PlanarSliderCrank& m) {
  Json j;
  j["schema"] = kSchemaCorotational;
  j["model"] = rod_json(spec, m.rod());
  j["drive"] = spec.motor.torque_driven ? "motor" : "prescribed";
  return j;
}

// Finite numbers as they are; Inf and NaN (an estimate not yet known) as null.
Json number_or_null(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

// The integrator's totals, and per integrated revolution (a transient: per
// revolution of the crank angle it covered, when it covered one).
Json stats_json(const simbody::IntegratorStats& st, const simbody::CorotationalIntegration& in, double accuracy,
                double revolutions) {
  const bool alpha = in.method == simbody::CorotationalIntegrator::generalized_alpha;
  const bool fixed = simbody::is_fixed_step(in.method);
  auto count = [fixed](long n) { return fixed ? Json(n) : Json(nullptr); };
  auto known = [](long n) { return n >= 0 ? Json(n) : Json(nullptr); };  // both integrators count Jacobians
  Json j{{"method", simbody::to_string(in.method)},
         {"accuracy", fixed ? Json(nullptr) : Json(accuracy)},
         {"steps_per_revolution", fixed ? Json(in.steps_per_period) : Json(nullptr)},
         {"rho_infinity", alpha ? Json(in.rho_infinity) : Json(nullptr)},
         {"jacobians", known(st.jacobians)},
         {"factorizations", count(st.factorizations)},
         {"halved_steps", count(st.halvings)},
         {"steps", st.steps},
         {"attempts", st.attempts},
         {"realizations", st.realizations},
         {"error_test_failures", st.error_test_failures},
         {"convergence_test_failures", st.convergence_failures},
         {"corrector_iterations", st.iterations},
         {"projections", st.projections},
         {"warnings_captured", st.warnings}};
  if (revolutions > 0) {
    auto per = [revolutions](long n) { return static_cast<double>(n) / revolutions; };
    j["per_revolution"] = Json{{"steps", per(st.steps)},
                               {"rejected_steps", per(st.attempts - st.steps)},
                               {"realizations", per(st.realizations)},
                               {"error_test_failures", per(st.error_test_failures)},
                               {"convergence_test_failures", per(st.convergence_failures)},
                               {"corrector_iterations", per(st.iterations)},
                               {"jacobians", st.jacobians >= 0 ? Json(per(st.jacobians)) : Json(nullptr)}};
  } else {
    j["per_revolution"] = nullptr;
  }
  return j;
}

// The validity flags: peak strain, energy balance, why not valid.
void add_validity(Json& j, double peak_strain, double residual, double gross, const std::string& why) {
  j["peak_strain"] = peak_strain;
  j["energy_balance_residual_J"] = residual;
  j["gross_work_J"] = gross;
  j["energy_balance_relative"] = number_or_null(residual / gross);
  j["valid"] = why.empty();
  if (!why.empty()) j["outside_model"] = why;
}

Json steady_json(const simbody::CorotationalRun& run, const simbody::CorotationalRunOptions& o) {
  return Json{{"method", simbody::to_string(run.method)},
              {"revolutions_integrated", run.revolutions},
              {"newton_iterations", run.newton_iterations},
              {"difference", number_or_null(run.difference)},
              {"floquet_multiplier", number_or_null(run.floquet_multiplier)},
              {"multiplier_source", run.multiplier_source},
              {"steady_error_estimate", number_or_null(run.steady_error_estimate)},
              {"tolerance", o.periods > 0 ? Json(nullptr) : Json(o.tolerance)},
              {"samples_per_revolution", o.samples}};
}

void write_corotational_json(const model::MechanismSpec& spec, const simbody::PlanarSliderCrank& m,
                             const simbody::CorotationalRun& run, const simbody::RevolutionSummary& sum,
                             const simbody::CorotationalRunOptions& o) {
  Json j = corotational_json_head(spec, m);
  j["revolutions"] = run.revolutions;
  j["steady"] = steady_json(run, o);
  j["cpu_s"] = run.cpu_s;
  j["integrator"] = stats_json(run.stats, o.integration, o.accuracy, run.revolutions);
  j["mean_speed_rad_s"] = run.mean_speed;
  j["speed_min_rad_s"] = sum.speed_min;
  j["speed_max_rad_s"] = sum.speed_max;
  j["speed_fluctuation"] = (sum.speed_max - sum.speed_min) / run.mean_speed;
  j["crank_torque"] = Json{{"mean_Nm", sum.torque_mean}, {"peak_abs_Nm", sum.torque_peak}};
  j["reaction_A_max_N"] = sum.reaction_A_max;
  j["reaction_B_max_N"] = sum.reaction_B_max;
  j["guide_normal_max_N"] = sum.guide_normal_max;
  j["axial_force_max_N"] = sum.axial_max;
  j["shear_force_max_N"] = sum.shear_max;
  j["bending_moment_max_Nm"] = sum.moment_max;
  add_shape_outputs(j, sum);
  j["peak_stress_Pa"] = sum.peak_stress;
  j["peak_stress_element"] = sum.peak_stress_element;
  j["peak_stress_theta_deg"] = peak_stress_degrees(sum);
  add_validity(j, sum.peak_strain, run.energy_balance_residual, run.gross_work,
               validity(spec, o.integration, sum.peak_strain, run.energy_balance_residual, run.gross_work));
  const std::string ignored = join(model::ignored_by_corotational(spec), "; ");
  if (!ignored.empty()) j["ignored"] = ignored;
  std::cout << j.dump(2) << "\n";
}

// How the steady state was reached, one line.
std::string steady_line(const simbody::CorotationalRun& run) {
  std::ostringstream o;
  o.precision(3);
  o << "  steady state (" << simbody::to_string(run.method) << "): estimated error ";
  if (std::isfinite(run.steady_error_estimate)) {
    o << run.steady_error_estimate;
  } else {
    o << "unknown (too few revolutions)";
  }
  if (std::isfinite(run.floquet_multiplier)) {
    o << ", largest multiplier " << run.floquet_multiplier << " (" << run.multiplier_source << ")";
  }
  if (run.method == simbody::CorotationalSteady::shooting) o << ", " << run.newton_iterations << " Newton steps";
  return o.str() + "\n";
}

void write_corotational_text(const model::MechanismSpec& spec, const simbody::PlanarSliderCrank& m,
                             const simbody::CorotationalRun& run, const simbody::RevolutionSummary& sum) {
  const double mean = run.mean_speed;
  const simbody::CorotationalBeam& rod = m.rod();
  std::cout << "Corotational slider-crank, " << spec.elements << " " << fe::element_name(rod.element_kind())
            << " elements (" << fe::mass_representation(rod.element_kind()) << " masses, " << rod.nodes()
            << " node bodies), " << (spec.motor.torque_driven ? "motor-driven" : "prescribed speed")
            << (spec.gravity ? ", gravity" : "") << (spec.piston.gas_force.empty() ? "" : ", gas force")
            << (spec.piston.friction > 0 ? ", friction" : "") << ": " << run.revolutions << " revolutions, "
            << run.cpu_s << " s CPU\n";
  std::cout << std::setprecision(6) << "  crank speed: mean " << mean << " rad/s, " << sum.speed_min << " .. "
            << sum.speed_max << " (fluctuation " << (sum.speed_max - sum.speed_min) / mean << ")\n"
            << "  crank torque: mean " << sum.torque_mean << " N m, peak " << sum.torque_peak << " N m\n"
            << "  pin reactions: |R_A| <= " << sum.reaction_A_max << " N, |R_B| <= " << sum.reaction_B_max
            << " N; guide normal force <= " << sum.guide_normal_max << " N\n"
            << "  along the rod: |N| <= " << sum.axial_max << " N, |Q| <= " << sum.shear_max
            << " N, |M| <= " << sum.moment_max << " N m\n"
            << "  midspan deflection from the chord AB: " << sum.deflection_min << " .. " << sum.deflection_max
            << " m (swing " << sum.deflection_max - sum.deflection_min << " m)\n"
            << "  peak stress " << sum.peak_stress / 1e6 << " MPa (|N|/A + |M| c/I, sub-element "
            << sum.peak_stress_element << ", theta " << peak_stress_degrees(sum) << " deg)\n"
            << "  energy balance: " << run.energy_balance_residual << " J of " << run.gross_work
            << " J gross work over the last revolution\n"
            << "  peak strain " << sum.peak_strain << " (strain_limit " << spec.strain_limit << ")\n"
            << steady_line(run);
  const std::string ignored = join(model::ignored_by_corotational(spec), "; ");
  if (!ignored.empty()) std::cout << "  note: ignored " << ignored << "\n";
}

// --t-end: a transient from the state file (--start) or the rigid start,
// every sample written; --save-state keeps where it ended.
struct Transient {
  simbody::TransientOptions options;
  std::string from;  // what it starts from, for the text
};

Transient transient_options(const CorotationalOptions& options, const model::MechanismSpec& spec) {
  for (const auto& [name, text] : {std::pair<const char*, const std::string&>{"--periods", options.periods},
                                   {"--tolerance", options.tolerance},
                                   {"--max-periods", options.max_periods}}) {
    if (!text.empty())
      throw model::InputError(std::string("options --t-end and ") + name +
                              " conflict: a transient runs to its end time");
  }
  Transient t;
  t.options.t_end = parse_positive("--t-end", options.t_end, 1e6);
  const int samples = parse_int_in("--samples", options.samples, 16, 100000, 200);
  t.options.dt = 2 * M_PI / spec.Omega / samples;
  if (!options.accuracy.empty()) t.options.accuracy = parse_positive("--accuracy", options.accuracy, 0.1);
  t.options.integration = integration_options(options);
  t.options.max_cpu_s = parse_limit("--max-cpu", options.max_cpu, 600, 1e6);
  refuse_directory("--out", options.out);
  refuse_directory("--save-state", options.save_state);
  if (!options.chart.empty())
    throw model::InputError("option --chart: not with --t-end (a transient has no revolution to chart)");
  t.from = options.start.empty() ? "the rigid start" : options.start;
  return t;
}

SimTK::State transient_start(const simbody::PlanarSliderCrank& m, const std::string& file) {
  if (file.empty()) return m.initial_state();
  return from_input_file(
      "--start", file, [&](const std::string& text) { return simbody::state_from(m, model::parse_start(text, file)); });
}

void write_transient_json(const model::MechanismSpec& spec, const simbody::PlanarSliderCrank& m,
                          const simbody::TransientRun& run, const Transient& t) {
  const simbody::RevolutionSummary sum = simbody::summarize_revolution(run.history);
  Json j = corotational_json_head(spec, m);
  j["transient"] = Json{{"from", t.from},
                        {"t_start_s", run.history.front().t},
                        {"t_end_s", run.history.back().t},
                        {"samples", run.history.size()}};
  j["cpu_s"] = run.cpu_s;
  j["speed_min_rad_s"] = sum.speed_min;
  j["speed_max_rad_s"] = sum.speed_max;
  add_shape_outputs(j, sum);
  j["peak_stress_Pa"] = sum.peak_stress;
  const double turned = std::abs(run.history.back().theta - run.history.front().theta) / (2 * M_PI);
  j["integrator"] = stats_json(run.stats, t.options.integration, t.options.accuracy, turned >= 1 ? turned : 0.0);
  add_validity(j, sum.peak_strain, run.energy_balance_residual, run.gross_work,
               validity(spec, t.options.integration, sum.peak_strain, run.energy_balance_residual, run.gross_work));
  std::cout << j.dump(2) << "\n";
}

void run_transient(const CommonOptions& common, const CorotationalOptions& options, const model::MechanismSpec& spec,
                   const simbody::PlanarSliderCrank& m) {
  const Transient t = transient_options(options, spec);
  const simbody::TransientRun run = simbody::run_transient(m, transient_start(m, options.start), t.options);
  require_ok(run);
  if (!options.out.empty()) write_file_atomic(options.out, corotational_csv(run.history));
  {
    const simbody::RevolutionSummary sum = simbody::summarize_revolution(run.history);
    warn_invalid(validity(spec, t.options.integration, sum.peak_strain, run.energy_balance_residual, run.gross_work));
  }
  if (!options.save_state.empty()) {
    write_file_atomic(options.save_state, model::format_start(simbody::start_of(m, run.final_state)));
  }
  if (common.json) return write_transient_json(spec, m, run, t);
  const simbody::RevolutionSummary sum = simbody::summarize_revolution(run.history);
  std::cout << "Corotational slider-crank, transient from " << t.from << ": t = " << run.history.front().t << " .. "
            << run.history.back().t << " s, " << run.history.size() << " samples, " << run.cpu_s << " s CPU\n"
            << std::setprecision(6) << "  midspan deflection from the chord AB: " << sum.deflection_min << " .. "
            << sum.deflection_max << " m; peak stress " << sum.peak_stress / 1e6 << " MPa\n"
            << "  energy balance: " << run.energy_balance_residual << " J of " << run.gross_work << " J gross work\n";
  if (!options.out.empty()) std::cout << "wrote " << options.out << "\n";
  if (!options.save_state.empty()) std::cout << "wrote " << options.save_state << "\n";
}

void run_corotational(const CommonOptions& common, const CorotationalOptions& options) {
  const model::MechanismSpec spec = corotational_spec(common, options);
  const bool two_node = parse_element(options.element) == fe::CorotationalElementKind::two_node_lumped;
  if (options.t_end.empty() && (!options.start.empty() || !options.save_state.empty())) {
    throw model::InputError(std::string("option ") + (options.start.empty() ? "--save-state" : "--start") +
                            ": needs --t-end (a transient)");
  }
  if (!options.t_end.empty()) {
    const simbody::PlanarSliderCrank m(model::planar_slider_crank(spec, "slider_crank", two_node));
    return run_transient(common, options, spec, m);
  }
  simbody::CorotationalRunOptions ro = run_options(options);
  const simbody::PlanarSliderCrank m(model::planar_slider_crank(spec, "slider_crank", two_node));
  Progress progress(ro.periods > 0 ? ro.periods : ro.max_periods, "revolutions");
  ro.on_revolution = [&progress](int done, int most) { progress.set(done, most); };
  const simbody::CorotationalRun run = simbody::run_corotational(m, ro);
  progress.finish();
  require_ok(run);
  const simbody::RevolutionSummary sum = simbody::summarize_revolution(run.last_revolution);
  if (!options.out.empty()) write_file_atomic(options.out, corotational_csv(run.last_revolution));
  if (!options.chart.empty()) write_file_atomic(options.chart, corotational_chart(spec, m, run, sum));
  warn_invalid(validity(spec, ro.integration, sum.peak_strain, run.energy_balance_residual, run.gross_work));
  if (ro.periods > 0) warn_if_short_of_steady(run.revolutions, "revolution", run.steady_error_estimate, ro.tolerance);
  if (common.json) {
    write_corotational_json(spec, m, run, sum, ro);
    return;
  }
  write_corotational_text(spec, m, run, sum);
  if (!options.out.empty()) std::cout << "wrote " << options.out << "\n";
  if (!options.chart.empty()) std::cout << "wrote " << options.chart << "\n";
}

}  // namespace

void register_corotational(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<CorotationalOptions>();
  CLI::App* c = app.add_subcommand(
      "corotational",
      "the slider-crank on the corotational beam: motor drive, piston load, gravity; reactions, stresses");
  add_common_options(c, *common, false, CommonSet::corotational);
  c->add_option("--steady", options->steady,
                "revolutions (default: revolution after revolution) or shooting (Newton on periodicity, for light "
                "damping)");
  c->add_option("--tolerance", options->tolerance, "steady-state error estimate to reach (default 1e-6)");
  c->add_option("--max-periods", options->max_periods, "give up after this many revolutions (default 500)");
  c->add_option("--periods", options->periods,
                "exactly this many revolutions instead of a tolerance (the estimate is reported)");
  c->add_option("--element", options->element,
                "rod element: 3-node (Gauss-Lobatto node masses, 2N+1 node bodies; default) or 2-node (lumped "
                "masses, N+1)");
  c->add_option("--t-end", options->t_end,
                "a transient instead of revolutions: run to this time [s], every sample to --out");
  c->add_option("--start", options->start, "with --t-end: start from this state file (docs/model.md; default: rigid)");
  c->add_option("--save-state", options->save_state, "with --t-end: write the final state as a state file");
  c->add_option(
      "--accuracy", options->accuracy,
      "CPodes accuracy (default 1e-10: its noise in the steady state stays 50 times below the default tolerance)");
  c->add_option("--integrator", options->integrator,
                "cpodes (default: BDF, error-controlled by --accuracy), generalized-alpha (fixed steps, second "
                "order, reused Newton matrix) or radau (fixed steps, Radau IIA of fifth order, a Newton matrix per "
                "step of the revolution)");
  c->add_option("--steps", options->steps,
                "generalized-alpha and radau: steps per revolution (default 800 and 200; rounded up to a whole "
                "number per sample)");
  c->add_option("--rho-inf", options->rho_inf,
                "generalized-alpha: spectral radius at high frequency, [0, 1] (default 0.8; 1: no numerical damping)");
  c->add_option("--samples", options->samples,
                "samples per revolution, at crank angles 2 pi j / S (default 200; transient: per revolution at the "
                "initial speed)");
  c->add_option("--gravity", options->gravity, "on|off (default: the model file's <gravity>)");
  c->add_option("--max-cpu", options->max_cpu, "CPU-time cap [s] (default 600)");
  c->add_option(
      "--out", options->out,
      "CSV of the last revolution: t, theta, speed, torque, reactions, midspan deflection, N/Q/M per sub-element");
  c->add_option("--chart", options->chart,
                "SVG: speed, torque, reactions over the last revolution; N, Q, M along the rod");
  c->callback([common, options] { run_corotational(*common, *options); });
}

}  // namespace flexcrank::cli
