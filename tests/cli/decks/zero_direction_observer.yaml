# An observer plugin whose constructor rejects a zero direction: `check`
# must refuse the deck as `run` does (tests/cli/test_plugins/direction_probe.cpp).
name: zero-direction
materials:
  - {name: glass, density: 2500, young: 1.0e7, poisson: 0.3, restitution: 0.9, friction: 0.3}
domain: {lower: [0, 0, 0], upper: [0.02, 0.02, 0.02], periodic: [x, y]}
particles:
  - {count: 2, semi_axes: [0.002, 0.002, 0.002], material: glass,
     region: {lower: [0, 0, 0.005], upper: [0.02, 0.02, 0.015]}}
dem: {end_time: 0.01, settle: {enabled: false}}
observers:
  - {model: direction-probe, name: probe, every: 0.01, direction: [0, 0, 0]}
