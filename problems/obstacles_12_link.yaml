# The homogeneous 12-link problem (homogeneous_12_link.yaml) with two static obstacles near the
# target: a circle and a square. The square is written clockwise on purpose; the loader stores it
# counter-clockwise. Used by the problem, collision and planner tests.
name: obstacles_12_link
structure:
  links:
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
    - {length: 0.25, mass: 1.0, inertia: 0.0052083, com_from_a: 0.5, radius: 0.02}
  joints:
    limits_deg: [-170, 170]
    max_rate: 0.5
    max_accel: 0.2
initial:
  joints_deg: [-20, -20, -20, -20, -20, -20, -20, -20, -20, -20, -20]
target:
  position: [0.90, -0.35]
  docking_axis_deg: 0
  axis_tolerance_deg: 10
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
  time_limit: 120
obstacles:
  - {circle: {center: [1.15, -0.20], radius: 0.08}}
  - {polygon: [[1.00, -0.55], [1.20, -0.55], [1.20, -0.75], [1.00, -0.75]]}
planning: {objective: impact, time_limit: 60, clearance: 0.02}
