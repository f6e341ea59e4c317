#include "handoff/workspace_report.hpp"

#include "handoff/svg.hpp"

#include "kinematics/chain.hpp"

#include <fmt/format.h>

#include <array>
#include <vector>

namespace symdock {

/// The real chain's initial posture: joint positions in the reference frame measured at t = 0
/// (which defines the inertial axes of the problem file), docs/physics.md §2.
namespace {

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

}  // namespace

std::string workspaceSvg(const DockingProblem& problem, const WorkspaceReport& w) {
  const SymmetricModel& model = w.model;
  const Points2& structure = w.structure;
  const Vec2& target = w.target;
  const bool inside_workspace = w.inside_workspace;
  SvgPlot plot(900, 620, /*equal_aspect=*/true);
  plot.setTitle(fmt::format("{}: symmetric workspace of end A ({} links, N = {})", problem.name, model.n_links, model.N));
  plot.setXLabel("X [m] (reference frame)");
  plot.setYLabel("Y [m]");
  plot.polygon(w.boundary, Style{"#1f5fa8", 1.8, "#cfe0f5", 0.6, "", 1.0}, "workspace boundary (Eqs. 24-25)");
  plot.polygon(w.ellipse_polygon, Style{"#2a8a3e", 1.6, "none", 1.0, "7,4", 1.0},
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

WorkspaceReport workspaceReport(const DockingProblem& problem, const Vec2& target) {
  WorkspaceReport w;
  w.model = makeSymmetricModel(problem.chain);
  const SymmetricModel& model = w.model;
  w.workspace = summarizeWorkspace(model);
  w.ellipse = innerEllipse(model);
  w.boundary = workspaceBoundary(model, 400);
  w.ellipse_polygon = ellipsePolygon(w.ellipse, 720);
  VecX q(model.N);
  symmetricJoints(model.n_links, problem.initial.joints, q);
  w.structure = initialPointsInFrame(problem);
  w.model_end_a = endA(model, q);
  SymmetricData data(model);
  computeJacobian(model, data, q);
  w.jacobian_det = jacobianDeterminant(data);
  w.singularity = classifySingularity(model, q);
  w.target = target;
  w.D = dockingMeasure(model, target);
  w.inside_ellipse = insideEllipse(model, target);
  w.inside_workspace = insideWorkspace(model, target);
  return w;
}

Json workspaceJson(const DockingProblem& problem, const WorkspaceReport& w, const std::string& svg) {
  const SymmetricModel& model = w.model;
  Json j;
  j["problem"] = textJson(problem.name);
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
  j["workspace"] = {{"area", roundSig(w.workspace.area)},
                    {"ellipse_ratio", roundSig(w.workspace.ellipse_ratio)},
                    {"x_range", Json::array({roundSig(w.workspace.x_min), roundSig(w.workspace.x_max)})},
                    {"y_max", roundSig(w.workspace.y_max)}};
  j["initial"] = {{"end_a", pointJson(w.structure.col(0))},
                  {"model_end_a", pointJson(w.model_end_a)},
                  {"jacobian_det", roundSig(w.jacobian_det)},
                  {"singularity", toString(w.singularity.kind)}};
  j["target"] = {{"position", pointJson(w.target)},
                 {"D", roundSig(w.D)},
                 {"inside_ellipse", w.inside_ellipse},
                 {"inside_workspace", w.inside_workspace}};
  if (!svg.empty()) j["svg"] = textJson(svg);
  return j;
}

}  // namespace symdock
