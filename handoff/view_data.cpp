#include "handoff/view_data.hpp"

#include "handoff/checksum.hpp"

#include "dynamics/problem_setup.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/workspace.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace symdock {

namespace fs = std::filesystem;

const char* toString(ViewKind kind) {
  switch (kind) {
    case ViewKind::Plan: return "plan";
    case ViewKind::Bench: return "bench";
    case ViewKind::Montecarlo: return "montecarlo";
  }
  return "?";
}

ViewKind viewKind(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError(fmt::format("{}: not a directory", dir.string()));
  const bool is_plan = fs::exists(dir / kPlanJsonFile) && fs::exists(dir / kPlanTrajectoryFile);
  const bool bench = fs::exists(dir / "results.csv");
  if (!is_plan && !bench && !fs::exists(dir / "runs.csv")) {
    throw UsageError(fmt::format("{}: neither a plan directory (plan.json, trajectory.csv, problem.yaml) nor a campaign "
                                 "directory (results.csv or runs.csv)", dir.string()));
  }
  if (is_plan && !fs::exists(dir / kPlanProblemFile)) {
    throw UsageError(fmt::format("{}: problem.yaml missing (written by symdock plan --out)", dir.string()));
  }
  return is_plan ? ViewKind::Plan : bench ? ViewKind::Bench : ViewKind::Montecarlo;
}

void expectPlanDirectory(const fs::path& dir) {
  if (const ViewKind kind = viewKind(dir); kind != ViewKind::Plan) {
    throw UsageError(fmt::format("{}: a {} directory, not a plan directory (plan.json, trajectory.csv, problem.yaml)",
                                 dir.string(), toString(kind)));
  }
}

PlanView viewData(const fs::path& dir) {
  expectPlanDirectory(dir);
  PlanView v;
  v.source = dir.string();
  v.directory = readPlanDirectory(dir);
  const fs::path plan_file = dir / kPlanJsonFile;
  v.plan = Json::parse(readBytes(plan_file, kExitProblem), nullptr, false);
  if (v.plan.is_discarded() || !v.plan.is_object()) {
    throw Error(kExitProblem, fmt::format("{}: not a JSON object (written by symdock plan --out)", plan_file.string()));
  }
  const DockingProblem& problem = v.directory.problem;
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  v.samples = readPlanTrajectory(dir, model.N);
  const std::size_t n = v.samples.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + kViewMaxFrames - 1) / kViewMaxFrames);
  Points2 pts(2, model.n_links + 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % stride != 0 && i + 1 != n) continue;
    fullChainPoints(model, v.samples[i].q, pts);
    ViewFrame& f = v.frames.emplace_back();
    f.sample = i;
    for (Eigen::Index k = 0; k < pts.cols(); ++k) f.points.push_back(pts.col(k));
  }

  const std::optional<Drive> drive = parseDrive(v.directory.data.drive);
  if (!drive) {
    throw Error(kExitProblem, fmt::format("{}: drive: must be one of kinematic, torque, got '{}'",
                                          (dir / kPlanDataFile).string(), v.directory.data.drive));
  }
  v.resolved_rate = compareResolvedRate(problem, simulatorOptions(problem, *drive));

  const Points2 b = workspaceBoundary(model);
  const Eigen::Index step = std::max<Eigen::Index>(1, b.cols() / kViewBoundaryPoints);
  for (Eigen::Index k = 0; k < b.cols(); k += step) v.boundary.push_back(b.col(k));
  return v;
}

}  // namespace symdock
