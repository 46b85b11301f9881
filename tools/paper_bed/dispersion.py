"""Sec. 4.3: eq. 26 against its window dt, the choice of dt, Fig. 16 and Table 4's numbers."""
import math

import numpy as np

from .figures import ar_colour, plt, save
from .runs import PAPER_DISPERSION, number, read_csv

BALLISTIC_SLOPE = 0.5  # d ln D / d ln dt below which D has left the ballistic regime (D ~ dt, slope 1)


def sorted_ars(runs):
    return sorted(runs, key=float)


def dispersion_observers(run):
    """[(window_s, name)] of the run's dispersion observers, shortest window first."""
    out = []
    for o in run.deck.get("observers", []):
        if o.get("model") == "dispersion" and number(o.get("window")) is not None:
            out.append((float(o["window"]), o.get("name", "dispersion")))
    return sorted(out)


def dispersion_means(run, name):
    """{x, y, z} time means of one dispersion observer (summary; else the CSV over t >= average_from)."""
    s = run.observer(name)
    m = s.get("dispersion_m2_s") or {}
    if all(number(m.get(a)) is not None for a in "xyz"):
        return {a: float(m[a]) for a in "xyz"}
    path = run.path / "monitors" / f"{name}.csv"
    if path.exists():
        d = read_csv(path)
        t0 = number(s.get("average_from_s")) or 0.0
        sel = d["time"] >= t0
        if sel.any():
            return {a: float(np.nanmean(d[f"D_{a}"][sel])) for a in "xyz"}
    return None


def window_study(bubbling):
    """Per AR {window: {x, y, z}}, the per-AR choice and slopes, and the common window."""
    study, choice, slopes = {}, {}, {}
    for ar in sorted_ars(bubbling):
        run = bubbling[ar]
        per = {}
        for window, name in dispersion_observers(run):
            m = dispersion_means(run, name)
            if m is not None:
                per[window] = m
        study[ar] = per
        ws = sorted(w for w in per if per[w]["z"] > 0)
        s = [math.log(per[ws[k]]["z"] / per[ws[k - 1]]["z"]) / math.log(ws[k] / ws[k - 1]) for k in range(1, len(ws))]
        slopes[ar] = list(zip(ws[1:], s))
        left = [w for w, v in slopes[ar] if v < BALLISTIC_SLOPE]
        if left:
            choice[ar] = (left[0], "left")
        elif ws:
            choice[ar] = (ws[-1], "ballistic" if len(ws) > 1 else "only")
    common = max((c[0] for c in choice.values()), default=None)
    return study, choice, slopes, common


def fig_dispersion_window(study, report_dir, common):
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, axis in zip(axes, "xyz"):
        for ar, per in study.items():
            ws = sorted(per)
            if ws:
                ax.loglog(ws, [per[w][axis] for w in ws], "o-", color=ar_colour(ar), label=f"AR {ar}")
        for ar, (dx, dy, dz) in PAPER_DISPERSION.items():
            ax.axhline({"x": dx, "y": dy, "z": dz}[axis], color=ar_colour(ar), ls=":", lw=0.8)
        allw = sorted({w for per in study.values() for w in per})
        if allw and any(study.values()):
            ref = np.array([allw[0], allw[-1]])
            first = [per[allw[0]][axis] for per in study.values() if allw[0] in per and per[allw[0]][axis] > 0]
            if first:
                ax.loglog(ref, np.median(first) * ref / ref[0], "k--", lw=0.8, label="D ~ dt (ballistic)")
        if common:
            ax.axvline(common, color="grey", lw=0.8, label=f"chosen dt = {common:g} s")
        ax.set_xlabel("window dt [s]")
        ax.set_ylabel(f"time-mean D_{axis} [m^2/s]")
        ax.grid(alpha=0.3, which="both")
        ax.set_title(f"D_{axis} (dotted: paper's Table 4)", fontsize=9)
    if axes[2].get_legend_handles_labels()[0]:
        axes[2].legend(fontsize=7)
    fig.suptitle("Eq. 26 against its window dt", fontsize=10)
    fig.tight_layout()
    return save(fig, report_dir / "dispersion_window.png")


def fig16(bubbling, report_dir, window):
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for ar in sorted_ars(bubbling):
        run = bubbling[ar]
        name = next((n for w, n in dispersion_observers(run) if abs(w - window) < 1e-12), None)
        if name is None or not (run.path / "monitors" / f"{name}.csv").exists():
            continue
        d = read_csv(run.path / "monitors" / f"{name}.csv")
        for k, (ax, axis) in enumerate(zip(axes, "xyz")):
            ax.plot(d["time"], d[f"D_{axis}"], lw=0.9, color=ar_colour(ar), label=f"AR {ar}")
            if ar in PAPER_DISPERSION:
                ax.axhline(PAPER_DISPERSION[ar][k], color=ar_colour(ar), ls=":", lw=0.9,
                           label=f"AR {ar}, paper's Table 4")
    for ax, axis, letter in zip(axes, "xyz", "abc"):
        ax.set_yscale("log")  # this code's and the paper's values can be orders of magnitude apart
        ax.set_ylabel(f"D_{axis} [m^2/s]")
        ax.grid(alpha=0.3)
        ax.set_title(f"({letter}) D_{axis}", fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s] (end of the window)")
    fig.suptitle(f"Fig. 16: dispersion coefficients (eq. 26) against time, window dt = {window:g} s", fontsize=10)
    fig.tight_layout()
    return save(fig, report_dir / "fig16_dispersion.png")


def window_sentence(choice, slopes, study, common, override):
    """The generated justification of dt."""
    parts = []
    for ar, (w, why) in choice.items():
        if why == "left":
            s = dict(slopes[ar])[w]
            parts.append(f"AR {ar}: {w:g} s (slope {s:.2f} into it)")
        elif why == "ballistic":
            parts.append(f"AR {ar}: none; D_z still grows like dt up to the longest window {w:g} s, which is used "
                         "and is then a lower bound")
        else:
            parts.append(f"AR {ar}: only one window ({w:g} s) has results")
    text = (f"Eq. 26 is ballistic at short windows (the displacement is v dt, so D = <v^2> dt / 2 grows like dt: "
            f"slope 1 on the log-log plot) and saturates once the displacement reaches the size of the bed or of "
            f"the bubbles' circulation (slope 0, then falling like 1/dt when bounded). Rule: per AR, the shortest "
            f"window at which D_z has left the ballistic regime, i.e. where d ln D_z / d ln dt from the window "
            f"before has dropped below {BALLISTIC_SLOPE}; the report uses the largest of these over the ARs, so "
            f"that every AR is past the ballistic regime at it. Per AR: {'; '.join(parts)}. ")
    if override is not None:
        text += (f"The window was set on the command line to {override:g} s (the rule gives "
                 f"{'no window' if common is None else f'{common:g} s'}).")
    elif common is not None:
        text += f"Chosen: dt = {common:g} s."
    return text
