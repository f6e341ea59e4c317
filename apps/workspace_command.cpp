// `symdock workspace PROBLEM [--target X,Y] [--json] [--svg FILE]`: the symmetric model, the closed-form
// workspace and ellipse, the docking measure D and the singular set of a problem (SPEC §2-4).
#include "cli_common.hpp"
#include "commands.hpp"
#include "handoff/output_set.hpp"
#include "handoff/svg.hpp"

#include "kinematics/singularity.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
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

/// What the workspace command computes for a problem and a target.
struct WorkspaceReport {
  SymmetricModel model;
  WorkspaceSummary ws;
  Ellipse ellipse;
  Points2 structure;  ///< the real chain's initial posture in the reference frame
  Vec2 model_end_a;
  double det = 0.0;
  SingularityInfo sing;
  Vec2 target;
  double D = 0.0;
  bool in_ellipse = false, in_ws = false;
};

/// The real chain's initial posture: joint positions in the reference frame measured at t = 0
/// (which defines the inertial axes of the problem file), SPEC §2.
Points2 initialPointsInFrame(const DockingProblem& problem) {
  const ChainModel& chain = problem.chain;
  VecX psi(chain.numLinks());
  absoluteAngles(0.0, problem.initial.joints, psi);
  Points2 P;
  jointPositions(chain, psi, P);
  const ReferenceFrame frame = measuredFrame(chain, P);
  for (Eigen::Index i = 0; i < P.cols(); ++i) P.col(i) = frame.toFrame(P.col(i));
  return P;
}

std::string renderSvg(const DockingProblem& problem, const SymmetricModel& model, const Points2& structure,
                      const Vec2& target, bool inside_workspace) {
  SvgPlot plot(900, 620, /*equal_aspect=*/true);
  plot.setTitle(fmt::format("{}: symmetric workspace of end A ({} links, N = {})", problem.name, model.n_links, model.N));
  plot.setXLabel("X [m] (reference frame)");
  plot.setYLabel("Y [m]");
  plot.polygon(workspaceBoundary(model, 400), Style{"#1f5fa8", 1.8, "#cfe0f5", 0.6, "", 1.0}, "workspace boundary (Eqs. 24-25)");
  plot.polygon(ellipsePolygon(innerEllipse(model), 720), Style{"#2a8a3e", 1.6, "none", 1.0, "7,4", 1.0},
               "inner ellipse (Eq. 31 corr.)");
  bool first = true;
  // foldPatterns() lists sign patterns modulo the global flip phi -> phi + pi, which maps the image
  // by the point reflection through (l*, 0); the picture needs both (the fold set is symmetric in Y).
  for (const auto& pattern : foldPatterns(model, 16)) {
    std::vector<bool> complement(pattern.size());
    for (std::size_t i = 0; i < pattern.size(); ++i) complement[i] = !pattern[i];
    for (const std::vector<bool>* p : std::array<const std::vector<bool>*, 2>{&pattern, &complement}) {
      plot.polyline(foldImage(model, *p, 600), Style{"#c0392b", 1.0, "none", 1.0, "2,3", 0.8},
                    first ? "interior fold image (Eq. 39)" : "");
      first = false;
    }
  }
  plot.polyline(structure, Style{"#333333", 3.0, "none", 1.0, "", 1.0}, "structure, initial posture");
  for (Eigen::Index i = 1; i + 1 < structure.cols(); ++i)
    plot.marker(structure.col(i), "dot", 6, Style{"#333333", 1.0, "white", 1.0, "", 1.0});
  plot.marker(structure.col(0), "dot", 9, Style{"#e67e22", 1.5, "#e67e22", 1.0, "", 1.0}, "end A (docking end)");
  plot.marker(Vec2::Zero(), "cross", 8, Style{"#555555", 1.2, "none", 1.0, "", 1.0}, "system CoM");
  plot.marker(target, "diamond", 12, Style{inside_workspace ? "#8e44ad" : "#c0392b", 2.0, "none", 1.0, "", 1.0},
              inside_workspace ? "target" : "target (outside workspace)");
  return plot.render();
}

WorkspaceReport computeReport(const DockingProblem& problem, const Vec2& target) {
  WorkspaceReport w;
  w.model = makeSymmetricModel(problem.chain);
  const SymmetricModel& model = w.model;
  w.ws = summarizeWorkspace(model);
  w.ellipse = innerEllipse(model);
  VecX q(model.N);
  symmetricJoints(model.n_links, problem.initial.joints, q);
  w.structure = initialPointsInFrame(problem);
  w.model_end_a = endA(model, q);
  SymmetricData data(model);
  computeJacobian(model, data, q);
  w.det = jacobianDeterminant(data);
  w.sing = classifySingularity(model, q);
  w.target = target;
  w.D = dockingMeasure(model, target);
  w.in_ellipse = insideEllipse(model, target);
  w.in_ws = insideWorkspace(model, target);
  return w;
}

/// The --json contract of `symdock workspace` (README).
Json workspaceJson(const DockingProblem& problem, const WorkspaceReport& w, const std::string& svg) {
  const SymmetricModel& model = w.model;
  Json j;
  j["problem"] = problem.name;
  j["model"] = {{"links", model.n_links},
                {"N", model.N},
                {"parity", toString(model.parity)},
                {"total_mass", roundSig(model.total_mass)},
                {"total_length", roundSig(model.total_length)},
                {"l_star", roundSig(model.l_star)},
                {"rho", vecJson(model.rho)},
                {"M", vecJson(model.M)},
                {"c", vecJson(model.c)},
                {"asymmetry",
                 {{"mass", roundSig(model.asymmetry.mass)},
                  {"com", roundSig(model.asymmetry.com)},
                  {"inertia", roundSig(model.asymmetry.inertia)},
                  {"length", roundSig(model.asymmetry.length)}}}};
  j["ellipse"] = {{"a", roundSig(w.ellipse.a)}, {"b", roundSig(w.ellipse.b)}, {"area", roundSig(w.ellipse.area())}};
  j["workspace"] = {{"area", roundSig(w.ws.area)},
                    {"ellipse_ratio", roundSig(w.ws.ellipse_ratio)},
                    {"x_range", Json::array({roundSig(w.ws.x_min), roundSig(w.ws.x_max)})},
                    {"y_max", roundSig(w.ws.y_max)}};
  j["initial"] = {{"end_a", pointJson(w.structure.col(0))},
                  {"model_end_a", pointJson(w.model_end_a)},
                  {"jacobian_det", roundSig(w.det)},
                  {"singularity", toString(w.sing.kind)}};
  j["target"] = {{"position", pointJson(w.target)},
                 {"D", roundSig(w.D)},
                 {"inside_ellipse", w.in_ellipse},
                 {"inside_workspace", w.in_ws}};
  if (!svg.empty()) j["svg"] = svg;
  return j;
}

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
                           w.ws.area, w.ws.ellipse_ratio, w.ws.x_min, w.ws.x_max, w.ws.y_max);
  std::cout << fmt::format("  initial    end A = ({:.4f}, {:.4f}) m, det(J_v J_v^T) = {:.4e} m^4, {}\n", w.structure(0, 0),
                           w.structure(1, 0), w.det, toString(w.sing.kind));
  std::cout << fmt::format("  target     ({:.4f}, {:.4f}) m: D = {:.4f}, inside ellipse: {}, inside workspace: {}\n",
                           w.target.x(), w.target.y(), w.D, w.in_ellipse ? "yes" : "no", w.in_ws ? "yes" : "no");
  if (!opt.svg.empty()) std::cout << fmt::format("  plot       {}\n", opt.svg);
}

int runWorkspace(const WorkspaceOptions& opt, bool json) {
  const DockingProblem problem = loadProblem(opt.problem);
  std::optional<OutputSet> out;
  if (!opt.svg.empty()) out = OutputSet::file(opt.svg);
  const Vec2 target = opt.target.empty() ? problem.target.position : finitePoint(opt.target).value();  // checked by CLI11

  const WorkspaceReport w = computeReport(problem, target);
  if (out) {
    out->add(std::filesystem::path(opt.svg).filename().string(), renderSvg(problem, w.model, w.structure, target, w.in_ws));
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
