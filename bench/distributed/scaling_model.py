#!/usr/bin/python3
"""A surface-to-volume model of a distributed coupled run (issue 16), fitted to the 1- and 2-rank
runs of bench/distributed/paper_bed.sh, checked against the measured 2-rank time, and evaluated for
10^6 and 10^8 particles on 64 and 1024 ranks. Writes bench/distributed/SCALING_MODEL.md.

Usage: /usr/bin/python3 bench/distributed/scaling_model.py [RUN_DIR]
  RUN_DIR: paper_bed.sh's work directory (default $SQDEM_RUNS/bench-paper-bed, else runs/bench-paper-bed)

Model of one coupled step (n = N / P particles per rank, cube sub-domains):
  DEM      t_p n (1 + g(n))               g: ghosts per owned particle, a shell of w particle spacings
                                           on the sub-domain: g = ((n^(1/3) + 2 w)^3 - n) / n
  refresh  26 alpha + b g n / beta         one message to each of up to 26 neighbours per DEM step
  migrate  m n / k                         a migration of the local set every k DEM steps
  coupling c n / n_sub                     per gas step (DPVM, drag: the rank's own particles)
  gas      h (cells / P) / n_sub           per gas step, cells = N / 10 as in the paper bed
  seam     2 (8 x 8 bytes) cells / P^(1/3) / beta / n_sub   the per-cell particle sums to the gas's
                                           owners and the gas fields back (coupling/cell_halo.*): a rank's
                                           window is whole z-planes, so with cube sub-domains it holds
                                           cells / P^(1/3), not cells / P
t_p, m, k, c, h are fitted to the runs; w from the measured ghost range and particle spacing; alpha and
beta are assumptions (below). Observers reduce over ranks and snapshots and checkpoints are written
collectively, so at run time no rank holds every particle; every rank still reads the whole bed it
starts from (the checkpoint or the seed's insertion), shown as memory.
"""
import json
import math
import os
import statistics
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
root = here.parent.parent
work = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(os.environ.get("SQDEM_RUNS", root / "runs")) / "bench-paper-bed"
ALPHA = 2e-6  # s per message (MPI latency within a node or over InfiniBand), assumed
BETA = 5e9    # bytes/s per rank (memory or network), assumed
BYTES_PER_PARTICLE = 250  # a gathered particle (every field), for the memory column


def runs(ranks):
    out = []
    for d in sorted(work.glob(f"r{ranks}-*")):
        s = d / "summary.json"
        if s.exists():
            out.append(json.load(open(s))["dem"])
    if not out:
        sys.exit(f"scaling_model: no finished r{ranks}-* runs in {work} (run bench/distributed/paper_bed.sh)")
    return out


one, two = runs(1), runs(2)
med = lambda xs: statistics.median(xs)
n_total = one[0]["particles_final"]
sub = one[0]["coupling"]["dem_steps_per_gas_step"]
gas_steps = one[0]["coupling"]["gas_steps"]
steps = gas_steps * sub
cells = math.prod(one[0]["coupling"]["grid"])
t1 = med([r["main_wall_time_s"] for r in one])
t2 = med([r["main_wall_time_s"] for r in two])
# Fitted from the runs.
t_p = med([r["coupling"]["timers"]["dem_s"] for r in one]) / (n_total * steps)
c = med([r["coupling"]["timers"]["coupling_s"] for r in one]) / (n_total * gas_steps)
h = med([r["coupling"]["timers"]["gas_s"] for r in one]) / (cells * gas_steps)
d2 = [r["distributed"] for r in two]
owned, ghosts = med([d["owned"] for d in d2]), med([d["ghosts"] for d in d2])
g2 = ghosts / owned
mig_s, migs = med([d["migration_s"] for d in d2]), med([d["migrations"] for d in d2])
m = mig_s / migs / (owned + ghosts)
k = steps / migs
refresh = med([d["ghost_refresh_s"] for d in d2]) / steps
bytes_per_ghost = med([d["bytes_sent"] for d in d2]) / steps / ghosts
# The ghost shell in particle spacings: the paper bed's cut is one plane (2 ranks), ghosts on one side.
ghost_range = d2[0]["ghost_range_m"]
dv = 0.004  # the paper bed's d_v [m] (Table 3)
spacing = dv * (math.pi / (6 * 0.6)) ** (1 / 3)  # packing fraction 0.6
w = ghost_range / spacing


def step_time(n_total_, ranks, g=None):
    n = n_total_ / ranks
    if g is None:
        g = ((n ** (1 / 3) + 2 * w) ** 3 - n) / n if ranks > 1 else 0.0
    cells_ = n_total_ / (n_total / cells)
    dem = t_p * n * (1 + g)
    comm = (26 * ALPHA + bytes_per_ghost * g * n / BETA) if ranks > 1 else 0.0
    mig = m * n * (1 + g) / k if ranks > 1 else 0.0
    coupling = c * n / sub
    gas = h * cells_ / ranks / sub
    sums = (2 * 64 * cells_ / ranks ** (1 / 3) / BETA) / sub if ranks > 1 else 0.0
    return {"dem": dem, "comm": comm, "migrate": mig, "coupling": coupling, "gas": gas, "sums": sums, "g": g}


# Check: the model at 2 ranks with the measured ghost fraction, against the measured time.
model2 = step_time(n_total, 2, g=g2)
model2_total = sum(v for key, v in model2.items() if key != "g") * steps
model1_total = sum(v for key, v in step_time(n_total, 1).items() if key != "g") * steps
rows = []
for n_ in (1e6, 1e8):
    base = sum(v for key, v in step_time(n_, 1).items() if key != "g")
    for p in (64, 1024):
        st = step_time(n_, p)
        total = sum(v for key, v in st.items() if key != "g")
        rows.append((n_, p, n_ / p, st["g"], total, base / total / p,
                     {key: 100 * v / total for key, v in st.items() if key != "g"}))

out = here / "SCALING_MODEL.md"
with open(out, "w") as f:
    f.write("# Strong-scaling model of a distributed coupled run\n\n")
    f.write(f"Written by bench/distributed/scaling_model.py from the runs in {work} "
            f"(bench/distributed/paper_bed.sh: {n_total} AR-2 ellipsoids, grid of {cells} cells, "
            f"{gas_steps} gas steps of {sub} DEM steps). The model and its assumptions are in the script's "
            "docstring; alpha and beta are assumed, the rest fitted.\n\n")
    f.write("| fitted | value |\n|---|---|\n")
    f.write(f"| t_p, DEM per particle-step (1 rank) | {t_p:.3g} s |\n")
    f.write(f"| c, coupling per particle and gas step | {c:.3g} s |\n")
    f.write(f"| h, gas per cell and gas step | {h:.3g} s |\n")
    f.write(f"| ghosts per owned particle on 2 ranks | {g2:.3f} |\n")
    f.write(f"| ghost shell w (ghost range {ghost_range * 1e3:.2f} mm / spacing {spacing * 1e3:.2f} mm) | {w:.2f} spacings |\n")
    f.write(f"| m, migration per local particle | {m:.3g} s, every {k:.0f} DEM steps |\n")
    f.write(f"| bytes per ghost per step | {bytes_per_ghost:.0f} B |\n")
    f.write(f"| ghost refresh per step, measured | {refresh * 1e3:.3g} ms (model: {model2['comm'] * 1e3:.3g} ms) |\n")
    f.write(f"| assumed alpha, beta | {ALPHA:g} s per message, {BETA:g} B/s |\n\n")
    f.write(f"Check at 2 ranks: the model gives {model2_total:.1f} s for the main phase, measured {t2:.1f} s "
            f"(1 rank: model {model1_total:.1f} s, measured {t1:.1f} s). The model's refresh is latency and "
            "bandwidth only; the measured one also holds the waits for the slower rank.\n\n")
    f.write("| particles | ranks | per rank | ghosts per owned | s per DEM step | parallel efficiency | "
            "DEM / refresh / migrate / coupling / gas / cell seam [%] | the whole bed read by every rank at the start |\n")
    f.write("|---|---|---|---|---|---|---|---|\n")
    for n_, p, per, g, total, eff, split in rows:
        f.write(f"| {n_:.0e} | {p} | {per:.3g} | {g:.2f} | {total:.3g} | {eff:.2f} | "
                + " / ".join(f"{split[key]:.0f}" for key in ("dem", "comm", "migrate", "coupling", "gas", "sums"))
                + f" | {n_ * BYTES_PER_PARTICLE / 1e9:.2g} GB |\n")
    f.write("\nNotes (from the figures above): the ghost shell grows with the surface of a sub-domain, so the "
            "DEM efficiency falls as the particles per rank fall; the cell seam shrinks as P^(1/3) only, "
            "because a rank's cell window is whole z-planes; every rank reads the whole bed at the start, "
            "which 10^8 particles do not fit on one node's rank (a checkpoint read by sub-domain removes that).\n")
print(f"scaling_model: wrote {out}")
