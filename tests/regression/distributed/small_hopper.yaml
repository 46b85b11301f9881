# A small flat-bottomed hopper for the distributed-run test: 600 AR-2
# ellipsoids poured and settled, then an orifice in the floor opens and the
# particles that fall through are deleted 1 cm below it. Pours, settling,
# wall contacts, an orifice rim and deletion, all in 0.3 s of main phase.
name: small-hopper
materials:
  - {name: m, density: 1500, young: 1.0e6, poisson: 0.3, restitution: 0.5, friction: 0.5}
domain: {lower: [-0.02, -0.01, -0.03], upper: [0.02, 0.01, 0.12]}
walls:
  - {type: plane, point: [-0.02, 0, 0], normal: [1, 0, 0], material: m}
  - {type: plane, point: [0.02, 0, 0], normal: [-1, 0, 0], material: m}
  - {type: plane, point: [0, -0.01, 0], normal: [0, 1, 0], material: m}
  - {type: plane, point: [0, 0.01, 0], normal: [0, -1, 0], material: m}
  - type: rectangle
    point: [0, 0, 0]
    normal: [0, 0, 1]
    u_axis: [1, 0, 0]
    half_extents: [0.02, 0.01]
    material: m
    orifice: {centre: [0, 0], half_extents: [0.005, 0.01], open_at: 0.0}
particles:
  - {count: 600, semi_axes: [0.0008, 0.0008, 0.0016], material: m, insertion: pour, pour_interval: 0.05,
     region: {lower: [-0.02, -0.01, 0.03], upper: [0.02, 0.01, 0.12]}}
contact: {model: hertz-mindlin}
dem:
  end_time: 0.3
  delete_below_z: -0.01
  settle: {speed_threshold: 0.02, max_time: 0.5}
output: {checkpoint_interval: 0.1, monitor_interval: 0.01}
observers:
  - {model: bed-height, name: bed, every: 0.01}
