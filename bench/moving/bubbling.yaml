# Moving-bed benchmark (a), bench/moving/run.sh: the periodic slice of the
# paper's bed (cases/paper-bed/bubbling.yaml with slice.set: 48 x 24 mm,
# periodic in x and y, 2000 particles of d_v = 4 mm, 1450 kg/m^3, Y = 1e7 Pa,
# Table 3 properties, gas grid 4 x 2 x 84, Di Felice drag) at U = 2 U_mf
# (U_mf = 0.97 m/s measured on this slice, reports/paper-bed-slice). The
# script starts it from a bubbling bed (dem.initial_state = a checkpoint
# taken 0.5 s after the gas was switched on) and times a short main phase.
# Only the observers whose figures the run-time-against-error table reads.
name: bench-moving-bubbling
materials:
  - {name: ellipsoid, density: 1450, young: 1.0e7, poisson: 0.3, restitution: 0.6, friction: 0.4}
domain: {lower: [0, 0, 0], upper: [0.048, 0.024, 1.008], periodic: [x, y]}
walls:
  - {type: box, material: ellipsoid, lower: [0, 0, 0], upper: [0.048, 0.024, 1.008],
     open_faces: [x-, x+, y-, y+]}
particles:
  - {count: 2000, semi_axes: [0.00158, 0.00158, 0.00316], material: ellipsoid,
     insertion: pour, pour_interval: 0.12,
     region: {lower: [0, 0, 0.0], upper: [0.048, 0.024, 0.6]}}
dem:
  end_time: 0.1
  rayleigh_fraction: 0.2
  settle: {speed_threshold: 0.02, max_time: 1.5}
gas:
  density: 1.205
  viscosity: 1.8e-5
  cells: [4, 2, 84]
  boundaries:
    x_min: {type: periodic}
    x_max: {type: periodic}
    y_min: {type: periodic}
    y_max: {type: periodic}
    z_min: {type: inlet, velocity: [0, 0, 1.9445]}
    z_max: {type: outlet, pressure: 0}
  time: {dt: 2.0e-4}
coupling:
  drag: {model: holzer-sommerfeld, voidage_form: di-felice-1994}
observers:
  - model: pressure-probes
    name: pressure
    every: 0.001
    probes:
      - {name: bottom, point: [0.024, 0.012, 0.006]}
      - {name: top, point: [0.024, 0.012, 1.002]}
    drops:
      - {name: bed, lower: bottom, upper: top}
  - {model: bed-height, name: bed_height, every: 0.01}
  - {model: dispersion, name: dispersion, every: 0.01, window: 0.02}
output: {monitor_interval: 0.01, progress_interval: 60, snapshot_interval: 0, checkpoint_interval: 0}
