#!/usr/bin/python3
"""The plot script's t-tests (SciPy) hold to the values the sweeps' own (bench/experiments/
statistics.cpp) are held to in reproduction_test.cpp, R16StudentT.TailMatchesKnownValues; and it
recognises the R10-R12 files and averages R11's entropy over the runs still going."""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
import plot_experiment as plot  # noqa: E402


def near(a, b, tolerance, what):
    if not abs(a - b) <= tolerance:
        sys.exit(f"{what}: {a!r}, expected {b!r} within {tolerance}")


t, nu, p = plot.welch_t_test([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
near(p, 1.0, 1e-12, "Welch p of equal samples")
# By hand: means 2 and 5, variances 1 and 4, n 3 and 3: t = -3 / sqrt(5/3), df = 2.94.
t, nu, p = plot.welch_t_test([1.0, 2.0, 3.0], [3.0, 5.0, 7.0])
near(t, -3.0 / math.sqrt(5.0 / 3.0), 1e-12, "Welch t")
near(nu, (25.0 / 9.0) / ((1.0 / 9.0 + 16.0 / 9.0) / 2.0), 1e-12, "Welch degrees of freedom")
# The p that reproduction_test.cpp holds the C++ continued fraction to, for that t and nu.
near(p, 0.10447888668, 1e-9, "Welch p")
# Paired: differences 1, 2, 3 -> mean 2, sd 1, t = 2 sqrt(3), df 2.
t, nu, p = plot.paired_t_test([2.0, 4.0, 6.0], [1.0, 2.0, 3.0])
near(t, 2.0 * math.sqrt(3.0), 1e-12, "paired t")
near(nu, 2.0, 0.0, "paired degrees of freedom")
near(p, 1.0 - 2.0 * math.sqrt(3.0) / math.sqrt(2.0 + 12.0), 1e-12, "paired p (2 df: 1 - t / sqrt(2 + t^2))")
# One pair is no test: p is nan, and printed as such.
if not math.isnan(plot.paired_t_test([1.0], [2.0])[2]):
    sys.exit("paired p of one pair: %r, expected nan" % plot.paired_t_test([1.0], [2.0])[2])
if plot.format_p(math.nan) != "n/a":
    sys.exit("format_p(nan): %r, expected 'n/a'" % plot.format_p(math.nan))

# The R10-R12 files (irl_experiment r10, r11, r12) by their columns.
R10 = ["observability", "trial", "seed", "status", "visible_cells", "interacting_steps", "observed_interacting",
       "mirl_star_lba", "mirl_star_ne_lba", "mirl_star_int_lba", "identified", "omega_true", "mirl_star_seconds",
       "mirl_star_ne_seconds", "mirl_star_int_seconds", "config"]
R11 = ["observability", "trial", "seed", "status", "visible_cells", "identified", "iterations"] + \
      ["entropy_%d" % k for k in (1, 2, 3, 10)] + ["config"]
R12 = ["agents", "trial", "seed", "status", "equilibria", "seconds", "iterations", "evaluations", "lba", "identified",
       "config"]
for columns, expected in ((R10, "r10"), (R11, "r11"), (R12, "r12")):
    if plot.detect(columns, []) != expected:
        sys.exit("%s file recognised as %s" % (expected, plot.detect(columns, [])))
# R11: iterations in numeric order (10 after 3), and an empty cell (the run had stopped) left out.
columns = plot.entropy_columns(R11)
if [k for k, _ in columns] != [1, 2, 3, 10]:
    sys.exit("entropy columns %r" % columns)
runs = [{"entropy_1": "0.1", "entropy_2": "0.3", "entropy_3": "0.5", "entropy_10": "0.7"},
        {"entropy_1": "0.3", "entropy_2": "0.5", "entropy_3": "", "entropy_10": ""}]
series = plot.entropy_series(runs, columns)
near(series[1][1], 0.4, 1e-12, "mean entropy at iteration 2")
near(series[2][1], 0.5, 1e-12, "mean entropy at iteration 3, one run still going")
near(series[2][3], 1, 0, "runs at iteration 3")
print("plot_experiment t-tests and R10-R12 files: ok")
