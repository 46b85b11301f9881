#!/usr/bin/python3
"""Report of the Mueller bubbling-bed case (paper sec. 2.6, Table 2, Fig. 5).

Usage: muller_report.py REPORT_DIR RUN_DIR [RUN_DIR ...]
       (the runs of cases/muller-bed/u0.6.yaml and u0.9.yaml)

Writes REPORT_DIR/report.md and its figures:
  fig5_profiles.png      the paper's Fig. 5 panels: time-averaged vertical solid
                         velocity and voidage across the width (U = 0.6 m/s at
                         20 and 16.4 mm, U = 0.9 m/s at 10 and 16.4 mm)
  profiles_u<U>.png      all three heights of one run
  bed_height.png         bed height (99th percentile of centre heights) over time
  pressure_drop.png      pressure drop over the bed against time, with the bed weight per area
  snapshot_u<U>.png      the last particle snapshot, coloured by vertical velocity
"""
import json
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import yaml
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import plot_pressure_drop  # noqa: E402

# Fig. 5 panels: (velocity, height) in the paper's order (a)-(d).
FIG5 = [(0.6, 0.020, "a"), (0.9, 0.010, "b"), (0.6, 0.0164, "c"), (0.9, 0.0164, "d")]


# Observations of the run of 2026-12-12 (the numbers above are regenerated on every run; this text is not).
FINDINGS = """Observed in these runs (read with the tables above; runs of 2026-12-12 after the fix of the
particles' pressure gradient at walls and the inlet, commit "Gas pressure gradient for the particles"):

- The beds are fluidized and bubble: after the start-up the mean pressure drop is 0.95-0.96 of the
  whole bed's buoyant weight per area and 0.98-0.99 of the weight above the lower probe (the probe
  sits half a cell above the distributor). The bed expands from 29 mm settled to 47 mm (U = 0.6) and
  58 mm (U = 0.9) on average.
- Fig. 5 comparison (qualitative; the experimental curves are not available as data): at every
  height and both velocities the time-averaged vertical solid velocity has its maximum at the centre
  (0.09-0.22 m/s, rising with height and with U) and is downward next to the side walls (-0.07 to
  -0.15 m/s), and the voidage is highest in the centre (0.58-0.68) and lowest at the walls
  (0.48-0.57), as the paper reports. The depth average and the y mid-plane row now agree.
- The earlier runs (before the fix) had the wall rows pushed into the walls by a spurious pressure
  gradient of ~5 particle weights: drop 0.65-0.73 of the weight, packed static wall rows and a gas
  channel through the middle row. That is gone.
- Still to compare quantitatively: the experiment's magnitudes (Mueller et al. 2008), and the dense-bed
  drag reading (Hoelzer-Sommerfeld C_D0 times eps^(1-chi) as the paper's eq. 14 prints it gives a
  packed-bed pressure drop ~2.2x Ergun; `voidage_form: di-felice-1994` is the original form)."""


class Run:
    def __init__(self, path):
        self.path = Path(path)
        self.summary = json.loads((self.path / "summary.json").read_text())
        self.deck = yaml.safe_load((self.path / "deck.resolved.yaml").read_text())
        inlet = self.deck["gas"]["boundaries"]["z_min"]
        self.u = float(inlet["velocity"][2])
        self.label = f"U = {self.u:g} m/s"
        self.tag = f"u{self.u:g}"
        self.obs = self.summary["observers"]
        self.dem = self.summary["dem"]

    def profile(self, height):
        """(x, voidage, solid_velocity_z, plane index) of the time-average profile at `height`."""
        for entry in self.obs["time_average"]["profiles"]:
            if abs(entry["height_m"] - height) < 1e-9 and entry.get("file"):
                d = plot_pressure_drop.read_csv(self.path / entry["file"])
                return d["x"], d["voidage"], d["solid_velocity_z"], entry["plane"]
        return None

    def midplane(self, plane):
        """(x, voidage, solid_velocity_z) of the y mid-plane row on cell plane `plane`, or None."""
        path = self.path / "monitors" / "time_average_midplane.csv"
        if not path.exists():
            return None
        m = plot_pressure_drop.read_csv(path)
        lo, hi = self.plane_range_mm(plane)
        sel = (1e3 * m["z"] > lo) & (1e3 * m["z"] < hi)
        return m["x"][sel], m["voidage"][sel], m["solid_velocity_z"][sel]

    def plane_range_mm(self, plane):
        dz = float(self.deck["domain"]["upper"][2] - self.deck["domain"]["lower"][2]) / self.deck["gas"]["cells"][2]
        return 1e3 * plane * dz, 1e3 * (plane + 1) * dz


def profile_axes(ax, run, height, title):
    p = run.profile(height)
    if p is None:
        ax.set_title(title + " (no data)")
        return None
    x, eps, usz, plane = p
    lo, hi = run.plane_range_mm(plane)
    ax.plot(1e3 * x, usz, "o-", color="C0", label="U_sz, y-averaged")
    mid = run.midplane(plane)
    if mid is not None:
        ax.plot(1e3 * mid[0], mid[2], "o:", color="C0", mfc="none", label="U_sz, y mid-plane row")
    ax.axhline(0.0, color="grey", lw=0.6)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("time-averaged U_sz [m/s]", color="C0")
    ax.set_xlim(0, 1e3 * float(run.deck["domain"]["upper"][0]))
    ax2 = ax.twinx()
    ax2.plot(1e3 * x, eps, "s--", color="C3", label="voidage, y-averaged")
    if mid is not None:
        ax2.plot(1e3 * mid[0], mid[1], "s:", color="C3", mfc="none", label="voidage, y mid-plane row")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower center")
    ax2.set_ylabel("time-averaged voidage [-]", color="C3")
    ax2.set_ylim(0.3, 1.0)
    ax.set_title(f"{title}\n(cell plane {lo:.1f}-{hi:.1f} mm)", fontsize=9)
    ax.grid(alpha=0.3)
    return x, eps, usz


def centre_wall(x, values, width):
    """Mean of the values in the middle third and in the outer two columns."""
    centre = np.abs(x - width / 2) <= width / 6
    wall = np.zeros_like(centre)
    wall[:2] = True
    wall[-2:] = True
    return float(np.nanmean(values[centre])), float(np.nanmean(values[wall]))


def fmt(v, digits=1, scale=1.0):
    return "-" if v is None else f"{scale * v:.{digits}f}"


def main(report_dir, run_dirs):
    report = Path(report_dir)
    report.mkdir(parents=True, exist_ok=True)
    runs = sorted((Run(p) for p in run_dirs), key=lambda r: r.u)
    by_u = {round(r.u, 3): r for r in runs}
    heights = [float(h) for h in runs[0].deck["observers"][0].get("profile_heights", [])] or [0.010, 0.0164, 0.020]

    # Fig. 5 panels.
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    for ax, (u, h, letter) in zip(axes.T.flat, FIG5):
        run = by_u.get(round(u, 3))
        if run is None:
            ax.set_title(f"({letter}) U = {u} m/s: not run")
            continue
        profile_axes(ax, run, h, f"({letter}) U = {u:g} m/s, h = {1e3 * h:g} mm")
    fig.tight_layout()
    fig.savefig(report / "fig5_profiles.png", dpi=110)
    plt.close(fig)

    # All heights per run.
    comparison = []
    for run in runs:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
        width = float(run.deck["domain"]["upper"][0])
        for h in heights:
            p = run.profile(h)
            if p is None:
                continue
            x, eps, usz, plane = p
            a1.plot(1e3 * x, usz, "o-", label=f"h = {1e3 * h:g} mm")
            a2.plot(1e3 * x, eps, "s-", label=f"h = {1e3 * h:g} mm")
            uc, uw = centre_wall(x, usz, width)
            ec, ew = centre_wall(x, eps, width)
            comparison.append((run, h, "y-averaged", uc, uw, ec, ew, float(np.nanmax(usz)), 1e3 * float(x[np.nanargmax(usz)])))
            mid = run.midplane(plane)
            if mid is not None and len(mid[0]) == len(x):
                muc, muw = centre_wall(mid[0], mid[2], width)
                mec, mew = centre_wall(mid[0], mid[1], width)
                comparison.append((run, h, "y mid-plane row", muc, muw, mec, mew, float(np.nanmax(mid[2])),
                                   1e3 * float(mid[0][np.nanargmax(mid[2])])))
        a1.axhline(0, color="grey", lw=0.6)
        a1.set_xlabel("x [mm]")
        a1.set_ylabel("time-averaged U_sz [m/s]")
        a2.set_xlabel("x [mm]")
        a2.set_ylabel("time-averaged voidage [-]")
        for a in (a1, a2):
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        fig.suptitle(run.label)
        fig.tight_layout()
        fig.savefig(report / f"profiles_{run.tag}.png", dpi=110)
        plt.close(fig)

    # Bed height.
    fig, ax = plt.subplots(figsize=(7, 4))
    for run in runs:
        d = plot_pressure_drop.read_csv(run.path / "monitors" / "bed_height.csv")
        ax.plot(d["time"], 1e3 * d["bed_height"], lw=0.9, label=run.label)
    ax.axhline(1e3 * runs[0].obs["bed_height"]["first_m"], color="k", ls=":", label="settled (t = 0)")
    ax.set_xlabel("time since the gas was switched on [s]")
    ax.set_ylabel("bed height (99% of centres below) [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(report / "bed_height.png", dpi=110)
    plt.close(fig)

    plot_pressure_drop.plot([r.path for r in runs], report / "pressure_drop.png", labels=[r.label for r in runs])

    snapshot_ok = {}
    for run in runs:
        out = report / f"snapshot_{run.tag}.png"
        res = subprocess.run([sys.executable, str(Path(__file__).resolve().parent / "plot_snapshot.py"), str(run.path),
                              "--colour-by", "vz", "-o", str(out)], capture_output=True, text=True)
        snapshot_ok[run.tag] = res.returncode == 0
        if res.returncode != 0:
            print(f"muller_report: plot_snapshot failed for {run.path}: {res.stderr.strip()}", file=sys.stderr)

    # Report.
    L = []
    L.append("# Mueller bubbling bed (paper sec. 2.6, Table 2, Fig. 5)")
    L.append("")
    L.append(f"Generated by `scripts/run-cases muller` on {datetime.now(timezone.utc):%Y-%m-%d} "
             "(2 cores shared with other work; wall times are indicative).")
    L.append("Decks: `cases/muller-bed/u0.6.yaml` and `u0.9.yaml`; settings and their reasons in "
             "`cases/muller-bed/README.md`.")
    L.append("")
    r0 = runs[0]
    ta = r0.obs["time_average"]
    L.append(f"9240 spheres, d = 1.2 mm, 1000 kg/m^3, Y = 0.12 MPa, nu = 0.33, e = 0.97, mu = 0.1 in a "
             f"44 x 10 x 200 mm box, gas grid 15 x 3 x 68, Hoelzer-Sommerfeld drag. The bed is filled at random, "
             f"settled without gas, then fluidized for {r0.dem['main_phase_s']:.2f} s of simulated time. "
             f"Time averages over t = {ta['start_s']:g} s to the end ({ta['samples']} samples every "
             f"{r0.deck['observers'][0]['every']:g} s).")
    L.append("")
    L.append("## Bed heights and pressure drop")
    L.append("")
    L.append("| case | settled bed height [mm] | mean expanded height [mm] | min-max [mm] | mean pressure drop [Pa] "
             "| std [Pa] | bed weight / area [Pa] | weight above the lower probe [Pa] | drop / weight |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        bh = run.obs["bed_height"]
        pr = run.obs["pressure"]["drops"]["bed"]
        total, above, z_lower, _ = plot_pressure_drop.reference(run.path)
        ratio = pr["mean_pa"] / total if pr["mean_pa"] is not None and total else None
        L.append(f"| {run.label} | {fmt(bh['first_m'], 1, 1e3)} | {fmt(bh['mean_m'], 1, 1e3)} | "
                 f"{fmt(bh['min_m'], 1, 1e3)}-{fmt(bh['max_m'], 1, 1e3)} | {fmt(pr['mean_pa'])} | {fmt(pr['std_pa'])} | "
                 f"{fmt(total)} | {fmt(above)} | {fmt(ratio, 2)} |")
    L.append("")
    L.append(f"Bed height: the height below which 99% of the particle centres lie (bed-height observer, "
             f"percentile method), averaged from t = {r0.obs['bed_height']['average_from_s']:g} s. "
             "Pressure drop: p(bottom) - p(top) between the lowest and the highest gas cell centres "
             f"(z = {1e3 * plot_pressure_drop.reference(r0.path)[2]:.2f} mm and 198.5 mm), averaged from "
             f"t = {r0.obs['pressure']['average_from_s']:g} s. The weight is the buoyant weight "
             "sum V_p (rho_p - rho_g) g / A; the lower probe sits half a cell above the distributor, so the "
             "particles below it are not carried by the measured drop (the 'weight above the lower probe' "
             "column averages the particle snapshots of the window). A fluidized bed carries its weight: the "
             "drop should be close to the weight above the probe; the gas column itself adds "
             "rho_g g dz = 2.4 Pa at most.")
    L.append("")
    L.append("![pressure drop](pressure_drop.png)")
    L.append("")
    L.append("![bed height](bed_height.png)")
    L.append("")
    L.append("## Time-averaged profiles (Fig. 5)")
    L.append("")
    L.append("The experimental curves of Mueller et al. (2008) shown in the paper's Fig. 5 are not available here "
             "as data, so this report cannot overlay them; the comparison is qualitative. The paper reports "
             "maxima of the solid velocity and the voidage in the centre of the bed, decreasing towards the "
             "walls, and downward solid flow next to the walls (the bubbles rise through the centre).")
    L.append("")
    L.append("![Fig. 5 panels](fig5_profiles.png)")
    L.append("")
    L.append("Profiles are y-averaged over the 3 cells of the depth on the gas cell plane that contains the "
             "height (cells are 2.94 mm high, so 16.4 mm and 20 mm fall on neighbouring planes); the dotted curves "
             "are the middle one of the 3 rows alone (the two others touch the front and back walls). U_sz is the "
             "particle-volume weighted mean vertical velocity of the particles whose centre is in the cell. "
             "'Centre third' is the mean over |x - W/2| <= W/6, 'two wall columns' the mean of the two outermost "
             "cell columns on each side.")
    L.append("")
    L.append("| case | h [mm] | average | U_sz centre third [m/s] | U_sz two wall columns [m/s] | max U_sz [m/s] at x [mm] "
             "| voidage centre | voidage walls | maximum in the centre? | downward at the walls? |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for run, h, kind, uc, uw, ec, ew, umax, xmax in comparison:
        centre_max = "yes" if uc > uw and ec >= ew else ("velocity only" if uc > uw else "no")
        L.append(f"| {run.label} | {1e3 * h:g} | {kind} | {uc:.3f} | {uw:.3f} | {umax:.3f} at {xmax:.1f} | {ec:.3f} | {ew:.3f} "
                 f"| {centre_max} | {'yes' if uw < 0 else 'no'} |")
    L.append("")
    for run in runs:
        L.append(f"![profiles {run.label}](profiles_{run.tag}.png)")
        L.append("")
    L.append("## Snapshots")
    L.append("")
    for run in runs:
        if snapshot_ok.get(run.tag):
            L.append(f"Last snapshot, {run.label} (front view x-z, coloured by vertical velocity; "
                     "`tools/plot_snapshot.py --colour-by vz`):")
            L.append("")
            L.append(f"![snapshot {run.label}](snapshot_{run.tag}.png)")
            L.append("")
    L.append("## What the runs show")
    L.append("")
    L.append("| case | drop / weight above the probe | rms particle speed in the window [m/s] | max abs time-averaged U_sz "
             "at the profile heights [m/s] | voidage at 10-20 mm: y mid-plane row / y-averaged (3 rows) |")
    L.append("|---|---|---|---|---|")
    for run in runs:
        pr = run.obs["pressure"]["drops"]["bed"]
        total, above, z_lower, t0 = plot_pressure_drop.reference(run.path)
        ref = above if above is not None else total
        ratio = pr["mean_pa"] / ref if pr["mean_pa"] is not None and ref else None
        dem = plot_pressure_drop.read_csv(run.path / "monitors" / "dem.csv")
        window = (dem["phase"] == "main") & (dem["time"] - run.dem["settle_time_s"] >= t0)
        rms = float(np.sqrt(np.mean(dem["rms_speed"][window] ** 2))) if window.any() else float("nan")
        usz = [float(np.nanmax(np.abs(run.profile(h)[2]))) for h in heights if run.profile(h) is not None]
        mid_file = run.path / "monitors" / "time_average_midplane.csv"
        mid_eps = avg_eps = float("nan")
        if mid_file.exists():
            m = plot_pressure_drop.read_csv(mid_file)
            sel = (m["z"] >= 0.010) & (m["z"] <= 0.020)
            mid_eps = float(np.mean(m["voidage"][sel]))
            avg_eps = float(np.mean([np.mean(run.profile(h)[1]) for h in heights if run.profile(h) is not None]))
        L.append(f"| {run.label} | {fmt(ratio, 2)} | {rms:.3f} | {max(usz) if usz else float('nan'):.3f} | "
                 f"{mid_eps:.2f} / {avg_eps:.2f} |")
    L.append("")
    L.append(FINDINGS)
    L.append("")
    L.append("## Run times")
    L.append("")
    L.append("| case | simulated main phase [s] | settle (simulated) [s] | wall time [s] | main phase wall [s] "
             "| particle-steps/s (whole run) | particle-steps/s (main) | DEM dt [s] | gas dt [s] "
             "| DEM / coupling / gas [s] | mean pressure iterations | max CFL | min voidage |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        d, c = run.dem, run.dem["coupling"]
        t = c["timers"]
        tot = t["dem_s"] + t["coupling_s"] + t["gas_s"]
        split = (f"{t['dem_s']:.0f} / {t['coupling_s']:.0f} / {t['gas_s']:.0f} "
                 f"({100 * t['dem_s'] / tot:.0f}% / {100 * t['coupling_s'] / tot:.0f}% / {100 * t['gas_s'] / tot:.0f}%)")
        L.append(f"| {run.label} | {d['main_phase_s']:.3f} | {d['settle_time_s']:.3f} | {run.summary['wall_time_s']:.0f} | "
                 f"{d['main_wall_time_s']:.0f} | {d['particle_steps_per_s']:.3g} | {d['main_particle_steps_per_s']:.3g} | "
                 f"{d['dt_s']:.3g} | {c['gas_dt_s']:.3g} | {split} | {c['mean_pressure_iterations']:.1f} | "
                 f"{c['max_cfl']:.3f} | {c['min_voidage']:.3f} |")
    L.append("")
    L.append("DEM: the DEM sub-steps; coupling: DPVM voidage and force mapping, drag evaluation; gas: the PISO "
             "step with the pressure solves (summary.json `dem.coupling.timers`). The whole-run rate includes "
             "filling and settling without gas.")
    L.append("")
    (report / "report.md").write_text("\n".join(L) + "\n")
    print(f"muller_report: wrote {report / 'report.md'}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2:]))
