# The observer-resume test's bed (observer_resume_test.sh): coupled_bed.yaml's
# 400 spheres under a six-step inlet ramp of 0.03 s each, read by the
# umf-ramp observer (its summary is a fit over every step of the phase) and
# by bed-height (which starts again at a restart). Checkpoints every 0.03 s.
name: umf-ramp-resume
materials:
  - {name: glass, density: 1000, young: 1.2e5, poisson: 0.33, restitution: 0.9, friction: 0.1}
domain: {lower: [0, 0, 0], upper: [0.012, 0.006, 0.04], periodic: [y]}
walls:
  - {type: box, material: glass, lower: [0, 0, 0], upper: [0.012, 0.006, 0.04], open_faces: [y-, y+]}
particles:
  - {count: 400, semi_axes: [0.0006, 0.0006, 0.0006], material: glass,
     region: {lower: [0, 0, 0], upper: [0.012, 0.006, 0.03]}}
dem:
  end_time: 0.18
  settle: {speed_threshold: 0.02, max_time: 0.5}
gas:
  cells: [4, 2, 14]
  boundaries:
    y_min: {type: periodic}
    y_max: {type: periodic}
    z_min:
      type: inlet
      schedule:
        - {time: 0.0, velocity: [0, 0, 0.05]}
        - {time: 0.03, velocity: [0, 0, 0.1]}
        - {time: 0.06, velocity: [0, 0, 0.15]}
        - {time: 0.09, velocity: [0, 0, 0.2]}
        - {time: 0.12, velocity: [0, 0, 0.3]}
        - {time: 0.15, velocity: [0, 0, 0.4]}
    z_max: {type: outlet, pressure: 0}
  time: {dt: 2.4e-4}
coupling:
  drag: {model: holzer-sommerfeld}
observers:
  - {model: umf-ramp, name: umf, every: 0.0024, lower: [0.006, 0.003, 0.0015], upper: [0.006, 0.003, 0.035]}
  - {model: bed-height, name: bed, every: 0.01}
output: {checkpoint_interval: 0.03, monitor_interval: 0.01}
