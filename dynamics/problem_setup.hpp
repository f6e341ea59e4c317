// symdock — a docking problem file (problems/) turned into the dynamics' option structs: one mapping
// used by the CLI, the planner's validation and the tests.
#pragma once

#include "dynamics/controllers.hpp"
#include "dynamics/simulation.hpp"
#include "problems/deadline.hpp"
#include "problems/problem.hpp"

#include <functional>
#include <optional>

namespace symdock {

/// The controller task of a problem (docs/physics.md §8): initial joints and frame angle (initial.*), target
/// position and velocity, control.{sampling_time, speed, capture_tolerance, time_limit, noise,
/// encoder_bias, sampling_jitter} and joints.max_rate. trace_substeps and on_sample keep their defaults.
DockingTask dockingTask(const DockingProblem& problem);

/// Simulator options for `drive` with the problem's joint servo (structure.joints.servo: mode and
/// gains, the Simulator's defaults where absent) and torque limit (joints.max_torque).
SimulatorOptions simulatorOptions(const DockingProblem& problem, Drive drive);

/// Checks a flight duration [s] for `problem`: at most plausible::kMaxSamples samples of
/// control.sampling_time (the cap of control.time_limit). Throws UsageError naming the bound.
void checkFlightDuration(const DockingProblem& problem, double duration);

/// The closed-loop flight of `symdock simulate`: the problem's docking task (dockingTask(), time
/// limit `duration` when given, 8 trace substeps) flown by controller `kind` on the true chain with
/// `drive`. `on_sample(t, |dP|)` is called at every sample (may be empty). Throws UsageError for a
/// duration beyond checkFlightDuration's bound, SolverError when the integrator fails and
/// BudgetError (InterruptedError for its stop flag: throwExpired) when `deadline` expires before the
/// flight ends (checked at every sample, before on_sample).
DockingResult simulateProblem(const DockingProblem& problem, ControllerKind kind, Drive drive,
                              std::optional<double> duration = std::nullopt,
                              std::function<void(double t, double error)> on_sample = {},
                              const Deadline& deadline = {});

/// How far the joints went beyond the problem's limits [limit_min, limit_max] over a trace: the
/// largest max(theta_j - limit_max, limit_min - theta_j, 0) over joints and trace points [rad]
/// (0: within the limits throughout). Resolved-rate control does not know the limits (docs/physics.md §8).
double jointLimitExcursion(const DockingProblem& problem, const std::vector<VecX>& theta);

}  // namespace symdock
