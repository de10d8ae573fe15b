#pragma once
// The flexcrank subcommands.

#include <CLI/CLI.hpp>

#include "cli_common.h"

namespace flexcrank::cli {

/// The model file and the options every subcommand takes (list_options:
/// --lambda and --bc are lists, added by the subcommand).
void add_common(CLI::App* c, CommonOptions& o, bool list_options);

/// Registers every subcommand on app; the chosen one runs from main().
void register_modes(CLI::App& app);
void register_hb(CLI::App& app);
void register_sweep(CLI::App& app);
void register_simulate(CLI::App& app);
void register_compare(CLI::App& app);
void register_stability(CLI::App& app);
void register_workprecision(CLI::App& app);  // workprecision.cpp
void register_linearization(CLI::App& app);  // workprecision.cpp
void register_corotational(CLI::App& app);   // corotational.cpp

}  // namespace flexcrank::cli
