// symdock campaign — the measurements both campaigns take of a flight on the true chain.
#pragma once

#include "dynamics/simulation.hpp"
#include "kinematics/types.hpp"
#include "planner/flight_tracker.hpp"
#include "planner/robust_certificate.hpp"
#include "planner/trajectory.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"

#include <vector>

namespace symdock {

/// The true chain's smallest clearance over a trace of joint points (pointClearances of
/// planner/collision.hpp at every trace point, as validatePlan measures it); +inf when the problem
/// has no collision pairs. Obstacles and joint points in the reference frame at t = 0
/// (initial_frame_angle 0).
double traceClearance(const DockingProblem& problem, const std::vector<Points2>& points);

/// The contact normal speed v_n [m/s] lies inside the problem's capture window target.capture_speed.
bool inCaptureWindow(const DockingProblem& problem, double v_n);

/// One flight of a plan's onboard tracker on a dispersed true chain, judged as the campaigns and the
/// robust certificate judge it (docs/file-formats.md "runs.csv"):
///   captured       the tracker captured: |P_T - P_A| of the SENSED positions below the tolerance at a
///                  sample t >= T (what the flight computer decides on);
///   true_captured  captured, and the TRUE final error |P_T - P_0| at that sample below
///                  control.capture_tolerance;
///   on_time        captured at the plan's last sample, T (a later capture is the Eq. 43 feedback's);
///   docked         true_captured, certified clearance of the true chain >= 0 and v_n inside the
///                  capture window (inCaptureWindow).
struct TrackerFlight {
  ValidationResult v;
  bool captured = false, true_captured = false, on_time = false, docked = false;
  /// The first reason it did not dock, in RobustFailures' precedence (nothing when docked).
  void countFailure(RobustFailures& failures, const DockingProblem& truth) const;
};

/// Flies `onboard` (the plan the flight computer carries: makeFlightPlanData of the planned problem,
/// or an export's) for `plan` on `truth` with `simulator` (validatePlan's overload with an onboard
/// plan), and judges it (TrackerFlight).
TrackerFlight flyTracker(const DockingProblem& truth, const FlightPlanData& onboard, const Trajectory& plan,
                         const SimulatorOptions& simulator);

}  // namespace symdock
