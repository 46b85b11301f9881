#!/usr/bin/python3
"""Front view (x-z plane) of one particle snapshot of an sqdem run.

Usage: plot_snapshot.py RUN_DIR [--step N] [--colour-by colour|vz|vx] [-o FILE]

Each particle is drawn as the outline of its projection onto the x-z plane
(viewed along y). For an ellipsoid x^T A x = 1 with A = R diag(1/a^2, 1/b^2,
1/c^2) R^T (R = M(q), body -> world) the outline is exact: the silhouette seen
along y is the ellipse whose matrix is the Schur complement of A with respect
to its y entry, S = A_pp - A_py A_yp / A_yy with p = (x, z).

Super-quadrics (n1 or n2 != 2) are drawn with the ellipse of the ellipsoid
that has the same semi-axes and orientation. That is an approximation: the
true outline of a blockier shape lies between this ellipse and the projected
bounding box, so the drawing under-states the corners.

Without --step the snapshot with the latest time is drawn. The PNG goes to
RUN_DIR/snapshot_<step>_xz_<colour-by>.png unless -o is given.
"""
import argparse
import sys
from pathlib import Path

import h5py
import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402


def rotation_matrices(q):
    """M(q) of the paper's eq. 10 for quaternions q (N x 4, scalar first)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    R = np.empty((len(q), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def silhouette_xz(q, semi_axes):
    """Matrices S (N x 2 x 2, rows/columns x, z) of the outline ellipses
    p^T S p = 1 of ellipsoids with orientation q and semi-axes (a, b, c)
    seen along y."""
    R = rotation_matrices(q)
    inv_sq = 1.0 / np.asarray(semi_axes, dtype=float) ** 2
    A = np.einsum("nij,nj,nkj->nik", R, inv_sq, R)
    p = [0, 2]
    A_pp = A[:, p][:, :, p]
    A_py = A[:, p, 1]
    return A_pp - np.einsum("ni,nj->nij", A_py, A_py) / A[:, 1, 1][:, None, None]


def ellipse_geometry(S):
    """Semi-axes (N x 2) and the angle [deg] of the first axis from +x
    towards +z for the ellipses p^T S p = 1."""
    eigenvalues, eigenvectors = np.linalg.eigh(S)
    half_axes = 1.0 / np.sqrt(eigenvalues)
    first = eigenvectors[:, :, 0]
    angle = np.degrees(np.arctan2(first[:, 1], first[:, 0]))
    return half_axes, angle


def list_snapshots(run_dir):
    """(time, step, path) of every snapshot, in time order."""
    entries = []
    for path in sorted((run_dir / "particles").glob("snapshot_*.h5")):
        with h5py.File(path, "r") as f:
            entries.append((float(f.attrs["time"]), int(f.attrs["step"]), path))
    entries.sort(key=lambda e: (e[0], e[1]))
    return entries


def load(path):
    with h5py.File(path, "r") as f:
        data = {name: f[name][()] for name in ("position", "velocity", "quaternion", "semi_axes", "exponents",
                                                "colour", "id")}
        data["time"] = float(f.attrs["time"])
        data["step"] = int(f.attrs["step"])
    return data


def plot(data, colour_by, output):
    n = len(data["id"])
    S = silhouette_xz(data["quaternion"], data["semi_axes"]) if n else np.zeros((0, 2, 2))
    half_axes, angle = ellipse_geometry(S) if n else (np.zeros((0, 2)), np.zeros(0))
    centres = data["position"][:, [0, 2]]

    fig, ax = plt.subplots(figsize=(6.4, 7.2))
    if colour_by == "colour":
        labels = data["colour"]
        cmap = plt.get_cmap("tab10")
        edge = cmap(np.mod(labels, 10))
        for label in np.unique(labels):
            ax.plot([], [], color=cmap(label % 10), label=f"colour {label}")
        if n:
            ax.legend(loc="upper right", fontsize=8)
    else:
        component = {"vx": 0, "vz": 2}[colour_by]
        values = data["velocity"][:, component]
        limit = max(float(np.max(np.abs(values))) if n else 0.0, 1e-300)
        norm = matplotlib.colors.Normalize(-limit, limit)
        cmap = plt.get_cmap("coolwarm")
        edge = cmap(norm(values))
        mappable = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(mappable, ax=ax, label=f"{colour_by} [m/s]")

    ellipses = EllipseCollection(2 * half_axes[:, 0], 2 * half_axes[:, 1], angle, units="xy", offsets=centres,
                                 offset_transform=ax.transData, facecolors="none", edgecolors=edge,
                                 linewidths=0.8)
    ax.add_collection(ellipses)
    if n:
        reach = float(np.max(half_axes))
        ax.set_xlim(centres[:, 0].min() - reach, centres[:, 0].max() + reach)
        ax.set_ylim(centres[:, 1].min() - reach, centres[:, 1].max() + reach)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    blocky = int(np.count_nonzero(np.any(data["exponents"] != 2.0, axis=1))) if n else 0
    note = f", {blocky} super-quadrics drawn as ellipses" if blocky else ""
    ax.set_title(f"t = {data['time']:.6g} s, step {data['step']}, {n} particles{note}", fontsize=9)
    fig.tight_layout()
    fig.savefig(output, dpi=150)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--step", type=int, help="snapshot step (default: the latest)")
    parser.add_argument("--colour-by", choices=["colour", "vz", "vx"], default="colour")
    parser.add_argument("-o", "--output", type=Path, help="PNG file to write")
    args = parser.parse_args(argv)

    snapshots = list_snapshots(args.run_dir)
    if not snapshots:
        sys.exit(f"plot_snapshot: no particle snapshots in {args.run_dir / 'particles'}")
    if args.step is None:
        chosen = snapshots[-1]
    else:
        matches = [s for s in snapshots if s[1] == args.step]
        if not matches:
            steps = ", ".join(str(s[1]) for s in snapshots)
            sys.exit(f"plot_snapshot: no snapshot at step {args.step} in {args.run_dir}; steps present: {steps}")
        chosen = matches[0]
    data = load(chosen[2])
    output = args.output or args.run_dir / f"snapshot_{data['step']}_xz_{args.colour_by}.png"
    plot(data, args.colour_by, output)
    print(output)


if __name__ == "__main__":
    main()
