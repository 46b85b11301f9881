#!/usr/bin/env python3
"""Writes bench/moving/RESULTS.md from the run directories of bench/moving/run.sh.

Usage: report.py WORK_DIR RESULTS_MD. Every figure comes from a run's
summary.json, its cpu.txt (process user + system seconds, /usr/bin/time)
and uptime.txt, and from the start checkpoint (counters the checkpoint
carries, e.g. the neighbour rebuilds, are subtracted)."""
import glob
import json
import os
import statistics
import subprocess
import sys

import h5py

work, out = sys.argv[1], sys.argv[2]
NOTES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "NOTES.md")
SCENES = {
    "bubbling": ("(a) bubbling slice, 2000 particles, U = 2 U_mf, grid 4 x 2 x 84", ["ellipsoid-ar2", "sphere", "superquadric-n4"]),
    "hopper": ("(b) hopper discharge, 5500 particles at the start", ["ellipsoid-ar0.53", "sphere", "superquadric-n4"]),
    "settled": ("(c) settled bed of bench/dem, 5000 particles", ["sphere", "ellipsoid-ar2", "superquadric-n4"]),
}


def start_counters(h5):
    with h5py.File(h5, "r") as f:
        r = f["extra/dem_rebuilds"][()]
        return {"step": int(f.attrs["step"]), "rebuilds": int(r[0])}


def one_run(d, start):
    s = json.load(open(os.path.join(d, "summary.json")))["dem"]
    user, system = (float(x) for x in open(os.path.join(d, "cpu.txt")).read().split()[:2])
    load = float(open(os.path.join(d, "uptime.txt")).read().split("load average:")[1].split(",")[0])
    steps = s["steps"] - start["step"]
    particle_steps = s["main_particle_steps_per_s"] * s["main_wall_time_s"]
    wall = s["main_wall_time_s"]
    t, c = s["timers"], s["contact"]
    r = {
        "wall_rate": s["main_particle_steps_per_s"],
        "cpu_rate": particle_steps / (user + system),
        "cpu_over_wall": (user + system) / wall,
        "load": load,
        "steps": steps,
        "particles": s["particles_final"],
        "broad": t["broad_phase_s"] / wall,
        "narrow": t["narrow_phase_s"] / wall,
        "forces": t["forces_s"] / wall,
        "integration": t["integration_s"] / wall,
        "rebuilds": (c["neighbour_rebuilds"] - start["rebuilds"]) / steps,
        "candidates": c["narrow_phase_pairs"] / steps,
        "newton": c["newton_solves"] / steps,
        "carried": c.get("carried_gaps", 0) / steps,
        "iterations": c["mean_newton_iterations"],
        "summary": s,
    }
    if "coupling" in s:
        ct = s["coupling"]["timers"]
        r["gas"] = ct["gas_s"] / wall
        r["coupling"] = ct["coupling_s"] / wall
        for k in ("dpvm", "interpolation", "drag"):
            r[k] = ct.get(f"coupling_{k}_s", float("nan")) / wall
        r["gas_split"] = {k: v / wall for k, v in ct.items() if k.startswith("gas_") and k != "gas_s"}
        r["pressure_its"] = s["coupling"]["mean_pressure_iterations"]
        r["cells"] = s["coupling"]["grid"][0] * s["coupling"]["grid"][1] * s["coupling"]["grid"][2]
        # Per gas step and cell, scaled from wall to CPU time by the process's CPU/wall ratio.
        r["gas_us_per_cell"] = 1e6 * ct["gas_s"] / s["coupling"]["gas_steps"] / r["cells"] * r["cpu_over_wall"]
    return r


def med(rs, k, fmt="{:.3g}", scale=1.0):
    v = [r[k] * scale for r in rs if k in r and r[k] == r[k]]
    if not v:
        return ""
    m = statistics.median(v)
    if len(v) == 1:
        return fmt.format(m)
    return f"{fmt.format(m)} ({fmt.format(min(v))}-{fmt.format(max(v))})"


def pct(rs, k):
    return med(rs, k, "{:.0f}%", 100.0)


lines = []
head = subprocess.run(["git", "-C", os.path.dirname(os.path.abspath(__file__)), "rev-parse", "--short", "HEAD"],
                      capture_output=True, text=True).stdout.strip()
lines.append("# Moving beds: throughput and where the time goes (issue 17)")
lines.append("")
lines.append(f"Written by bench/moving/report.py from {work} (HEAD {head}, 1 rank, {os.cpu_count()} cores shared). "
             "Each cell is the median over the repeats with (min-max). `M ps/s` = million particle-steps per second "
             "of the timed main phase; `wall` divides by its wall time (what summary.json reports), `CPU` by the "
             "process's user + system CPU time (startup included): on this shared, loaded machine the CPU figure is "
             "the one to compare. Shares are of the main phase's wall time. Per-step counters are per DEM step.")
lines.append("")
for scene, (title, shapes) in SCENES.items():
    rows = []
    for shape in shapes:
        dirs = sorted(glob.glob(f"{work}/time/{scene}-{shape}/r*/summary.json"))
        if not dirs:
            continue
        start = start_counters(f"{work}/prep/{scene}-{shape}.h5")
        rs = [one_run(os.path.dirname(p), start) for p in dirs]
        rows.append((shape, rs))
    if not rows:
        continue
    lines.append(f"## {title}")
    lines.append("")
    coupled = "gas" in rows[0][1][0]
    hdr = ["shape", "runs", "DEM steps", "M ps/s CPU", "M ps/s wall", "CPU/wall", "load", "broad", "narrow", "forces",
           "integration"]
    if coupled:
        hdr += ["DPVM", "interp.", "drag", "coupling", "gas", "gas us/cell/step (CPU-scaled)", "p its"]
    hdr += ["rebuilds/step", "candidates/step", "carried gaps/step", "Newton/step", "Newton its"]
    lines.append("| " + " | ".join(hdr) + " |")
    lines.append("|" + "---|" * len(hdr))
    gas_splits = []
    for shape, rs in rows:
        cells = [shape, str(len(rs)), med(rs, "steps", "{:.0f}"), med(rs, "cpu_rate", "{:.3f}", 1e-6),
                 med(rs, "wall_rate", "{:.3f}", 1e-6), med(rs, "cpu_over_wall", "{:.2f}"), med(rs, "load", "{:.1f}"),
                 pct(rs, "broad"), pct(rs, "narrow"), pct(rs, "forces"), pct(rs, "integration")]
        if coupled:
            cells += [pct(rs, "dpvm"), pct(rs, "interpolation"), pct(rs, "drag"), pct(rs, "coupling"), pct(rs, "gas"),
                      med(rs, "gas_us_per_cell", "{:.1f}"), med(rs, "pressure_its", "{:.0f}")]
            if rs[0]["gas_split"]:
                gas_splits.append((shape, rs))
        cells += [med(rs, "rebuilds", "{:.3f}"), med(rs, "candidates", "{:.0f}"), med(rs, "carried", "{:.0f}"),
                  med(rs, "newton", "{:.0f}"), med(rs, "iterations", "{:.2f}")]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    for shape, rs in gas_splits:
        keys = sorted(rs[0]["gas_split"])
        lines.append(f"Gas split ({shape}, share of the main phase, keys of summary.json dem.coupling.timers): " +
                     ", ".join(f"{k} {statistics.median(r['gas_split'][k] for r in rs) * 100:.0f}%" for k in keys))
        lines.append("")

# The targets against the medians above (CPU rates).
def median_of(scene, shape, key):
    dirs = sorted(glob.glob(f"{work}/time/{scene}-{shape}/r*/summary.json"))
    if not dirs:
        return None
    start = start_counters(f"{work}/prep/{scene}-{shape}.h5")
    return statistics.median(one_run(os.path.dirname(p), start)[key] for p in dirs)


lammps = None
dem_results = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "dem", "RESULTS.md")
if os.path.exists(dem_results):
    for line in open(dem_results):
        if line.startswith("| LAMMPS granular"):
            lammps = float(line.split("|")[2])
            break
targets = [
    ("bubbling AR-2 incl. gas and coupling", "bubbling", "ellipsoid-ar2", "cpu_rate", 2e6, ">="),
    ("hopper ellipsoids", "hopper", "ellipsoid-ar0.53", "cpu_rate", 2e6, ">="),
    ("settled AR-2", "settled", "ellipsoid-ar2", "cpu_rate", 3e6, ">="),
    ("settled n = 4", "settled", "superquadric-n4", "cpu_rate", 1e6, ">="),
    ("coupling share, bubbling AR-2", "bubbling", "ellipsoid-ar2", "coupling", 0.10, "<="),
    ("coupling share, bubbling spheres", "bubbling", "sphere", "coupling", 0.10, "<="),
]
if lammps:
    for scene in ("bubbling", "hopper", "settled"):
        targets.append((f"spheres, {scene} (LAMMPS, settled bed, bench/dem/RESULTS.md)", scene, "sphere", "cpu_rate",
                        lammps, ">="))
rows = []
for name, scene, shape, key, goal, op in targets:
    v = median_of(scene, shape, key)
    if v is None:
        continue
    met = v >= goal if op == ">=" else v <= goal
    fmt = (lambda x: f"{x * 100:.1f}%") if key == "coupling" else (lambda x: f"{x * 1e-6:.2f} M")
    rows.append(f"| {name} | {op} {fmt(goal)} | {fmt(v)} | {'met' if met else 'missed'} |")
if rows:
    lines.append("## Targets (issue 17, one core)")
    lines.append("")
    lines.append("| target | goal | median here | |")
    lines.append("|---|---|---|---|")
    lines += rows
    lines.append("")

# Run time against error, bubbling AR-2 slice.
table = sorted(glob.glob(f"{work}/table/s*/summary.json"), key=lambda p: int(os.path.basename(os.path.dirname(p))[1:]))
if table:
    start = start_counters(f"{work}/prep/bubbling-ellipsoid-ar2.h5")
    lines.append("## Run time against error: bubbling AR-2 slice, 0.2 s from the same bubbling state")
    lines.append("")
    lines.append("One run per setting. Cost = process CPU seconds per simulated second; shares are of the main phase's "
                 "wall time, as above. The figures are means over "
                 "the 0.2 s (pressure drop between z = 6 mm and the top, bed height, D_z of 0.02 s windows); in a "
                 "slugging bed one 0.2 s window has a large sampling error of its own, so the default row's "
                 "standard deviation of the pressure drop is printed beside it as the scale of that noise.")
    lines.append("")
    lines.append("| setting | DEM dt / Rayleigh time | DEM dt [s] | skin / (d_v/2) | DPVM sub-boxes | cost [CPU s / s] | "
                 "M ps/s CPU | rebuilds/step | candidates/step | broad | narrow | DPVM | gas | mean dp [Pa] | std dp [Pa] | "
                 "bed height [m] | D_z [m^2/s] |")
    lines.append("|" + "---|" * 16)
    for p in table:
        d = os.path.dirname(p)
        r = one_run(d, start)
        s = r["summary"]
        deck = open(os.path.join(d, "deck.resolved.yaml")).read()

        def deck_value(key, default=""):
            for line in deck.splitlines():
                if line.strip().startswith(key + ":"):
                    return line.split(":", 1)[1].strip()
            return default
        user, system = (float(x) for x in open(os.path.join(d, "cpu.txt")).read().split()[:2])
        obs = s["observers"]
        dp = obs["pressure"]["drops"]["bed"]
        dz = obs["dispersion"]["dispersion_m2_s"]["z"]
        lines.append(f"| {open(os.path.join(d, 'setting.txt')).read().strip()} | "
                     f"{s['dt_s'] / s['rayleigh_time_s']:.2f} | {s['dt_s']:.3g} | {float(deck_value('skin_fraction')):.3g} | "
                     f"{deck_value('sub_boxes')} | {(user + system) / s['main_phase_s']:.0f} | {r['cpu_rate'] * 1e-6:.3f} | "
                     f"{r['rebuilds']:.3f} | {r['candidates']:.0f} | {r['broad'] * 100:.0f}% | {r['narrow'] * 100:.0f}% | "
                     f"{r['dpvm'] * 100:.1f}% | {r['gas'] * 100:.0f}% | {dp['mean_pa']:.0f} | {dp['std_pa']:.0f} | "
                     f"{obs['bed_height']['mean_m']:.4f} | {dz:.3g} |")
    lines.append("")

if os.path.exists(NOTES) and os.path.basename(out) == "RESULTS.md":
    lines.append(open(NOTES).read())
open(out, "w").write("\n".join(lines) + "\n")
print(f"bench/moving: wrote {out}")
