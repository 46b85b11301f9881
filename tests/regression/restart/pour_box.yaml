# 40 spheres poured into a box, settled, then a short main phase: small
# enough to stop and restart it in every phase (robust_restart_test.sh).
name: pour-box
materials:
  - {name: m, density: 1500, young: 1.0e6, poisson: 0.3, restitution: 0.5, friction: 0.5}
domain: {lower: [0, 0, 0], upper: [0.03, 0.03, 0.06]}
walls:
  - {type: box, lower: [0, 0, 0], upper: [0.03, 0.03, 0.06], open_faces: [z+], material: m}
particles:
  - {count: 40, semi_axes: [0.002, 0.002, 0.002], material: m, insertion: pour, pour_interval: 0.05,
     region: {lower: [0, 0, 0.03], upper: [0.03, 0.03, 0.06]}}
contact: {model: hertz-mindlin}
dem: {end_time: 0.1, settle: {speed_threshold: 0.01, max_time: 0.5}}
output: {checkpoint_interval: 0.1, monitor_interval: 0.01}
observers:
  - {model: bed-height, name: bed, every: 0.01}
