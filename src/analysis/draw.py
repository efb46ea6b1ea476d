#!/usr/bin/python3
"""Draw what `jamrheo draw` computed (a drawing file, schema jamrheo/drawing): the disks to scale in
the Lees-Edwards cell with the images of those that cross its faces, the contact network with line
width proportional to the contact force, rattlers in grey, the contacts made and broken since the
start of a run, and optionally the non-affine displacement field as arrows with their scale.

    /usr/bin/python3 src/analysis/draw.py drawing.h5 -o picture.png|.pdf|.svg
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("drawing")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()
    with h5py.File(a.drawing, "r") as f:
        if f.attrs.get("schema") != "jamrheo/drawing":
            sys.exit(f"{a.drawing}: not a jamrheo drawing file")
        A = dict(f.attrs)
        g = {k: {n: f[k][n][()] for n in f[k]} for k in f if isinstance(f[k], h5py.Group)}
    Lx, Ly, s = A["Lx"], A["Ly"], A["offset"]
    disks, images, contacts, changes = g["disks"], g["images"], g["contacts"], g["changes"]
    n = len(disks["x"])
    # Line widths and arrow density adapt to N: a contact of the mean force is about a twelfth of
    # a disk across on the page (at most 3 points), the strongest at most four times that.
    size = 7.0
    points_per_diameter = size * 72 / max(Lx, Ly)
    fig, ax = plt.subplots(figsize=(size, size * Ly / Lx))
    rat = disks["rattler"].astype(bool)
    small = disks["radius"] <= np.min(disks["radius"]) * 1.0000001
    colours = np.where(rat, "#bbbbbb", np.where(small, "#9ecae1", "#fdd0a2"))
    circles = [Circle((x, y), r) for x, y, r in zip(disks["x"], disks["y"], disks["radius"])]
    edge = min(0.3, 0.015 * points_per_diameter)
    ax.add_collection(PatchCollection(circles, facecolors=colours, edgecolors="#555555", linewidths=edge))
    if len(images["x"]):
        ic = np.array(colours)[images["of"]]
        ghost = [Circle((x, y), r) for x, y, r in zip(images["x"], images["y"], images["radius"])]
        ax.add_collection(PatchCollection(ghost, facecolors=ic, edgecolors="#999999", linewidths=edge, alpha=0.45))
    if len(contacts["force"]):
        fmean = np.mean(contacts["force"])
        mean_width = min(0.08 * points_per_diameter, 3.0)  # points
        lw = mean_width * contacts["force"] / fmean
        seg = np.stack([np.column_stack([contacts["x0"], contacts["y0"]]),
                        np.column_stack([contacts["x1"], contacts["y1"]])], axis=1)
        ax.add_collection(LineCollection(seg, linewidths=np.clip(lw, 0.2, 4 * mean_width), colors="#222222"))
    made = changes["kind"] > 0
    for sel, colour, label in ((made, "#1a9850", "made"), (~made, "#d73027", "broken")):
        if np.any(sel):
            seg = np.stack([np.column_stack([changes["x0"][sel], changes["y0"][sel]]),
                            np.column_stack([changes["x1"][sel], changes["y1"][sel]])], axis=1)
            ax.add_collection(LineCollection(seg, linewidths=max(1.0, 0.08 * points_per_diameter), colors=colour,
                                             label=f"{np.count_nonzero(sel)} contacts {label}"))
    if "displacement" in g:
        u = np.hypot(g["displacement"]["ux"], g["displacement"]["uy"])
        umax = np.max(u) if len(u) and np.max(u) > 0 else 1.0
        scale = 0.8 / umax  # the largest arrow is 0.8 mean diameters long
        step = max(1, n // 2048)
        q = ax.quiver(disks["x"][::step], disks["y"][::step], g["displacement"]["ux"][::step],
                      g["displacement"]["uy"][::step], angles="xy", scale_units="xy", scale=1 / scale,
                      color="#6a3d9a", width=0.002)
        # The scale: an arrow of the largest displacement below the cell.
        y0 = -0.03 * Ly
        ax.annotate("", xy=(0.02 * Lx + umax * scale, y0), xytext=(0.02 * Lx, y0),
                    arrowprops=dict(arrowstyle="->", color="#6a3d9a", lw=1.2))
        ax.text(0.04 * Lx + umax * scale, y0, f"non-affine displacement {umax:.3g} (mean diameters)",
                va="center", fontsize=8, color="#6a3d9a", bbox=dict(fc="white", ec="none", alpha=0.8))
    # The cell and the offset of its top face.
    ax.add_patch(Polygon([(0, 0), (Lx, 0), (Lx, Ly), (0, Ly)], closed=True, fill=False, lw=1.0, ec="k"))
    ax.annotate("", xy=(s % Lx, Ly), xytext=(0, Ly), arrowprops=dict(arrowstyle="->", color="k", lw=0.8))
    ax.set_xlim(-0.05 * Lx, 1.05 * Lx)
    ax.set_ylim(-0.05 * Ly, 1.05 * Ly)
    ax.set_aspect("equal")
    ax.axis("off")
    nr = int(np.count_nonzero(rat))
    ax.set_title(f"{A['what']}\nN = {n}, {len(contacts['force'])} contacts (width ∝ force), {nr} rattlers (grey), "
                 f"box strain {A['gamma']:.4g}", fontsize=9)
    if len(changes["kind"]):
        ax.legend(loc="lower right", fontsize=8, framealpha=0.8)
    fig.savefig(a.output, dpi=150, bbox_inches="tight")


if __name__ == "__main__":
    main()
