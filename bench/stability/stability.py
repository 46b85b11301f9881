"""Stability stress table (issue 20): per shape family and DEM step as a
fraction alpha of the Rayleigh time (eq. 22), the largest alpha at which

  (a) a binary head-on collision keeps its restitution within 1% of the
      input 0.5 (median over repeats that start at other separations, so
      the contact begins at another phase of a step; spread = max - min);
  (b) an elastic (e = 1, frictionless) periodic gas of 40 particles keeps
      its kinetic energy: drift = |mean KE over the last tenth - over the
      first tenth| / first, within 1% over the stated number of steps;
  (c) a poured and settled bed of 200 holds its height (mean centre height
      changes by < 1% of d_v over 0.05 s more) and its deepest overlap
      stays below 1% of d_v (summary.json max_overlap_fraction);
  (d) no contact is left unresolved (summary.json contact.failures = 0 in
      every run of the row).

Writes bench/stability/RESULTS.md (nothing in it is edited by hand). Usage:
  /usr/bin/python3 bench/stability/stability.py [--families f1,f2] [--alphas a,b]
      [--repeats R] [--elastic-steps N] [--bed-count N] [--quick]
Run directories go to runs/bench-stability/ (or $SQDEM_BENCH_WORK).
"""
import argparse
import csv
import glob
import json
import math
import os
import statistics
import subprocess
import sys
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
SQDEM = os.path.join(os.environ.get("SQDEM_BUILD_DIR", os.path.join(ROOT, "build")), "bin", "sqdem")
WORK = os.environ.get("SQDEM_BENCH_WORK", os.path.join(ROOT, "runs", "bench-stability"))


def family(name):
    """Semi-axes and exponents of a family, d_v about 4 mm."""
    r = 0.002
    if name == "sphere":
        return [r, r, r], [2, 2]
    if name.startswith("ellipsoid-ar"):
        ar = float(name[len("ellipsoid-ar"):])
        a = r / ar ** (1.0 / 3.0)
        return [a, a, ar * a], [2, 2]
    if name.startswith("superquadric-n"):
        n = float(name[len("superquadric-n"):])
        # AR 2 like bench/dem's n = 4 family; its volume is near that of d_v = 4 mm.
        return [0.001405, 0.001405, 0.00281], [n, n]
    raise SystemExit(f"unknown family {name}")


def sqdem_run(deck, out, sets, timeout=1800):
    cmd = [SQDEM, "run", deck, "--out", out, "--overwrite"]
    for s in sets:
        cmd += ["--set", s]
    start = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    summary = os.path.join(out, "summary.json")
    data = json.load(open(summary)) if p.returncode == 0 and os.path.exists(summary) else None
    return p.returncode, data, p.stdout.decode(errors="replace"), time.monotonic() - start


def rows(out):
    path = os.path.join(out, "monitors", "dem.csv")
    if not os.path.exists(path):
        return []
    return list(csv.DictReader(l for l in open(path) if not l.startswith("#")))


def kinetic(r):
    return float(r["kinetic_translational"]) + float(r["kinetic_rotational"])


def shape_sets(name):
    axes, blk = family(name)
    return [f"particles.{k}.semi_axes=[{axes[0]}, {axes[1]}, {axes[2]}]" for k in range(4)], \
        [f"particles.{k}.blockiness=[{blk[0]}, {blk[1]}]" for k in range(4)], axes


def bounding_radius(axes, blk):
    """Farthest surface point of the super-quadric (eq. 4) from its centre, by sampling."""
    a, b, c = axes
    n1, n2 = blk
    th, ph = np.meshgrid(np.linspace(0, np.pi / 2, 400), np.linspace(0, np.pi / 2, 400))
    # Signed-power parametrisation of the first octant.
    x = a * np.cos(ph) ** (2 / n1) * np.cos(th) ** (2 / n2)
    y = b * np.cos(ph) ** (2 / n1) * np.sin(th) ** (2 / n2)
    z = c * np.sin(ph) ** (2 / n1)
    return float(np.sqrt(x * x + y * y + z * z).max())


def collision(name, alpha, repeats, failures, rayleigh):
    axes_sets, blk_sets, axes = shape_sets(name)
    # Regions just larger than the bounding sphere: the centres land within ~0.1% of it of the target.
    reach = 1.001 * bounding_radius(*family(name))
    c = axes[2]
    es = []
    for k in range(repeats):
        # Gaps of 1 mm plus k/repeats of the distance the two close in one step (2 x 0.5 m/s x dt).
        # (Insertion keeps bounding spheres apart: a flat shape starts farther away.)
        gap = 0.001 + (k / repeats) * 1.0 * alpha * rayleigh
        z = max(c, reach) + gap / 2
        box = lambda zc: [f"[{-reach}, {-reach}, {zc - reach}]", f"[{reach}, {reach}, {zc + reach}]"]
        lo0, hi0 = box(-z)
        lo1, hi1 = box(z)
        sets = axes_sets[:2] + blk_sets[:2] + [
            f"dem.rayleigh_fraction={alpha}",
            f"particles.0.region.lower={lo0}", f"particles.0.region.upper={hi0}",
            f"particles.1.region.lower={lo1}", f"particles.1.region.upper={hi1}"]
        out = os.path.join(WORK, f"collision-{name}-{alpha}-{k}")
        code, summary, log, _ = sqdem_run(os.path.join(HERE, "collision.yaml"), out, sets)
        rs = rows(out)
        if code != 0 or len(rs) < 2:
            print(f"collision {name} {alpha} {k}: exit {code}: {log[-300:]}", file=sys.stderr)
            es.append(float("nan"))
            continue
        failures.append(summary["dem"]["contact"]["failures"])
        es.append(math.sqrt(kinetic(rs[-1]) / kinetic(rs[0])))
    return es


def elastic(name, alpha, steps, failures, rayleigh):
    axes_sets, blk_sets, _ = shape_sets(name)
    end = steps * alpha * rayleigh
    sets = axes_sets + blk_sets + [f"dem.rayleigh_fraction={alpha}", f"dem.end_time={end}",
                                   f"output.monitor_interval={end / 200}"]
    out = os.path.join(WORK, f"elastic-{name}-{alpha}")
    code, summary, log, wall = sqdem_run(os.path.join(HERE, "elastic_gas.yaml"), out, sets)
    rs = rows(out)
    if code != 0 or len(rs) < 20:
        return float("nan"), "blow-up" if "blow-up" in log else f"exit {code}"
    failures.append(summary["dem"]["contact"]["failures"])
    ke = [kinetic(r) for r in rs]
    tenth = max(1, len(ke) // 10)
    first, last = statistics.mean(ke[:tenth]), statistics.mean(ke[-tenth:])
    return abs(last - first) / first, ""


def bed(name, alpha, count, failures):
    axes_sets, blk_sets, _ = shape_sets(name)
    sets = axes_sets[:1] + blk_sets[:1] + [f"dem.rayleigh_fraction={alpha}", f"particles.0.count={count}"]
    out = os.path.join(WORK, f"bed-{name}-{alpha}")
    code, summary, log, wall = sqdem_run(os.path.join(HERE, "bed.yaml"), out, sets)
    if code != 0:
        return float("nan"), float("nan"), "blow-up" if "blow-up" in log else f"exit {code}"
    failures.append(summary["dem"]["contact"]["failures"])
    snaps = sorted(glob.glob(os.path.join(out, "particles", "*.h5")))
    z0 = np.mean(h5py.File(snaps[0], "r")["position"][()][:, 2])
    z1 = np.mean(h5py.File(snaps[-1], "r")["position"][()][:, 2])
    dv = 0.004
    lost = summary["dem"]["particles_final"] < count
    return abs(z1 - z0) / dv, summary["dem"]["max_overlap_fraction"], "particles lost" if lost else ""


def rayleigh_time(name):
    axes_sets, blk_sets, _ = shape_sets(name)
    out = os.path.join(WORK, f"probe-{name}")
    code, summary, log, _ = sqdem_run(os.path.join(HERE, "elastic_gas.yaml"), out,
                                      axes_sets + blk_sets + ["dem.end_time=1e-5"])
    if code != 0:
        raise SystemExit(f"probe run for {name} failed: {log[-500:]}")
    return summary["dem"]["rayleigh_time_s"]


def largest(alphas, ok):
    best = None
    for a, good in zip(alphas, ok):
        if not good:
            break
        best = a
    return "< " + str(alphas[0]) if best is None else str(best)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--families", default="sphere,ellipsoid-ar0.2,ellipsoid-ar0.5,ellipsoid-ar2,ellipsoid-ar5,"
                                          "superquadric-n4,superquadric-n10")
    ap.add_argument("--alphas", default="0.05,0.1,0.2,0.3,0.5,0.7,1.0")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--elastic-steps", type=int, default=100000)
    ap.add_argument("--bed-count", type=int, default=200)
    ap.add_argument("--note", default="", help="a line on the configuration, printed in RESULTS.md")
    args = ap.parse_args()
    families = args.families.split(",")
    alphas = [float(a) for a in args.alphas.split(",")]
    os.makedirs(WORK, exist_ok=True)
    start = time.monotonic()
    detail, summary_rows = [], []
    for name in families:
        t_r = rayleigh_time(name)
        ok_a, ok_b, ok_c, ok_d = [], [], [], []
        for alpha in alphas:
            failures = []
            es = collision(name, alpha, args.repeats, failures, t_r)
            finite = [e for e in es if e == e]
            e_med = statistics.median(finite) if finite else float("nan")
            e_spread = (max(finite) - min(finite)) if finite else float("nan")
            err = abs(e_med - 0.5) / 0.5 if finite else float("nan")
            drift, why_b = elastic(name, alpha, args.elastic_steps, failures, t_r)
            height, overlap, why_c = bed(name, alpha, args.bed_count, failures)
            unresolved = sum(failures)
            a_ok = err <= 0.01 and len(finite) == len(es)
            b_ok = drift <= 0.01
            c_ok = height < 0.01 and overlap < 0.01 and not why_c
            d_ok = unresolved == 0
            ok_a.append(a_ok), ok_b.append(b_ok), ok_c.append(c_ok), ok_d.append(d_ok)
            detail.append(f"| {name} | {alpha} | {e_med:.4f} | {e_spread:.4f} | {100 * err:.2f} | "
                          f"{100 * drift:.3f}{' (' + why_b + ')' if why_b else ''} | {100 * height:.3f} | "
                          f"{100 * overlap:.3f}{' (' + why_c + ')' if why_c else ''} | {unresolved} |")
            print(detail[-1], flush=True)
        summary_rows.append(f"| {name} | {t_r:.3e} | {largest(alphas, ok_a)} | {largest(alphas, ok_b)} | "
                            f"{largest(alphas, ok_c)} | {largest(alphas, ok_d)} |")
    elapsed = time.monotonic() - start
    with open(os.path.join(HERE, "RESULTS.md"), "w") as f:
        f.write("# Stability stress table\n\n")
        f.write(f"Written by bench/stability/stability.py on {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC "
                f"in {elapsed / 60:.1f} min (nothing here is edited by hand). alpha = dt / t_Rayleigh (eq. 22).\n")
        if args.note:
            f.write(f"\n{args.note}\n")
        f.write(f"\nConfiguration: alphas {alphas}; (a) {args.repeats} head-on collisions per cell at "
                f"2 x 0.5 m/s, e = 0.5, started at gaps 1 mm + k/{args.repeats} of one step's approach; "
                f"(b) {args.elastic_steps} steps of 40 frictionless e = 1 particles in a periodic box, drift = "
                f"|mean KE over the last tenth of the monitor rows - over the first tenth| / first; "
                f"(c) {args.bed_count} particles poured, settled (rms < 5 mm/s, at most 0.6 s), then 0.05 s: "
                f"change of the mean centre height and the final deepest overlap, both in % of d_v = 4 mm; "
                f"(d) narrow-phase failures summed over the row's runs.\n\n")
        f.write("## Largest alpha passing each criterion (the sweep stops at the first failure)\n\n")
        f.write("| family | t_Rayleigh [s] | (a) e within 1% | (b) elastic drift <= 1% | "
                "(c) bed height and overlap < 1% | (d) no unresolved contact |\n|---|---|---|---|---|---|\n")
        f.write("\n".join(summary_rows) + "\n\n## Every cell\n\n")
        f.write("| family | alpha | e median | e spread | e error % | elastic drift % | bed height change % d_v | "
                "max overlap % d_v | unresolved |\n|---|---|---|---|---|---|---|---|---|\n")
        f.write("\n".join(detail) + "\n")
    print(f"bench/stability: wrote {os.path.join(HERE, 'RESULTS.md')} in {elapsed:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
