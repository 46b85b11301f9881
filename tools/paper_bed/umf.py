"""Sec. 4.1: U_mf by Rhodes' method against the paper and Ergun / Wen-Yu (Fig. 7a, 7b, the U_mf table)."""
import numpy as np

from . import physics
from .figures import FORM_STYLE, ar_colour, guarded, plt, save
from .runs import ASPECT_RATIOS, FORMS, PAPER_UMF, number, read_csv, settled_bed


def step_means(run):
    """(U, mean dp, std dp) per velocity step: summary observers.umf.steps, else monitors/umf_steps.csv."""
    steps = run.of("umf-ramp").get("steps") or []
    if steps:
        u = [number(s.get("u_m_s")) for s in steps]
        m = [number(s.get("mean_dp_pa")) for s in steps]
        sd = [number(s.get("std_dp_pa")) for s in steps]
        keep = [k for k in range(len(u)) if u[k] is not None and m[k] is not None]
        return (np.array([u[k] for k in keep]), np.array([m[k] for k in keep]),
                np.array([sd[k] if sd[k] is not None else 0.0 for k in keep]))
    path = run.path / "monitors" / f"{run.name_of('umf-ramp')}_steps.csv"
    if path.exists():
        d = read_csv(path)
        return d.get("U", np.array([])), d.get("mean_dp", np.array([])), d.get("std_dp", np.array([]))
    return np.array([]), np.array([]), np.array([])


def analyse(runs, default_form):
    """Per AR: paper, measured per form, the settled bed (eps, H, phi, d_v) and Ergun / Wen-Yu."""
    out = {}
    ars = sorted({ar for ar, _ in runs} | set(ASPECT_RATIOS), key=float)
    for ar in ars:
        row = {"paper": PAPER_UMF.get(ar), "measured": {}, "runs": {}, "reason": {}}
        for form in FORMS + sorted({f for a, f in runs if a == ar and f not in FORMS}):
            run = runs.get((ar, form))
            if run is None:
                continue
            row["runs"][form] = run
            row["measured"][form] = number(run.of("umf-ramp").get("umf_m_s"))
            if row["measured"][form] is None:
                row["reason"][form] = run.of("umf-ramp").get("reason", "no U_mf in summary.json")
        # The bed of the default form's run (both forms normally start from the same settled bed).
        source = row["runs"].get(default_form) or next(iter(row["runs"].values()), None)
        if source is not None:
            a, b, c = source.semi_axes
            row["phi"] = physics.sphericity(a, b, c)
            row["d_v"] = physics.volume_equivalent_diameter(a, b, c)
            row["wen_yu"] = physics.wen_yu_umf(row["d_v"], source.rho_p, source.rho_g, source.mu)
            row["eps_by_form"] = {}
            for form, run in row["runs"].items():
                b = settled_bed(run)
                if b is not None:
                    row["eps_by_form"][form] = b[0]
            bed = settled_bed(source)
            if bed is not None:
                row["eps"], row["H"], row["N"] = bed
                row["ergun"] = physics.ergun_umf(row["eps"], row["phi"], row["d_v"], source.rho_p, source.rho_g,
                                                 source.mu)
                row["bed_source"] = source.name
        if row["runs"] or ar in ASPECT_RATIOS:
            out[ar] = row
    return out


def pct(value, reference):
    return None if value is None or not reference else 100.0 * (value - reference) / reference


def fig7a(runs, report_dir):
    fig, ax = plt.subplots(figsize=(7.0, 4.6))
    for (ar, form), run in sorted(runs.items(), key=lambda kv: (float(kv[0][0]), kv[0][1])):
        u, m, sd = step_means(run)
        if len(u) == 0:
            continue
        style = FORM_STYLE.get(form, dict(marker="^", linestyle=":", mfc=None))
        ax.errorbar(u, m, yerr=sd, color=ar_colour(ar), capsize=2, markersize=4, lw=1.0,
                    label=f"AR {ar}, {form}", **style)
    ax.set_xlabel("superficial gas velocity U [m/s]")
    ax.set_ylabel("mean pressure drop per step [Pa]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, ncol=2)
    ax.set_title("Fig. 7a: pressure drop against U (step means, error bars: std)", fontsize=10)
    return save(fig, report_dir / "fig7a_pressure_drop.png")


def fig7b(table, report_dir):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ars = [ar for ar in table if ar in PAPER_UMF]
    x = [float(a) for a in ars]
    ax.plot(x, [PAPER_UMF[a] for a in ars], "k*-", markersize=10, label="paper (sec. 4.1)")
    for form in FORMS:
        pts = [(float(a), table[a]["measured"].get(form)) for a in table if table[a]["measured"].get(form) is not None]
        if pts:
            style = FORM_STYLE[form]
            ax.plot(*zip(*pts), color="C0" if form == "paper" else "C1", markersize=6,
                    label=f"this code, voidage_form {form}", **style)
    for key, label, style in (("ergun", "Ergun (measured eps, phi)", "v:"), ("wen_yu", "Wen-Yu (d_v)", "x:")):
        pts = [(float(a), table[a][key]) for a in table if table[a].get(key) is not None]
        if pts:
            ax.plot(*zip(*pts), style, color="0.4", label=label)
    ax.set_xlabel("aspect ratio AR = c / a [-]")
    ax.set_ylabel("U_mf [m/s]")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Fig. 7b: U_mf against AR", fontsize=10)
    return save(fig, report_dir / "fig7b_umf.png")


def verdict(table):
    """The generated sentence: which reading reproduces the paper, by the mean absolute % deviation from the
    paper's U_mf over the ARs that both readings have (over each one's own ARs when they share none)."""
    dev = {}
    for form in FORMS:
        ars = [a for a, r in table.items() if r["measured"].get(form) is not None and r["paper"]]
        if ars:
            dev[form] = ars

    def mean_dev(form, ars):
        return float(np.mean([abs(pct(table[a]["measured"][form], table[a]["paper"])) for a in ars]))

    if not dev:
        return "No U_mf ramp has finished yet, so neither reading of eq. 14 can be compared with the paper.", {}
    own = {f: mean_dev(f, ars) for f, ars in dev.items()}
    text = ("Mean absolute deviation of the measured U_mf from the paper's: "
            + "; ".join(f"`{f}` {own[f]:.1f}% over AR {', '.join(dev[f])}" for f in dev) + ". ")
    if len(dev) < 2:
        (form,) = dev
        other = next(f for f in FORMS if f != form)
        return text + f"`{other}` has no finished ramp yet, so the two readings cannot be compared.", own
    common = sorted(set(dev[FORMS[0]]) & set(dev[FORMS[1]]), key=float)
    if not common:
        best = min(own, key=own.get)
        return text + (f"No AR has finished ramps with both readings yet; on their own ARs `{best}` is the "
                       "closer."), own
    on_common = {f: mean_dev(f, common) for f in FORMS}
    best, other = sorted(FORMS, key=on_common.get)
    text += (f"On the AR(s) run with both readings ({', '.join(common)}) `{best}` is {on_common[best]:.1f}% from the "
             f"paper against {on_common[other]:.1f}% for `{other}`: `{best}` is the reading that reproduces the "
             f"paper's U_mf, by {on_common[other] - on_common[best]:.1f} percentage points.")
    return text, own


def section(umf_runs, default_form, report_dir):
    """Markdown lines of the U_mf section, and the per-AR table for results.json."""
    table = analyse(umf_runs, default_form)
    L = ["## 1. Minimum fluidization velocity (sec. 4.1, Fig. 7)", ""]
    L.append("Rhodes' method: the inlet superficial velocity rises in steps, the umf-ramp observer averages the "
             "pressure drop between a probe just above the distributor and one above the bed surface over the "
             "second half of every step, and U_mf is where the least-squares line of the packed-bed steps meets "
             "the fluidized plateau (summary.json `observers.umf.umf_m_s`), for both readings of eq. 14 "
             "(`coupling.drag.voidage_form`).")
    L.append("")
    both = {ar: r["eps_by_form"] for ar, r in table.items() if len(r.get("eps_by_form", {})) > 1}
    if both:
        same = [ar for ar, e in both.items() if max(e.values()) - min(e.values()) < 1e-9]
        differ = [f"AR {ar}: " + ", ".join(f"{k} {v:.4f}" for k, v in e.items()) for ar, e in both.items() if ar not in same]
        L.append("Settled beds of the two readings: " + (f"identical for AR {', '.join(same)}" if same else "")
                 + ("; " if same and differ else "") + (f"different voidage ({'; '.join(differ)})" if differ else "")
                 + ". The Ergun column uses the default reading's bed.")
        L.append("")
    for what, fn, arg in (("Fig. 7a", fig7a, umf_runs), ("Fig. 7b", fig7b, table)):
        name = guarded(L, what, fn, arg, report_dir)
        if name:
            L.append(f"![{what}]({name})")
            L.append("")
    L.append("| AR | paper U_mf [m/s] | `paper` form [m/s] (vs paper) | `di-felice-1994` form [m/s] (vs paper) "
             "| settled bed H [m] | bed voidage eps | sphericity phi | d_v [mm] | Ergun [m/s] | Wen-Yu [m/s] "
             "| default form / Ergun |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")

    def cell(row, form):
        if form not in row["runs"]:
            return "not run"
        v = row["measured"].get(form)
        if v is None:
            return f"no U_mf ({row['reason'].get(form, '?')})"
        return f"{v:.3f} ({pct(v, row['paper']):+.1f}%)" if row["paper"] else f"{v:.3f}"

    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    for ar, row in table.items():
        d = row["measured"].get(default_form)
        ratio = d / row["ergun"] if d is not None and row.get("ergun") else None
        L.append(f"| {ar} | {f(row['paper'], '.3f')} | {cell(row, 'paper')} | {cell(row, 'di-felice-1994')} | "
                 f"{f(row.get('H'), '.4f')} | {f(row.get('eps'), '.3f')} | {f(row.get('phi'), '.4f')} | "
                 f"{f(row['d_v'] * 1e3 if row.get('d_v') else None, '.3f')} | {f(row.get('ergun'), '.3f')} | "
                 f"{f(row.get('wen_yu'), '.3f')} | {f(ratio, '.2f')} |")
    L.append("")
    text, _ = verdict(table)
    L.append(text)
    L.append("")
    for form in FORMS:
        pts = [(a, r["measured"][form]) for a, r in table.items() if r["measured"].get(form) is not None]
        if len(pts) > 1:
            rising = all(b[1] > a[1] for a, b in zip(pts, pts[1:]))
            L.append(f"- `{form}`: U_mf {'rises' if rising else 'does not rise monotonically'} with AR over AR "
                     f"{', '.join(a for a, _ in pts)} ({', '.join(f'{u:.3f}' for _, u in pts)} m/s); the paper's "
                     "rises (0.6, 0.825, 0.95, 0.975 m/s).")
    L.append("")
    L.append("Settled bed: the first particle snapshot of the ramp (main-phase t = 0, before the gas), "
             "H = 2 <z> of the particle centres above the floor (a uniformly packed column), "
             "eps = 1 - N V_p / (A H), A the run's x-y cross-section. Sphericity: the volume-equivalent sphere's "
             "surface over the ellipsoid's (numerical surface integral). Ergun at incipient fluidization: "
             "(1 - eps)(rho_p - rho_g) g = 150 mu U (1 - eps)^2 / (eps^3 (phi d_v)^2) + 1.75 rho_g U^2 (1 - eps) / "
             "(eps^3 phi d_v). Wen-Yu: Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7 with d_v (no shape or voidage in it). "
             f"The last column is the default form (`{default_form}`) over the Ergun estimate.")
    L.append("")
    return L, table
