#pragma once
/// \file
/// Hidden Data EM (sections 4.3 and 6.3): maximum-entropy IRL when states and actions of the
/// demonstrations are hidden. Each iteration completes the hidden data in expectation under the
/// current weights (the E-step, Eq. 4.8) and then solves the MaxEnt program against those
/// expected feature counts (the M-step, Eq. 4.9), warm-started from the current weights. The
/// program is not convex, so EM runs from several random starting weights and keeps the
/// solution of highest entropy (the MaxEnt dual at the solution).

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/learning/demonstrations.hpp"
#include "irl/learning/e_step.hpp"
#include "irl/learning/gibbs.hpp"
#include "irl/learning/maxent.hpp"
#include "irl/learning/stochastic_m_step.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

/// How the E-step computes its expectation.
enum class EStepMethod : std::uint8_t {
  kEnumeration,      ///< every completion listed (exponential; small problems only)
  kForwardBackward,  ///< exact, O(L S A K) per trajectory
  kGibbs,            ///< sampled; gibbs.sampler chooses (default kBlocked; kGibbs is single-site)
};

/// How the M-step solves the MaxEnt program against the E-step's expectation.
enum class MStepMethod : std::uint8_t {
  kFullDual,    ///< SolveMaxEnt on the whole dual with `m_step` (its optimiser: L-BFGS or AEG)
  kStochastic,  ///< SolveStochasticMStep; stochastic.variant chooses SGD, SGD-Approx or SGD-Empirical
};

/// A caller-supplied M-step, for solvers that cannot live in the core (the host layer's L-BFGS
/// on Ceres). `solve(context, mdp, stats, options, workspace, weights)` minimises the MaxEnt
/// dual (EvaluateMaxEntDual) against the E-step's expected statistics `stats`, warm-started from
/// `weights` (F), and leaves its answer in `weights`. `options` is HiddenDataEmOptions::m_step
/// with `optimizer.deadline` set to the EM's deadline, and `workspace` the EM's MaxEnt workspace,
/// free for the hook to use; EM recomputes the policy of the returned weights itself afterwards.
/// A status other than kOk ends the EM run with that status. The core only stores and calls the
/// pointer: what the hook does (allocate, throw) is the caller's business, so a hook that may
/// throw must catch inside.
struct MStepHook {
  using Function = Status (*)(const void* context, const MdpView& mdp, const DemonstrationStatistics& stats,
                              const MaxEntOptions& options, MaxEntWorkspace& workspace, std::span<double> weights);
  Function solve = nullptr;
  const void* context = nullptr;  ///< passed to `solve` untouched, as Clock's context is

  [[nodiscard]] constexpr bool enabled() const { return solve != nullptr; }
};

/// A caller's function told of every complete EM iteration, for progress reports: the restart
/// (from 0), the iteration within it (from 1) and the largest weight change, which EM has just
/// compared with its tolerance. As with MStepHook the core only calls the pointer, so a function
/// that may throw must catch inside.
struct EmIterationObserver {
  using Function = void (*)(void* context, int restart, int iteration, double largest_change);
  Function notify = nullptr;
  void* context = nullptr;  ///< passed to `notify` untouched

  [[nodiscard]] constexpr bool enabled() const { return notify != nullptr; }
};

struct HiddenDataEmOptions {
  EStepMethod e_step = EStepMethod::kForwardBackward;
  int restarts = 1;                 ///< EM runs from different random weights
  int max_iterations = 30;          ///< EM iterations per restart
  double weight_tolerance = 1e-4;   ///< converged when no weight moves more than this
  double initial_weight_range = 1.0;  ///< starting weights uniform in [-range, range]
  std::uint64_t seed = 1;
  std::uint64_t max_completions = 1000000;  ///< enumeration limit per trajectory
  /// Optional mask of the states where a hidden agent can be: S entries for all trajectories,
  /// or N * S, one mask per trajectory (EStepModel::hidden_candidates).
  std::span<const std::uint8_t> hidden_candidates{};
  MStepMethod m_step_method = MStepMethod::kFullDual;
  /// The MaxEnt program of the M-step: its prior (`l2`), its policy form and, for kFullDual, its
  /// optimiser. Its optimisers' deadlines must be left unset: `deadline` below is the run's.
  MaxEntOptions m_step{};
  /// For kStochastic: which SGD (`variant`), its step size, updates, refresh and policy. The
  /// prior is m_step.l2 (per step, L2PerStep), so `stochastic.l2` must stay 0; with a stationary
  /// m_step.policy, `stochastic.policy` must be kStationary too; its deadline must be unset.
  StochasticMStepOptions stochastic{};
  /// When enabled, called for every M-step instead of the one `m_step_method` names (which is
  /// then ignored); unset by default, leaving the built-in M-steps.
  MStepHook m_step_hook{};
  EmIterationObserver observer{};  ///< unset by default
  /// With nothing hidden the E-step returns the empirical counts whatever the weights, so EM's
  /// fixed point is MaxEnt IRL's solution: true solves that program once instead of iterating.
  /// false runs the EM iterations anyway (to hold the two paths against each other).
  bool complete_data_shortcut = true;
  /// For kGibbs: the sampler and its chains. Each E-step runs them from `gibbs.seed` plus the EM
  /// iteration number; `gibbs.deadline` must be unset (the run's `deadline` applies).
  GibbsOptions gibbs{};
  /// The whole run's: every E-step and M-step stops at it.
  Deadline deadline{};

  HiddenDataEmOptions() { m_step.optimizer.max_iterations = 100; }

  /// kInvalidOptions for a bad value, and for a setting given twice: a deadline inside the
  /// embedded options, a nonzero stochastic.l2, or a time-indexed SGD policy in the stationary
  /// form (each has its one source above).
  [[nodiscard]] Status Validate() const {
    if (restarts < 1 || max_iterations < 1 || !(weight_tolerance >= 0.0) || !(initial_weight_range >= 0.0)) {
      return Status::kInvalidOptions;
    }
    if (m_step.optimizer.deadline.watched() || m_step.lbfgs.deadline.watched() ||
        m_step.stationary.deadline.watched() || stochastic.deadline.watched() || gibbs.deadline.watched() ||
        stochastic.l2 != 0.0) {
      return Status::kInvalidOptions;
    }
    if (m_step.policy == MaxEntPolicy::kStationary && stochastic.policy != SgdPolicy::kStationary &&
        m_step_method == MStepMethod::kStochastic) {
      return Status::kInvalidOptions;
    }
    IRL_RETURN_IF_ERROR(stochastic.Validate());
    return m_step.Validate();
  }
};

struct HiddenDataEmWorkspace {
  MaxEntWorkspace maxent{};
  EStepWorkspace e_step{};
  GibbsWorkspace gibbs{};
  StochasticMStepWorkspace stochastic{};
  std::span<double> step_marginals{};  ///< max_length * S * A
  DemonstrationStatistics stats{};
  std::span<double> current{};   ///< F
  std::span<double> previous{};  ///< F
  std::span<double> best{};      ///< F

  /// `total_steps` and `block_length` size the Gibbs chain; pass 0 for both when no sampled
  /// E-step will be used.
  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& z, int max_length, std::int32_t total_steps = 0,
                                                   int block_length = 0) {
    return MaxEntWorkspace::Bytes(z, max_length) + EStepWorkspace::Bytes(z, max_length) +
           (total_steps > 0 ? GibbsWorkspace::Bytes(z, total_steps, max_length, block_length) : 0) +
           StochasticMStepWorkspace::Bytes(z) + ArenaBytes<double>(z.rows() * static_cast<std::size_t>(max_length)) +
           DemonstrationStatistics::Bytes(z, max_length) +
           3 * ArenaBytes<double>(static_cast<std::size_t>(z.features > 0 ? z.features : 1));
  }
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& z, int max_length, std::int32_t total_steps = 0,
                              int block_length = 0) {
    IRL_RETURN_IF_ERROR(maxent.Create(arena, z, max_length));
    IRL_RETURN_IF_ERROR(e_step.Create(arena, z, max_length));
    if (total_steps > 0) IRL_RETURN_IF_ERROR(gibbs.Create(arena, z, total_steps, max_length, block_length));
    IRL_RETURN_IF_ERROR(stochastic.Create(arena, z));
    step_marginals = arena.Allocate<double>(z.rows() * static_cast<std::size_t>(max_length));
    IRL_RETURN_IF_ERROR(stats.Create(arena, z, max_length));
    const auto f = static_cast<std::size_t>(z.features);
    current = arena.Allocate<double>(f);
    previous = arena.Allocate<double>(f);
    best = arena.Allocate<double>(f);
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }
};

struct HiddenDataEmSummary {
  int restarts_run = 0;
  int iterations = 0;            ///< EM iterations over all restarts
  int best_restart = -1;
  /// The MaxEnt dual of the kept solution against the expectation of an E-step at its weights:
  /// the entropy of its trajectory distribution where the counts are met. A negative value
  /// says they are not (no soft-max policy reaches them; see weights_at_cap).
  double best_entropy = 0.0;
  /// Of the observations under the kept weights, from that same E-step (0 for a sampled one).
  double log_likelihood = 0.0;
  /// Weights of the kept solution at the M-step's magnitude bound: the counts to match lie where
  /// no finite weights reach them (demonstrations from a deterministic expert), and the answer
  /// depends on the bound and the start. MaxEntOptions::l2 > 0 keeps them finite.
  int weights_at_cap = 0;
  int restarts_converged = 0;    ///< restarts whose weights settled within weight_tolerance
  /// kDeadline if the deadline ended the run; otherwise how the kept restart ended (kConverged,
  /// or kIterationLimit if it ran out of EM iterations).
  Termination termination = Termination::kIterationLimit;
};

/// Runs Hidden Data EM and writes the kept weights to `weights` (F). The deadline is also the E-
/// and M-steps'; when it passes, the run returns kOk and Termination::kDeadline with the weights
/// of the last complete EM iteration, or, if it passed inside an M-step, that M-step's best point
/// so far. Fails with kInvalidOptions, kInvalidArgument, kCapacityExceeded or an E- or M-step's
/// status.
[[nodiscard]] inline Status SolveHiddenDataEm(const MdpView& mdp, const TrajectoryStorage& set,
                                              const HiddenDataEmOptions& options, HiddenDataEmWorkspace& w,
                                              std::span<double> weights, HiddenDataEmSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  const auto features = static_cast<std::size_t>(mdp.num_features());
  if (weights.size() != features || set.size() == 0) return Status::kInvalidArgument;
  int horizon = 0;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const auto length = static_cast<int>(set.Trajectory(i).size());
    horizon = length > horizon ? length : horizon;
  }
  if (horizon < 1) return Status::kInvalidArgument;
  if (horizon > w.maxent.max_horizon || horizon > w.e_step.max_length) return Status::kCapacityExceeded;
  HiddenDataEmSummary local;
  HiddenDataEmSummary& sum = summary != nullptr ? *summary : local;
  sum = HiddenDataEmSummary{};
  MaxEntOptions m_step = options.m_step;
  m_step.optimizer.deadline = options.deadline;
  m_step.lbfgs.deadline = options.deadline;
  const bool stationary = m_step.policy == MaxEntPolicy::kStationary;
  if (stationary && !(mdp.discount < 1.0)) return Status::kInvalidArgument;
  const double discount = ModelDiscount(m_step, mdp);
  // The learner's policy: horizon slices, or the stationary form's one.
  const std::span<double> policy =
      w.maxent.policy.first(mdp.sizes.rows() * static_cast<std::size_t>(stationary ? 1 : horizon));
  // The policy of `x` into `policy` (and its reward into w.maxent.reward).
  auto refresh_policy = [&](std::span<const double> x) {
    IRL_RETURN_IF_ERROR(ComputeReward(mdp, x, w.maxent.reward));
    if (!stationary) {
      return SolveFiniteHorizonSoftValueIteration(mdp, w.maxent.reward, horizon, discount, w.maxent.soft,
                                                  w.maxent.values, policy);
    }
    SoftValueIterationOptions soft = m_step.stationary;
    soft.deadline = Deadline{};
    return SolveSoftValueIteration(mdp, w.maxent.reward, soft, w.maxent.soft, w.maxent.values, policy, nullptr);
  };
  // Weights at the M-step's magnitude bound (HiddenDataEmSummary::weights_at_cap).
  auto count_at_cap = [&](std::span<const double> x) {
    const double cap = options.m_step_method == MStepMethod::kFullDual
                           ? (m_step.method == MaxEntOptimizer::kLbfgs ? m_step.lbfgs.max_magnitude
                                                                       : m_step.optimizer.max_magnitude)
                           : options.stochastic.max_magnitude;
    int n = 0;
    for (const double v : x) n += Abs(v) >= 0.999 * cap ? 1 : 0;
    return n;
  };
  // Nothing hidden: the E-step returns the empirical counts whatever the weights, the program is
  // MaxEnt IRL's (convex, so restarts cannot find another solution), and with the built-in
  // M-step one solve from zero weights is exactly MaxEnt IRL (section 4.3: Eq. 4.4 reduces to
  // Eq. 2.13 when Z is empty).
  if (options.complete_data_shortcut && !HasHiddenSteps(set) &&
      options.m_step_method == MStepMethod::kFullDual && !options.m_step_hook.enabled()) {
    IRL_RETURN_IF_ERROR(ComputeDemonstrationStatistics(mdp, set, HiddenSteps::kRequireComplete, discount, w.stats));
    for (std::size_t f = 0; f < features; ++f) weights[f] = 0.0;
    OptimizerSummary m_summary;
    IRL_RETURN_IF_ERROR(SolveMaxEnt(mdp, w.stats, m_step, w.maxent, weights, &m_summary));
    sum.restarts_run = 1;
    sum.iterations = 1;
    sum.best_restart = 0;
    sum.restarts_converged = m_summary.termination == Termination::kConverged ? 1 : 0;
    sum.termination = m_summary.termination;
    sum.weights_at_cap = count_at_cap(weights);
    return EvaluateMaxEntDual(mdp, w.stats, m_step, weights, w.maxent, &sum.best_entropy, {});
  }
  // The E-step of options.e_step under the policy in the workspace, into w.stats (and the step
  // marginals when `marginals`); *cut says whether the deadline cut a sampled one short.
  auto e_step = [&](bool marginals, EStepOutput* out, bool* cut) {
    EStepModel model;
    model.policy = policy;
    model.hidden_candidates = options.hidden_candidates;
    model.discount = discount;
    out->stats = &w.stats;
    if (marginals) out->step_marginals = w.step_marginals.first(mdp.sizes.rows() * static_cast<std::size_t>(horizon));
    *cut = false;
    switch (options.e_step) {
      case EStepMethod::kEnumeration:
        return ExpectationByEnumeration(mdp, set, model, options.max_completions, w.e_step, *out);
      case EStepMethod::kForwardBackward:
        return ExpectationByForwardBackward(mdp, set, model, w.e_step, *out);
      case EStepMethod::kGibbs: {
        GibbsOptions gibbs = options.gibbs;  // the chains of this iteration: their seed, the run's deadline
        gibbs.seed = options.gibbs.seed + static_cast<std::uint64_t>(sum.iterations);
        gibbs.deadline = options.deadline;
        GibbsSummary gibbs_summary;
        IRL_RETURN_IF_ERROR(ExpectationByGibbs(mdp, set, model, gibbs, w.gibbs, *out, &gibbs_summary));
        *cut = gibbs_summary.termination == Termination::kDeadline;
        return Status::kOk;
      }
    }
    return Status::kInvalidOptions;
  };
  Rng rng(options.seed);
  bool have_best = false;
  bool stopped = false;
  Termination kept_termination = Termination::kIterationLimit;
  for (int r = 0; r < options.restarts && !stopped; ++r) {
    for (std::size_t f = 0; f < features; ++f) {
      w.current[f] = options.initial_weight_range * (2.0 * rng.NextDouble() - 1.0);
    }
    IRL_RETURN_IF_ERROR(refresh_policy(w.current));
    double log_likelihood = 0.0;
    bool ran = false;
    bool partial_statistics = false;  // the last E-step was cut short
    Termination ended = Termination::kIterationLimit;
    for (int it = 0; it < options.max_iterations; ++it) {
      if (options.deadline.Expired()) {
        stopped = true;
        break;
      }
      EStepOutput out;
      const bool custom = options.m_step_hook.enabled();
      const bool stochastic = !custom && options.m_step_method == MStepMethod::kStochastic;
      // A sampled E-step or an M-step that the deadline cuts short ends the run: the iteration
      // is incomplete, and a cut M-step's small move must not read as convergence.
      bool cut = false;
      IRL_RETURN_IF_ERROR(e_step(stochastic, &out, &cut));
      if (cut) {
        // The chain's statistics are partial: keep the weights of the last complete iteration.
        stopped = true;
        partial_statistics = true;
        break;
      }
      log_likelihood = out.log_likelihood;
      for (std::size_t f = 0; f < features; ++f) w.previous[f] = w.current[f];
      if (custom) {
        IRL_RETURN_IF_ERROR(options.m_step_hook.solve(options.m_step_hook.context, mdp, w.stats, m_step, w.maxent,
                                                      w.current));
        cut = options.deadline.Expired();
        // The next E-step reads the policy of the M-step's weights; the hook need not leave it.
        IRL_RETURN_IF_ERROR(refresh_policy(w.current));
      } else if (stochastic) {
        StochasticMStepOptions sgd = options.stochastic;  // with the run's deadline and prior
        sgd.deadline = options.deadline;
        sgd.l2 = L2PerStep(w.stats, m_step.l2);
        OptimizerSummary m_summary;
        IRL_RETURN_IF_ERROR(SolveStochasticMStep(mdp, out.step_marginals, w.stats.entries(), horizon, sgd,
                                                 w.maxent, w.stochastic, w.current, &m_summary));
        cut = m_summary.termination == Termination::kDeadline;
      } else {
        OptimizerSummary m_summary;
        IRL_RETURN_IF_ERROR(SolveMaxEnt(mdp, w.stats, m_step, w.maxent, w.current, &m_summary));
        cut = m_summary.termination == Termination::kDeadline;
      }
      ran = true;
      ++sum.iterations;
      if (cut) {
        // The M-step's best point so far is kept; the run ends here.
        stopped = true;
        break;
      }
      double moved = 0.0;
      for (std::size_t f = 0; f < features; ++f) {
        const double d = Abs(w.current[f] - w.previous[f]);
        moved = d > moved ? d : moved;
      }
      if (options.observer.enabled()) options.observer.notify(options.observer.context, r, it + 1, moved);
      if (moved <= options.weight_tolerance) {
        ended = Termination::kConverged;
        break;
      }
    }
    if (!ran) break;
    ++sum.restarts_run;
    if (ended == Termination::kConverged) ++sum.restarts_converged;
    if (!stopped) {
      // The restart is judged at its final weights: one more E-step under their policy, which
      // every M-step leaves in the workspace.
      EStepOutput out;
      bool cut = false;
      IRL_RETURN_IF_ERROR(e_step(false, &out, &cut));
      if (cut) {
        stopped = true;
        partial_statistics = true;
      } else {
        log_likelihood = out.log_likelihood;
      }
    }
    double entropy = 0.0;
    IRL_RETURN_IF_ERROR(EvaluateMaxEntDual(mdp, w.stats, m_step, w.current, w.maxent, &entropy, {}));
    // A restart whose last E-step was cut has its entropy from partial statistics: it is kept
    // only if no complete restart can be compared with it.
    if (!have_best || (!partial_statistics && entropy > sum.best_entropy)) {
      have_best = true;
      sum.best_entropy = entropy;
      sum.best_restart = r;
      sum.log_likelihood = log_likelihood;
      kept_termination = ended;
      for (std::size_t f = 0; f < features; ++f) w.best[f] = w.current[f];
    }
  }
  sum.termination = stopped ? Termination::kDeadline : kept_termination;
  if (!have_best) {
    // The deadline passed before one EM iteration: return the first starting point.
    for (std::size_t f = 0; f < features; ++f) weights[f] = w.current[f];
    return Status::kOk;
  }
  for (std::size_t f = 0; f < features; ++f) weights[f] = w.best[f];
  sum.weights_at_cap = count_at_cap(weights);
  // Leave the kept solution's policy in the workspace.
  return refresh_policy(weights);
}

}  // namespace irl
