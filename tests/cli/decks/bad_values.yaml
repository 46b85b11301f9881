name: bad values
drag_study:
  models: [{model: gidaspow, switch_voidage: 1.2}]
  shapes:
    - {label: needle, semi_axes: [0.001, -0.001, 0.004]}
  points: 1
