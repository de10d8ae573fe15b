#pragma once
// The flexcrank subcommands: each registers its options and the function
// that runs it (parse -> compute -> write), one file per subcommand.

#include <CLI/CLI.hpp>

namespace flexcrank::cli {

void register_modes(CLI::App& app);          // modes_command.cpp
void register_hb(CLI::App& app);             // hb_command.cpp
void register_sweep(CLI::App& app);          // sweep_command.cpp
void register_simulate(CLI::App& app);       // simulate_command.cpp
void register_compare(CLI::App& app);        // compare_command.cpp
void register_stability(CLI::App& app);      // stability_command.cpp (and stability-merge)
void register_workprecision(CLI::App& app);  // workprecision_command.cpp
void register_linearization(CLI::App& app);  // linearization_command.cpp
void register_corotational(CLI::App& app);   // corotational_command.cpp
void register_mechanism(CLI::App& app);      // mechanism_command.cpp

}  // namespace flexcrank::cli
