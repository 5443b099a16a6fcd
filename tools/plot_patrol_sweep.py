#!/usr/bin/env python3
"""Draws the success rates of a patrol sweep (bench/experiments/patrol_sweep.sh) from its summary.csv.

    /usr/bin/python3 tools/plot_patrol_sweep.py OUT_DIR/summary.csv --out docs/gallery/r10_success.png \
        --title "R10 (Fig. 7.5): ..."

One panel per observability. With several observation times each method is a line of its success
rate (goal reached undetected before the time limit) against the observation time, with its 95 %
Wilson interval as error bars, as Fig. 7.5 draws it; with one observation time the methods are
bars. Below it, the share of attempts that timed out (no safe start found before the limit) and
the mean LBA of the predicted patrollers.

Needs python3 and matplotlib (Debian: python3-matplotlib).
"""

import argparse
import csv
import os
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = ["method", "observe_seconds", "observability", "attempts", "goal_reached", "detected", "timed_out",
           "success_rate", "ci_low", "ci_high", "mean_lba", "mean_learning_seconds"]


class BadInput(Exception):
    pass


def read(path):
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                raise BadInput("%s: not a patrol_sweep.sh summary (missing %s)" % (path, ", ".join(missing)))
            rows = list(reader)
    except OSError as e:
        raise BadInput("cannot read %s: %s" % (path, e.strerror))
    if not rows:
        raise BadInput("%s has no rows" % path)
    for line, r in enumerate(rows, start=2):
        try:
            for c in ("observe_seconds", "observability", "success_rate", "ci_low", "ci_high"):
                r[c] = float(r[c])
            for c in ("attempts", "goal_reached", "detected", "timed_out"):
                r[c] = int(r[c])
            r["mean_lba"] = float(r["mean_lba"]) if r["mean_lba"] else float("nan")
        except ValueError:
            raise BadInput("%s:%d: a number is not a number" % (path, line))
    return rows


def flag_pairs(text):
    """The extra flags of a sweep as (name, value) pairs, a flag without a value paired with ''."""
    words = (text or "").split()
    pairs = []
    for k, w in enumerate(words):
        if w.startswith("--"):
            value = words[k + 1] if k + 1 < len(words) and not words[k + 1].startswith("--") else ""
            pairs.append((w, value))
    return pairs


def label_by_flags(rows):
    """Appends to each row's method the flags in which that method's rows differ, so that the
    same method from two sweeps (say --damaged-wheel 0.5 and 0.98) draws as two; a flag a row
    does not give is labelled as the default."""
    sets = [dict(flag_pairs(r.get("flags"))) for r in rows]
    labels = []
    for r, s in zip(rows, sets):
        mine = [t for q, t in zip(rows, sets) if q["method"] == r["method"]]
        names = sorted({n for t in mine for n in t})
        differing = [n for n in names if len({t.get(n) for t in mine}) > 1]
        extra = ", ".join(("%s %s" % (n[2:], s[n])).strip() if n in s else n[2:] + " default" for n in differing)
        labels.append("%s (%s)" % (r["method"], extra) if extra else r["method"])
    for r, label in zip(rows, labels):
        r["method"] = label


def ordered(values):
    seen = []
    for v in values:
        if v not in seen:
            seen.append(v)
    return seen


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("summary", nargs="+",
                        help="the summary CSVs patrol_sweep.sh writes; several are drawn together, each method "
                             "labelled by the extra flags in which the sweeps differ")
    parser.add_argument("--out", help="the PNG to write (default: beside the summary)")
    parser.add_argument("--title", default="patrol sweep: success rate by method", help="the figure's title")
    parser.add_argument("--note", action="append", default=[], help="a line of settings to print under the axes")
    args = parser.parse_args(argv)
    out = args.out or os.path.join(os.path.dirname(args.summary[0]) or ".", "success.png")
    try:
        rows = [r for path in args.summary for r in read(path)]
        label_by_flags(rows)
    except BadInput as e:
        print("plot_patrol_sweep: %s" % e, file=sys.stderr)
        return 2
    methods = ordered(r["method"] for r in rows)
    levels = sorted(set(r["observability"] for r in rows))
    observes = sorted(set(r["observe_seconds"] for r in rows))
    lines_mode = len(observes) > 1
    panels = [("success_rate", "success rate\n(bars: 95 % Wilson interval)"),
              ("timed_out_share", "timed out\n(no safe start found)"), ("mean_lba", "mean LBA")]
    # Bars need room: a panel widens past 4.2 inches with more than 13 methods.
    width = 4.2 if lines_mode else max(4.2, 0.32 * len(methods))
    fig, axes = plt.subplots(len(panels), len(levels), figsize=(width * len(levels) + 1.6, 9.0), squeeze=False,
                             sharey="row", sharex="col")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for r in rows:
        r["timed_out_share"] = r["timed_out"] / r["attempts"] if r["attempts"] else float("nan")
    for column, level in enumerate(levels):
        for row, (value, label) in enumerate(panels):
            ax = axes[row][column]
            for k, method in enumerate(methods):
                points = sorted((r for r in rows if r["method"] == method and r["observability"] == level),
                                key=lambda r: r["observe_seconds"])
                if not points:
                    continue
                colour = colours[k % len(colours)]
                y = [p[value] for p in points]
                err = None
                if value == "success_rate":
                    err = [[p["success_rate"] - p["ci_low"] for p in points],
                           [p["ci_high"] - p["success_rate"] for p in points]]
                if lines_mode:
                    x = [p["observe_seconds"] + (k - (len(methods) - 1) / 2.0) * 3.0 for p in points]
                    ax.errorbar(x, y, yerr=err, marker="o", ms=4, capsize=3, color=colour, label=method)
                else:
                    ax.bar([k], y, yerr=err, capsize=3, color=colour, label=method)
            if row == 0:
                ax.set_title("observability %g" % level, fontsize=9)
            if column == 0:
                ax.set_ylabel(label, fontsize=8)
            ax.set_ylim((0.5, 1.02) if value == "mean_lba" else (0.0, 1.0))
            ax.grid(alpha=0.3)
            if row == len(panels) - 1:
                if lines_mode:
                    ax.set_xlabel("observation, s")
                    ax.set_xticks(observes)
                else:
                    ax.set_xticks(range(len(methods)))
                    ax.set_xticklabels(methods, rotation=40, ha="right", fontsize=8)
    if lines_mode:
        handles, labels = axes[0][0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="upper right", fontsize=8)
    attempts = sorted(set(r["attempts"] for r in rows))
    fig.suptitle(args.title, fontsize=10)
    flags = sorted(set(r.get("flags") or "" for r in rows))
    lines = ["source: %s; attempts per point: %s; random learns nothing, so it has no LBA"
             % (", ".join(os.path.basename(p) for p in args.summary), "/".join(str(a) for a in attempts)),
             "irl patrol flags: " + " | ".join(f or "(none)" for f in flags)] + args.note
    wrapped = [w for line in lines for w in textwrap.wrap(line, 180)]
    fig.text(0.01, 0.005, "\n".join(wrapped), fontsize=7, color="0.3", ha="left", va="bottom")
    bottom = (0.05 + 0.14 * len(wrapped)) / fig.get_size_inches()[1]
    fig.tight_layout(rect=(0, bottom, 0.86 if lines_mode else 1.0, 0.95))
    directory = os.path.dirname(out)
    if directory:
        os.makedirs(directory, exist_ok=True)
    fig.savefig(out, dpi=100)
    print("plot_patrol_sweep: wrote %s (%d methods, %d observabilities, %d observation times)"
          % (out, len(methods), len(levels), len(observes)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
