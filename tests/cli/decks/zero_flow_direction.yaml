# A zero flow direction passes the schema (any 3 reals) but not the study.
name: zero-flow-direction
drag_study:
  models: [{model: holzer-sommerfeld}]
  directions: [{label: none, vector: [0, 0, 0]}]
