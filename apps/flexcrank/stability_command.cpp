// flexcrank stability: a Floquet stability map over crank speed and crank
// ratio for both ends, model and light damping, geometric stiffness off and
// on; sharded over machines with --shard K/N and merged by stability-merge.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "errors.h"
#include "flexcrank/hb/floquet.h"
#include "options.h"
#include "output_files.h"
#include "parallel.h"
#include "svg_chart.h"

namespace flexcrank::cli {
namespace {

// One CSV row of a stability map: the global index (its place in the full
// grid) and the row text, kept verbatim so that merged shards are
// byte-identical to an unsharded run.
struct MapRow {
  long index;
  std::string text;
};

const char* kMapHeader = "index,bc,damping,geometric_stiffness,lambda,omega_rad_s,floquet_max_multiplier,stable\n";

std::string shard_path(const std::string& dir, long k, long n) {
  return dir + "/stability.shard-" + std::to_string(k) + "-of-" + std::to_string(n) + ".csv";
}

// The map's panels from its rows: by variant (bc, damping, geometric
// stiffness), rows by lambda, columns by speed.
std::vector<chart::MapPanel> map_panels(const std::vector<MapRow>& rows) {
  std::vector<std::string> variants;
  std::vector<double> lambdas, omegas;
  struct Cell {
    std::string variant;
    double lambda, omega;
    bool unstable;
  };
  std::vector<Cell> cells;
  for (const MapRow& r : rows) {
    const std::vector<std::string> f = split_list(r.text);
    const std::string v = f[1] + ", " + f[2] + " damping, geometric stiffness " + f[3];
    if (std::find(variants.begin(), variants.end(), v) == variants.end()) variants.push_back(v);
    const double l = std::strtod(f[4].c_str(), nullptr), w = std::strtod(f[5].c_str(), nullptr);
    if (std::find(lambdas.begin(), lambdas.end(), l) == lambdas.end()) lambdas.push_back(l);
    if (std::find(omegas.begin(), omegas.end(), w) == omegas.end()) omegas.push_back(w);
    cells.push_back({v, l, w, f[7] == "false"});
  }
  std::sort(lambdas.begin(), lambdas.end());
  std::sort(omegas.begin(), omegas.end());
  std::vector<chart::MapPanel> panels;
  for (const std::string& v : variants) {
    chart::MapPanel p;
    p.title = v;
    p.xlabel = "crank speed Omega [rad/s]";
    p.ylabel = "lambda";
    p.x = omegas;
    for (double l : lambdas) p.rows.push_back(model::format_significant(l, 12));  // 0.2, not 0.19999999999999998
    p.unstable.assign(lambdas.size(), std::vector<bool>(omegas.size(), false));
    for (const Cell& c : cells) {
      if (c.variant != v) continue;
      const size_t r = static_cast<size_t>(std::find(lambdas.begin(), lambdas.end(), c.lambda) - lambdas.begin());
      const size_t i = static_cast<size_t>(std::find(omegas.begin(), omegas.end(), c.omega) - omegas.begin());
      p.unstable[r][i] = c.unstable;
    }
    panels.push_back(std::move(p));
  }
  return panels;
}

// stability.csv and stability.svg from the complete set of rows.
std::vector<std::string> write_stability_outputs(const std::string& dir, std::vector<MapRow> rows,
                                                 const std::string& footnote) {
  std::sort(rows.begin(), rows.end(), [](const MapRow& a, const MapRow& b) { return a.index < b.index; });
  std::string csv = kMapHeader;
  for (const MapRow& r : rows) csv += r.text + "\n";
  const std::string csv_path = dir + "/stability.csv", svg_path = dir + "/stability.svg";
  const std::string svg = chart::svg_map("Floquet stability of the periodic steady state (red: largest multiplier > 1)",
                                         map_panels(rows), 2, footnote);
  write_file_atomic(csv_path, csv);
  write_file_atomic(svg_path, svg);
  return {csv_path, svg_path};
}

struct StabilityOptions {
  std::string omega_min, omega_max, points, lambdas, out, shard, max_cpu;
};

// A map variant: end condition, damping (the model's or light), geometric
// stiffness.
struct Variant {
  fe::BoundaryCondition bc;
  bool light, geometric;
};

struct StabilityRequest {
  model::MechanismSpec base;
  SpeedGrid grid;
  std::vector<double> lambdas;
  long shard = 1, shards = 1;
  std::vector<Variant> variants;
  std::string out;
};

// --shard K/N: 1 <= K <= N <= 100000.
void parse_shard(const std::string& text, long& shard, long& shards) {
  if (text.empty()) return;
  const size_t slash = text.find('/');
  const std::string a = slash == std::string::npos ? "" : text.substr(0, slash);
  const std::string b = slash == std::string::npos ? "" : text.substr(slash + 1);
  char* e1 = nullptr;
  char* e2 = nullptr;
  shard = std::strtol(a.c_str(), &e1, 10);
  shards = std::strtol(b.c_str(), &e2, 10);
  if (a.empty() || b.empty() || *e1 || *e2 || shards < 1 || shards > 100000 || shard < 1 || shard > shards) {
    throw model::InputError("option --shard: expected K/N with 1 <= K <= N <= 100000, got '" + text + "'");
  }
}

StabilityRequest parse_stability(const CommonOptions& common, const StabilityOptions& options) {
  refuse_single_omega(common, "map");
  StabilityRequest q;
  q.base = load_with_overrides(common);
  q.grid = parse_speed_grid(options.omega_min, options.omega_max, options.points, 10000);
  q.lambdas = parse_lambdas(options.lambdas, q.base);
  parse_shard(options.shard, q.shard, q.shards);
  // 8 variants x lambdas x speeds, a Floquet analysis each (slider end: the
  // larger system), this shard's share.
  model::MechanismSpec probe = q.base;
  probe.bc = fe::BoundaryCondition::slider;
  const double points = std::ceil(8.0 * q.lambdas.size() * q.grid.points / q.shards);
  check_cpu_estimate(options.max_cpu,
                     "options --elements " + std::to_string(q.base.elements) + " --points " +
                         std::to_string(q.grid.points) + " --lambda (" + std::to_string(q.lambdas.size()) + " values)",
                     points * hb::estimate_cpu_seconds(model::equation_size(probe), probe.modes == 0, 0,
                                                       mechanism::Kinematics::linear, true));
  q.out = options.out;
  ensure_output_dir("--out", q.out);
  for (fe::BoundaryCondition bc : {fe::BoundaryCondition::slider, fe::BoundaryCondition::pinned}) {
    for (bool light : {false, true}) {
      for (bool g : {false, true}) q.variants.push_back({bc, light, g});
    }
  }
  return q;
}

// The model of grid cell group m = variant * lambdas + lambda.
mechanism::PeriodicModel map_model(const StabilityRequest& q, size_t m) {
  const size_t L = q.lambdas.size();
  const Variant& v = q.variants[m / L];
  model::MechanismSpec s = q.base;
  s.bc = v.bc;
  s.geometric_stiffness = v.geometric;
  if (v.light) {
    s.rayleigh_alpha = 0;
    s.rayleigh_beta = 1e-7;
  }
  s.r = q.lambdas[m % L] * s.L;
  return model::make_periodic_model(s);
}

// This shard's rows of the grid: variants x lambda x Omega, index =
// ((variant * lambdas) + lambda) * K + omega.
std::vector<MapRow> compute_map(const StabilityRequest& q, long& total) {
  const long L = static_cast<long>(q.lambdas.size()), K = q.grid.points;
  total = static_cast<long>(q.variants.size()) * L * K;
  std::vector<long> mine;
  for (long i = q.shard - 1; i < total; i += q.shards) mine.push_back(i);
  std::vector<MapRow> rows(mine.size());
  Progress progress(static_cast<long>(mine.size()));
  // One model per (variant, lambda), built once, shared by its points.
  std::vector<std::unique_ptr<mechanism::PeriodicModel>> models(static_cast<size_t>(q.variants.size() * L));
  for (long i : mine) {
    const size_t m = static_cast<size_t>(i / K);
    if (!models[m]) models[m] = std::make_unique<mechanism::PeriodicModel>(map_model(q, m));
  }
  parallel_for(static_cast<int>(mine.size()), [&](int j) {
    const long i = mine[static_cast<size_t>(j)];
    const size_t m = static_cast<size_t>(i / K);
    const Variant& v = q.variants[m / static_cast<size_t>(L)];
    const double omega = q.grid.omegas[static_cast<size_t>(i % K)];
    const mechanism::PeriodicModelAtSpeed sys(*models[m], omega, mechanism::Kinematics::exact);
    const hb::FloquetResult f = hb::floquet(sys.homogeneous(), hb::default_floquet_steps(*models[m], omega));
    if (!std::isfinite(f.max_multiplier)) {
      throw NumericalFailure("Floquet multipliers are NaN or Inf at Omega = " + model::format_number(omega) + " rad/s");
    }
    char buf[512];
    std::snprintf(buf, sizeof buf, "%ld,%s,%s,%s,%.17g,%.17g,%.17g,%s", i, fe::to_string(v.bc),
                  v.light ? "light" : "model", v.geometric ? "on" : "off", q.lambdas[m % static_cast<size_t>(L)], omega,
                  f.max_multiplier, f.stable ? "true" : "false");
    rows[static_cast<size_t>(j)] = {i, buf};
    progress.step();
  });
  return rows;
}

std::vector<std::string> write_map(const StabilityRequest& q, const std::vector<MapRow>& rows, long total) {
  std::ostringstream foot;
  foot << q.base.source << ": " << q.base.elements << " elements, " << fe::to_string(q.base.mass)
       << " mass, exact kinematics; model damping alpha=" << q.base.rayleigh_alpha << " beta=" << q.base.rayleigh_beta
       << ", light damping alpha=0 beta=1e-7";
  if (q.shards == 1) return write_stability_outputs(q.out, rows, foot.str());
  std::string csv = std::string("# flexcrank stability shard ") + std::to_string(q.shard) + "/" +
                    std::to_string(q.shards) + " of " + std::to_string(total) + " points; footnote: " + foot.str() +
                    "\n";
  for (const MapRow& r : rows) csv += r.text + "\n";
  const std::string path = shard_path(q.out, q.shard, q.shards);
  write_file_atomic(path, csv);
  return {path};
}

void run_stability(const CommonOptions& common, const StabilityOptions& options) {
  const StabilityRequest q = parse_stability(common, options);
  long total = 0;
  const std::vector<MapRow> rows = compute_map(q, total);
  const std::vector<std::string> written = write_map(q, rows, total);
  long unstable = 0;
  for (const MapRow& r : rows) unstable += r.text.size() > 6 && r.text.compare(r.text.size() - 6, 6, ",false") == 0;
  if (unstable > 0) {
    std::cerr << "flexcrank: warning: " << unstable << " map points have an unstable steady state (stable = false)\n";
  }
  for (const std::string& f : written) std::cout << "wrote " << f << "\n";
}

// Reads one shard: its rows appended to `rows`; its footnote and map size.
void read_shard(const std::string& path, std::vector<MapRow>& rows, std::string& footnote, long& total) {
  std::ifstream in(path);
  if (!in) throw model::InputError("stability-merge: missing shard " + path);
  std::string line;
  std::getline(in, line);
  const size_t of = line.find(" of "), pts = line.find(" points; footnote: ");
  if (line.rfind("# flexcrank stability shard ", 0) != 0 || of == std::string::npos || pts == std::string::npos) {
    throw model::InputError("stability-merge: " + path + ": not a flexcrank stability shard");
  }
  const long t = std::strtol(line.c_str() + of + 4, nullptr, 10);
  if (total >= 0 && t != total) throw model::InputError("stability-merge: " + path + ": shards of different maps");
  total = t;
  footnote = line.substr(pts + 19);
  while (std::getline(in, line)) {
    if (!line.empty()) rows.push_back({std::strtol(line.c_str(), nullptr, 10), line});
  }
}

void run_stability_merge(const std::string& dir, long shards) {
  std::vector<MapRow> rows;
  std::string footnote;
  long total = -1;
  for (long k = 1; k <= shards; ++k) read_shard(shard_path(dir, k, shards), rows, footnote, total);
  std::sort(rows.begin(), rows.end(), [](const MapRow& a, const MapRow& b) { return a.index < b.index; });
  for (long i = 0; i < static_cast<long>(rows.size()); ++i) {
    if (rows[static_cast<size_t>(i)].index != i) {
      throw model::InputError("stability-merge: point " + std::to_string(i) + " is missing or duplicated");
    }
  }
  if (static_cast<long>(rows.size()) != total) {
    throw model::InputError("stability-merge: expected " + std::to_string(total) + " points, got " +
                            std::to_string(rows.size()));
  }
  for (const std::string& f : write_stability_outputs(dir, rows, footnote)) std::cout << "wrote " << f << "\n";
}

}  // namespace

void register_stability(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<StabilityOptions>();
  CLI::App* c = app.add_subcommand("stability",
                                   "Floquet stability map over crank speed and lambda: both ends, model and light "
                                   "damping, geometric stiffness off and on");
  add_common_options(c, *common, true);
  c->add_option("--omega-min", options->omega_min, "lowest crank speed [rad/s]")->required();
  c->add_option("--omega-max", options->omega_max, "highest crank speed [rad/s]")->required();
  c->add_option("--points", options->points, "log-spaced crank speeds (2..10000)")->required();
  c->add_option("--lambda", options->lambdas, "comma-separated crank/rod ratios (default: the model's)");
  c->add_option("--shard", options->shard, "K/N: compute every N-th point from the K-th; merge with stability-merge");
  c->add_option("--max-cpu", options->max_cpu, "refuse up front above this CPU estimate [s] (default 86400)");
  c->add_option("--out", options->out, "output directory")->required();
  c->callback([common, options] { run_stability(*common, *options); });
  auto dir = std::make_shared<std::string>();
  auto shards = std::make_shared<std::string>();
  CLI::App* m = app.add_subcommand("stability-merge", "merge the N shards of a stability map in DIR");
  m->add_option("DIR", *dir, "directory holding stability.shard-K-of-N.csv")->required();
  m->add_option("--shards", *shards, "N")->required();
  m->callback([dir, shards] { run_stability_merge(*dir, parse_int_in("--shards", *shards, 1, 100000)); });
}

}  // namespace flexcrank::cli
