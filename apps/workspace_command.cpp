// `symdock workspace PROBLEM [--target X,Y] [--json] [--svg FILE]`: the symmetric model, the closed-form
// workspace and ellipse, the docking measure D and the singular set of a problem (SPEC §2-4).
#include "cli_common.hpp"
#include "commands.hpp"
#include "svg.hpp"

#include "kinematics/singularity.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/problem.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <array>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

namespace symdock::cli {

namespace {

struct WorkspaceOptions {
  std::string problem;
  std::string target;
  std::string svg;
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

int runWorkspace(const WorkspaceOptions& opt, bool json) {
  const DockingProblem problem = loadProblem(opt.problem);
  if (!opt.svg.empty()) checkWritable(opt.svg);
  Vec2 target = problem.target.position;
  if (!opt.target.empty()) {
    const auto [x, y] = parsePair(opt.target, "--target");
    target = Vec2(x, y);
  }

  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const WorkspaceSummary ws = summarizeWorkspace(model);
  const Ellipse ellipse = innerEllipse(model);

  VecX q(model.N);
  symmetricJoints(model.n_links, problem.initial.joints, q);
  const Points2 structure = initialPointsInFrame(problem);
  const Vec2 model_end_a = endA(model, q);
  SymmetricData data(model);
  computeJacobian(model, data, q);
  const double det = jacobianDeterminant(data);
  const SingularityInfo sing = classifySingularity(model, q);

  const double D = dockingMeasure(model, target);
  const bool in_ellipse = insideEllipse(model, target);
  const bool in_ws = insideWorkspace(model, target);

  if (!opt.svg.empty()) {
    writeFileAtomic(opt.svg, renderSvg(problem, model, structure, target, in_ws));
  }

  if (json) {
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
    j["ellipse"] = {{"a", roundSig(ellipse.a)}, {"b", roundSig(ellipse.b)}, {"area", roundSig(ellipse.area())}};
    j["workspace"] = {{"area", roundSig(ws.area)},
                      {"ellipse_ratio", roundSig(ws.ellipse_ratio)},
                      {"x_range", Json::array({roundSig(ws.x_min), roundSig(ws.x_max)})},
                      {"y_max", roundSig(ws.y_max)}};
    j["initial"] = {{"end_a", pointJson(structure.col(0))},
                    {"model_end_a", pointJson(model_end_a)},
                    {"jacobian_det", roundSig(det)},
                    {"singularity", toString(sing.kind)}};
    j["target"] = {{"position", pointJson(target)},
                   {"D", roundSig(D)},
                   {"inside_ellipse", in_ellipse},
                   {"inside_workspace", in_ws}};
    if (!opt.svg.empty()) j["svg"] = opt.svg;
    std::cout << j.dump(2) << '\n';
    return kExitSuccess;
  }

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
  std::cout << fmt::format("  ellipse    a = {:.4f} m, b = {:.4f} m, area = {:.5f} m^2\n", ellipse.a, ellipse.b, ellipse.area());
  std::cout << fmt::format("  workspace  area = {:.5f} m^2, ellipse/workspace = {:.4f}, X in [{:.4f}, {:.4f}] m, |Y| <= {:.4f} m\n",
                           ws.area, ws.ellipse_ratio, ws.x_min, ws.x_max, ws.y_max);
  std::cout << fmt::format("  initial    end A = ({:.4f}, {:.4f}) m, det(J_v J_v^T) = {:.4e} m^4, {}\n", structure(0, 0),
                           structure(1, 0), det, toString(sing.kind));
  std::cout << fmt::format("  target     ({:.4f}, {:.4f}) m: D = {:.4f}, inside ellipse: {}, inside workspace: {}\n", target.x(),
                           target.y(), D, in_ellipse ? "yes" : "no", in_ws ? "yes" : "no");
  if (!opt.svg.empty()) std::cout << fmt::format("  plot       {}\n", opt.svg);
  return kExitSuccess;
}

}  // namespace

void addWorkspaceCommand(CLI::App& app, Command& command) {
  auto opt = std::make_shared<WorkspaceOptions>();
  CLI::App* sub = app.add_subcommand("workspace", "Symmetric model, closed-form workspace, ellipse, docking measure D");
  sub->add_option("problem", opt->problem, "Problem file (YAML)")->required();
  sub->add_option("--target", opt->target, "Target X,Y in metres (overrides the problem's target)");
  sub->add_flag("--json", command.json, "Print one JSON object on stdout");
  sub->add_option("--svg", opt->svg, "Write a plot of the workspace, ellipse, fold image and structure");
  command.app = sub;
  command.run = [opt, &command] { return runWorkspace(*opt, command.json); };
}

}  // namespace symdock::cli
