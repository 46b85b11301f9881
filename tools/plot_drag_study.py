#!/usr/bin/python3
"""Plot C_D against Re_p from a drag study run: one panel per shape, one
line per drag law and flow direction. Usage: plot_drag_study.py RUN_DIR"""
import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(run_dir: Path) -> None:
    rows = defaultdict(list)
    shape_info = {}
    with open(run_dir / "monitors" / "drag_study.csv", newline="") as f:
        reader = csv.DictReader(line for line in f if not line.startswith("#"))
        for r in reader:
            rows[(r["shape"], r["model"], r["direction"])].append((float(r["re"]), float(r["cd"])))
            shape_info.setdefault(r["shape"], {})[r["direction"]] = (float(r["sphericity"]),
                                                                    float(r["crosswise_sphericity"]))
    shapes = list(shape_info)
    ncol = 2 if len(shapes) > 1 else 1
    nrow = (len(shapes) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 4.6 * nrow), squeeze=False)
    styles = ["-", "--", ":", "-."]
    for ax, shape in zip(axes.flat, shapes):
        directions = list(shape_info[shape])
        for (s, model, direction), pts in rows.items():
            if s != shape:
                continue
            re, cd = zip(*pts)
            ax.loglog(re, cd, styles[directions.index(direction) % len(styles)],
                      color=f"C{sorted({k[1] for k in rows}).index(model)}",
                      label=f"{model}, {direction}")
        phi = next(iter(shape_info[shape].values()))[0]
        perps = ", ".join(f"{p[1]:.3f}" for p in shape_info[shape].values())
        ax.set_title(f"{shape}: phi = {phi:.3f}, phi_perp = {perps}", fontsize=10)
        ax.set_xlabel("particle Reynolds number Re_p")
        ax.set_ylabel("C_D (referred to pi d_v^2 / 4)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(shapes):]:
        ax.axis("off")
    fig.tight_layout()
    out = run_dir / "drag_study.png"
    fig.savefig(out, dpi=110)
    print(f"plot: wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(Path(sys.argv[1]))
