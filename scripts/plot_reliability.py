#!/usr/bin/env python3
"""Reliability diagram of the occupancy filter from `unik_sim --reliability` CSV.

usage: plot_reliability.py IN.csv OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = []
    with open(sys.argv[1]) as f:
        for r in csv.DictReader(f):
            if int(r["cells"]) > 0:
                rows.append(r)
    if not rows:
        sys.exit("plot_reliability.py: no populated bins in " + sys.argv[1])
    p = [float(r["mean_probability"]) for r in rows]
    freq = [float(r["frequency"]) for r in rows]
    err = [2.0 * float(r["standard_error"]) for r in rows]
    cells = [int(r["cells"]) for r in rows]
    fig, (ax, ax_count) = plt.subplots(2, 1, figsize=(5, 6), sharex=True,
                                       gridspec_kw={"height_ratios": [3, 1]})
    ax.plot([0, 1], [0, 1], "k--", lw=1, label="perfect calibration")
    ax.errorbar(p, freq, yerr=err, fmt="o-", capsize=3, label="occupancy filter (+-2 s.e.)")
    ax.set_ylabel("fraction of cells holding a target")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.legend(loc="upper left")
    ax.set_title("Reliability of the occupancy filter")
    ax_count.bar([float(r["lower"]) for r in rows], cells,
                 width=[float(r["upper"]) - float(r["lower"]) for r in rows], align="edge")
    ax_count.set_yscale("log")
    ax_count.set_xlabel("posterior probability given to the cell")
    ax_count.set_ylabel("cells")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
