#pragma once
/// \file
/// The convex approximation of section 5.5 of Bogert's dissertation: the maximum-entropy program
/// restricted to 0.5 <= Pr(tau) <= 1 (Eq. 5.7), with the shifted negative entropy
///   f(x) = c + x log x + (1 - x) log(1 - x) on [0.5, 1],   f(x) = 0 on [0, 0.5),
/// replaced by its degree-N Bernstein polynomial
///   B_N(x) = sum_{v=0}^{N} f(v / N) C(N, v) x^v (1 - x)^(N - v)      (Eq. 5.8),
/// a posynomial for N = 4 (Eq. 5.9: 4 f(3/4) x^3 + (f(1) - 4 f(3/4)) x^4), so that Eq. 5.10 is a
/// geometric program. After y = log Pr(tau) the constraints are linear,
/// sum_{tau in xi_n} y_tau = log q_n, and the objective sum_tau B_N(e^{y_tau}) is convex for every
/// N: f is convex and non-decreasing on [0, 1], Bernstein polynomials keep both properties, and
/// then d^2/dy^2 B(e^y) = p B'(p) + p^2 B''(p) >= 0.
///
/// The coefficients are derived here for any N (`BernsteinEntropyNodes`,
/// `BernsteinEntropyMonomials`), not copied: with the dissertation's constant c = 0.693 they
/// give its printed 0.1307 (f(3/4)), 0.5228 and 0.1702 to the printed precision (the last two
/// within the rounding carried from 0.1307; see the tests). The default c is ln 2, which makes
/// f continuous at 0.5; c only shifts the objective and the nodes f(v/N).
///
/// Solver. Allocation-free Newton with a logarithmic barrier for log 0.5 < y < 0, in two phases:
///  I.  the constraints are made consistent: minimise sum_n w_n (a_n . y - log q_n)^2 over the
///      box, by barrier Newton steps. For consistent data this meets every constraint (to the
///      barrier's precision); for noisy or contradictory q (more constraints than features) it
///      is the weighted least-squares compromise in log space, within the bounds. A rate below
///      what the bounds allow, 0.5^|xi_n|, is raised to it first (so that q = 0 has a logarithm).
///  II. Newton with equality constraints: from phase I's interior point y_0, minimise the
///      Bernstein objective over y_0 + null(A) with the same barrier, so every iterate keeps
///      A y = A y_0. The null space comes from Gram-Schmidt over the constraint rows, so the
///      Newton systems are (F - rank A) square whatever the number of constraints.
/// Both phases raise the barrier weight t by `barrier_growth` per round until the duality gap
/// bound 2F / t is below their tolerance.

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

/// The highest Bernstein degree supported (binomials stay exact in double well beyond it).
inline constexpr int kMaxBernsteinDegree = 24;

/// ln 2: the default shift c, making f(0.5) = 0.
inline constexpr double kBernsteinDefaultConstant = 0.69314718055994530942;

/// f(x) = max(0, c + x log x + (1 - x) log(1 - x)) for x >= 0.5, 0 below (the function of Eq. 5.7
/// that the Bernstein polynomial approximates; clamped at 0 so that a c slightly below ln 2 keeps
/// f non-negative).
[[nodiscard]] inline double ShiftedNegativeEntropy(double x, double constant) {
  if (x < 0.5) return 0.0;
  double v = constant;
  if (x > 0.0) v += x * Log(x);
  if (x < 1.0) v += (1.0 - x) * Log(1.0 - x);
  return v > 0.0 ? v : 0.0;
}

/// The Bernstein nodes f(v / N), v = 0..N, into `nodes` (N + 1 entries). Fails with
/// kInvalidArgument if N is not in [1, kMaxBernsteinDegree] or the span's size is not N + 1.
[[nodiscard]] inline Status BernsteinEntropyNodes(int degree, double constant, std::span<double> nodes) {
  if (degree < 1 || degree > kMaxBernsteinDegree || nodes.size() != static_cast<std::size_t>(degree) + 1) {
    return Status::kInvalidArgument;
  }
  for (int v = 0; v <= degree; ++v) {
    nodes[static_cast<std::size_t>(v)] =
        ShiftedNegativeEntropy(static_cast<double>(v) / static_cast<double>(degree), constant);
  }
  return Status::kOk;
}

/// C(n, k) as a double (exact for n <= kMaxBernsteinDegree).
[[nodiscard]] inline double BinomialCoefficient(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * static_cast<double>(n - k + i) / static_cast<double>(i);
  return c;
}

/// The monomial coefficients a_k of B_N(x) = sum_k a_k x^k (Eq. 5.9 for N = 4), k = 0..N, into
/// `monomials`: a_k = sum_{v <= k} f(v/N) C(N, v) C(N - v, k - v) (-1)^(k - v). The program is a
/// geometric program in the strict sense iff every a_k >= 0 (true for N = 4). Fails as
/// BernsteinEntropyNodes. O(N^2).
[[nodiscard]] inline Status BernsteinEntropyMonomials(int degree, double constant, std::span<double> monomials) {
  if (degree < 1 || degree > kMaxBernsteinDegree ||
      monomials.size() != static_cast<std::size_t>(degree) + 1) {
    return Status::kInvalidArgument;
  }
  for (int k = 0; k <= degree; ++k) {
    double a = 0.0;
    for (int v = 0; v <= k; ++v) {
      const double node = ShiftedNegativeEntropy(static_cast<double>(v) / static_cast<double>(degree), constant);
      const double term = node * BinomialCoefficient(degree, v) * BinomialCoefficient(degree - v, k - v);
      a += ((k - v) % 2 == 0) ? term : -term;
    }
    monomials[static_cast<std::size_t>(k)] = a;
  }
  return Status::kOk;
}

/// Settings of SolveFeatureProbabilitiesBernstein.
struct BernsteinFeatureSolverOptions {
  int degree = 4;                              ///< N of Eq. 5.8
  double constant = kBernsteinDefaultConstant;  ///< c of f; 0.6932 or 0.693 in the dissertation
  double barrier_growth = 10.0;                ///< factor on t per barrier round, > 1
  double initial_barrier = 1.0;                ///< t of the first round
  double fit_tolerance = 1e-13;      ///< phase I ends when 2F / t (in squared log residual) is below this
  double gap_tolerance = 1e-10;      ///< phase II ends when 2F / t (in objective units) is below this
  double newton_tolerance = 1e-14;   ///< a round ends when the Newton decrement^2 / 2 is below this times (1 + |objective|)
  int max_iterations = 1000;         ///< Newton iterations over both phases
  bool weight_by_attempts = false;   ///< w_n proportional to the constraint's attempts
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    return (degree >= 1 && degree <= kMaxBernsteinDegree && constant >= 0.0 && constant <= 1.0 &&
            barrier_growth > 1.0 && initial_barrier > 0.0 && fit_tolerance > 0.0 && gap_tolerance > 0.0 &&
            newton_tolerance > 0.0 && max_iterations >= 1)
               ? Status::kOk
               : Status::kInvalidOptions;
  }
};

/// Memory for SolveFeatureProbabilitiesBernstein for up to `features` features, `constraints`
/// constraints and degree kMaxBernsteinDegree.
struct BernsteinFeatureSolverWorkspace {
  detail::FeatureProgram program{};
  std::span<double> y{}, y_trial{}, gradient{}, step{}, curvature{};
  std::span<double> hessian{};     ///< F x F
  std::span<double> null_basis{};  ///< F x F, column-major: null vector c is [c * F, (c + 1) * F)
  std::span<double> row_basis{};   ///< F x F, one orthonormal row per rank
  std::span<double> nodes{};       ///< f(v / N)
  std::span<double> form{};        ///< the Bernstein form's coefficients (detail::BernsteinForm)
  std::span<double> reduced{};     ///< F

  [[nodiscard]] static constexpr std::size_t Bytes(std::int32_t features, std::int32_t constraints) {
    const auto f = static_cast<std::size_t>(features > 0 ? features : 1);
    return detail::FeatureProgram::Bytes(features, constraints) + 5 * ArenaBytes<double>(f) +
           3 * ArenaBytes<double>(f * f) + 4 * ArenaBytes<double>(kMaxBernsteinDegree + 1) +
           ArenaBytes<double>(f);
  }
  /// Carves the workspace; fails with kCapacityExceeded if the arena is too small or
  /// kInvalidArgument if features is not in [1, 64] or constraints is negative.
  [[nodiscard]] Status Create(Arena& arena, std::int32_t features, std::int32_t constraints) {
    if (features <= 0 || features > kMaxTransitionFeatures || constraints < 0) return Status::kInvalidArgument;
    IRL_RETURN_IF_ERROR(program.Create(arena, features, constraints));
    const auto f = static_cast<std::size_t>(features);
    for (std::span<double>* v : {&y, &y_trial, &gradient, &step, &curvature}) *v = arena.Allocate<double>(f);
    hessian = arena.Allocate<double>(f * f);
    null_basis = arena.Allocate<double>(f * f);
    row_basis = arena.Allocate<double>(f * f);
    nodes = arena.Allocate<double>(kMaxBernsteinDegree + 1);
    form = arena.Allocate<double>(3 * (kMaxBernsteinDegree + 1));
    reduced = arena.Allocate<double>(f);
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

namespace detail {

/// B_N and its first two derivatives in Bernstein form, with the binomials and the forward
/// differences of the nodes folded into the coefficients once per solve:
///   B^(k)(p) = sum_{v=0}^{N-k} coefficient_k[v] p^v (1 - p)^(N - k - v),
///   coefficient_k[v] = N! / (N - k)! * Delta^k f(v / N) * C(N - k, v),
/// so that an evaluation is O(N) and no monomials cancel.
struct BernsteinForm {
  int degree = 0;
  std::span<const double> value{};   ///< N + 1 coefficients
  std::span<const double> first{};   ///< N coefficients (empty for N = 0)
  std::span<const double> second{};  ///< N - 1 coefficients (empty for N < 2)
};

/// Builds the form from the nodes f(v / N) into `storage` (at least 3 (N + 1) doubles).
inline BernsteinForm MakeBernsteinForm(std::span<const double> nodes, std::span<double> storage) {
  const int n = static_cast<int>(nodes.size()) - 1;
  const auto un = static_cast<std::size_t>(n);
  const std::span<double> c0 = storage.subspan(0, un + 1);
  const std::span<double> c1 = storage.subspan(un + 1, un);
  const std::span<double> c2 = storage.subspan(2 * un + 1, n >= 2 ? un - 1 : 0);
  for (int v = 0; v <= n; ++v) c0[static_cast<std::size_t>(v)] = nodes[static_cast<std::size_t>(v)] * BinomialCoefficient(n, v);
  for (int v = 0; v < n; ++v) {
    const auto i = static_cast<std::size_t>(v);
    c1[i] = static_cast<double>(n) * (nodes[i + 1] - nodes[i]) * BinomialCoefficient(n - 1, v);
  }
  for (int v = 0; v + 1 < n; ++v) {
    const auto i = static_cast<std::size_t>(v);
    c2[i] = static_cast<double>(n) * static_cast<double>(n - 1) * (nodes[i + 2] - 2.0 * nodes[i + 1] + nodes[i]) *
            BinomialCoefficient(n - 2, v);
  }
  return BernsteinForm{n, c0, c1, c2};
}

/// B(p), and B'(p) and B''(p) when the pointers are not null. O(N).
inline void EvaluateBernstein(const BernsteinForm& form, double p, double* b, double* b1, double* b2) {
  double pw[kMaxBernsteinDegree + 1];
  double qw[kMaxBernsteinDegree + 1];
  const auto n = static_cast<std::size_t>(form.degree);
  pw[0] = 1.0;
  qw[0] = 1.0;
  for (std::size_t k = 1; k <= n; ++k) {
    pw[k] = pw[k - 1] * p;
    qw[k] = qw[k - 1] * (1.0 - p);
  }
  auto sum = [&](std::span<const double> c) {
    const std::size_t top = c.size() - 1;  // the degree of this derivative's form
    double total = 0.0;
    for (std::size_t v = 0; v < c.size(); ++v) total += c[v] * pw[v] * qw[top - v];
    return total;
  };
  *b = sum(form.value);
  if (b1 != nullptr) *b1 = form.first.empty() ? 0.0 : sum(form.first);
  if (b2 != nullptr) *b2 = form.second.empty() ? 0.0 : sum(form.second);
}

inline constexpr double kLogHalf = -0.69314718055994530942;

/// Largest step in (0, 1] along `d` that keeps kLogHalf < y + step d < 0, times 0.99.
inline double StepToBoundary(std::span<const double> y, std::span<const double> d) {
  double step = 1.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (d[i] > 0.0) {
      const double s = -y[i] / d[i];
      step = 0.99 * s < step ? 0.99 * s : step;
    } else if (d[i] < 0.0) {
      const double s = (kLogHalf - y[i]) / d[i];
      step = 0.99 * s < step ? 0.99 * s : step;
    }
  }
  return step;
}

/// -sum_i log(-y_i) + log(y_i - log 0.5), +infinity outside the box.
inline double Barrier(std::span<const double> y) {
  double b = 0.0;
  for (const double v : y) {
    if (!(v < 0.0 && v > kLogHalf)) return 1e308;
    b -= Log(-v) + Log(v - kLogHalf);
  }
  return b;
}

/// One damped Newton step of a barrier round: backtracks from the largest step that stays
/// inside the box until t f(y) + barrier(y) decreases by a quarter of the predicted decrement,
/// then moves y there. Returns false when the round is over: no acceptable step in 60 halvings,
/// or a step that moves no y_i by more than rounding (the point is as close to the round's
/// centre as double precision can tell). Counts objective evaluations in `evaluations`.
template <class Objective>
inline bool TakeBarrierStep(Objective&& objective, double t, double phi, double decrement, std::span<double> y,
                            std::span<const double> d, std::span<double> yt, int* evaluations) {
  double step = StepToBoundary(y, d);
  bool accepted = false;
  for (int tries = 0; tries < 60; ++tries) {
    for (std::size_t i = 0; i < y.size(); ++i) yt[i] = y[i] + step * d[i];
    ++*evaluations;
    if (t * objective(std::span<const double>(yt)) + Barrier(yt) <= phi - 0.25 * step * decrement) {
      accepted = true;
      break;
    }
    step *= 0.5;
  }
  if (!accepted) return false;
  double moved = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    y[i] = yt[i];
    moved = Abs(step * d[i]) > moved ? Abs(step * d[i]) : moved;
  }
  return moved > 1e-14;
}

/// Removes from `v` (n entries) its components along the `count` orthonormal vectors stored
/// one after another in `basis`, twice (classical Gram-Schmidt with reorthogonalisation), and
/// returns the norm of what is left.
inline double Orthogonalise(double* v, const double* basis, std::size_t count, std::size_t n) {
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t b = 0; b < count; ++b) {
      double dot = 0.0;
      for (std::size_t i = 0; i < n; ++i) dot += v[i] * basis[b * n + i];
      for (std::size_t i = 0; i < n; ++i) v[i] -= dot * basis[b * n + i];
    }
  }
  double norm = 0.0;
  for (std::size_t i = 0; i < n; ++i) norm += v[i] * v[i];
  return Sqrt(norm);
}

}  // namespace detail

/// Transition-feature probabilities by the Bernstein geometric program (Eq. 5.10), solved as
/// described in the file comment: writes Pr(tau) for every feature into `probabilities`
/// (features entries): 1 for features never exercised (section 5.4) or forced by q = 1, the
/// approximate maximum-entropy answer in (0.5, 1) for the others. On a deadline, returns kOk with
/// the last accepted iterate and Termination::kDeadline (after phase I's first round the
/// iterate is always inside the bounds). O(m |xi|^2 + iterations F^3) time: the constraints are
/// read once, to form the normal equations.
/// Fails with kInvalidOptions, kInvalidArgument (sizes, constraints), kBadProbability,
/// kCapacityExceeded (workspace), or kNumericalFailure.
[[nodiscard]] inline Status SolveFeatureProbabilitiesBernstein(std::span<const FeatureConstraint> constraints,
                                                               std::int32_t features,
                                                               const BernsteinFeatureSolverOptions& options,
                                                               BernsteinFeatureSolverWorkspace& workspace,
                                                               std::span<double> probabilities,
                                                               FeatureProbabilitySummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  FeatureProbabilitySummary local;
  FeatureProbabilitySummary& sum = summary != nullptr ? *summary : local;
  sum = FeatureProbabilitySummary{};
  if (workspace.y.size() < static_cast<std::size_t>(features)) return Status::kCapacityExceeded;
  detail::FeatureProgram& program = workspace.program;
  IRL_RETURN_IF_ERROR(detail::ReduceFeatureProgram(constraints, features, options.weight_by_attempts, program,
                                                   probabilities));
  sum.free_features = program.free;
  sum.unexercised_features = program.unexercised;
  sum.forced_features = program.forced;
  const auto n = static_cast<std::size_t>(program.free);
  const std::span<double> nodes = workspace.nodes.first(static_cast<std::size_t>(options.degree) + 1);
  IRL_RETURN_IF_ERROR(BernsteinEntropyNodes(options.degree, options.constant, nodes));
  const detail::BernsteinForm bernstein = detail::MakeBernsteinForm(nodes, workspace.form);
  auto write_answer = [&](std::span<const double> y) {
    for (std::size_t i = 0; i < n; ++i) probabilities[static_cast<std::size_t>(program.feature_of_free[i])] = Exp(y[i]);
    sum.constraint_residual = FeatureConstraintResidual(constraints, probabilities);
  };
  if (n == 0) {
    sum.termination = Termination::kConverged;
    sum.constraint_residual = FeatureConstraintResidual(constraints, probabilities);
    return Status::kOk;
  }
  const auto m = static_cast<std::size_t>(program.constraints);
  const std::span<double> y = workspace.y.first(n);
  const std::span<double> yt = workspace.y_trial.first(n);
  const std::span<double> g = workspace.gradient.first(n);
  const std::span<double> d = workspace.step.first(n);
  const std::span<double> curv = workspace.curvature.first(n);
  const std::span<double> hess = workspace.hessian.first(n * n);
  // log targets, raised to what the bounds can reach.
  for (std::size_t j = 0; j < m; ++j) {
    const double floor = static_cast<double>(FeatureCount(program.mask[j])) * detail::kLogHalf;
    const double q = program.q[j];
    const double b = q > 0.0 ? Log(q) : floor;
    program.q[j] = b < floor ? floor : b;  // q now holds log q
  }
  // Start from the mean over each feature's constraints of log q_n / |xi_n|, in one pass over
  // the constraints (the per-feature sums go where y and y_trial will be).
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = 0.0;
    yt[i] = 0.0;
  }
  for (std::size_t j = 0; j < m; ++j) {
    const double share = program.q[j] / static_cast<double>(FeatureCount(program.mask[j]));
    for (TransitionFeatureMask bits = program.mask[j]; bits != 0; bits &= bits - 1) {
      const auto i = static_cast<std::size_t>(__builtin_ctzll(bits));
      y[i] += share;
      yt[i] += 1.0;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double guess = yt[i] > 0.0 ? y[i] / yt[i] : -0.01;
    const double lo = 0.98 * detail::kLogHalf;
    const double hi = 0.02 * detail::kLogHalf;
    y[i] = guess < lo ? lo : (guess > hi ? hi : guess);
  }
  auto expired = [&]() {
    if (!options.deadline.Expired()) return false;
    sum.termination = Termination::kDeadline;
    write_answer(y);
    return true;
  };

  // Phase I: weighted least squares in log space inside the box. The normal matrix
  // N = A^T W A and c = A^T W log q are formed once; N = R^T R by a semidefinite Cholesky
  // factorisation (a pivot that rounding leaves at zero marks a column that depends on earlier
  // ones, and its row of R is zero), and R^T d = c. Then
  //   sum_n w_n (a_n . y - log q_n)^2 = |R y - d|^2 + const,
  // so the fit, its gradient 2 R^T (R y - d) and its Hessian 2 N cost O(F^2) per evaluation
  // whatever the number of constraints, and the norm of a difference keeps the precision that
  // the large barrier weights of the last rounds need (expanding the quadratic would not).
  const std::span<double> normal = workspace.null_basis.first(n * n);
  const std::span<double> r_factor = workspace.row_basis.first(n * n);
  const std::span<double> normal_rhs = curv;           // c; curvature is unused until phase II
  const std::span<double> fit_rhs = workspace.reduced.first(n);  // d
  for (std::size_t k = 0; k < n * n; ++k) normal[k] = 0.0;
  for (std::size_t i = 0; i < n; ++i) normal_rhs[i] = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    const double wq = program.weight[j] * program.q[j];
    for (TransitionFeatureMask bits = program.mask[j]; bits != 0; bits &= bits - 1) {
      const auto a = static_cast<std::size_t>(__builtin_ctzll(bits));
      normal_rhs[a] += wq;
      for (TransitionFeatureMask other = program.mask[j]; other != 0; other &= other - 1) {
        normal[a * n + static_cast<std::size_t>(__builtin_ctzll(other))] += program.weight[j];
      }
    }
  }
  double largest_pivot = 0.0;
  for (std::size_t i = 0; i < n; ++i) largest_pivot = normal[i * n + i] > largest_pivot ? normal[i * n + i] : largest_pivot;
  for (std::size_t j = 0; j < n; ++j) {
    double pivot = normal[j * n + j];
    for (std::size_t k = 0; k < j; ++k) pivot -= r_factor[k * n + j] * r_factor[k * n + j];
    for (std::size_t i = 0; i < n; ++i) r_factor[j * n + i] = 0.0;
    fit_rhs[j] = 0.0;
    if (!(pivot > 1e-10 * largest_pivot)) continue;
    const double diagonal = Sqrt(pivot);
    r_factor[j * n + j] = diagonal;
    for (std::size_t i = j + 1; i < n; ++i) {
      double v = normal[j * n + i];
      for (std::size_t k = 0; k < j; ++k) v -= r_factor[k * n + j] * r_factor[k * n + i];
      r_factor[j * n + i] = v / diagonal;
    }
    double v = normal_rhs[j];
    for (std::size_t k = 0; k < j; ++k) v -= r_factor[k * n + j] * fit_rhs[k];
    fit_rhs[j] = v / diagonal;
  }
  auto fit_value = [&](std::span<const double> v) {
    double total = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      double r = -fit_rhs[j];
      for (std::size_t i = j; i < n; ++i) r += r_factor[j * n + i] * v[i];
      total += r * r;
    }
    return total;
  };
  double t = options.initial_barrier;
  bool fit_done = false;
  while (!fit_done) {
    ++sum.outer_iterations;
    for (;;) {
      if (expired()) return Status::kOk;
      if (sum.iterations >= options.max_iterations) {
        sum.termination = Termination::kIterationLimit;
        write_answer(y);
        return Status::kOk;
      }
      for (std::size_t k = 0; k < n * n; ++k) hess[k] = 2.0 * t * normal[k];
      for (std::size_t i = 0; i < n; ++i) {
        const double a = -y[i];
        const double b = y[i] - detail::kLogHalf;
        g[i] = -1.0 / y[i] - 1.0 / b;
        hess[i * n + i] += 1.0 / (a * a) + 1.0 / (b * b);
      }
      for (std::size_t j = 0; j < n; ++j) {
        double r = -fit_rhs[j];
        for (std::size_t i = j; i < n; ++i) r += r_factor[j * n + i] * y[i];
        const double tr = 2.0 * t * r;
        for (std::size_t i = j; i < n; ++i) g[i] += tr * r_factor[j * n + i];
      }
      if (detail::CholeskyFactor(hess, n) != Status::kOk) {
        // t is so large that 2 t A^T W A + D lost its positive definiteness to rounding: the
        // fit is as good as double precision allows.
        fit_done = true;
        break;
      }
      double decrement = 0.0;
      for (std::size_t i = 0; i < n; ++i) d[i] = -g[i];
      detail::CholeskySolve(hess, n, d);
      for (std::size_t i = 0; i < n; ++i) decrement -= g[i] * d[i];
      ++sum.iterations;
      const double phi = t * fit_value(y) + detail::Barrier(y);
      if (decrement * 0.5 <= options.newton_tolerance * (1.0 + Abs(phi))) break;
      if (!detail::TakeBarrierStep(fit_value, t, phi, decrement, y, d, yt, &sum.evaluations)) break;
    }
    if (fit_done || 2.0 * static_cast<double>(n) / t <= options.fit_tolerance) break;
    t *= options.barrier_growth;
  }

  // Null space of the constraint rows, by Gram-Schmidt: the non-zero rows of R span the same
  // space as the constraint rows (N = R^T R = A^T W A), so an orthonormal basis of the row space
  // comes from at most F rows whatever the number of constraints; then the unit vectors are
  // orthogonalised against it and against each other. The basis overwrites R in place (row j is
  // read before any row at or after it is written).
  const std::span<double> rows = r_factor;
  const std::span<double> z = workspace.null_basis.first(n * n);
  std::size_t rank = 0;
  for (std::size_t j = 0; j < n && rank < n; ++j) {
    double original = 0.0;
    for (std::size_t i = 0; i < n; ++i) original += r_factor[j * n + i] * r_factor[j * n + i];
    if (original == 0.0) continue;
    original = Sqrt(original);
    double* r = &rows[rank * n];
    if (rank != j) {
      for (std::size_t i = 0; i < n; ++i) r[i] = r_factor[j * n + i];
    }
    const double norm = detail::Orthogonalise(r, rows.data(), rank, n);
    if (norm <= 1e-9 * original) continue;
    for (std::size_t i = 0; i < n; ++i) r[i] /= norm;
    ++rank;
  }
  std::size_t nullity = 0;
  for (std::size_t e = 0; e < n && rank + nullity < n; ++e) {
    double* c = &z[nullity * n];
    for (std::size_t i = 0; i < n; ++i) c[i] = i == e ? 1.0 : 0.0;
    detail::Orthogonalise(c, rows.data(), rank, n);
    const double norm = detail::Orthogonalise(c, z.data(), nullity, n);
    if (norm <= 1e-6) continue;
    for (std::size_t i = 0; i < n; ++i) c[i] /= norm;
    ++nullity;
  }

  // Phase II: Newton over y_0 + Z w on t sum_i B(e^{y_i}) + barrier.
  const std::span<double> gz = workspace.reduced.first(n);
  auto objective = [&](std::span<const double> v) {
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double b = 0.0;
      detail::EvaluateBernstein(bernstein, Exp(v[i]), &b, nullptr, nullptr);
      total += b;
    }
    return total;
  };
  t = options.initial_barrier;
  const std::size_t dim = nullity;
  bool gap_done = false;
  while (dim > 0 && !gap_done) {
    ++sum.outer_iterations;
    for (;;) {
      if (expired()) return Status::kOk;
      if (sum.iterations >= options.max_iterations) {
        sum.termination = Termination::kIterationLimit;
        write_answer(y);
        return Status::kOk;
      }
      for (std::size_t i = 0; i < n; ++i) {
        const double p = Exp(y[i]);
        double b = 0.0;
        double b1 = 0.0;
        double b2 = 0.0;
        detail::EvaluateBernstein(bernstein, p, &b, &b1, &b2);
        const double a = -y[i];
        const double c = y[i] - detail::kLogHalf;
        g[i] = t * p * b1 - 1.0 / y[i] - 1.0 / c;
        curv[i] = t * (p * b1 + p * p * b2) + 1.0 / (a * a) + 1.0 / (c * c);
      }
      // Reduced gradient Z^T g and Hessian Z^T diag(curv) Z.
      for (std::size_t a = 0; a < dim; ++a) {
        double ga = 0.0;
        for (std::size_t i = 0; i < n; ++i) ga += z[a * n + i] * g[i];
        gz[a] = -ga;
        for (std::size_t b = 0; b <= a; ++b) {
          double h = 0.0;
          for (std::size_t i = 0; i < n; ++i) h += z[a * n + i] * curv[i] * z[b * n + i];
          hess[a * dim + b] = h;
          hess[b * dim + a] = h;
        }
      }
      if (detail::CholeskyFactor(hess.first(dim * dim), dim) != Status::kOk) {
        // Some y_i sits so close to a bound that the barrier's curvature swamps the rest in
        // double precision: no further Newton step can be computed, and none is needed.
        gap_done = true;
        break;
      }
      detail::CholeskySolve(hess.first(dim * dim), dim, gz.first(dim));
      double decrement = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        double di = 0.0;
        for (std::size_t a = 0; a < dim; ++a) di += z[a * n + i] * gz[a];
        d[i] = di;
        decrement -= g[i] * di;
      }
      ++sum.iterations;
      const double phi = t * objective(y) + detail::Barrier(y);
      if (decrement * 0.5 <= options.newton_tolerance * (1.0 + Abs(phi))) break;
      if (!detail::TakeBarrierStep(objective, t, phi, decrement, y, d, yt, &sum.evaluations)) break;
    }
    if (gap_done || 2.0 * static_cast<double>(n) / t <= options.gap_tolerance) break;
    t *= options.barrier_growth;
  }
  sum.objective = objective(y);
  sum.termination = Termination::kConverged;
  write_answer(y);
  return Status::kOk;
}

}  // namespace irl
