# A long odd chain (n = 41, N = 20) of nominal 0.1 m, 0.5 kg uniform rods (inertia 4.1667e-4 kg m^2,
# CoM at mid-length) with a seeded build scatter written out explicitly: mass +-3 %, inertia +-4 %,
# CoM +-0.01 of the length (Python random.seed(41), uniform). The scaling case for O(N) kinematics.
# Initial posture: the symmetric arch with every joint at -6 deg (phi = -120 ... -6 deg); end A starts
# at about (0.801, -0.893) m. Ellipse: l* = 0.05 m, a = 2.0 m, b = 1.023 m; target D = 0.32.
name: chain_41_link
structure:
  links:
    - {length: 0.1, mass: 0.4964, inertia: 0.0004100, com_from_a: 0.494, radius: 0.01}
    - {length: 0.1, mass: 0.4919, inertia: 0.0004049, com_from_a: 0.504, radius: 0.01}
    - {length: 0.1, mass: 0.4900, inertia: 0.0004223, com_from_a: 0.496, radius: 0.01}
    - {length: 0.1, mass: 0.5124, inertia: 0.0004136, com_from_a: 0.508, radius: 0.01}
    - {length: 0.1, mass: 0.5023, inertia: 0.0004221, com_from_a: 0.497, radius: 0.01}
    - {length: 0.1, mass: 0.5057, inertia: 0.0004164, com_from_a: 0.508, radius: 0.01}
    - {length: 0.1, mass: 0.5016, inertia: 0.0004132, com_from_a: 0.498, radius: 0.01}
    - {length: 0.1, mass: 0.4965, inertia: 0.0004007, com_from_a: 0.508, radius: 0.01}
    - {length: 0.1, mass: 0.5069, inertia: 0.0004045, com_from_a: 0.505, radius: 0.01}
    - {length: 0.1, mass: 0.5023, inertia: 0.0004153, com_from_a: 0.505, radius: 0.01}
    - {length: 0.1, mass: 0.5084, inertia: 0.0004243, com_from_a: 0.494, radius: 0.01}
    - {length: 0.1, mass: 0.5048, inertia: 0.0004142, com_from_a: 0.493, radius: 0.01}
    - {length: 0.1, mass: 0.5102, inertia: 0.0004248, com_from_a: 0.491, radius: 0.01}
    - {length: 0.1, mass: 0.4982, inertia: 0.0004180, com_from_a: 0.494, radius: 0.01}
    - {length: 0.1, mass: 0.4897, inertia: 0.0004293, com_from_a: 0.503, radius: 0.01}
    - {length: 0.1, mass: 0.4895, inertia: 0.0004218, com_from_a: 0.491, radius: 0.01}
    - {length: 0.1, mass: 0.5067, inertia: 0.0004107, com_from_a: 0.495, radius: 0.01}
    - {length: 0.1, mass: 0.4900, inertia: 0.0004046, com_from_a: 0.501, radius: 0.01}
    - {length: 0.1, mass: 0.5046, inertia: 0.0004022, com_from_a: 0.493, radius: 0.01}
    - {length: 0.1, mass: 0.5036, inertia: 0.0004013, com_from_a: 0.497, radius: 0.01}
    - {length: 0.1, mass: 0.4868, inertia: 0.0004287, com_from_a: 0.495, radius: 0.01}
    - {length: 0.1, mass: 0.5085, inertia: 0.0004292, com_from_a: 0.504, radius: 0.01}
    - {length: 0.1, mass: 0.4860, inertia: 0.0004250, com_from_a: 0.492, radius: 0.01}
    - {length: 0.1, mass: 0.5110, inertia: 0.0004036, com_from_a: 0.510, radius: 0.01}
    - {length: 0.1, mass: 0.5102, inertia: 0.0004220, com_from_a: 0.502, radius: 0.01}
    - {length: 0.1, mass: 0.4915, inertia: 0.0004043, com_from_a: 0.504, radius: 0.01}
    - {length: 0.1, mass: 0.5068, inertia: 0.0004296, com_from_a: 0.501, radius: 0.01}
    - {length: 0.1, mass: 0.5070, inertia: 0.0004218, com_from_a: 0.500, radius: 0.01}
    - {length: 0.1, mass: 0.4888, inertia: 0.0004250, com_from_a: 0.509, radius: 0.01}
    - {length: 0.1, mass: 0.5051, inertia: 0.0004203, com_from_a: 0.508, radius: 0.01}
    - {length: 0.1, mass: 0.4887, inertia: 0.0004139, com_from_a: 0.506, radius: 0.01}
    - {length: 0.1, mass: 0.5124, inertia: 0.0004283, com_from_a: 0.491, radius: 0.01}
    - {length: 0.1, mass: 0.5057, inertia: 0.0004321, com_from_a: 0.502, radius: 0.01}
    - {length: 0.1, mass: 0.5144, inertia: 0.0004081, com_from_a: 0.509, radius: 0.01}
    - {length: 0.1, mass: 0.4866, inertia: 0.0004146, com_from_a: 0.503, radius: 0.01}
    - {length: 0.1, mass: 0.4945, inertia: 0.0004244, com_from_a: 0.500, radius: 0.01}
    - {length: 0.1, mass: 0.5036, inertia: 0.0004227, com_from_a: 0.503, radius: 0.01}
    - {length: 0.1, mass: 0.5032, inertia: 0.0004137, com_from_a: 0.494, radius: 0.01}
    - {length: 0.1, mass: 0.4905, inertia: 0.0004150, com_from_a: 0.505, radius: 0.01}
    - {length: 0.1, mass: 0.5116, inertia: 0.0004323, com_from_a: 0.506, radius: 0.01}
    - {length: 0.1, mass: 0.5104, inertia: 0.0004092, com_from_a: 0.491, radius: 0.01}
  joints:
    limits_deg: [-170, 170]
    max_rate: 0.5
    max_accel: 0.2
initial:
  joints_deg: [-6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6, -6]
target:
  position: [1.50, -0.40]
control:
  sampling_time: 0.4
  speed: 0.03
  capture_tolerance: 0.005
  time_limit: 180
