# A small bubbling bed for the coupled restart test: 400 spheres, gas grid
# 4 x 2 x 14, checkpoints every 0.05 s of a 0.15 s main phase.
name: coupled-restart
materials:
  - {name: glass, density: 1000, young: 1.2e5, poisson: 0.33, restitution: 0.9, friction: 0.1}
domain: {lower: [0, 0, 0], upper: [0.012, 0.006, 0.04], periodic: [y]}
walls:
  - {type: box, material: glass, lower: [0, 0, 0], upper: [0.012, 0.006, 0.04], open_faces: [y-, y+]}
particles:
  - {count: 400, semi_axes: [0.0006, 0.0006, 0.0006], material: glass,
     region: {lower: [0, 0, 0], upper: [0.012, 0.006, 0.03]}}
dem:
  end_time: 0.15
  settle: {speed_threshold: 0.02, max_time: 0.5}
gas:
  cells: [4, 2, 14]
  boundaries:
    y_min: {type: periodic}
    y_max: {type: periodic}
    z_min: {type: inlet, schedule: [{time: 0, velocity: [0, 0, 0.3]}, {time: 0.07, velocity: [0, 0, 0.6]}]}
    z_max: {type: outlet, pressure: 0}
  time: {dt: 2.4e-4}
coupling:
  drag: {model: holzer-sommerfeld}
observers:
  - {model: bed-height, every: 0.01}
output: {checkpoint_interval: 0.05, snapshot_interval: 0.05, monitor_interval: 0.01}
