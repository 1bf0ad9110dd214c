#!/usr/bin/env python3
"""Prints the key numbers of unik_sim figure CSVs as Markdown tables.

usage: figure_stats.py DIR   (reads DIR/fig2a.csv ... DIR/fig4b.csv, whichever exist)
"""
import csv
import math
import sys
from collections import defaultdict
from pathlib import Path

NAMES = {("unik", "random"): "UnIK (R)", ("nats", "random"): "NATS (R)", ("lu", "random"): "LU (R)",
         ("unik", "ts"): "TS-UnIK", ("nats", "ts"): "NATS-TS", ("lu", "ts"): "TS-LU",
          ("occupancy", "random"): "Occupancy (R)", ("occupancy", "ts"): "Occupancy-TS",
          ("exact", "random"): "Exact Bayes (R)"}


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def mean_se(v):
    m = sum(v) / len(v)
    se = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v)) if len(v) > 1 else 0.0
    return m, se


def first_recovery(rows):
    """{(inference, policy, agents, targets): ([first or None per trial], budget)}"""
    first, last = defaultdict(dict), defaultdict(dict)
    for r in rows:
        key = (r["inference"], r["policy"], int(r["agents"]), int(r["targets"]))
        t, m = int(r["trial"]), int(r["measurements"])
        last[key][t] = max(last[key].get(t, 0), m)
        if r["full_recovery"] == "1":
            first[key][t] = min(first[key].get(t, m), m)
    return {k: [first[k].get(t) for t in sorted(last[k])] for k in last}


def held_recovery(rows, key=lambda r: (r["inference"], r["policy"], int(r["agents"]), int(r["targets"]))):
    """{key: [held recovery or None (not recovered at T) per trial]} in trial
    order, or None for a key where any trial's held recovery is unknown (it
    stopped at recovery before its budget, or the CSV predates the column)."""
    held, last, unknown = defaultdict(dict), defaultdict(dict), set()
    for r in rows:
        k = key(r)
        t, m = int(r["trial"]), int(float(r["measurements"]))
        last[k][t] = max(last[k].get(t, 0), m)
        value = int(float(r.get("held_recovery", -1)))
        if value < 0:
            unknown.add(k)
        elif value == 1:
            held[k][t] = min(held[k].get(t, m), m)
    return {k: None if k in unknown else [held[k].get(t) for t in sorted(last[k])] for k in last}


def rate_at(rows, x):
    out = defaultdict(list)
    for r in rows:
        if int(r["measurements"]) == x:
            out[(r["inference"], r["policy"], int(r["agents"]), int(r["targets"]))].append(int(r["full_recovery"]))
    return {k: sum(v) / len(v) for k, v in out.items()}


def recovery_table(rows, budget, per_agent):
    per = "/J" if per_agent else ""
    print(f"| method | J | k | recovered | mean T{per} to first full recovery (never = budget {budget}) "
          f"| held | mean T{per} to held recovery (never = budget) |")
    print("|---|---|---|---|---|---|---|")
    helds = held_recovery(rows)
    for (inf, pol, j, k), firsts in sorted(first_recovery(rows).items(), key=lambda e: (e[0][3], e[0][2], e[0][1], e[0][0])):
        scale = j if per_agent else 1
        m, se = mean_se([(f if f is not None else budget) / scale for f in firsts])
        ok = sum(f is not None for f in firsts)
        held = helds.get((inf, pol, j, k))
        if held is None:
            held_cells = "n/a | n/a (trials stop at recovery)"
        else:
            hm, hse = mean_se([(h if h is not None else budget) / scale for h in held])
            held_cells = f"{sum(h is not None for h in held)}/{len(held)} | {hm:.0f} ± {hse:.0f}"
        print(f"| {NAMES.get((inf, pol), f'{inf} ({pol})')} | {j} | {k} | {ok}/{len(firsts)} | {m:.0f} ± {se:.0f} "
              f"| {held_cells} |")


def main():
    folder = Path(sys.argv[1])
    for fig in ["fig2a", "fig2b", "fig3a", "fig3b", "fig4a", "fig4b"]:
        path = folder / f"{fig}.csv"
        if not path.exists():
            continue
        rows = rows_of(path)
        budget = max(int(r["measurements"]) for r in rows)
        print(f"\n#### {fig}\n")
        if fig in ("fig2a", "fig4a", "fig4b"):
            checkpoints = sorted({int(r["measurements"]) for r in rows})
            marks = [c for c in checkpoints if c in (50, 100, 150, 200, 300, 400, 500)]
            print("| method | J | k | " + " | ".join(f"rate at T={c}" for c in marks) + " |")
            print("|---|---|---|" + "---|" * len(marks))
            rates = {c: rate_at(rows, c) for c in marks}
            for key in sorted(rates[marks[-1]]):
                inf, pol, j, k = key
                print(f"| {NAMES[(inf, pol)]} | {j} | {k} | " +
                      " | ".join(f"{rates[c].get(key, float('nan')):.2f}" for c in marks) + " |")
            recovery_table(rows, budget, per_agent=fig == "fig4b")
        else:
            recovery_table(rows, budget, per_agent=fig.startswith("fig3"))


if __name__ == "__main__":
    main()
