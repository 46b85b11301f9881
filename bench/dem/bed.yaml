# Benchmark bed (bench/dem/run.sh): N particles of d_v = 4 mm poured into a
# box periodic in x and y with a floor, settled, then timed for a fixed
# number of steps. The shape is set from the command line.
name: bench-bed
materials:
  - {name: glass, density: 2500, young: 1.0e7, poisson: 0.3, restitution: 0.5, friction: 0.3}
domain: {lower: [0, 0, 0], upper: [0.1, 0.1, 0.3], periodic: [x, y]}
walls:
  - {type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: glass}
particles:
  - {count: 5000, semi_axes: [0.002, 0.002, 0.002], material: glass,
     region: {lower: [0, 0, 0.02], upper: [0.1, 0.1, 0.14]}, insertion: pour, pour_interval: 0.04}
contact: {model: hertz-mindlin}
dem:
  dt: 3.5e-5
  end_time: 0.07    # 2000 timed steps
  settle: {speed_threshold: 0.01, max_time: 1.0}
output: {progress_interval: 60}
