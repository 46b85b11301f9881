# The out-of-tree Stokes drag law in a deck: C_D against Re_p for one sphere.
name: stokes-study
drag_study:
  models: [{model: stokes-example, voidage_function: false}]
  re_min: 0.1
  re_max: 10
  points: 3
