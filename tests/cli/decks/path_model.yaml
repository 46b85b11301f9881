# A model named by a path: refused at the key, nothing is loaded.
name: path-model
drag_study:
  models: [{model: holzer-sommerfeld}, {model: ../../tmp/evil}]
