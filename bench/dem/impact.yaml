# One particle hits the floor along its body z axis (a central impact), no
# gravity: restitution = sqrt(KE_after / KE_before) from monitors/dem.csv.
name: bench-impact
materials:
  - {name: glass, density: 2500, young: 1.0e7, poisson: 0.3, restitution: 0.5, friction: 0.3}
domain: {lower: [-0.05, -0.05, -0.01], upper: [0.05, 0.05, 0.05]}
walls:
  - {type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: glass}
particles:
  - {count: 1, semi_axes: [0.002, 0.002, 0.002], material: glass, orientation: fixed,
     region: {lower: [-0.004, -0.004, 0.0045], upper: [0.004, 0.004, 0.0125]}, velocity: [0, 0, -0.5]}
contact: {model: hertz-mindlin}
dem: {end_time: 0.03, gravity: [0, 0, 0], settle: {enabled: false}}
output: {monitor_interval: 0.0005}
