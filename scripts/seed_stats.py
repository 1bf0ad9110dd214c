#!/usr/bin/env python3
"""Summarizes one unik_sim experiment run at several seeds: per method, the
mean and the spread across seeds of the per-seed statistics (trials ever
recovered, mean T to first full recovery with never = the budget, trials
that held recovery and mean T to held recovery with never = the budget
(n/a where trials stopped at recovery), the full recovery rate at checkpoints),
then the team's declarations pooled over every seed's trials: trials that
declared, the share of declarations that were wrong (not full recovery at the
declaration measurement, by the ground truth) with its 95% Wilson interval
and its range across seeds, and the median T to declaration vs to held
recovery.

usage: seed_stats.py [--marks 200,300,400,500] SEED_CSV...   (one CSV per seed)
"""
import math
import sys
from collections import defaultdict

from figure_stats import (DECLARATION_HEADER, NAMES, declaration_cells, declaration_summary, declarations,
                          first_recovery, held_recovery, rate_at, rows_of)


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
    pooled = defaultdict(lambda: {"decl": [], "held": [], "known": True, "wrong_share": []})
    budgets = set()
    for path in paths:
        rows = rows_of(path)
        budget = max(int(r["measurements"]) for r in rows)
        budgets.add(budget)
        rates = {c: rate_at(rows, c) for c in marks}
        helds = held_recovery(rows)
        if rows and "declared" in rows[0]:
            for key, decl in declarations(rows).items():
                p = pooled[key]
                if decl is None or helds.get(key) is None:
                    p["known"] = False
                    continue
                p["decl"] += decl
                p["held"] += helds[key]
                made = [ok for m, ok in decl if m is not None]
                if made:
                    p["wrong_share"].append(sum(not ok for ok in made) / len(made))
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
    known = {key: p for key, p in pooled.items() if p["known"] and p["decl"]}
    if known:
        print("\nDeclarations, pooled over the seeds' trials (wrong: not full recovery at the declaration):\n")
        print("| method | k " + DECLARATION_HEADER + " wrong share per seed [min-max] |")
        print("|---|---|---|---|---|---|---|---|")
        for key in sorted(known, key=lambda k: (k[3], k[2], k[1], k[0])):
            inf, pol, j, k = key
            p = known[key]
            cells = declaration_cells(*declaration_summary(p["decl"], p["held"], max(budgets)))
            shares = p["wrong_share"]
            cells.append(f"{min(shares):.3f}-{max(shares):.3f}" if shares else "n/a")
            name = NAMES.get((inf, pol), f"{inf} ({pol})") + (f", J={j}" if j != 1 else "")
            print(f"| {name} | {k} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv)
