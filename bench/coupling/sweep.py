#!/usr/bin/python3
"""Run time against error of the coupling (bench/coupling/RESULTS.md).

Packed bed: 2000 fixed 1.2 mm spheres (periodic x, y), air at U = 0.1 m/s.
The pressure gradient between two probes inside the bed is compared with
Ergun's at the bed voidage measured from the particle centres between the
probes. With `gidaspow` (Ergun below eps = 0.8) the difference is the
discretisation error of DPVM + grid; with `holzer-sommerfeld` it is the
model's difference from Ergun (Di Felice voidage function, paper eq. 14).
Swept: DPVM sub-boxes per axis and the gas grid (cell size / d_p).

Usage: bench/coupling/sweep.py [BUILD_DIR]   (default: build)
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
build = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "build"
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


def main():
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


if __name__ == "__main__":
    main()
