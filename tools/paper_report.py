#!/usr/bin/python3
"""Report of the paper's study (Yang, Hu & Zhang, secs. 3-4): U_mf of ellipsoids of AR 0.5, 0.75, 1.5
and 2.0 by Rhodes' method with both readings of eq. 14 (Fig. 7), their bubbling beds at U = 2 U_mf
(Figs. 8-16, Table 4, D against the window dt of eq. 26), and the cost of every run.

Usage: /usr/bin/python3 tools/paper_report.py REPORT_DIR RUNS_DIR [--commit HASH] [--prefix slice-]
       [--bubbling-prefix wide-]
                                              [--window DT]

Reads RUNS_DIR/<prefix>umf-ar<AR>-<form>/ and RUNS_DIR/<prefix>bubbling-ar<AR>/ (whichever exist and have
finished, i.e. have summary.json) and writes REPORT_DIR/report.md, its figures (PNG) and
REPORT_DIR/results.json. --window fixes the dispersion window of Fig. 16 / Table 4 instead of the rule.
The code is the package tools/paper_bed/ (one job per module).

What each part reads (run directories as written by `sqdem run`):
  Fig. 7a  fig7a_pressure_drop.png   umf runs: summary observers.umf.steps (u_m_s, mean_dp_pa, std_dp_pa),
                                     else monitors/umf_steps.csv
  Fig. 7b  fig7b_umf.png, U_mf table observers.umf.umf_m_s per form; Ergun / Wen-Yu from the semi-axes,
                                     gas and particle density, viscosity (deck.resolved.yaml) and the first
                                     particle snapshot (settled bed: H = 2 <z>, eps = 1 - N V_p / (A H))
  Fig. 8   fig8_ar<AR>.png           bubbling: the last particles/snapshot_*.h5 and fields/fields_<step>.h5
                                     (eps_g of each particle's cell)
  Fig. 9   fig9_ar<AR>.png           monitors/time_average_midplane.csv
  Figs. 10-12 fig10_voidage.png, fig11_u_sz.png, fig12_u_sx.png: the profile CSVs named in summary
                                     observers.time_average.profiles (voidage, U_sz) and the mid-plane CSV's
                                     row on the same cell plane (U_sx)
  Fig. 13  fig13_ar<AR>.png          the snapshot nearest 2.5 s labelled by observers.lacey.label_split_m
                                     (else the first snapshot's median height); monitors/lacey.csv MI_<size>
  Fig. 14  fig14_ar<AR>.png          six snapshots from t = 0 to the end, the same labels
  Fig. 15  fig15_mixing_index.png    monitors/lacey.csv MI_medium; observers.lacey
                                     .mean_mixing_index_by_cell_size.medium (t >= average_from)
  D vs dt  dispersion_window.png     observers.<dispersion observer>.dispersion_m2_s of every dispersion
                                     observer in the deck (window from the deck)
  Fig. 16  fig16_dispersion.png      monitors/<dispersion observer of the chosen window>.csv
  Table 4                            the chosen window's dispersion_m2_s
  pressure table                     observers.pressure.drops.bed (mean_pa, std_pa); weight from the deck
                                     and dem.particles_final
  run table                          summary.json wall_time_s, dem.main_phase_s, settle_time_s,
                                     main_particle_steps_per_s, coupling.timers, mean_pressure_iterations;
                                     log.txt (restarts, progress of unfinished runs)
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
    parser.add_argument("--bubbling-prefix", help="take the bubbling runs from runs of this prefix, e.g. "
                        "'wide-' beside the full-size ramps (default: --prefix)")
    args = parser.parse_args(argv)
    out = report.write(args.report_dir, args.runs_dir, args.prefix, args.commit, args.window, args.bubbling_prefix)
    print(f"paper_report: wrote {out} and {out.parent / 'results.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
