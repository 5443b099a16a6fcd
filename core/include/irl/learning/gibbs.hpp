#pragma once
/// \file
/// Sampled E-steps of Hidden Data EM (Monte-Carlo EM; sections 4.3.2 and 6.3): a Gibbs chain
/// over the hidden states and actions of every demonstration, whose samples' feature counts
/// estimate the expectation of Eq. 4.8.
///
/// Samplers (section 6.3, "Gibbs Sampling" and "Blocked Gibbs Sampling"):
/// - kGibbs: one node at a time from its Markov-blanket conditional,
///     Pr(s_t | MB) ~ T(s_{t-1}, a_{t-1}, s_t) T(s_t, a_t, s_{t+1}) pi_t(a_t | s_t),
///     Pr(a_t | MB) ~ T(s_t, a_t, s_{t+1}) pi_t(a_t | s_t);
/// - kBlocked: a step's state and action as one block;
/// - kMultiStepBlocked: `block_length` consecutive steps as one block, drawn exactly by
///   forward filtering and backward sampling inside the block with its neighbours fixed.
///
/// Every draw is integer-sampled: the conditional weights are quantised to 31-bit cumulative
/// thresholds and compared with 31 random bits from the seeded Rng, so a chain is bit-identical
/// on every target. (`kFloat` draws from the same weights with a floating-point inverse CDF, for
/// comparison only.)
///
/// Start (`GibbsStart`). By default each chain starts, as the dissertation's, from a completion
/// drawn forward from the current policy given the observed steps: s_t from T(s_{t-1}, a_{t-1}, .)
/// and a_t from pi_t(. | s_t), each restricted to what the observation allows and weighted by
/// the link to the next step when that step's state is observed (one step of look-ahead, so that
/// a draw seldom runs into an observed state it cannot reach). A draw that still reaches a dead
/// end is drawn again, up to `forward_attempts` times; a trajectory whose draws all fail starts
/// from an exact posterior draw instead, and `GibbsSummary::exact_starts` counts them. The
/// forward start is not a posterior draw, so burn-in and the moves are what bring the chain to
/// the posterior. `kExactDraw` starts every chain from an exact posterior draw (forward
/// filtering, backward sampling over the whole trajectory): the chain then starts in its
/// stationary distribution, and the moves only decorrelate.
///
/// Stopping rule (section 6.3): a chain runs until the running mean of the sampled feature
/// counts has moved by less than `tolerance` (max-norm, relative to 1 + |mean|) at each of the
/// last `steady_samples` samples; that mean joins a mean of means, and chains are repeated until
/// the mean of means moves by less than `tolerance` or `max_chains` is reached.

#include <cstddef>
#include <cstdint>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/deadline.hpp"
#include "irl/core/math.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/learning/e_step.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl {

enum class GibbsSampler : std::uint8_t { kGibbs, kBlocked, kMultiStepBlocked };
enum class DrawArithmetic : std::uint8_t { kInteger, kFloat };
/// How each chain's first completion is drawn (see the file comment).
enum class GibbsStart : std::uint8_t {
  kForward,    ///< forward from the policy given the observed steps, as the dissertation
  kExactDraw,  ///< an exact posterior draw by forward filtering and backward sampling
};

struct GibbsOptions {
  GibbsSampler sampler = GibbsSampler::kBlocked;
  DrawArithmetic arithmetic = DrawArithmetic::kInteger;
  int block_length = 3;        ///< steps per block for kMultiStepBlocked
  int burn_in = 5;             ///< sweeps discarded at the start of each chain
  int steady_samples = 20;     ///< the section 6.3 window
  int max_samples = 2000;      ///< per chain
  int max_chains = 10;         ///< chains in the mean of means
  double tolerance = 1e-3;
  std::uint64_t seed = 1;
  GibbsStart start = GibbsStart::kForward;
  int forward_attempts = 100;  ///< forward draws of a trajectory before its exact start
  /// false keeps every chain at its starting completion: a diagnostic that shows what the moves
  /// contribute (the estimate is then the start's distribution, not the posterior).
  bool moves = true;
  Deadline deadline{};

  [[nodiscard]] Status Validate() const {
    const bool ok = block_length >= 1 && burn_in >= 0 && steady_samples >= 1 && max_samples >= steady_samples &&
                    max_chains >= 1 && tolerance >= 0.0 && forward_attempts >= 1;
    return ok ? Status::kOk : Status::kInvalidOptions;
  }
};

struct GibbsSummary {
  int chains = 0;
  int samples = 0;          ///< kept samples over all chains
  std::uint64_t node_draws = 0;  ///< hidden states and actions drawn (a block counts each of its nodes)
  /// Chain starts of one trajectory that fell back to an exact draw (GibbsStart::kForward only).
  int exact_starts = 0;
  Termination termination = Termination::kIterationLimit;
};

/// Chain state and scratch, sized for the demonstrations and the MDP.
struct GibbsWorkspace {
  std::span<Step> completion{};        ///< total_steps: the chain's current completed trajectories
  std::span<double> sample_counts{};   ///< F
  std::span<double> chain_mean{};      ///< F
  std::span<double> mean_of_means{};   ///< F
  std::span<double> previous{};        ///< F
  std::span<double> marginal_counts{}; ///< max_length * S * A (sample frequencies)
  std::span<double> start_counts{};    ///< max_length * S (first states by entry slice)
  std::span<double> weights{};         ///< candidates (max(S, K) * A)
  std::span<std::int32_t> candidates{};  ///< candidates as row indices s * A + a
  std::span<std::uint32_t> thresholds{}; ///< candidates
  std::span<double> block_alpha{};     ///< max(max_length, block_length) * S * A
  std::span<double> block_message{};   ///< S
  Rng rng{};
  std::int32_t step_capacity = 0;
  int max_length = 0;
  int block_capacity = 0;

  [[nodiscard]] static constexpr std::size_t Bytes(const MdpSizes& z, std::int32_t total_steps, int max_length,
                                                   int block_length) {
    const std::size_t rows = z.rows();
    const auto features = static_cast<std::size_t>(z.features > 0 ? z.features : 1);
    const std::size_t largest = CandidateCapacity(z);
    return ArenaBytes<Step>(static_cast<std::size_t>(total_steps)) + 4 * ArenaBytes<double>(features) +
           ArenaBytes<double>(rows * static_cast<std::size_t>(max_length)) +
           ArenaBytes<double>(static_cast<std::size_t>(z.states) * static_cast<std::size_t>(max_length)) +
           ArenaBytes<double>(largest) +
           ArenaBytes<std::int32_t>(largest) + ArenaBytes<std::uint32_t>(largest) +
           ArenaBytes<double>(rows * static_cast<std::size_t>(max_length > block_length ? max_length : block_length)) +
           ArenaBytes<double>(static_cast<std::size_t>(z.states));
  }
  [[nodiscard]] Status Create(Arena& arena, const MdpSizes& z, std::int32_t total_steps, int length_capacity,
                              int block_length) {
    const std::size_t rows = z.rows();
    const auto features = static_cast<std::size_t>(z.features);
    const std::size_t largest = CandidateCapacity(z);
    completion = arena.Allocate<Step>(static_cast<std::size_t>(total_steps));
    sample_counts = arena.Allocate<double>(features);
    chain_mean = arena.Allocate<double>(features);
    mean_of_means = arena.Allocate<double>(features);
    previous = arena.Allocate<double>(features);
    marginal_counts = arena.Allocate<double>(rows * static_cast<std::size_t>(length_capacity));
    start_counts = arena.Allocate<double>(static_cast<std::size_t>(z.states) * static_cast<std::size_t>(length_capacity));
    weights = arena.Allocate<double>(largest);
    candidates = arena.Allocate<std::int32_t>(largest);
    thresholds = arena.Allocate<std::uint32_t>(largest);
    const int block_rows = length_capacity > block_length ? length_capacity : block_length;
    block_alpha = arena.Allocate<double>(rows * static_cast<std::size_t>(block_rows));
    block_message = arena.Allocate<double>(static_cast<std::size_t>(z.states));
    step_capacity = total_steps;
    max_length = length_capacity;
    block_capacity = block_rows;
    return arena.failed() ? Status::kCapacityExceeded : Status::kOk;
  }

 private:
  static constexpr std::size_t CandidateCapacity(const MdpSizes& z) {
    const auto s = static_cast<std::size_t>(z.states);
    const auto k = static_cast<std::size_t>(z.successors);
    return (s > k ? s : k) * static_cast<std::size_t>(z.actions);
  }
};

namespace detail {

/// Draws an index in [0, n) with probability proportional to weights[0..n); -1 if all are 0.
inline int DrawWeighted(std::span<const double> weights, std::size_t n, DrawArithmetic arithmetic,
                        std::span<std::uint32_t> thresholds, Rng& rng) {
  if (n == 0) return -1;
  if (n == 1) return weights[0] > 0.0 ? 0 : -1;
  if (arithmetic == DrawArithmetic::kFloat) {
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i) total += weights[i];
    if (!(total > 0.0)) return -1;
    double u = rng.NextDouble() * total;
    std::size_t last = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (weights[i] <= 0.0) continue;
      last = i;
      if (u < weights[i]) return static_cast<int>(i);
      u -= weights[i];
    }
    return static_cast<int>(last);
  }
  if (QuantiseWeights(weights.first(n), thresholds.first(n)) != Status::kOk) return -1;
  return static_cast<int>(SampleQuantised(std::span<const std::uint32_t>(thresholds).first(n), rng));
}

/// The factors of the chain around step t of one trajectory.
struct ChainView {
  const MdpView* mdp;
  std::span<const double> policy;
  std::span<const double> start;
  std::span<const std::uint8_t> candidates_mask;
  std::span<const Step> observed;  ///< the trajectory as observed
  std::span<Step> current;         ///< its current completion
  double action_floor;
  std::size_t to_go;               ///< steps to go at its first step (StepsToGo)

  [[nodiscard]] double Pi(std::size_t t, std::int32_t s, std::int32_t a) const {
    return ActionWeight(*mdp, PolicyAt(*mdp, policy, to_go, t), mdp->Row(s, a), action_floor);
  }
  /// Weight of s_t = s given the previous step (or the start distribution at t = 0).
  [[nodiscard]] double Incoming(std::size_t t, std::int32_t s) const {
    if (t == 0) return StartWeight(start, observed[0], static_cast<std::size_t>(s));
    const Step& p = current[t - 1];
    return mdp->Transition(p.state, p.action, s);
  }
  /// Weight of the next state given (s, a) at t (1 at the last step).
  [[nodiscard]] double Outgoing(std::size_t t, std::int32_t s, std::int32_t a) const {
    if (t + 1 >= current.size()) return 1.0;
    return mdp->Transition(s, a, current[t + 1].state);
  }
};

/// Lists the candidate values of s_t: the successors of the previous step (t > 0), or every
/// state with start weight (t = 0), that the observation allows. Returns how many.
inline std::size_t CandidateStates(const ChainView& c, std::size_t t, std::span<std::int32_t> out) {
  const MdpView& mdp = *c.mdp;
  const Step& y = c.observed[t];
  std::size_t n = 0;
  auto allowed = [&](std::int32_t s) {
    if (y.state_observed()) return s == y.state;
    return c.candidates_mask.empty() || c.candidates_mask[static_cast<std::size_t>(s)] != 0;
  };
  if (t == 0) {
    for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
      if (c.Incoming(0, s) > 0.0 && allowed(s)) out[n++] = s;
    }
    return n;
  }
  const Step& p = c.current[t - 1];
  for (int k = 0; k < mdp.SuccessorCount(p.state, p.action); ++k) {
    const std::int32_t s = mdp.Next(p.state, p.action, k);
    if (!allowed(s)) continue;
    bool seen = false;
    for (std::size_t j = 0; j < n; ++j) seen = seen || out[j] == s;
    if (!seen) out[n++] = s;
  }
  return n;
}

}  // namespace detail

/// Runs the sampled E-step and fills `out` like the exact E-steps (log_likelihood is set to 0:
/// a chain does not estimate it). Each chain starts as `options.start` says (see the file
/// comment), then burns in and samples. A deadline that passes before the first kept sample
/// leaves one sample, the chain's current completion (its start after the burn-in moves), with
/// Termination::kDeadline and samples 1. Fails with kInvalidOptions, kInvalidArgument,
/// kCapacityExceeded, or kNumericalFailure when some observation has probability 0 under the
/// model.
[[nodiscard]] inline Status ExpectationByGibbs(const MdpView& mdp, const TrajectoryStorage& set,
                                               const EStepModel& model, const GibbsOptions& options,
                                               GibbsWorkspace& w, EStepOutput& out, GibbsSummary* summary) {
  IRL_RETURN_IF_ERROR(options.Validate());
  int horizon = 0;
  IRL_RETURN_IF_ERROR(detail::BeginEStep(mdp, set, model, out, &horizon));
  if (horizon > w.max_length || set.total_steps() > w.step_capacity ||
      (options.sampler == GibbsSampler::kMultiStepBlocked && options.block_length > w.block_capacity)) {
    return Status::kCapacityExceeded;
  }
  GibbsSummary local;
  GibbsSummary& sum = summary != nullptr ? *summary : local;
  sum = GibbsSummary{};
  const auto features = static_cast<std::size_t>(mdp.num_features());
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = mdp.num_actions();
  const std::size_t rows = mdp.sizes.rows();
  const std::span<const double> mu0 = model.start.empty() ? mdp.initial : model.start;
  const double share = 1.0 / static_cast<double>(set.size());
  w.rng.Seed(options.seed);

  const Step* first_step = set.Trajectory(0).data();
  auto chain = [&](std::int32_t i) {
    // Trajectories are stored back to back, so a trajectory's offset is its distance from the first.
    const std::span<const Step> y = set.Trajectory(i);
    const auto begin = static_cast<std::size_t>(y.data() - first_step);
    return detail::ChainView{&mdp,
                             model.policy,
                             mu0,
                             detail::CandidatesFor(model.hidden_candidates, i, states),
                             y,
                             w.completion.subspan(begin, y.size()),
                             model.action_floor,
                             StepsToGo(mdp, y, static_cast<std::size_t>(horizon))};
  };

  // Samples the state of step t (action fixed); returns false if no value has positive weight.
  auto draw_state = [&](const detail::ChainView& c, std::size_t t) {
    const std::size_t n = detail::CandidateStates(c, t, w.candidates);
    const std::int32_t a = c.current[t].action;
    for (std::size_t j = 0; j < n; ++j) {
      const std::int32_t s = w.candidates[j];
      w.weights[j] = mdp.IsApplicable(s, a)
                         ? c.Incoming(t, s) * c.Pi(t, s, a) * c.Outgoing(t, s, a)
                         : 0.0;
    }
    ++sum.node_draws;
    const int k = detail::DrawWeighted(w.weights, n, options.arithmetic, w.thresholds, w.rng);
    if (k < 0) return false;
    c.current[t].state = w.candidates[static_cast<std::size_t>(k)];
    return true;
  };
  auto draw_action = [&](const detail::ChainView& c, std::size_t t) {
    const std::int32_t s = c.current[t].state;
    for (std::int32_t a = 0; a < actions; ++a) {
      w.weights[static_cast<std::size_t>(a)] =
          mdp.IsApplicable(s, a) ? c.Pi(t, s, a) * c.Outgoing(t, s, a) : 0.0;
    }
    ++sum.node_draws;
    const int k = detail::DrawWeighted(w.weights, static_cast<std::size_t>(actions), options.arithmetic,
                                       w.thresholds, w.rng);
    if (k < 0) return false;
    c.current[t].action = k;
    return true;
  };
  auto draw_pair = [&](const detail::ChainView& c, std::size_t t) {
    const std::size_t n_states = detail::CandidateStates(c, t, w.candidates);
    // Expand to (state, action) candidates, in place from the back.
    std::size_t n = 0;
    for (std::size_t j = n_states; j-- > 0;) {
      const std::int32_t s = w.candidates[j];
      for (std::int32_t a = actions; a-- > 0;) {
        const std::size_t slot = j * static_cast<std::size_t>(actions) + static_cast<std::size_t>(a);
        w.candidates[slot] = static_cast<std::int32_t>(mdp.Row(s, a));
        w.weights[slot] = mdp.IsApplicable(s, a) ? c.Incoming(t, s) * c.Pi(t, s, a) * c.Outgoing(t, s, a) : 0.0;
      }
    }
    n = n_states * static_cast<std::size_t>(actions);
    sum.node_draws += 2;
    const int k = detail::DrawWeighted(w.weights, n, options.arithmetic, w.thresholds, w.rng);
    if (k < 0) return false;
    const auto row = static_cast<std::size_t>(w.candidates[static_cast<std::size_t>(k)]);
    c.current[t].state = static_cast<std::int32_t>(row / static_cast<std::size_t>(actions));
    c.current[t].action = static_cast<std::int32_t>(row % static_cast<std::size_t>(actions));
    return true;
  };
  // Draws steps [b, e) jointly: forward filtering from the fixed step b - 1 (or mu0), backward
  // sampling ending in the fixed state at e.
  // `bind_end`: weigh the link to the state at e even when that state is hidden (false for the
  // initial draw, where the state at e is not yet drawn).
  auto draw_block = [&](const detail::ChainView& c, std::size_t b, std::size_t e, bool bind_end) {
    for (std::size_t t = b; t < e; ++t) {
      double* alpha = w.block_alpha.data() + (t - b) * rows;
      if (t == b) {
        for (std::size_t s = 0; s < states; ++s) w.block_message[s] = c.Incoming(t, static_cast<std::int32_t>(s));
      } else {
        detail::PushStateActionMass(mdp, alpha - rows, w.block_message.first(states));
      }
      double total = 0.0;
      for (std::size_t row = 0; row < rows; ++row) {
        const auto s = static_cast<std::int32_t>(row / static_cast<std::size_t>(actions));
        const auto a = static_cast<std::int32_t>(row % static_cast<std::size_t>(actions));
        const bool ok = w.block_message[static_cast<std::size_t>(s)] != 0.0 && mdp.IsApplicable(s, a) &&
                        detail::Consistent(c.observed[t], s, a, c.candidates_mask);
        alpha[row] = ok ? w.block_message[static_cast<std::size_t>(s)] * c.Pi(t, s, a) : 0.0;
        total += alpha[row];
      }
      if (!(total > 0.0)) return false;
      for (std::size_t row = 0; row < rows; ++row) alpha[row] /= total;
    }
    // Backward sampling: the last block step weighs its link to the fixed state at e.
    for (std::size_t t = e; t-- > b;) {
      const double* alpha = w.block_alpha.data() + (t - b) * rows;
      std::size_t n = 0;
      for (std::size_t row = 0; row < rows; ++row) {
        if (alpha[row] == 0.0) continue;
        const auto s = static_cast<std::int32_t>(row / static_cast<std::size_t>(actions));
        const auto a = static_cast<std::int32_t>(row % static_cast<std::size_t>(actions));
        const bool linked = t + 1 < c.current.size() && (t + 1 < e || bind_end || c.observed[t + 1].state_observed());
        const double link = linked ? mdp.Transition(s, a, c.current[t + 1].state) : 1.0;
        if (link == 0.0) continue;
        w.candidates[n] = static_cast<std::int32_t>(row);
        w.weights[n] = alpha[row] * link;
        ++n;
      }
      sum.node_draws += (c.observed[t].state_observed() ? 0u : 1u) + (c.observed[t].action_observed() ? 0u : 1u);
      const int k = detail::DrawWeighted(w.weights, n, options.arithmetic, w.thresholds, w.rng);
      if (k < 0) return false;
      const auto row = static_cast<std::size_t>(w.candidates[static_cast<std::size_t>(k)]);
      c.current[t].state = static_cast<std::int32_t>(row / static_cast<std::size_t>(actions));
      c.current[t].action = static_cast<std::int32_t>(row % static_cast<std::size_t>(actions));
    }
    return true;
  };

  // Draws trajectory c's hidden values forward from the policy given its observed steps (see
  // the file comment); false at a dead end, with the completion partly drawn.
  auto draw_forward = [&](const detail::ChainView& c) {
    const std::size_t length = c.current.size();
    for (std::size_t t = 0; t < length; ++t) {
      const Step& y = c.observed[t];
      const bool last = t + 1 == length;
      const bool next_seen = !last && c.observed[t + 1].state_observed();
      // The weight of (s, a) at t from what follows: the link to an observed next state, or
      // 0 for an exit when the trajectory goes on.
      auto ahead = [&](std::int32_t s, std::int32_t a) {
        if (last) return 1.0;
        if (next_seen) return mdp.Transition(s, a, c.observed[t + 1].state);
        return mdp.IsExit(s, a) ? 0.0 : 1.0;
      };
      auto action_mass = [&](std::int32_t s) {
        double m = 0.0;
        for (std::int32_t a = 0; a < actions; ++a) {
          if (mdp.IsApplicable(s, a) && (!y.action_observed() || a == y.action)) m += c.Pi(t, s, a) * ahead(s, a);
        }
        return m;
      };
      if (!y.state_observed()) {
        const std::size_t n = detail::CandidateStates(c, t, w.candidates);
        for (std::size_t j = 0; j < n; ++j) {
          const std::int32_t s = w.candidates[j];
          w.weights[j] = c.Incoming(t, s) * action_mass(s);
        }
        ++sum.node_draws;
        const int k = detail::DrawWeighted(w.weights, n, options.arithmetic, w.thresholds, w.rng);
        if (k < 0) return false;
        c.current[t].state = w.candidates[static_cast<std::size_t>(k)];
      } else if (t > 0 && c.Incoming(t, y.state) == 0.0) {
        return false;
      }
      const std::int32_t s = c.current[t].state;
      if (!y.action_observed()) {
        for (std::int32_t a = 0; a < actions; ++a) {
          w.weights[static_cast<std::size_t>(a)] = mdp.IsApplicable(s, a) ? c.Pi(t, s, a) * ahead(s, a) : 0.0;
        }
        ++sum.node_draws;
        const int k = detail::DrawWeighted(w.weights, static_cast<std::size_t>(actions), options.arithmetic,
                                           w.thresholds, w.rng);
        if (k < 0) return false;
        c.current[t].action = k;
      } else if (ahead(s, y.action) == 0.0) {
        return false;
      }
    }
    return true;
  };
  // Draws every chain's first completion (GibbsStart); false if some observation is impossible.
  auto start_chain = [&]() {
    for (std::int32_t i = 0; i < set.size(); ++i) {
      const detail::ChainView c = chain(i);
      bool any_hidden = false;
      for (const Step& y : c.observed) any_hidden = any_hidden || !y.state_observed() || !y.action_observed();
      if (!any_hidden) continue;
      if (options.start == GibbsStart::kForward) {
        bool drawn = false;
        for (int attempt = 0; attempt < options.forward_attempts && !drawn; ++attempt) drawn = draw_forward(c);
        if (drawn) continue;
        ++sum.exact_starts;
      }
      if (!draw_block(c, 0, c.current.size(), false)) return false;
    }
    return true;
  };

  // Placeholders for the hidden values; the first sweep replaces them.
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const detail::ChainView c = chain(i);
    for (std::size_t t = 0; t < c.current.size(); ++t) {
      c.current[t] = c.observed[t];
      if (!c.current[t].state_observed() || !c.current[t].action_observed()) {
        // Placeholder values, replaced below; the first applicable pair of some allowed state.
        std::int32_t s = c.current[t].state_observed() ? c.current[t].state : 0;
        if (!c.current[t].state_observed() && !c.candidates_mask.empty()) {
          while (static_cast<std::size_t>(s) + 1 < states && c.candidates_mask[static_cast<std::size_t>(s)] == 0) ++s;
        }
        std::int32_t a = c.current[t].action_observed() ? c.current[t].action : 0;
        while (a + 1 < actions && !mdp.IsApplicable(s, a)) ++a;
        c.current[t] = Step{s, a};
      }
    }
  }
  std::size_t sweeps = 0;
  // One sweep of moves over every hidden node; false if some observation is impossible.
  auto sweep = [&]() {
    ++sweeps;
    if (!options.moves) return true;
    for (std::int32_t i = 0; i < set.size(); ++i) {
      const detail::ChainView c = chain(i);
      const std::size_t length = c.current.size();
      if (options.sampler == GibbsSampler::kMultiStepBlocked) {
        const auto block = static_cast<std::size_t>(options.block_length);
        // Block boundaries shift by one step each sweep so that no pair of neighbouring steps
        // is always split between two blocks.
        const std::size_t shift = sweeps % block;
        for (std::size_t b = 0; b < length;) {
          const std::size_t first_end = shift == 0 ? block : shift;
          const std::size_t e = b + (b == 0 ? first_end : block) < length ? b + (b == 0 ? first_end : block) : length;
          bool any_hidden = false;
          for (std::size_t t = b; t < e; ++t) {
            any_hidden = any_hidden || !c.observed[t].state_observed() || !c.observed[t].action_observed();
          }
          if (any_hidden && !draw_block(c, b, e, true)) return false;
          b = e;
        }
        continue;
      }
      for (std::size_t t = 0; t < length; ++t) {
        const Step& y = c.observed[t];
        const bool hide_s = !y.state_observed();
        const bool hide_a = !y.action_observed();
        if (!hide_s && !hide_a) continue;
        if (hide_s && hide_a && options.sampler == GibbsSampler::kBlocked) {
          if (!draw_pair(c, t)) return false;
          continue;
        }
        // Single-site moves keep the current value when no alternative has weight.
        if (hide_s) (void)draw_state(c, t);
        if (hide_a) (void)draw_action(c, t);
      }
    }
    return true;
  };
  auto accumulate = [&](bool record) {
    for (std::size_t f = 0; f < features; ++f) w.sample_counts[f] = 0.0;
    for (std::int32_t i = 0; i < set.size(); ++i) {
      const detail::ChainView c = chain(i);
      const std::size_t length = c.current.size();
      const std::size_t first_slice = static_cast<std::size_t>(horizon) - c.to_go;
      double discount = 1.0;
      for (std::size_t t = 0; t < length; ++t) {
        const std::size_t row = mdp.Row(c.current[t].state, c.current[t].action);
        for (std::size_t f = 0; f < features; ++f) {
          w.sample_counts[f] += share * discount * mdp.features[row * features + f];
        }
        if (record) {
          w.marginal_counts[(first_slice + t) * rows + row] += share;
          if (t == 0) w.start_counts[first_slice * states + static_cast<std::size_t>(c.current[0].state)] += share;
        }
        discount *= model.discount;
      }
    }
  };

  for (double& m : w.marginal_counts) m = 0.0;
  for (double& m : w.start_counts) m = 0.0;
  for (std::size_t f = 0; f < features; ++f) w.mean_of_means[f] = 0.0;
  int kept = 0;
  bool stop = false;
  sum.termination = Termination::kIterationLimit;
  for (int chain_index = 0; chain_index < options.max_chains && !stop; ++chain_index) {
    // Each chain starts afresh: in sparse MDPs single-site and short-block moves cannot always
    // cross between completions (the chain is then not ergodic), and the mean of means over
    // independently started chains averages over where they start.
    if (!start_chain()) return Status::kNumericalFailure;
    for (int b = 0; b < options.burn_in; ++b) {
      if (!sweep()) return Status::kNumericalFailure;
    }
    for (std::size_t f = 0; f < features; ++f) w.chain_mean[f] = 0.0;
    int steady = 0;
    int n = 0;
    while (n < options.max_samples) {
      if (options.deadline.Expired()) {
        sum.termination = Termination::kDeadline;
        stop = true;
        break;
      }
      if (!sweep()) return Status::kNumericalFailure;
      accumulate(true);
      ++n;
      ++kept;
      double moved = 0.0;
      for (std::size_t f = 0; f < features; ++f) {
        const double updated = w.chain_mean[f] + (w.sample_counts[f] - w.chain_mean[f]) / static_cast<double>(n);
        const double d = Abs(updated - w.chain_mean[f]) / (1.0 + Abs(updated));
        moved = d > moved ? d : moved;
        w.chain_mean[f] = updated;
      }
      steady = (n > 1 && moved < options.tolerance) ? steady + 1 : 0;
      if (steady >= options.steady_samples) break;
    }
    if (n == 0) break;
    ++sum.chains;
    double moved = 0.0;
    for (std::size_t f = 0; f < features; ++f) {
      w.previous[f] = w.mean_of_means[f];
      w.mean_of_means[f] += (w.chain_mean[f] - w.mean_of_means[f]) / static_cast<double>(sum.chains);
      const double d = Abs(w.mean_of_means[f] - w.previous[f]) / (1.0 + Abs(w.mean_of_means[f]));
      moved = d > moved ? d : moved;
    }
    if (sum.chains >= 2 && moved < options.tolerance) {
      sum.termination = Termination::kConverged;
      stop = true;
    }
  }
  if (kept == 0) {
    // The deadline passed before the first kept sample: the current completion is still a draw
    // from the posterior, so it is the one sample rather than no estimate at all.
    accumulate(true);
    for (std::size_t f = 0; f < features; ++f) w.mean_of_means[f] = w.sample_counts[f];
    kept = 1;
    sum.chains = 1;
  }
  sum.samples = kept;
  DemonstrationStatistics& stats = *out.stats;
  for (std::size_t f = 0; f < features; ++f) stats.feature_counts[f] = w.mean_of_means[f];
  const double inverse = 1.0 / static_cast<double>(kept);
  for (std::size_t k = 0; k < static_cast<std::size_t>(horizon); ++k) {
    for (std::size_t s = 0; s < states; ++s) {
      const double p = w.start_counts[k * states + s] * inverse;
      stats.entry[k * states + s] = p;
      stats.start[s] += p;  // cleared by BeginEStep
    }
  }
  if (!out.step_marginals.empty()) {
    for (std::size_t i = 0; i < static_cast<std::size_t>(horizon) * rows; ++i) {
      out.step_marginals[i] = w.marginal_counts[i] * inverse;
    }
  }
  out.log_likelihood = 0.0;
  return Status::kOk;
}

}  // namespace irl
