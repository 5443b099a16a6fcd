#!/usr/bin/python3
"""The plot script's t-tests (SciPy) hold to the values the sweeps' own (bench/experiments/
statistics.cpp) are held to in reproduction_test.cpp, R16StudentT.TailMatchesKnownValues."""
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
print("plot_experiment t-tests: ok")
