"""Report of the paper's study (Yang, Hu & Zhang, secs. 3-4): see tools/paper_report.py.

One job per module: physics (shape, bed voidage, Ergun / Wen-Yu), runs (finding and reading the run
directories), figures (particle drawing helpers), umf (sec. 4.1, Fig. 7), bubbling (secs. 4.1-4.3,
Figs. 8-16, Table 4, D against the window), report (the markdown, the run table, results.json).
"""
