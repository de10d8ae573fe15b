#pragma once
// The flexcrank subcommands.

#include <CLI/CLI.hpp>

namespace flexcrank::cli {

/// Registers every subcommand on app; the chosen one runs from main().
void register_modes(CLI::App& app);
void register_hb(CLI::App& app);
void register_sweep(CLI::App& app);
void register_simulate(CLI::App& app);
void register_compare(CLI::App& app);
void register_stability(CLI::App& app);

}  // namespace flexcrank::cli
