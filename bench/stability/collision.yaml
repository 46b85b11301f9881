# Binary collision (bench/stability): two equal particles, body z along the
# line of centres, meet head-on at 2 x 0.5 m/s without gravity or friction.
# restitution = sqrt(KE_after / KE_before) (the centre of mass is at rest).
name: stability-collision
materials:
  - {name: glass, density: 2500, young: 1.0e7, poisson: 0.3, restitution: 0.5, friction: 0.0}
domain: {lower: [-0.05, -0.05, -0.05], upper: [0.05, 0.05, 0.05]}
particles:
  - {name: low, count: 1, semi_axes: [0.002, 0.002, 0.002], material: glass, orientation: fixed,
     region: {lower: [-0.0001, -0.0001, -0.03], upper: [0.0001, 0.0001, -0.0005]}, velocity: [0, 0, 0.5]}
  - {name: high, count: 1, semi_axes: [0.002, 0.002, 0.002], material: glass, orientation: fixed,
     region: {lower: [-0.0001, -0.0001, 0.0005], upper: [0.0001, 0.0001, 0.03]}, velocity: [0, 0, -0.5]}
contact: {model: hertz-mindlin}
dem: {end_time: 0.08, gravity: [0, 0, 0], settle: {enabled: false}}
output: {monitor_interval: 0.001}
