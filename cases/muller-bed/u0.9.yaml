# Mueller et al. (2008) pseudo-2D bubbling bed, the paper's CFD-DEM
# validation (sec. 2.6, Table 2, Fig. 5): 9240 spheres of 1.2 mm in a
# 44 x 10 x 200 mm box (x width, y depth, z height), superficial inlet
# velocity U = 0.9 m/s. u0.6.yaml is the same deck at U = 0.6 m/s.
# Run: sqdem run cases/muller-bed/u0.9.yaml --out runs/muller-u0.9
# (or scripts/run-cases muller, which runs both and writes the report).
# Settings and their reasons: cases/muller-bed/README.md.
name: muller-bed-u0.9
description: Mueller (2008) bubbling bed, 9240 spheres d = 1.2 mm, U = 0.9 m/s
materials:
  # Table 2 (Y = 0.12 MPa as printed, DESIGN.md errata); walls the same.
  - {name: glass, density: 1000, young: 1.2e5, poisson: 0.33, restitution: 0.97, friction: 0.1}
domain: {lower: [0, 0, 0], upper: [0.044, 0.01, 0.2]}
walls:
  - {type: box, material: glass, lower: [0, 0, 0], upper: [0.044, 0.01, 0.2]}
particles:
  # Filled at random in the lower 120 mm (solid fraction ~0.16) and settled
  # without gas; the settled bed is about 32 mm high.
  - {count: 9240, semi_axes: [0.0006, 0.0006, 0.0006], material: glass,
     region: {lower: [0, 0, 0], upper: [0.044, 0.01, 0.12]}}
dem:
  end_time: 1.8
  rayleigh_fraction: 0.2
  skin_fraction: 0.5  # soft, fast particles: fewer neighbour rebuilds
  settle: {speed_threshold: 0.01, max_time: 1.0}
  # Y = 0.12 MPa: a pair meeting at 1.3 m/s (the fastest of the fill) overlaps
  # 0.17 d by Hertz, and the bed under the falling ones more; the default
  # guard (0.2 d) stopped the fill at t = 0.12 s (overlap 0.21 d) since it came in.
  guard: {max_overlap: 0.35}
gas:
  density: 1.225
  viscosity: 1.8e-5
  cells: [15, 3, 68]
  boundaries:
    # x and y faces: no-slip walls (the default).
    z_min: {type: inlet, velocity: [0, 0, 0.9]}  # superficial velocity
    z_max: {type: outlet, pressure: 0}
  time: {dt: 2.4e-4}  # 4 DEM steps (CFL <= ~0.7)
coupling:
  drag: {model: holzer-sommerfeld}
  sub_boxes: [5, 5, 5]
observers:
  - model: time-average
    name: time_average
    every: 0.005
    start: 0.4
    profile_heights: [0.010, 0.0164, 0.020]
  - {model: bed-height, name: bed_height, every: 0.005, average_from: 0.4}
  - model: pressure-probes
    name: pressure
    every: 0.001
    average_from: 0.4
    # Lowest and highest cell centres (the probes clamp there): the drop
    # spans the whole bed and the freeboard above it.
    probes:
      - {name: bottom, point: [0.022, 0.005, 0.0]}
      - {name: top, point: [0.022, 0.005, 0.2]}
    drops:
      - {name: bed, lower: bottom, upper: top}
output: {monitor_interval: 0.005, progress_interval: 20, snapshot_interval: 0.1}
