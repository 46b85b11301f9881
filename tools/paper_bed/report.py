"""The report: header, U_mf section, bubbling section, run table; report.md and results.json."""
import json
import os
import subprocess
import sys
import traceback
from datetime import datetime, timezone
from pathlib import Path

import yaml

from . import bubbling as bubbling_section
from . import umf as umf_section
from .runs import ASPECT_RATIOS, FORMS, PAPER_UMF, discover, number

REPO = Path(__file__).resolve().parents[2]


def commit_of_checkout():
    try:
        return subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def deck_form(path):
    return (((yaml.safe_load(Path(path).read_text()) or {}).get("coupling") or {}).get("drag") or {}).get("voidage_form")


def default_form(found):
    """The paper-bed decks' voidage_form, as scripts/run-paper-bed reads it: cases/paper-bed/umf.yaml of this
    checkout (then bubbling.yaml), else the deck a run names in summary.json, else 'paper'.
    Returns (form, where it was read, a warning or None)."""
    cases = REPO / "cases" / "paper-bed"
    forms = {deck: deck_form(cases / deck) for deck in ("umf.yaml", "bubbling.yaml") if (cases / deck).exists()}
    forms = {k: str(v) for k, v in forms.items() if v}
    if forms:
        deck, form = next(iter(forms.items()))
        warning = None
        if len(set(forms.values())) > 1:
            warning = (f"the decks disagree: {', '.join(f'{k}: {v}' for k, v in forms.items())} (the bubbling runs "
                       "use bubbling.yaml's unless overridden)")
        return form, f"cases/paper-bed/{deck}", warning
    for run in list(found["bubbling"].values()) + list(found["umf"].values()):
        path = Path(run.summary.get("deck", "")) if run.summary else None
        if path and path.is_file() and deck_form(path):
            return str(deck_form(path)), str(path), None
    return "paper", "built-in default (no deck found)", None


def expected_names(prefix, bubbling_prefix=None):
    names = [f"{prefix}umf-ar{ar}-{form}" for ar in ASPECT_RATIOS for form in FORMS]
    bp = prefix if bubbling_prefix is None else bubbling_prefix
    return names + [f"{bp}bubbling-ar{ar}" for ar in ASPECT_RATIOS]


def run_row(run):
    d = run.dem
    c = d.get("coupling") or {}
    t = c.get("timers") or {}
    parts = [number(t.get(k)) for k in ("dem_s", "coupling_s", "gas_s")]
    split = "-"
    if all(p is not None for p in parts) and sum(parts) > 0:
        split = " / ".join(f"{100 * p / sum(parts):.0f}" for p in parts)
    wall = run.wall_s()
    notes = []
    if run.restarted:
        segments = run.wall_time_segments()
        notes.append(f"continued with --restart ({len(segments)} processes; the rate and the split are the last one's)")
    if run.initial_state():
        notes.append(f"started from the settled bed of `{run.initial_state()}`")
    notes += run.shortened()
    rate = number(d.get("main_particle_steps_per_s"))
    iters = number(c.get("mean_pressure_iterations"))
    sim = run.simulated_s()
    settle = number(d.get("settle_time_s"))
    return (f"| `{run.name}` | {run.particles() if run.particles() is not None else '-'} | "
            f"{'-' if sim is None else f'{sim:.3f}'} | {'-' if settle is None else f'{settle:.3f}'} | "
            f"{'-' if wall is None else f'{wall:.0f}'} | "
            f"{'-' if rate is None else f'{rate:.3g}'} | {split} | {'-' if iters is None else f'{iters:.1f}'} | "
            f"{'; '.join(notes) or 'full'} |")


def effects(runs):
    """What the shortening does to the figures, for the kinds of shortening present."""
    out = []
    narrow = [r.name for r in runs if "x" in r.periodic or r.count != 35000]
    if narrow:
        out.append("- Narrow or reduced beds (" + ", ".join(f"`{n}`" for n in narrow) + "): the settled bed is "
                   "lower than the paper's ~0.3 m, so the pressure drop of Fig. 7a is smaller in proportion and "
                   "U_mf (set by the voidage and the drag, not by the height) stays comparable; with x periodic "
                   "there are no side walls, so Figs. 9-12 have no wall down-flow and no core-annulus structure, "
                   "and the bubbles are as wide as the slice; fewer sampling cells make MI noisier.")
    short = [r for r in runs if r.kind == "bubbling" and (r.simulated_s() or 0) < 10.0 - 1e-6]
    if short:
        out.append("- Short bubbling runs (" + ", ".join(f"`{r.name}` {r.simulated_s():.3g} s" for r in short)
                   + " of the paper's 10 s and more): the time averages of Figs. 9-12 and Table 4 cover fewer "
                   "bubbles (noisier, possibly asymmetric profiles); the paper's MI reaches its plateau only after "
                   "~10 s, so a mean MI over t >= average_from of a shorter run is a mean of the rising part and "
                   "lies below the equilibrium value; the D time means are less converged.")
    return out + ([""] if out else [])


def write(report_dir, runs_dir, prefix="", commit=None, window=None, bubbling_prefix=None):
    """bubbling_prefix: take the bubbling runs (and the U_mf they were run at) from runs of another prefix,
    e.g. the full-size ramps beside the wide slice's bubbling runs, where this machine cannot bubble the
    full bed for long."""
    report_dir, runs_dir = Path(report_dir), Path(runs_dir)
    report_dir.mkdir(parents=True, exist_ok=True)
    found = discover(runs_dir, prefix)
    bubbling_umf = None  # {(ar, form): U_mf} of the ramps the bubbling runs' inlet velocity came from
    if bubbling_prefix is not None and bubbling_prefix != prefix:
        other = discover(runs_dir, bubbling_prefix)
        found["bubbling"] = other["bubbling"]
        found["incomplete"] = ([r for r in found["incomplete"] if r.kind == "umf"]
                               + [r for r in other["incomplete"] if r.kind == "bubbling"])
        found["unreadable"] += [(n, why) for n, why in other["unreadable"] if "bubbling" in n]
        bubbling_umf = {key: number(run.of("umf-ramp").get("umf_m_s")) for key, run in other["umf"].items()}
    else:
        bubbling_prefix = prefix
    form, form_source, form_warning = default_form(found)
    commit = commit or commit_of_checkout()
    is_slice = prefix.startswith("slice")
    all_runs = list(found["umf"].values()) + list(found["bubbling"].values())
    present = {r.name for r in all_runs}
    incomplete = {r.name for r in found["incomplete"]}

    L = [f"# Paper study: ellipsoids of four aspect ratios in a bubbling bed{' (narrow periodic slice)' if is_slice else ''}",
         ""]
    L.append("Yang, Hu & Zhang, *Mixing and dispersion behaviours of ellipsoid particles in a bubbling fluidized "
             "bed*, secs. 3-4, Figs. 7-16, Tables 3-4. Generated by `tools/paper_report.py` from the run "
             "directories; nothing here is edited by hand.")
    L.append("")
    L.append(f"- commit: `{commit}`")
    L.append(f"- generated: {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC on {os.uname().nodename} "
             f"({os.cpu_count()} cores, nproc; shared with other work, wall times are indicative)")
    L.append(f"- runs: `{runs_dir}`{f', prefix `{prefix}`' if prefix else ''}")
    L.append(f"- default drag reading of the paper-bed decks: `voidage_form: {form}` (from {form_source}"
             + (f"; {form_warning}" if form_warning else "") + ")")
    other = [f"`{r.name}` ({r.form})" for r in found["bubbling"].values() if r.form != form]
    if other:
        L.append(f"- bubbling runs with another drag reading than the default: {', '.join(other)}; results.json's "
                 "`umf_m_s` is the default reading's, `voidage_form` the bubbling run's")
    if is_slice:
        L.append("- **slice runs**: a narrow periodic slice of the column (see the run table), for quick looks; "
                 "U_mf and the profiles are not the full bed's")
    if bubbling_prefix != prefix:
        L.append(f"- **bubbling runs from `{bubbling_prefix}` runs** (section 2, the run table says what they "
                 f"shortened): each at twice the U_mf of its own ramp (`{bubbling_prefix}umf-ar<AR>-<form>`), "
                 "not of the ramps of section 1")
    L.append("")
    status = []
    progress = {r.name: r.progress() for r in found["incomplete"]}
    for name in expected_names(prefix, bubbling_prefix):
        state = ("done" if name in present else
                 f"incomplete (no summary.json yet; {progress[name]})" if name in incomplete else "not run")
        status.append(f"{name}: {state}")
    extra = sorted((present | incomplete) - set(expected_names(prefix, bubbling_prefix)))
    L.append("Runs: " + "; ".join(status) + (f"; also: {', '.join(extra)}" if extra else "") + ".")
    for name, why in found["unreadable"]:
        L.append(f"- `{name}` not used: {why}")
    groups = {}
    for r in all_runs:
        if r.shortened():
            groups.setdefault("; ".join(r.shortened()), []).append(f"`{r.name}`")
    shortened = [f"{', '.join(names)}: {notes}" for notes, names in groups.items()]
    L.append("")
    L.append("Shortened against the paper (35,000 particles, 0.252 m wide with side walls, >= 10 s bubbling): "
             + ("; ".join(shortened) if shortened else "nothing") + ".")
    L.append("")
    L += effects(all_runs)

    try:
        umf_lines, umf_table = umf_section.section(found["umf"], form, report_dir)
    except Exception as e:  # a bug or a run this tool cannot read must not cost the rest of the report
        traceback.print_exc(file=sys.stderr)
        umf_lines, umf_table = [f"*The U_mf section failed: {type(e).__name__}: {e}*", ""], {}
    L += umf_lines
    try:
        bub_lines, bub_results, chosen = bubbling_section.section(
            found["bubbling"], report_dir, window, is_slice or bubbling_prefix != prefix,
            bubbling_umf if bubbling_umf is not None else
            {(ar, f): v for ar, row in umf_table.items() for f, v in row["measured"].items() if v is not None})
    except Exception as e:
        traceback.print_exc(file=sys.stderr)
        bub_lines, bub_results, chosen = [f"*The bubbling section failed: {type(e).__name__}: {e}*", ""], {}, None
    L += bub_lines

    L.append("## 3. Runs")
    L.append("")
    L.append("| run | particles | simulated main phase [s] | settling (simulated, no gas) [s] | wall [s] "
             "| particle-steps/s (main phase) | DEM / coupling / gas [%] | mean pressure iterations "
             "| continued / shortened |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    by_name = {r.name: r for r in all_runs}
    for name in expected_names(prefix, bubbling_prefix) + extra:
        if name in by_name:
            L.append(run_row(by_name[name]))
        else:
            L.append(f"| `{name}` | {'incomplete' if name in incomplete else 'not run'} | | | | | | | |")
    L.append("")
    L.append("Settling: `dem.settle_time_s`, the simulated time the bed took to come to rest without gas (for a "
             "run started from another run's settled bed, `dem.initial_state`, that run's; not simulated again). Wall: summary.json `wall_time_s` (the sum over log.txt's processes for a "
             "continued run). "
             "Particle-steps/s: `dem.main_particle_steps_per_s` (the gas-coupled main phase, no filling or "
             "settling). Split: `dem.coupling.timers` (DEM sub-steps; DPVM voidage, force mapping and drag; the "
             "gas PISO step with its pressure solves).")
    L.append("")

    results = {"commit": commit, "generated_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
               "prefix": prefix, "bubbling_prefix": bubbling_prefix, "default_voidage_form": form,
               "dispersion_window_s": chosen}
    for ar in ASPECT_RATIOS:
        row = umf_table.get(ar, {"measured": {}})
        run = found["bubbling"].get(ar)
        b = bub_results.get(ar, {})
        results[ar] = {
            "umf_m_s": row["measured"].get(form),
            "umf_by_form": {f: row["measured"].get(f) for f in FORMS},
            "paper_umf_m_s": PAPER_UMF[ar],
            "ergun_umf_m_s": row.get("ergun"),
            "wen_yu_umf_m_s": row.get("wen_yu"),
            "settled_bed_voidage": row.get("eps"),
            "sphericity": row.get("phi"),
            "mean_mixing_index": b.get("mean_mixing_index"),
            "dispersion_m2_s": b.get("dispersion_m2_s"),
            "simulated_s": run.simulated_s() if run else None,
            "particles": run.particles() if run else None,
            "wall_s": run.wall_s() if run else None,
            "voidage_form": run.form if run else None,
            # simulated_s, particles, wall_s above are the bubbling run's; the ramps' here.
            "umf_runs": {f: {"run": r.name, "simulated_s": r.simulated_s(), "particles": r.particles(),
                             "wall_s": r.wall_s()} for f, r in row.get("runs", {}).items()},
        }
    (report_dir / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    (report_dir / "report.md").write_text("\n".join(L) + "\n")
    return report_dir / "report.md"
