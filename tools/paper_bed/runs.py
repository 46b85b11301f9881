"""The run directories of the study and what the report reads from each.

Names (made by scripts/run-cases paper; PREFIX is '' or 'slice-'):
  PREFIX umf-ar<AR>-<form>   the U_mf ramp of cases/paper-bed/umf.yaml, form = coupling.drag.voidage_form
  PREFIX bubbling-ar<AR>     the bubbling run of cases/paper-bed/bubbling.yaml at 2 U_mf
The aspect ratio and the drag reading are taken from the run's deck.resolved.yaml (the name is only
used to find the directory), so a run named without them (e.g. 'slice-umf-paper') is still placed.
"""
import json
import math
import re
from pathlib import Path

import h5py
import numpy as np
import yaml

from . import physics

ASPECT_RATIOS = ["0.5", "0.75", "1.5", "2.0"]
FORMS = ["paper", "di-felice-1994"]
# Sec. 4.1 of the paper: U_mf [m/s] by AR.
PAPER_UMF = {"0.5": 0.6, "0.75": 0.825, "1.5": 0.95, "2.0": 0.975}
# Table 4 of the paper: D_x [m^2/s], D_y, D_z by AR.
PAPER_DISPERSION = {"0.5": (0.7142e-3, 0.8858e-5, 0.8260e-2), "0.75": (0.7794e-3, 0.9496e-5, 1.1085e-2),
                    "1.5": (0.7577e-3, 0.7954e-5, 0.9761e-2), "2.0": (0.7406e-3, 0.7469e-5, 0.9673e-2)}
FULL_WIDTH_M, FULL_PARTICLES = 0.252, 35000


def ar_key(semi_axes):
    """The paper's AR label ('0.5', ...) nearest to c / a (Table 3's semi-axes give 0.5, 0.755, 1.51, 2.0),
    or c / a itself to 3 digits when none is within 5%."""
    a, _, c = (float(v) for v in semi_axes)
    ratio = c / a
    best = min(ASPECT_RATIOS, key=lambda k: abs(math.log(ratio / float(k))))
    return best if abs(ratio / float(best) - 1) < 0.05 else f"{ratio:.3g}"


def number(value):
    """A finite float, or None (null, missing, text, nan)."""
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def read_csv(path):
    """Columns of an sqdem monitor CSV (header, then a '#' units row) as float arrays (nan for text)."""
    with open(path) as f:
        lines = [line.rstrip("\n") for line in f if line.strip() and not line.startswith("#")]
    if not lines:
        return {}
    names = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]

    def value(text):
        try:
            return float(text)
        except ValueError:
            return math.nan

    return {name: np.array([value(r[k]) if k < len(r) else math.nan for r in rows]) for k, name in enumerate(names)}


class Run:
    """One run directory: deck, summary (None while the run has not finished), log, snapshots."""

    def __init__(self, path, kind):
        self.path = Path(path)
        self.name = self.path.name
        self.kind = kind  # 'umf' or 'bubbling'
        self.deck = yaml.safe_load((self.path / "deck.resolved.yaml").read_text())
        summary = self.path / "summary.json"
        self.summary = json.loads(summary.read_text()) if summary.exists() else None
        self.log = (self.path / "log.txt").read_text(errors="replace") if (self.path / "log.txt").exists() else ""
        group = self.deck["particles"][0]
        self.semi_axes = [float(v) for v in group["semi_axes"]]
        self.ar = ar_key(self.semi_axes)
        self.form = str(self.deck.get("coupling", {}).get("drag", {}).get("voidage_form", "?"))
        lo, hi = self.deck["domain"]["lower"], self.deck["domain"]["upper"]
        self.lower, self.upper = np.array(lo, dtype=float), np.array(hi, dtype=float)
        self.area = float((hi[0] - lo[0]) * (hi[1] - lo[1]))
        self.periodic = [str(p) for p in self.deck["domain"].get("periodic", [])]
        self.rho_g = float(self.deck["gas"]["density"])
        self.mu = float(self.deck["gas"]["viscosity"])
        materials = {m["name"]: m for m in self.deck["materials"]}
        self.rho_p = float(materials[group["material"]]["density"])
        self.count = int(sum(int(g.get("count", 0)) for g in self.deck["particles"]))
        self.end_time = float(self.deck["dem"]["end_time"])

    # ---- state -------------------------------------------------------------------------------------
    @property
    def finished(self):
        return self.summary is not None

    @property
    def dem(self):
        return (self.summary or {}).get("dem", {})

    def observer(self, name):
        return ((self.summary or {}).get("observers") or {}).get(name) or {}

    DEFAULT_NAMES = {"umf-ramp": "umf", "lacey": "lacey", "time-average": "time_average",
                     "pressure-probes": "pressure", "bed-height": "bed_height"}

    def name_of(self, model):
        """Name of the deck's (first) observer of this model, else the name the paper-bed decks use."""
        o = next((o for o in self.deck.get("observers", []) if o.get("model") == model), None)
        return str(o.get("name", self.DEFAULT_NAMES.get(model, model))) if o else self.DEFAULT_NAMES.get(model, model)

    def of(self, model):
        """summary.json's results of the deck's observer of this model ({} when absent)."""
        return self.observer(self.name_of(model))

    def observer_deck(self, name):
        return next((o for o in self.deck.get("observers", []) if o.get("name", o.get("model")) == name), None)

    def progress(self):
        """'t = X of Y s' from the last progress line of log.txt (a run still going), or ''."""
        lines = re.findall(r"main: t = ([0-9.]+) / ([0-9.]+) s", self.log)
        return f"main phase at t = {float(lines[-1][0]):.3g} of {float(lines[-1][1]):g} s" if lines else "not in the main phase yet"

    def initial_state(self):
        """The run whose settled bed this one started from (log.txt 'settled bed from DIR:'), or None."""
        m = re.search(r"settled bed from (\S+?):", self.log)
        return Path(m.group(1)).name if m else None

    @property
    def restarted(self):
        return "restarted from the checkpoint" in self.log

    def wall_time_segments(self):
        """Wall seconds of each process that worked on the run (log.txt restarts its clock '[ t s]' in
        every process; a continued run appends): the last time stamp before each new start line."""
        segments, last = [], None
        for line in self.log.splitlines():
            m = re.match(r"\[\s*([0-9.]+) s\] (.*)", line)
            if not m:
                continue
            if re.match(r"sqdem \S+: case ", m.group(2)) and last is not None:
                segments.append(last)
            last = float(m.group(1))
        if last is not None:
            segments.append(last)
        return segments

    def wall_s(self):
        """Total wall time: summary.json's for one process; the sum over the log's segments for a run
        continued with --restart (summary.json covers the last process only)."""
        own = number((self.summary or {}).get("wall_time_s"))
        if self.restarted:
            segments = self.wall_time_segments()
            if segments:
                return sum(segments[:-1]) + (own if own is not None else segments[-1])
        return own

    def simulated_s(self):
        return number(self.dem.get("main_phase_s"))

    def particles(self):
        n = self.dem.get("particles_final")
        return int(n) if isinstance(n, (int, float)) else None

    def shortened(self):
        """What differs from the paper's full run: simulated time, width, periodic x, particle count."""
        notes = []
        t = self.simulated_s()
        if t is not None and t < self.end_time * (1 - 1e-6):
            notes.append(f"simulated {t:.3g} s of the deck's {self.end_time:g} s")
        width = self.upper[0] - self.lower[0]
        if abs(width - FULL_WIDTH_M) > 1e-6:
            notes.append(f"width {1e3 * width:.0f} mm of {1e3 * FULL_WIDTH_M:.0f} mm")
        if "x" in self.periodic:
            notes.append("periodic in x (no side walls)")
        if self.count != FULL_PARTICLES:
            notes.append(f"{self.count} particles of {FULL_PARTICLES}")
        if self.end_time < self.paper_end_time():
            notes.append(f"deck end_time {self.end_time:g} s, paper {self.paper_end_time():g} s")
        return notes

    def paper_end_time(self):
        return 10.0 if self.kind == "bubbling" else 0.0

    # ---- particles ---------------------------------------------------------------------------------
    def snapshots(self):
        """(time, step, path) of the particle snapshots, in time order."""
        if not hasattr(self, "_snapshots"):
            entries = []
            for path in sorted((self.path / "particles").glob("snapshot_*.h5")):
                try:
                    with h5py.File(path, "r") as f:
                        entries.append((float(f.attrs["time"]), int(f.attrs["step"]), path))
                except OSError:
                    continue  # being written
            entries.sort(key=lambda e: (e[0], e[1]))
            self._snapshots = entries
        return self._snapshots

    def snapshot_near(self, t):
        snaps = self.snapshots()
        return min(snaps, key=lambda s: abs(s[0] - t)) if snaps else None

    def particle_volume(self):
        a, b, c = self.semi_axes
        return physics.ellipsoid_volume(a, b, c)

    def gas_field(self, step):
        """eps_g (nz, ny, nx) and u_g (nz, ny, nx, 3) of fields/fields_<step>.h5, or None."""
        path = self.path / "fields" / f"fields_{step}.h5"
        if not path.exists():
            return None
        with h5py.File(path, "r") as f:
            return {"eps_g": f["eps_g"][()], "u_g": f["u_g"][()] if "u_g" in f else None}

    def grid(self):
        cells = np.array(self.deck["gas"]["cells"], dtype=int)
        return self.lower, (self.upper - self.lower) / cells, cells


def load_snapshot(path):
    with h5py.File(path, "r") as f:
        data = {k: f[k][()] for k in ("position", "velocity", "quaternion", "semi_axes", "id") if k in f}
        data["time"], data["step"] = float(f.attrs["time"]), int(f.attrs["step"])
    return data


def settled_bed(run):
    """(eps, H, N) of the run's first snapshot (main-phase t = 0: the settled bed), or None."""
    snaps = run.snapshots()
    if not snaps:
        return None
    try:
        data = load_snapshot(snaps[0][2])
    except (OSError, KeyError):
        return None
    n = len(data["position"])
    if n == 0:
        return None
    eps, height = physics.settled_voidage(data["position"][:, 2], run.lower[2], n, run.particle_volume(), run.area)
    return eps, height, n


def discover(runs_dir, prefix=""):
    """{'umf': {(ar, form): Run}, 'bubbling': {ar: Run}, 'incomplete': [names], 'unreadable': [(name, why)]}.
    A directory without summary.json is a run still going (or stopped before its end): listed as
    incomplete and not used."""
    found = {"umf": {}, "bubbling": {}, "incomplete": [], "unreadable": []}
    runs_dir = Path(runs_dir)
    if not runs_dir.is_dir():
        return found
    pattern = re.compile(rf"^{re.escape(prefix)}(umf|bubbling)(?:-|$)")
    for path in sorted(p for p in runs_dir.iterdir() if p.is_dir()):
        m = pattern.match(path.name)
        if not m or (not prefix and path.name.startswith("slice-")):
            continue
        if not (path / "deck.resolved.yaml").exists():
            continue
        try:
            run = Run(path, m.group(1))
        except Exception as e:  # a deck this tool cannot read: say so, keep going
            found["unreadable"].append((path.name, f"{type(e).__name__}: {e}"))
            continue
        if not run.finished:
            found["incomplete"].append(run)
            continue
        table, key = (found["umf"], (run.ar, run.form)) if run.kind == "umf" else (found["bubbling"], run.ar)
        canonical = (f"{prefix}umf-ar{run.ar}-{run.form}" if run.kind == "umf" else f"{prefix}bubbling-ar{run.ar}")
        if key in table:  # two runs of the same case: the one with the canonical name wins
            keep, drop = (run, table[key]) if run.name == canonical else (table[key], run)
            found["unreadable"].append((drop.name, f"a second {run.kind} run of AR {run.ar}"
                                                   f"{', form ' + run.form if run.kind == 'umf' else ''} "
                                                   f"(using {keep.name})"))
            table[key] = keep
            continue
        table[key] = run
    return found
