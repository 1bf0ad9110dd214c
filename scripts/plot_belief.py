#!/usr/bin/python3
"""Draws the final belief of a scripts/demo run: the posterior mean as a heat
map, the true targets, the estimated support, each robot's path (thin, its
last actions bold) with its start and end, its last field of view, and the
cells no base could reach (blocked by the run, unreachable as the executives
reported them in summary.json beside FINAL_STATE.json).

usage: /usr/bin/python3 scripts/plot_belief.py FINAL_STATE.json OUT.png
           [--title TEXT] [--blocked CELLS] [--summary SUMMARY.json] [--bold-last N]
"""
import argparse
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# The ground station's robot palette (src/ros/markers.cpp), so a robot has one
# colour in RViz and here; each stands out on the viridis heat map.
COLORS = ["#00d9f2", "#ff800d", "#2bcc2b", "#f2f2f2", "#99ff4d", "#ff8cbf", "#8cccff", "#e6bf73"]
# Heading unit vectors in grid coordinates (x east, y north): N, E, S, W.
HEADINGS = {0: (0, 1), 1: (1, 0), 2: (0, -1), 3: (-1, 0)}


def centre(cell, width):
    return cell % width + 0.5, cell // width + 0.5


def cell_list(text):
    """'3,17,40' -> [3, 17, 40]; '' -> []."""
    if not text:
        return []
    try:
        return [int(c) for c in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not comma-separated cell indices")


def shade_cells(ax, cells, width, height, face, hatch, edge):
    for cell in cells:
        if 0 <= cell < width * height:
            ax.add_patch(patches.Rectangle((cell % width, cell // width), 1, 1, fc=face, ec=edge,
                                           hatch=hatch, lw=0.8, zorder=2))


def draw_robot(ax, robot, width, bold_last):
    color = COLORS[robot["id"] % len(COLORS)]
    actions = robot.get("actions", [])
    cells = ([robot["start_cell"]] if robot.get("start_cell", -1) >= 0 else []) + [a["cell"] for a in actions]
    if not cells:
        return
    xs, ys = zip(*(centre(c, width) for c in cells))
    ax.plot(xs, ys, "-", color=color, lw=0.6, alpha=0.5, zorder=3, label=f"robot_{robot['id']}")
    tail = max(0, len(xs) - 1 - bold_last)  # the last bold_last moves
    ax.plot(xs[tail:], ys[tail:], "-", color=color, lw=2.4, alpha=0.95, zorder=4)
    ax.plot(xs[0], ys[0], "o", color=color, ms=7, mec="black", zorder=5)
    ax.plot(xs[-1], ys[-1], "D", color=color, ms=7, mec="black", zorder=5)
    if actions:
        last = actions[-1]
        for cell in last.get("fov", []):
            ax.add_patch(patches.Rectangle((cell % width, cell // width), 1, 1, fill=False, ec=color, lw=1.0,
                                           ls="--", alpha=0.9, zorder=3))
        dx, dy = HEADINGS.get(last["heading"], (0, 0))
        cx, cy = centre(last["cell"], width)
        ax.annotate("", xy=(cx + 0.8 * dx, cy + 0.8 * dy), xytext=(cx, cy),
                    arrowprops=dict(arrowstyle="->", color=color, lw=2), zorder=5)


def legend_keys(ax, bold_last):
    """Entries for what the markers mean, drawn off the axes."""
    grey = "0.35"
    ax.plot([], [], "o", color=grey, ms=7, mec="black", label="start")
    ax.plot([], [], "D", color=grey, ms=7, mec="black", label="end (last action)")
    ax.plot([], [], "-", color=grey, lw=2.4, label=f"last {bold_last} moves")
    ax.add_patch(patches.Rectangle((0, 0), 0, 0, fill=False, ec=grey, ls="--", label="last field of view"))
    ax.plot([], [], "x", color="red", ms=10, mew=2.5, label="true target")
    ax.plot([], [], "s", ms=10, mfc="none", mec="white", mew=1.5, label="estimated support")
    ax.add_patch(patches.Rectangle((0, 0), 0, 0, fc="0.15", ec="0.6", hatch="xx", label="blocked"))
    ax.add_patch(patches.Rectangle((0, 0), 0, 0, fc="none", ec="red", hatch="//", label="unreachable (reported)"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("state", help="final_state.json of a scripts/demo run")
    parser.add_argument("out", help="the PNG to write")
    parser.add_argument("--title", default="", help="title (default: recovered / not recovered)")
    parser.add_argument("--blocked", type=cell_list, default=[], help="cells y * width + x no base could reach")
    parser.add_argument("--summary", default=None,
                        help="summary.json with unreachable_cells (default: the one beside STATE, if any)")
    parser.add_argument("--bold-last", type=int, default=5, help="moves per robot drawn bold, the last ones")
    args = parser.parse_args()
    if args.bold_last < 0:
        parser.error(f"--bold-last must be >= 0, got {args.bold_last}")
    try:
        with open(args.state) as f:
            state = json.load(f)
        width, height = state["grid"]["width"], state["grid"]["height"]
        mean = np.array(state["mean"], dtype=float).reshape(height, width)
    except (OSError, KeyError, ValueError, TypeError) as err:
        print(f"plot_belief.py: cannot read {args.state}: {err}", file=sys.stderr)
        return 1
    summary_path = Path(args.summary) if args.summary else Path(args.state).with_name("summary.json")
    unreachable = []
    if summary_path.is_file():
        try:
            unreachable = list(json.loads(summary_path.read_text()).get("unreachable_cells", []))
        except (OSError, ValueError) as err:
            print(f"plot_belief.py: cannot read {summary_path}: {err}", file=sys.stderr)
            return 1
    elif args.summary:
        print(f"plot_belief.py: cannot read {summary_path}: no such file", file=sys.stderr)
        return 1

    fig, ax = plt.subplots(figsize=(8.0, 6.5))
    image = ax.imshow(mean, origin="lower", extent=(0, width, 0, height), cmap="viridis",
                      vmin=0.0, vmax=max(1.0, float(mean.max())), interpolation="nearest")
    fig.colorbar(image, ax=ax, label="posterior mean")
    shade_cells(ax, args.blocked, width, height, "0.15", "xx", "0.6")
    shade_cells(ax, [c for c in unreachable if c not in args.blocked], width, height, "none", "//", "red")
    for robot in state.get("robots", []):
        draw_robot(ax, robot, width, args.bold_last)
    for cell in state.get("support", []):
        x, y = centre(cell, width)
        ax.plot(x, y, "s", ms=13, mfc="none", mec="white", mew=1.5, zorder=6)
    targets = state.get("targets", [])
    if targets:
        xs, ys = zip(*(centre(c, width) for c in targets))
        ax.plot(xs, ys, "x", color="red", ms=10, mew=2.5, zorder=7)
    legend_keys(ax, args.bold_last)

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
