# Moving-bed benchmark (b), bench/moving/run.sh: the hopper of
# cases/hopper-liu/ellipsoids.yaml (5500 oblate ellipsoids, 290 x 55 mm
# column, 54 x 55 mm orifice). The script pours and settles it once per
# shape; each timed run starts from that bed (dem.initial_state) with the
# orifice open and times the first 0.12 s of the discharge (~2600 DEM steps
# for the ellipsoids). Longer discharges of ellipsoids stop at the
# wall-crossing guard here (bench/moving/NOTES.md).
name: bench-moving-hopper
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
  end_time: 0.12
  delete_below_z: -0.03
  settle: {speed_threshold: 0.005, max_time: 1.5, check_interval: 0.02}
  # The orifice's rim is not modelled (dem/walls.hpp): a sphere whose centre
  # is over the opening has no contact with the plate it overlaps, and when
  # it moves back over the plate the overlap it has reached pushes it off at
  # tens of m/s; the overlap guard stops that run 0.05 s after opening
  # (bench/moving/NOTES.md). Off here, so that the discharge can be timed.
  guard: {enabled: false}
output: {monitor_interval: 0.02, progress_interval: 60, checkpoint_interval: 0}
observers:
  - {model: hopper-discharge, name: hopper, every: 0.02, outlet_z: 0.0}
