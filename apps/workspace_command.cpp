// `symdock workspace PROBLEM [--target X,Y] [--json] [--svg FILE]`: the front end of the workspace
// report (handoff/workspace_report.hpp): the symmetric model, the closed-form workspace and ellipse,
// the docking measure D and the singular set of a problem.
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/output_set.hpp"
#include "handoff/workspace_report.hpp"

#include "problems/problem.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <array>
#include <string>
#include <vector>
#include <iostream>
#include <filesystem>
#include <memory>
#include <optional>

namespace symdock::cli {

namespace {

struct WorkspaceOptions {
  std::string problem;
  std::string target;
  std::string svg;
};

void printHuman(const DockingProblem& problem, const WorkspaceOptions& opt, const WorkspaceReport& w) {
  const SymmetricModel& model = w.model;
  auto pct = [](double v) { return fmt::format("{:.1f} %", 100.0 * v); };
  auto vec = [](const VecX& v) {
    std::vector<std::string> parts;
    for (Eigen::Index i = 0; i < v.size(); ++i) parts.push_back(fmt::format("{:.4f}", v(i)));
    return fmt::format("[{}]", fmt::join(parts, ", "));
  };
  std::cout << fmt::format("symdock workspace: {} ({})\n", problem.name, opt.problem);
  std::cout << fmt::format("  model      {} links ({}), N = {} controlled joints, M = {:.4f} kg, l = {:.4f} m, l* = {:.4f} m\n",
                           model.n_links, toString(model.parity), model.N, model.total_mass, model.total_length, model.l_star);
  if (model.N <= 12) {
    std::cout << fmt::format("             rho = {}\n             M_i = {}\n", vec(model.rho), vec(model.M));
  }
  std::cout << fmt::format("  asymmetry  mass {}, inertia {}, CoM {} of a link length, length {}\n", pct(model.asymmetry.mass),
                           pct(model.asymmetry.inertia), pct(model.asymmetry.com), pct(model.asymmetry.length));
  std::cout << fmt::format("  ellipse    a = {:.4f} m, b = {:.4f} m, area = {:.5f} m^2\n", w.ellipse.a, w.ellipse.b,
                           w.ellipse.area());
  std::cout << fmt::format("  workspace  area = {:.5f} m^2, ellipse/workspace = {:.4f}, X in [{:.4f}, {:.4f}] m, |Y| <= {:.4f} m\n",
                           w.workspace.area, w.workspace.ellipse_ratio, w.workspace.x_min, w.workspace.x_max, w.workspace.y_max);
  std::cout << fmt::format("  initial    end A = ({:.4f}, {:.4f}) m, det(J_v J_v^T) = {:.4e} m^4, {}\n", w.structure(0, 0),
                           w.structure(1, 0), w.jacobian_det, toString(w.singularity.kind));
  std::cout << fmt::format("  target     ({:.4f}, {:.4f}) m: D = {:.4f}, inside ellipse: {}, inside workspace: {}\n",
                           w.target.x(), w.target.y(), w.D, w.inside_ellipse ? "yes" : "no", w.inside_workspace ? "yes" : "no");
  if (!opt.svg.empty()) std::cout << fmt::format("  plot       {}\n", opt.svg);
}

int runWorkspace(const WorkspaceOptions& opt, bool json) {
  const DockingProblem problem = loadProblem(opt.problem);
  std::optional<OutputSet> out;
  if (!opt.svg.empty()) out = OutputSet::file(opt.svg);
  const Vec2 target = opt.target.empty() ? problem.target.position : finitePoint(opt.target).value();  // checked by CLI11

  const WorkspaceReport w = workspaceReport(problem, target);
  if (out) {
    out->add(std::filesystem::path(opt.svg).filename().string(), workspaceSvg(problem, w));
    out->commit();
  }
  if (json) {
    std::cout << workspaceJson(problem, w, opt.svg).dump(2) << '\n';
  } else {
    printHuman(problem, opt, w);
  }
  return kExitSuccess;
}

}  // namespace

void addWorkspaceCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<WorkspaceOptions>();
  CLI::App* sub = app.add_subcommand("workspace", "Symmetric model, closed-form workspace, ellipse, docking measure D");
  sub->add_option("problem", opt->problem, "Problem file (YAML)")->required();
  sub->add_option("--target", opt->target, "Target X,Y in metres (overrides the problem's target)")->check(pointXY());
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  sub->add_option("--svg", opt->svg, "Write a plot of the workspace, ellipse, fold image and structure");
  command.app = sub;
  command.run = [opt, &command] { return runWorkspace(*opt, command.json); };
}

}  // namespace symdock::cli
