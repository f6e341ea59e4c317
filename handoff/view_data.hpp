// symdock — what `symdock view` shows of a directory (docs/commands.md "symdock view"): which kind
// of directory it is, and for a plan directory the typed data of its page (handoff/view_page.hpp
// renders it): the plan directory read back (readPlanDirectory: plan_data.json and problem.yaml;
// readPlanTrajectory: trajectory.csv), plan.json, the structure at the animated samples, the
// resolved-rate comparison flown again on the true chain (its end A path is in no file), and the
// symmetric workspace's boundary. SI units throughout.
#pragma once

#include "handoff/json_numbers.hpp"
#include "handoff/plan_directory.hpp"

#include "planner/validation.hpp"

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace symdock {

/// The directories `view` reads: a `plan --out` directory, a `bench --out` directory (results.csv)
/// or a `montecarlo --out` directory (runs.csv).
enum class ViewKind { Plan, Bench, Montecarlo };
/// "plan", "bench", "montecarlo" (`view --json`'s kind).
const char* toString(ViewKind kind);

/// What DIR is: a plan directory (plan.json and trajectory.csv; problem.yaml is then required), else
/// a bench (results.csv) or montecarlo (runs.csv) directory. Throws UsageError naming DIR when it is
/// not a directory, is none of them, or is a plan directory without problem.yaml.
ViewKind viewKind(const std::filesystem::path& dir);
/// viewKind(dir), which must be ViewKind::Plan: else UsageError naming what DIR is.
void expectPlanDirectory(const std::filesystem::path& dir);

/// The page animates at most this many of the trajectory's samples.
inline constexpr std::size_t kViewMaxFrames = 400;
/// The workspace boundary is drawn with about this many points.
inline constexpr long kViewBoundaryPoints = 240;

/// One animated sample: the structure's joint points at samples[sample].
struct ViewFrame {
  std::size_t sample = 0;    ///< index into PlanView::samples
  std::vector<Vec2> points;  ///< the whole chain's joints from end A to end B (fullChainPoints) [m]
};

/// The page's data of a plan directory.
struct PlanView {
  std::string source;        ///< DIR as given
  Json plan;                 ///< plan.json, in its field order (the summary panel's numbers)
  PlanDirectory directory;   ///< plan_data.json and problem.yaml (the target override applied)
  /// trajectory.csv's rows as written (readPlanTrajectory): planSamples() of the plan data's
  /// trajectory to the file's 12 significant digits.
  std::vector<PlanSample> samples;
  /// Every ceil(samples / kViewMaxFrames)-th sample, and the last.
  std::vector<ViewFrame> frames;
  /// compareResolvedRate on the problem with plan_data.json's drive (as `plan` ran it): its end A
  /// path is the page's resolved-rate path.
  ResolvedRateComparison resolved_rate;
  /// workspaceBoundary() of the symmetric model, every (points / kViewBoundaryPoints)-th point [m].
  std::vector<Vec2> boundary;
};

/// The data of DIR's page. Throws UsageError when DIR is not a plan directory (expectPlanDirectory), the
/// errors of readPlanDirectory (a missing or invalid plan_data.json, a problem.yaml changed since
/// planning) and readPlanTrajectory; Error(kExitProblem) for an unreadable or invalid plan.json or
/// an unknown drive.
PlanView viewData(const std::filesystem::path& dir);

}  // namespace symdock
