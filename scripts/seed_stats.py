#!/usr/bin/env python3
"""Summarizes one unik_sim experiment run at several seeds: per method, the
mean and the spread across seeds of the per-seed statistics (trials ever
recovered, mean T to first full recovery with never = the budget, trials
that held recovery and mean T to held recovery with never = the budget
(n/a where trials stopped at recovery), the full recovery rate at checkpoints).

usage: seed_stats.py [--marks 200,300,400,500] SEED_CSV...   (one CSV per seed)
"""
import math
import sys
from collections import defaultdict

from figure_stats import NAMES, first_recovery, held_recovery, rate_at, rows_of


def spread(values):
    """mean ± sample SD across seeds [min-max]"""
    m = sum(values) / len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else 0.0
    return m, sd, min(values), max(values)


def main(argv):
    marks = [200, 300, 400, 500]
    if len(argv) > 2 and argv[1] == "--marks":
        marks = [int(v) for v in argv[2].split(",")]
        argv = argv[2:]
    paths = argv[1:]
    if not paths:
        sys.exit(__doc__)
    per_seed = defaultdict(lambda: defaultdict(list))  # key -> statistic -> [value per seed]
    trials = set()
    for path in paths:
        rows = rows_of(path)
        budget = max(int(r["measurements"]) for r in rows)
        rates = {c: rate_at(rows, c) for c in marks}
        helds = held_recovery(rows)
        for key, firsts in first_recovery(rows).items():
            trials.add(len(firsts))
            per_seed[key]["recovered"].append(sum(f is not None for f in firsts))
            per_seed[key]["mean_t"].append(sum(f if f is not None else budget for f in firsts) / len(firsts))
            held = helds.get(key)
            if held is not None:
                per_seed[key]["held"].append(sum(h is not None for h in held))
                per_seed[key]["mean_held"].append(sum(h if h is not None else budget for h in held) / len(held))
            for c in marks:
                per_seed[key][c].append(rates[c].get(key, float("nan")))
    print(f"{len(paths)} seeds, {'/'.join(str(t) for t in sorted(trials))} trials each; "
          "mean ± SD across seeds [min-max]\n")
    print("| method | k | ever recovered | mean T to first recovery | held | mean T to held recovery | " +
          " | ".join(f"rate at T={c}" for c in marks) + " |")
    print("|---|---|---|---|---|---|" + "---|" * len(marks))
    for key in sorted(per_seed, key=lambda k: (k[3], k[2], k[1], k[0])):
        inf, pol, j, k = key
        s = per_seed[key]
        rec = spread(s["recovered"])
        mt = spread(s["mean_t"])
        cells = [f"{rec[0]:.1f} ± {rec[1]:.1f} [{rec[2]}-{rec[3]}]", f"{mt[0]:.0f} ± {mt[1]:.0f} [{mt[2]:.0f}-{mt[3]:.0f}]"]
        if len(s["held"]) == len(s["recovered"]):
            hd, hm = spread(s["held"]), spread(s["mean_held"])
            cells += [f"{hd[0]:.1f} ± {hd[1]:.1f} [{hd[2]}-{hd[3]}]", f"{hm[0]:.0f} ± {hm[1]:.0f} [{hm[2]:.0f}-{hm[3]:.0f}]"]
        else:
            cells += ["n/a", "n/a (trials stop at recovery)"]
        for c in marks:
            r = spread(s[c])
            cells.append(f"{r[0]:.2f} ± {r[1]:.2f}")
        name = NAMES.get((inf, pol), f"{inf} ({pol})") + (f", J={j}" if j != 1 else "")
        print(f"| {name} | {k} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv)
