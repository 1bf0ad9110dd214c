#!/usr/bin/env python3
"""Plots a detector calibration of unik_calibrate: detector confidence of
targets against distance (rendered views and UE4 images) with the fitted
one-sided Gaussian model of paper eq. 1, and the binned mean squared
deviation from the label against sigma^2(l).

usage: plot_calibration.py SAMPLES.csv DETECTION_NOISE.yaml OUT.png [THRESHOLD]
"""
import csv
import math
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_model(path):
    values = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"\s+((?:empty_)?detection_(?:coefficient|exponent)):\s*([-+0-9.eE]+)", line)
            if m:
                values[m.group(1)] = float(m.group(2))
    empty = (values.get("empty_detection_coefficient", values["detection_coefficient"]),
             values.get("empty_detection_exponent", values["detection_exponent"]))
    return values["detection_coefficient"], values["detection_exponent"], empty


def main(argv):
    if len(argv) not in (4, 5):
        sys.stderr.write(__doc__)
        return 2
    samples_path, yaml_path, out_path = argv[1:4]
    threshold = float(argv[4]) if len(argv) == 5 else 0.2
    coefficient, exponent, (empty_coefficient, empty_exponent) = read_model(yaml_path)
    rows = []
    with open(samples_path) as f:
        for r in csv.DictReader(f):
            rows.append((r["source"], float(r["range_cells"]), r["target"] == "1", float(r["y"])))
    if not rows:
        sys.stderr.write("no samples in %s\n" % samples_path)
        return 1
    max_range = max(r[1] for r in rows)
    ls = [0.05 + i * (max_range + 0.5) / 200.0 for i in range(201)]
    sigma = [math.sqrt(coefficient * l ** exponent) for l in ls]
    # E[y | target] under the model with censoring below the threshold:
    # deviations are half-normal, y = 1 - d when above the threshold, else 0.
    def expected_y(s):
        total, n = 0.0, 400
        for i in range(n):
            d = s * math.sqrt(2.0) * erfinv_half((i + 0.5) / n)
            y = 1.0 - d
            total += y if y >= threshold else 0.0
        return total / n

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.6))
    for source, colour, marker in (("rendered", "tab:blue", "o"), ("ue4", "tab:red", "^")):
        pts = [(r[1], r[3]) for r in rows if r[0] == source and r[2]]
        if pts:
            ax1.scatter([p[0] for p in pts], [p[1] for p in pts], s=14, alpha=0.45, color=colour, marker=marker,
                        label="%s: targets (%d)" % (source, len(pts)))
    neg = [(r[1], r[3]) for r in rows if not r[2] and r[3] > 0]
    if neg:
        ax1.scatter([p[0] for p in neg], [p[1] for p in neg], s=14, color="k", marker="x",
                    label="false positives (%d of %d empty cells)" % (len(neg), sum(1 for r in rows if not r[2])))
    ax1.plot(ls, [expected_y(s) for s in sigma], color="tab:green", lw=2, label="fit: E[y | target]")
    ax1.axhline(threshold, color="grey", ls=":", lw=1, label="confidence threshold")
    ax1.set_xlabel("distance l [cells]")
    ax1.set_ylabel("detector output y")
    ax1.set_ylim(-0.03, 1.03)
    ax1.set_title("Detector confidence against distance")
    ax1.legend(fontsize=8, loc="upper right")

    # Binned mean squared deviation from the label (misses count as 1).
    bins = {}
    for source, l, target, y in rows:
        if source != "rendered":
            continue
        key = round(l * 4) / 4
        dev = (1.0 - y) if target else y
        bins.setdefault((key, target), []).append(dev * dev)
    for target, colour, name in ((True, "tab:blue", "targets"), (False, "k", "empty cells")):
        ks = sorted(k for k, t in bins if t == target)
        ax2.plot(ks, [max(sum(bins[(k, target)]) / len(bins[(k, target)]), 1e-5) for k in ks], "o", color=colour,
                 label="rendered %s: mean (label - y)^2%s" % (name, "" if target else " (1e-5: none)"))
    ax2.plot(ls, [s * s for s in sigma], color="tab:green", lw=2,
             label="targets' fit: sigma^2(l) = %.3g l^%.2f" % (coefficient, exponent))
    if (empty_coefficient, empty_exponent) != (coefficient, exponent):
        ax2.plot(ls, [max(empty_coefficient * l ** empty_exponent, 1e-6) for l in ls], color="k", lw=1.5,
                 label="empty cells' fit: sigma^2(l) = %.3g l^%.2f" % (empty_coefficient, empty_exponent))
    ax2.plot(ls, [0.005 * l * l for l in ls], color="grey", ls="--", lw=1, label="paper default 0.005 l^2")
    ax2.set_yscale("log")
    ax2.set_xlabel("distance l [cells]")
    ax2.set_ylabel("variance")
    ax2.set_title("Detection noise model (eq. 1)")
    ax2.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    return 0


def erfinv_half(p):
    """x with erf(x) = p, p in (0, 1), by bisection (no scipy needed)."""
    lo, hi = 0.0, 6.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if math.erf(mid) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
