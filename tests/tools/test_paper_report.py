#!/usr/bin/python3
"""Self-test of tools/paper_report.py on a tiny synthetic RUNS_DIR written here in the formats sqdem
writes (deck.resolved.yaml, summary.json, monitors/*.csv with their units row, particles/snapshot_*.h5,
fields/fields_<step>.h5).

Usage: test_paper_report.py SOURCE_DIR WORK_DIR

The runs: U_mf ramps of AR 2.0 with both drag readings and of AR 0.5 with one, bubbling runs of AR 2.0
and 0.5, and a ramp without summary.json (a run still going); and a second set of runs whose bubbling
run has another prefix (--bubbling-prefix). Checks: report.md and results.json are
written; results.json has the AR keys and their fields; missing runs are null and say "not run"; and
the wall time of a run continued
with --restart sums its processes; the Ergun U_mf of AR 2.0 equals the one computed here by hand: the settled bed's voidage from the
synthetic snapshot, eps = 1 - N V_p / (A H), H = 2 <z>, the sphericity of the prolate spheroid
a = b = 1.58, c = 3.16 mm from its closed-form surface S = 2 pi a^2 (1 + c asin(e) / (a e)),
e^2 = 1 - a^2 / c^2, and the positive root of Ergun's quadratic at incipient fluidization.
Exit 77 (CTest: skipped) when Debian's python lacks numpy, h5py, yaml or matplotlib.
"""
import json
import math
import shutil
import subprocess
import sys
import zlib
from pathlib import Path

try:
    import h5py
    import numpy as np
    import yaml
    import matplotlib  # noqa: F401
except ImportError as e:
    print(f"skipped: {e}")
    sys.exit(77)

SEMI_AXES = {"0.5": (0.00252, 0.00252, 0.00126), "2.0": (0.00158, 0.00158, 0.00316)}
LOWER, UPPER = [0.0, 0.0, 0.0], [0.024, 0.012, 0.3]
CELLS = [4, 2, 50]
N = 300
RHO_P, RHO_G, MU, G = 1450.0, 1.205, 1.8e-5, 9.81
BED_HEIGHT = {"0.5": 0.058, "2.0": 0.057}  # settled voidage about 0.4
WINDOWS = [0.02, 0.05, 0.1, 0.2, 0.5]


def csv(path, columns, units, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as f:
        f.write(",".join(columns) + "\n#" + ",".join(units) + "\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")


def deck(ar, form, kind):
    observers = []
    if kind == "umf":
        observers.append({"model": "umf-ramp", "name": "umf", "every": 0.001, "lower": [0.012, 0.006, 0.003],
                          "upper": [0.012, 0.006, 0.2]})
    else:
        observers += [{"model": "time-average", "name": "time_average", "every": 0.01, "start": 0.2,
                       "profile_heights": [0.2, 0.4]},
                      {"model": "lacey", "name": "lacey", "every": 0.02, "by": "height", "average_from": 0.2}]
        observers += [{"model": "dispersion", "name": f"dispersion_dt{w:g}", "every": 0.01, "window": w,
                       "average_from": 0.2} for w in WINDOWS]
        observers.append({"model": "pressure-probes", "name": "pressure", "every": 0.001, "average_from": 0.2,
                          "probes": [{"name": "bottom", "point": [0.012, 0.006, 0.003]},
                                     {"name": "top", "point": [0.012, 0.006, 0.297]}],
                          "drops": [{"name": "bed", "lower": "bottom", "upper": "top"}]})
    return {"name": f"paper-bed-{kind}",
            "materials": [{"name": "ellipsoid", "density": RHO_P, "young": 1e7, "poisson": 0.3}],
            "domain": {"lower": LOWER, "upper": UPPER, "periodic": ["x", "y"]},
            "particles": [{"name": "particles", "count": N, "semi_axes": list(SEMI_AXES[ar]), "blockiness": [2, 2],
                           "material": "ellipsoid"}],
            "dem": {"end_time": 1.5 if kind == "umf" else 10.0},
            "gas": {"density": RHO_G, "viscosity": MU, "cells": CELLS,
                    "boundaries": {"z_min": {"type": "inlet", "velocity": [0, 0, 1.2 if kind == "bubbling" else 0]}}},
            "coupling": {"drag": {"model": "holzer-sommerfeld", "voidage_form": form}},
            "observers": observers}


def positions(ar, t, rng):
    """Settled bed at t = 0: z uniform on (0, H) at the cell midpoints k + 1/2 (so <z> = H / 2 exactly)."""
    h = BED_HEIGHT[ar]
    z = h * (np.arange(N) + 0.5) / N
    x = rng.uniform(LOWER[0], UPPER[0], N)
    y = rng.uniform(LOWER[1], UPPER[1], N)
    p = np.stack([x, y, z], axis=1)
    if t > 0:  # later snapshots: stirred
        p[:, 2] = rng.permutation(z) * (1 + 0.5 * min(t, 1.0))
    return p


def snapshot(run, step, t, p, ar, rng):
    (run / "particles").mkdir(parents=True, exist_ok=True)
    q = rng.normal(size=(N, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    with h5py.File(run / "particles" / f"snapshot_{step:010d}.h5", "w") as f:
        f.attrs["time"] = float(t)
        f.attrs["step"] = np.int64(step)
        f["position"] = p
        f["velocity"] = rng.normal(scale=0.1, size=(N, 3))
        f["angular_velocity"] = np.zeros((N, 3))
        f["quaternion"] = q
        f["semi_axes"] = np.tile(SEMI_AXES[ar], (N, 1))
        f["exponents"] = np.full((N, 2), 2.0)
        f["id"] = np.arange(N, dtype=np.int64)
        f["colour"] = np.zeros(N, dtype=np.int32)
        f["shape"] = np.zeros(N, dtype=np.int32)
        f["image"] = np.zeros((N, 3), dtype=np.int32)
        f["shape_table"] = np.array([[*SEMI_AXES[ar], 2.0, 2.0]])
    (run / "fields").mkdir(exist_ok=True)
    with h5py.File(run / "fields" / f"fields_{step}.h5", "w") as f:
        nz, ny, nx = CELLS[2], CELLS[1], CELLS[0]
        f["eps_g"] = np.clip(np.linspace(0.4, 1.0, nz)[:, None, None] * np.ones((nz, ny, nx)), 0, 1)
        f["p"] = np.zeros((nz, ny, nx))
        f["u_g"] = np.zeros((nz, ny, nx, 3))


def summary(kind, extra_observers, main_phase_s=1.5):
    return {"sqdem_version": "0.1.0", "case": f"paper-bed-{kind}", "deck": "/nonexistent/deck.yaml",
            "wall_time_s": 100.0, "steps": 1000, "particle_steps_per_s": 1e5,
            "dem": {"particles_final": N, "steps": 1000, "dt_s": 2e-5, "settle_time_s": 0.5,
                    "main_phase_s": main_phase_s, "main_wall_time_s": 80.0, "main_particle_steps_per_s": 2e5,
                    "coupling": {"gas_dt_s": 2e-4, "mean_pressure_iterations": 7.5,
                                 "timers": {"dem_s": 50.0, "coupling_s": 20.0, "gas_s": 30.0}}},
            "observers": extra_observers}


RESTARTED_LOG = """[    0.0 s] sqdem 0.1.0: case 'x' from deck.yaml
[  500.0 s] signal 15: checkpoint checkpoints/checkpoint_0000001200.h5; continue with: sqdem run DECK --out D --restart
[    0.0 s] sqdem 0.1.0: case 'x' from deck.yaml
[    0.5 s] restarted from the checkpoint at t = 0.5 s, step 1200
[   99.0 s] done in 99 s
"""


def write_run(root, name, ar, form, kind, finished=True, restarted=False):
    rng = np.random.default_rng(zlib.crc32(name.encode()))  # the same data on every run
    run = root / name
    run.mkdir(parents=True)
    (run / "deck.resolved.yaml").write_text("# synthetic\n" + yaml.safe_dump(deck(ar, form, kind)))
    (run / "log.txt").write_text(RESTARTED_LOG if restarted else
                                 "[    0.0 s] sqdem 0.1.0: case 'x' from deck.yaml\n[   99.0 s] done in 99 s\n")
    times = [0.0, 0.5, 1.0] if kind == "umf" else [0.0, 0.25, 0.5, 0.75, 1.0]
    for k, t in enumerate(times):
        snapshot(run, 1000 + 100 * k, t, positions(ar, t, rng), ar, rng)
    if kind == "umf":
        u = np.round(np.arange(0.3, 1.75, 0.1), 2)
        umf = 0.9 if ar == "2.0" else 0.7
        if form != "paper":
            umf *= 1.2
        weight = 1000.0
        dp = np.where(u < umf, weight * 1.1 * u / umf, weight)
        csv(run / "monitors" / "umf_steps.csv", ["U", "mean_dp", "std_dp", "samples_kept"], ["m/s", "Pa", "Pa", "-"],
            [(a, b, 10.0, 50) for a, b in zip(u, dp)])
        obs = {"umf": {"umf_m_s": umf, "plateau_pa": weight, "fit_intercept_pa": 0.0, "fit_slope_pa_s_m": 1100 / umf,
                       "steps": [{"u_m_s": float(a), "mean_dp_pa": float(b), "std_dp_pa": 10.0} for a, b in zip(u, dp)]}}
    else:
        t = np.arange(0.0, 1.0001, 0.02)
        mi = 1 - np.exp(-3 * t)
        rows = [[tt] + sum(([m * s, 0.1, 0.25, 0.01, 40] for s in (0.98, 1.0, 1.02)), []) + [0] for tt, m in zip(t, mi)]
        cols = ["time"] + [f"{q}_{lab}" for lab in ("fine", "medium", "coarse")
                           for q in ("MI", "S2", "sigma0_2", "sigmar_2", "cells")] + ["unlabelled"]
        csv(run / "monitors" / "lacey.csv", cols, ["s"] + ["-"] * (len(cols) - 1), rows)
        disp = {}
        for w in WINDOWS:
            # ballistic at short windows, saturating and falling after 0.07 s: D_z = 0.5 w / (1 + (w / 0.07)^3)
            dz = 0.5 * w / (1 + (w / 0.07) ** 3)
            d = (0.08 * dz, 0.001 * dz, dz)
            csv(run / "monitors" / f"dispersion_dt{w:g}.csv", ["time", "D_x", "D_y", "D_z", "window", "particles"],
                ["s", "m^2/s", "m^2/s", "m^2/s", "s", "-"], [(tt, *d, w, N) for tt in t if tt >= w])
            disp[f"dispersion_dt{w:g}"] = {"dispersion_m2_s": dict(zip("xyz", d)), "window_s": w, "average_from_s": 0.2}
        x = LOWER[0] + (np.arange(CELLS[0]) + 0.5) * (UPPER[0] / CELLS[0])
        z = (np.arange(CELLS[2]) + 0.5) * (UPPER[2] / CELLS[2])
        profiles = []
        for h in (0.2, 0.4):
            if h <= UPPER[2]:
                plane = int(h / (UPPER[2] / CELLS[2]))
                fname = f"monitors/time_average_profile_z{h * 1e3:g}.csv"
                csv(run / fname, ["x", "voidage", "solid_velocity_z", "gas_velocity_z"], ["m", "-", "m/s", "m/s"],
                    [(xx, 0.6 + 0.1 * math.cos(xx / UPPER[0] * 6.28), 0.1 * math.cos(xx / UPPER[0] * 6.28), 1.0) for xx in x])
                profiles.append({"height_m": h, "plane": plane, "mean_voidage": 0.6, "mean_solid_velocity_z_m_s": 0.0,
                                 "file": fname})
            else:
                profiles.append({"height_m": h, "mean_voidage": None, "mean_solid_velocity_z_m_s": None})
        csv(run / "monitors" / "time_average_midplane.csv",
            ["x", "z", "voidage", "solid_velocity_x", "solid_velocity_z", "gas_velocity_x", "gas_velocity_z"],
            ["m", "m", "-", "m/s", "m/s", "m/s", "m/s"],
            [(xx, zz, min(1.0, 0.4 + zz * 3), 0.05 * math.sin(xx * 200), 0.1 * math.cos(xx * 200) if zz < 0.15 else float("nan"), 0, 1)
             for zz in z for xx in x])
        csv(run / "monitors" / "pressure.csv", ["time", "bottom", "top", "bed"], ["s", "Pa", "Pa", "Pa"],
            [(tt, 1000.0, 0.0, 1000.0) for tt in t])
        weight = N * 4 / 3 * math.pi * np.prod(SEMI_AXES[ar]) * (RHO_P - RHO_G) * G / (UPPER[0] * UPPER[1])
        obs = {"time_average": {"samples": 80, "start_s": 0.2, "first_sample_s": 0.2, "last_sample_s": 1.0,
                                "profiles": profiles, "vtk": "time_average_time_average.vtk"},
               "lacey": {"mean_mixing_index": 0.9, "average_from_s": 0.2, "label_split_m": BED_HEIGHT[ar] / 2,
                         "mean_mixing_index_by_cell_size": {"fine": 0.88, "medium": 0.9 if ar == "2.0" else 0.8, "coarse": 0.92},
                         "samples_averaged_by_cell_size": {"fine": 40, "medium": 40, "coarse": 40},
                         "cell_edges_m": {"fine": [0.0168, 0.012, 0.0168], "medium": [0.02, 0.012, 0.02],
                                          "coarse": [0.024, 0.012, 0.023]}},
               "pressure": {"samples": 1000, "average_from_s": 0.2, "drops": {"bed": {"mean_pa": 0.97 * weight, "std_pa": 50.0}}},
               **disp}
    if finished:
        (run / "summary.json").write_text(json.dumps(summary(kind, obs, 1.5 if kind == "umf" else 1.0), indent=2))


def ergun_by_hand():
    """Ergun's U_mf of the synthetic AR-2.0 bed, from the closed-form spheroid surface."""
    a, _, c = SEMI_AXES["2.0"]
    e = math.sqrt(1 - a * a / (c * c))
    surface = 2 * math.pi * a * a * (1 + c * math.asin(e) / (a * e))
    d_v = 2 * (a * a * c) ** (1 / 3)
    phi = math.pi * d_v**2 / surface
    z = BED_HEIGHT["2.0"] * (np.arange(N) + 0.5) / N
    H = 2 * z.mean()
    eps = 1 - N * (4 / 3 * math.pi * a * a * c) / (UPPER[0] * UPPER[1] * H)
    d = phi * d_v
    qa = 1.75 * RHO_G * (1 - eps) / (eps**3 * d)
    qb = 150 * MU * (1 - eps) ** 2 / (eps**3 * d * d)
    qc = -(1 - eps) * (RHO_P - RHO_G) * G
    return (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa), eps, phi


def main(source, work):
    source, work = Path(source), Path(work)
    if work.exists():
        shutil.rmtree(work)
    runs, report = work / "runs", work / "report"
    write_run(runs, "umf-ar2.0-paper", "2.0", "paper", "umf")
    write_run(runs, "umf-ar2.0-di-felice-1994", "2.0", "di-felice-1994", "umf")
    write_run(runs, "umf-ar0.5-paper", "0.5", "paper", "umf")
    write_run(runs, "umf-ar1.5-paper", "2.0", "paper", "umf", finished=False)  # still running
    write_run(runs, "bubbling-ar2.0", "2.0", "paper", "bubbling")
    write_run(runs, "bubbling-ar0.5", "0.5", "paper", "bubbling", restarted=True)
    res = subprocess.run([sys.executable, str(source / "tools" / "paper_report.py"), str(report), str(runs),
                          "--commit", "abc1234"], capture_output=True, text=True)
    failures = []
    if res.returncode != 0:
        print(res.stdout, res.stderr)
        return 1
    if "Traceback" in res.stderr:
        failures.append(f"a figure failed:\n{res.stderr}")
    md = (report / "report.md").read_text()
    results = json.loads((report / "results.json").read_text())
    if results.get("commit") != "abc1234":
        failures.append(f"commit {results.get('commit')!r}, expected 'abc1234'")
    fields = {"umf_m_s", "umf_by_form", "mean_mixing_index", "dispersion_m2_s", "simulated_s", "particles", "wall_s",
              "voidage_form"}
    for ar in ("0.5", "0.75", "1.5", "2.0"):
        if ar not in results or not fields <= set(results[ar]):
            failures.append(f"results.json[{ar!r}] lacks {sorted(fields - set(results.get(ar, {})))}")
    expected, eps, phi = ergun_by_hand()
    got = results["2.0"].get("ergun_umf_m_s")
    if got is None or abs(got - expected) > 1e-4 * expected:
        failures.append(f"Ergun U_mf of AR 2.0: {got}, by hand {expected} (eps {eps}, phi {phi})")
    if abs((results["2.0"].get("settled_bed_voidage") or 0) - eps) > 1e-9:
        failures.append(f"bed voidage {results['2.0'].get('settled_bed_voidage')}, by hand {eps}")
    # umf_m_s is the reading of the checkout's decks (cases/paper-bed/umf.yaml), whichever the lead chose.
    deck_file = source / "cases" / "paper-bed" / "umf.yaml"
    default = (yaml.safe_load(deck_file.read_text())["coupling"]["drag"].get("voidage_form", "paper")
               if deck_file.exists() else "paper")
    synthetic_umf = {"paper": 0.9, "di-felice-1994": 1.08}
    checks = [(results["2.0"]["umf_m_s"], synthetic_umf.get(default), f"umf_m_s of AR 2.0 (default form {default})"),
              (results["2.0"]["umf_by_form"]["paper"], 0.9, "umf of AR 2.0, paper"),
              (results["2.0"]["umf_by_form"]["di-felice-1994"], 1.08, "umf of AR 2.0, di-felice-1994"),
              (results["2.0"]["mean_mixing_index"], 0.9, "mean MI (medium cells) of AR 2.0"),
              (results["2.0"]["particles"], N, "particles of bubbling-ar2.0"),
              (results["2.0"]["simulated_s"], 1.0, "simulated_s of bubbling-ar2.0"),
              # continued once: 500 s before the restart (log.txt) + summary.json's 100 s
              (results["0.5"]["wall_s"], 600.0, "wall_s of the restarted bubbling-ar0.5")]
    for got, want, what in checks:
        if got is None or want is None or abs(got - want) > 1e-9 * abs(want):
            failures.append(f"{what}: {got}, expected {want}")
    if results["2.0"]["voidage_form"] != "paper":
        failures.append(f"voidage_form {results['2.0']['voidage_form']!r}")
    # The synthetic D_z leaves the ballistic regime between 0.05 and 0.1 s: the rule picks 0.1 s.
    if results.get("dispersion_window_s") != 0.1:
        failures.append(f"dispersion window {results.get('dispersion_window_s')}, expected 0.1")
    for ar in ("0.75", "1.5"):
        if any(results[ar][k] is not None for k in ("umf_m_s", "mean_mixing_index", "dispersion_m2_s", "particles")):
            failures.append(f"AR {ar} has no finished run but results.json has values: {results[ar]}")
    for text in ("not run", "incomplete (no summary.json yet", "Table 4", "abc1234", "continued with --restart"):
        if text not in md:
            failures.append(f"report.md lacks {text!r}")
    for png in ("fig7a_pressure_drop.png", "fig7b_umf.png", "fig8_ar2.0.png", "fig9_ar2.0.png", "fig10_voidage.png",
                "fig11_u_sz.png", "fig12_u_sx.png", "fig13_ar2.0.png", "fig14_ar0.5.png", "fig15_mixing_index.png",
                "fig16_dispersion.png", "dispersion_window.png"):
        if not (report / png).exists():
            failures.append(f"{png} not written")
        elif f"({png})" not in md:
            failures.append(f"{png} not in report.md")
    # The full-size ramps with the bubbling runs of another prefix (the wide slice's, --bubbling-prefix).
    mixed = work / "mixed_runs"
    write_run(mixed, "umf-ar2.0-paper", "2.0", "paper", "umf")
    write_run(mixed, "wide-umf-ar2.0-paper", "2.0", "paper", "umf")
    write_run(mixed, "wide-bubbling-ar2.0", "2.0", "paper", "bubbling")
    res = subprocess.run([sys.executable, str(source / "tools" / "paper_report.py"), str(work / "mixed_report"),
                          str(mixed), "--bubbling-prefix", "wide-"], capture_output=True, text=True)
    if res.returncode != 0:
        failures.append(f"--bubbling-prefix: exit {res.returncode}: {res.stderr}")
    else:
        mixed_md = (work / "mixed_report" / "report.md").read_text()
        mixed_results = json.loads((work / "mixed_report" / "results.json").read_text())
        if mixed_results["2.0"]["particles"] != N or mixed_results.get("bubbling_prefix") != "wide-":
            failures.append(f"--bubbling-prefix: results.json {mixed_results['2.0']}")
        for text in ("`wide-bubbling-ar2.0`", "bubbling runs from `wide-` runs", "fig8_ar2.0.png"):
            if text not in mixed_md:
                failures.append(f"--bubbling-prefix: report.md lacks {text!r}")
    # An empty RUNS_DIR gives a report too.
    res = subprocess.run([sys.executable, str(source / "tools" / "paper_report.py"), str(work / "empty_report"),
                          str(work / "no_runs")], capture_output=True, text=True)
    if res.returncode != 0 or not (work / "empty_report" / "results.json").exists():
        failures.append(f"empty RUNS_DIR: exit {res.returncode}: {res.stderr}")
    for f in failures:
        print("FAIL:", f)
    if not failures:
        print(f"paper_report self-test passed (Ergun U_mf of the AR-2.0 bed {expected:.4f} m/s, eps {eps:.4f}, "
              f"phi {phi:.4f})")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
