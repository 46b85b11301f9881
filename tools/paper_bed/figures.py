"""Drawing helpers shared by the report's figures: particles as their exact projected ellipses
(tools/plot_snapshot.py), colour bars, saving."""
import sys
import traceback

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402
from mpl_toolkits.axes_grid1 import make_axes_locatable  # noqa: E402

import plot_snapshot  # noqa: E402  (tools/ is on sys.path: see tools/paper_report.py)

AR_COLOURS = {"0.5": "C0", "0.75": "C1", "1.5": "C2", "2.0": "C3"}
FORM_STYLE = {"paper": dict(marker="o", linestyle="-", mfc=None),
              "di-felice-1994": dict(marker="s", linestyle="--", mfc="none")}
# The paper's two labelling colours (Figs. 13a, 14).
YELLOW, BLUE = "#f2c500", "#1f4fbf"


def ar_colour(ar):
    return AR_COLOURS.get(ar, "k")


def draw_particles(ax, data, facecolors, lower, upper, z_top=None):
    """Each particle of the snapshot `data` as its projected ellipse in the x-z plane (front view along
    y), filled with its colour; axes limits the domain's x range and z from the floor to z_top."""
    n = len(data["position"])
    if n:
        S = plot_snapshot.silhouette_xz(data["quaternion"], data["semi_axes"])
        half_axes, angle = plot_snapshot.ellipse_geometry(S)
        ax.add_collection(EllipseCollection(2 * half_axes[:, 0], 2 * half_axes[:, 1], angle, units="xy",
                                            offsets=data["position"][:, [0, 2]], offset_transform=ax.transData,
                                            facecolors=facecolors, edgecolors="none"))
    ax.set_xlim(lower[0], upper[0])
    ax.set_ylim(lower[2], z_top if z_top is not None else upper[2])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(3))  # narrow panels: few x labels


def snapshot_top(data, upper_z, margin=0.05):
    """A z limit that shows the bed and the particles thrown above it (the 99.9th percentile of the
    centres plus a margin), not the empty freeboard."""
    if len(data["position"]) == 0:
        return upper_z
    return float(min(upper_z, np.percentile(data["position"][:, 2], 99.9) + margin))


def colour_bar(fig, ax, mappable, label):
    cax = make_axes_locatable(ax).append_axes("right", size="6%", pad=0.05)
    fig.colorbar(mappable, cax=cax, label=label)


def save(fig, path, dpi=110):
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path.name


def guarded(L, what, fn, *args):
    """Run one figure; a failure becomes a line in the report (and a traceback on stderr), not a crash."""
    try:
        return fn(*args)
    except Exception as e:
        traceback.print_exc(file=sys.stderr)
        L.append(f"*{what} could not be drawn: {type(e).__name__}: {e}*")
        L.append("")
        return None
