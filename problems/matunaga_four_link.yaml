# The reference problem of Matunaga & Onoda, "Symmetric Motion Control for Adaptive Structure Based
# Construction of Large Space Structures": the four-link experimental model of the paper's Table 1
# (docs/physics.md §13), its initial posture theta = (-120, 120, -120) deg and its docking task.
# Symmetric model (docs/physics.md §13): m = (1.2085, 1.0895) kg, s = (0.4185, 0.5),
# M_i = (0.694194, 0.237054); docking ellipse a = 0.6 m, b = 0.279374 m.
name: matunaga_four_link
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
