# Four steel spheres (r = 2 mm) dropped onto a floor, contact law and
# observer both from out-of-tree plugins. At rest each sinks into the floor
# by delta = m g / k_n (the linear spring of spring-example).
name: resting-spheres
materials:
  - {name: steel, density: 7800, young: 2.0e8, poisson: 0.3, restitution: 0.5, friction: 0.3, rolling_friction: 0.02}
domain: {lower: [0, 0, -0.01], upper: [0.04, 0.04, 0.03], periodic: [x, y]}
walls:
  - {type: plane, material: steel, point: [0, 0, 0], normal: [0, 0, 1]}
particles:
  - {count: 4, semi_axes: [0.002, 0.002, 0.002], material: steel,
     region: {lower: [0, 0, 0.003], upper: [0.04, 0.04, 0.008]}}
contact: {model: spring-example, stiffness: 1000}
dem: {end_time: 0.05, settle: {enabled: true, speed_threshold: 1.0e-4}}
observers:
  - {model: height-example, name: heights, every: 0.01}
