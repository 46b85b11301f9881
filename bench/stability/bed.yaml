# Settled bed (bench/stability): particles poured onto a floor in a box
# periodic in x and y, settled, then run on; its height and deepest overlap
# must hold.
name: stability-bed
materials:
  - {name: glass, density: 2500, young: 1.0e7, poisson: 0.3, restitution: 0.5, friction: 0.3, rolling_friction: 0.02}
domain: {lower: [0, 0, 0], upper: [0.06, 0.06, 0.2], periodic: [x, y]}
walls:
  - {type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: glass}
particles:
  - {count: 200, semi_axes: [0.002, 0.002, 0.002], material: glass,
     region: {lower: [0, 0, 0.006], upper: [0.06, 0.06, 0.1]}}
contact: {model: hertz-mindlin}
dem: {end_time: 0.05, settle: {speed_threshold: 0.005, max_time: 0.6}}
output: {snapshot_interval: 0.05}
