#!/usr/bin/python3
"""Hopper discharge report: fraction remaining against time for one or more
runs (the paper's Fig. 4) and their steady rates beside Beverloo's
correlation. Usage: hopper_report.py OUT_PNG RUN_DIR [RUN_DIR ...]
Prints a Markdown table on standard output."""
import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

G = 9.81


def beverloo_rectangular(rho_bulk, length, width, d, c=0.58, k=1.5):
    """Beverloo et al. (1961) with the orifice's hydraulic diameter
    D_h = 4 A / P standing in for a circular orifice:
    W = C rho_b sqrt(g) (D_h - k d)^(5/2)."""
    dh = 4.0 * length * width / (2.0 * (length + width))
    return c * rho_bulk * math.sqrt(G) * max(dh - k * d, 0.0) ** 2.5, dh


def main(out_png, run_dirs):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    rows = []
    for run in map(Path, run_dirs):
        summary = json.loads((run / "summary.json").read_text())
        obs = summary["observers"]["hopper"]
        t, frac = [], []
        with open(run / "monitors" / "hopper.csv") as f:
            for r in csv.DictReader(line for line in f if not line.startswith("#")):
                t.append(float(r["time"]))
                frac.append(float(r["remaining_number_fraction"]))
        ax.plot(t, frac, label=summary["case"])
        rows.append((summary, obs))
    ax.set_xlabel("time after the orifice opens [s]")
    ax.set_ylabel("fraction of particles remaining")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    print("| case | particles | steady rate [kg/s] | Beverloo [kg/s] | ratio | DEM dt [s] | steps | wall time [s] | particle-steps/s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for summary, obs in rows:
        rate = obs["discharge_rate_kg_s"]
        dem = summary["dem"]
        # Bulk density of a random loose packing (solid fraction 0.6 assumed,
        # stated in the report), d_v from the particle mass.
        m = obs["initial_mass_kg"] / max(obs["initial_particles"], 1)
        rho_p = 1338.0
        d = (6.0 * m / (math.pi * rho_p)) ** (1.0 / 3.0)
        bev, dh = beverloo_rectangular(0.6 * rho_p, 0.054, 0.055, d)
        ratio = f"{rate / bev:.2f}" if isinstance(rate, (int, float)) else "-"
        rate_s = f"{rate:.4f}" if isinstance(rate, (int, float)) else str(rate)
        print(f"| {summary['case']} | {obs['initial_particles']} | {rate_s} | {bev:.4f} | {ratio} | "
              f"{dem['dt_s']:.3g} | {dem['steps']} | {summary['wall_time_s']:.0f} | {dem['particle_steps_per_s']:.3g} |")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
