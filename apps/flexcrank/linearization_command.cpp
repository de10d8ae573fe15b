// flexcrank linearization: the seed's `linear` model's error against
// `exact` over the crank ratio.
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "errors.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "options.h"
#include "output_files.h"
#include "svg_chart.h"

namespace flexcrank::cli {
namespace {

struct LinearizationOptions {
  std::string out, lambda_max, points;
};

struct Curve {
  std::string csv;
  chart::Series error{"linear vs exact (per-harmonic, all dofs)", {}, {}}, slope{"lambda (slope 1)", {}, {}};
  double first_ratio = 0;  // error / lambda at the smallest lambda
};

// Log-spaced lambda from lmax / 100 to lmax; the per-harmonic error of
// linear against exact (as workprecision), and the amplitude ratio of psi_1.
Curve compute_linearization(const model::MechanismSpec& base, double lmax, int K) {
  Curve c;
  std::ostringstream csv;
  csv.precision(8);
  csv << "lambda,error,psi_1_linear_over_exact,error_over_lambda\n";
  for (int i = 0; i < K; ++i) {
    model::MechanismSpec s = base;
    const double l = lmax * std::pow(100.0, double(i) / (K - 1) - 1.0);
    s.r = l * s.L;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const int H = hb::default_harmonics(l);
    const hb::PeriodicSolution ex = solve_or_fail(m, mechanism::Kinematics::exact, H, s.Omega, "linearization");
    const hb::PeriodicSolution li = solve_or_fail(m, mechanism::Kinematics::linear, H, s.Omega, "linearization");
    const double e = hb::harmonic_error(li, ex);
    const int j = ex.find("psi_1");
    csv << l << "," << e << "," << li.amplitude()(j) / ex.amplitude()(j) << "," << e / l << "\n";
    c.error.x.push_back(l);
    c.error.y.push_back(e);
    if (i == 0) c.first_ratio = e / l;
    c.slope.x.push_back(l);
    c.slope.y.push_back(c.first_ratio * l);
  }
  c.csv = csv.str();
  return c;
}

void run_linearization(const CommonOptions& common, const LinearizationOptions& options) {
  const model::MechanismSpec base = load_with_overrides(common);
  double lmax = 0.5;
  if (!options.lambda_max.empty()) {
    lmax = parse_double("--lambda-max", options.lambda_max);
    check_range("--lambda-max", model::Param::lambda, lmax);
  }
  const int K = parse_int_in("--points", options.points, 2, 1000, 24);
  ensure_output_dir("--out", options.out);
  const Curve c = compute_linearization(base, lmax, K);
  chart::Panel p;
  p.title = "error of the linear model";
  p.xlabel = "lambda = r / L";
  p.ylabel = "largest per-harmonic difference / largest harmonic";
  p.series = {c.error, c.slope};
  std::ostringstream title;
  title << "Linearisation error at " << sci(base.Omega) << " rad/s, " << fe::to_string(base.bc) << " end, "
        << fe::to_string(base.mass) << " mass";
  write_file_atomic(options.out + "/linearization.csv", c.csv);
  write_file_atomic(
      options.out + "/linearization.svg",
      chart::svg_chart(title.str(), {p}, 1, "exact: hb exact; linear: the seed's first-order model (docs/model.md)"));
  std::cout << "lambda " << sci(c.error.x.back()) << ": error " << sci(c.error.y.back()) << "; lambda "
            << sci(c.error.x.front()) << ": error " << sci(c.error.y.front()) << " (error / lambda "
            << sci(c.first_ratio) << ")\n"
            << "wrote " << options.out << "/linearization.csv and " << options.out << "/linearization.svg\n";
}

}  // namespace

void register_linearization(CLI::App& app) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<LinearizationOptions>();
  CLI::App* c = app.add_subcommand("linearization", "the linear model's error against exact over lambda");
  add_common_options(c, *common, true);
  c->add_option("--out", options->out, "directory for linearization.csv and linearization.svg")->required();
  c->add_option("--lambda-max", options->lambda_max, "largest lambda (default 0.5); the chart spans two decades below");
  c->add_option("--points", options->points, "log-spaced lambda values (default 24)");
  c->callback([common, options] { run_linearization(*common, *options); });
}

}  // namespace flexcrank::cli
