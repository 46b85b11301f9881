# bench/distributed/observers_memory.sh: 10,000 spheres (d = 4 mm; the script
# also runs 100,000 of d = 2 mm)
# filled at t = 0 into a box periodic in x and y with a floor, no settling,
# falling for 0.02 s while lacey, dispersion, bed-height and
# hopper-discharge sample every 2 ms.
name: mem-bed-10k
materials:
  - {name: glass, density: 2500, young: 1.0e7, poisson: 0.3, restitution: 0.5, friction: 0.3}
domain: {lower: [0, 0, 0], upper: [0.1, 0.1, 0.3], periodic: [x, y]}
walls:
  - {type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: glass}
particles:
  - {count: 10000, semi_axes: [0.002, 0.002, 0.002], material: glass,
     region: {lower: [0, 0, 0.01], upper: [0.1, 0.1, 0.29]}}
contact: {model: hertz-mindlin}
dem:
  dt: 3.5e-5
  end_time: 0.02
  settle: {enabled: false}
output: {progress_interval: 60, monitor_interval: 0.002}
observers:
  - {model: bed-height, name: bed, every: 0.002}
  - {model: hopper-discharge, name: above, every: 0.002, outlet_z: 0.1}
  - {model: lacey, name: lacey, every: 0.002, cell_sizes: [{size: [0.02, 0.02, 0.02]}]}
  - {model: dispersion, name: dispersion, every: 0.002, window: 0.004}
