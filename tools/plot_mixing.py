#!/usr/bin/python3
"""Plot the mixing and dispersion monitors of an sqdem run.

Usage: plot_mixing.py RUN_DIR

Every monitors/<name>.csv written by a `lacey` observer (columns MI_<size>)
gives RUN_DIR/<name>_mixing_index.png: MI against time, one line per
sampling-cell size (paper Fig. 13b / 15a). Every CSV written by a
`dispersion` observer (columns D_x, D_y, D_z) gives
RUN_DIR/<name>_dispersion.png: D_x, D_y, D_z against time in three panels
(paper Fig. 16). When summary.json holds the observer's time averages they
are drawn as dashed lines from `average_from` on.
"""
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sqdem_monitors import observer_summary, read_monitor  # noqa: E402


def plot_mixing(run_dir: Path, name: str, data: dict) -> Path:
    summary = observer_summary(run_dir, name)
    means = summary.get("mean_mixing_index_by_cell_size") or {}
    start = summary.get("average_from_s", 0.0)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for column in (c for c in data if c.startswith("MI_")):
        label = column[3:]
        (line,) = ax.plot(data["time"], data[column], label=f"cells {label}")
        mean = means.get(label)
        if isinstance(mean, (int, float)) and math.isfinite(mean) and data["time"]:
            ax.hlines(mean, max(start, data["time"][0]), data["time"][-1], colors=line.get_color(),
                      linestyles="--", linewidth=1.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("Lacey mixing index MI [-]")
    ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"{name}: MI = (sigma0^2 - S^2) / (sigma0^2 - sigma_r^2)")
    out = run_dir / f"{name}_mixing_index.png"
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def plot_dispersion(run_dir: Path, name: str, data: dict) -> Path:
    summary = observer_summary(run_dir, name)
    means = summary.get("dispersion_m2_s") or {}
    start = summary.get("average_from_s", 0.0)
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 7.2), sharex=True)
    for ax, axis in zip(axes, "xyz"):
        ax.plot(data["time"], data[f"D_{axis}"], label=f"D_{axis}")
        mean = means.get(axis)
        if isinstance(mean, (int, float)) and data["time"]:
            ax.hlines(mean, max(start, data["time"][0]), data["time"][-1], colors="k", linestyles="--",
                      linewidth=1.0, label=f"mean {mean:.3g} m^2/s")
        ax.set_ylabel(f"D_{axis} [m^2/s]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right")
    axes[-1].set_xlabel("t [s]")
    window = data.get("window", [None])[0] if data.get("window") else None
    axes[0].set_title(f"{name}: solid dispersion coefficients" + (f", window {window:g} s" if window else ""))
    out = run_dir / f"{name}_dispersion.png"
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def main(run_dir: Path) -> int:
    monitors = sorted((run_dir / "monitors").glob("*.csv"))
    written = []
    for path in monitors:
        data = read_monitor(path)
        if "time" not in data:
            continue
        if any(c.startswith("MI_") for c in data):
            written.append(plot_mixing(run_dir, path.stem, data))
        elif all(f"D_{a}" in data for a in "xyz"):
            written.append(plot_dispersion(run_dir, path.stem, data))
    if not written:
        print(f"no lacey or dispersion monitors in {run_dir / 'monitors'}", file=sys.stderr)
        return 1
    for out in written:
        print(out)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(Path(sys.argv[1])))
