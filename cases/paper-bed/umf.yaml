# The paper's bed (sec. 3, Table 3): minimum fluidization velocity by Rhodes'
# method (sec. 4.1, Fig. 7). 35,000 ellipsoids of d_v = 4 mm in a column
# 0.252 m wide (x, walls), 0.024 m deep (y, periodic) and 1.008 m high (z),
# gas grid 21 x 2 x 84 (12 mm cells). The particles fall from a layer that
# reaches 0.6 m (DESIGN.md errata), settle without gas, then the inlet
# superficial velocity rises from 0.3 to 1.7 m/s in steps of 0.1 m/s every
# 0.1 s and the umf-ramp observer finds U_mf from the pressure drop between a
# probe just above the distributor and one above the bed surface.
#
# This deck is AR = 2.0 (Table 3: a = b = 1.58, c = 3.16 mm). The aspect
# ratio is the only thing that changes between the four beds: pass the
# semi-axes of aspect_ratios.csv with
#   --set 'particles.0.semi_axes=[a, b, c]'
# (scripts/run-cases paper does). Settings and their reasons: README.md.
name: paper-bed-umf
description: Yang, Hu & Zhang bed, 35,000 ellipsoids d_v = 4 mm, U_mf ramp 0.3-1.7 m/s
materials:
  # Table 3; the walls are of the same material.
  - {name: ellipsoid, density: 1450, young: 1.0e7, poisson: 0.3, restitution: 0.6, friction: 0.4}
domain: {lower: [0, 0, 0], upper: [0.252, 0.024, 1.008], periodic: [y]}
walls:
  - {type: box, material: ellipsoid, lower: [0, 0, 0], upper: [0.252, 0.024, 1.008], open_faces: [y-, y+]}
particles:
  # Poured at random into the column below 0.6 m (as many as fit every
  # 0.12 s, about 20% solid by volume), falling onto the floor.
  - {count: 35000, semi_axes: [0.00158, 0.00158, 0.00316], material: ellipsoid,
     insertion: pour, pour_interval: 0.12,
     region: {lower: [0, 0, 0.0], upper: [0.252, 0.024, 0.6]}}
dem:
  end_time: 1.5
  rayleigh_fraction: 0.2
  settle: {speed_threshold: 0.02, max_time: 1.5}
gas:
  density: 1.205
  viscosity: 1.8e-5
  cells: [21, 2, 84]
  boundaries:
    # x faces: no-slip walls (the default); y periodic as the particles.
    y_min: {type: periodic}
    y_max: {type: periodic}
    z_min:
      type: inlet
      schedule:
        - {time: 0.0, velocity: [0, 0, 0.3]}
        - {time: 0.1, velocity: [0, 0, 0.4]}
        - {time: 0.2, velocity: [0, 0, 0.5]}
        - {time: 0.3, velocity: [0, 0, 0.6]}
        - {time: 0.4, velocity: [0, 0, 0.7]}
        - {time: 0.5, velocity: [0, 0, 0.8]}
        - {time: 0.6, velocity: [0, 0, 0.9]}
        - {time: 0.7, velocity: [0, 0, 1.0]}
        - {time: 0.8, velocity: [0, 0, 1.1]}
        - {time: 0.9, velocity: [0, 0, 1.2]}
        - {time: 1.0, velocity: [0, 0, 1.3]}
        - {time: 1.1, velocity: [0, 0, 1.4]}
        - {time: 1.2, velocity: [0, 0, 1.5]}
        - {time: 1.3, velocity: [0, 0, 1.6]}
        - {time: 1.4, velocity: [0, 0, 1.7]}
    z_max: {type: outlet, pressure: 0}
  time: {dt: 2.0e-4}
coupling:
  # Eq. 14 read as Di Felice (1994) wrote it (exponent m = 2): it agrees
  # with Ergun's packed bed; the exponent as printed (m = 1) gives U_mf 28-41%
  # below the paper's for AR 0.75-2.0 (README.md, "Which reading of eq. 14").
  drag: {model: holzer-sommerfeld, voidage_form: di-felice-1994}
observers:
  # Lower probe in the first cell above the distributor, upper one above the
  # settled bed (~0.32 m) and below any surface the ramp lifts it to.
  - {model: umf-ramp, name: umf, every: 0.001, lower: [0.126, 0.012, 0.006], upper: [0.126, 0.012, 0.75]}
  - {model: bed-height, name: bed_height, every: 0.01}
output: {monitor_interval: 0.01, progress_interval: 60, snapshot_interval: 0.1, checkpoint_interval: 0.1}
