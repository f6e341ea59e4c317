// symdock — the workspace report of a problem (what `symdock workspace` prints, its --json object
// and its --svg plot): the symmetric model, the closed-form workspace and inner ellipse, the
// initial posture and its singularity, the docking measure D of a target (docs/physics.md §2-§6).
#pragma once

#include "handoff/json_numbers.hpp"

#include "kinematics/singularity.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"
#include "problems/problem.hpp"

#include <string>

namespace symdock {

/// What the workspace command computes for a problem and a target.
struct WorkspaceReport {
  SymmetricModel model;
  WorkspaceSummary workspace;
  Ellipse ellipse;
  /// The workspace boundary (workspaceBoundary, Eqs. 24-25, 400 points per quarter arc) and the
  /// inner ellipse (ellipsePolygon, 720 points) in the reference frame [m]: what the --svg plot
  /// draws and Python's workspace() returns as (K, 2) arrays.
  Points2 boundary, ellipse_polygon;
  Points2 structure;  ///< the real chain's initial posture in the reference frame measured at t = 0
  Vec2 model_end_a;   ///< end A of the symmetric model at the initial posture
  double jacobian_det = 0.0;  ///< det(J_v J_v^T) at the initial posture [m^4]
  SingularityInfo singularity;
  Vec2 target;
  double D = 0.0;  ///< docking measure of the target
  bool inside_ellipse = false, inside_workspace = false;
};

/// The report of `problem` for `target` (the problem's target position or an override).
WorkspaceReport workspaceReport(const DockingProblem& problem, const Vec2& target);

/// The `workspace --json` object (docs/commands.md "symdock workspace"; the field names and their
/// order are a contract): problem, model, ellipse, workspace, initial, target, and "svg" when
/// `svg_path` is not empty.
Json workspaceJson(const DockingProblem& problem, const WorkspaceReport& report, const std::string& svg_path = "");

/// The `workspace --svg` plot: workspace boundary, inner ellipse, interior fold images, the
/// structure's initial posture, end A, the CoM and the target.
std::string workspaceSvg(const DockingProblem& problem, const WorkspaceReport& report);

}  // namespace symdock
