#include "dynamics/problem_setup.hpp"

#include "problems/errors.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

namespace symdock {

DockingTask dockingTask(const DockingProblem& problem) {
  DockingTask task;
  task.initial_joints = problem.initial.joints;
  task.initial_frame_angle = problem.initial.base_attitude;
  task.target_position = problem.target.position;
  task.target_velocity = problem.target.velocity;
  task.sampling_time = problem.control.sampling_time;
  task.speed = problem.control.speed;
  task.capture_tolerance = problem.control.capture_tolerance;
  task.time_limit = problem.control.time_limit;
  task.max_rate = problem.joints.max_rate;
  task.noise.std = problem.control.noise.std;
  task.noise.seed = problem.control.noise.seed;
  task.encoder_bias = problem.control.encoder_bias;
  task.sampling_jitter = problem.control.sampling_jitter;
  return task;
}

SimulatorOptions simulatorOptions(const DockingProblem& problem, Drive drive) {
  SimulatorOptions options;
  options.drive = drive;
  options.servo.mode = problem.joints.servo.mode == ServoSpec::Mode::Rate ? ServoMode::Rate : ServoMode::Position;
  options.servo.kp = problem.joints.servo.kp;
  options.servo.kd = problem.joints.servo.kd;
  options.servo.max_torque = problem.joints.max_torque;
  return options;
}

double jointLimitExcursion(const DockingProblem& problem, const std::vector<VecX>& theta) {
  double excursion = 0.0;
  for (const VecX& th : theta) {
    for (Eigen::Index j = 0; j < th.size(); ++j) {
      excursion = std::max({excursion, th(j) - problem.joints.limit_max, problem.joints.limit_min - th(j)});
    }
  }
  return excursion;
}

void checkFlightDuration(const DockingProblem& problem, double duration) {
  const double max_samples = plausible::kMaxSamples;
  if (!(duration > 0.0) || duration > max_samples * problem.control.sampling_time) {
    char text[200];
    std::snprintf(text, sizeof text, "duration: must be in (0, %g] s (%g samples of control.sampling_time = %g s), got '%g'",
                  max_samples * problem.control.sampling_time, max_samples, problem.control.sampling_time, duration);
    throw UsageError(text);
  }
}

DockingResult simulateProblem(const DockingProblem& problem, ControllerKind kind, Drive drive, std::optional<double> duration,
                              std::function<void(double t, double error)> on_sample, const Deadline& deadline) {
  if (duration) checkFlightDuration(problem, *duration);
  DockingTask task = dockingTask(problem);
  task.time_limit = duration.value_or(problem.control.time_limit);
  task.trace_substeps = 8;
  if (deadline.watched()) {
    // The exception leaves simulateDocking between two integrator calls (its state is RAII).
    task.on_sample = [&deadline, on_sample = std::move(on_sample)](double t, double error) {
      if (deadline.expired()) throwExpired(deadline, "the flight", t);
      if (on_sample) on_sample(t, error);
    };
  } else {
    task.on_sample = std::move(on_sample);
  }
  ControllerOptions co;
  co.kind = kind;
  DockingResult result = simulateDocking(problem.chain, co, task, simulatorOptions(problem, drive));
  if (result.status == DockingStatus::SolverFailure) {
    char text[96];
    std::snprintf(text, sizeof text, "integrator failed at t = %.4f s: ", result.time);
    throw SolverError(std::string(text) + result.message);
  }
  return result;
}

}  // namespace symdock
