# The default dispersions (docs/file-formats.md "Dispersion files") with the target velocity's
# scatter twice as wide: sigma 1 mm/s per axis instead of 0.5 mm/s. docs/benchmarks.md "Robust plans".
target_velocity: {distribution: gaussian, sigma: 0.001, truncate: 3}
