# Drag study: drag coefficient against particle Reynolds number for every
# installed drag law, for a sphere and the paper's ellipsoids (Table 3,
# d_v = 4 mm) with the flow along and across their symmetry axis.
# Run: sqdem run cases/drag-study/deck.yaml --out runs/drag-study
# (python3 tools/plot_drag_study.py runs/drag-study draws C_D against Re_p)
name: drag-study
description: C_D(Re_p) of the drag laws for spheres, paper ellipsoids and a blocky super-quadric
drag_study:
  models: [holzer-sommerfeld, ganser, di-felice, gidaspow]
  shapes:
    - {label: sphere, semi_axes: [0.002, 0.002, 0.002]}
    - {label: prolate AR 2, semi_axes: [0.00158, 0.00158, 0.00316]}
    - {label: oblate AR 0.5, semi_axes: [0.00252, 0.00252, 0.00126]}
    - {label: super-quadric n 4 AR 2, semi_axes: [0.00158, 0.00158, 0.00316], blockiness: [4, 4]}
  directions:
    - {label: flow along axis (body z), vector: [0, 0, 1]}
    - {label: flow across axis (body x), vector: [1, 0, 0]}
  re_min: 0.01
  re_max: 10000
  points: 60
  voidage: 1.0
