"""Secs. 4.1-4.3 on the bubbling runs at U = 2 U_mf: the section of the report (Figs. 8-16, Table 4, D
against the window dt, the bed's pressure drop against its weight); the figures are drawn by fields.py,
mixing.py and dispersion.py."""
import math

import numpy as np

import plot_pressure_drop  # tools/ is on sys.path (tools/paper_report.py)

from . import physics
from .dispersion import dispersion_observers, fig16, fig_dispersion_window, window_study, window_sentence
from .figures import guarded
from .fields import HEIGHTS, fig8, fig9, fig10_12, profile, sorted_ars
from .mixing import fig13, fig14, fig15, mean_mixing_index
from .runs import ASPECT_RATIOS, PAPER_DISPERSION, PAPER_UMF, number


def pressure_check(run):
    """(mean drop, std, weight per area N V_p (rho_p - rho_g) g / A, average_from) of the bed drop."""
    s = run.of("pressure-probes")
    drops = s.get("drops") or {}
    drop = drops.get("bed") or next(iter(drops.values()), None) or {}  # the paper-bed decks name it 'bed'
    n = run.particles()
    weight = n * run.particle_volume() * (run.rho_p - run.rho_g) * physics.G / run.area if n else None
    return number(drop.get("mean_pa")), number(drop.get("std_pa")), weight, number(s.get("average_from_s"))


def f(v, fmt="{:.3g}"):
    return "-" if v is None else fmt.format(v)


def mean_of(values, fmt):
    """The mean of the finite values, formatted; '-' when there are none (no particle visited the cells)."""
    v = values[np.isfinite(values)]
    return format(float(v.mean()), fmt) if len(v) else "-"


def sphericity_trend(values, what, lower):
    """Generated comparison of the high-sphericity ARs (0.75, 1.5) with the low ones (0.5, 2.0)."""
    high = [values[a] for a in ("0.75", "1.5") if values.get(a) is not None]
    low = [values[a] for a in ("0.5", "2.0") if values.get(a) is not None]
    if not high or not low:
        return f"Not comparable yet: {what} needs at least one of AR 0.75, 1.5 and one of AR 0.5, 2.0."
    h, lo = float(np.mean(high)), float(np.mean(low))
    agrees = (h < lo) if lower else (h > lo)
    return (f"Here {what} averages {h:.4g} at AR 0.75/1.5 against {lo:.4g} at AR 0.5/2.0 (the ARs present): "
            f"{'as' if agrees else 'unlike'} the paper.")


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
    L.append("| AR | mean drop p(bottom) - p(top) [Pa] | std [Pa] | averaged from [s] "
             "| weight / area N m g (1 - rho_g/rho_p) / A [Pa] | drop / weight | weight above the lower probe [Pa] "
             "| drop / that weight |")
    L.append("|---|---|---|---|---|---|---|---|")
    for ar in sorted_ars(bubbling):
        run = bubbling[ar]
        mean, std, weight, t0 = pressure_check(run)
        above = None
        try:  # tools/plot_pressure_drop.py: the weight of the particles above the lower probe, snapshot mean
            above = plot_pressure_drop.reference(run.path, run.name_of("pressure-probes"), "bed")[1]
        except Exception:  # another drop name or no snapshots in the window: the column stays empty
            pass
        L.append(f"| {ar} | {f(mean, '{:.1f}')} | {f(std, '{:.1f}')} | {f(t0, '{:g}')} | {f(weight, '{:.1f}')} | "
                 f"{f(mean / weight if mean is not None and weight else None, '{:.3f}')} | {f(above, '{:.1f}')} | "
                 f"{f(mean / above if mean is not None and above else None, '{:.3f}')} |")
    L.append("")
    L.append("The lower probe sits in the first cell above the distributor (half a cell up), so the particles "
             "below it are not carried by the measured drop; a fluidized bed gives a ratio to the whole weight a "
             "little below 1, and close to 1 against the weight above the probe (the particle snapshots of the "
             "averaging window, `tools/plot_pressure_drop.py`).")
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
            deck = run.observer_deck(run.name_of("time-average")) or {}
            L.append(f"Fig. 9, AR {ar}: no time-averaged fields (the time-average observer writes them at the end "
                     f"of a run that sampled after its start, {f(number(deck.get('start')), '{:g}')} s).")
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
                rows.append(f"H = {h:g} m: voidage centre third {mean_of(eps[centre], '.3f')} / two wall columns "
                            f"{mean_of(eps[walls], '.3f')}, U_sz {mean_of(usz[centre], '+.3f')} / "
                            f"{mean_of(usz[walls], '+.3f')} m/s")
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
    for ar in sorted_ars(bubbling):
        results[ar]["mean_mixing_index"] = mean_mixing_index(bubbling[ar])[0]
    out = guarded(L, "Fig. 15", fig15, bubbling, report_dir)
    if out:
        name, means, fit = out
        L.append(f"![Fig. 15]({name})")
        L.append("")
        L.append("| AR | mean MI (medium cells) | averaged from [s] | samples averaged | mean MI fine / coarse |")
        L.append("|---|---|---|---|---|")
        for ar in sorted_ars(bubbling):
            mean, label = mean_mixing_index(bubbling[ar])
            s = bubbling[ar].of("lacey")
            by = s.get("mean_mixing_index_by_cell_size") or {}
            n = (s.get("samples_averaged_by_cell_size") or {}).get(label)
            L.append(f"| {ar} | {f(mean, '{:.3f}')} | {f(number(s.get('average_from_s')), '{:g}')} | {n if n is not None else '-'} "
                     f"| {f(number(by.get('fine')), '{:.3f}')} / {f(number(by.get('coarse')), '{:.3f}')} |")
        L.append("")
        if fit:
            L.append(f"Fit of the mean MI against AR (Fig. 15b), degree {fit[0]} (min(2, ARs - 1)): MI = {fit[2]}. "
                     "The paper finds the lower mean MI at the higher sphericity (AR 0.75 and 1.5). "
                     + sphericity_trend({ar: v for ar, v in means.items()}, "mean MI", lower=True))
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
        # Every window a deck names, also those without results (a run shorter than the window).
        allw = sorted({w for run in bubbling.values() for w, _ in dispersion_observers(run)}
                      | {w for per in study.values() for w in per})
        L.append("| AR | " + " | ".join(f"dt = {w:g} s: D_x / D_y / D_z [m^2/s]" for w in allw)
                 + " | d ln D_z / d ln dt between windows |")
        L.append("|---|" + "---|" * len(allw) + "---|")
        for ar, per in study.items():
            cells = [" / ".join(f"{per[w][a]:.3g}" for a in "xyz") if w in per else "no data" for w in allw]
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
                ours.append(("no data" if ar in bubbling else "not run") if m is None else f"{m[axis] / scale:.4g}")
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
        L.append("The paper finds the larger dispersion at the higher sphericity (AR 0.75 and 1.5). " + sphericity_trend(
            {ar: study[ar][window]["z"] for ar in study if window in study.get(ar, {})}, "D_z", lower=False))
        L.append("")
    return L, results, window
