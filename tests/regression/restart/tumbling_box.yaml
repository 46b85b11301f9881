# Ellipsoids falling into a box and colliding: contacts with history,
# walls and neighbour rebuilds, so a restart has everything to restore.
name: tumbling-box
materials:
  - {name: m, density: 1500, young: 1.0e6, poisson: 0.3, restitution: 0.5, friction: 0.5}
domain: {lower: [0, 0, 0], upper: [0.03, 0.03, 0.12]}
walls:
  - {type: box, lower: [0, 0, 0], upper: [0.03, 0.03, 0.12], open_faces: [z+], material: m}
particles:
  - {count: 80, semi_axes: [0.0015, 0.0012, 0.003], material: m, region: {lower: [0, 0, 0.01], upper: [0.03, 0.03, 0.12]}}
contact: {model: hertz-mindlin}
# Sorted every third rebuild (sort_min_particles 0), so restarts also
# cover renumbered particles and their carried history.
dem: {end_time: 0.3, settle: {enabled: false}, sort_every_rebuilds: 3, sort_min_particles: 0}
output: {checkpoint_interval: 0.1, monitor_interval: 0.01}
