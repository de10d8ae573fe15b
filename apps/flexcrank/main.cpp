// flexcrank: the command-line tool (README "Quick start").
// Exit status: 0 ok (an unstable steady state included, with a warning),
// 2 bad input, 3 numerical failure.

#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "errors.h"
#include "flexcrank/model/mechanism_spec.h"

namespace {

// A message on one line: line breaks and the indentation after them
// become one space.
std::string one_line(const std::string& what) {
  std::string out;
  bool gap = false;
  for (char c : what) {
    if (c == '\n' || c == '\r' || ((c == ' ' || c == '\t') && gap)) {
      gap = true;
      continue;
    }
    if (gap && !out.empty()) out += ' ';
    gap = false;
    out += c;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flexcrank::cli;
  CLI::App app{"flexcrank: flexible connecting rod of a slider-crank (Timoshenko FE, harmonic balance, Floquet)"};
  app.require_subcommand(1);
  register_modes(app);
  register_hb(app);
  register_sweep(app);
  register_simulate(app);
  register_compare(app);
  register_stability(app);
  register_workprecision(app);
  register_linearization(app);
  register_corotational(app);
  register_mechanism(app);
  // A missing or unknown subcommand, named with the real ones (CLI11 would
  // say only that one is required).
  std::string names;
  for (const CLI::App* c : app.get_subcommands([](CLI::App*) { return true; })) {
    names += (names.empty() ? "" : ", ") + c->get_name();
  }
  const std::string first = argc > 1 ? argv[1] : "";
  if (first.empty()) {
    std::cerr << "flexcrank: a subcommand is required, one of: " << names << " (see flexcrank --help)\n";
    return kBadInput;
  }
  if (first[0] != '-' && (", " + names + ", ").find(", " + first + ", ") == std::string::npos) {
    std::cerr << "flexcrank: unknown subcommand '" << first << "', expected one of: " << names
              << " (see flexcrank --help)\n";
    return kBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "flexcrank: " << one_line(e.what()) << " (see flexcrank --help)\n";
    return kBadInput;
  } catch (const flexcrank::model::InputError& e) {
    std::cerr << "flexcrank: " << one_line(e.what()) << "\n";
    return kBadInput;
  } catch (const NumericalFailure& e) {
    std::cerr << "flexcrank: numerical failure: " << one_line(e.what()) << "\n";
    return kNumericalFailure;
  } catch (const std::invalid_argument& e) {
    std::cerr << "flexcrank: " << one_line(e.what()) << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    // Simbody's exceptions span several lines.
    std::cerr << "flexcrank: numerical failure: " << one_line(e.what()) << "\n";
    return kNumericalFailure;
  }
  return kOk;
}
