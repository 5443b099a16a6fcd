#!/usr/bin/env python3
"""Draws the figure of one experiment sweep (R1-R12, R16-R18 of docs/gallery/README.md, and l2) from its CSV.

    python3 tools/plot_experiment.py build/host-release/experiments/r1.csv --out docs/gallery/r1.png

The experiment is recognised from the CSV's columns (and, for R3-R5, from the occlusion in its
config column), so a renamed file still plots. Points are means over the trials that finished
with status "ok", with error bars of one standard deviation, as in the dissertation's figures;
R6 uses a logarithmic time axis as Fig. 4.6 does,
R8 a logarithmic ILE axis as Fig. 7.13 does; R9 draws time against trajectory length with a
least-squares line per M-step, to show how linear it is. R10 draws the LBA of mIRL*, mIRL*+ne and
mIRL*+Int against the observability with paired t-tests of mIRL*+Int against mIRL* (Fig. 7.4); R11
the entropy of mIRL*+Int's omega after each Nelder-Mead iteration, one band per observability,
against ln 5 (Fig. 7.8); R12 mIRL*+Int's solve time and the game's equilibria against the number
of patrollers (Fig. 7.9). R16 (covering R17) draws the learned
transition-feature probabilities of both patrollers with the two-tailed t-tests of left against
right wheel; R18 the agreement of the exact and Bernstein solvers and their solve times, log-log
as Fig. 7.19; l2 the mean ILE of each learner against the L2 weight (log axis, 0 at its left edge),
one panel per expert, and how often Hidden Data EM exact from a second seed learns the same
policy. Failed or capped trials are counted in the
figure's notes, never silently dropped.

Needs python3 and matplotlib (Debian: python3-matplotlib).
"""

import argparse
import csv
import math
import os
import re
import sys
import textwrap
from collections import OrderedDict, defaultdict

try:
    import matplotlib
except ImportError:
    sys.exit("plot_experiment: matplotlib is not installed for %s; install python3-matplotlib "
             "(Debian) or run the script with the interpreter that has it (/usr/bin/python3)" % sys.executable)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import scipy.stats  # noqa: E402

# Table 4.1 of the dissertation: balls correctly sorted, dropped, damaged (24 balls).
TABLE_4_1 = {
    "maxent-drop": (23, 1, 11),
    "irl-star": (21, 3, 5),
    "hdem-exact": (23, 1, 0),
    "maxent": (23, 1, 0),
}

LEARNER_LABELS = {
    "maxent-drop": "MaxEnt IRL (occluded steps dropped)",
    "irl-star": "IRL*",
    "hdem-exact": "Hidden Data EM",
    "maxent": "Occlusion-free control",
}
LEARNER_COLOURS = {"maxent-drop": "tab:red", "irl-star": "tab:blue", "hdem-exact": "tab:green",
                   "maxent": "tab:gray"}
ESTEP_LABELS = {"hdem-enumerate": "exact (enumeration)", "hdem-gibbs": "Gibbs (MCEM)",
                "hdem-exact": "exact (forward-backward)", "hdem-blocked": "blocked Gibbs",
                "hdem-blocked-3": "multi-step blocked Gibbs"}
MSTEP_LABELS = {"sgd": "SGD", "sgd-approx": "SGD-Approx", "sgd-empirical": "SGD-Empirical",
                "aeg": "adaptive exponentiated gradient"}
MSTEP_COLOURS = {"sgd": "tab:blue", "sgd-approx": "tab:orange", "sgd-empirical": "tab:green", "aeg": "tab:gray"}
ESTEP_COLOURS = {"hdem-enumerate": "tab:red", "hdem-gibbs": "tab:blue", "hdem-exact": "tab:green",
                 "hdem-blocked": "tab:purple", "hdem-blocked-3": "tab:orange"}


class BadInput(Exception):
    pass


# Names in older result files, and what the sweeps call them now (the learner registry's names,
# irl/host/learners.hpp, hyphenated like the irl program's): read_rows renames them, so that old
# and new files plot alike.
OLD_NAMES = {"maxent-complete": "maxent", "hdem": "hdem-exact", "enumeration": "hdem-enumerate",
             "forward-backward": "hdem-exact", "gibbs": "hdem-gibbs", "blocked-gibbs": "hdem-blocked",
             "multi-step-gibbs": "hdem-blocked-3", "nearby-states": "nearby"}


def current_name(value):
    """A name as the sweeps write it now: '_' read as '-', and the old names renamed."""
    if not re.fullmatch(r"[a-z][a-z0-9_-]*", value):
        return value
    value = value.replace("_", "-")
    return OLD_NAMES.get(value, value)


def read_rows(path):
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            rows = [{k: current_name(v) for k, v in r.items()} for r in reader if None not in r.values()]
            return reader.fieldnames or [], rows
    except OSError as e:
        raise BadInput("cannot read %s: %s" % (path, e.strerror))


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def mean_sd(values):
    values = [v for v in values if not math.isnan(v)]
    if not values:
        return math.nan, math.nan, 0
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, 0.0, len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1))
    return m, sd, len(values)


def config_of(rows):
    configs = sorted({r.get("config", "") for r in rows})
    return "; ".join(c for c in configs if c)


def config_value(rows, key):
    for r in rows:
        for item in r.get("config", "").split(";"):
            if item.startswith(key + "="):
                return item[len(key) + 1:]
    return None


def detect(columns, rows):
    cols = set(columns)
    if "mirl_star_int_lba" in cols:
        return "r10"
    if "observability" in cols and "entropy_1" in cols:
        return "r11"
    if "agents" in cols and "equilibria" in cols:
        return "r12"
    if "second_seed_same_policy" in cols:
        return "l2"
    if "j_left_wheel" in cols:
        return "r16"
    if "constraints_nominal" in cols:
        return "r18"
    if "method" in cols and "m_step_seconds" in cols:
        return "r8" if "occluded_states" in cols else "r9"
    if "occluded_states" in cols:
        return "r2"
    if "method" in cols and "length" in cols and "trajectories" in cols:
        return "r6"
    if "method" in cols and "trajectories" in cols:
        occlusion = config_value(rows, "occlusion")
        return {"none": "r3", "last-column": "r4", "uav": "r5"}.get(occlusion, "r3")
    if "method" in cols and "sorted" in cols:
        return "r7"
    if "trajectories" in cols and "ile" in cols:
        return "r1"
    raise BadInput("the columns %s are not those of an R1-R12, R16, R18 or l2 sweep" % ",".join(columns))


def failure_note(rows, key_columns):
    failed = defaultdict(int)
    for r in rows:
        if r["status"] != "ok":
            failed[(tuple(r[c] for c in key_columns), r["status"])] += 1
    if not failed:
        return ""
    parts = ["%s at %s: %d" % (status, "/".join(k), n) for (k, status), n in sorted(failed.items())]
    return "not ok (excluded): " + ", ".join(parts[:6]) + (" ..." if len(parts) > 6 else "")


def group(rows, key_columns, value):
    groups = OrderedDict()
    for r in rows:
        if r["status"] != "ok":
            continue
        groups.setdefault(tuple(r[c] for c in key_columns), []).append(number(r[value]))
    return groups


def trials_note(rows, key_columns):
    counts = defaultdict(int)
    for r in rows:
        counts[tuple(r[c] for c in key_columns)] += 1
    if not counts:
        return ""
    low, high = min(counts.values()), max(counts.values())
    return "trials per point: %d" % low if low == high else "trials per point: %d-%d" % (low, high)


# ---------------------------------------------------------------------------------------------


def plot_random_mdp(rows, experiment, out, source):
    x_column = "occluded_states" if experiment == "r2" else "trajectories"
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, value, label in ((axes[0], "ile", "ILE"), (axes[1], "lba", "LBA")):
        groups = group(rows, [x_column], value)
        points = sorted((int(k[0]), *mean_sd(v)) for k, v in groups.items())
        xs = [p[0] for p in points]
        ax.errorbar(xs, [p[1] for p in points], yerr=[p[2] for p in points], marker="o", ms=4, capsize=3,
                    color="tab:blue" if value == "ile" else "tab:orange")
        ax.set_xlabel("occluded states" if experiment == "r2" else "trajectories")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if value == "lba":
            ax.set_ylim(-0.05, 1.05)
        else:
            ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
        se = [p[2] / math.sqrt(p[3]) for p in points if p[3] > 0]
        ax.set_title("%s (standard error %.2g to %.2g)" % (label, min(se), max(se)) if se else label, fontsize=9)
    if experiment == "r1":
        fig.suptitle("R1 (Fig. 2.6): IRL* on random MDPs, 6 states, 4 actions, trajectories of length 10")
    else:
        fig.suptitle("R2 (Fig. 4.1): IRL* on random 6x4 MDPs, 10 trajectories of length 10, occluded states")
    finish(fig, out, source, rows, [x_column])


def plot_fugitive(rows, experiment, out, source):
    titles = {
        "r3": "R3 (Fig. 4.4a): fugitive grid, no occlusion",
        "r4": "R4 (Fig. 4.4b): fugitive grid, last column occluded",
        "r5": "R5 (Fig. 4.4c): fugitive grid, UAV occlusion changing per trajectory",
    }
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [3, 2]})
    methods = list(OrderedDict((r["method"], None) for r in rows))
    offsets = {m: (i - (len(methods) - 1) / 2.0) * 0.012 for i, m in enumerate(methods)}
    zoom_from = 5
    zoom_top = 0.0
    for method in methods:
        groups = group([r for r in rows if r["method"] == method], ["trajectories"], "ile")
        points = sorted((int(k[0]), *mean_sd(v)) for k, v in groups.items())
        for ax, subset in ((axes[0], points), (axes[1], [p for p in points if p[0] >= zoom_from])):
            xs = [p[0] * (1 + offsets[method]) for p in subset]
            ax.errorbar(xs, [p[1] for p in subset], yerr=[p[2] for p in subset], marker="o", ms=4, capsize=3,
                        label=LEARNER_LABELS.get(method, method), color=LEARNER_COLOURS.get(method))
        zoom_top = max([zoom_top] + [p[1] for p in points if p[0] >= zoom_from])
    for ax in axes:
        ax.set_xscale("log")
        ax.get_xaxis().set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.set_xlabel("trajectories (5 steps each)")
        ax.grid(alpha=0.3)
    axes[0].set_xticks([1, 2, 5, 10, 20, 50])
    axes[0].set_ylim(bottom=0.0)
    axes[0].set_ylabel("ILE (mean, error bars one standard deviation)")
    axes[0].legend(fontsize=8)
    axes[1].set_xticks([5, 10, 20, 30, 50])
    axes[1].set_ylim(0.0, 1.6 * zoom_top if zoom_top > 0 else 1.0)
    axes[1].set_title("the same from %d trajectories, means magnified (bars clipped)" % zoom_from, fontsize=9)
    fig.suptitle(titles[experiment])
    finish(fig, out, source, rows, ["method", "trajectories"])


def plot_e_step(rows, out, source):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    series = OrderedDict((r["method"], None) for r in rows)
    lengths = sorted({int(r["length"]) for r in rows})
    styles = {length: style for length, style in zip(lengths, ["-", "--", ":", "-."])}
    markers = {length: m for length, m in zip(lengths, ["o", "s", "^", "D"])}
    capped = defaultdict(int)
    for r in rows:
        if r.get("cap", "none") != "none":
            capped[(r["method"], int(r["length"]))] += 1
    for ax, value, label in ((axes[0], "seconds", "time to learn (s)"),
                             (axes[1], "e_step_seconds", "time of one E-step (s)")):
        for method in series:
            for length in lengths:
                subset = [r for r in rows if r["method"] == method and int(r["length"]) == length
                          and r.get("cap", "none") == "none"]
                groups = group(subset, ["trajectories"], value)
                points = sorted((int(k[0]), *mean_sd(v)) for k, v in groups.items())
                if not points:
                    continue
                ys = [p[1] for p in points]
                # On a log axis a bar below zero cannot be drawn: show only its upper half then.
                lower = [p[2] if p[1] - p[2] > 0 else 0.0 for p in points]
                upper = [p[2] for p in points]
                name = "%s, length %d" % (ESTEP_LABELS.get(method, method), length)
                if capped[(method, length)]:
                    name += " (%d capped, excluded)" % capped[(method, length)]
                ax.errorbar([p[0] for p in points], ys, yerr=[lower, upper], marker=markers[length], ms=4,
                            capsize=3, linestyle=styles[length], color=ESTEP_COLOURS.get(method), label=name)
        ax.set_yscale("log")
        ax.set_xlabel("trajectories")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, which="both")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.suptitle("R6 (Fig. 4.6): Hidden Data EM on the fugitive grid with random occlusion, by E-step")
    finish(fig, out, source, rows, ["method", "length", "trajectories"], legend=(handles, labels))


def plot_ball_sorting(rows, out, source):
    methods = [m for m in ("maxent-drop", "irl-star", "hdem-exact", "maxent") if any(r["method"] == m for r in rows)]
    measures = (("sim_sorted", "sorted into its bin", "tab:green"), ("sim_wrong_bin", "wrong bin", "tab:purple"),
                ("sim_dropped", "dropped", "tab:orange"), ("sim_damaged", "damaged", "tab:red"))
    fig, ax = plt.subplots(figsize=(9, 4.8))
    width = 0.2
    for j, (column, label, colour) in enumerate(measures):
        xs, ys, sds = [], [], []
        for i, method in enumerate(methods):
            m, sd, _ = mean_sd([number(r[column]) for r in rows if r["method"] == method and r["status"] == "ok"])
            xs.append(i + (j - 1.5) * width)
            ys.append(m)
            sds.append(sd)
        ax.bar(xs, ys, width, yerr=sds, capsize=3, color=colour, alpha=0.85, label=label)
    for i, method in enumerate(methods):
        if method in TABLE_4_1:
            sorted_, dropped, damaged = TABLE_4_1[method]
            ax.plot([i - 1.5 * width, i + 0.5 * width, i + 1.5 * width], [sorted_, dropped, damaged], "kx", ms=7,
                    label="Table 4.1 (dissertation)" if i == 0 else None)
    ax.set_xticks(range(len(methods)))
    ax.set_xticklabels([LEARNER_LABELS.get(m, m) for m in methods], fontsize=8)
    ax.set_ylabel("balls of 24 (one simulated run per trial)")
    ax.set_ylim(0, 31)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8, ncol=5, loc="upper center")
    fig.suptitle("R7 (Table 4.1): ball sorting, weights learned from 24 demonstrations, run on the robot MDP")
    # Grips chosen per ball type, as in Table A.2.
    lines = []
    for method in methods:
        policies = defaultdict(int)
        for r in rows:
            if r["method"] == method and r["status"] == "ok":
                policies[",".join(r["action_type%d" % t] for t in range(4))] += 1
        if policies:
            best, n = max(policies.items(), key=lambda kv: kv[1])
            total = sum(policies.values())
            lines.append("%s: most common robot policy (types 1-4) %s in %d of %d trials"
                         % (LEARNER_LABELS.get(method, method), best.replace(",", " "), n, total))
    finish(fig, out, source, rows, ["method"], extra=lines)


def plot_m_step_error(rows, out, source):
    """R8: ILE (log scale) and LBA of Hidden Data EM by M-step against the occluded states."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    methods = list(OrderedDict((r["method"], None) for r in rows))
    offsets = {m: (i - (len(methods) - 1) / 2.0) * 0.08 for i, m in enumerate(methods)}
    dropped = []
    for ax, value, label in ((axes[0], "ile", "ILE"), (axes[1], "lba", "LBA")):
        for method in methods:
            groups = group([r for r in rows if r["method"] == method], ["occluded_states"], value)
            points = sorted((int(k[0]), *mean_sd(v)) for k, v in groups.items())
            if value == "ile":
                # A log axis cannot show a mean of 0 or the part of a bar below 0.
                dropped += ["%s at %d" % (MSTEP_LABELS.get(method, method), p[0]) for p in points if not p[1] > 0]
                points = [p for p in points if p[1] > 0]
                lower = [p[2] if p[1] - p[2] > 0 else 0.0 for p in points]
            else:
                lower = [p[2] for p in points]
            ax.errorbar([p[0] + offsets[method] for p in points], [p[1] for p in points],
                        yerr=[lower, [p[2] for p in points]], marker="o", ms=4, capsize=3,
                        color=MSTEP_COLOURS.get(method), label=MSTEP_LABELS.get(method, method))
        ax.set_xlabel("occluded states")
        ax.set_ylabel(label + (" (log scale)" if value == "ile" else ""))
        ax.grid(alpha=0.3, which="both")
        if value == "ile":
            ax.set_yscale("log")
        else:
            ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=8)
    axes[0].set_title("ILE, mean; bars one standard deviation (lower half cut where it reaches 0)", fontsize=8)
    extra = ["mean ILE 0, not drawn on the log axis: " + ", ".join(dropped)] if dropped else []
    fig.suptitle("R8 (Fig. 7.13): Hidden Data EM (Gibbs E-step) on random 6x4 MDPs by M-step, "
                 "10 trajectories of length 10" + policy_note(rows))
    finish(fig, out, source, rows, ["method", "occluded_states"], extra=extra)


def policy_note(rows):
    """The SGD policy form of an R8 or R9 file, for its title (files from before it was recorded: none)."""
    policy = config_value(rows, "sgd_policy")
    return "\nSGD policy: " + policy.replace("_", "-") if policy else ""


def linear_fit(points):
    """Least-squares line through (x, y) points: slope, intercept and R^2."""
    n = len(points)
    if n < 2:
        return math.nan, math.nan, math.nan
    mx = sum(p[0] for p in points) / n
    my = sum(p[1] for p in points) / n
    sxx = sum((p[0] - mx) ** 2 for p in points)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in points)
    syy = sum((p[1] - my) ** 2 for p in points)
    slope = sxy / sxx if sxx > 0 else math.nan
    intercept = my - slope * mx
    r2 = sxy * sxy / (sxx * syy) if sxx > 0 and syy > 0 else math.nan
    return slope, intercept, r2


def plot_m_step_time(rows, out, source):
    """R9: time to learn and time of one M-step against the trajectory length, by M-step."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    methods = list(OrderedDict((r["method"], None) for r in rows))
    lines = []
    # The right panel uses the thread CPU time where the file has it: it is what the M-step
    # costs, whatever else the machine was running.
    cpu = "m_step_cpu_seconds" in rows[0]
    panels = ((axes[0], "seconds", "time to learn (s)"),
              (axes[1], "m_step_cpu_seconds" if cpu else "m_step_seconds",
               "one more M-step alone (s, CPU time)" if cpu else "one more M-step alone (s)"))
    for ax, value, label in panels:
        for method in methods:
            groups = group([r for r in rows if r["method"] == method], ["length"], value)
            points = sorted((int(k[0]), *mean_sd(v)) for k, v in groups.items())
            if not points:
                continue
            slope, intercept, r2 = linear_fit([(p[0], p[1]) for p in points])
            name = MSTEP_LABELS.get(method, method)
            ax.errorbar([p[0] for p in points], [p[1] for p in points], yerr=[p[2] for p in points], marker="o",
                        ms=4, capsize=3, color=MSTEP_COLOURS.get(method),
                        label="%s (fit R^2 %.3f)" % (name, r2))
            xs = [points[0][0], points[-1][0]]
            ax.plot(xs, [intercept + slope * x for x in xs], linestyle=":", linewidth=1,
                    color=MSTEP_COLOURS.get(method))
            lines.append("%s, %s: %.4g s + %.4g s per step of length (R^2 %.3f); %.3g s at length %d"
                         % (name, label.split(" (")[0], intercept, slope, r2, points[-1][1], points[-1][0]))
        ax.set_xlabel("trajectory length (10 trajectories)")
        ax.set_ylabel(label)
        ax.set_ylim(bottom=0.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("R9 (Fig. 7.14): Hidden Data EM (Gibbs E-step) on random 25x4 MDPs, time by M-step "
                 "and trajectory length" + policy_note(rows))
    finish(fig, out, source, rows, ["method", "length"], extra=lines)


# ---------------------------------------------------------------------------------------------
# l2: the L2 weight and the restarts of Hidden Data EM

L2_LABELS = {"maxent-drop": "MaxEnt (hidden steps dropped)", "irl-star": "IRL* (no L2 term)",
             "hdem-exact": "Hidden Data EM exact", "hdem-gibbs": "Hidden Data EM Gibbs"}
L2_COLOURS = {"maxent-drop": "tab:red", "irl-star": "tab:blue", "hdem-exact": "tab:green", "hdem-gibbs": "tab:purple"}
RESTART_STYLES = ["-", "--", ":", "-."]


def l2_label(value):
    return "0" if value == 0 else "%g" % value


def plot_l2(rows, out, source):
    """l2: mean ILE against the L2 weight per expert, and how often a second seed agrees."""
    ok = [r for r in rows if r["status"] == "ok"]
    weights = sorted({number(r["l2"]) for r in ok if r["l2"] != "none"})
    positive = [w for w in weights if w > 0]
    zero_at = (min(positive) if positive else 1e-4) / 10.0
    ticks = [zero_at if w == 0 else w for w in weights]
    experts = [e for e in ("optimal", "soft") if any(r["expert"] == e for r in ok)]
    restarts = sorted({int(r["restarts"]) for r in ok if r["method"] == "hdem-exact"})
    fig, axes = plt.subplots(1, len(experts) + 1, figsize=(5.4 * (len(experts) + 1), 5.6))
    lines = []
    dropped = []

    def plural(n):
        return "%d restart%s" % (n, "s" if n > 1 else "")

    def series(expert, method, restart=None):
        subset = [r for r in ok if r["expert"] == expert and r["method"] == method and r["l2"] != "none"
                  and (restart is None or int(r["restarts"]) == restart)]
        groups = group(subset, ["l2"], "ile")
        return sorted((number(k[0]), *mean_sd(v)) for k, v in groups.items())

    def x_axis(ax):
        ax.set_xscale("log")
        ax.set_xticks(ticks)
        ax.set_xticklabels([l2_label(w) for w in weights], fontsize=7)
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xlabel("L2 weight (0 drawn at the left edge)")
        ax.grid(alpha=0.3, which="both")

    for ax, expert in zip(axes, experts):
        # Gibbs first, so that the exact E-step's line, which it mostly coincides with, stays visible.
        for method in ("maxent-drop", "hdem-gibbs", "hdem-exact"):
            for i, restart in enumerate(restarts if method == "hdem-exact" else [None]):
                points = series(expert, method, restart)
                if not points:
                    continue
                name = L2_LABELS[method] + ("" if restart is None else ", " + plural(restart))
                # A log axis cannot show a mean of 0 or the part of a bar below 0.
                dropped += ["%s %s at %s" % (expert, name, l2_label(p[0])) for p in points if not p[1] > 0]
                points = [p for p in points if p[1] > 0]
                se = [p[2] / math.sqrt(p[3]) for p in points]
                ax.errorbar([zero_at if p[0] == 0 else p[0] for p in points], [p[1] for p in points],
                            yerr=[[e if p[1] - e > 0 else 0.0 for p, e in zip(points, se)], se], marker="o",
                            ms=3.5 if method != "hdem-gibbs" else 6, capsize=2, color=L2_COLOURS[method],
                            linestyle=RESTART_STYLES[i % len(RESTART_STYLES)], linewidth=1.6 if i == 0 else 1.0,
                            alpha=1.0 if i == 0 else 0.75, fillstyle="full" if method != "hdem-gibbs" else "none",
                            label=name)
        star = [number(r["ile"]) for r in ok if r["expert"] == expert and r["method"] == "irl-star"]
        if star:
            m, sd, n = mean_sd(star)
            ax.axhline(m, color=L2_COLOURS["irl-star"], linestyle="-.", label=L2_LABELS["irl-star"])
            if n > 1:
                ax.axhspan(m - sd / math.sqrt(n), m + sd / math.sqrt(n), color=L2_COLOURS["irl-star"], alpha=0.1)
        x_axis(ax)
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(base=10, subs=(1.0, 2.0, 3.0, 5.0)))
        ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_ylabel("mean ILE (log scale; bars one standard error)")
        ax.set_title("%s expert" % expert, fontsize=10)
    # How often Hidden Data EM exact from a second seed learns a reward with the same optimal policy.
    ax = axes[-1]
    lowest = 1.0
    for j, expert in enumerate(experts):
        agreement = []
        for i, restart in enumerate(restarts):
            subset = [r for r in ok if r["expert"] == expert and r["method"] == "hdem-exact"
                      and int(r["restarts"]) == restart and r["second_seed_same_policy"] != ""]
            groups = group(subset, ["l2"], "second_seed_same_policy")
            points = sorted((number(k[0]), *mean_sd(v)) for k, v in groups.items())
            if not points:
                continue
            lowest = min([lowest] + [p[1] for p in points])
            ax.plot([zero_at if p[0] == 0 else p[0] for p in points], [p[1] for p in points], marker="os"[j % 2],
                    ms=4, color=["tab:green", "tab:orange"][j % 2], linestyle=RESTART_STYLES[i % len(RESTART_STYLES)],
                    label="%s expert, %s" % (expert, plural(restart)))
            agree = sum(int(number(r["second_seed_same_policy"])) for r in subset)
            agreement.append("%s %d of %d" % (plural(restart), agree, len(subset)))
        lines.append("%s expert, Hidden Data EM exact, runs (trials x L2 weights) where a second seed gives the same "
                     "policy: %s" % (expert, "; ".join(agreement)))
    x_axis(ax)
    ax.set_ylabel("share of trials")
    ax.set_ylim(min(0.8, lowest - 0.05), 1.01)
    ax.set_title("Hidden Data EM exact: a second seed learns\nthe same optimal policy", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    capped = defaultdict(int)
    for r in ok:
        if r["at_cap"] == "1":
            capped[(r["expert"], r["method"], r["restarts"], r["l2"])] += 1
    if capped:
        lines.append("trials with a weight at the optimiser's bound (expert, method, restarts, L2: trials): "
                     + ", ".join("%s %s %s %s: %d" % (k + (n,)) for k, n in sorted(capped.items())))
    if dropped:
        lines.append("mean ILE 0, not drawn on the log axis: " + ", ".join(dropped))
    fig.suptitle("l2: MaxEnt, IRL* and Hidden Data EM on random 6x4 MDPs with hidden states, by L2 weight")
    finish(fig, out, source, rows, ["expert", "method", "l2", "restarts"], extra=lines,
           legend=axes[0].get_legend_handles_labels())


# ---------------------------------------------------------------------------------------------
# R16-R18: the t-tests (SciPy's, as the sweeps' own in bench/experiments/statistics.cpp, which
# tests/reproduction holds to the same known values) and the two figures.


def welch_t_test(a, b):
    """Welch's two-sample t-test: (t, degrees of freedom, two-tailed p)."""
    ma, sa_, na = mean_sd(a)
    mb, sb_, nb = mean_sd(b)
    if na < 2 or nb < 2:
        return math.nan, math.nan, math.nan
    sa, sb = sa_ * sa_ / na, sb_ * sb_ / nb
    if sa + sb == 0.0:
        return (0.0, na + nb - 2, 1.0) if ma == mb else (math.copysign(math.inf, ma - mb), na + nb - 2, 0.0)
    nu = (sa + sb) ** 2 / (sa * sa / (na - 1) + sb * sb / (nb - 1))
    result = scipy.stats.ttest_ind(a, b, equal_var=False)
    return float(result.statistic), nu, float(result.pvalue)


def paired_t_test(a, b):
    d = [x - y for x, y in zip(a, b)]
    m, sd, n = mean_sd(d)
    if n < 2:
        return math.nan, math.nan, math.nan
    if sd == 0.0:
        return (0.0, n - 1, 1.0) if m == 0.0 else (math.copysign(math.inf, m), n - 1, 0.0)
    result = scipy.stats.ttest_rel(a, b)
    return float(result.statistic), n - 1, float(result.pvalue)


def format_p(p):
    if math.isnan(p):
        return "n/a"
    return "%.2g" % p if p >= 1e-300 else "< 1e-300"


R16_FEATURES = ["left_wheel", "right_wheel", "navigation", "floor"]
R16_LABELS = {"left_wheel": "left wheel", "right_wheel": "right wheel", "navigation": "navigation",
              "floor": "floor slip"}


def plot_patrol_wheels(rows, out, source):
    """R16, R17: learned feature probabilities of I and J, damaged and intact (Figs. 7.17b, c)."""
    ok = [r for r in rows if r["status"] == "ok"]
    conditions = [c for c in ("damaged", "intact") if any(r["condition"] == c for r in ok)]
    if not conditions:
        raise BadInput("no finished trial has status ok")
    fig, axes = plt.subplots(1, len(conditions), figsize=(5.2 * len(conditions), 4.4), squeeze=False)
    lines = []
    for ax, condition in zip(axes[0], conditions):
        sub = [r for r in ok if r["condition"] == condition]
        for k, (who, colour) in enumerate((("i", "tab:blue"), ("j", "tab:red"))):
            stats = [mean_sd([number(r["%s_%s" % (who, f)]) for r in sub]) for f in R16_FEATURES]
            xs = [i + (k - 0.5) * 0.38 for i in range(len(R16_FEATURES))]
            ax.bar(xs, [m for m, _, _ in stats], width=0.36, yerr=[sd for _, sd, _ in stats], capsize=3,
                   color=colour, alpha=0.8, label="patroller %s" % who.upper())
        ax.set_xticks(range(len(R16_FEATURES)))
        ax.set_xticklabels([R16_LABELS[f] for f in R16_FEATURES], fontsize=8)
        ax.set_ylim(0.5, 1.04)
        ax.set_ylabel("learned success probability (mean, bar = 1 sd)")
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8, loc="lower right")
        left = [number(r["j_left_wheel"]) for r in sub]
        right = [number(r["j_right_wheel"]) for r in sub]
        t, nu, p = welch_t_test(left, right)
        _, _, p_paired = paired_t_test(left, right)
        ax.set_title("%s: J's left wheel %s (%d runs)\nJ left vs right: Welch t = %.2f, df = %.0f, p = %s"
                     % (condition, "damaged" if condition == "damaged" else "sound", len(sub), t, nu,
                        format_p(p)), fontsize=8)
        ti, nui, pi = welch_t_test([number(r["i_left_wheel"]) for r in sub], [number(r["i_right_wheel"]) for r in sub])
        stop = {who: sum(1 for r in sub if r["%s_error_model" % who] == "stop") for who in ("i", "j")}
        lines.append("%s: J left %.3f vs right %.3f, Welch p = %s, paired p = %s; I left vs right Welch p = %s; "
                     "error model Stop chosen for I in %d/%d runs, for J in %d/%d (R17)"
                     % (condition, mean_sd(left)[0], mean_sd(right)[0], format_p(p), format_p(p_paired),
                        format_p(pi), stop["i"], len(sub), stop["j"], len(sub)))
    fig.suptitle("R16 (Figs. 7.17b, c): transition-feature probabilities learned under occlusion (exact program)")
    finish(fig, out, source, rows, ["condition"], extra=lines)


def quartiles(values):
    v = sorted(x for x in values if not math.isnan(x))
    if not v:
        return math.nan, math.nan, math.nan

    def at(q):
        position = q * (len(v) - 1)
        low = int(math.floor(position))
        high = min(low + 1, len(v) - 1)
        return v[low] + (v[high] - v[low]) * (position - low)
    return at(0.25), at(0.5), at(0.75)


def plot_solver_agreement(rows, out, source):
    """R18: time to solve against constraints, log-log (Fig. 7.19), and the agreement."""
    ok = [r for r in rows if r["status"] == "ok"]
    programs = sorted({int(r["constraints_nominal"]) for r in ok})
    if not programs:
        raise BadInput("no finished trial has status ok")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    ax = axes[0]
    lines = []
    for column, label, colour in (("exact_seconds", "exact", "tab:red"), ("bernstein_seconds", "Bernstein (degree 4)",
                                                                          "tab:blue")):
        stats = [mean_sd([number(r[column]) for r in ok if int(r["constraints_nominal"]) == n]) for n in programs]
        lower = [sd if m - sd > 0 else 0.0 for m, sd, _ in stats]
        ax.errorbar(programs, [m for m, _, _ in stats], yerr=[lower, [sd for _, sd, _ in stats]], marker="o", ms=4,
                    capsize=3, color=colour, label=label)
        lines.append("%s: mean solve time %s s" % (label, " / ".join("%.2g" % m for m, _, _ in stats)))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("constraints (log scale)")
    ax.set_ylabel("time to solve, s (log scale)")
    ax.set_title("time to solve, mean; bars one standard deviation", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax = axes[1]
    data = [[number(r["mean_abs_difference"]) for r in ok if int(r["constraints_nominal"]) == n] for n in programs]
    ax.boxplot(data, labels=[str(n) for n in programs], whis=(5, 95), showfliers=False)
    ax.axhline(0.047, color="0.5", ls="--", lw=1)
    ax.text(0.55, 0.047, " dissertation median 0.047", fontsize=7, color="0.4", va="bottom")
    ax.set_xlabel("constraints")
    ax.set_ylabel("mean |exact - Bernstein| over the features")
    ax.set_title("agreement per trial: box quartiles, whiskers 5-95 %", fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    everything = [x for d in data for x in d]
    q = quartiles(everything)
    lines.append("mean abs difference, all %d trials: median %.3g, quartiles %.3g and %.3g; per program %s"
                 % (len(everything), q[1], q[0], q[2],
                    "; ".join("%d: %.3g (%.3g-%.3g)" % (n, quartiles(d)[1], quartiles(d)[0], quartiles(d)[2])
                              for n, d in zip(programs, data))))
    for column, label in (("exact_truth_error", "exact"), ("bernstein_truth_error", "Bernstein")):
        lines.append("mean abs error against the true probabilities, %s: %s" % (
            label, " / ".join("%.3g" % mean_sd([number(r[column]) for r in ok if int(r["constraints_nominal"]) == n])[0]
                              for n in programs)))
    fig.suptitle("R18 (Fig. 7.19): exact against Bernstein feature programs on the patrol map")
    finish(fig, out, source, rows, ["constraints_nominal"], extra=lines)


# ---------------------------------------------------------------------------------------------
# R10-R12: interacting patrollers on the patrol map (mIRL*, mIRL*+ne, mIRL*+Int).

R10_METHODS = (("mirl_star_lba", "mIRL*", "tab:red"), ("mirl_star_ne_lba", "mIRL*+ne", "tab:green"),
               ("mirl_star_int_lba", "mIRL*+Int", "tab:blue"))


def ok_rows(rows):
    ok = [r for r in rows if r["status"] == "ok"]
    if not ok:
        raise BadInput("no finished trial has status ok")
    return ok


def identified_note(rows):
    """How many of the (ok) trials have mIRL*+Int's omega largest at the equilibrium that was played."""
    found = sum(1 for r in rows if r["identified"] == "1")
    unanswered = sum(1 for r in rows if r["identified"] == "")
    return "identified %d of %d (%.0f %%)%s" % (found, len(rows), 100.0 * found / len(rows),
                                               ", %d without an equilibrium" % unanswered if unanswered else "")


def distinct(rows, column):
    """The values of a column over the rows, as 'a' or 'a-b'."""
    values = sorted({number(r[column]) for r in rows if not math.isnan(number(r[column]))})
    if not values:
        return "?"
    return "%g" % values[0] if len(values) == 1 else "%g-%g" % (values[0], values[-1])


def plot_interacting_lba(rows, out, source):
    """R10: LBA of the three learners against the observability (Fig. 7.4)."""
    ok = ok_rows(rows)
    levels = sorted({number(r["observability"]) for r in ok})
    fig, ax = plt.subplots(figsize=(11, 5.4))
    for i, (column, label, colour) in enumerate(R10_METHODS):
        groups = group(rows, ["observability"], column)
        points = sorted((number(k[0]), *mean_sd(v)) for k, v in groups.items())
        points = [p for p in points if p[3] > 0]
        # Shifted a little sideways, so that the three methods' bars do not hide each other.
        ax.errorbar([p[0] + (i - 1) * 0.008 for p in points], [p[1] for p in points], yerr=[p[2] for p in points],
                    marker="o", ms=4, capsize=3, color=colour, label=label)
    ax.set_xticks(levels)
    ax.set_xticklabels(["%g" % x for x in levels])
    ax.set_xlabel("observability")
    ax.set_ylabel("LBA (mean; bars one standard deviation)")
    low, high = ax.get_ylim()
    ax.set_ylim(max(low, -0.05), min(high, 1.05))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    lines = []
    for level in levels:
        sub = [r for r in ok if number(r["observability"]) == level]
        means = ", ".join("%s %.3f" % (label, mean_sd([number(r[column]) for r in sub])[0])
                          for column, label, _ in R10_METHODS)
        pairs = [(number(r["mirl_star_int_lba"]), number(r["mirl_star_lba"])) for r in sub]
        pairs = [p for p in pairs if not (math.isnan(p[0]) or math.isnan(p[1]))]
        t, nu, p = paired_t_test([a for a, _ in pairs], [b for _, b in pairs])
        test = ("paired t = %.2f, df %d, p = %s" % (t, nu, format_p(p)) if not math.isnan(p)
                else "no paired t-test (%d pair%s)" % (len(pairs), "" if len(pairs) == 1 else "s"))
        lines.append("observability %g (%d trials, %s cells visible, %.1f of %.1f interacting steps seen): "
                     "mean LBA %s; mIRL*+Int - mIRL* %+.3f, %s; %s"
                     % (level, len(sub), distinct(sub, "visible_cells"),
                        mean_sd([number(r["observed_interacting"]) for r in sub])[0],
                        mean_sd([number(r["interacting_steps"]) for r in sub])[0], means,
                        mean_sd([a - b for a, b in pairs])[0], test, identified_note(sub)))
    ax.set_title("paired t-test: mIRL*+Int against mIRL* over the same trials (two-tailed)", fontsize=8)
    fig.suptitle("R10 (Fig. 7.4): LBA of mIRL*, mIRL*+ne and mIRL*+Int by observability, two interacting "
                 "patrollers on the patrol map")
    finish(fig, out, source, rows, ["observability"], extra=lines, echo=True)


def entropy_columns(columns):
    """The entropy_K columns of an R11 file in iteration order, as (K, column)."""
    found = []
    for column in columns:
        match = re.fullmatch(r"entropy_(\d+)", column)
        if match:
            found.append((int(match.group(1)), column))
    return sorted(found)


def entropy_series(rows, columns):
    """Mean, standard deviation and count of the entropy at each iteration, over the runs that
    reached it (an empty cell: the run had stopped): [(K, mean, sd, n)]."""
    series = []
    for k, column in columns:
        m, sd, n = mean_sd([number(r[column]) for r in rows])
        if n:
            series.append((k, m, sd, n))
    return series


def plot_omega_entropy(rows, out, source):
    """R11: entropy of mIRL*+Int's omega after each Nelder-Mead iteration, by observability (Fig. 7.8)."""
    ok = ok_rows(rows)
    columns = entropy_columns(rows[0].keys())
    if not columns:
        raise BadInput("no entropy_K columns")
    levels = sorted({number(r["observability"]) for r in ok})
    colours = plt.get_cmap("viridis")
    fig, ax = plt.subplots(figsize=(11, 5.4))
    lines = []
    for i, level in enumerate(levels):
        sub = [r for r in ok if number(r["observability"]) == level]
        series = entropy_series(sub, columns)
        if not series:
            continue
        colour = colours(0.9 * i / max(len(levels) - 1, 1))
        xs = [p[0] for p in series]
        ax.plot(xs, [p[1] for p in series], color=colour, linewidth=1.5, label="observability %g" % level)
        ax.fill_between(xs, [p[1] - p[2] for p in series], [p[1] + p[2] for p in series], color=colour,
                        alpha=0.15, linewidth=0)
        last = []
        for r in sub:
            values = [number(r[c]) for _, c in columns]
            values = [v for v in values if not math.isnan(v)]
            if values:
                last.append(values[-1])
        stopped = sum(1 for r in sub if r[columns[-1][1]] == "")
        lines.append("observability %g (%d trials): mean entropy %.3f after iteration %d, %.3f (sd %.3f) at "
                     "each run's end; iterations %s, %d run%s stopped before %d; %s"
                     % (level, len(sub), series[0][1], series[0][0], mean_sd(last)[0], mean_sd(last)[1],
                        distinct(sub, "iterations"), stopped, "" if stopped == 1 else "s", columns[-1][0],
                        identified_note(sub)))
    ln5 = math.log(5.0)
    ax.axhline(ln5, color="0.4", linestyle="--", linewidth=1, label="ln 5 (uniform over 5 equilibria)")
    ax.set_xlim(columns[0][0], columns[-1][0])
    ax.set_ylim(0.0, max(1.12 * ln5, ax.get_ylim()[1]))
    ax.set_xlabel("Nelder-Mead iteration")
    ax.set_ylabel("entropy of omega, nats (mean; band one sd)")
    ax.set_title("each iteration's mean is over the runs still going at it", fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle("R11 (Fig. 7.8): entropy of mIRL*+Int's omega after each Nelder-Mead iteration, two interacting "
                 "patrollers")
    finish(fig, out, source, rows, ["observability"], extra=lines, echo=True)


def plot_agents_time(rows, out, source):
    """R12: mIRL*+Int's time to learn against the number of patrollers, with the game's equilibria (Fig. 7.9)."""
    ok = ok_rows(rows)
    groups = group(rows, ["agents"], "seconds")
    points = sorted((int(k[0]), *mean_sd(v)) for k, v in groups.items())
    agents = [p[0] for p in points]
    fig, ax = plt.subplots(figsize=(10, 4.8))
    ax.errorbar(agents, [p[1] for p in points], yerr=[p[2] for p in points], marker="o", ms=5, capsize=3,
                color="tab:blue", label="time to learn (left axis)")
    ax.set_xticks(agents)
    ax.set_xticklabels(["%d\n(%s equilibria)" % (a, distinct([r for r in ok if int(r["agents"]) == a], "equilibria"))
                        for a in agents])
    ax.set_xlabel("patrollers (agents)")
    ax.set_ylabel("time to learn, s (mean; bars one sd)")
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    twin = ax.twinx()
    equilibria = [mean_sd([number(r["equilibria"]) for r in ok if int(r["agents"]) == a])[0] for a in agents]
    twin.plot(agents, equilibria, marker="s", ms=5, linestyle="--", color="0.45",
              label="pure equilibria of the game (right axis)")
    twin.set_ylabel("pure equilibria of the game")
    twin.set_ylim(0.0, 1.25 * max([e for e in equilibria if not math.isnan(e)] + [1.0]))
    handles, labels = ax.get_legend_handles_labels()
    twin_handles, twin_labels = twin.get_legend_handles_labels()
    ax.legend(handles + twin_handles, labels + twin_labels, fontsize=8, loc="upper left")
    lines = []
    for a, (_, m, sd, _) in zip(agents, points):
        sub = [r for r in ok if int(r["agents"]) == a]
        lines.append("%d agents (%d trials): %.3g s (sd %.2g), %s equilibria, Nelder-Mead iterations %.1f, evaluations "
                     "%.1f, LBA %.3f; %s"
                     % (a, len(sub), m, sd, distinct(sub, "equilibria"),
                        mean_sd([number(r["iterations"]) for r in sub])[0],
                        mean_sd([number(r["evaluations"]) for r in sub])[0],
                        mean_sd([number(r["lba"]) for r in sub])[0], identified_note(sub)))
    lines.append("times are wall-clock: run the sweep with --threads 1 --learner-threads 2 on an idle machine")
    ax.set_title("mIRL*+Int at observability 0.48", fontsize=8)
    fig.suptitle("R12 (Fig. 7.9): mIRL*+Int's solve time on the patrol map by the number of patrollers")
    finish(fig, out, source, rows, ["agents"], extra=lines, echo=True)


def finish(fig, out, source, rows, key_columns, extra=None, legend=None, echo=False):
    """Adds the notes (and a figure-wide legend, if given) under the axes and writes the PNG; with
    echo, prints the notes too."""
    lines = ["source: %s; %s" % (os.path.basename(source), trials_note(rows, key_columns)),
             "settings: " + config_of(rows), failure_note(rows, key_columns)] + (extra or [])
    if echo:
        print("\n".join(l for l in lines if l))
    lines = [w for l in lines if l for w in textwrap.wrap(l, 180)]
    fig.text(0.01, 0.01, "\n".join(lines), fontsize=7, color="0.3", ha="left", va="bottom")
    bottom = 0.03 + 0.028 * len(lines)
    if legend is not None:
        handles, labels = legend
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=7, frameon=False,
                   bbox_to_anchor=(0.5, bottom))
        bottom += 0.035 * ((len(labels) + 2) // 3) + 0.01
    fig.tight_layout(rect=(0, bottom, 1, 0.95))
    directory = os.path.dirname(out)
    if directory:
        os.makedirs(directory, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("csv", help="a results file written by irl_experiment")
    parser.add_argument("--out", help="the PNG to write (default: the CSV's name with .png)")
    parser.add_argument("--experiment",
                        choices=["r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9", "r10", "r11", "r12", "r16",
                                 "r18", "l2"],
                        help="which figure to draw (default: recognised from the columns)")
    args = parser.parse_args(argv)
    out = args.out or os.path.splitext(args.csv)[0] + ".png"
    try:
        columns, rows = read_rows(args.csv)
        if not rows:
            raise BadInput("%s has no finished trials" % args.csv)
        if "status" not in columns:
            raise BadInput("%s has no status column" % args.csv)
        experiment = args.experiment or detect(columns, rows)
        if experiment in ("r1", "r2"):
            plot_random_mdp(rows, experiment, out, args.csv)
        elif experiment in ("r3", "r4", "r5"):
            plot_fugitive(rows, experiment, out, args.csv)
        elif experiment == "r6":
            plot_e_step(rows, out, args.csv)
        elif experiment == "r8":
            plot_m_step_error(rows, out, args.csv)
        elif experiment == "r9":
            plot_m_step_time(rows, out, args.csv)
        elif experiment == "r10":
            plot_interacting_lba(rows, out, args.csv)
        elif experiment == "r11":
            plot_omega_entropy(rows, out, args.csv)
        elif experiment == "r12":
            plot_agents_time(rows, out, args.csv)
        elif experiment == "r16":
            plot_patrol_wheels(rows, out, args.csv)
        elif experiment == "r18":
            plot_solver_agreement(rows, out, args.csv)
        elif experiment == "l2":
            plot_l2(rows, out, args.csv)
        else:
            plot_ball_sorting(rows, out, args.csv)
    except (BadInput, KeyError) as e:
        print("plot_experiment: %s" % (e if isinstance(e, BadInput) else "missing column %s" % e), file=sys.stderr)
        return 2
    print("plot_experiment: wrote %s (%s, %d rows)" % (out, experiment, len(rows)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
