// The flights' traces as symdock.Trace records (docs/python.md "Traces"): a dict of numpy columns,
// one entry per trace point, with the flight's arrays as attributes (t, end_a, target, theta,
// rates, mode, base_attitude), made from the libraries' typed traces.
#pragma once

#include "dynamics/controllers.hpp"
#include "planner/validation.hpp"
#include "problems/problem.hpp"

#include <pybind11/pybind11.h>

namespace symdock::python {

namespace py = pybind11;

/// SimulationResult.trace: the trace.csv columns (simulateTraceColumns' names, full doubles); rates
/// are the commanded joint rates (cmd_j), mode the resolved-rate controller's hold ("rest",
/// "full_speed", "shortened", "rate_limited").
py::object simulationTrace(const DockingResult& result);

/// PlanResult.validation_trace of a flight recorded with ValidationOptions::record_joints: columns
/// t, end_a_x, end_a_y, target_x, target_y, base_attitude, theta_j, thetadot_j, mode; rates are the
/// true joint rates, mode the flight tracker's (track, terminal, feedback, captured, safe_hold).
/// `problem`: the planned problem (its target's position and velocity give the target column).
py::object validationTrace(const DockingProblem& problem, const ValidationResult& validation);

}  // namespace symdock::python
