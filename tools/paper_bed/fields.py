"""Secs. 4.1: the bubbling bed's instantaneous (Fig. 8) and time-averaged fields (Figs. 9-12)."""
import math

import matplotlib
import numpy as np

from .figures import ar_colour, colour_bar, draw_particles, plt, save, snapshot_top
from .runs import load_snapshot, number, read_csv

HEIGHTS = (0.2, 0.4)  # Figs. 10-12


def sorted_ars(runs):
    return sorted(runs, key=float)


def midplane(run):
    """Time-averaged fields of the y mid-plane on the (nz, nx) cell grid, or None."""
    name = run.name_of("time-average")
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
    entries = run.of("time-average").get("profiles") or []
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
    ta = run.of("time-average")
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
            drawn = False
            for ar in sorted_ars(bubbling):
                p = profile(bubbling[ar], h)
                if p is None:
                    continue
                ax.plot(p[0], p[column], "o-", color=ar_colour(ar), markersize=3, label=f"AR {ar}")
                drawn = drawn or bool(np.isfinite(p[column]).any())
            runs = list(bubbling.values())
            if runs:
                ax.set_xlim(min(r.lower[0] for r in runs), max(r.upper[0] for r in runs))
            if not drawn:
                ax.text(0.5, 0.5, "no particle at this height\nin the averaging window", ha="center", va="center",
                        transform=ax.transAxes, color="0.4")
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
    # Velocity colours: symmetric about 0, to the 99th percentile of |U_sx|, |U_sz| (a few particles thrown
    # into the freeboard would otherwise wash out the bed).
    vmax = max(float(np.percentile(np.abs(data["velocity"][:, [0, 2]]), 99)), 1e-6) if len(eps) else 1.0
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
