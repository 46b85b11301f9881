# Hopper discharge of oblate ellipsoids (paper sec. 2.6, Table 1; experiment
# of Liu et al.): a flat-bottom column 290 x 55 x 1000 mm (x, y, z) with a
# 54 x 55 mm orifice at the bottom centre. 5500 chocolate-candy ellipsoids,
# 2a = 2b = 13.56 mm, 2c = 7.19 mm, 1338 kg/m^3, poured to about 0.43 m,
# settled, then the orifice opens.
# Run: scripts/run-cases hopper (or sqdem run cases/hopper-liu/ellipsoids.yaml --out runs/hopper-ellipsoids)
# NOTE (2026-12-22): the orifice's rim is modelled since b56db1c (dem/walls.hpp); before it a
# particle straddling the rim sank into the plate and, since the blow-up guard, stopped this run
# ~0.05 s after opening. With the rim both cases run their 12 s, but discharge much faster than
# reports/hopper (written before the rim): from the same settled bed the spheres keep 0.421 of
# their mass at 4 s against 0.617 without the rim (guard off); one run each gives 0.75 (spheres)
# and 0.84 kg/s (ellipsoids) against Beverloo's 0.41. Not yet understood; reports/hopper is not
# regenerated until it is.
name: hopper-liu-ellipsoids
description: Flat-bottom hopper discharge of 5500 oblate ellipsoids (Table 1)
materials:
  - {name: candy, density: 1338, young: 1.0e7, poisson: 0.29, restitution: 0.5, friction: 0.5}
  - {name: perspex, density: 1190, young: 1.0e7, poisson: 0.29, restitution: 0.5, friction: 0.5}
domain: {lower: [-0.145, -0.0275, -0.3], upper: [0.145, 0.0275, 1.0]}
walls:
  - {type: plane, point: [-0.145, 0, 0], normal: [1, 0, 0], material: perspex}
  - {type: plane, point: [0.145, 0, 0], normal: [-1, 0, 0], material: perspex}
  - {type: plane, point: [0, -0.0275, 0], normal: [0, 1, 0], material: perspex}
  - {type: plane, point: [0, 0.0275, 0], normal: [0, -1, 0], material: perspex}
  - type: rectangle
    point: [0, 0, 0]
    normal: [0, 0, 1]
    u_axis: [1, 0, 0]
    half_extents: [0.145, 0.0275]
    material: perspex
    orifice: {centre: [0, 0], half_extents: [0.027, 0.0275], open_at: 0.0}
particles:
  - name: candy
    count: 5500
    semi_axes: [0.00678, 0.00678, 0.003595]
    material: candy
    region: {lower: [-0.145, -0.0275, 0.45], upper: [0.145, 0.0275, 0.98]}
    insertion: pour
    pour_interval: 0.25
    velocity: [0, 0, -1.0]
contact: {model: hertz-mindlin}
dem:
  rayleigh_fraction: 0.2
  end_time: 12.0
  # Particles leave the scene 3 cm below the outlet: in free fall they move
  # more than the half skin every few steps, and a 20 cm drop made neighbour
  # rebuilds cost 4x the whole discharge (measured: 56 vs 229 steps/s).
  delete_below_z: -0.03
  settle: {speed_threshold: 0.005, max_time: 3.0, check_interval: 0.02}
output: {monitor_interval: 0.02, progress_interval: 30}
observers:
  - {model: hopper-discharge, name: hopper, every: 0.02, outlet_z: 0.0}
