// symdock command-line tool: a thin layer over the kinematics, problems, dynamics and planner libraries.
#include "cli_common.hpp"
#include "commands.hpp"
#include "problems/problem.hpp"

#include <fmt/format.h>

#include <iostream>
#include <vector>

using namespace symdock;
using namespace symdock::cli;

namespace {

int report(const Command& cmd, int code, const std::string& text) {
  const std::string message = oneLine(text);  // the error contract: one line, whatever the source
  std::cerr << "symdock: error: " << message << '\n';
  if (cmd.json) {
    Json j;
    j["status"] = "error";
    j["exit_code"] = code;
    j["error"] = message;
    std::cout << j.dump(2) << '\n';
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"symdock: plans and validates deformation docking of free-floating symmetric adaptive structures"};
  app.set_version_flag("--version", "symdock 0.1.0");
  app.require_subcommand(1);
  std::vector<Command> commands(3);
  addWorkspaceCommand(app, commands[0]);
  addSimulateCommand(app, commands[1]);
  addPlanCommand(app, commands[2]);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int r = app.exit(e);
    return r == 0 ? kExitSuccess : kExitUsage;
  }
  for (const Command& cmd : commands) {
    if (!cmd.app->parsed()) continue;
    try {
      return cmd.run();
    } catch (const CliError& e) {
      return report(cmd, e.code(), e.what());
    } catch (const ProblemError& e) {
      return report(cmd, kExitProblem, e.what());
    } catch (const std::exception& e) {
      return report(cmd, kExitInternal, fmt::format("internal error: {}", e.what()));
    }
  }
  return kExitUsage;
}
