# Seed for the fuzzer (with problems/*.yaml): every optional field, a position servo, a moving
# target with a docking axis, noise, both obstacle kinds, the impact objective.
name: all_fields
structure:
  links:
    - {length: 0.3, mass: 1.2, inertia: 0.027, com_from_a: 0.41, radius: 0.02}
    - {length: 0.3, mass: 1.0, inertia: 0.023, com_from_a: 0.5}
    - {length: 0.3, mass: 1.1, inertia: 0.025, com_from_a: 0.5}
    - {length: 0.3, mass: 1.2, inertia: 0.026, com_from_a: 0.57}
  joints:
    limits_deg: [-170, 170]
    max_rate: 0.5
    max_accel: 0.2
    max_torque: 2.0
    servo: {mode: position, kp: 50, kd: 1}
initial:
  joints_deg: [-120, 120, -120]
  base_attitude_deg: 10
target:
  position: [0.55, 0.0]
  velocity: [0.001, 0.0005]
  docking_axis_deg: 0
  axis_tolerance_deg: 10
  capture_speed: [0.005, 0.03]
  max_tangential_speed: 0.005
  mass: 25
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
  time_limit: 60
  noise: {std: 0.0005, seed: 7}
obstacles:
  - {circle: {center: [0.0, 0.8], radius: 0.1}}
  - {polygon: [[-0.9, -0.5], [-0.7, -0.5], [-0.7, -0.3]]}
planning: {objective: impact, time_limit: 60, clearance: 0.01}
