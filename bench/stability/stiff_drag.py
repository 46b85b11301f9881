"""Coupled stability with stiff drag (issue 20): 150 um glass beads in air
(stiff_drag.yaml) at gas steps from well below to above the particles' drag
relaxation time m / K. Reports the largest drag number dt_g K / m the run
saw, whether the run warned (it does above 1), how it ended (a blow-up is
stopped by the guard) and the final rms particle speed. Writes
bench/stability/STIFF_DRAG.md (nothing in it is edited by hand). Usage:
  /usr/bin/python3 bench/stability/stiff_drag.py [--gas-dts 1e-4,5e-3,0.1]
"""
import argparse
import csv
import json
import os
import subprocess
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
SQDEM = os.path.join(os.environ.get("SQDEM_BUILD_DIR", os.path.join(ROOT, "build")), "bin", "sqdem")
WORK = os.environ.get("SQDEM_BENCH_WORK", os.path.join(ROOT, "runs", "bench-stability"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gas-dts", default="1e-4,5e-3,0.1")
    args = ap.parse_args()
    lines = []
    start = time.monotonic()
    for dtg in [float(x) for x in args.gas_dts.split(",")]:
        end = max(0.05, 5 * dtg)
        out = os.path.join(WORK, f"stiff-drag-{dtg}")
        p = subprocess.run([SQDEM, "run", os.path.join(HERE, "stiff_drag.yaml"), "--out", out, "--overwrite",
                            "--set", f"gas.time.dt={dtg}", "--set", f"dem.end_time={end}"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        log = p.stdout.decode(errors="replace")
        warned = "WARNING: dt_g K / m" in log
        summary = os.path.join(out, "summary.json")
        if p.returncode == 0 and os.path.exists(summary):
            d = json.load(open(summary))["dem"]
            rows = [r for r in csv.DictReader(l for l in open(os.path.join(out, "monitors", "dem.csv"))
                                              if not l.startswith("#"))]
            outcome = "ran to the end"
            drag, rms = d["coupling"]["max_drag_number"], float(rows[-1]["rms_speed"])
            tau = dtg / drag if drag > 0 else float("nan")
        else:
            outcome = "stopped by the guard" if "blow-up" in log else f"error (exit {p.returncode})"
            drag = rms = tau = float("nan")
            if "drag number dt_g K / m reached " in log:  # the guard's report names it
                drag = float(log.split("drag number dt_g K / m reached ")[1].split()[0])
                tau = dtg / drag
                outcome += " (likely cause named: stiff drag)"
        lines.append(f"| {dtg:g} | {end:g} | {drag:.3g} | {tau:.3g} | {'yes' if warned else 'no'} | {outcome} | "
                     f"{rms:.3g} |")
        print(lines[-1], flush=True)
    with open(os.path.join(HERE, "STIFF_DRAG.md"), "w") as f:
        f.write("# Coupled stability with stiff drag\n\n")
        f.write(f"Written by bench/stability/stiff_drag.py on {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC "
                f"in {time.monotonic() - start:.0f} s. 400 glass beads of 150 um in air, inlet 0.03 m/s "
                "(stiff_drag.yaml); the DEM step is 0.2 of the Rayleigh time, the gas step as given. "
                "m / K = dt_g / (largest drag number): the shortest drag relaxation time the run met.\n\n")
        f.write("| gas dt [s] | main phase [s] | max dt_g K / m | m / K [s] | warned | outcome | final rms speed [m/s] |\n"
                "|---|---|---|---|---|---|---|\n")
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
