#!/usr/bin/python3
"""Gas pressure drop over a fluidized bed against time, with the bed's
weight per cross-section area as the reference a fluidized bed carries.

Usage: plot_pressure_drop.py RUN_DIR [RUN_DIR ...] [--observer pressure] [--drop bed] [-o FILE]

Reads monitors/<observer>.csv (a pressure-probes observer) and the run's
deck.resolved.yaml. The reference is the buoyant weight
    W / A = sum_p V_p (rho_p - rho_g) g / A,
A the area of the domain normal to z, V_p from the semi-axes and exponents of
the latest particle snapshot (super-quadric volume, Jaklic et al. 2000:
V = 2 a b c e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2), e1 = 2/n1, e2 = 2/n2). The
probes clamp to the outermost cell centres, so a probe at the bottom sits
half a cell above the distributor and misses the particles below it; the
dashed line is the weight of the particles whose centre lies above the lower
probe, averaged over the snapshots of the averaging window.

The PNG goes to RUN_DIR/pressure_drop.png unless -o is given (with several
runs -o is required). As a module: reference(run_dir, ...) and
plot(run_dirs, output, ...).
"""
import argparse
import csv
import math
import sys
from pathlib import Path

import h5py
import numpy as np
import yaml
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

G = 9.81


def read_csv(path):
    """Columns of an sqdem monitor CSV (header, then a '#' units row) as float arrays (text columns as strings)."""
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))

    def column(k):
        try:
            return np.array([float(r[k]) for r in rows])
        except ValueError:
            return np.array([r[k] for r in rows])

    return {k: column(k) for k in (rows[0].keys() if rows else [])}


def superquadric_volume(semi_axes, exponents):
    """Volumes (N) of super-quadrics with semi-axes (N x 3) and exponents n1, n2 (N x 2)."""
    a = np.asarray(semi_axes, dtype=float)
    n = np.asarray(exponents, dtype=float)

    def beta(x, y):
        return np.array([math.gamma(p) * math.gamma(q) / math.gamma(p + q) for p, q in zip(x, y)])

    e1, e2 = 2.0 / n[:, 0], 2.0 / n[:, 1]
    return 2.0 * a[:, 0] * a[:, 1] * a[:, 2] * e1 * e2 * beta(e1 / 2 + 1, e1) * beta(e2 / 2, e2 / 2)


def snapshots(run_dir):
    return sorted((Path(run_dir) / "particles").glob("snapshot_*.h5"))


def reference(run_dir, observer="pressure", drop="bed"):
    """(W/A over all particles, W/A above the lower probe or None, lower-probe height, average_from)."""
    run_dir = Path(run_dir)
    deck = yaml.safe_load((run_dir / "deck.resolved.yaml").read_text())
    lo, hi = np.array(deck["domain"]["lower"]), np.array(deck["domain"]["upper"])
    area = (hi[0] - lo[0]) * (hi[1] - lo[1])
    rho_g = float(deck["gas"]["density"])
    densities = {m["name"]: float(m["density"]) for m in deck["materials"]}
    obs = next(o for o in deck.get("observers", []) if o.get("name", o["model"]) == observer)
    d = next(x for x in obs["drops"] if x["name"] == drop)
    lower_point = next(p["point"] for p in obs["probes"] if p["name"] == d["lower"])
    dz = (hi[2] - lo[2]) / float(deck["gas"]["cells"][2])
    z_lower = float(np.clip(lower_point[2], lo[2] + dz / 2, hi[2] - dz / 2))
    average_from = float(obs.get("average_from", 0.0))
    files = snapshots(run_dir)
    if not files:
        return None, None, z_lower, average_from
    # One material per shape in these decks: the group's material by shape index.
    group_density = [densities[g["material"]] for g in deck["particles"]]

    def load(path):
        with h5py.File(path, "r") as f:
            v = superquadric_volume(f["semi_axes"][()], f["exponents"][()])
            shape = f["shape"][()].astype(int)
            rho = np.array([group_density[min(s, len(group_density) - 1)] for s in shape])
            return float(f.attrs["time"]), v * (rho - rho_g) * G / area, f["position"][:, 2]

    t, w, _ = load(files[-1])
    total = float(w.sum())
    above = []
    for path in files:
        t, w, z = load(path)
        if t >= average_from:
            above.append(float(w[z > z_lower].sum()))
    return total, (float(np.mean(above)) if above else None), z_lower, average_from


def plot(run_dirs, output, observer="pressure", drop="bed", labels=None):
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for k, run in enumerate(map(Path, run_dirs)):
        data = read_csv(run / "monitors" / f"{observer}.csv")
        label = labels[k] if labels else run.name
        line, = ax.plot(data["time"], data[drop], lw=0.8, label=f"{label}: p(lower) - p(upper)")
        total, above, z_lower, average_from = reference(run, observer, drop)
        if total is not None:
            ax.axhline(total, color=line.get_color(), ls="-", lw=1.6, alpha=0.6,
                       label=f"{label}: bed weight / area = {total:.0f} Pa")
        if above is not None:
            ax.axhline(above, color=line.get_color(), ls="--", lw=1.2,
                       label=f"{label}: weight above the lower probe (z = {1e3 * z_lower:.1f} mm) = {above:.0f} Pa")
    ax.set_xlabel("time since the gas was switched on [s]")
    ax.set_ylabel("pressure drop [Pa]")
    if total is not None:
        ax.set_ylim(0, 2.5 * total)  # the start-up peak lifts the whole bed and is clipped
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)
    return output


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dirs", type=Path, nargs="+")
    parser.add_argument("--observer", default="pressure", help="name of the pressure-probes observer")
    parser.add_argument("--drop", default="bed", help="name of the pressure drop")
    parser.add_argument("-o", "--output", type=Path, help="PNG file to write")
    args = parser.parse_args(argv)
    if args.output is None and len(args.run_dirs) > 1:
        parser.error("-o is required with several runs")
    out = args.output or args.run_dirs[0] / "pressure_drop.png"
    plot(args.run_dirs, out, args.observer, args.drop)
    for run in args.run_dirs:
        total, above, z_lower, t0 = reference(run, args.observer, args.drop)
        dp = read_csv(run / "monitors" / f"{args.observer}.csv")
        sel = dp["time"] >= t0
        mean = float(np.mean(dp[args.drop][sel])) if sel.any() else float("nan")
        print(f"{run}: mean drop over t >= {t0:g} s = {mean:.1f} Pa; bed weight / area = {total:.1f} Pa"
              + (f"; above the lower probe {above:.1f} Pa" if above is not None else ""))
    print(f"plot_pressure_drop: wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
