#!/usr/bin/env python3
"""Markdown tables of a regime map summary (plot_figures.py regime writes it).

usage: regime_tables.py SUMMARY.csv [--check]
--check: per cell, occupancy's mean minus the best of unik/nats/lu, against one
standard error of that difference (unpaired: sqrt(se_occ^2 + se_best^2)), and
UnIK's mean over occupancy's under the calibrated cameras.
One table per k: rows r_u, columns sensors; each cell the methods' mean
measurements to first full recovery (never-recovered trials in parentheses)
in the order unik / nats / lu / occupancy, then the winner's letter: capital
when it leads the runner-up by more than 2 paired SE, lower case when not,
"=" when the two best are equal. Where the summary holds held recovery (trials
run to their budget), each mean is followed by [h mean to held recovery, never
= T (trials that did not hold)]; the regime map's trials stop at first
recovery, so there it is unknown and the tables say so.
"""
import csv
import sys
from collections import defaultdict

ORDER = ["unik", "nats", "lu", "occupancy"]


def main():
    if len(sys.argv) not in (2, 3) or (len(sys.argv) == 3 and sys.argv[2] != "--check"):
        sys.exit("usage: regime_tables.py SUMMARY.csv [--check]")
    cells = defaultdict(dict)
    with open(sys.argv[1], newline="") as f:
        for r in csv.DictReader(f):
            cells[(int(r["targets"]), float(r["location_noise"]), r["sensor"])][r["inference"]] = r
    sensors = sorted({c[2] for c in cells}, key=lambda s: (not s.startswith("sigma2_"),
                                                         float(s[7:]) if s.startswith("sigma2_") else 0, s))
    if len(sys.argv) == 3:
        check(cells)
        return
    any_held = [False]
    for k in sorted({c[0] for c in cells}):
        print(f"#### k = {k}\n")
        print("| r_u | " + " | ".join(s.replace("sigma2_", "σ² ") for s in sensors) + " |")
        print("|---" * (len(sensors) + 1) + "|")
        for ru in sorted({c[1] for c in cells if c[0] == k}):
            out = []
            for s in sensors:
                methods = cells.get((k, ru, s), {})
                parts = []
                for m in ORDER:
                    if m in methods:
                        r = methods[m]
                        never = int(r["never_recovered"])
                        part = f"{float(r['mean_censored']):.0f}" + (f"({never})" if never else "")
                        if r.get("mean_held_censored"):
                            missed = int(r["trials"]) - int(r["held"])
                            part += f"[h{float(r['mean_held_censored']):.0f}" + (f"({missed})" if missed else "") + "]"
                            any_held[0] = True
                        parts.append(part)
                any_row = next(iter(methods.values()))
                winner, clear = any_row["winner"], any_row["clear"] == "1"
                letter = "=" if winner == "tie" else (winner[0].upper() if clear else winner[0].lower())
                out.append(" / ".join(parts) + f" **{letter}**")
            print(f"| {ru:g} | " + " | ".join(out) + " |")
        print()
    if not any_held[0]:
        print("Held recovery: unknown (the trials stop at first recovery).\n")


def check(cells):
    worse = 0
    for (k, ru, s), methods in sorted(cells.items()):
        if "occupancy" not in methods:
            continue
        occ = methods["occupancy"]
        others = [methods[m] for m in ("unik", "nats", "lu") if m in methods]
        best = min(others, key=lambda r: float(r["mean_censored"]))
        d = float(occ["mean_censored"]) - float(best["mean_censored"])
        se = (float(occ["se"]) ** 2 + float(best["se"]) ** 2) ** 0.5
        verdict = "WORSE" if d > se else "ok"
        worse += verdict == "WORSE"
        line = (f"k={k} r_u={ru:g} {s}: occupancy {float(occ['mean_censored']):.0f}±{float(occ['se']):.0f}"
                f" ({occ['never_recovered']} never), best other {best['inference']} "
                f"{float(best['mean_censored']):.0f}±{float(best['se']):.0f}: diff {d:+.0f} (1 SE {se:.0f}) {verdict}")
        if s.startswith("camera") and "unik" in methods:
            line += f"; UnIK/occupancy {float(methods['unik']['mean_censored']) / float(occ['mean_censored']):.2f}x"
        print(line)
    print(f"cells where occupancy is worse than the best other by more than 1 SE: {worse}")


if __name__ == "__main__":
    main()
