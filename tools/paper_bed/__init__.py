"""Report of the paper's study (Yang, Hu & Zhang, secs. 3-4): see tools/paper_report.py.

One job per module:
  physics     ellipsoid surface and sphericity, the settled bed's voidage, Ergun / Wen-Yu U_mf
  runs        finding the run directories and reading deck, summary, log, snapshots, gas fields, CSVs
  figures     drawing helpers: particles as their exact projected ellipses, colours, saving
  umf         sec. 4.1: Fig. 7a, 7b and the U_mf table against the paper and Ergun / Wen-Yu
  fields      Fig. 8 (instantaneous) and Figs. 9-12 (time-averaged fields and profiles)
  mixing      Figs. 13-15 (two-colour labelling, Lacey index)
  dispersion  eq. 26 against its window dt and the choice of dt, Fig. 16
  bubbling    the bubbling section of the report (tables, Table 4, pressure drop against weight)
  report      header, run table, report.md and results.json
"""
