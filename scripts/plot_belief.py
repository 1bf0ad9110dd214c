#!/usr/bin/python3
"""Draws the final belief of a scripts/demo run: the posterior mean as a heat
map, the true targets, the estimated support, each robot's path and its last
field of view.

usage: /usr/bin/python3 scripts/plot_belief.py FINAL_STATE.json OUT.png [--title TEXT]
"""
import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"]
# Heading unit vectors in grid coordinates (x east, y north): N, E, S, W.
HEADINGS = {0: (0, 1), 1: (1, 0), 2: (0, -1), 3: (-1, 0)}


def centre(cell, width):
    return cell % width + 0.5, cell // width + 0.5


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("state")
    parser.add_argument("out")
    parser.add_argument("--title", default="")
    args = parser.parse_args()
    try:
        with open(args.state) as f:
            state = json.load(f)
        width, height = state["grid"]["width"], state["grid"]["height"]
        mean = np.array(state["mean"], dtype=float).reshape(height, width)
    except (OSError, KeyError, ValueError, TypeError) as err:
        print(f"plot_belief.py: cannot read {args.state}: {err}", file=sys.stderr)
        return 1

    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    image = ax.imshow(mean, origin="lower", extent=(0, width, 0, height), cmap="viridis",
                      vmin=0.0, vmax=max(1.0, float(mean.max())), interpolation="nearest")
    fig.colorbar(image, ax=ax, label="posterior mean")

    for r in state.get("robots", []):
        color = COLORS[r["id"] % len(COLORS)]
        cells = ([r["start_cell"]] if r.get("start_cell", -1) >= 0 else []) + \
            [a["cell"] for a in r.get("actions", [])]
        if not cells:
            continue
        xs, ys = zip(*(centre(c, width) for c in cells))
        ax.plot(xs, ys, "-", color=color, lw=0.8, alpha=0.45, label=f"robot_{r['id']}")
        ax.plot(xs[-1], ys[-1], "D", color=color, ms=7, mec="white")
        ax.plot(xs[0], ys[0], "o", color=color, ms=7, mec="white")
        actions = r.get("actions", [])
        if actions:
            last = actions[-1]
            for cell in last.get("fov", []):
                x, y = cell % width, cell // width
                ax.add_patch(patches.Rectangle((x, y), 1, 1, fill=False, ec=color, lw=1.0, alpha=0.9))
            dx, dy = HEADINGS.get(last["heading"], (0, 0))
            cx, cy = centre(last["cell"], width)
            ax.annotate("", xy=(cx + 0.8 * dx, cy + 0.8 * dy), xytext=(cx, cy),
                        arrowprops=dict(arrowstyle="->", color=color, lw=2))

    for cell in state.get("support", []):
        x, y = centre(cell, width)
        ax.plot(x, y, "s", ms=13, mfc="none", mec="white", mew=1.5)
    targets = state.get("targets", [])
    if targets:
        xs, ys = zip(*(centre(c, width) for c in targets))
        ax.plot(xs, ys, "x", color="red", ms=10, mew=2.5, label="true target")
    ax.plot([], [], "s", ms=10, mfc="none", mec="white", mew=1.5, label="estimated support")

    ax.set_xlim(0, width)
    ax.set_ylim(0, height)
    ax.set_xlabel("x [cells] (east)")
    ax.set_ylabel("y [cells] (north)")
    ax.set_aspect("equal")
    ax.set_title(args.title or ("recovered" if state.get("recovered") else "not recovered"))
    ax.legend(loc="upper left", bbox_to_anchor=(1.25, 1.0), fontsize=8, facecolor="0.75", framealpha=1.0)
    fig.tight_layout()
    try:
        fig.savefig(args.out, dpi=110)
    except OSError as err:
        print(f"plot_belief.py: cannot write {args.out}: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
