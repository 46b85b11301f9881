#!/usr/bin/python3
"""Plot the minimum-fluidization ramp of an sqdem run (paper Fig. 7a).

Usage: plot_umf.py RUN_DIR [--name NAME]

Reads what a `umf-ramp` observer named NAME (default `umf`) wrote:
monitors/NAME.csv (every sample: time, U, dp), monitors/NAME_steps.csv (per
velocity step: U, mean_dp, std_dp, samples_kept) and, when present,
summary.json's observers.NAME (fit_intercept_pa, fit_slope_pa_s_m,
plateau_pa, umf_m_s). Writes RUN_DIR/NAME_umf.png: the samples as faint
dots, the step means with their standard deviation, the least-squares
packed-bed line, the fluidized plateau and U_mf where they meet.
"""
import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sqdem_monitors import observer_summary, read_monitor  # noqa: E402


def number(value):
    """A finite float from a summary entry, or None (null, missing, text)."""
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def plot_umf(run_dir: Path, name: str) -> Path:
    steps_file = run_dir / "monitors" / f"{name}_steps.csv"
    if not steps_file.exists():
        raise FileNotFoundError(f"{steps_file} not found: is there a umf-ramp observer named '{name}'?")
    steps = read_monitor(steps_file)
    samples_file = run_dir / "monitors" / f"{name}.csv"
    samples = read_monitor(samples_file) if samples_file.exists() else {}
    summary = observer_summary(run_dir, name)

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    if samples.get("U"):
        ax.plot(samples["U"], samples["dp"], ".", color="0.75", markersize=2, label="samples")
    ax.errorbar(steps["U"], steps["mean_dp"], yerr=steps["std_dp"], fmt="o", color="C0", capsize=3,
                label="step mean (kept samples) +- std")
    intercept, slope = number(summary.get("fit_intercept_pa")), number(summary.get("fit_slope_pa_s_m"))
    plateau, umf = number(summary.get("plateau_pa")), number(summary.get("umf_m_s"))
    u_max = max(steps["U"]) if steps["U"] else 1.0
    if intercept is not None and slope is not None:
        u_end = umf if umf is not None else u_max
        ax.plot([0.0, u_end], [intercept, intercept + slope * u_end], "-", color="C1",
                label=f"packed bed: {intercept:.3g} + {slope:.4g} U Pa")
    if plateau is not None:
        ax.axhline(plateau, color="C2", linestyle="--", label=f"plateau {plateau:.4g} Pa")
    if umf is not None:
        ax.axvline(umf, color="C3", linestyle=":", label=f"U_mf = {umf:.4g} m/s")
        if plateau is not None:
            ax.plot([umf], [plateau], "s", color="C3")
    ax.set_xlabel("inlet superficial velocity U [m/s]")
    ax.set_ylabel("pressure drop [Pa]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    title = f"{name}: Rhodes' method"
    if umf is None and summary.get("reason"):
        title += " (no U_mf)"
        print(f"{name}: no U_mf: {summary['reason']}", file=sys.stderr)
    ax.set_title(title)
    out = run_dir / f"{name}_umf.png"
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path, help="run directory (holds monitors/ and summary.json)")
    parser.add_argument("--name", default="umf", help="name of the umf-ramp observer (default: umf)")
    args = parser.parse_args()
    try:
        print(plot_umf(args.run_dir, args.name))
    except FileNotFoundError as e:
        print(e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
