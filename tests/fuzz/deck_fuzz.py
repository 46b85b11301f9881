"""Deck fuzzer (issue 20): seeded mutations of the shipped decks through
`sqdem check` and short `sqdem run`s.

Every outcome must be a success (exit 0) or a clean error (exit 1 or 2 with
a message): no signal, no other exit code, no hang past the time limit, and
no file written outside the run directory (each run starts in an empty
working directory that must stay empty, and the escape targets the
mutations name must not appear).

Mutations: a value's type (string, list, map, null, boolean), extreme values
(0, negative, 1e308, 1e-300, huge integers, .nan, .inf), a deleted key, an
unknown key, a duplicated key line, syntax damage (a deleted or inserted
character, a truncated file, a tab), and names that would escape
(../../x, an absolute path). Usage:

  deck_fuzz.py SQDEM SOURCE_DIR WORK_DIR [--seed S] [--checks N] [--runs M]
               [--check-timeout T] [--run-timeout T]

Prints one line per failure and a summary; exits 1 if anything failed.
"""
import argparse
import copy
import glob
import os
import random
import shutil
import subprocess
import sys
import time

import yaml

ESCAPES = ["../../fuzz-escape", "/tmp/sqdem-fuzz-escape", "a/../../fuzz-escape"]
EXTREMES = [0, -1, -1e308, 1e308, 1e-300, 2**63, -(2**63), 1e20, float("nan"), float("inf"), 0.5, 3]
TYPES = ["text", [1, 2], {"a": 1}, None, True, [], {}]


def leaves(node, path=()):
    """Every (path, value) in the tree, maps and lists included."""
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from leaves(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from leaves(v, path + (i,))


def get_parent(tree, path):
    node = tree
    for p in path[:-1]:
        node = node[p]
    return node


def tree_mutation(rng, tree):
    tree = copy.deepcopy(tree)
    paths = [p for p, _ in leaves(tree) if p]
    path = rng.choice(paths)
    parent, key = get_parent(tree, path), path[-1]
    kind = rng.choice(["type", "extreme", "extreme", "scale", "delete", "unknown", "escape"])
    value = parent[key]
    if kind == "type":
        parent[key] = copy.deepcopy(rng.choice(TYPES))
    elif kind == "extreme":
        parent[key] = rng.choice(EXTREMES)
    elif kind == "scale" and isinstance(value, (int, float)) and not isinstance(value, bool):
        parent[key] = value * rng.choice([1e6, 1e-6, -1, 1e3, 0])
    elif kind == "scale" and isinstance(value, list) and value and all(
            isinstance(v, (int, float)) for v in value):
        parent[key] = [v * rng.choice([1e6, 1e-6, -1]) for v in value]
    elif kind == "delete":
        del parent[key]
    elif kind == "unknown" and isinstance(value, dict):
        value["unknwon_key"] = 1
    elif kind == "escape":
        if isinstance(value, dict):
            value["name"] = rng.choice(ESCAPES)
        else:
            parent[key] = rng.choice(ESCAPES)
    else:
        parent[key] = rng.choice(EXTREMES)
    return f"{kind} at {'.'.join(map(str, path))}", yaml.safe_dump(tree, sort_keys=False)


def text_mutation(rng, text):
    kind = rng.choice(["duplicate", "delete-char", "insert-char", "truncate", "tab", "nest"])
    lines = text.splitlines(keepends=True)
    if kind == "duplicate":
        keyed = [i for i, l in enumerate(lines) if ":" in l and not l.lstrip().startswith("#")]
        i = rng.choice(keyed)
        lines.insert(i + 1, lines[i])
        return f"duplicate line {i + 1}", "".join(lines)
    pos = rng.randrange(max(1, len(text)))
    if kind == "delete-char":
        return f"delete char {pos}", text[:pos] + text[pos + 1:]
    if kind == "insert-char":
        return f"insert char {pos}", text[:pos] + rng.choice(":[]{}-#&*!|>'\"%@`,") + text[pos:]
    if kind == "truncate":
        return f"truncate at {pos}", text[:pos]
    if kind == "tab":
        return f"tab at {pos}", text[:pos] + "\t" + text[pos:]
    depth = rng.choice([80, 500, 2000])
    return f"nest {depth}", text + "\nextra_nesting: " + "[" * depth + "]" * depth + "\n"


def mutate(rng, source):
    if rng.random() < 0.6:
        return tree_mutation(rng, yaml.safe_load(source))
    return text_mutation(rng, source)


def classify(proc_code, output, elapsed, limit):
    if proc_code is None:
        return f"hang (no exit within {limit} s)"
    if proc_code < 0:
        return f"killed by signal {-proc_code}"
    if proc_code == 0:
        return ""
    if proc_code in (1, 2):
        return "" if output.strip() else f"exit {proc_code} without a message"
    return f"exit {proc_code}"


def execute(cmd, cwd, limit):
    start = time.monotonic()
    try:
        p = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=limit)
        return p.returncode, p.stdout.decode(errors="replace"), time.monotonic() - start
    except subprocess.TimeoutExpired as e:
        return None, (e.stdout or b"").decode(errors="replace"), limit


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sqdem")
    ap.add_argument("src")
    ap.add_argument("work")
    ap.add_argument("--seed", type=int, default=20)
    ap.add_argument("--checks", type=int, default=150)
    ap.add_argument("--runs", type=int, default=12)
    ap.add_argument("--check-timeout", type=float, default=30)
    ap.add_argument("--run-timeout", type=float, default=60)
    args = ap.parse_args()
    sqdem = os.path.abspath(args.sqdem)
    # One rank talks only to itself: Open MPI starts in half the time without probing transports.
    os.environ.setdefault("OMPI_MCA_btl", "self")
    os.environ.setdefault("OMPI_MCA_ess_singleton_isolated", "1")
    rng = random.Random(args.seed)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    decks = sorted(glob.glob(os.path.join(args.src, "cases", "*", "*.yaml")) +
                   glob.glob(os.path.join(args.src, "tests", "regression", "*", "*.yaml")))
    sources = {d: open(d).read() for d in decks}
    # Runs only of the small decks (seconds each), cut to a few steps.
    small = [d for d in decks if "/tests/regression/" in d]
    short = ["--set", "dem.end_time=0.002", "--set", "dem.settle.max_time=0.01",
             "--set", "dem.settle.check_interval=0.005"]
    failures, outcomes, t0 = [], {}, time.monotonic()
    for k in range(args.checks):
        deck = rng.choice(decks)
        what, text = mutate(rng, sources[deck])
        path = os.path.join(args.work, f"check-{k:04d}.yaml")
        with open(path, "w") as f:
            f.write(text)
        code, out, elapsed = execute([sqdem, "check", path], args.work, args.check_timeout)
        outcomes[code] = outcomes.get(code, 0) + 1
        problem = classify(code, out, elapsed, args.check_timeout)
        if problem:
            failures.append(f"check {path} ({os.path.basename(deck)}: {what}): {problem}: {out[-300:]!r}")
    t_check = time.monotonic() - t0
    run_outcomes = {}
    for k in range(args.runs):
        deck = rng.choice(small)
        what, text = mutate(rng, sources[deck])
        case = os.path.join(args.work, f"run-{k:03d}")
        cwd = os.path.join(case, "cwd")
        os.makedirs(cwd)
        path = os.path.join(case, "deck.yaml")
        with open(path, "w") as f:
            f.write(text)
        code, out, elapsed = execute([sqdem, "run", path, "--out", os.path.join(case, "out")] + short, cwd,
                                     args.run_timeout)
        run_outcomes[code] = run_outcomes.get(code, 0) + 1
        problem = classify(code, out, elapsed, args.run_timeout)
        if os.listdir(cwd):
            problem = (problem + "; " if problem else "") + f"wrote {os.listdir(cwd)} outside the run directory"
        extra = sorted(set(os.listdir(case)) - {"cwd", "deck.yaml", "out"})
        if extra:
            problem = (problem + "; " if problem else "") + f"wrote {extra} beside the run directory"
        if problem:
            failures.append(f"run {path} ({os.path.basename(deck)}: {what}): {problem}: {out[-300:]!r}")
    for target in ("/tmp/sqdem-fuzz-escape.csv", os.path.join(os.path.dirname(os.path.abspath(args.work)),
                                                                "fuzz-escape.csv")):
        if os.path.exists(target):
            failures.append(f"a mutated name escaped: {target} exists")
            os.remove(target)
    total = time.monotonic() - t0
    print(f"deck fuzzer, seed {args.seed}: {args.checks} checks in {t_check:.0f} s (exit codes {outcomes}), "
          f"{args.runs} runs in {total - t_check:.0f} s (exit codes {run_outcomes}); {len(failures)} failures")
    for f in failures:
        print("FAIL", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
