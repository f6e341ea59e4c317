// symdock command-line tool: a thin layer over the symdock libraries (kinematics ... campaign).
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/plan_data.hpp"
#include "problems/problem.hpp"

#include <fmt/format.h>

#include <iostream>
#include <vector>

using namespace symdock;
using namespace symdock::cli;

namespace {

int report(bool json, int code, const std::string& text) { return reportError("symdock", json, code, text); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"symdock: plans and validates deformation docking of free-floating symmetric adaptive structures"};
  app.set_version_flag("--version", std::string("symdock ") + kSymdockVersion);
  app.require_subcommand(1);
  app.footer(exitCodeHelp());
  Distribution single_process;  // the campaigns run in this process alone
  std::vector<Command> commands(8);  // fixed size: each run lambda keeps a reference to its Command
  addWorkspaceCommand(app, commands[0]);
  addSimulateCommand(app, commands[1]);
  addPlanCommand(app, commands[2]);
  addBenchCommand(app, commands[3], single_process);
  addExportCommand(app, commands[4]);
  addVerifyCommand(app, commands[5]);
  addMontecarloCommand(app, commands[6], single_process);
  addViewCommand(app, commands[7]);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version: printed by CLI11
    // A bad command line (including the options' checks): the same one-line report as every other
    // error, with the JSON object too when --json was among the arguments CLI11 had read.
    bool json = false;
    for (const Command& cmd : commands) json = json || cmd.app->count("--json") > 0;
    return report(json, kExitUsage, e.what());
  }
  for (const Command& cmd : commands) {
    if (!cmd.app->parsed()) continue;
    try {
      return cmd.run();
    } catch (const Error& e) {
      return report(cmd.json, e.code(), e.what());
    } catch (const std::exception& e) {
      return report(cmd.json, kExitInternal, fmt::format("internal error: {}", e.what()));
    }
  }
  return kExitUsage;
}
