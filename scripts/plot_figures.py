#!/usr/bin/env python3
"""Plots a unik_sim figure CSV in the style of the paper (Figs. 2-4).

usage: plot_figures.py FIGURE CSV PNG
CSV columns: inference,policy,agents,targets,trial,measurements,full_recovery,held_recovery,declared[,location_noise][,sensor]
regime: PNG names the stem; writes STEM_k<k>.png per k and STEM_summary.csv beside it.
Held recovery (the measurement after which full recovery never drops again
within T) is drawn beside first recovery wherever the trials ran to their
budget: dotted rate curves, hollow-diamond points; figures whose trials stop at
first recovery say that it is unknown.
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

from figure_stats import held_recovery

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {("unik", "random"): "UnIK (R)", ("nats", "random"): "NATS (R)", ("lu", "random"): "LU (R)",
          ("unik", "ts"): "TS-UnIK", ("nats", "ts"): "NATS-TS", ("lu", "ts"): "TS-LU",
          ("occupancy", "random"): "Occupancy (R)", ("occupancy", "ts"): "Occupancy-TS"}
LABELS[("exact", "random")] = "Exact Bayes (R)"
COLORS = {"unik": "tab:red", "nats": "tab:blue", "lu": "tab:green", "occupancy": "tab:purple", "exact": "black"}
HELD_UNKNOWN = "held recovery unknown: trials stop at first recovery"


def load(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows.append({k: (r[k] if k in ("inference", "policy", "sensor") else float(r[k])) for k in r})
    if not rows:
        sys.exit(f"plot_figures.py: {path} has no rows")
    return rows


def mean_se(values):
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, 0.0
    var = sum((v - m) ** 2 for v in values) / (n - 1)
    return m, math.sqrt(var / n)


def recovery_curves(rows, key, column="full_recovery"):
    """key(row) -> series; returns {series: (x list, mean list, se list)} of the
    rate of `column` (full_recovery or held_recovery) at each checkpoint shared
    by all trials. Series with an unknown (-1) value are left out."""
    by = defaultdict(lambda: defaultdict(dict))
    unknown = set()
    for r in rows:
        value = r.get(column, -1)
        if value < 0:
            unknown.add(key(r))
        by[key(r)][int(r["trial"])][int(r["measurements"])] = value
    for series in unknown:
        del by[series]
    out = {}
    for series, trials in by.items():
        common = set.intersection(*(set(t) for t in trials.values()))
        xs = sorted(common)
        means, ses = [], []
        for x in xs:
            m, se = mean_se([trials[t][x] for t in trials])
            means.append(m)
            ses.append(se)
        out[series] = (xs, means, ses)
    return out


def first_recovery(rows, key, budget):
    """{series: [measurements at first full recovery per trial, budget if never]}
    plus the count of trials that never recovered."""
    first = defaultdict(dict)
    last = defaultdict(dict)
    for r in rows:
        s, t, m = key(r), int(r["trial"]), int(r["measurements"])
        last[s][t] = max(last[s].get(t, 0), m)
        if r["full_recovery"] == 1 and m < first[s].get(t, math.inf):
            first[s][t] = m
    out = {}
    for s in last:
        values = [first[s].get(t, budget(s)) for t in last[s]]
        failed = sum(1 for t in last[s] if t not in first[s])
        out[s] = (values, failed)
    return out


def band(ax, xs, means, ses, label, color, style="-"):
    ax.plot(xs, means, style, label=label, color=color)
    ax.fill_between(xs, [m - s for m, s in zip(means, ses)], [m + s for m, s in zip(means, ses)],
                    color=color, alpha=0.2)


def fig_rate(rows, ax, per_agent=False):
    key = lambda r: (r["inference"], r["policy"], int(r["agents"]))
    curves = recovery_curves(rows, key)
    held = recovery_curves(rows, key, "held_recovery")
    agents = sorted({s[2] for s in curves})
    styles = ["-", "--", ":", "-."]
    for (inf, pol, j), (xs, m, se) in sorted(curves.items()):
        label = LABELS[(inf, pol)] + (f"-{j}" if len(agents) > 1 else "")
        x = [v / j for v in xs] if per_agent else xs
        band(ax, x, m, se, label, COLORS[inf], styles[agents.index(j) % len(styles)])
        if (inf, pol, j) in held:
            hx, hm, _ = held[(inf, pol, j)]
            ax.plot([v / j for v in hx] if per_agent else hx, hm, ":", color=COLORS[inf], lw=1.2,
                    label=label + " held")
    if len(held) < len(curves):
        ax.text(0.99, 0.01, HELD_UNKNOWN, transform=ax.transAxes, fontsize=6, va="bottom", ha="right")
    ax.set_xlabel("measurements per agent (T/J)" if per_agent else "number of measurements (T)")
    ax.set_ylabel("full recovery rate")
    ax.set_ylim(-0.02, 1.02)


def fig_to_recovery(rows, ax, x_field, budget_of):
    key = lambda r: (r["inference"], r["policy"], int(r["agents"]), int(r["targets"]))
    first = first_recovery(rows, key, budget_of)
    series = defaultdict(list)
    for (inf, pol, j, k), (values, failed) in first.items():
        x = j if x_field == "agents" else k
        other = k if x_field == "agents" else j
        m, se = mean_se([v / j for v in values])
        series[(inf, pol, other)].append((x, m, se, failed, len(values)))
    others = sorted({s[2] for s in series})
    styles = ["o", "s", "^", "v"]
    line = {"ts": "-", "random": "--"}
    for (inf, pol, other), pts in sorted(series.items()):
        pts.sort()
        xs = [p[0] for p in pts]
        label = LABELS[(inf, pol)]
        if x_field == "targets" and len(others) > 1:
            label += f"-{other}"
        color = COLORS[inf]
        ax.errorbar(xs, [p[1] for p in pts], yerr=[p[2] for p in pts],
                    fmt=line[pol] + styles[others.index(other) % 4], color=color, label=label, capsize=3,
                    markerfacecolor="none" if pol == "random" else color, alpha=0.9)
        for p in pts:
            if p[3]:  # trials that never recovered within the budget
                ax.annotate(str(p[3]), (p[0], p[1]), fontsize=6, color=color, textcoords="offset points",
                            xytext=(3, -9))
    held_points(rows, ax, key, budget_of, lambda inf, pol, j, k: (j if x_field == "agents" else k, j))
    ax.set_xlabel("number of agents (J)" if x_field == "agents" else "number of targets (k)")
    ax.set_ylabel("measurements per agent to full recovery (T/J)")
    note = "small numbers: trials not recovered within the budget (counted at the budget)"
    if not any(v is not None for v in held_recovery(rows, key).values()):
        note += "; " + HELD_UNKNOWN
    ax.text(0.99, 0.01, note, transform=ax.transAxes, fontsize=6, va="bottom", ha="right")
    if x_field == "agents":
        ax.set_xscale("log", base=2)


def held_points(rows, ax, key, budget_of, place):
    """Mean measurements to held recovery (never = the budget) as hollow
    diamonds, dotted, per series whose trials all ran to their budget.
    place(*series key) -> (x, divisor of the measurements)."""
    series = defaultdict(list)
    for s, held in held_recovery(rows, key).items():
        if held is None:
            continue
        x, divisor = place(*s)
        m, se = mean_se([(h if h is not None else budget_of(s)) / divisor for h in held])
        series[s[:2]].append((x, m, se))
    for (inf, pol), pts in sorted(series.items()):
        pts.sort()
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], fmt=":D",
                    color=COLORS[inf], markerfacecolor="none", capsize=2, label=LABELS[(inf, pol)] + " held")


def regime_cells(rows):
    """{(sensor, r_u, k): {method: [first recovery per trial, T if never]}} and T.
    Trials never recovered within T count as T (right-censored: the mean is a
    lower bound where any trial failed)."""
    budget = int(max(r["measurements"] for r in rows))
    trials = defaultdict(dict)
    # Per-trial values in trial order, for paired differences.
    by_trial = defaultdict(dict)
    for r in rows:
        key = (r["sensor"], r["location_noise"], int(r["targets"]), r["inference"])
        t = int(r["trial"])
        by_trial[key].setdefault(t, budget)
        if r["full_recovery"] == 1:
            by_trial[key][t] = min(by_trial[key][t], int(r["measurements"]))
    for (sensor, ru, k, inf), values in by_trial.items():
        trials[(sensor, ru, k)][inf] = [values[t] for t in sorted(values)]
    return trials, budget


def regime_summary(trials, budget):
    """Per cell and method: n, never recovered, mean (censored at T), SE; the
    winner (lowest mean; "tie" when the two lowest are equal) and whether it leads the runner-up by more than two
    standard errors of the paired per-trial difference."""
    out = []
    for cell, methods in sorted(trials.items()):
        stats = {}
        for inf, v in methods.items():
            m, se = mean_se(v)
            stats[inf] = (len(v), sum(1 for x in v if x >= budget), m, se)
        order = sorted(stats, key=lambda i: stats[i][2])
        winner, clear = order[0], True
        if len(order) > 1:
            a, b = methods[order[0]], methods[order[1]]
            d_mean, d_se = mean_se([x - y for x, y in zip(a, b)])
            clear = d_mean < -2.0 * d_se if d_se > 0 else d_mean < 0
            if stats[order[0]][2] == stats[order[1]][2]:
                winner, clear = "tie", False  # e.g. no method ever recovered
        for inf in order:
            out.append((cell, inf, stats[inf], winner, clear))
    return out


def plot_regime(rows, png):
    import os
    trials, budget = regime_cells(rows)
    summary = regime_summary(trials, budget)
    helds = held_recovery(rows, lambda r: (r["sensor"], r["location_noise"], int(r["targets"]), r["inference"]))
    stem = os.path.splitext(png)[0]
    with open(stem + "_summary.csv", "w") as f:
        # held, mean_held_censored: trials that held recovery and the mean
        # measurements to it (never = T); empty where trials stop at recovery.
        f.write("sensor,location_noise,targets,inference,trials,never_recovered,mean_censored,se,winner,clear,"
                "held,mean_held_censored\n")
        for (sensor, ru, k), inf, (n, never, m, se), winner, clear in summary:
            held = helds.get((sensor, ru, k, inf))
            held_cells = ("," if held is None else
                          f"{sum(h is not None for h in held)},"
                          f"{sum(h if h is not None else budget for h in held) / len(held):.1f}")
            f.write(f"{sensor},{ru:g},{k},{inf},{n},{never},{m:.1f},{se:.1f},{winner},{int(clear)},{held_cells}\n")
    print(f"plot_figures.py: wrote {stem}_summary.csv")
    # Columns: the paper's sensor by sigma^2 coefficient, then the calibrated ones.
    sensors = sorted({c[0] for c in trials}, key=lambda s: (not s.startswith("sigma2_"),
                                                            float(s[7:]) if s.startswith("sigma2_") else 0, s))
    r_us = sorted({c[1] for c in trials})
    methods = sorted({inf for c in trials for inf in trials[c]},
                     key=lambda i: list(COLORS).index(i) if i in COLORS else 99)
    letter = {m: m[0].upper() for m in methods}
    by_cell = defaultdict(dict)
    for cell, inf, st, winner, clear in summary:
        by_cell[cell][inf] = st
        by_cell[cell]["_winner"] = (winner, clear)
    for k in sorted({c[2] for c in trials}):
        fig, ax = plt.subplots(figsize=(1.55 * len(sensors) + 1.5, 1.05 * len(r_us) * (0.35 * len(methods) + 0.4) + 1.6),
                               dpi=130)
        for xi, sensor in enumerate(sensors):
            for yi, ru in enumerate(r_us):
                cell = by_cell.get((sensor, ru, k))
                if not cell:
                    continue
                winner, clear = cell["_winner"]
                ax.add_patch(plt.Rectangle((xi - 0.5, yi - 0.5), 1, 1, color=COLORS.get(winner, "grey"),
                                           alpha=0.45 if clear else 0.15, lw=0))
                lines = []
                for m in methods:
                    n, never, mean, se = cell[m]
                    lines.append(f"{letter[m]} {mean:.0f}±{se:.0f}" + (f" ({never})" if never else "") +
                                 (" *" if m == winner else ""))
                ax.text(xi, yi, "\n".join(lines), ha="center", va="center", fontsize=6.5, family="monospace")
        ax.set_xlim(-0.5, len(sensors) - 0.5)
        ax.set_ylim(-0.5, len(r_us) - 0.5)
        ax.set_xticks(range(len(sensors)))
        ax.set_xticklabels([s.replace("sigma2_", "σ²=") + (" l²" if s.startswith("sigma2_") else "") for s in sensors],
                           fontsize=7, rotation=15)
        ax.set_yticks(range(len(r_us)))
        ax.set_yticklabels([f"r_u={ru:g}" for ru in r_us], fontsize=8)
        ax.axvline(sum(1 for s in sensors if s.startswith("sigma2_")) - 0.5, color="k", lw=1.5)
        n = max(st[0] for c in by_cell.values() for key, st in c.items() if key != "_winner")
        legend = ", ".join(f"{letter[m]} = {m}" for m in methods)
        held_note = "; " + HELD_UNKNOWN if any(v is None for v in helds.values()) else ""
        ax.set_title(f"k={k}, J=1, 16x16, random actions, {n} trials: mean measurements to first full recovery ± SE\n"
                     f"({legend}; (n) trials never recovered, counted at T={budget}; * and colour: lowest mean, "
                     f"pale when within 2 SE of the runner-up, paired{held_note})", fontsize=7.5)
        fig.tight_layout()
        out = f"{stem}_k{k}.png"
        fig.savefig(out)
        plt.close(fig)
        print(f"plot_figures.py: wrote {out}")


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: plot_figures.py FIGURE CSV PNG")
    figure, path, png = sys.argv[1:]
    rows = load(path)
    if figure == "regime":
        plot_regime(rows, png)
        return
    fig, ax = plt.subplots(figsize=(5.2, 4.0), dpi=150)
    grid = "16x16"
    if figure == "fig2a":
        fig_rate(rows, ax)
        ax.set_title(f"J=1, {grid}, k={int(rows[0]['targets'])}, random actions")
    elif figure == "fig2b":
        fig_to_recovery(rows, ax, "targets", lambda s: 500)
        ax.set_ylabel("measurements to full recovery (T)")
        ax.set_title(f"J=1, {grid}, random actions, T <= 500")
    elif figure == "fig3a":
        fig_to_recovery(rows, ax, "agents", lambda s: max(r["measurements"] for r in rows))
        ax.set_title(f"{grid}, k={int(rows[0]['targets'])}: T/J to full recovery")
    elif figure == "fig3b":
        fig_to_recovery(rows, ax, "targets", lambda s: max(r["measurements"] for r in rows))
        ax.set_title(f"{grid}: T/J to full recovery vs k")
    elif figure == "sweep":
        # Location-noise sweep: measurements to full recovery vs r_u.
        budget = max(r["measurements"] for r in rows)
        first = first_recovery(rows, lambda r: (r["inference"], r["policy"], r["location_noise"]), lambda s: budget)
        series = defaultdict(list)
        for (inf, pol, ru), (values, failed) in first.items():
            m, se = mean_se(values)
            series[(inf, pol)].append((ru, m, se, failed))
        for (inf, pol), pts in sorted(series.items()):
            pts.sort()
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], fmt="-o",
                        color=COLORS[inf], label=LABELS[(inf, pol)], capsize=3)
            for p in pts:
                if p[3]:
                    ax.annotate(str(p[3]), (p[0], p[1]), fontsize=6, color=COLORS[inf],
                                textcoords="offset points", xytext=(3, -9))
        sweep_key = lambda r: (r["inference"], r["policy"], r["location_noise"])
        held_points(rows, ax, sweep_key, lambda s: budget, lambda inf, pol, ru: (ru, 1))
        if not any(v is not None for v in held_recovery(rows, sweep_key).values()):
            ax.text(0.99, 0.01, HELD_UNKNOWN, transform=ax.transAxes, fontsize=6, va="bottom", ha="right")
        ax.set_xlabel("ground-truth location noise r_u [cells]")
        ax.set_ylabel(f"measurements to full recovery (never: {int(budget)})")
        ax.set_title(f"k={int(rows[0]['targets'])}, J={int(rows[0]['agents'])}: recovery vs location noise")
    elif figure == "fig4a":
        fig_rate(rows, ax)
        ax.set_title(f"J=1, {grid}, k=1")
    elif figure == "fig4b":
        fig_rate(rows, ax, per_agent=True)
        ax.set_title(f"{grid}, k={int(rows[0]['targets'])}, T=500 in total")
    else:
        sys.exit(f"plot_figures.py: unknown figure {figure}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png)


if __name__ == "__main__":
    main()
