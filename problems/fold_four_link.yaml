# A target across the fold of J_v (docs/physics.md §6 and §9). A four-link structure whose middle links
# are twice as heavy as its outer ones (M_i = (0.83, 0.33) for the symmetric model; not Table 1), in
# the paper's W/M start posture theta = (-120, 120, -120) deg, where det J_v > 0. The only
# inverse-kinematics branch of the target inside the +-170 deg joint limits, q = (96, 38) deg, has
# det J_v < 0: every joint path from the start crosses the singular set. Resolved-rate control (Eq. 43)
# drives end A straight at the target and reaches it only by bending joint 2 to 209 deg, beyond its
# limit and through the structure itself; the planner crosses the fold inside the limits.
name: fold_four_link
structure:
  # Slightly asymmetric, as built: the symmetric model averages the mirrored pairs (docs/physics.md §2).
  links:
    - {length: 0.300, mass: 1.00, inertia: 0.0075, com_from_a: 0.48, radius: 0.02}
    - {length: 0.300, mass: 2.04, inertia: 0.0153, com_from_a: 0.50, radius: 0.02}
    - {length: 0.300, mass: 1.96, inertia: 0.0147, com_from_a: 0.50, radius: 0.02}
    - {length: 0.300, mass: 1.02, inertia: 0.0077, com_from_a: 0.53, radius: 0.02}
  joints:
    limits_deg: [-170, 170]
    max_rate: 0.5      # rad/s
    max_accel: 0.2     # rad/s^2
initial:
  joints_deg: [-120, 120, -120]
target:
  position: [0.16, 0.26]          # m, reference frame at t = 0
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
