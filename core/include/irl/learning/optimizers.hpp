#pragma once
/// \file
/// Fixed-dimension minimisers used by the learners, each allocation-free over caller spans.
///
/// An objective is any callable `Status(std::span<const double> x, double* value,
/// std::span<double> gradient)`; gradient-free methods pass an empty gradient span.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/status.hpp"

namespace irl {

/// How a minimisation went.
struct OptimizerSummary {
  int iterations = 0;
  int evaluations = 0;
  /// Objective at the returned point. NaN if no point was evaluated (AEG given a deadline that
  /// had already passed: then evaluations is 0 and the returned point is the start).
  double best_value = 0.0;
  double gradient_norm = 0.0;    ///< max-norm of the gradient at the returned point (gradient methods; NaN as above)
  Termination termination = Termination::kIterationLimit;
  /// State-distribution push-forwards (one O(S A K) step of Eq. 6.15's recursion) that the
  /// stochastic M-steps made; 0 for the other optimisers.
  std::int64_t visitation_steps = 0;
  /// Soft Bellman sweeps over all states (one O(S A K) backup each, with S A exponentials) that
  /// the stochastic M-steps made to recompute their policy: the horizon per refresh for a
  /// time-indexed policy, soft value iteration's sweeps for a stationary one; 0 for the others.
  std::int64_t policy_sweeps = 0;
};

/// Adaptive exponentiated gradient descent with path-length bounds (Steinhardt and Liang; Eq.
/// 2.23 of the dissertation), made signed by the usual split x = w+ - w- with w+- = exp(beta+-):
///   w_t = exp(beta_t - nu g_{t-1}),  beta_{t+1} = beta_t - nu g_t - nu^2 (g_t - g_{t-1})^2.
struct AegOptions {
  /// Starting rate nu; halved (and the iterate reset to the best point) whenever a step makes
  /// the objective worse, so a rate that is too large for the problem corrects itself.
  double learning_rate = 2.0;
  int max_iterations = 1000;
  /// Stop when the max-norm of the gradient is at most this (for the MaxEnt learners: the
  /// largest per-step mismatch between expected and empirical feature counts).
  double gradient_tolerance = 1e-4;
  /// Bound on |x_i|: each of w+ and w- is capped at 1 + max_magnitude. MaxEnt weights of a
  /// deterministic expert grow without bound, and the cap keeps exp(beta) finite.
  double max_magnitude = 1e4;
  /// Also stop when the best objective value has improved by less than
  /// value_tolerance * (1 + |best|) over the last `stall_iterations` iterations (0 disables).
  /// A deterministic expert's MaxEnt dual only approaches its infimum as the weights grow, so
  /// without this rule the solve would always run to max_iterations.
  double value_tolerance = 1e-9;
  int stall_iterations = 25;
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (learning_rate > 0.0 && max_iterations >= 1 && gradient_tolerance >= 0.0 && max_magnitude > 0.0 &&
            value_tolerance >= 0.0 && stall_iterations >= 0)
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

struct AegWorkspace {
  std::span<double> gradient{};
  std::span<double> previous_gradient{};
  std::span<double> beta_plus{};
  std::span<double> beta_minus{};
  std::span<double> point{};
  std::span<double> best{};

  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t dimension) {
    return 6 * ArenaBytes<double>(static_cast<std::size_t>(dimension > 0 ? dimension : 1));
  }
  [[nodiscard]] Status Create(Arena& arena, std::int32_t dimension) {
    const auto n = static_cast<std::size_t>(dimension);
    gradient = arena.Allocate<double>(n);
    previous_gradient = arena.Allocate<double>(n);
    beta_plus = arena.Allocate<double>(n);
    beta_minus = arena.Allocate<double>(n);
    point = arena.Allocate<double>(n);
    best = arena.Allocate<double>(n);
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

/// Minimises `objective` from the starting point in `x`; on return `x` holds the evaluated point
/// of lowest objective value. The gradient should be scaled so that its components are of order
/// one (the learners divide by the horizon). O(max_iterations) objective evaluations.
/// Fails with kInvalidOptions, kCapacityExceeded (workspace), or the objective's own status.
template <class Objective>
[[nodiscard]] Status MinimizeAeg(Objective&& objective, const AegOptions& options,
                                 AegWorkspace& workspace, std::span<double> x,
                                 OptimizerSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const std::size_t n = x.size();
  if (workspace.gradient.size() < n || workspace.best.size() < n) return Status::kCapacityExceeded;
  OptimizerSummary local;
  OptimizerSummary& sum = summary != nullptr ? *summary : local;
  sum = OptimizerSummary{};
  const std::span<double> g = workspace.gradient.first(n);
  const std::span<double> g_prev = workspace.previous_gradient.first(n);
  const std::span<double> bp = workspace.beta_plus.first(n);
  const std::span<double> bm = workspace.beta_minus.first(n);
  const std::span<double> point = workspace.point.first(n);
  const std::span<double> best = workspace.best.first(n);
  for (std::size_t i = 0; i < n; ++i) {
    // exp(bp) - exp(bm) = x with both weights at least 1.
    bp[i] = Log(1.0 + (x[i] > 0.0 ? x[i] : 0.0));
    bm[i] = Log(1.0 + (x[i] < 0.0 ? -x[i] : 0.0));
    g_prev[i] = 0.0;
    best[i] = x[i];
  }
  double nu = options.learning_rate;
  const double cap = Log(1.0 + options.max_magnitude);
  double best_value = 0.0;
  double best_gradient = 0.0;
  bool have_best = false;
  double reference_value = 0.0;  // best value `stall_iterations` ago
  int reference_iteration = 0;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (options.deadline.Expired()) {
      sum.termination = Termination::kDeadline;
      break;
    }
    for (std::size_t i = 0; i < n; ++i) {
      point[i] = Exp(bp[i] - nu * g_prev[i]) - Exp(bm[i] + nu * g_prev[i]);
    }
    double value = 0.0;
    IRL_RETURN_IF_ERROR(objective(std::span<const double>(point), &value, g));
    ++sum.evaluations;
    sum.iterations = it + 1;
    double norm = 0.0;
    for (std::size_t i = 0; i < n; ++i) norm = Abs(g[i]) > norm ? Abs(g[i]) : norm;
    if (!IsFinite(value) || !IsFinite(norm)) {
      if (!have_best) return Status::kNumericalFailure;
      value = best_value + 1.0 + Abs(best_value);  // treat as a worsening step
    }
    if (have_best && value > best_value + 1e-12 * (1.0 + Abs(best_value))) {
      // The step overshot: halve the rate and restart from the best point.
      nu *= 0.5;
      for (std::size_t i = 0; i < n; ++i) {
        bp[i] = Log(1.0 + (best[i] > 0.0 ? best[i] : 0.0));
        bm[i] = Log(1.0 + (best[i] < 0.0 ? -best[i] : 0.0));
        g_prev[i] = 0.0;
      }
      if (nu < 1e-12) break;
      continue;
    }
    if (!have_best || value < best_value) {
      have_best = true;
      best_value = value;
      best_gradient = norm;
      for (std::size_t i = 0; i < n; ++i) best[i] = point[i];
    }
    if (norm <= options.gradient_tolerance) {
      sum.termination = Termination::kConverged;
      break;
    }
    if (options.stall_iterations > 0) {
      if (it == 0) {
        reference_value = best_value;
        reference_iteration = 0;
      } else if (it - reference_iteration >= options.stall_iterations) {
        if (reference_value - best_value <= options.value_tolerance * (1.0 + Abs(best_value))) {
          sum.termination = Termination::kConverged;
          break;
        }
        reference_value = best_value;
        reference_iteration = it;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double d = g[i] - g_prev[i];
      const double penalty = nu * nu * d * d;
      bp[i] -= nu * g[i] + penalty;
      bm[i] -= -nu * g[i] + penalty;
      bp[i] = bp[i] > cap ? cap : bp[i];
      bm[i] = bm[i] > cap ? cap : bm[i];
      g_prev[i] = g[i];
    }
  }
  for (std::size_t i = 0; i < n; ++i) x[i] = best[i];
  sum.best_value = have_best ? best_value : std::numeric_limits<double>::quiet_NaN();
  sum.gradient_norm = have_best ? best_gradient : std::numeric_limits<double>::quiet_NaN();
  return Status::kOk;
}

/// Limited-memory BFGS (Nocedal 1980; Nocedal and Wright, Numerical Optimization, Algorithm
/// 7.4) with a backtracking Armijo line search, for smooth convex objectives with a gradient,
/// such as the MaxEnt dual. Allocation-free: the history of `memory` pairs lives in the
/// workspace.
struct LbfgsOptions {
  int memory = 8;             ///< (s, y) pairs kept, 1 to the workspace's capacity
  int max_iterations = 200;   ///< accepted steps
  /// Converged when the max-norm of the gradient is at most this.
  double gradient_tolerance = 1e-6;
  /// Also converged when an accepted step lowers the objective by at most
  /// function_tolerance * (1 + |f|). A deterministic expert's MaxEnt dual only approaches its
  /// infimum as the weights grow, and this rule is what ends that solve.
  double function_tolerance = 1e-12;
  /// Bound on |x_i|: trial points are clipped to [-max_magnitude, max_magnitude].
  double max_magnitude = 1e4;
  int max_line_search = 40;  ///< step halvings per iteration before the solve gives up
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (memory >= 1 && max_iterations >= 1 && gradient_tolerance >= 0.0 && function_tolerance >= 0.0 &&
            max_magnitude > 0.0 && max_line_search >= 1)
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

struct LbfgsWorkspace {
  std::span<double> s{};          ///< memory x n: x_{k+1} - x_k, oldest first in ring order
  std::span<double> y{};          ///< memory x n: g_{k+1} - g_k
  std::span<double> rho{};        ///< memory: 1 / (y . s)
  std::span<double> alpha{};      ///< memory: two-loop coefficients
  std::span<double> gradient{};   ///< n
  std::span<double> direction{};  ///< n
  std::span<double> trial{};      ///< n
  std::span<double> trial_gradient{};  ///< n
  int capacity = 0;               ///< largest memory the workspace holds

  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t dimension, int memory) {
    const auto n = static_cast<std::size_t>(dimension > 0 ? dimension : 1);
    const auto m = static_cast<std::size_t>(memory > 0 ? memory : 1);
    return 2 * ArenaBytes<double>(m * n) + 2 * ArenaBytes<double>(m) + 4 * ArenaBytes<double>(n);
  }
  [[nodiscard]] Status Create(Arena& arena, std::int32_t dimension, int memory) {
    if (dimension < 0 || memory < 1) return Status::kInvalidArgument;
    const auto n = static_cast<std::size_t>(dimension);
    const auto m = static_cast<std::size_t>(memory);
    s = arena.Allocate<double>(m * n);
    y = arena.Allocate<double>(m * n);
    rho = arena.Allocate<double>(m);
    alpha = arena.Allocate<double>(m);
    gradient = arena.Allocate<double>(n);
    direction = arena.Allocate<double>(n);
    trial = arena.Allocate<double>(n);
    trial_gradient = arena.Allocate<double>(n);
    capacity = memory;
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

/// Minimises `objective` (the same signature as for MinimizeAeg) from the point in `x`; on
/// return `x` holds the last accepted point, which has the lowest value evaluated. The first
/// step is scaled so that no coordinate moves by more than 1; later ones start from the
/// unit step of the quasi-Newton direction with Oren-Luenberger scaling s.y / y.y, halved until
/// f(x + a d) <= f(x) + 1e-4 a g.d. A pair with y.s <= 0 is skipped, and a direction that is not
/// one of descent resets the history. O(max_iterations (evaluations + memory n)).
/// Fails with kInvalidOptions, kCapacityExceeded (workspace), kNumericalFailure (the objective
/// is not finite at the start), or the objective's own status.
template <class Objective>
[[nodiscard]] Status MinimizeLbfgs(Objective&& objective, const LbfgsOptions& options, LbfgsWorkspace& workspace,
                                   std::span<double> x, OptimizerSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const std::size_t n = x.size();
  if (options.memory > workspace.capacity || workspace.gradient.size() < n ||
      workspace.s.size() < static_cast<std::size_t>(options.memory) * n) {
    return Status::kCapacityExceeded;
  }
  OptimizerSummary local;
  OptimizerSummary& sum = summary != nullptr ? *summary : local;
  sum = OptimizerSummary{};
  const std::span<double> g = workspace.gradient.first(n);
  const std::span<double> d = workspace.direction.first(n);
  const std::span<double> xt = workspace.trial.first(n);
  const std::span<double> gt = workspace.trial_gradient.first(n);
  const auto memory = static_cast<std::size_t>(options.memory);
  auto max_norm = [n](std::span<const double> v) {
    double m = 0.0;
    for (std::size_t i = 0; i < n; ++i) m = Abs(v[i]) > m ? Abs(v[i]) : m;
    return m;
  };
  // A coordinate held at its bound by a gradient that pushes it outward is fixed: it takes no
  // part in the direction, and its gradient component counts as zero for convergence.
  const double bound = options.max_magnitude;
  auto held = [bound](double xi, double gi) { return (xi >= bound && gi < 0.0) || (xi <= -bound && gi > 0.0); };
  auto projected_norm = [&](std::span<const double> at, std::span<const double> v) {
    double m = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!held(at[i], v[i])) m = Abs(v[i]) > m ? Abs(v[i]) : m;
    }
    return m;
  };
  double f = 0.0;
  IRL_RETURN_IF_ERROR(objective(std::span<const double>(x), &f, g));
  ++sum.evaluations;
  if (!IsFinite(f) || !IsFinite(max_norm(g))) return Status::kNumericalFailure;
  double norm = projected_norm(x, g);
  std::size_t stored = 0;  // pairs in the history
  std::size_t newest = 0;  // ring index of the newest pair
  auto finish = [&](Termination why) {
    sum.termination = why;
    sum.best_value = f;
    sum.gradient_norm = norm;
    return Status::kOk;
  };
  if (norm <= options.gradient_tolerance) return finish(Termination::kConverged);
  for (int it = 0; it < options.max_iterations; ++it) {
    if (options.deadline.Expired()) return finish(Termination::kDeadline);
    // Two-loop recursion: d = -H g.
    for (std::size_t i = 0; i < n; ++i) d[i] = -g[i];
    for (std::size_t k = 0; k < stored; ++k) {
      const std::size_t j = (newest + memory - k) % memory;
      double a = 0.0;
      for (std::size_t i = 0; i < n; ++i) a += workspace.s[j * n + i] * d[i];
      a *= workspace.rho[j];
      workspace.alpha[j] = a;
      for (std::size_t i = 0; i < n; ++i) d[i] -= a * workspace.y[j * n + i];
    }
    if (stored > 0) {
      double yy = 0.0;
      for (std::size_t i = 0; i < n; ++i) yy += workspace.y[newest * n + i] * workspace.y[newest * n + i];
      const double gamma = 1.0 / (workspace.rho[newest] * yy);
      for (std::size_t i = 0; i < n; ++i) d[i] *= gamma;
    } else {
      const double scale = norm > 1.0 ? 1.0 / norm : 1.0;
      for (std::size_t i = 0; i < n; ++i) d[i] *= scale;
    }
    for (std::size_t k = stored; k-- > 0;) {
      const std::size_t j = (newest + memory - k) % memory;
      double b = 0.0;
      for (std::size_t i = 0; i < n; ++i) b += workspace.y[j * n + i] * d[i];
      b *= workspace.rho[j];
      for (std::size_t i = 0; i < n; ++i) d[i] += (workspace.alpha[j] - b) * workspace.s[j * n + i];
    }
    double slope = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (held(x[i], g[i])) d[i] = 0.0;
      slope += g[i] * d[i];
    }
    if (!(slope < 0.0)) {
      // Not a descent direction (rounding in the history): start again from steepest descent.
      stored = 0;
      const double scale = norm > 1.0 ? 1.0 / norm : 1.0;
      slope = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        d[i] = held(x[i], g[i]) ? 0.0 : -g[i] * scale;
        slope += g[i] * d[i];
      }
    }
    // Backtracking line search.
    double step = 1.0;
    double ft = 0.0;
    bool accepted = false;
    for (int tries = 0; tries < options.max_line_search; ++tries) {
      for (std::size_t i = 0; i < n; ++i) {
        const double v = x[i] + step * d[i];
        xt[i] = v > options.max_magnitude ? options.max_magnitude : (v < -options.max_magnitude ? -options.max_magnitude : v);
      }
      IRL_RETURN_IF_ERROR(objective(std::span<const double>(xt), &ft, gt));
      ++sum.evaluations;
      if (IsFinite(ft) && IsFinite(max_norm(gt)) && ft <= f + 1e-4 * step * slope) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) return finish(Termination::kConverged);  // no decrease left at this precision
    sum.iterations = it + 1;
    // History update with s = x_t - x, y = g_t - g.
    double ys = 0.0;
    for (std::size_t i = 0; i < n; ++i) ys += (xt[i] - x[i]) * (gt[i] - g[i]);
    if (ys > 1e-300) {
      const std::size_t slot = stored == 0 ? 0 : (newest + 1) % memory;
      for (std::size_t i = 0; i < n; ++i) {
        workspace.s[slot * n + i] = xt[i] - x[i];
        workspace.y[slot * n + i] = gt[i] - g[i];
      }
      workspace.rho[slot] = 1.0 / ys;
      newest = slot;
      stored = stored < memory ? stored + 1 : memory;
    }
    const double decrease = f - ft;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = xt[i];
      g[i] = gt[i];
    }
    f = ft;
    norm = projected_norm(x, g);
    if (norm <= options.gradient_tolerance) return finish(Termination::kConverged);
    if (decrease <= options.function_tolerance * (1.0 + Abs(f))) return finish(Termination::kConverged);
  }
  return finish(Termination::kIterationLimit);
}

/// Nelder-Mead downhill simplex (Nelder and Mead 1965; section 2.8.1) with the standard
/// coefficients (reflection 1, expansion 2, contraction 1/2, shrink 1/2), for objectives whose
/// gradient is unavailable, as in IRL* (section 4.2).
struct NelderMeadOptions {
  double initial_step = 0.5;      ///< edge length of the starting simplex around x0
  int max_evaluations = 2000;
  /// Most iterations (reflect, expand, contract or shrink steps); 0 for no limit besides
  /// max_evaluations. Section 7.1.5 limits mIRL*+Int to 125.
  int max_iterations = 0;
  /// Stop when the spread of values max f - min f over the simplex is at most this and the
  /// simplex's largest coordinate extent is at most `point_tolerance`.
  double value_tolerance = 1e-8;
  double point_tolerance = 1e-6;
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (initial_step > 0.0 && max_evaluations >= 1 && max_iterations >= 0 && value_tolerance >= 0.0 &&
            point_tolerance >= 0.0)
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

struct NelderMeadWorkspace {
  std::span<double> simplex{};   ///< (n + 1) * n
  std::span<double> values{};    ///< n + 1
  std::span<double> centroid{};  ///< n
  std::span<double> trial{};     ///< n
  std::span<double> second{};    ///< n

  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t dimension) {
    const auto n = static_cast<std::size_t>(dimension > 0 ? dimension : 1);
    return ArenaBytes<double>((n + 1) * n) + ArenaBytes<double>(n + 1) + 3 * ArenaBytes<double>(n);
  }
  [[nodiscard]] Status Create(Arena& arena, std::int32_t dimension) {
    const auto n = static_cast<std::size_t>(dimension);
    simplex = arena.Allocate<double>((n + 1) * n);
    values = arena.Allocate<double>(n + 1);
    centroid = arena.Allocate<double>(n);
    trial = arena.Allocate<double>(n);
    second = arena.Allocate<double>(n);
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

/// What MinimizeNelderMead calls after each iteration when no hook is given: nothing.
struct NoIterationHook {
  void operator()(const OptimizerSummary&) const {}
};

/// Minimises `objective` (called with an empty gradient span) from `x`; on return `x` holds the
/// best vertex. `on_iteration(summary)` is called after every iteration, with the iteration and
/// evaluation counts so far; the best vertex is then the best point evaluated so far (the
/// method never gives it up), which lets a caller record what belongs to it. O(max_evaluations)
/// evaluations, O(n^2) work per iteration besides them.
template <class Objective, class IterationHook = NoIterationHook>
[[nodiscard]] Status MinimizeNelderMead(Objective&& objective, const NelderMeadOptions& options,
                                        NelderMeadWorkspace& w, std::span<double> x,
                                        OptimizerSummary* summary, IterationHook&& on_iteration = {}) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const std::size_t n = x.size();
  if (n == 0) return Status::kInvalidArgument;
  if (w.simplex.size() < (n + 1) * n || w.values.size() < n + 1 || w.trial.size() < n) {
    return Status::kCapacityExceeded;
  }
  OptimizerSummary local;
  OptimizerSummary& sum = summary != nullptr ? *summary : local;
  sum = OptimizerSummary{};
  auto vertex = [&](std::size_t i) { return w.simplex.subspan(i * n, n); };
  auto evaluate = [&](std::span<const double> point, double* value) {
    ++sum.evaluations;
    IRL_RETURN_IF_ERROR(objective(point, value, std::span<double>{}));
    if (*value != *value) return Status::kNumericalFailure;
    return Status::kOk;
  };
  for (std::size_t i = 0; i <= n; ++i) {
    const std::span<double> v = vertex(i);
    for (std::size_t j = 0; j < n; ++j) v[j] = x[j] + (i == j + 1 ? options.initial_step : 0.0);
    IRL_RETURN_IF_ERROR(evaluate(v, &w.values[i]));
  }
  sum.termination = Termination::kIterationLimit;
  int hooked = 0;  // iterations reported to on_iteration
  while (sum.evaluations < options.max_evaluations) {
    if (sum.iterations > hooked) {
      hooked = sum.iterations;
      on_iteration(static_cast<const OptimizerSummary&>(sum));
    }
    if (options.max_iterations > 0 && sum.iterations >= options.max_iterations) break;
    if (options.deadline.Expired()) {
      sum.termination = Termination::kDeadline;
      break;
    }
    ++sum.iterations;
    // Order: best, worst and second-worst vertices.
    std::size_t best = 0, worst = 0;
    for (std::size_t i = 1; i <= n; ++i) {
      if (w.values[i] < w.values[best]) best = i;
      if (w.values[i] > w.values[worst]) worst = i;
    }
    std::size_t second = best;
    for (std::size_t i = 0; i <= n; ++i) {
      if (i != worst && w.values[i] > w.values[second]) second = i;
    }
    double extent = 0.0;
    for (std::size_t i = 0; i <= n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        const double d = Abs(vertex(i)[j] - vertex(best)[j]);
        extent = d > extent ? d : extent;
      }
    }
    if (w.values[worst] - w.values[best] <= options.value_tolerance && extent <= options.point_tolerance) {
      sum.termination = Termination::kConverged;
      break;
    }
    for (std::size_t j = 0; j < n; ++j) {
      double c = 0.0;
      for (std::size_t i = 0; i <= n; ++i) {
        if (i != worst) c += vertex(i)[j];
      }
      w.centroid[j] = c / static_cast<double>(n);
    }
    const std::span<double> xw = vertex(worst);
    auto along = [&](double coefficient, std::span<double> out) {
      for (std::size_t j = 0; j < n; ++j) out[j] = w.centroid[j] + coefficient * (xw[j] - w.centroid[j]);
    };
    double reflected = 0.0;
    along(-1.0, w.trial);
    IRL_RETURN_IF_ERROR(evaluate(w.trial, &reflected));
    if (reflected < w.values[best]) {
      double expanded = 0.0;
      along(-2.0, w.second);
      IRL_RETURN_IF_ERROR(evaluate(w.second, &expanded));
      const bool take_expanded = expanded < reflected;
      for (std::size_t j = 0; j < n; ++j) xw[j] = take_expanded ? w.second[j] : w.trial[j];
      w.values[worst] = take_expanded ? expanded : reflected;
      continue;
    }
    if (reflected < w.values[second]) {
      for (std::size_t j = 0; j < n; ++j) xw[j] = w.trial[j];
      w.values[worst] = reflected;
      continue;
    }
    // Contraction: outside if the reflection improved on the worst, inside otherwise.
    const bool outside = reflected < w.values[worst];
    double contracted = 0.0;
    along(outside ? -0.5 : 0.5, w.second);
    IRL_RETURN_IF_ERROR(evaluate(w.second, &contracted));
    if (contracted < (outside ? reflected : w.values[worst])) {
      for (std::size_t j = 0; j < n; ++j) xw[j] = w.second[j];
      w.values[worst] = contracted;
      continue;
    }
    // Shrink towards the best vertex.
    for (std::size_t i = 0; i <= n; ++i) {
      if (i == best) continue;
      const std::span<double> v = vertex(i);
      for (std::size_t j = 0; j < n; ++j) v[j] = vertex(best)[j] + 0.5 * (v[j] - vertex(best)[j]);
      IRL_RETURN_IF_ERROR(evaluate(v, &w.values[i]));
    }
  }
  if (sum.iterations > hooked) on_iteration(static_cast<const OptimizerSummary&>(sum));
  std::size_t best = 0;
  for (std::size_t i = 1; i <= n; ++i) {
    if (w.values[i] < w.values[best]) best = i;
  }
  for (std::size_t j = 0; j < n; ++j) x[j] = vertex(best)[j];
  sum.best_value = w.values[best];
  return Status::kOk;
}

}  // namespace irl
