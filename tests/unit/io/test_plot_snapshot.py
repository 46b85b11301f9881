#!/usr/bin/python3
"""Test of tools/plot_snapshot.py. Usage: test_plot_snapshot.py TOOL RUN_DIR

1. The outline ellipse of a rotated ellipsoid seen along y (Schur complement
   of A = R diag(1/a^2, 1/b^2, 1/c^2) R^T) against an independent reference:
   the support function of the projection in an in-plane direction u equals
   max over the ellipsoid surface of p . u, here by brute-force sampling of
   the surface (grid error ~ (pi/400)^2 / 2 ~ 3e-5 relative, tolerance 2e-4).
2. Super-quadric support points (closed form in the tool) against eq. 4
   itself: on the surface (|f - 1| < 1e-12) with the normal grad f along the
   direction (|n x v| < 1e-9), for random n1 != n2 in [2, 12]; for n1 = n2 = n
   the support value equals Hoelder's dual norm ||(a v_x, b v_y, c v_z)||_p,
   p = n / (n - 1) (1e-12). The outline polygon through 360 support points is
   inscribed (never outside, 1e-12) and within 0.1% of the dual-norm extent
   (chord loss ~ rho/h * Delta^2 / 8 with Delta = 1 deg and rho/h up to ~10).
4. The tool runs on a run directory written by sqdem's SnapshotWriter for
   every --colour-by choice and writes a PNG with particles drawn in it; an
   unknown step is an error listing the steps present.
"""
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def load_tool(path):
    spec = importlib.util.spec_from_file_location("plot_snapshot", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def brute_force_support(q, semi_axes, directions, tool):
    theta = np.linspace(0.0, np.pi, 401)
    phi = np.linspace(0.0, 2 * np.pi, 801)
    T, P = np.meshgrid(theta, phi, indexing="ij")
    a, b, c = semi_axes
    body = np.stack([a * np.sin(T) * np.cos(P), b * np.sin(T) * np.sin(P), c * np.cos(T)], axis=-1).reshape(-1, 3)
    world = body @ tool.rotation_matrices(q[None, :])[0].T
    xz = world[:, [0, 2]]
    return np.max(xz @ directions.T, axis=0)


def ellipse_support(half_axes, angle_deg, directions):
    t = np.linspace(0.0, 2 * np.pi, 20001)
    ca, sa = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    u = half_axes[0] * np.cos(t)
    v = half_axes[1] * np.sin(t)
    points = np.stack([ca * u - sa * v, sa * u + ca * v], axis=-1)
    return np.max(points @ directions.T, axis=0)


def test_silhouette(tool):
    rng = np.random.default_rng(3)
    directions = np.stack([np.cos(np.linspace(0, np.pi, 25)), np.sin(np.linspace(0, np.pi, 25))], axis=-1)
    worst = 0.0
    for trial in range(12):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        semi_axes = rng.uniform(0.5e-3, 4e-3, size=3)
        S = tool.silhouette_xz(q[None, :], semi_axes[None, :])
        half_axes, angle = tool.ellipse_geometry(S)
        reference = brute_force_support(q, semi_axes, directions, tool)
        drawn = ellipse_support(half_axes[0], angle[0], directions)
        error = np.max(np.abs(drawn - reference) / reference)
        worst = max(worst, error)
        check(error < 2e-4, f"trial {trial}: outline support differs from the ellipsoid by {error:.2e} (relative)")
    print(f"silhouette: worst relative support-function error {worst:.2e} over 12 random ellipsoids")
    # Identity orientation: the outline is the a x c ellipse, axis-aligned.
    S = tool.silhouette_xz(np.array([[1.0, 0, 0, 0]]), np.array([[3.0, 2.0, 1.0]]))
    check(np.allclose(S[0], np.diag([1 / 9.0, 1.0]), rtol=1e-14, atol=0), f"identity outline {S[0]}")


def inside_outside(points, semi_axes, exponents):
    """f of eq. 4 and its gradient, body frame."""
    x, y, z = (points[:, k] / semi_axes[:, k] for k in range(3))
    n1, n2 = exponents[:, 0], exponents[:, 1]
    rho_n2 = np.abs(x) ** n2 + np.abs(y) ** n2
    f = rho_n2 ** (n1 / n2) + np.abs(z) ** n1
    common = n1 * rho_n2 ** (n1 / n2 - 1)
    grad = np.stack([common * np.abs(x) ** (n2 - 1) * np.sign(x) / semi_axes[:, 0],
                     common * np.abs(y) ** (n2 - 1) * np.sign(y) / semi_axes[:, 1],
                     n1 * np.abs(z) ** (n1 - 1) * np.sign(z) / semi_axes[:, 2]], axis=-1)
    return f, grad


def test_superquadric_support(tool):
    rng = np.random.default_rng(5)
    m = 2000
    semi_axes = rng.uniform(0.5e-3, 3e-3, size=(m, 3))
    exponents = rng.uniform(2.0, 12.0, size=(m, 2))
    v = rng.normal(size=(m, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    p = tool.superquadric_support_point(semi_axes, exponents, v)
    f, grad = inside_outside(p, semi_axes, exponents)
    normal = grad / np.linalg.norm(grad, axis=1, keepdims=True)
    on_surface = np.max(np.abs(f - 1))
    parallel = np.max(np.linalg.norm(np.cross(normal, v), axis=1))
    check(on_surface < 1e-12, f"support points off the surface: |f - 1| up to {on_surface:.1e}")
    check(parallel < 1e-9 and np.all(np.sum(normal * v, axis=1) > 0),
          f"surface normal not along the direction: |n x v| up to {parallel:.1e}")
    # n1 = n2 = n: Hoelder's dual norm gives the support value directly.
    n = exponents[:, 0]
    q = n / (n - 1)
    dual = np.sum(np.abs(semi_axes * v) ** q[:, None], axis=1) ** (1 / q)
    same = tool.superquadric_support_point(semi_axes, np.stack([n, n], axis=1), v)
    error = np.max(np.abs(np.sum(same * v, axis=1) - dual) / dual)
    check(error < 1e-12, f"support value differs from the dual norm by {error:.1e}")
    print(f"super-quadric support points: |f - 1| <= {on_surface:.1e}, |n x v| <= {parallel:.1e}, "
          f"dual-norm error {error:.1e}")


def test_superquadric_outline(tool):
    rng = np.random.default_rng(8)
    worst = 0.0
    for n in (4.0, 10.0):
        for trial in range(6):
            q = rng.normal(size=(1, 4))
            q /= np.linalg.norm(q)
            semi_axes = rng.uniform(0.5e-3, 3e-3, size=(1, 3))
            polygon = tool.superquadric_outline_xz(q, semi_axes, np.array([[n, n]]))[0]
            angles = rng.uniform(0, 2 * np.pi, 500)
            u = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
            drawn = np.max(polygon @ u.T, axis=0)
            R = tool.rotation_matrices(q)[0]
            v = np.stack([u[:, 0], np.zeros(len(u)), u[:, 1]], axis=-1) @ R  # body-frame components
            p = n / (n - 1)
            exact = np.sum(np.abs(semi_axes[0] * v) ** p, axis=1) ** (1 / p)
            check(np.all(drawn <= exact * (1 + 1e-12)), f"n={n} trial {trial}: polygon pokes out of the shape")
            error = np.max((exact - drawn) / exact)
            worst = max(worst, error)
            check(error < 1e-3, f"n={n} trial {trial}: outline extent short by {error:.2e} (relative)")
    print(f"super-quadric outline: worst relative extent error {worst:.2e} (n = 4 and 10)")


def run_tool(tool_path, *args):
    return subprocess.run(["/usr/bin/python3", str(tool_path), *map(str, args)], capture_output=True, text=True)


def test_end_to_end(tool_path, run_dir):
    tab10_blue, tab10_orange = np.array([0.122, 0.467, 0.706]), np.array([1.0, 0.498, 0.055])
    for colour_by in ("colour", "vz", "vx"):
        result = run_tool(tool_path, run_dir, "--colour-by", colour_by)
        check(result.returncode == 0, f"--colour-by {colour_by}: exit {result.returncode}: {result.stderr}")
        if result.returncode != 0:
            continue
        png = Path(result.stdout.strip())
        check(png.parent == run_dir and "snapshot_100_" in png.name, f"latest snapshot expected, got {png}")
        check(png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{png} is not a PNG")
        image = matplotlib.image.imread(png)[:, :, :3]
        drawn = np.mean(np.any(image < 0.9, axis=-1))
        check(image.shape[0] > 300 and image.shape[1] > 300, f"{png}: {image.shape}")
        check(drawn > 0.01, f"{png}: only {drawn:.3%} of the pixels are drawn")
        if colour_by == "colour":
            for name, rgb in (("colour 0 (blue)", tab10_blue), ("colour 1 (orange)", tab10_orange)):
                hits = np.count_nonzero(np.all(np.abs(image - rgb) < 0.06, axis=-1))
                check(hits > 200, f"{name} outlines missing ({hits} pixels)")
    result = run_tool(tool_path, run_dir, "--step", 0, "-o", run_dir / "first.png")
    check(result.returncode == 0 and (run_dir / "first.png").is_file(), f"--step 0: {result.stderr}")
    result = run_tool(tool_path, run_dir, "--step", 5)
    check(result.returncode != 0 and "steps present: 0, 100" in result.stderr,
          f"--step 5 must fail and list the steps: {result.returncode} {result.stderr}")


def main():
    tool_path, run_dir = Path(sys.argv[1]), Path(sys.argv[2])
    tool = load_tool(tool_path)
    test_silhouette(tool)
    test_superquadric_support(tool)
    test_superquadric_outline(tool)
    test_end_to_end(tool_path, run_dir)
    if failures:
        print(f"{len(failures)} failure(s)")
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
