#pragma once
/// \file
/// The exact maximum-entropy program over transition-feature probabilities (Eq. 5.3), solved
/// as section 5.3 of Bogert's dissertation does: minimise L', the sum of squares of the partial
/// derivatives of the Lagrangian (Eq. 5.4), by the penalty method (section 2.8.7) with BFGS.
///
/// Formulation. Pr(tau-bar) = 1 - Pr(tau) is substituted, so the multipliers lambda of Eq. 5.4
/// vanish. With p the free probabilities (after the reduction in feature_program.hpp),
/// g_i = dH/dp_i = log((1 - p_i) / p_i), c_{j,i} = prod_{k in xi_j, k != i} p_k and
/// e_j = prod_{k in xi_j} p_k - q_j, the Lagrangian's partial derivatives are
///   dL/dp_i = g_i + sum_j v_j c_{j,i} =: r_i        and        dL/dv_j = e_j,
/// and the penalty round with weight mu minimises
///   L'_mu(p, v) = sum_i r_i^2 + epsilon |v|^2 + mu sum_j w_j e_j^2.
/// L' is quadratic in the multipliers v, so they are eliminated exactly at every evaluation:
/// v*(p) = -M^T (M M^T + epsilon I)^{-1} g with M_{i,j} = c_{j,i}, an F x F solve whatever the
/// number of constraints; by the envelope theorem the gradient in p is the partial gradient at
/// v = v*. The small ridge epsilon (relative to the mean diagonal of M M^T) picks the
/// minimum-norm multipliers when several satisfy the stationarity equations, which they do
/// whenever there are more constraints than features (its dependence on p, through the trace,
/// is part of the gradient, so the gradient is exact). The quasi-Newton method then runs over
/// the F free probabilities only, and its cost per iteration grows linearly with the number
/// of constraints. w_j = 1 gives the dissertation's L'; with `weight_by_attempts` w_j is the
/// constraint's share of the observed transitions (mean 1).
///
/// Parameterisation and bounds. p_i = l + (1 - l) sigma(x_i), sigma the logistic function,
/// with l = `lower_bound`: every iterate lies in the open box (l, 1), so the entropy gradient
/// is always finite, and BFGS runs unconstrained over x. l = 0 (the default) is Eq. 5.3's full
/// range. l = 0.5 is the range of the Bernstein approximation (section 5.5), so that both
/// solvers answer the same program (R18 reports both); in that range the program is convex in
/// log p and the stationary point is unique. Bounds 1 (never exercised, or q = 1) are set by
/// the reduction, not the solver.
///
/// Penalty method: mu starts at `initial_penalty` and grows by `penalty_growth` after each
/// round until the constraints are met within `constraint_tolerance` or mu reaches
/// `max_penalty`, or until a round moves no probability by more than 1e-10 (the answer no
/// longer depends on mu); each round starts from the previous answer and curvature. A consistent program has
/// L' = 0 at its maximum-entropy point, whatever mu; an inconsistent one (noisy q, more
/// constraints than features) ends at the penalty method's compromise, whose misfit is in
/// `FeatureProbabilitySummary::constraint_residual`.

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/status.hpp"
#include "irl/dynamics/feature_program.hpp"
#include "irl/dynamics/transition_features.hpp"

namespace irl {

/// Settings of SolveFeatureProbabilitiesExact.
struct ExactFeatureSolverOptions {
  double lower_bound = 0.0;        ///< l: Pr(tau) in (l, 1); in [0, 0.5]
  double initial_penalty = 1.0;    ///< mu of the first round
  double penalty_growth = 10.0;    ///< factor on mu between rounds, > 1
  double max_penalty = 1e8;        ///< last round's mu
  /// Done when max_j |prod - q_j| is at most this.
  double constraint_tolerance = 1e-9;
  /// A round ends when the max-norm of the gradient in x is at most this times (1 + L'_mu).
  double gradient_tolerance = 1e-11;
  double multiplier_ridge = 1e-10;  ///< epsilon, relative to the mean diagonal of M M^T
  int max_iterations = 2000;        ///< BFGS iterations over all rounds
  bool weight_by_attempts = false;  ///< w_j proportional to the constraint's attempts
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (lower_bound >= 0.0 && lower_bound <= 0.5 && initial_penalty > 0.0 && penalty_growth > 1.0 &&
            max_penalty >= initial_penalty && IsFinite(max_penalty) && constraint_tolerance >= 0.0 &&
            gradient_tolerance >= 0.0 && multiplier_ridge > 0.0 && multiplier_ridge < 1.0 &&
            max_iterations >= 1)
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

/// Memory for SolveFeatureProbabilitiesExact: the reduced program and BFGS's vectors and
/// inverse Hessian approximation, for up to `features` features and `constraints` constraints.
struct ExactFeatureSolverWorkspace {
  detail::FeatureProgram program{};
  std::span<double> x{}, x_trial{}, gradient{}, gradient_trial{}, direction{}, s{}, y{};
  std::span<double> inverse_hessian{};  ///< F x F
  std::span<double> gram{};             ///< F x F, M M^T + epsilon I and its Cholesky factor
  std::span<double> u{}, residual{}, p{}, dp{}, entropy_gradient{}, grad_p{}, trace_gradient{};
  std::span<double> round_start{};      ///< the probabilities a penalty round started from
  std::span<double> multiplier{};       ///< v*, one per constraint

  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t features, std::int32_t constraints) {
    const auto f = static_cast<std::size_t>(features > 0 ? features : 1);
    const auto m = static_cast<std::size_t>(constraints > 0 ? constraints : 1);
    return detail::FeatureProgram::Bytes(features, constraints) + 15 * ArenaBytes<double>(f) +
           2 * ArenaBytes<double>(f * f) + ArenaBytes<double>(m);
  }
  /// Carves the workspace; fails with kCapacityExceeded if the arena is too small or
  /// kInvalidArgument if features is not in [1, 64] or constraints is negative.
  [[nodiscard]] Status Create(Arena& arena, std::int32_t features, std::int32_t constraints) {
    if (features <= 0 || features > kMaxTransitionFeatures || constraints < 0) return Status::kInvalidArgument;
    IRL_RETURN_IF_ERROR(program.Create(arena, features, constraints));
    const auto f = static_cast<std::size_t>(features);
    const auto m = static_cast<std::size_t>(constraints > 0 ? constraints : 1);
    for (std::span<double>* v : {&x, &x_trial, &gradient, &gradient_trial, &direction, &s, &y, &u, &residual,
                                 &p, &dp, &entropy_gradient, &grad_p, &trace_gradient, &round_start}) {
      *v = arena.Allocate<double>(f);
    }
    inverse_hessian = arena.Allocate<double>(f * f);
    gram = arena.Allocate<double>(f * f);
    multiplier = arena.Allocate<double>(m);
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

namespace detail {

inline double Logistic(double x) {
  return x >= 0.0 ? 1.0 / (1.0 + Exp(-x)) : Exp(x) / (1.0 + Exp(x));
}

/// L'_mu and its gradient in x at x (free features only); see the file comment.
inline Status EvaluateSquaredLagrangian(const FeatureProgram& program, double lower, double mu, double ridge,
                                        std::span<const double> x, ExactFeatureSolverWorkspace& w,
                                        double* value, std::span<double> gradient) {
  const auto n = static_cast<std::size_t>(program.free);
  const double width = 1.0 - lower;
  for (std::size_t i = 0; i < n; ++i) {
    const double sig = Logistic(x[i]);
    const double one_minus = Logistic(-x[i]);
    w.p[i] = lower + width * sig;
    w.dp[i] = width * sig * one_minus;
    // log((1 - p) / p) with 1 - p = width (1 - sigma) computed without cancellation.
    w.entropy_gradient[i] = Log(width * one_minus) - Log(w.p[i]);
    w.grad_p[i] = 0.0;
  }
  for (std::size_t k = 0; k < n * n; ++k) w.gram[k] = 0.0;
  // M M^T: column j of M is c_{j,.}, nonzero on xi_j only.
  std::int32_t members[kMaxTransitionFeatures];
  double c[kMaxTransitionFeatures];
  double constraint_term = 0.0;
  for (std::size_t j = 0; j < static_cast<std::size_t>(program.constraints); ++j) {
    int k = 0;
    double product = 1.0;
    for (TransitionFeatureMask bits = program.mask[j]; bits != 0; bits &= bits - 1) {
      members[k] = __builtin_ctzll(bits);
      product *= w.p[static_cast<std::size_t>(members[k])];
      ++k;
    }
    for (int a = 0; a < k; ++a) c[a] = product / w.p[static_cast<std::size_t>(members[a])];
    for (int a = 0; a < k; ++a) {
      const auto ia = static_cast<std::size_t>(members[a]);
      for (int b = 0; b < k; ++b) w.gram[ia * n + static_cast<std::size_t>(members[b])] += c[a] * c[b];
    }
    const double e = product - program.q[j];
    const double we = program.weight[j] * e;
    constraint_term += we * e;
    for (int a = 0; a < k; ++a) w.grad_p[static_cast<std::size_t>(members[a])] += 2.0 * mu * we * c[a];
  }
  double trace = 0.0;
  for (std::size_t i = 0; i < n; ++i) trace += w.gram[i * n + i];
  const double epsilon = ridge * (n > 0 ? trace / static_cast<double>(n) : 1.0) + 1e-300;
  for (std::size_t i = 0; i < n; ++i) w.gram[i * n + i] += epsilon;
  if (n > 0) {
    IRL_RETURN_IF_ERROR(CholeskyFactor(w.gram.first(n * n), n));
    for (std::size_t i = 0; i < n; ++i) w.u[i] = w.entropy_gradient[i];
    CholeskySolve(w.gram.first(n * n), n, w.u.first(n));
  }
  double stationarity = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    w.residual[i] = epsilon * w.u[i];  // r = g + M v* = epsilon (M M^T + epsilon I)^{-1} g
    stationarity += w.entropy_gradient[i] * w.u[i];
  }
  stationarity *= epsilon;  // = |r|^2 + epsilon |v*|^2
  // Partial gradient of |g + M v|^2 at v = v*: 2 r_i g'(p_i) + 2 sum_j v_j sum_{k != i} r_k c_{j,k,i}.
  double v_norm = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    w.trace_gradient[i] = 0.0;
    const double one_minus_p = width * Logistic(-x[i]);
    w.grad_p[i] -= 2.0 * w.residual[i] / (w.p[i] * one_minus_p);  // g'(p) = -1 / (p (1 - p))
  }
  for (std::size_t j = 0; j < static_cast<std::size_t>(program.constraints); ++j) {
    int k = 0;
    double product = 1.0;
    for (TransitionFeatureMask bits = program.mask[j]; bits != 0; bits &= bits - 1) {
      members[k] = __builtin_ctzll(bits);
      product *= w.p[static_cast<std::size_t>(members[k])];
      ++k;
    }
    double v = 0.0;
    double rc = 0.0;
    for (int a = 0; a < k; ++a) {
      const auto ia = static_cast<std::size_t>(members[a]);
      c[a] = product / w.p[ia];
      v -= c[a] * w.u[ia];
      rc += w.residual[ia] * c[a];
    }
    w.multiplier[j] = v;
    v_norm += v * v;
    double cc = 0.0;
    for (int a = 0; a < k; ++a) cc += c[a] * c[a];
    // sum_{k != i} r_k c_{j,k} / p_i = (rc - r_i c_{j,i}) / p_i, and the same for the trace of
    // M M^T, on which epsilon depends: d/dp_i sum_k c_{j,k}^2 = 2 (cc - c_{j,i}^2) / p_i.
    for (int a = 0; a < k; ++a) {
      const auto ia = static_cast<std::size_t>(members[a]);
      w.grad_p[ia] += 2.0 * v * (rc - w.residual[ia] * c[a]) / w.p[ia];
      w.trace_gradient[ia] += 2.0 * (cc - c[a] * c[a]) / w.p[ia];
    }
  }
  // d L'/d epsilon = |v*|^2 (envelope), d epsilon / d p = ridge / F x d trace / d p.
  const double per_trace = n > 0 ? ridge / static_cast<double>(n) * v_norm : 0.0;
  for (std::size_t i = 0; i < n; ++i) w.grad_p[i] += per_trace * w.trace_gradient[i];
  *value = stationarity + mu * constraint_term;
  for (std::size_t i = 0; i < n; ++i) gradient[i] = w.grad_p[i] * w.dp[i];
  return IsFinite(*value) ? Status::kOk : Status::kNumericalFailure;
}

inline double MaxNorm(std::span<const double> v) {
  double m = 0.0;
  for (const double x : v) m = Abs(x) > m ? Abs(x) : m;
  return m;
}

inline double ReducedResidual(const FeatureProgram& program, std::span<const double> p) {
  double worst = 0.0;
  for (std::size_t j = 0; j < static_cast<std::size_t>(program.constraints); ++j) {
    double product = 1.0;
    for (TransitionFeatureMask bits = program.mask[j]; bits != 0; bits &= bits - 1) {
      product *= p[static_cast<std::size_t>(__builtin_ctzll(bits))];
    }
    const double r = Abs(product - program.q[j]);
    worst = r > worst ? r : worst;
  }
  return worst;
}

}  // namespace detail

/// Maximum-entropy transition-feature probabilities by the exact program (Eq. 5.3): writes
/// Pr(tau) for every feature into `probabilities` (features entries): 1 for features never
/// exercised (section 5.4) or forced by a constraint with q = 1, the minimiser of L' for the
/// others (see the file comment). On a deadline, returns kOk with the last accepted iterate and
/// Termination::kDeadline. O(iterations (m |xi| + F^3)) time.
/// Fails with kInvalidOptions, kInvalidArgument (sizes, constraints), kBadProbability,
/// kCapacityExceeded (workspace), or kNumericalFailure.
[[nodiscard]] inline Status SolveFeatureProbabilitiesExact(std::span<const FeatureConstraint> constraints,
                                                           std::int32_t features,
                                                           const ExactFeatureSolverOptions& options,
                                                           ExactFeatureSolverWorkspace& workspace,
                                                           std::span<double> probabilities,
                                                           FeatureProbabilitySummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  FeatureProbabilitySummary local;
  FeatureProbabilitySummary& sum = summary != nullptr ? *summary : local;
  sum = FeatureProbabilitySummary{};
  if (workspace.x.size() < static_cast<std::size_t>(features)) return Status::kCapacityExceeded;
  detail::FeatureProgram& program = workspace.program;
  IRL_RETURN_IF_ERROR(detail::ReduceFeatureProgram(constraints, features, options.weight_by_attempts, program,
                                                   probabilities));
  if (workspace.multiplier.size() < static_cast<std::size_t>(program.constraints)) {
    return Status::kCapacityExceeded;
  }
  sum.free_features = program.free;
  sum.unexercised_features = program.unexercised;
  sum.forced_features = program.forced;
  const auto n = static_cast<std::size_t>(program.free);
  const double lower = options.lower_bound;
  const double width = 1.0 - lower;
  auto write_answer = [&](std::span<const double> x) {
    for (std::size_t i = 0; i < n; ++i) {
      probabilities[static_cast<std::size_t>(program.feature_of_free[i])] = lower + width * detail::Logistic(x[i]);
    }
    sum.constraint_residual = FeatureConstraintResidual(constraints, probabilities);
  };
  if (n == 0) {
    sum.termination = Termination::kConverged;
    sum.constraint_residual = FeatureConstraintResidual(constraints, probabilities);
    return Status::kOk;
  }
  const std::span<double> x = workspace.x.first(n);
  const std::span<double> xt = workspace.x_trial.first(n);
  const std::span<double> g = workspace.gradient.first(n);
  const std::span<double> gt = workspace.gradient_trial.first(n);
  const std::span<double> d = workspace.direction.first(n);
  const std::span<double> s = workspace.s.first(n);
  const std::span<double> yv = workspace.y.first(n);
  const std::span<double> h = workspace.inverse_hessian.first(n * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double guess = detail::StartingGuess(program, static_cast<std::int32_t>(i), lower + 0.02 * width,
                                               1.0 - 0.02 * width);
    const double z = (guess - lower) / width;
    x[i] = Log(z / (1.0 - z));
  }
  double mu = options.initial_penalty;
  double f = 0.0;
  bool stop = false;
  while (!stop) {
    ++sum.outer_iterations;
    // Evaluations overwrite workspace.p, so the round's starting point is kept apart.
    for (std::size_t i = 0; i < n; ++i) workspace.round_start[i] = lower + width * detail::Logistic(x[i]);
    IRL_RETURN_IF_ERROR(detail::EvaluateSquaredLagrangian(program, lower, mu, options.multiplier_ridge, x,
                                                          workspace, &f, g));
    ++sum.evaluations;
    auto reset_hessian = [&]() {
      for (std::size_t k = 0; k < n * n; ++k) h[k] = 0.0;
      for (std::size_t i = 0; i < n; ++i) h[i * n + i] = 1.0;
    };
    // The first round starts from the identity; later ones keep the curvature learned so far,
    // scaled down as L'_mu is scaled up by the larger penalty.
    bool fresh = sum.outer_iterations == 1;  // h is the identity (unscaled)
    if (fresh) {
      reset_hessian();
    } else {
      for (std::size_t k = 0; k < n * n; ++k) h[k] /= options.penalty_growth;
    }
    bool round_converged = false;
    while (sum.iterations < options.max_iterations) {
      if (options.deadline.Expired()) {
        sum.termination = Termination::kDeadline;
        write_answer(x);
        sum.objective = f;
        return Status::kOk;
      }
      if (detail::MaxNorm(g) <= options.gradient_tolerance * (1.0 + f) || f <= 1e-300) {
        round_converged = true;
        break;
      }
      ++sum.iterations;
      double slope = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        double di = 0.0;
        for (std::size_t k = 0; k < n; ++k) di -= h[i * n + k] * g[k];
        d[i] = di;
        slope += di * g[i];
      }
      if (!(slope < 0.0)) {
        reset_hessian();
        fresh = true;
        slope = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          d[i] = -g[i];
          slope -= g[i] * g[i];
        }
      }
      if (-slope <= 1e-15 * f) {
        round_converged = true;  // the predicted decrease is below rounding in L'_mu
        break;
      }
      // Backtracking (Armijo) line search; the first step is limited to a change of 4 in x.
      double step = 1.0;
      const double longest = detail::MaxNorm(d);
      if (longest * step > 4.0) step = 4.0 / longest;
      double ft = 0.0;
      bool accepted = false;
      for (int tries = 0; tries < 40; ++tries) {
        for (std::size_t i = 0; i < n; ++i) xt[i] = x[i] + step * d[i];
        const Status status =
            detail::EvaluateSquaredLagrangian(program, lower, mu, options.multiplier_ridge, xt, workspace, &ft, gt);
        ++sum.evaluations;
        if (status == Status::kOk && ft <= f + 1e-4 * step * slope) {
          accepted = true;
          break;
        }
        step *= 0.5;
      }
      if (!accepted) {
        if (fresh) {
          round_converged = true;  // no descent even along -g: as good as this round gets
          break;
        }
        reset_hessian();
        fresh = true;
        continue;
      }
      double sy = 0.0;
      double yy = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        s[i] = xt[i] - x[i];
        yv[i] = gt[i] - g[i];
        sy += s[i] * yv[i];
        yy += yv[i] * yv[i];
      }
      const double previous = f;
      for (std::size_t i = 0; i < n; ++i) {
        x[i] = xt[i];
        g[i] = gt[i];
      }
      f = ft;
      if (sy > 1e-300 && sy > 1e-12 * Sqrt(yy) * Sqrt(detail::MaxNorm(s) * detail::MaxNorm(s) * static_cast<double>(n))) {
        if (fresh) {
          const double scale = sy / yy;
          for (std::size_t k = 0; k < n * n; ++k) h[k] *= scale;
          fresh = false;
        }
        // H <- (I - rho s y^T) H (I - rho y s^T) + rho s s^T, with Hy in `d`.
        const double rho = 1.0 / sy;
        double yhy = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          double hy = 0.0;
          for (std::size_t k = 0; k < n; ++k) hy += h[i * n + k] * yv[k];
          d[i] = hy;
          yhy += yv[i] * hy;
        }
        for (std::size_t i = 0; i < n; ++i) {
          for (std::size_t k = 0; k < n; ++k) {
            h[i * n + k] += -rho * (d[i] * s[k] + s[i] * d[k]) + (rho * rho * yhy + rho) * s[i] * s[k];
          }
        }
      }
      if (previous - f <= 1e-16 * (1.0 + f) && detail::MaxNorm(s) <= 1e-14) {
        round_converged = true;
        break;
      }
    }
    // A round that moved no probability by more than 1e-10 shows that a larger penalty will not
    // either (the answer no longer depends on mu): the program is done.
    double moved = sum.outer_iterations == 1 ? 1.0 : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double p = lower + width * detail::Logistic(x[i]);
      const double change = Abs(p - workspace.round_start[i]);
      moved = change > moved ? change : moved;
      workspace.p[i] = p;
    }
    const double residual = detail::ReducedResidual(program, workspace.p.first(n));
    if (!round_converged) {
      sum.termination = Termination::kIterationLimit;
      stop = true;
    } else if (residual <= options.constraint_tolerance || mu >= options.max_penalty || moved <= 1e-10) {
      sum.termination = Termination::kConverged;
      stop = true;
    } else {
      mu = mu * options.penalty_growth > options.max_penalty ? options.max_penalty : mu * options.penalty_growth;
    }
  }
  sum.objective = f;
  write_answer(x);
  return Status::kOk;
}

}  // namespace irl
