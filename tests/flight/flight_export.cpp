// flight_export: the test helper that feeds the flight processor's replay (flight/target/replay).
//   flight_export PROBLEM.yaml OUT_DIR [--synthetic]
// Plans the problem (symdock::plan, default options) — or, with --synthetic, takes a rest-to-motion
// cubic joint trajectory from the initial posture over 4 s with the target at its end (for sizes the
// planner is slow at: the resource measurements at N = 50) — flies it with the double C tracker on
// the true dynamics (validatePlanWith, planner/validation.hpp), and writes OUT_DIR/sdf_plan_data.h/.c
// (the plan as C data for both builds, handoff/flight_plan_source.hpp) and OUT_DIR/tracker_log.csv
// (one row per sdf_step, handoff/tracker_log.hpp), all three or none (OutputSet; OUT_DIR is created
// when missing, its parent must exist). Prints one summary line; exit 0 when the flight captured, 1
// otherwise, 4 (OutputError) when the files cannot be written, 2 on another usage or input error.
#include "handoff/flight_plan_source.hpp"
#include "handoff/output_set.hpp"
#include "handoff/plan_directory.hpp"
#include "handoff/tracker_log.hpp"
#include "kinematics/symmetric_model.hpp"
#include "planner/flight_tracker.hpp"
#include "planner/plan.hpp"
#include "planner/validation.hpp"
#include "problems/errors.hpp"
#include "problems/problem.hpp"

#include <cstdio>
#include <exception>
#include <string>

using namespace symdock;

namespace {

Trajectory syntheticTrajectory(DockingProblem& problem) {
  const SymmetricModel model = makeSymmetricModel(problem.chain);
  const int N = model.N, K = 21;
  const double T = 4.0;
  VecX q0(N);
  symmetricJoints(model.n_links, problem.initial.joints, q0);
  VecX dq(N);
  for (int j = 0; j < N; ++j) dq(j) = (j % 2 == 0 ? 0.3 : -0.2) / std::max(1.0, N / 4.0);
  VecX times(K);
  MatX q(N, K), qd(N, K), qdd = MatX::Zero(N, K);
  for (int k = 0; k < K; ++k) {
    const double s = static_cast<double>(k) / (K - 1);
    times(k) = T * s;
    q.col(k) = q0 + dq * (0.8 * (3 * s * s - 2 * s * s * s) + 0.2 * s * s);
    qd.col(k) = dq * (0.8 * (6 * s - 6 * s * s) + 0.4 * s) / T;
  }
  Trajectory traj(times, q, qd, qdd, Interpolation::CubicHermite);
  problem.target.position = endA(model, traj.position(T));
  problem.target.velocity.setZero();
  return traj;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4 || (argc == 4 && std::string(argv[3]) != "--synthetic")) {
    std::fprintf(stderr, "usage: flight_export PROBLEM.yaml OUT_DIR [--synthetic]\n");
    return 2;
  }
  try {
    DockingProblem problem = loadProblem(argv[1]);
    const std::string dir = argv[2];
    OutputSet out = OutputSet::directory(dir, kFlightPlanSourceFile);  // checked before the planning
    Trajectory traj;
    if (argc == 4) {
      traj = syntheticTrajectory(problem);
    } else {
      const PlanOptions options;
      const PlanResult r = plan(problem, options);
      if (r.status != PlanStatus::Planned) {
        std::fprintf(stderr, "flight_export: %s: %s\n", toString(r.status), r.message.c_str());
        return 1;
      }
      traj = r.optimization->trajectory;
    }
    const FlightPlanData data = makeFlightPlanData(problem, traj);
    auto tracker = makeFlightTracker(data);
    const ValidationResult f = validatePlanWith(problem, data, traj, *tracker);
    addFlightPlanSource(out, data);
    out.add(kPlanTrackerLogFile, trackerLogCsv(problem.chain.numJoints(), f.tracker_log));
    out.commit();
    std::printf("flight_export: %s (n = %d, N = %d, K = %d): %s at t = %.3f s, error %.3f mm, v_n = %.5f m/s, %zu rows -> %s\n",
                problem.name.c_str(), data.n_links, data.n_joints, data.numKnots(), toString(f.status), f.time,
                1e3 * f.final_error, f.normal_speed, f.tracker_log.size(), dir.c_str());
    return f.status == DockingStatus::Captured ? 0 : 1;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "flight_export: %s\n", e.what());
    return e.code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flight_export: %s\n", e.what());
    return 2;
  }
}
