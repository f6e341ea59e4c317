# The Table 1 docking task of matunaga_four_link.yaml with one circular obstacle (say, a strut of the
# structure under assembly) on the straight line from end A's start (0.300, -0.119) m to the target
# (0.55, 0) m. Resolved-rate control (docs/physics.md §8, Eq. 43) drives end A along that line, straight
# through the obstacle (symdock plan reports it under "comparison"); the planner goes around it.
name: blocked_four_link
structure:
  # Table 1: lengths 0.300 m; masses 1.235, 1.011, 1.168, 1.182 kg; inertias 0.0272, 0.0232, 0.0255,
  # 0.0263 kg m^2; CoM 0.410, 0.500, 0.500, 0.427 of the length from each link's OUTER end, so
  # com_from_a (measured from the link's end-A side) = 0.410, 0.500, 0.500, 1 - 0.427 = 0.573.
  # The capsule radius 0.02 m is not in Table 1 (collision checks only).
  links:
    - {length: 0.300, mass: 1.235, inertia: 0.0272, com_from_a: 0.410, radius: 0.02}
    - {length: 0.300, mass: 1.011, inertia: 0.0232, com_from_a: 0.500, radius: 0.02}
    - {length: 0.300, mass: 1.168, inertia: 0.0255, com_from_a: 0.500, radius: 0.02}
    - {length: 0.300, mass: 1.182, inertia: 0.0263, com_from_a: 0.573, radius: 0.02}
  joints:
    limits_deg: [-170, 170]
    max_rate: 0.5      # rad/s
    max_accel: 0.2     # rad/s^2
initial:
  joints_deg: [-120, 120, -120]   # the paper's symmetric W/M posture (docs/physics.md §1 signs)
target:
  position: [0.55, 0.0]           # m, reference frame at t = 0; D = 1 - (0.55/0.6)^2 = 0.1597
control:
  sampling_time: 0.4              # s, the paper's vision sampling time dT
  speed: 0.03                     # m/s, the paper's V_e
  capture_tolerance: 0.005        # m
obstacles:
  - {circle: {center: [0.425, -0.06], radius: 0.025}}   # on the straight line, at its midpoint
