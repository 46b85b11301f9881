# Coupled case with stiff drag (bench/stability): 150 um glass beads in air
# at 1.5 x their minimum fluidisation. The gas step is set from the command
# line; with dt_g K / m > 1 the particles' drag relaxes faster than a gas
# step (the run warns and the guard watches the result).
name: stability-stiff-drag
materials:
  - {name: glass, density: 2500, young: 1.0e6, poisson: 0.3, restitution: 0.9, friction: 0.3}
domain: {lower: [0, 0, 0], upper: [0.003, 0.0015, 0.012], periodic: [y]}
walls:
  - {type: box, material: glass, lower: [0, 0, 0], upper: [0.003, 0.0015, 0.012], open_faces: [y-, y+]}
particles:
  - {count: 400, semi_axes: [0.000075, 0.000075, 0.000075], material: glass,
     region: {lower: [0, 0, 0], upper: [0.003, 0.0015, 0.006]}}
dem:
  end_time: 0.05
  settle: {speed_threshold: 0.01, max_time: 0.1}
gas:
  cells: [4, 2, 16]
  boundaries:
    y_min: {type: periodic}
    y_max: {type: periodic}
    z_min: {type: inlet, velocity: [0, 0, 0.03]}
    z_max: {type: outlet, pressure: 0}
  time: {dt: 1e-4}
coupling:
  drag: {model: holzer-sommerfeld}
