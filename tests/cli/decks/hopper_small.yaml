# 30 spheres poured into a flat-bottom hopper whose orifice spans the
# floor but for a 2.5 mm rim on each side: the main phase discharges every particle below
# dem.delete_below_z (a success, not a blow-up); robustness_test.sh also
# runs it with a time step so large that particles tunnel through the floor.
name: hopper-small
materials:
  - {name: m, density: 1500, young: 1.0e6, poisson: 0.3, restitution: 0.5, friction: 0.3}
domain: {lower: [-0.03, -0.01, -0.05], upper: [0.03, 0.01, 0.1]}
walls:
  - {type: plane, point: [-0.03, 0, 0], normal: [1, 0, 0], material: m}
  - {type: plane, point: [0.03, 0, 0], normal: [-1, 0, 0], material: m}
  - {type: plane, point: [0, -0.01, 0], normal: [0, 1, 0], material: m}
  - {type: plane, point: [0, 0.01, 0], normal: [0, -1, 0], material: m}
  - type: rectangle
    point: [0, 0, 0]
    normal: [0, 0, 1]
    u_axis: [1, 0, 0]
    half_extents: [0.03, 0.01]
    material: m
    orifice: {centre: [0, 0], half_extents: [0.0275, 0.01], open_at: 0.0}
particles:
  - {count: 30, semi_axes: [0.002, 0.002, 0.002], material: m,
     region: {lower: [-0.03, -0.01, 0.005], upper: [0.03, 0.01, 0.06]}}
contact: {model: hertz-mindlin}
dem: {end_time: 1.0, delete_below_z: -0.02, settle: {speed_threshold: 0.02, max_time: 0.5}}
observers:
  - {model: hopper-discharge, name: hopper, every: 0.05, outlet_z: 0.0}
