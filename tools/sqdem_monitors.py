"""Readers shared by the plotting tools: monitors/<name>.csv and summary.json of a run directory."""
import csv
import json
import math
from pathlib import Path


def to_float(value: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan  # text columns of some monitors (e.g. dem.csv's phase)


def read_monitor(path: Path) -> dict:
    """Columns by name as floats; the units row (starting with '#') is skipped."""
    with open(path, newline="") as f:
        reader = csv.DictReader(line for line in f if not line.startswith("#"))
        columns = {name: [] for name in reader.fieldnames or []}
        for row in reader:
            for name, value in row.items():
                if name in columns:
                    columns[name].append(to_float(value))
    return columns


def observer_summary(run_dir: Path, name: str) -> dict:
    """summary.json's observers.<name>, or {} when the run has none."""
    summary = run_dir / "summary.json"
    if not summary.exists():
        return {}
    return json.loads(summary.read_text()).get("observers", {}).get(name, {}) or {}
