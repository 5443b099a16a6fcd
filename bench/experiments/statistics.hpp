#pragma once
/// \file
/// The sweeps' statistics, in one place: Welch's and the paired t-test and the Student-t tail
/// they rest on. R16's wheel comparison reports them and tests/reproduction holds them to known
/// values; tools/plot_experiment.py computes the same tests with SciPy.

#include <vector>

namespace irl::experiments {

/// A two-tailed t-test of equal means.
struct TTestResult {
  double t = 0.0;
  double degrees_of_freedom = 0.0;
  double p = 1.0;  ///< two-tailed
};

/// Welch's unequal-variance two-sample t-test (Welch-Satterthwaite degrees of freedom). Needs
/// two samples of at least two values each; p = 1 and t = 0 when both variances are 0 and the
/// means agree (p = 0 when they differ).
[[nodiscard]] TTestResult WelchTTest(const std::vector<double>& a, const std::vector<double>& b);
/// The paired t-test on a[k] - b[k] (equal sizes, at least two pairs).
[[nodiscard]] TTestResult PairedTTest(const std::vector<double>& a, const std::vector<double>& b);
/// The Student-t distribution's two-tailed tail Pr(|T| >= |t|) with `nu` degrees of freedom,
/// I_{nu / (nu + t^2)}(nu / 2, 1 / 2) through the regularised incomplete beta function
/// evaluated by its continued fraction.
[[nodiscard]] double StudentTTwoTailed(double t, double nu);

}  // namespace irl::experiments
