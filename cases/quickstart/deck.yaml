# Quick start: a small pseudo-2D bubbling fluidized bed of 2400 prolate
# ellipsoids (AR 2, d_v = 1.5 mm, 1000 kg/m^3) in a slab 30 mm wide, 7.5 mm
# deep and 120 mm high, gas grid 10 x 2 x 40 (3 x 3.75 x 3 mm cells, about
# 2 d_v). Front and back (y) are periodic, as in the paper's sec. 3, so the
# thin bed does not jam between two close walls; the sides (x) are walls. The
# particles are poured in and settle without gas; the gas then ramps up in
# 50 ms steps to U = 0.6 m/s superficial (about 2-3 U_mf with this drag law),
# so that the bed does not lift as one plug, and runs for 0.45 s in all.
# About 1.5 minutes on 2 cores (measured 90 s, 43 s of it fill and settle).
# scripts/demo runs it and draws a snapshot and the pressure drop against the
# bed weight into runs/quickstart/.
# Run: sqdem run cases/quickstart/deck.yaml --out runs/quickstart
name: quickstart
description: pseudo-2D bubbling bed of 2400 AR 2 prolate ellipsoids
materials:
  # Soft (Y = 0.12 MPa, as the Mueller bed of Table 2) for a large DEM step;
  # e and mu as Table 2 (with mu = 0.3 the ellipsoid bed rose as one plug).
  - {name: beads, density: 1000, young: 1.2e5, poisson: 0.33, restitution: 0.9, friction: 0.1}
domain: {lower: [0, 0, 0], upper: [0.03, 0.0075, 0.12], periodic: [y]}
walls:
  - {type: box, material: beads, lower: [0, 0, 0], upper: [0.03, 0.0075, 0.12], open_faces: [y-, y+]}
particles:
  # Semi-axes a = b = 0.595 mm, c = 1.19 mm: d_v = 2 (abc)^(1/3) = 1.5 mm.
  - {count: 2400, semi_axes: [0.000595, 0.000595, 0.00119], material: beads,
     insertion: pour, pour_interval: 0.04,
     region: {lower: [0, 0, 0], upper: [0.03, 0.0075, 0.115]}}
dem:
  end_time: 0.45
  rayleigh_fraction: 0.2
  settle: {speed_threshold: 0.02, max_time: 0.5}
gas:
  density: 1.225
  viscosity: 1.8e-5
  cells: [10, 2, 40]
  boundaries:
    # x_min, x_max: no-slip walls (the default)
    y_min: {type: periodic}
    y_max: {type: periodic}
    z_min:
      type: inlet  # superficial velocity, ramped up
      schedule:
        - {time: 0.0, velocity: [0, 0, 0.2]}
        - {time: 0.05, velocity: [0, 0, 0.3]}
        - {time: 0.1, velocity: [0, 0, 0.4]}
        - {time: 0.15, velocity: [0, 0, 0.5]}
        - {time: 0.2, velocity: [0, 0, 0.6]}
    z_max: {type: outlet, pressure: 0}
  time: {dt: 2.4e-4}  # 4 DEM steps
coupling:
  drag: {model: holzer-sommerfeld}
  sub_boxes: [3, 3, 5]  # more points along the long body axis
observers:
  - model: pressure-probes
    name: pressure
    every: 0.002
    average_from: 0.25
    # Bottom and top cell centres (probes clamp there): the drop over the
    # whole bed, to compare with its weight per area.
    probes:
      - {name: bottom, point: [0.015, 0.00375, 0.0]}
      - {name: top, point: [0.015, 0.00375, 0.12]}
    drops:
      - {name: bed, lower: bottom, upper: top}
  - {model: bed-height, name: bed_height, every: 0.005, average_from: 0.25}
output: {monitor_interval: 0.005, progress_interval: 15, snapshot_interval: 0.05}
