"""Sec. 4.2: two-colour labelling and the Lacey mixing index (Figs. 13-15)."""
import matplotlib
import numpy as np

from .figures import BLUE, YELLOW, ar_colour, draw_particles, plt, save, snapshot_top
from .runs import load_snapshot, number, read_csv

PAPER_MIXING_TIME = 2.5  # Fig. 13a


def sorted_ars(runs):
    return sorted(runs, key=float)


def lacey(run):
    """(csv columns, summary) of the lacey observer, or (None, {})."""
    path = run.path / "monitors" / f"{run.name_of('lacey')}.csv"
    return (read_csv(path) if path.exists() else None), run.of("lacey")


def cell_labels(d):
    return [c[3:] for c in d if c.startswith("MI_")]


def medium_label(labels):
    """The paper's choice (sec. 4.2): the medium cell; the middle one of the sizes when none is so named."""
    return "medium" if "medium" in labels else (labels[len(labels) // 2] if labels else None)


def mean_mixing_index(run):
    d, s = lacey(run)
    by = s.get("mean_mixing_index_by_cell_size") or {}
    label = medium_label(cell_labels(d) if d else list(by))
    if label is not None and number(by.get(label)) is not None:
        return by[label], label
    if d is not None and label is not None:
        t0 = number(s.get("average_from_s")) or 0.0
        v = d[f"MI_{label}"][(d["time"] >= t0) & np.isfinite(d[f"MI_{label}"])]
        return (float(v.mean()) if len(v) else None), label
    return number(s.get("mean_mixing_index")), label


def height_labels(run):
    """{id: True if the particle started above the split} as the lacey observer's `by: height`: the split
    from summary (label_split_m), else the median centre height of the first snapshot."""
    snaps = run.snapshots()
    if not snaps:
        return None, None
    first = load_snapshot(snaps[0][2])
    split = number(run.of("lacey").get("label_split_m"))
    if split is None:
        split = float(np.median(first["position"][:, 2]))
    return dict(zip(first["id"].tolist(), (first["position"][:, 2] > split).tolist())), split


def draw_labelled(ax, run, data, labels, top):
    upper = np.array([labels.get(i, False) for i in data["id"].tolist()])
    colours = np.where(upper[:, None], np.array(matplotlib.colors.to_rgba(YELLOW)), np.array(matplotlib.colors.to_rgba(BLUE)))
    draw_particles(ax, data, colours, run.lower, run.upper, top)


def fig13(run, report_dir):
    labels, split = height_labels(run)
    d, s = lacey(run)
    if labels is None and d is None:
        return None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 5.5), gridspec_kw={"width_ratios": [1, 2]})
    if labels is not None:
        t, _, path = run.snapshot_near(PAPER_MIXING_TIME)
        data = load_snapshot(path)
        draw_labelled(a1, run, data, labels, snapshot_top(data, run.upper[2]))
        a1.set_ylabel("z [m]")
        a1.set_title(f"(a) t = {t:.3g} s: yellow started above z = {split:.3f} m, blue below", fontsize=8)
    if d is not None:
        t0 = number(s.get("average_from_s"))
        for label in cell_labels(d):
            edges = (s.get("cell_edges_m") or {}).get(label)
            text = f"{label}" + (f" ({' x '.join(f'{1e3 * e:.1f}' for e in edges)} mm)" if edges else "")
            a2.plot(d["time"], d[f"MI_{label}"], lw=1.0, label=text)
        if t0:
            a2.axvline(t0, color="grey", ls=":", lw=0.8, label=f"average_from {t0:g} s")
        a2.set_xlabel("t [s]")
        a2.set_ylabel("Lacey mixing index MI [-]")
        a2.set_ylim(-0.05, 1.05)
        a2.grid(alpha=0.3)
        a2.legend(fontsize=8)
        a2.set_title("(b) MI with the three sampling-cell sizes", fontsize=9)
    fig.suptitle(f"Fig. 13, AR {run.ar}: two-colour labelling by height and the sampling-cell size", fontsize=10)
    return save(fig, report_dir / f"fig13_ar{run.ar}.png")


def fig14(run, report_dir, panels=6):
    labels, _ = height_labels(run)
    snaps = run.snapshots()
    if labels is None:
        return None
    t_end = snaps[-1][0]
    chosen = []
    for t in np.linspace(0.0, t_end, panels):
        s = run.snapshot_near(t)
        if s not in chosen:
            chosen.append(s)
    datas = [load_snapshot(p) for _, _, p in chosen]
    top = max(snapshot_top(d, run.upper[2]) for d in datas)
    fig, axes = plt.subplots(1, len(chosen), figsize=(2.0 * len(chosen) + 1, 6), squeeze=False)
    for k, (ax, data) in enumerate(zip(axes[0], datas)):
        draw_labelled(ax, run, data, labels, top)
        ax.set_title(f"t = {data['time']:.3g} s", fontsize=9)
        ax.tick_params(labelsize=7, labelleft=k == 0)
    axes[0][0].set_ylabel("z [m]")
    fig.suptitle(f"Fig. 14, AR {run.ar}: mixing of the two colours (yellow: upper half of the settled bed)",
                 fontsize=10)
    return save(fig, report_dir / f"fig14_ar{run.ar}.png")


def fig15(bubbling, report_dir):
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    means, label_used = {}, None
    for ar in sorted_ars(bubbling):
        d, _ = lacey(bubbling[ar])
        mean, label = mean_mixing_index(bubbling[ar])
        label_used = label_used or label
        if d is not None and label is not None:
            a1.plot(d["time"], d[f"MI_{label}"], lw=1.0, color=ar_colour(ar), label=f"AR {ar}")
        if mean is not None:
            means[ar] = mean
    a1.set_xlabel("t [s]")
    a1.set_ylabel(f"MI ({label_used or 'medium'} cells) [-]")
    a1.set_ylim(-0.05, 1.05)
    a1.grid(alpha=0.3)
    if a1.get_legend_handles_labels()[0]:
        a1.legend(fontsize=8)
    a1.set_title("(a) mixing index against time", fontsize=9)
    fit = None
    if means:
        x = np.array([float(a) for a in means])
        y = np.array(list(means.values()))
        a2.plot(x, y, "ko", label="mean over t >= average_from")
        degree = min(2, len(x) - 1)
        coeffs = np.polyfit(x, y, degree)
        xs = np.linspace(min(x.min(), 0.5), max(x.max(), 2.0), 100)
        terms = " + ".join(f"{c:.4g} AR^{degree - k}" if degree - k > 1 else (f"{c:.4g} AR" if degree - k == 1 else f"{c:.4g}")
                           for k, c in enumerate(coeffs))
        a2.plot(xs, np.polyval(coeffs, xs), "C3-", lw=1.0, label=f"degree-{degree} fit: {terms}")
        fit = (degree, coeffs.tolist(), terms)
        a2.legend(fontsize=7)
    a2.set_xlabel("aspect ratio AR [-]")
    a2.set_ylabel("mean MI [-]")
    a2.grid(alpha=0.3)
    a2.set_title("(b) mean mixing index against AR, polynomial fit", fontsize=9)
    fig.suptitle("Fig. 15: mixing index at different ARs", fontsize=10)
    return save(fig, report_dir / "fig15_mixing_index.png"), means, fit
