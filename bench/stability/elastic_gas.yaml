# Elastic bed (bench/stability): 40 frictionless particles with e = 1 in a
# fully periodic box without gravity, four streams crossing: the kinetic
# energy between contacts must stay what it was.
name: stability-elastic
materials:
  - {name: glass, density: 2500, young: 1.0e7, poisson: 0.3, restitution: 1.0, friction: 0.0}
domain: {lower: [0, 0, 0], upper: [0.06, 0.06, 0.06], periodic: [x, y, z]}
particles:
  - {name: a, count: 10, semi_axes: [0.002, 0.002, 0.002], material: glass,
     region: {lower: [0, 0, 0], upper: [0.06, 0.06, 0.015]}, velocity: [0.3, 0.1, 0]}
  - {name: b, count: 10, semi_axes: [0.002, 0.002, 0.002], material: glass,
     region: {lower: [0, 0, 0.015], upper: [0.06, 0.06, 0.03]}, velocity: [-0.3, 0, 0.1]}
  - {name: c, count: 10, semi_axes: [0.002, 0.002, 0.002], material: glass,
     region: {lower: [0, 0, 0.03], upper: [0.06, 0.06, 0.045]}, velocity: [0, 0.3, -0.1]}
  - {name: d, count: 10, semi_axes: [0.002, 0.002, 0.002], material: glass,
     region: {lower: [0, 0, 0.045], upper: [0.06, 0.06, 0.06]}, velocity: [0.1, -0.3, 0]}
contact: {model: hertz-mindlin}
dem: {end_time: 0.1, gravity: [0, 0, 0], settle: {enabled: false}}
