name: misspelt
drag_study:
  models: [holzer-sommerfeld]
  re_mxa: 100
