#!/usr/bin/python3
"""Report of the paper's study (Yang, Hu & Zhang, secs. 3-4): U_mf of ellipsoids of AR 0.5, 0.75, 1.5
and 2.0 by Rhodes' method with both readings of eq. 14 (Fig. 7), their bubbling beds at U = 2 U_mf
(Figs. 8-16, Table 4, D against the window dt of eq. 26), and the cost of every run.

Usage: /usr/bin/python3 tools/paper_report.py REPORT_DIR RUNS_DIR [--commit HASH] [--prefix slice-]
                                              [--window DT]

Reads RUNS_DIR/<prefix>umf-ar<AR>-<form>/ and RUNS_DIR/<prefix>bubbling-ar<AR>/ (whichever exist and have
finished, i.e. have summary.json) and writes REPORT_DIR/report.md, its figures (PNG) and
REPORT_DIR/results.json. --window fixes the dispersion window of Fig. 16 / Table 4 instead of the rule.
The code is the package tools/paper_bed/ (one job per module).
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from paper_bed import report  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("report_dir", type=Path)
    parser.add_argument("runs_dir", type=Path)
    parser.add_argument("--commit", help="commit to name in the report (default: this checkout's HEAD)")
    parser.add_argument("--prefix", default="", help="run-name prefix, e.g. 'slice-' for the slice runs")
    parser.add_argument("--window", type=float, help="dispersion window dt [s] for Fig. 16 and Table 4")
    args = parser.parse_args(argv)
    out = report.write(args.report_dir, args.runs_dir, args.prefix, args.commit, args.window)
    print(f"paper_report: wrote {out} and {out.parent / 'results.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
