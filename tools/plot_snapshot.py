#!/usr/bin/python3
"""Front view (x-z plane) of one particle snapshot of an sqdem run.

Usage: plot_snapshot.py RUN_DIR [--step N] [--colour-by colour|vz|vx] [-o FILE]

Each particle is drawn as the outline of its projection onto the x-z plane
(viewed along y). For an ellipsoid x^T A x = 1 with A = R diag(1/a^2, 1/b^2,
1/c^2) R^T (R = M(q), body -> world) the outline is exact: the silhouette seen
along y is the ellipse whose matrix is the Schur complement of A with respect
to its y entry, S = A_pp - A_py A_yp / A_yy with p = (x, z).

Super-quadrics (n1 or n2 != 2) have no closed-form silhouette curve, but
each silhouette point is a support point, which has a closed form. They are
drawn as the polygon through the exact support points for 360 in-plane
directions (spaced like the normals of the same-axes ellipsoid's outline):
for these convex shapes an inscribed polygon whose extent in any direction
is within about 0.1% of the true outline's; a drawing, not a measurement.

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
from matplotlib.collections import EllipseCollection, PolyCollection  # noqa: E402
from mpl_toolkits.axes_grid1 import make_axes_locatable  # noqa: E402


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


def superquadric_support_point(semi_axes, exponents, v):
    """Body-frame support points (N x 3) of super-quadrics (eq. 4) for body-frame directions v (N x 3): the
    surface point whose outward normal is parallel to v, in closed form. With alpha = a|v_x|, beta = b|v_y|,
    gamma = c|v_z|, p_i = n_i / (n_i - 1), the normal condition grad f = mu v reduces to a 2-d super-ellipse
    problem in (rho, |z/c|) with rho = (|x/a|^n2 + |y/b|^n2)^(1/n2) and direction (s, gamma), where
    s = (alpha^p2 + beta^p2)^(1/p2)."""
    a, b, c = (semi_axes[:, k] for k in range(3))
    n1, n2 = exponents[:, 0], exponents[:, 1]
    alpha, beta, gamma = a * np.abs(v[:, 0]), b * np.abs(v[:, 1]), c * np.abs(v[:, 2])
    p1, p2 = n1 / (n1 - 1), n2 / (n2 - 1)
    s = (alpha**p2 + beta**p2) ** (1 / p2)
    scale = (s**p1 + gamma**p1) ** (1 / n1)
    rho = s ** (1 / (n1 - 1)) / scale
    Z = gamma ** (1 / (n1 - 1)) / scale
    safe_s = np.where(s > 0, s, 1.0)
    X = np.where(s > 0, rho * (alpha / safe_s) ** (1 / (n2 - 1)), 0.0)
    Y = np.where(s > 0, rho * (beta / safe_s) ** (1 / (n2 - 1)), 0.0)
    return np.stack([a * np.sign(v[:, 0]) * X, b * np.sign(v[:, 1]) * Y, c * np.sign(v[:, 2]) * Z], axis=-1)


def superquadric_outline_xz(q, semi_axes, exponents, n_directions=360):
    """Outline polygons (N x K x 2, x and z relative to the centre) of super-quadrics seen along y: the
    exact support points for K in-plane directions, in angular order.

    The directions are the normals of the silhouette ellipse of the ellipsoid with the same semi-axes at
    evenly spaced parameter values, so an elongated outline gets its directions where it curves: a chord
    between support points at directions Delta apart loses about rho Delta^2 / 8 of extent (rho the
    radius of curvature), which even spacing in angle would make large on the long sides."""
    q = np.asarray(q, dtype=float)
    semi_axes = np.asarray(semi_axes, dtype=float)
    exponents = np.asarray(exponents, dtype=float)
    t = np.linspace(0.0, 2 * np.pi, n_directions, endpoint=False)
    eigenvalues, eigenvectors = np.linalg.eigh(silhouette_xz(q, semi_axes))
    unit_circle = np.stack([np.cos(t), np.sin(t)], axis=-1)  # (K, 2)
    directions = np.einsum("nij,nj,kj->nki", eigenvectors, np.sqrt(eigenvalues), unit_circle)
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    R = rotation_matrices(q)
    n, k = directions.shape[:2]
    world = np.zeros((n, k, 3))
    world[:, :, 0], world[:, :, 2] = directions[:, :, 0], directions[:, :, 1]
    body = np.einsum("nji,nkj->nki", R, world)  # R^T d
    points = superquadric_support_point(np.repeat(semi_axes, k, axis=0), np.repeat(exponents, k, axis=0),
                                        body.reshape(-1, 3)).reshape(n, k, 3)
    return np.einsum("nij,nkj->nki", R, points)[:, :, [0, 2]]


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

    blocky = np.any(data["exponents"] != 2.0, axis=1) if n else np.zeros(0, dtype=bool)
    if n:
        reach = float(np.max(data["semi_axes"]))
        pad = 0.03 * max(np.ptp(centres[:, 0]), np.ptp(centres[:, 1]), reach)
        xlim = (centres[:, 0].min() - reach - pad, centres[:, 0].max() + reach + pad)
        zlim = (centres[:, 1].min() - reach - pad, centres[:, 1].max() + reach + pad)
        aspect = (zlim[1] - zlim[0]) / (xlim[1] - xlim[0])
    else:
        xlim, zlim, aspect = (-1.0, 1.0), (-1.0, 1.0), 1.0
    width = 7.0
    fig, ax = plt.subplots(figsize=(width, float(np.clip(width * aspect, 3.0, 12.0))))
    if colour_by == "colour":
        labels = data["colour"]
        cmap = plt.get_cmap("tab10")
        edge = cmap(np.mod(labels, 10))
        for label in np.unique(labels):
            ax.plot([], [], color=cmap(label % 10), label=f"colour {label}")
        if n:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    else:
        component = {"vx": 0, "vz": 2}[colour_by]
        values = data["velocity"][:, component]
        limit = max(float(np.max(np.abs(values))) if n else 0.0, 1e-300)
        norm = matplotlib.colors.Normalize(-limit, limit)
        cmap = plt.get_cmap("coolwarm")
        edge = cmap(norm(values))
        mappable = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
        colour_axes = make_axes_locatable(ax).append_axes("right", size="3%", pad=0.08)
        fig.colorbar(mappable, cax=colour_axes, label=f"{colour_by} [m/s]")

    smooth = ~blocky
    ax.add_collection(EllipseCollection(2 * half_axes[smooth, 0], 2 * half_axes[smooth, 1], angle[smooth],
                                        units="xy", offsets=centres[smooth], offset_transform=ax.transData,
                                        facecolors="none", edgecolors=edge[smooth], linewidths=0.8))
    if np.any(blocky):
        polygons = superquadric_outline_xz(data["quaternion"][blocky], data["semi_axes"][blocky],
                                           data["exponents"][blocky]) + centres[blocky][:, None, :]
        ax.add_collection(PolyCollection(polygons, closed=True, facecolors="none", edgecolors=edge[blocky],
                                         linewidths=0.8))
    ax.set_xlim(*xlim)
    ax.set_ylim(*zlim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"t = {data['time']:.6g} s, step {data['step']}, {n} particles (front view, along y)", fontsize=9)
    fig.savefig(output, dpi=150, bbox_inches="tight")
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
