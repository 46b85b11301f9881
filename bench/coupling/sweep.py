#!/usr/bin/python3
"""Run time against error of the coupling (bench/coupling/RESULTS.md).

Packed bed: 2000 fixed 1.2 mm spheres (periodic x, y), air at U = 0.1 m/s.
The pressure gradient between two probes inside the bed is compared with
Ergun's at the bed voidage measured from the particle centres between the
probes. With `gidaspow` (Ergun below eps = 0.8) the difference is the
discretisation error of DPVM + grid; with `holzer-sommerfeld` it is the
model's difference from Ergun (Di Felice voidage function, paper eq. 14).
Swept: DPVM sub-boxes per axis and the gas grid (cell size / d_p).

Terminal velocity: one 2 mm sphere (2500 kg/m^3) falling in a quiet viscous
liquid (1000 kg/m^3, 0.02 Pa s; Re ~ 10) in a column of 4 x 4 x >= 6 cells,
periodic in x and y; the speed after 0.25 s (14 relaxation times) against
the Hoelzer-Sommerfeld terminal velocity (bisection, eps = 1). Swept: cell
size / d and sub-boxes. The error is the particle's own momentum source
disturbing the gas it samples (self-induced velocity) plus the Di Felice
factor of the voidage its own volume leaves in its cell.

Usage: bench/coupling/sweep.py [BUILD_DIR] [--packed-only|--terminal-only]   (default: build)
"""
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

root = Path(__file__).resolve().parents[2]
args = [a for a in sys.argv[1:] if not a.startswith("--")]
build = Path(args[0]) if args else root / "build"
sqdem = build / "bin" / "sqdem"

D, RHO_P, MU, RHO_G, U = 1.2e-3, 1000.0, 1.8e-5, 1.225, 0.1
LX, LY, LZ = 0.02, 0.01, 0.04
Z1, Z2 = 0.003, 0.009  # probes inside the bed (its top is near 14 mm)

DECK = """name: packed-bed-sweep
materials:
  - {{name: glass, density: 1000, young: 1.2e5, poisson: 0.33, restitution: 0.97, friction: 0.1}}
domain: {{lower: [0, 0, 0], upper: [{lx}, {ly}, {lz}], periodic: [x, y]}}
walls:
  - {{type: plane, material: glass, point: [0, 0, 0], normal: [0, 0, 1]}}
particles:
  - {{count: 2000, semi_axes: [0.0006, 0.0006, 0.0006], material: glass,
     region: {{lower: [0, 0, 0], upper: [{lx}, {ly}, 0.035]}}}}
dem: {{end_time: 0.03, seed: 7, settle: {{speed_threshold: 0.005, max_time: 1.0}}}}
gas:
  density: {rho_g}
  viscosity: {mu}
  cells: [{nx}, {ny}, {nz}]
  boundaries:
    x_min: {{type: periodic}}
    x_max: {{type: periodic}}
    y_min: {{type: periodic}}
    y_max: {{type: periodic}}
    z_min: {{type: inlet, velocity: [0, 0, {u}]}}
    z_max: {{type: outlet, pressure: 0}}
  time: {{dt: 2e-4, scheme: implicit-euler}}
coupling:
  drag: {{model: {drag}}}
  sub_boxes: [{n}, {n}, {n}]
  particles: fixed
observers:
  - {{model: pressure-probes, every: 0.001, average_from: 0.02,
     probes: [{{name: low, point: [0.01, 0.005, {z1}]}}, {{name: high, point: [0.01, 0.005, {z2}]}}],
     drops: [{{name: bed, lower: low, upper: high}}]}}
output: {{snapshot_interval: 0.03, progress_interval: 1000}}
"""


def ergun(eps):
    return 150 * MU * U * (1 - eps) ** 2 / (eps**3 * D**2) + 1.75 * RHO_G * U**2 * (1 - eps) / (eps**3 * D)


def voidage_between_probes(run):
    snaps = sorted((run / "particles").glob("*.h5"))
    with h5py.File(snaps[-1]) as f:
        z = f["position"][:, 2]
    n = np.count_nonzero((z > Z1) & (z < Z2))
    return 1 - n * np.pi * D**3 / 6 / (LX * LY * (Z2 - Z1))


def run(drag, n, cells):
    with tempfile.TemporaryDirectory() as tmp:
        deck = Path(tmp) / "deck.yaml"
        nx, ny, nz = cells
        deck.write_text(DECK.format(lx=LX, ly=LY, lz=LZ, rho_g=RHO_G, mu=MU, nx=nx, ny=ny, nz=nz, u=U, drag=drag,
                                    n=n, z1=Z1, z2=Z2))
        out = Path(tmp) / "run"
        start = time.time()
        subprocess.run([str(sqdem), "run", str(deck), "--out", str(out)], check=True, capture_output=True)
        wall = time.time() - start
        summary = json.loads((out / "summary.json").read_text())
        dp = summary["observers"]["pressure"]["drops"]["bed"]["mean_pa"]
        eps = voidage_between_probes(out)
        coupling = summary["dem"]["coupling"]["timers"]["coupling_s"]
        gas = summary["dem"]["coupling"]["timers"]["gas_s"]
        steps = summary["dem"]["coupling"]["gas_steps"]
    grad = dp / (Z2 - Z1)
    return eps, grad, grad / ergun(eps) - 1, wall, coupling / steps, gas / steps


TERMINAL = """name: terminal-velocity-sweep
materials:
  - {{name: bead, density: 2500, young: 1e7, poisson: 0.3, restitution: 0.5, friction: 0.3}}
domain: {{lower: [0, 0, 0], upper: [{lx}, {lx}, {lz}], periodic: [x, y]}}
walls:
  - {{type: plane, material: bead, point: [0, 0, 0], normal: [0, 0, 1]}}
particles:
  - {{count: 1, semi_axes: [0.001, 0.001, 0.001], material: bead, orientation: fixed,
     region: {{lower: [{x0}, {x0}, {z0}], upper: [{x1}, {x1}, {z1}]}}}}
dem: {{end_time: 0.25, dt: 1e-4, settle: {{enabled: false}}}}
gas:
  density: 1000
  viscosity: 0.02
  cells: [4, 4, {nz}]
  boundaries:
    x_min: {{type: periodic}}
    x_max: {{type: periodic}}
    y_min: {{type: periodic}}
    y_max: {{type: periodic}}
    z_max: {{type: outlet, pressure: 0}}
  time: {{dt: 1e-3}}
coupling:
  drag: {{model: holzer-sommerfeld}}
  sub_boxes: [{n}, {n}, {n}]
output: {{monitor_interval: 0.25, progress_interval: 1000}}
"""


def hs_terminal():
    d, rp, rg, mu, g = 2e-3, 2500.0, 1000.0, 0.02, 9.81
    lo, hi = 1e-8, 10.0
    for _ in range(200):
        v = 0.5 * (lo + hi)
        re = rg * d * v / mu
        cd = 24 / re + 3 / np.sqrt(re) + 0.42  # eq. 16 with phi = phi_perp = 1
        if 0.5 * rg * np.pi * d * d / 4 * cd * v * v > (rp - rg) * np.pi * d**3 / 6 * g:
            hi = v
        else:
            lo = v
    return 0.5 * (lo + hi)


def terminal(ratio, n):
    d = 2e-3
    h = ratio * d
    nz = max(6, int(0.04 / h) + 3)  # room for the ~26 mm fall
    x = 1.5 * h
    z = (nz - 1.5) * h
    with tempfile.TemporaryDirectory() as tmp:
        deck = Path(tmp) / "deck.yaml"
        deck.write_text(TERMINAL.format(lx=4 * h, lz=nz * h, nz=nz, x0=x - 0.00101, x1=x + 0.00101, z0=z - 0.00101,
                                        z1=z + 0.00101, n=n))
        out = Path(tmp) / "run"
        start = time.time()
        subprocess.run([str(sqdem), "run", str(deck), "--out", str(out)], check=True, capture_output=True)
        wall = time.time() - start
        rows = (out / "monitors" / "dem.csv").read_text().splitlines()
        header = rows[0].split(",")
        speed = float(rows[-1].split(",")[header.index("rms_speed")])
    return speed, wall


def terminal_sweep():
    ref = hs_terminal()
    print(f"Hoelzer-Sommerfeld terminal velocity (eps = 1): {ref:.5f} m/s")
    lines = ["| cell / d | sub-boxes | v [m/s] | vs reference | run [s] |", "|---|---|---|---|---|"]
    for ratio in (2, 4, 8, 16):
        for n in (1, 3, 5, 8):
            v, wall = terminal(ratio, n)
            print(f"h = {ratio:2d} d, sub-boxes {n}^3: v = {v:.5f} m/s ({100 * (v / ref - 1):+.2f}%), run {wall:.1f} s",
                  flush=True)
            lines.append(f"| {ratio} | {n}^3 | {v:.5f} | {100 * (v / ref - 1):+.2f}% | {wall:.1f} |")
    print("\n".join(lines))


def main():
    if "--terminal-only" in sys.argv:
        terminal_sweep()
        return
    grids = {"h = 4.2 d": (4, 2, 8), "h = 2.4 d": (7, 3, 14), "h = 1.7 d": (10, 5, 20)}
    rows = []
    for drag in ("gidaspow", "holzer-sommerfeld"):
        for label, cells in grids.items():
            for n in (1, 3, 5, 8):
                if drag == "holzer-sommerfeld" and n not in (5,):
                    continue
                eps, grad, err, wall, c, g = run(drag, n, cells)
                rows.append((drag, label, n, eps, grad, err, wall, c, g))
                print(f"{drag:18s} {label:10s} sub-boxes {n}^3: eps {eps:.3f}  dp/L {grad:8.1f} Pa/m  "
                      f"vs Ergun {100 * err:+6.1f}%  run {wall:5.1f} s  coupling {1e3 * c:.2f} ms/step  "
                      f"gas {1e3 * g:.2f} ms/step", flush=True)
    lines = ["| drag | grid | sub-boxes | eps (centres) | dp/L [Pa/m] | vs Ergun | run [s] | coupling [ms/step] | gas [ms/step] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for drag, label, n, eps, grad, err, wall, c, g in rows:
        lines.append(f"| {drag} | {label} | {n}^3 | {eps:.3f} | {grad:.0f} | {100 * err:+.1f}% | {wall:.1f} | "
                     f"{1e3 * c:.2f} | {1e3 * g:.2f} |")
    print("\n".join(lines))
    if "--packed-only" not in sys.argv:
        terminal_sweep()


if __name__ == "__main__":
    main()
