#include "campaign/flight.hpp"

#include "planner/collision.hpp"

#include <algorithm>
#include <limits>

namespace symdock {

double traceClearance(const DockingProblem& problem, const std::vector<Points2>& points) {
  const CollisionModel cmodel(problem);
  if (cmodel.numPairs() == 0) return std::numeric_limits<double>::infinity();
  CollisionData cdata(cmodel);
  double c_min = std::numeric_limits<double>::infinity();
  for (const Points2& P : points) {
    const ClearanceSummary cs = pointClearances(cmodel, cdata, P);
    c_min = std::min({c_min, cs.obstacle, cs.self});
  }
  return c_min;
}

bool inCaptureWindow(const DockingProblem& problem, double v_n) {
  return v_n >= problem.target.capture_speed_min && v_n <= problem.target.capture_speed_max;
}

TrackerFlight flyTracker(const DockingProblem& truth, const FlightPlanData& onboard, const Trajectory& plan,
                         const SimulatorOptions& simulator) {
  ValidationOptions vo;
  vo.simulator = simulator;
  TrackerFlight f;
  f.v = validatePlan(truth, onboard, plan, vo);
  f.captured = f.v.status == DockingStatus::Captured;
  f.true_captured = f.captured && f.v.final_error < truth.control.capture_tolerance;
  f.on_time = f.captured && f.v.time <= plan.duration() * (1.0 + 1e-9);
  f.docked = f.true_captured && f.v.min_clearance >= 0.0 && inCaptureWindow(truth, f.v.normal_speed);
  return f;
}

void TrackerFlight::countFailure(RobustFailures& failures, const DockingProblem& truth) const {
  if (docked) return;
  if (!captured) {
    ++failures.not_captured;
  } else if (!true_captured) {
    ++failures.false_capture;
  } else if (v.min_clearance < 0.0) {
    ++failures.clearance;
  } else if (v.normal_speed > truth.target.capture_speed_max) {
    ++failures.speed_above;
  } else {
    ++failures.speed_below;
  }
}

}  // namespace symdock
