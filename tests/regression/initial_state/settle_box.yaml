# Ellipsoids poured into a box and settled, then a short main phase: the bed
# another run starts from with dem.initial_state.
name: settle-box
materials:
  - {name: m, density: 1500, young: 1.0e6, poisson: 0.3, restitution: 0.5, friction: 0.5, rolling_friction: 0.02}
domain: {lower: [0, 0, 0], upper: [0.03, 0.03, 0.12]}
walls:
  - {type: box, lower: [0, 0, 0], upper: [0.03, 0.03, 0.12], open_faces: [z+], material: m}
particles:
  - {count: 80, semi_axes: [0.0015, 0.0012, 0.003], material: m, region: {lower: [0, 0, 0.01], upper: [0.03, 0.03, 0.12]}}
contact: {model: hertz-mindlin}
dem: {end_time: 0.05, settle: {speed_threshold: 0.05, max_time: 1.0}}
output: {checkpoint_interval: 0.05, monitor_interval: 0.01}
