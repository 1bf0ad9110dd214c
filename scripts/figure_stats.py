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


def declarations(rows, key=lambda r: (r["inference"], r["policy"], int(r["agents"]), int(r["targets"]))):
    """{key: [(measurements at declaration or None, correct or None) per trial]}
    in trial order, or None for a key where any trial's declaration is unknown
    (it stopped at recovery before its budget without declaring, or the CSV
    predates the declared column). correct: full recovery at the declaration
    measurement, judged against the ground truth the robots never see."""
    first, last, unknown = defaultdict(dict), defaultdict(dict), set()
    for r in rows:
        k = key(r)
        t, m = int(r["trial"]), int(float(r["measurements"]))
        last[k][t] = max(last[k].get(t, 0), m)
        value = int(float(r.get("declared", -1)))
        if value < 0:
            unknown.add(k)
        elif value == 1 and (t not in first[k] or m < first[k][t][0]):
            first[k][t] = (m, r["full_recovery"] == "1")
    return {k: None if k in unknown else [first[k].get(t, (None, None)) for t in sorted(last[k])] for k in last}


def wilson(hits, n, z=1.96):
    """Wilson score interval of a binomial share hits / n (z = 1.96: 95%)."""
    if n == 0:
        return float("nan"), float("nan")
    p = hits / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def median(v):
    v = sorted(v)
    n = len(v)
    return float("nan") if n == 0 else (v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2)


def declaration_summary(decl, held, budget):
    """Pooled over trials: (declared, trials, wrong, median T to declaration
    over the trials that declared, median T to held recovery over all trials
    with never = budget, or None where held recovery is unknown)."""
    at = [m for m, _ in decl if m is not None]
    wrong = sum(1 for m, ok in decl if m is not None and not ok)
    held_median = None if held is None else median([h if h is not None else budget for h in held])
    return len(at), len(decl), wrong, median(at), held_median


def declaration_cells(declared, trials, wrong, at_median, held_median):
    lo, hi = wilson(wrong, declared)
    share = f"{wrong / declared:.3f} [{lo:.3f}, {hi:.3f}]" if declared else "n/a"
    held_text = "n/a" if held_median is None else f"{held_median:.0f}"
    at_text = f"{at_median:.0f}" if declared else "n/a"
    return [f"{declared}/{trials}", f"{wrong}", share, at_text, held_text]


DECLARATION_HEADER = ("| declared | wrong | wrong share [95% Wilson] | median T to declaration | "
                      "median T to held recovery (never = budget) |")


def declaration_table(rows, budget):
    """The team's declarations (unik_sim --declare-delta), when the CSV has them."""
    if not rows or "declared" not in rows[0]:
        return
    decls = declarations(rows)
    helds = held_recovery(rows)
    print("\n| method | J | k " + DECLARATION_HEADER)
    print("|---|---|---|---|---|---|---|---|")
    for key in sorted(decls, key=lambda e: (e[3], e[2], e[1], e[0])):
        inf, pol, j, k = key
        if decls[key] is None:
            print(f"| {NAMES.get((inf, pol), f'{inf} ({pol})')} | {j} | {k} | n/a (trials stop at recovery) | | | | |")
            continue
        cells = declaration_cells(*declaration_summary(decls[key], helds.get(key), budget))
        print(f"| {NAMES.get((inf, pol), f'{inf} ({pol})')} | {j} | {k} | " + " | ".join(cells) + " |")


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
        declaration_table(rows, budget)


if __name__ == "__main__":
    main()
