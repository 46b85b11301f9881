"""Secs. 4.1-4.3 on the bubbling runs at U = 2 U_mf: Figs. 8-16, Table 4, D against the window dt,
the bed's pressure drop against its weight."""
import math

import matplotlib
import numpy as np

from . import physics
from .figures import BLUE, YELLOW, ar_colour, colour_bar, draw_particles, plt, save, snapshot_top
from .runs import ASPECT_RATIOS, PAPER_DISPERSION, load_snapshot, number, read_csv

HEIGHTS = (0.2, 0.4)  # Figs. 10-12
PAPER_MIXING_TIME = 2.5  # Fig. 13a
BALLISTIC_SLOPE = 0.5  # d ln D / d ln dt below which D has left the ballistic regime (D ~ dt, slope 1)


def sorted_ars(runs):
    return sorted(runs, key=float)


# ---- time averages (Figs. 9-12) --------------------------------------------------------------------
def midplane(run):
    """Time-averaged fields of the y mid-plane on the (nz, nx) cell grid, or None."""
    name = run.observer("time_average").get("name", "time_average")
    path = run.path / "monitors" / f"{name}_midplane.csv"
    if not path.exists():
        return None
    d = read_csv(path)
    xs, zs = np.unique(d["x"]), np.unique(d["z"])
    out = {"x": xs, "z": zs}
    ix, iz = np.searchsorted(xs, d["x"]), np.searchsorted(zs, d["z"])
    for key in ("voidage", "solid_velocity_x", "solid_velocity_z"):
        grid = np.full((len(zs), len(xs)), np.nan)
        grid[iz, ix] = d[key]
        out[key] = grid
    return out


def profile(run, height):
    """(x, voidage, U_sz, U_sx, plane) across the width on the cell plane holding `height`: voidage and U_sz
    from the time_average profile CSV (y-averaged), U_sx from the mid-plane CSV's row on that plane."""
    entries = run.observer("time_average").get("profiles") or []
    entry = next((e for e in entries if number(e.get("height_m")) is not None
                  and abs(e["height_m"] - height) < 1e-9 and e.get("file")), None)
    if entry is None or not (run.path / entry["file"]).exists():
        return None
    d = read_csv(run.path / entry["file"])
    plane = int(entry.get("plane", int(math.floor((height - run.lower[2]) / run.grid()[1][2]))))
    usx = np.full(len(d["x"]), np.nan)
    m = midplane(run)
    if m is not None and plane < len(m["z"]) and len(m["x"]) == len(d["x"]):
        usx = m["solid_velocity_x"][plane]
    return d["x"], d["voidage"], d["solid_velocity_z"], usx, plane


def fig9(run, report_dir):
    m = midplane(run)
    if m is None:
        return None
    dx, dz = np.diff(m["x"]).mean() if len(m["x"]) > 1 else 1.0, np.diff(m["z"]).mean() if len(m["z"]) > 1 else 1.0
    xe = np.concatenate([m["x"] - dx / 2, [m["x"][-1] + dx / 2]])
    ze = np.concatenate([m["z"] - dz / 2, [m["z"][-1] + dz / 2]])
    fig, axes = plt.subplots(1, 3, figsize=(11, 7.5))
    panels = [("voidage", "(a) voidage [-]", "jet", None),
              ("solid_velocity_z", "(b) U_sz [m/s]", "coolwarm", "sym"),
              ("solid_velocity_x", "(c) U_sx [m/s]", "coolwarm", "sym")]
    # Show the bed and the splash zone: up to where the voidage has reached 0.99 across the width.
    rows = np.where(np.nanmin(m["voidage"], axis=1) < 0.99)[0]
    ztop = min(ze[-1], ze[rows.max() + 1] + 0.1) if len(rows) else ze[-1]
    for ax, (key, label, cmap, sym) in zip(axes, panels):
        v = m[key]
        if sym:
            lim = float(np.nanmax(np.abs(v))) if np.isfinite(v).any() else 1.0
            norm = matplotlib.colors.Normalize(-lim, lim)
        else:
            norm = matplotlib.colors.Normalize(float(np.nanmin(v)), 1.0)
        mesh = ax.pcolormesh(xe, ze, np.ma.masked_invalid(v), cmap=cmap, norm=norm)
        ax.set_ylim(ze[0], ztop)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_title(label, fontsize=9)
        colour_bar(fig, ax, mesh, label.split(" ", 1)[1])
    axes[0].set_ylabel("z [m]")
    ta = run.observer("time_average")
    fig.suptitle(f"Fig. 9, AR {run.ar}: time-averaged fields in the central slice (y-average of the middle "
                 f"rows), t = {ta.get('first_sample_s', float('nan')):.3g}-{ta.get('last_sample_s', float('nan')):.3g} s, "
                 f"{ta.get('samples', '?')} samples; white: no particle visited", fontsize=9)
    return save(fig, report_dir / f"fig9_ar{run.ar}.png")


def fig10_12(bubbling, report_dir):
    files = []
    specs = [(10, 1, "time-averaged voidage [-]", "voidage"), (11, 2, "time-averaged U_sz [m/s]", "U_sz"),
             (12, 3, "time-averaged U_sx [m/s]", "U_sx")]
    for number_, column, ylabel, tag in specs:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
        for ax, h, letter in zip(axes, HEIGHTS, "ab"):
            for ar in sorted_ars(bubbling):
                p = profile(bubbling[ar], h)
                if p is None:
                    continue
                ax.plot(p[0], p[column], "o-", color=ar_colour(ar), markersize=3, label=f"AR {ar}")
            if tag != "voidage":
                ax.axhline(0, color="grey", lw=0.6)
            ax.set_xlabel("x [m]")
            ax.set_title(f"({letter}) H = {h:g} m", fontsize=9)
            ax.grid(alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
        axes[0].set_ylabel(ylabel)
        fig.suptitle(f"Fig. {number_}: time-averaged {tag} across the width", fontsize=10)
        fig.tight_layout()
        files.append(save(fig, report_dir / f"fig{number_}_{tag.lower()}.png"))
    return files


# ---- instantaneous fields (Fig. 8) ------------------------------------------------------------------
def cell_voidage(run, data):
    """Each particle's cell voidage from fields/fields_<step>.h5; else a centre-binned estimate
    1 - (solid volume of the centres in the cell) / (cell volume). Returns (values, source)."""
    lower, spacing, cells = run.grid()
    ijk = np.clip(np.floor((data["position"] - lower) / spacing).astype(int), 0, cells - 1)
    field = run.gas_field(data["step"])
    if field is not None:
        eps = field["eps_g"]
        return eps[ijk[:, 2], ijk[:, 1], ijk[:, 0]], "the gas solver's DPVM voidage (fields/)"
    counts = np.zeros(cells[::-1])
    np.add.at(counts, (ijk[:, 2], ijk[:, 1], ijk[:, 0]), 1.0)
    eps = 1.0 - counts * run.particle_volume() / np.prod(spacing)
    return eps[ijk[:, 2], ijk[:, 1], ijk[:, 0]], "centre binning (no gas field at this step)"


def fig8(run, report_dir):
    snaps = run.snapshots()
    if not snaps:
        return None, None
    data = load_snapshot(snaps[-1][2])
    eps, source = cell_voidage(run, data)
    top = snapshot_top(data, run.upper[2])
    fig, axes = plt.subplots(1, 3, figsize=(11, 6.5))
    vmax = float(np.abs(data["velocity"][:, [0, 2]]).max()) if len(eps) else 1.0
    panels = [(eps, "(a) voidage of the cell [-]", plt.get_cmap("jet"), matplotlib.colors.Normalize(min(0.35, eps.min() if len(eps) else 0.35), 1.0)),
              (data["velocity"][:, 0], "(b) U_sx [m/s]", plt.get_cmap("coolwarm"), matplotlib.colors.Normalize(-vmax, vmax)),
              (data["velocity"][:, 2], "(c) U_sz [m/s]", plt.get_cmap("coolwarm"), matplotlib.colors.Normalize(-vmax, vmax))]
    for ax, (values, label, cmap, norm) in zip(axes, panels):
        draw_particles(ax, data, cmap(norm(values)), run.lower, run.upper, top)
        ax.set_title(label, fontsize=9)
        colour_bar(fig, ax, matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), label.split(" ", 1)[1].rsplit(" ", 1)[-1])
    axes[0].set_ylabel("z [m]")
    fig.suptitle(f"Fig. 8, AR {run.ar}: t = {data['time']:.3g} s, {len(eps)} particles, front view (x-z, along y)",
                 fontsize=10)
    return save(fig, report_dir / f"fig8_ar{run.ar}.png"), (data["time"], source)


# ---- mixing (Figs. 13-15) ---------------------------------------------------------------------------
def lacey(run):
    """(csv columns, summary) of the lacey observer, or (None, {})."""
    path = run.path / "monitors" / "lacey.csv"
    return (read_csv(path) if path.exists() else None), run.observer("lacey")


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
    split = number(run.observer("lacey").get("label_split_m"))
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
    for ax, data in zip(axes[0], datas):
        draw_labelled(ax, run, data, labels, top)
        ax.set_title(f"t = {data['time']:.3g} s", fontsize=9)
        ax.tick_params(labelsize=7)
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


# ---- dispersion (Fig. 16, Table 4, D against dt) -----------------------------------------------------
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
        for ax, axis in zip(axes, "xyz"):
            ax.plot(d["time"], d[f"D_{axis}"], lw=0.9, color=ar_colour(ar), label=f"AR {ar}")
    for ax, axis, letter in zip(axes, "xyz", "abc"):
        ax.set_ylabel(f"D_{axis} [m^2/s]")
        ax.grid(alpha=0.3)
        ax.set_title(f"({letter}) D_{axis}", fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s] (end of the window)")
    fig.suptitle(f"Fig. 16: dispersion coefficients (eq. 26) against time, window dt = {window:g} s", fontsize=10)
    fig.tight_layout()
    return save(fig, report_dir / "fig16_dispersion.png")


# ---- pressure drop against weight --------------------------------------------------------------------
def pressure_check(run):
    """(mean drop, std, weight per area N V_p (rho_p - rho_g) g / A, average_from) of the bed drop."""
    s = run.observer("pressure")
    drop = (s.get("drops") or {}).get("bed") or {}
    n = run.particles()
    weight = n * run.particle_volume() * (run.rho_p - run.rho_g) * physics.G / run.area if n else None
    return number(drop.get("mean_pa")), number(drop.get("std_pa")), weight, number(s.get("average_from_s"))


# ---- the section -------------------------------------------------------------------------------------
def f(v, fmt="{:.3g}"):
    return "-" if v is None else fmt.format(v)


def guarded(L, what, fn, *args):
    """Run one figure; a failure becomes a line in the report (and a traceback on stderr), not a crash."""
    import sys
    import traceback
    try:
        return fn(*args)
    except Exception as e:
        traceback.print_exc(file=sys.stderr)
        L.append(f"*{what} could not be drawn: {type(e).__name__}: {e}*")
        L.append("")
        return None


def section(bubbling, report_dir, window_override=None, slice_run=False, measured_umf=None):
    """Markdown lines, per-AR results and the dispersion window used. measured_umf: {ar: U_mf of the ramp
    with the bubbling run's drag reading}."""
    measured_umf = measured_umf or {}
    L = ["## 2. Bubbling bed at U = 2 U_mf (secs. 4.1-4.3)", ""]
    results = {ar: {} for ar in bubbling}
    L.append("The bubbling runs are meant to run at 2 x the U_mf this code measures (the ramp with the same drag "
             "reading); the table gives the inlet velocity against both U_mf.")
    L.append("")
    L.append("| AR | run | inlet U [m/s] | U / measured U_mf | U / paper's U_mf | voidage_form | simulated [s] | particles |")
    L.append("|---|---|---|---|---|---|---|---|")
    from .runs import PAPER_UMF
    for ar in ASPECT_RATIOS + [a for a in sorted_ars(bubbling) if a not in ASPECT_RATIOS]:
        run = bubbling.get(ar)
        if run is None:
            L.append(f"| {ar} | not run | | | | | | |")
            continue
        inlet = run.deck["gas"]["boundaries"]["z_min"]
        u = number(inlet.get("velocity", [0, 0, None])[2])
        ratio = u / PAPER_UMF[ar] if u is not None and ar in PAPER_UMF else None
        umf = measured_umf.get((ar, run.form))
        own = u / umf if u is not None and umf else None
        L.append(f"| {ar} | `{run.name}` | {f(u, '{:.3f}')} | {f(own, '{:.2f}')} | {f(ratio, '{:.2f}')} | {run.form} | "
                 f"{f(run.simulated_s(), '{:.2f}')} | {run.particles()} |")
    L.append("")
    if not bubbling:
        L.append("No bubbling run has finished: Figs. 8-16 and Table 4 are not drawn.")
        L.append("")
        return L, results, None
    if slice_run:
        L.append("These are slice runs, periodic in x: there are no side walls, so the core-annulus structure of "
                 "Figs. 9-12 (up in the centre, down at the walls) cannot form; read the profiles as the slice's "
                 "means, not as the paper's.")
        L.append("")

    # Bed pressure drop against the weight.
    L.append("### Pressure drop of the bubbling bed against its weight")
    L.append("")
    L.append("| AR | mean drop p(bottom) - p(top) [Pa] | std [Pa] | averaged from [s] | weight / area N m g (1 - rho_g/rho_p) / A [Pa] | drop / weight |")
    L.append("|---|---|---|---|---|---|")
    for ar in sorted_ars(bubbling):
        mean, std, weight, t0 = pressure_check(bubbling[ar])
        L.append(f"| {ar} | {f(mean, '{:.1f}')} | {f(std, '{:.1f}')} | {f(t0, '{:g}')} | {f(weight, '{:.1f}')} | "
                 f"{f(mean / weight if mean is not None and weight else None, '{:.3f}')} |")
    L.append("")
    L.append("The lower probe sits in the first cell above the distributor (half a cell up), so the particles "
             "below it are not carried by the measured drop; a fluidized bed gives a ratio a little below 1.")
    L.append("")

    # Fig. 8 / 9 per AR.
    L.append("### Flow patterns (Figs. 8, 9)")
    L.append("")
    for ar in sorted_ars(bubbling):
        run = bubbling[ar]
        out = guarded(L, f"Fig. 8 of AR {ar}", fig8, run, report_dir)
        if out and out[0]:
            L.append(f"![Fig. 8 AR {ar}]({out[0]})")
            L.append("")
            L.append(f"Fig. 8, AR {ar}: the last snapshot (t = {out[1][0]:.3g} s); each particle is its exact projected "
                     f"ellipse, coloured by the voidage of its cell from {out[1][1]}, and by its horizontal and "
                     "vertical velocity.")
            L.append("")
        else:
            L.append(f"Fig. 8, AR {ar}: no particle snapshot.")
            L.append("")
        name = guarded(L, f"Fig. 9 of AR {ar}", fig9, run, report_dir)
        if name:
            L.append(f"![Fig. 9 AR {ar}]({name})")
            L.append("")
        else:
            L.append(f"Fig. 9, AR {ar}: no time-averaged fields (the time_average observer writes them at the end "
                     f"of a run that sampled after its start, {f(number(run.observer_deck('time_average') and run.observer_deck('time_average').get('start')), '{:g}')} s).")
            L.append("")
    L.append("Fig. 9 reads `monitors/time_average_midplane.csv` (time_average observer): voidage as the mean of the "
             "cell values, the solid velocity per cell as sum V_p v_p / sum V_p over the particles whose centre was "
             "in the cell, over the samples of the averaging window; with 2 cells in y the mid-plane is the mean "
             "of both rows.")
    L.append("")

    L.append("### Profiles across the width at H = 0.2 and 0.4 m (Figs. 10-12)")
    L.append("")
    names = guarded(L, "Figs. 10-12", fig10_12, bubbling, report_dir) or []
    for name in names:
        L.append(f"![{name}]({name})")
        L.append("")
    L.append("Voidage and U_sz: `monitors/time_average_profile_z200.csv` / `_z400.csv` (y-averaged on the cell "
             "plane holding the height); U_sx: the mid-plane CSV's row on the same plane (the profile CSV has no "
             "horizontal velocity).")
    L.append("")
    for ar in sorted_ars(bubbling):
        rows = []
        for h in HEIGHTS:
            p = profile(bubbling[ar], h)
            if p is not None:
                x, eps, usz, usx, plane = p
                w = bubbling[ar].upper[0] - bubbling[ar].lower[0]
                centre = np.abs(x - (bubbling[ar].lower[0] + w / 2)) <= w / 6
                walls = np.zeros_like(centre)
                walls[:2] = walls[-2:] = True
                rows.append(f"H = {h:g} m: voidage centre third {np.nanmean(eps[centre]):.3f} / two wall columns "
                            f"{np.nanmean(eps[walls]):.3f}, U_sz {np.nanmean(usz[centre]):+.3f} / {np.nanmean(usz[walls]):+.3f} m/s")
        if rows:
            L.append(f"- AR {ar}: " + "; ".join(rows))
    L.append("")

    # Mixing.
    L.append("### Solid mixing (Figs. 13-15)")
    L.append("")
    for ar in sorted_ars(bubbling):
        for fig, what in ((fig13, "Fig. 13"), (fig14, "Fig. 14")):
            name = guarded(L, f"{what} of AR {ar}", fig, bubbling[ar], report_dir)
            if name:
                L.append(f"![{what} AR {ar}]({name})")
            else:
                L.append(f"{what}, AR {ar}: no snapshots or lacey monitor.")
            L.append("")
    out = guarded(L, "Fig. 15", fig15, bubbling, report_dir)
    if out:
        name, means, fit = out
        L.append(f"![Fig. 15]({name})")
        L.append("")
        L.append("| AR | mean MI (medium cells) | averaged from [s] | samples averaged | mean MI fine / coarse |")
        L.append("|---|---|---|---|---|")
        for ar in sorted_ars(bubbling):
            mean, label = mean_mixing_index(bubbling[ar])
            s = bubbling[ar].observer("lacey")
            by = s.get("mean_mixing_index_by_cell_size") or {}
            n = (s.get("samples_averaged_by_cell_size") or {}).get(label)
            L.append(f"| {ar} | {f(mean, '{:.3f}')} | {f(number(s.get('average_from_s')), '{:g}')} | {n if n is not None else '-'} "
                     f"| {f(number(by.get('fine')), '{:.3f}')} / {f(number(by.get('coarse')), '{:.3f}')} |")
            results[ar]["mean_mixing_index"] = mean
        L.append("")
        if fit:
            L.append(f"Fit of the mean MI against AR (Fig. 15b), degree {fit[0]} (min(2, ARs - 1)): MI = {fit[2]}. "
                     "The paper finds the lower mean MI at the higher sphericity (AR 0.75 and 1.5).")
            L.append("")
    L.append("Labels as the lacey observer's `by: height`: particles above the median centre height of the first "
             "sample are one component (yellow), the rest the other (blue). MI = (sigma0^2 - S^2) / (sigma0^2 - "
             "sigma_r^2) (eqs. 23-24); the mean MI is that of the medium cells (the paper's choice).")
    L.append("")

    # Dispersion.
    L.append("### Solid dispersion (Fig. 16, Table 4) and the window dt of eq. 26")
    L.append("")
    study, choice, slopes, common = window_study(bubbling)
    window = window_override if window_override is not None else common
    if any(study.values()):
        name = guarded(L, "D against dt", fig_dispersion_window, study, report_dir, window)
        if name:
            L.append(f"![D against the window]({name})")
            L.append("")
        allw = sorted({w for per in study.values() for w in per})
        L.append("| AR | " + " | ".join(f"dt = {w:g} s: D_x / D_y / D_z [m^2/s]" for w in allw)
                 + " | d ln D_z / d ln dt between windows |")
        L.append("|---|" + "---|" * len(allw) + "---|")
        for ar, per in study.items():
            cells = [" / ".join(f"{per[w][a]:.3g}" for a in "xyz") if w in per else "not run" for w in allw]
            sl = ", ".join(f"{v:.2f} (to {w:g} s)" for w, v in slopes.get(ar, []))
            L.append(f"| {ar} | " + " | ".join(cells) + f" | {sl or '-'} |")
        L.append("")
        L.append(window_sentence(choice, slopes, study, common, window_override))
        L.append("")
    else:
        L.append("No dispersion observer has results: Fig. 16 and Table 4 are not drawn.")
        L.append("")
    if window is not None:
        name = guarded(L, "Fig. 16", fig16, bubbling, report_dir, window)
        if name:
            L.append(f"![Fig. 16]({name})")
            L.append("")
        L.append(f"**Table 4**: time-averaged dispersion coefficients (eq. 26, window dt = {window:g} s, averaged over "
                 "t >= average_from), against the paper's.")
        L.append("")
        L.append("| | " + " | ".join(f"AR = {ar}" for ar in ASPECT_RATIOS) + " |")
        L.append("|---|" + "---|" * len(ASPECT_RATIOS))
        for k, (axis, scale) in enumerate((("x", 1e-3), ("y", 1e-5), ("z", 1e-2))):
            ours, paper = [], []
            for ar in ASPECT_RATIOS:
                m = study.get(ar, {}).get(window)
                ours.append("not run" if m is None else f"{m[axis] / scale:.4f}")
                paper.append(f"{PAPER_DISPERSION[ar][k] / scale:.4f}")
            L.append(f"| D_{axis} (10^{int(round(math.log10(scale)))} m^2/s), this code | " + " | ".join(ours) + " |")
            L.append(f"| D_{axis} (10^{int(round(math.log10(scale)))} m^2/s), paper | " + " | ".join(paper) + " |")
        L.append("")
        for ar in sorted_ars(bubbling):
            m = study.get(ar, {}).get(window)
            results[ar]["dispersion_m2_s"] = m
            if m is not None:
                order = "D_z > D_x > D_y" if m["z"] > m["x"] > m["y"] else "not D_z > D_x > D_y"
                L.append(f"- AR {ar}: {order} (the paper's order in a pseudo-2D bed); D_z / D_x = {m['z'] / m['x']:.1f}.")
        L.append("")
    return L, results, window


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
        text += f"The window was set on the command line to {override:g} s (the rule gives {common:g} s)."
    elif common is not None:
        text += f"Chosen: dt = {common:g} s."
    return text
