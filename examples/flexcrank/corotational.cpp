// flexcrank corotational: the slider-crank on the corotational beam (issue 6),
// with the model file's motor drive, piston load and gravity; outputs over
// the last crank revolution.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <sys/stat.h>

#include "commands.h"
#include "flexcrank/simbody/corotational_slider_crank.h"
#include "svg_chart.h"

namespace flexcrank::cli {
namespace {

const char* kSchemaCorotational = "flexcrank.corotational/1";

struct CorotationalCliOptions {
  std::string periods, max_periods, tolerance, accuracy, samples, gravity, out, chart, max_cpu;
};

void run_corotational(const CommonOptions& co, const CorotationalCliOptions& w) {
  model::MechanismSpec spec = load_with_overrides(co, true);
  if (spec.bc != fe::BoundaryCondition::slider) {
    throw model::InputError(co.model + ": the corotational mechanism has the slider end only (got boundary pinned)");
  }
  // Its beam is node bodies, never reduced: reduction options on the
  // command line are refused; a model file's are noted as ignored.
  if (!co.modes.empty() && spec.modes > 0) {
    throw model::InputError(
        "option --modes: the corotational beam is not reduced (its node bodies carry every dof), got " + co.modes);
  }
  if (!co.quasi_static.empty() && spec.quasi_static_above > 0) {
    throw model::InputError(
        "option --quasi-static: the corotational beam is not reduced (its node bodies carry every "
        "dof), got " +
        co.quasi_static);
  }
  if (!w.gravity.empty()) spec.gravity = parse_on_off("--gravity", w.gravity);
  if (!w.periods.empty() && (!w.tolerance.empty() || !w.max_periods.empty())) {
    throw model::InputError("options --periods and --tolerance/--max-periods conflict: give a count or a tolerance");
  }
  auto positive_int = [](const std::string& name, const std::string& text, int lo, int hi, int fallback) {
    if (text.empty()) return fallback;
    const int v = parse_int(name, text);
    if (v < lo || v > hi) {
      throw model::InputError("option " + name + ": expected an integer in " + std::to_string(lo) + ".." +
                              std::to_string(hi) + ", got " + text);
    }
    return v;
  };
  // Prescribed crank: the default damping settles within a period, so 3;
  // torque-driven: until the revolution's mean speed settles.
  const bool fixed = !w.periods.empty() || !spec.motor.on;
  const int periods = positive_int("--periods", w.periods, 2, 100000, 3);
  const int max_periods = positive_int("--max-periods", w.max_periods, 2, 100000, 500);
  const int samples = positive_int("--samples", w.samples, 16, 100000, 200);
  const double tolerance = w.tolerance.empty() ? 1e-6 : parse_double("--tolerance", w.tolerance);
  const double accuracy = w.accuracy.empty() ? 1e-8 : parse_double("--accuracy", w.accuracy);
  if (!(tolerance > 0 && tolerance <= 0.1))
    throw model::InputError("option --tolerance: expected a number in (0, 0.1], got " + w.tolerance);
  if (!(accuracy > 0 && accuracy <= 0.1))
    throw model::InputError("option --accuracy: expected a number in (0, 0.1], got " + w.accuracy);
  const double max_cpu = parse_limit("--max-cpu", w.max_cpu, 600, 1e6);
  for (const auto& [name, path] : {std::pair<const char*, const std::string&>{"--out", w.out}, {"--chart", w.chart}}) {
    struct stat st {};
    if (!path.empty() && ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
      throw model::InputError(std::string("option ") + name + ": '" + path + "' is a directory, expected a file path");
    }
  }

  const fe::BeamSection section = model::make_section(spec);
  const simbody::CorotationalSliderCrank m(section, simbody::corotational_options(spec));
  const SimTK::MultibodySystem& sys = m.system();
  SimTK::CPodesIntegrator integ(sys, SimTK::CPodes::BDF, SimTK::CPodes::Newton);
  integ.setAccuracy(accuracy);
  integ.setConstraintTolerance(1e-4 * accuracy);
  integ.setInternalStepLimit(1000000);
  SimTK::TimeStepper ts(sys, integ);
  const SimTK::State s0 = m.initial_state();
  const double E0 = m.mechanical_energy(s0);
  ts.initialize(s0);

  // Step in fixed time increments (a revolution at the initial speed over
  // `samples`); a revolution ends where the crank angle passes 2 pi k.
  const double dt = 2 * M_PI / spec.Omega / samples;
  const double c0 = cpu_now();
  std::vector<simbody::CorotationalSliderCrank::Sample> current, last;
  double last_mean = NAN, mean = NAN, start_t = 0, balance = 0, gross = 0, prev_t = 0, prev_theta = 0;
  int revolution = 0;
  bool converged = false;
  for (long step = 1;; ++step) {
    if (cpu_now() - c0 > max_cpu) {
      throw NumericalFailure("corotational: CPU limit " + model::format_number(max_cpu) + " s reached after " +
                             std::to_string(revolution) + " revolutions (raise it with --max-cpu)");
    }
    ts.stepTo(step * dt);
    SimTK::State s = integ.getState();
    sys.realize(s, SimTK::Stage::Acceleration);
    const simbody::CorotationalSliderCrank::Sample x = m.sample(s);
    if (!std::isfinite(x.omega) || !std::isfinite(x.peak_stress) || !std::isfinite(x.crank_torque)) {
      throw NumericalFailure("corotational: NaN or Inf in the state at t = " + model::format_number(s.getTime()) +
                             " s");
    }
    if (x.omega <= 0) {
      throw NumericalFailure("corotational: the crank stalled (speed " + model::format_number(x.omega) +
                             " rad/s at t = " + model::format_number(s.getTime()) +
                             " s): the motor cannot drive this load");
    }
    const simbody::CorotationalSliderCrank::Work wk = m.work(s);
    gross = std::max(gross, std::abs(wk.drive) + std::abs(wk.gas) + std::abs(wk.friction) + wk.dissipation);
    balance =
        std::max(balance, std::abs(m.mechanical_energy(s) - E0 - (wk.drive + wk.gas + wk.friction - wk.dissipation)));
    const int k = static_cast<int>(std::floor(x.theta / (2 * M_PI)));
    if (k > revolution) {
      // Revolution `revolution` ended between the last two samples: where
      // theta passed 2 pi k (linear interpolation, error O(dt^2)).
      const double t_end = prev_t + (2 * M_PI * k - prev_theta) / (x.theta - prev_theta) * (s.getTime() - prev_t);
      last_mean = mean;
      mean = 2 * M_PI / (t_end - start_t);
      start_t = t_end;
      last = std::move(current);
      current.clear();
      revolution = k;
      if (fixed ? revolution >= periods : (revolution >= 2 && std::abs(mean - last_mean) <= tolerance * mean)) {
        converged = true;
        break;
      }
      if (!fixed && revolution >= max_periods) break;
    }
    current.push_back(x);
    prev_t = s.getTime();
    prev_theta = x.theta;
  }
  if (!converged) {
    throw NumericalFailure("corotational: the mean crank speed did not settle in " + std::to_string(max_periods) +
                           " revolutions (last change " + model::format_number(std::abs(mean - last_mean) / mean) +
                           " > tolerance " + model::format_number(tolerance) + ")");
  }
  const double cpu = cpu_now() - c0;

  // Over the last revolution.
  double w_min = INFINITY, w_max = 0, tq_mean = 0, tq_peak = 0, RA = 0, RB = 0, Nguide = 0, peak = 0, peak_theta = 0;
  int peak_element = 0;
  double Nmax = 0, Qmax = 0, Mmax = 0;
  for (const auto& x : last) {
    w_min = std::min(w_min, x.omega);
    w_max = std::max(w_max, x.omega);
    tq_mean += x.crank_torque / last.size();
    tq_peak = std::max(tq_peak, std::abs(x.crank_torque));
    RA = std::max(RA, x.reaction_A.norm());
    RB = std::max(RB, x.reaction_B.norm());
    Nguide = std::max(Nguide, std::abs(x.normal_force));
    for (size_t e = 0; e < x.resultants.size(); ++e) {
      const auto& r = x.resultants[e];
      Nmax = std::max(Nmax, std::abs(r.N));
      Qmax = std::max(Qmax, std::abs(r.Q));
      Mmax = std::max({Mmax, std::abs(r.M_a), std::abs(r.M_b)});
    }
    if (x.peak_stress > peak) {
      peak = x.peak_stress;
      peak_theta = x.theta;
      peak_element = x.peak_element;
    }
  }
  const double theta_deg = std::fmod(peak_theta, 2 * M_PI) * 180 / M_PI;

  if (!w.out.empty()) {
    std::ostringstream csv;
    csv.precision(17);
    csv << "t_s,theta_rad,omega_rad_s,crank_torque_Nm,R_Ax_N,R_Ay_N,R_Bx_N,R_By_N,guide_normal_N,slider_x_m,peak_"
           "stress_Pa";
    const int n = spec.elements;
    for (const char* q : {"N", "Q", "M_a", "M_b"}) {
      for (int e = 1; e <= n; ++e) csv << "," << q << "_" << e;
    }
    csv << "\n";
    for (const auto& x : last) {
      csv << x.t << "," << x.theta << "," << x.omega << "," << x.crank_torque << "," << x.reaction_A[0] << ","
          << x.reaction_A[1] << "," << x.reaction_B[0] << "," << x.reaction_B[1] << "," << x.normal_force << ","
          << x.slider_x << "," << x.peak_stress;
      for (int q = 0; q < 4; ++q) {
        for (const auto& r : x.resultants) csv << "," << (q == 0 ? r.N : q == 1 ? r.Q : q == 2 ? r.M_a : r.M_b);
      }
      csv << "\n";
    }
    write_file_atomic(w.out, csv.str());
  }
  if (!w.chart.empty()) {
    // Over the last revolution against the crank angle; along the rod at
    // the instant of the peak stress.
    auto panel = [](const std::string& title, const std::string& ylabel) {
      Panel p;
      p.title = title;
      p.xlabel = "crank angle [deg]";
      p.ylabel = ylabel;
      p.logx = p.logy = false;
      return p;
    };
    Panel speed = panel("crank speed", "rad/s"), torque = panel("crank torque", "N m"),
          forces = panel("pin reactions and guide force", "N"), rod = panel("along the rod at the peak stress", "");
    speed.series.push_back({"omega", {}, {}});
    torque.series.push_back({spec.motor.on ? "motor" : "prescribed motion", {}, {}});
    forces.series = {{"|R_A|", {}, {}}, {"|R_B|", {}, {}}, {"guide N", {}, {}}};
    const double turn = 2 * M_PI * (revolution - 1);
    const simbody::CorotationalSliderCrank::Sample* at_peak = &last.front();
    for (const auto& x : last) {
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
    rod.xlabel = "s [m]";
    rod.series = {{"N / 100 [N]", {}, {}}, {"Q [N]", {}, {}}, {"M x 10 [N m]", {}, {}}};
    const double l = spec.L / spec.elements;
    for (size_t e = 0; e < at_peak->resultants.size(); ++e) {
      const auto& r = at_peak->resultants[e];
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
    std::ostringstream title, foot;
    title.precision(4);
    title << "Corotational slider-crank (" << spec.elements << " elements, "
          << (spec.motor.on ? "motor + flywheel" : "prescribed speed") << "): last of " << revolution << " revolutions";
    foot.precision(4);
    foot << "mean speed " << mean << " rad/s, fluctuation " << (w_max - w_min) / mean << "; peak stress " << peak / 1e6
         << " MPa at " << theta_deg << " deg (element " << peak_element << "); energy balance " << balance << " J of "
         << gross << " J";
    write_file_atomic(w.chart, svg_chart(title.str(), {speed, torque, forces, rod}, 2, foot.str()));
  }
  std::string ignored =
      spec.alpha > 0 ? "rayleigh_alpha (the corotational beam damps its deformation rates: beta only)" : "";
  if (spec.modes > 0) {
    ignored += std::string(ignored.empty() ? "" : "; ") +
               "modes and quasi_static_above (the corotational beam is not reduced)";
  }
  if (co.json) {
    Json j;
    j["schema"] = kSchemaCorotational;
    j["model"] = model_json(spec);
    j["drive"] = spec.motor.on ? "motor" : "prescribed";
    j["revolutions"] = revolution;
    j["cpu_s"] = cpu;
    j["mean_speed_rad_s"] = mean;
    j["speed_min_rad_s"] = w_min;
    j["speed_max_rad_s"] = w_max;
    j["speed_fluctuation"] = (w_max - w_min) / mean;
    j["crank_torque"] = Json{{"mean_Nm", tq_mean}, {"peak_abs_Nm", tq_peak}};
    j["reaction_A_max_N"] = RA;
    j["reaction_B_max_N"] = RB;
    j["guide_normal_max_N"] = Nguide;
    j["axial_force_max_N"] = Nmax;
    j["shear_force_max_N"] = Qmax;
    j["bending_moment_max_Nm"] = Mmax;
    j["peak_stress_Pa"] = peak;
    j["peak_stress_element"] = peak_element;
    j["peak_stress_theta_deg"] = theta_deg;
    j["energy_balance_residual_J"] = balance;
    j["gross_work_J"] = gross;
    if (!ignored.empty()) j["ignored"] = ignored;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "Corotational slider-crank, " << spec.elements << " elements, "
            << (spec.motor.on ? "motor-driven" : "prescribed speed") << (spec.gravity ? ", gravity" : "")
            << (spec.piston.gas_force.empty() ? "" : ", gas force") << (spec.piston.friction > 0 ? ", friction" : "")
            << ": " << revolution << " revolutions, " << cpu << " s CPU\n";
  std::cout << std::setprecision(6) << "  crank speed: mean " << mean << " rad/s, " << w_min << " .. " << w_max
            << " (fluctuation " << (w_max - w_min) / mean << ")\n"
            << "  crank torque: mean " << tq_mean << " N m, peak " << tq_peak << " N m\n"
            << "  pin reactions: |R_A| <= " << RA << " N, |R_B| <= " << RB << " N; guide normal force <= " << Nguide
            << " N\n"
            << "  along the rod: |N| <= " << Nmax << " N, |Q| <= " << Qmax << " N, |M| <= " << Mmax << " N m\n"
            << "  peak stress " << peak / 1e6 << " MPa (|N|/A + |M| c/I, element " << peak_element << ", theta "
            << theta_deg << " deg)\n"
            << "  energy balance over the run: " << balance << " J of " << gross << " J gross work\n";
  if (!ignored.empty()) std::cout << "  note: ignored " << ignored << "\n";
  if (!w.out.empty()) std::cout << "wrote " << w.out << "\n";
  if (!w.chart.empty()) std::cout << "wrote " << w.chart << "\n";
}

}  // namespace

void register_corotational(CLI::App& app) {
  auto o = std::make_shared<CommonOptions>();
  auto w = std::make_shared<CorotationalCliOptions>();
  CLI::App* c = app.add_subcommand(
      "corotational",
      "the slider-crank on the corotational beam: motor drive, piston load, gravity; reactions, stresses");
  add_common(c, *o, false);
  c->add_option("--periods", w->periods,
                "revolutions to run (default 3 prescribed; motor: until the mean speed settles)");
  c->add_option("--tolerance", w->tolerance,
                "motor drive: relative change of the revolution's mean speed (default 1e-6)");
  c->add_option("--max-periods", w->max_periods, "motor drive: give up after this many revolutions (default 500)");
  c->add_option("--accuracy", w->accuracy, "CPodes accuracy (default 1e-8)");
  c->add_option("--samples", w->samples, "samples per revolution at the initial speed (default 200)");
  c->add_option("--gravity", w->gravity, "on|off (default: the model file's <gravity>)");
  c->add_option("--max-cpu", w->max_cpu, "CPU-time cap [s] (default 600)");
  c->add_option("--out", w->out, "CSV of the last revolution: t, theta, speed, torque, reactions, N/Q/M per element");
  c->add_option("--chart", w->chart, "SVG: speed, torque, reactions over the last revolution; N, Q, M along the rod");
  c->callback([o, w] { run_corotational(*o, *w); });
}

}  // namespace flexcrank::cli
