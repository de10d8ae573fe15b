// flexcrank sweep: the steady state over crank speed, per crank ratio and
// end condition: a CSV per case and charts in the form of the seed paper's
// Figures 4-6.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "errors.h"
#include "json_writer.h"
#include "options.h"
#include "output_files.h"
#include "parallel.h"
#include "svg_chart.h"
#include "target_error_options.h"

namespace flexcrank::cli {
namespace {

const char* kSchemaSweep = "flexcrank.sweep/3";

struct SweepOptions {
  std::string omega_min, omega_max, points, lambdas, bcs, out;
};

struct SweepRequest {
  model::MechanismSpec base;
  hb::SteadyStateOptions steady;
  hb::TargetChoice target;
  double tolerance = 0;  // > 0: --target-error was given
  SpeedGrid grid;
  std::vector<double> lambdas;
  std::vector<fe::BoundaryCondition> bcs;
  std::string out;
};

// What the CSV and the charts need of a swept point (a whole SteadyState
// is ~30 times larger: memory and page faults, not arithmetic, were a fifth
// of a point's cost).
struct SweptPoint {
  double Omega = 0;
  Eigen::VectorXd amplitude;  // the dofs', then the derived outputs'
  double max_slope = 0;
  bool has_floquet = false, stable = true;
  double max_multiplier = 0;
};

SweptPoint compact(const hb::SteadyState& s) {
  SweptPoint p;
  p.Omega = s.Omega;
  p.amplitude = hb::amplitudes(s.hb.solution, s.derived);
  p.max_slope = s.max_slope;
  p.has_floquet = s.has_floquet;
  if (s.has_floquet) {
    p.stable = s.floquet.stable;
    p.max_multiplier = s.floquet.max_multiplier;
  }
  return p;
}

struct SweepCase {
  fe::BoundaryCondition bc;
  double lambda;
  std::vector<SweptPoint> points;
  std::vector<std::string> dofs, derived;
};

// File-name tag of a crank ratio: 12 significant digits, so the model
// file's r / L = 0.0508 / 0.254 = 0.19999999999999998 is "0.2".
std::string lambda_tag(double l) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", l);
  return buf;
}

// Refuses up front a sweep whose memory or CPU estimate exceeds its limits.
void check_sweep_cost(const HbOptions& options, const SweepRequest& q) {
  double cpu = 0;
  for (double l : q.lambdas) {
    model::MechanismSpec probe = q.base;
    probe.r = l * probe.L;
    for (fe::BoundaryCondition bc : q.bcs) {
      probe.bc = bc;
      check_memory(options, probe, q.steady);
      const int H = q.steady.harmonics > 0 ? q.steady.harmonics : hb::default_harmonics(l);
      cpu += q.grid.points * hb::estimate_cpu_seconds(model::equation_size(probe), probe.modes == 0, H,
                                                      q.steady.kinematics, q.steady.stability);
    }
  }
  check_cpu_estimate(options.max_cpu,
                     "options --elements " + std::to_string(q.base.elements) + " --points " +
                         std::to_string(q.grid.points) + " (" + std::to_string(q.lambdas.size() * q.bcs.size()) +
                         " curves)",
                     cpu);
}

SweepRequest parse_sweep(const CommonOptions& common, const HbOptions& options, const SweepOptions& sweep) {
  refuse_single_omega(common, "sweep");
  SweepRequest q;
  q.base = load_with_overrides(common);
  q.steady = steady_options(options, q.base);
  q.grid = parse_speed_grid(sweep.omega_min, sweep.omega_max, sweep.points, 100000);
  q.lambdas = parse_lambdas(sweep.lambdas, q.base);
  if (sweep.bcs.empty()) {
    q.bcs.push_back(q.base.bc);
  } else {
    for (const std::string& t : split_list(sweep.bcs)) q.bcs.push_back(parse_bc("--bc", t));
  }
  if (!options.target_error.empty()) {
    // One model for the whole sweep (the charts share its nodes), meeting
    // the target at the lowest, middle and highest speed of every case.
    const double w0 = q.grid.lowest, w1 = q.grid.highest;
    q.tolerance = parse_target_error(options.target_error);
    q.target = apply_target_error(q.tolerance, hb_choices_given(common, options), q.base, q.steady.kinematics,
                                  {w0, std::sqrt(w0 * w1), w1}, q.lambdas, q.bcs);
    q.steady.harmonics = q.target.harmonics;
  }
  check_sweep_cost(options, q);
  q.out = sweep.out;
  ensure_output_dir("--out", q.out);
  return q;
}

// Everything before anything is written: a failure leaves no output.
std::vector<SweepCase> compute_sweep(const SweepRequest& q) {
  std::vector<SweepCase> cases;
  const std::vector<double>& omegas = q.grid.omegas;
  Progress progress(static_cast<long>(q.grid.points) * static_cast<long>(q.lambdas.size() * q.bcs.size()));
  for (fe::BoundaryCondition bc : q.bcs) {
    for (double l : q.lambdas) {
      model::MechanismSpec spec = q.base;
      spec.bc = bc;
      spec.r = l * spec.L;
      const mechanism::PeriodicModel m = model::make_periodic_model(spec);
      const hb::HarmonicBalance solver(m, q.steady.kinematics, hb::resolved_harmonics(m, q.steady));
      SweepCase c{bc, l, std::vector<SweptPoint>(omegas.size()), m.dofs().names, {}};
      parallel_for(q.grid.points, [&](int i) {
        const hb::SteadyState p = hb::solve_steady_state(solver, omegas[static_cast<size_t>(i)], q.steady);
        require_ok(p);
        if (i == 0) c.derived = p.derived.names;
        c.points[static_cast<size_t>(i)] = compact(p);
        progress.step();
      });
      cases.push_back(std::move(c));
    }
  }
  return cases;
}

// The shortest text that reads back as the same double (std::to_chars):
// exact like 17 significant digits, shorter, and several times faster than
// an ostream (the CSV row was 6% of a sweep point).
void append_number(std::string& out, double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string sweep_csv(const SweepCase& c) {
  std::string csv = "omega_rad_s";
  for (const std::string& d : c.dofs) csv += ",A_" + d;
  for (const std::string& d : c.derived) csv += ",A_" + d;
  csv += ",max_slope_rad,floquet_max_multiplier,stable\n";
  // At most 25 characters a number: no reallocation while the rows go in.
  const size_t columns = c.dofs.size() + c.derived.size() + 4;
  csv.reserve(csv.size() + c.points.size() * columns * 25);
  for (const SweptPoint& s : c.points) {
    append_number(csv, s.Omega);
    for (Eigen::Index i = 0; i < s.amplitude.size(); ++i) append_number(csv += ",", s.amplitude(i));
    append_number(csv += ",", s.max_slope);
    if (s.has_floquet) {
      append_number(csv += ",", s.max_multiplier);
      csv += s.stable ? ",true" : ",false";
    }
    csv += s.has_floquet ? "\n" : ",,\n";
  }
  return csv;
}

// How many swept points are unstable, and how many have a slope outside
// D_B_total's range.
struct PointCounts {
  long unstable = 0, steep = 0;
};

PointCounts count_points(const std::vector<SweepCase>& cases) {
  PointCounts n;
  for (const SweepCase& c : cases) {
    for (const SweptPoint& s : c.points) {
      n.unstable += s.has_floquet && !s.stable ? 1 : 0;
      n.steep += s.max_slope > hb::kMaxSlopeForSecondOrder ? 1 : 0;
    }
  }
  return n;
}

// One chart in the form of the seed's Figures 4-6: amplitude against speed
// for psi_A, u, v, psi at the mid node, u_B, psi_B, a curve per case.
std::string sweep_chart(const SweepRequest& q, const std::vector<const SweepCase*>& group, const std::string& title,
                        bool label_by_bc) {
  const int n_nodes = q.base.elements + 1, mid = q.base.elements / 2 + 1;
  const int K = q.grid.points;
  const double half_cell = std::pow(q.grid.highest / q.grid.lowest, 0.5 / (K - 1));  // shading around a point
  struct Quantity {
    std::string dof, title;
  };
  const std::vector<Quantity> quantities = {{"psi_1", "psi_A [rad]"},
                                            {"u_" + std::to_string(mid), "u, mid node " + std::to_string(mid) + " [m]"},
                                            {"v_" + std::to_string(mid), "v, mid node [m]"},
                                            {"psi_" + std::to_string(mid), "psi, mid node [rad]"},
                                            {"u_" + std::to_string(n_nodes), "u_B [m]"},
                                            {"psi_" + std::to_string(n_nodes), "psi_B [rad]"}};
  std::vector<chart::Panel> panels;
  for (const Quantity& qt : quantities) {
    chart::Panel p;
    p.title = qt.title;
    p.xlabel = "crank speed Omega [rad/s]";
    p.ylabel = "amplitude A_p";
    for (const SweepCase* c : group) {
      int col = -1;
      for (size_t i = 0; i < c->dofs.size(); ++i) {
        if (c->dofs[i] == qt.dof) col = static_cast<int>(i);
      }
      if (col < 0) continue;  // e.g. u_B under the pinned condition (zero)
      chart::Series s;
      s.label = label_by_bc ? fe::to_string(c->bc) : "lambda " + lambda_tag(c->lambda);
      for (const SweptPoint& pt : c->points) {
        s.x.push_back(pt.Omega);
        s.y.push_back(pt.amplitude(col));
        if (pt.has_floquet && !pt.stable) p.shaded.push_back({pt.Omega / half_cell, pt.Omega * half_cell});
      }
      p.series.push_back(std::move(s));
    }
    panels.push_back(std::move(p));
  }
  std::ostringstream foot;
  foot << q.base.source << ": " << q.base.elements << " elements, " << fe::to_string(q.base.mass)
       << " mass, damping alpha=" << q.base.rayleigh_alpha << " 1/s beta=" << q.base.rayleigh_beta << " s, "
       << mechanism::to_string(q.steady.kinematics) << " kinematics, geometric stiffness "
       << (q.base.geometric_stiffness ? "on" : "off") << "; grey: unstable (Floquet) for at least one curve";
  return chart::svg_chart(title, panels, 3, foot.str());
}

// The CSVs, then the charts: by end condition, and slider against pinned
// per crank ratio when both ends were swept.
std::vector<std::string> write_sweep(const SweepRequest& q, const std::vector<SweepCase>& cases) {
  std::vector<std::string> written;
  for (const SweepCase& c : cases) {
    const std::string path = q.out + "/sweep_" + fe::to_string(c.bc) + "_lambda_" + lambda_tag(c.lambda) + ".csv";
    write_file_atomic(path, sweep_csv(c));
    written.push_back(path);
  }
  auto chart = [&](const std::vector<const SweepCase*>& group, const std::string& title, const std::string& path,
                   bool label_by_bc) {
    write_file_atomic(path, sweep_chart(q, group, title, label_by_bc));
    written.push_back(path);
  };
  for (fe::BoundaryCondition bc : q.bcs) {
    std::vector<const SweepCase*> g;
    for (const SweepCase& c : cases) {
      if (c.bc == bc) g.push_back(&c);
    }
    chart(g, std::string("Amplitudes, ") + fe::to_string(bc) + " end (cf. Fung & Chen 1997 Fig. 4)",
          q.out + "/sweep_" + fe::to_string(bc) + ".svg", false);
  }
  if (q.bcs.size() > 1) {
    for (double l : q.lambdas) {
      std::vector<const SweepCase*> g;
      for (const SweepCase& c : cases) {
        if (c.lambda == l) g.push_back(&c);
      }
      chart(g, "Slider against pinned end, lambda = " + lambda_tag(l) + " (cf. Fung & Chen 1997 Figs. 5-6)",
            q.out + "/sweep_lambda_" + lambda_tag(l) + ".svg", true);
    }
  }
  return written;
}

void report_sweep(const CommonOptions& common, const SweepRequest& q, const std::vector<std::string>& written,
                  const PointCounts& counts) {
  if (counts.unstable > 0) {
    std::cerr << "flexcrank: warning: " << counts.unstable
              << " swept points have an unstable steady state (stable = false in the CSV, shaded in the charts)\n";
  }
  if (counts.steep > 0) {
    std::cerr << "flexcrank: warning: at " << counts.steep << " swept points the rod's slope is above "
              << hb::kMaxSlopeForSecondOrder
              << " rad (max_slope_rad in the CSV): D_B_total and the linear strains lose accuracy there\n";
  }
  if (common.json) {
    Json j;
    j["schema"] = kSchemaSweep;
    j["model"] = model_json(q.base);
    if (q.tolerance > 0) j["target_error"] = target_json(q.tolerance, q.target);
    j["files"] = written;
    j["unstable_points"] = counts.unstable;
    j["steep_points"] = counts.steep;
    std::cout << j.dump(2) << "\n";
  } else {
    if (q.tolerance > 0) print_target(std::cout, q.tolerance, q.target, true);
    for (const std::string& f : written) std::cout << "wrote " << f << "\n";
  }
}

void run_sweep(const CommonOptions& common, const HbOptions& options, const SweepOptions& sweep) {
  const SweepRequest q = parse_sweep(common, options, sweep);
  const std::vector<SweepCase> cases = compute_sweep(q);
  const std::vector<std::string> written = write_sweep(q, cases);
  report_sweep(common, q, written, count_points(cases));
}

}  // namespace

void register_sweep(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<HbOptions>();
  auto sweep = std::make_shared<SweepOptions>();
  CLI::App* c = app.add_subcommand("sweep", "frequency sweep: CSV per case and charts (seed's Figs. 4-6)");
  add_common_options(c, *common, true);
  add_hb_options(c, *options);
  c->add_option("--target-error", options->target_error,
                "choose the cheapest elements, harmonics and modes for this error over the sweep (see README)");
  c->add_option("--omega-min", sweep->omega_min, "lowest crank speed [rad/s]")->required();
  c->add_option("--omega-max", sweep->omega_max, "highest crank speed [rad/s]")->required();
  c->add_option("--points", sweep->points, "log-spaced points per case (2..100000)")->required();
  c->add_option("--lambda", sweep->lambdas, "comma-separated crank/rod ratios (default: the model's)");
  c->add_option("--bc", sweep->bcs, "comma-separated end conditions slider,pinned (default: the model's)");
  c->add_option("--out", sweep->out, "output directory (created if missing)")->required();
  c->callback([common, options, sweep] { run_sweep(*common, *options, *sweep); });
}

}  // namespace flexcrank::cli
