# The paper's bed (sec. 3, Table 3) bubbling at U = 2 U_mf (sec. 4.2-4.3,
# Figs. 8-16, Table 4): 35,000 ellipsoids of d_v = 4 mm in a column 0.252 m
# wide (x, walls), 0.024 m deep (y, periodic) and 1.008 m high (z), gas grid
# 21 x 2 x 84. The main phase starts from the bed that umf.yaml settled
# (--set dem.initial_state=RUN_DIR; without it the deck pours and settles its
# own bed) and the gas enters at 2 U_mf from t = 0.
#
# This deck is AR = 2.0 at 2 x 0.975 m/s (the paper's U_mf). Other aspect
# ratios and velocities by override, as scripts/run-cases paper does:
#   --set 'particles.0.semi_axes=[a, b, c]'          (aspect_ratios.csv)
#   --set 'gas.boundaries.z_min.velocity=[0, 0, U]'  (2 x the measured U_mf)
#   --set dem.initial_state=RUN_DIR                  (the umf run of that AR)
# Settings and their reasons: README.md.
name: paper-bed-bubbling
description: Yang, Hu & Zhang bed, 35,000 ellipsoids d_v = 4 mm, bubbling at U = 2 U_mf
materials:
  - {name: ellipsoid, density: 1450, young: 1.0e7, poisson: 0.3, restitution: 0.6, friction: 0.4}
domain: {lower: [0, 0, 0], upper: [0.252, 0.024, 1.008], periodic: [y]}
walls:
  - {type: box, material: ellipsoid, lower: [0, 0, 0], upper: [0.252, 0.024, 1.008], open_faces: [y-, y+]}
particles:
  - {count: 35000, semi_axes: [0.00158, 0.00158, 0.00316], material: ellipsoid,
     insertion: pour, pour_interval: 0.12,
     region: {lower: [0, 0, 0.0], upper: [0.252, 0.024, 0.6]}}
dem:
  end_time: 10.0
  rayleigh_fraction: 0.2
  settle: {speed_threshold: 0.02, max_time: 1.5}
gas:
  density: 1.205
  viscosity: 1.8e-5
  cells: [21, 2, 84]
  boundaries:
    y_min: {type: periodic}
    y_max: {type: periodic}
    z_min: {type: inlet, velocity: [0, 0, 1.95]}
    z_max: {type: outlet, pressure: 0}
  time: {dt: 2.0e-4}
coupling:
  # Eq. 14 read as Di Felice (1994) wrote it (exponent m = 2): it agrees
  # with Ergun's packed bed; the exponent as printed (m = 1) gives U_mf 28-41%
  # below the paper's for AR 0.75-2.0 (README.md, "Which reading of eq. 14").
  drag: {model: holzer-sommerfeld, voidage_form: di-felice-1994}
observers:
  # Sec. 4.2: time-averaged fields from t = 1 s (after the start-up, ~0.5 s
  # in the paper), profiles at H = 0.2 and 0.4 m (Figs. 10-12).
  - {model: time-average, name: time_average, every: 0.01, start: 1.0, profile_heights: [0.2, 0.4]}
  # Sec. 4.2, Figs. 13 and 15: two colours by height (the lower and upper
  # halves of the settled bed), the paper's three sampling-cell sizes.
  - model: lacey
    name: lacey
    every: 0.02
    by: height
    average_from: 1.0
    cell_sizes:
      - {size: [0.0168, 0.02, 0.0168], label: fine}
      - {size: [0.02, 0.02, 0.02], label: medium}
      - {size: [0.0223, 0.02, 0.0223], label: coarse}
  # Sec. 4.3, Fig. 16, Table 4: eq. 26 for windows dt of 0.02 to 0.5 s (the
  # paper does not state dt; the report plots D against dt).
  - {model: dispersion, name: dispersion_dt0.02, every: 0.02, window: 0.02, average_from: 1.0}
  - {model: dispersion, name: dispersion_dt0.05, every: 0.01, window: 0.05, average_from: 1.0}
  - {model: dispersion, name: dispersion_dt0.1, every: 0.01, window: 0.1, average_from: 1.0}
  - {model: dispersion, name: dispersion_dt0.2, every: 0.02, window: 0.2, average_from: 1.0}
  - {model: dispersion, name: dispersion_dt0.5, every: 0.05, window: 0.5, average_from: 1.0}
  - model: pressure-probes
    name: pressure
    every: 0.001
    average_from: 1.0
    probes:
      - {name: bottom, point: [0.126, 0.012, 0.006]}
      - {name: top, point: [0.126, 0.012, 1.002]}
    drops:
      - {name: bed, lower: bottom, upper: top}
  - {model: bed-height, name: bed_height, every: 0.01, average_from: 1.0}
output: {monitor_interval: 0.01, progress_interval: 60, snapshot_interval: 0.05, checkpoint_interval: 0.25}
