#include "dynamics/problem_setup.hpp"

#include <algorithm>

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

}  // namespace symdock
