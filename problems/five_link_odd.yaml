# An odd chain (n = 5, N = 2): four 0.30 m links and a short 0.15 m middle link, with the few-percent
# mismatch of a real build in mass, inertia and CoM between mirrored links (lengths are nominal).
# Initial posture: the symmetric W-like shape theta = (-120, 60, 60, -120) deg (theta_{n-j} = theta_j),
# i.e. phi = (-60, 60) deg in the reference frame; end A starts at about (0.375, -0.107) m.
# Docking ellipse of the symmetric model: l* = 0.075 m, a = 0.6 m, b = 0.3156 m; target D = 0.40.
name: five_link_odd
structure:
  links:
    - {length: 0.300, mass: 1.200, inertia: 0.0265, com_from_a: 0.420, radius: 0.02}
    - {length: 0.300, mass: 1.050, inertia: 0.0228, com_from_a: 0.490, radius: 0.02}
    - {length: 0.150, mass: 0.600, inertia: 0.0031, com_from_a: 0.505, radius: 0.02}
    - {length: 0.300, mass: 1.080, inertia: 0.0236, com_from_a: 0.520, radius: 0.02}
    - {length: 0.300, mass: 1.170, inertia: 0.0259, com_from_a: 0.575, radius: 0.02}
  joints:
    limits_deg: [-170, 170]
    max_rate: 0.5
    max_accel: 0.2
    max_torque: 2.0
    servo: {mode: rate, kp: 50}
initial:
  joints_deg: [-120, 60, 60, -120]
target:
  position: [0.50, 0.10]
  velocity: [0, 0]
  capture_speed: [0.005, 0.03]
  max_tangential_speed: 0.005
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
  time_limit: 120
planning: {objective: time, time_limit: 60, clearance: 0.01}
