// symdock CLI — subcommands. Each registers its options and returns the runner main() calls.
#pragma once

#include "campaign/runner.hpp"

#include <CLI/CLI.hpp>

#include <functional>

namespace symdock::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;  ///< returns the exit code; throws an Error (problems/errors.hpp) on failure
  bool json = false;         ///< --json given: errors are reported as a JSON object on stdout too
};

void addWorkspaceCommand(CLI::App& app, Command& command);
void addSimulateCommand(CLI::App& app, Command& command);
void addPlanCommand(CLI::App& app, Command& command);
// Flight software hand-off, over handoff/export.hpp and handoff/verify.hpp: export_command.cpp, verify_command.cpp.
void addExportCommand(CLI::App& app, Command& command);
void addVerifyCommand(CLI::App& app, Command& command);
// Campaigns: bench_command.cpp, montecarlo_command.cpp; also registered by symdock-mpi (mpi_main.cpp),
// which passes its MPI Distribution (the runs are split over the ranks). `dist` outlives the commands.
void addBenchCommand(CLI::App& app, Command& command, Distribution& dist);
void addMontecarloCommand(CLI::App& app, Command& command, Distribution& dist);
/// `symdock view`: view_command.cpp.
void addViewCommand(CLI::App& app, Command& command);

}  // namespace symdock::cli
