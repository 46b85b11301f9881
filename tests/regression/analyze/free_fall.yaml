# 60 spheres falling freely from rest (no walls, no contacts): the exact
# reference for the dispersion observer, and a run whose snapshots
# `sqdem analyze` must turn into the same observer output.
name: free-fall
materials:
  - {name: glass, density: 2500, young: 1.0e7, poisson: 0.3, restitution: 0.9, friction: 0.3}
domain: {lower: [0, 0, -1], upper: [0.1, 0.1, 0.2], periodic: [x, y]}
particles:
  - {count: 60, semi_axes: [0.002, 0.002, 0.002], material: glass, colour: 0,
     region: {lower: [0, 0, 0.0], upper: [0.1, 0.1, 0.15]}}
contact: {model: hertz-mindlin}
dem: {end_time: 0.1, settle: {enabled: false}}
output: {snapshot_interval: 0.01}
observers:
  - {model: dispersion, name: dispersion, every: 0.01, window: 0.01}
  - {model: lacey, name: lacey, every: 0.02, by: height, min_particles: 1,
     cell_sizes: [{size: [0.1, 0.1, 0.05], label: coarse}]}
