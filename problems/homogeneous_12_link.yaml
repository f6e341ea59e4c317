# A homogeneous, exactly symmetric even chain: 12 identical 0.25 m, 1.0 kg uniform rods
# (inertia m l^2 / 12 = 0.0052083 kg m^2, CoM at mid-length), N = 6 controlled joints.
# Initial posture: the symmetric arch with every joint at -20 deg (phi = -110 ... -10 deg); end A
# starts at about (0.623, -0.655) m. Ellipse: a = 1.5 m, b = 0.75 m; target D = 0.42.
name: homogeneous_12_link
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
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
  time_limit: 120
