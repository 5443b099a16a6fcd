#pragma once
/// \file
/// The multi-agent forward-backward algorithm (Eqs. 6.12 and 6.13 of Bogert's dissertation): the
/// exact posterior of one joint trajectory's hidden states and actions under the interacting
/// model of irl/multi/interaction.hpp, by dynamic programming over the joint chain.
///
/// The chain. Its variable at step t is Z_t = (every agent's state, every agent's interaction
/// step k^i_t (-1 when not interacting), which pairs are engaged), after the interaction rule
/// has run at t. Given Z_t the agents' actions at t are independent (each agent's policy, or its
/// equilibrium strategy's action while interacting, plus the action floor), and Z_{t+1} follows
/// from Z_t and the new states by the rule, deterministically. So the actions are summed out of
/// the messages, agent by agent, and enter again only in the per-agent marginals:
///   w^i(s') = sum_a Pr(a | s^i_t, k^i_t) T^i(s^i_t, a, s' | k^i_t) [s' allowed at t + 1],
///   alpha_{t+1}(Z') = sum_{Z_t} alpha_t(Z_t) sum_{s' : rule(Z_t, s') = Z'} prod_i w^i(s'_i),
/// and beta likewise backwards. The dissertation's messages run over (S x A)^N; these run over
/// S^N x (length + 1)^N x 2^(N (N - 1) / 2) codes, which is the same posterior (a test compares
/// it with enumeration to rounding). The cost per step is the reachable codes times the product
/// of the agents' successor counts, so it is exact but exponential in the agents: a reference
/// for small problems (two agents on a corridor), refused by its capacity beyond.
///
/// An agent whose part has ended (t >= its length) is inactive: it takes the code's state 0 and
/// interaction step -1 and meets no one. After the last step of the longest part every agent is
/// inactive, so the chain has one more step, H, with a single code; log Pr(Y) is the sum of the
/// logs of every step's normaliser, 0 .. H.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "irl/core/arena.hpp"
#include "irl/core/math.hpp"
#include "irl/core/random.hpp"
#include "irl/core/status.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"
#include "irl/multi/interaction.hpp"

namespace irl {

/// Codes of the joint chain per step for `agents` agents, `states` states and interactions of
/// `length` steps: S^N (L + 1)^N 2^(N (N - 1) / 2); 0 when that exceeds `limit` (by default,
/// what std::size_t holds) or the arguments are out of range.
[[nodiscard]] constexpr std::size_t JointChainCodes(int agents, std::int32_t states, std::int32_t length,
                                                    std::size_t limit = std::numeric_limits<std::size_t>::max()) {
  if (agents < 2 || agents > kMaxAgents || states < 1 || length < 1) return 0;
  std::size_t total = 1;
  auto times = [&](std::size_t f) {
    if (total > limit / f) return false;
    total *= f;
    return true;
  };
  for (int i = 0; i < agents; ++i) {
    if (!times(static_cast<std::size_t>(states)) || !times(static_cast<std::size_t>(length) + 1)) return 0;
  }
  for (int p = 0; p < agents * (agents - 1) / 2; ++p) {
    if (!times(2)) return 0;
  }
  return total;
}

/// Each agent's successor lists from one code (the file comment's w^i and its terms).
struct JointSuccessorScratch {
  std::span<std::int32_t> next_state{};  ///< N x S: each agent's successor states from one code
  std::span<double> next_weight{};      ///< N x S: w^i of the file comment
  std::span<double> next_action{};      ///< N x S x A: its terms, Pr(a) T(s, a, s')
  std::span<std::int32_t> slot{};       ///< N x S: where a successor sits in the lists, -1 if not

  [[nodiscard]] static constexpr std::size_t Bytes(std::size_t n, std::size_t s, std::size_t a) {
    return 2 * ArenaBytes<std::int32_t>(n * s) + ArenaBytes<double>(n * s) + ArenaBytes<double>(n * s * a);
  }
  void Create(Arena& arena, std::size_t n, std::size_t s, std::size_t a) {
    next_state = arena.Allocate<std::int32_t>(n * s);
    slot = arena.Allocate<std::int32_t>(n * s);
    next_weight = arena.Allocate<double>(n * s);
    next_action = arena.Allocate<double>(n * s * a);
    for (std::int32_t& x : slot) x = -1;
  }
};

/// Storage of the forward-backward for one joint trajectory at a time.
struct JointForwardBackwardWorkspace {
  std::span<double> forward{};          ///< (H + 1) x codes: the scaled forward messages
  std::span<double> backward{};         ///< 2 x codes: the scaled backward messages of t and t + 1
  std::span<double> scale{};            ///< H + 1: each step's normaliser
  JointSuccessorScratch lists{};
  std::span<double> own{};              ///< N x S x A: this step's marginal of (s, a), playing its policy
  std::span<double> engaged{};          ///< N x S: this step's marginal of s, interacting
  std::size_t codes = 0;
  int horizon = 0;
  int agents = 0;

  [[nodiscard]] static constexpr std::size_t Bytes(int agents, std::int32_t states, std::int32_t actions,
                                                   std::size_t codes, int horizon) {
    const auto n = static_cast<std::size_t>(agents > 0 ? agents : 1);
    const auto s = static_cast<std::size_t>(states > 0 ? states : 1);
    const auto a = static_cast<std::size_t>(actions > 0 ? actions : 1);
    const auto h = static_cast<std::size_t>(horizon > 0 ? horizon : 0) + 1;
    const std::size_t c = codes > 0 ? codes : 1;
    return ArenaBytes<double>(h * c) + ArenaBytes<double>(2 * c) + ArenaBytes<double>(h) +
           JointSuccessorScratch::Bytes(n, s, a) + ArenaBytes<double>(n * s * a) + ArenaBytes<double>(n * s);
  }
  [[nodiscard]] Status Create(Arena& arena, int agents_, std::int32_t states, std::int32_t actions, std::size_t codes_,
                              int horizon_) {
    if (agents_ < 2 || agents_ > kMaxAgents || states < 1 || actions < 1 || codes_ < 1 || horizon_ < 1) {
      return Status::kInvalidArgument;
    }
    const auto n = static_cast<std::size_t>(agents_);
    const auto s = static_cast<std::size_t>(states);
    const auto a = static_cast<std::size_t>(actions);
    const auto h = static_cast<std::size_t>(horizon_) + 1;
    forward = arena.Allocate<double>(h * codes_);
    backward = arena.Allocate<double>(2 * codes_);
    scale = arena.Allocate<double>(h);
    lists.Create(arena, n, s, a);
    own = arena.Allocate<double>(n * s * a);
    engaged = arena.Allocate<double>(n * s);
    if (arena.failed()) return Status::kCapacityExceeded;
    codes = codes_;
    horizon = horizon_;
    agents = agents_;
    return Status::kOk;
  }
};

/// One joint trajectory and the model it is completed under.
struct JointForwardBackwardProblem {
  const InteractionModel* model = nullptr;
  std::span<const MdpView> mdps{};                      ///< one per agent, same S and A
  std::span<const std::span<const double>> policies{};  ///< per agent, S x A
  std::span<const std::int32_t> profile{};              ///< each agent's strategy at interactions
  std::span<const std::span<const Step>> parts{};       ///< each agent's part of the joint trajectory
  std::span<const std::uint8_t> candidates{};           ///< N x S: where a hidden agent may be (empty: anywhere)
  double floor = 0.0;                                   ///< added to every action probability
};

namespace detail {

/// The mixed-radix code of a joint chain variable (the file comment's Z_t).
struct JointCoder {
  std::size_t width = 0;  ///< agents
  std::size_t states = 0;
  std::size_t steps = 0;  ///< length + 1 interaction-step values, -1 .. length - 1
  std::size_t pairs = 0;

  [[nodiscard]] std::size_t Encode(const JointState& x) const {
    std::size_t code = 0;
    for (std::size_t i = 0; i < width; ++i) {
      const bool on = x.active[i];
      code = code * states + static_cast<std::size_t>(on ? x.state[i] : 0);
      code = code * steps + static_cast<std::size_t>((on ? x.interaction_step[i] : -1) + 1);
    }
    for (std::size_t i = 0; i < width; ++i) {
      for (std::size_t j = i + 1; j < width; ++j) code = code * 2 + (x.engaged[i][j] ? 1 : 0);
    }
    return code;
  }
  /// Decodes states, interaction steps and engaged pairs (not `before` or `active`).
  void Decode(std::size_t code, JointState& x) const {
    for (std::size_t i = width; i-- > 0;) {
      for (std::size_t j = width; j-- > i + 1;) {
        x.engaged[i][j] = code % 2 != 0;
        code /= 2;
      }
    }
    for (std::size_t i = width; i-- > 0;) {
      x.interaction_step[i] = static_cast<std::int32_t>(code % steps) - 1;
      code /= steps;
      x.state[i] = static_cast<std::int32_t>(code % states);
      code /= states;
    }
  }
};

/// Whether agent i's step t may have state s under the observations.
inline bool StateAllowed(const JointForwardBackwardProblem& p, std::size_t i, std::size_t t, std::int32_t s) {
  const Step& y = p.parts[i][t];
  if (y.state_observed()) return s == y.state;
  return p.candidates.empty() || p.candidates[i * static_cast<std::size_t>(p.mdps[i].sizes.states) + static_cast<std::size_t>(s)] != 0;
}

/// Pr(a | s, k) of agent i at step t (0 where the observed action differs or a is not applicable).
inline double ActionWeight(const JointForwardBackwardProblem& p, std::size_t i, std::size_t t, std::int32_t s,
                           std::int32_t k, std::int32_t a) {
  const MdpView& mdp = p.mdps[i];
  const Step& y = p.parts[i][t];
  if ((y.action_observed() && a != y.action) || !mdp.IsApplicable(s, a)) return 0.0;
  if (k >= 0) return (a == p.model->Action(p.profile[i], k) ? 1.0 : 0.0) + p.floor;
  return p.policies[i][mdp.Row(s, a)] + p.floor;
}

/// Fills agent i's successor list from its state s and interaction step k at step t (the file
/// comment's w^i and its terms); an agent inactive at t + 1 has the one entry state 0, with the
/// action weights alone. Returns the list's length.
inline std::size_t AgentSuccessors(const JointForwardBackwardProblem& p, JointSuccessorScratch& w, std::size_t i,
                                   std::size_t t, std::int32_t s, std::int32_t k) {
  const MdpView& mdp = p.mdps[i];
  const auto states = static_cast<std::size_t>(mdp.num_states());
  const auto actions = static_cast<std::size_t>(mdp.num_actions());
  const std::span<std::int32_t> next = w.next_state.subspan(i * states, states);
  const std::span<std::int32_t> slot = w.slot.subspan(i * states, states);
  const std::span<double> weight = w.next_weight.subspan(i * states, states);
  const std::span<double> terms = w.next_action.subspan(i * states * actions, states * actions);
  const std::size_t length = p.parts[i].size();
  std::size_t count = 0;
  auto entry = [&](std::int32_t to) -> std::size_t {
    const auto u = static_cast<std::size_t>(to);
    if (slot[u] < 0) {
      slot[u] = static_cast<std::int32_t>(count);
      next[count] = to;
      weight[count] = 0.0;
      for (std::size_t a = 0; a < actions; ++a) terms[count * actions + a] = 0.0;
      ++count;
    }
    return static_cast<std::size_t>(slot[u]);
  };
  const bool last = t + 1 >= length;
  if (!last && mdp.IsTerminal(s)) return 0;  // an episode does not go on from a terminal state
  const double completion = p.model->completion;
  for (std::size_t a = 0; a < actions; ++a) {
    const auto action = static_cast<std::int32_t>(a);
    const double pa = ActionWeight(p, i, t, s, k, action);
    if (!(pa > 0.0)) continue;
    if (last) {
      const std::size_t m = entry(0);
      terms[m * actions + a] += pa;
      weight[m] += pa;
      continue;
    }
    const double moves = k >= 0 ? completion : 1.0;
    for (int q = 0; q < mdp.SuccessorCount(s, action); ++q) {
      const std::int32_t to = mdp.Next(s, action, q);
      const double pt = moves * mdp.Probability(s, action, q);
      if (!(pt > 0.0) || !StateAllowed(p, i, t + 1, to)) continue;
      const std::size_t m = entry(to);
      terms[m * actions + a] += pa * pt;
      weight[m] += pa * pt;
    }
    if (k >= 0 && completion < 1.0 && StateAllowed(p, i, t + 1, s)) {
      const std::size_t m = entry(s);
      terms[m * actions + a] += pa * (1.0 - completion);
      weight[m] += pa * (1.0 - completion);
    }
  }
  for (std::size_t m = 0; m < count; ++m) slot[static_cast<std::size_t>(next[m])] = -1;
  // Drop entries whose weight is 0 (cannot happen above, but keep the lists clean).
  std::size_t kept = 0;
  for (std::size_t m = 0; m < count; ++m) {
    if (!(weight[m] > 0.0)) continue;
    next[kept] = next[m];
    weight[kept] = weight[m];
    for (std::size_t a = 0; a < actions; ++a) terms[kept * actions + a] = terms[m * actions + a];
    ++kept;
  }
  return kept;
}

/// For the code `code` of step t: every successor code of step t + 1 with its weight
/// prod_i w^i, and the chosen list entries, passed to visit(next_code, weight, choice).
template <class Visit>
inline void ForEachSuccessor(const JointForwardBackwardProblem& p, JointSuccessorScratch& w,
                             const JointCoder& coder, std::size_t t, std::size_t code, std::size_t* counts,
                             Visit&& visit) {
  const std::size_t n = coder.width;
  const auto states = static_cast<std::size_t>(p.mdps[0].num_states());
  JointState now;
  coder.Decode(code, now);
  for (std::size_t i = 0; i < n; ++i) {
    const bool active = t < p.parts[i].size();
    counts[i] = active ? AgentSuccessors(p, w, i, t, now.state[i], now.interaction_step[i]) : 1;
    if (!active) {  // already ended: one entry of weight 1
      w.next_state[i * states] = 0;
      w.next_weight[i * states] = 1.0;
    }
    if (counts[i] == 0) return;
  }
  std::size_t choice[kMaxAgents]{};
  for (;;) {
    JointState x;
    double weight = 1.0;
    for (std::size_t i = 0; i < n; ++i) {
      const bool was = t < p.parts[i].size();
      x.active[i] = t + 1 < p.parts[i].size();
      x.before[i] = was ? now.state[i] : kHidden;
      x.state[i] = w.next_state[i * states + choice[i]];
      std::int32_t k = was ? now.interaction_step[i] : -1;
      if (k >= 0 && ++k >= p.model->length) k = -1;
      x.interaction_step[i] = x.active[i] ? k : -1;
      for (std::size_t j = i + 1; j < n; ++j) x.engaged[i][j] = now.engaged[i][j];
      weight *= w.next_weight[i * states + choice[i]];
    }
    StartInteractions(*p.model, x);
    visit(coder.Encode(x), weight, static_cast<const std::size_t*>(choice));
    std::size_t i = n;
    while (i-- > 0) {
      if (++choice[i] < counts[i]) break;
      choice[i] = 0;
    }
    if (i == static_cast<std::size_t>(-1)) return;
  }
}

}  // namespace detail

/// The exact posterior of one joint trajectory (the file comment's model). Calls
/// visit(agent, t, own, engaged) once for each agent's step t, from the last step back to the
/// first: own[s A + a] is the posterior probability that the agent was in s, took a and was
/// not interacting, engaged[s] that it was in s and interacting. *log_likelihood is
/// log Pr(Y), the probability of the observations under the model; with `smooth` false only the
/// forward pass runs (log Pr(Y), no marginals). Fails with kInvalidArgument
/// on sizes, kCapacityExceeded when the parts are longer than the workspace's horizon or the
/// codes more than its, kNumericalFailure when the observations have probability 0.
/// O(H codes prod_i successors_i (N^2 + A)).
template <class Visit>
[[nodiscard]] Status JointForwardBackward(const JointForwardBackwardProblem& p, JointForwardBackwardWorkspace& w,
                                          double* log_likelihood, Visit&& visit, bool smooth = true) {
  *log_likelihood = 0.0;
  if (p.model == nullptr) return Status::kInvalidArgument;
  const auto n = static_cast<std::size_t>(p.model->agents);
  if (n < 2 || n > static_cast<std::size_t>(kMaxAgents) || p.mdps.size() != n || p.policies.size() != n ||
      p.profile.size() != n || p.parts.size() != n || static_cast<int>(n) != w.agents) {
    return Status::kInvalidArgument;
  }
  const std::int32_t states = p.mdps[0].num_states();
  const std::int32_t actions = p.mdps[0].num_actions();
  const auto s_count = static_cast<std::size_t>(states);
  const auto a_count = static_cast<std::size_t>(actions);
  if (w.lists.next_state.size() < n * s_count || w.lists.next_action.size() < n * s_count * a_count ||
      w.own.size() < n * s_count * a_count || w.engaged.size() < n * s_count ||
      (!p.candidates.empty() && p.candidates.size() != n * s_count)) {
    return Status::kInvalidArgument;
  }
  std::size_t horizon = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (p.mdps[i].num_states() != states || p.mdps[i].num_actions() != actions ||
        p.policies[i].size() != p.mdps[i].sizes.rows() || p.parts[i].empty() || p.profile[i] < 0 ||
        p.profile[i] >= p.model->strategies()) {
      return Status::kInvalidArgument;
    }
    for (const Step& y : p.parts[i]) {
      if ((y.state_observed() && (y.state < 0 || y.state >= states)) ||
          (y.action_observed() && (y.action < 0 || y.action >= actions))) {
        return Status::kIndexOutOfRange;
      }
    }
    horizon = p.parts[i].size() > horizon ? p.parts[i].size() : horizon;
  }
  const std::size_t codes = JointChainCodes(p.model->agents, states, p.model->length);
  if (horizon > static_cast<std::size_t>(w.horizon) || codes == 0 || codes > w.codes) return Status::kCapacityExceeded;
  if (w.forward.size() < (horizon + 1) * codes || w.backward.size() < 2 * codes || w.scale.size() < horizon + 1) {
    return Status::kCapacityExceeded;
  }
  const detail::JointCoder coder{n, s_count, static_cast<std::size_t>(p.model->length) + 1,
                                 n * (n - 1) / 2};
  auto alpha = [&](std::size_t t) { return w.forward.subspan(t * codes, codes); };
  std::size_t counts[kMaxAgents];

  // Step 0: every allowed joint state, weighed by the start distribution of the hidden ones.
  {
    const std::span<double> a0 = alpha(0);
    for (double& x : a0) x = 0.0;
    std::size_t choice[kMaxAgents]{};
    for (;;) {
      JointState x;
      double weight = 1.0;
      for (std::size_t i = 0; i < n; ++i) {
        const auto s = static_cast<std::int32_t>(choice[i]);
        x.state[i] = s;
        x.before[i] = kHidden;
        x.interaction_step[i] = -1;
        x.active[i] = true;
        if (!detail::StateAllowed(p, i, 0, s)) {
          weight = 0.0;
        } else if (!p.parts[i][0].state_observed()) {
          weight *= p.mdps[i].initial[choice[i]];
        }
      }
      if (weight > 0.0) {
        StartInteractions(*p.model, x);
        a0[coder.Encode(x)] += weight;
      }
      std::size_t i = n;
      while (i-- > 0) {
        if (++choice[i] < s_count) break;
        choice[i] = 0;
      }
      if (i == static_cast<std::size_t>(-1)) break;
    }
  }
  // Forward, with every step's message normalised.
  double log_total = 0.0;
  for (std::size_t t = 0;; ++t) {
    const std::span<double> now = alpha(t);
    double total = 0.0;
    for (const double x : now) total += x;
    if (!(total > 0.0) || !IsFinite(total)) return Status::kNumericalFailure;
    w.scale[t] = total;
    log_total += Log(total);
    for (double& x : now) x /= total;
    if (t == horizon) break;
    const std::span<double> next = alpha(t + 1);
    for (double& x : next) x = 0.0;
    for (std::size_t code = 0; code < codes; ++code) {
      const double a = now[code];
      if (a == 0.0) continue;
      detail::ForEachSuccessor(p, w.lists, coder, t, code, counts,
                               [&](std::size_t to, double weight, const std::size_t*) { next[to] += a * weight; });
    }
  }
  *log_likelihood = log_total;
  if (!smooth) return Status::kOk;

  // Backward, with the marginals of each step as it is reached.
  std::span<double> after = w.backward.subspan(0, codes);
  std::span<double> before = w.backward.subspan(codes, codes);
  for (double& x : after) x = 1.0;  // step H
  for (std::size_t t = horizon; t-- > 0;) {
    const std::span<const double> now = alpha(t);
    for (double& x : before) x = 0.0;
    for (double& x : w.own) x = 0.0;
    for (double& x : w.engaged) x = 0.0;
    const double scale = w.scale[t + 1];
    for (std::size_t code = 0; code < codes; ++code) {
      const double a = now[code];
      if (a == 0.0) continue;
      JointState here;
      coder.Decode(code, here);
      double beta = 0.0;
      detail::ForEachSuccessor(p, w.lists, coder, t, code, counts, [&](std::size_t to, double weight, const std::size_t* choice) {
        const double b = after[to] / scale;
        if (b == 0.0) return;
        beta += weight * b;
        // Agent i's action at t: its own term, the others' whole weights.
        for (std::size_t i = 0; i < n; ++i) {
          if (t >= p.parts[i].size()) continue;
          double rest = a * b;
          for (std::size_t j = 0; j < n; ++j) {
            if (j != i) rest *= w.lists.next_weight[j * s_count + choice[j]];
          }
          const std::size_t m = choice[i];
          const auto s = static_cast<std::size_t>(here.state[i]);
          for (std::size_t act = 0; act < a_count; ++act) {
            const double term = w.lists.next_action[(i * s_count + m) * a_count + act];
            if (term == 0.0) continue;
            if (here.interaction_step[i] < 0) {
              w.own[(i * s_count + s) * a_count + act] += rest * term;
            } else {
              w.engaged[i * s_count + s] += rest * term;
            }
          }
        }
      });
      before[code] = beta;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (t >= p.parts[i].size()) continue;
      visit(i, t, std::span<const double>(w.own.subspan(i * s_count * a_count, s_count * a_count)),
            std::span<const double>(w.engaged.subspan(i * s_count, s_count)));
    }
    const std::span<double> swap = after;
    after = before;
    before = swap;
  }
  return Status::kOk;
}

/// Storage of DrawAgentPath: sparse forward messages, one list of (code, weight) per step.
struct JointPathWorkspace {
  std::span<std::uint32_t> code{};     ///< entries: the codes of every step's list, step after step
  std::span<double> alpha{};           ///< entries: their scaled forward weights
  std::span<std::size_t> begin{};      ///< H + 2: where step t's list starts
  std::span<std::int32_t> index{};     ///< codes: where a code sits in the list being built, -1 if not
  std::span<double> weights{};         ///< per_step: scratch of a backward draw
  std::span<std::uint32_t> thresholds{};  ///< per_step
  JointSuccessorScratch lists{};
  std::size_t codes = 0;
  std::size_t entries = 0;
  std::size_t per_step = 0;
  int horizon = 0;
  int agents = 0;
  std::int32_t states = 0;
  std::int32_t actions = 0;
  std::int32_t length = 0;  ///< the interaction length it was sized for

  /// Codes a step can hold when every agent but one is clamped: S (L + 1)^N 2^(N (N - 1) / 2),
  /// the codes of JointChainCodes over S^(N - 1).
  [[nodiscard]] static constexpr std::size_t PerStep(int agents, std::int32_t states, std::int32_t length) {
    const std::size_t all = JointChainCodes(agents, states, length);
    std::size_t others = 1;
    for (int i = 1; i < agents; ++i) others *= static_cast<std::size_t>(states > 0 ? states : 1);
    return all / others;
  }
  [[nodiscard]] static constexpr std::size_t Bytes(int agents, std::int32_t states, std::int32_t actions, std::int32_t length,
                                                   int horizon) {
    const auto n = static_cast<std::size_t>(agents > 0 ? agents : 1);
    const auto s = static_cast<std::size_t>(states > 0 ? states : 1);
    const auto a = static_cast<std::size_t>(actions > 0 ? actions : 1);
    const auto h = static_cast<std::size_t>(horizon > 0 ? horizon : 0) + 1;
    const std::size_t codes = JointChainCodes(agents, states, length);
    const std::size_t per = PerStep(agents, states, length);
    return ArenaBytes<std::uint32_t>(h * per) + ArenaBytes<double>(h * per) + ArenaBytes<std::size_t>(h + 1) +
           ArenaBytes<std::int32_t>(codes > 0 ? codes : 1) + ArenaBytes<double>(per > a ? per : a) +
           ArenaBytes<std::uint32_t>(per > a ? per : a) + JointSuccessorScratch::Bytes(n, s, a);
  }
  /// Fails with kInvalidArgument on sizes, kCapacityExceeded when the codes do not fit 32 bits
  /// or the entries an int32 index, or the arena is too small.
  [[nodiscard]] Status Create(Arena& arena, int agents_, std::int32_t states_, std::int32_t actions_,
                              std::int32_t length_, int horizon_) {
    if (agents_ < 2 || agents_ > kMaxAgents || states_ < 1 || actions_ < 1 || length_ < 1 || horizon_ < 1) {
      return Status::kInvalidArgument;
    }
    const std::size_t all = JointChainCodes(agents_, states_, length_);
    // The codes are kept as 32-bit integers.
    if (all == 0 || JointChainCodes(agents_, states_, length_, std::size_t{0xFFFFFFFFu}) == 0) {
      return Status::kCapacityExceeded;
    }
    const auto n = static_cast<std::size_t>(agents_);
    const auto h = static_cast<std::size_t>(horizon_) + 1;
    per_step = PerStep(agents_, states_, length_);
    if (per_step > static_cast<std::size_t>(0x7FFFFFFF) / h) return Status::kCapacityExceeded;
    entries = h * per_step;
    code = arena.Allocate<std::uint32_t>(entries);
    alpha = arena.Allocate<double>(entries);
    begin = arena.Allocate<std::size_t>(h + 1);
    index = arena.Allocate<std::int32_t>(all);
    const auto a = static_cast<std::size_t>(actions_);
    const std::size_t draw = per_step > a ? per_step : a;
    weights = arena.Allocate<double>(draw);
    thresholds = arena.Allocate<std::uint32_t>(draw);
    lists.Create(arena, n, static_cast<std::size_t>(states_), a);
    if (arena.failed()) return Status::kCapacityExceeded;
    for (std::int32_t& x : index) x = -1;
    codes = all;
    horizon = horizon_;
    agents = agents_;
    states = states_;
    actions = actions_;
    length = length_;
    return Status::kOk;
  }
};

/// Draws agent `agent`'s whole part exactly from its conditional given every other agent's part
/// (a blocked Gibbs step whose block is the agent's trajectory): the forward messages of the
/// file comment with the other agents' states and actions taken as observed, kept sparse (only
/// the codes the observations reach), then a backward draw of the codes and of the agent's
/// actions, integer-sampled. `p.parts[j]` for j != agent must be complete (no hidden step);
/// `p.parts[agent]` holds the agent's observations, and `out` (its length) receives the draw.
/// Fails with kInvalidArgument on sizes, kCapacityExceeded beyond the workspace,
/// kNumericalFailure when the observations have probability 0 given the others.
/// O(H reached codes prod_i successors_i (N^2 + A)).
[[nodiscard]] inline Status DrawAgentPath(const JointForwardBackwardProblem& p, std::size_t agent, JointPathWorkspace& w,
                                          Rng& rng, std::span<Step> out) {
  if (p.model == nullptr) return Status::kInvalidArgument;
  const auto n = static_cast<std::size_t>(p.model->agents);
  if (n < 2 || n > static_cast<std::size_t>(kMaxAgents) || p.mdps.size() != n || p.policies.size() != n ||
      p.profile.size() != n || p.parts.size() != n || static_cast<int>(n) != w.agents || agent >= n ||
      out.size() != p.parts[agent].size()) {
    return Status::kInvalidArgument;
  }
  const std::int32_t states = p.mdps[0].num_states();
  const std::int32_t actions = p.mdps[0].num_actions();
  const auto s_count = static_cast<std::size_t>(states);
  const auto a_count = static_cast<std::size_t>(actions);
  std::size_t horizon = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (p.mdps[i].num_states() != states || p.mdps[i].num_actions() != actions ||
        p.policies[i].size() != p.mdps[i].sizes.rows() || p.parts[i].empty()) {
      return Status::kInvalidArgument;
    }
    for (const Step& y : p.parts[i]) {
      if (i != agent && (!y.state_observed() || !y.action_observed())) return Status::kInvalidArgument;
      if ((y.state_observed() && (y.state < 0 || y.state >= states)) ||
          (y.action_observed() && (y.action < 0 || y.action >= actions))) {
        return Status::kIndexOutOfRange;
      }
    }
    horizon = p.parts[i].size() > horizon ? p.parts[i].size() : horizon;
  }
  if (!p.candidates.empty() && p.candidates.size() != n * s_count) return Status::kInvalidArgument;
  for (const std::int32_t k : p.profile) {
    if (k < 0 || k >= p.model->strategies()) return Status::kInvalidArgument;
  }
  if (w.states != states || w.actions != actions || w.length != p.model->length) return Status::kCapacityExceeded;
  const std::size_t codes = JointChainCodes(p.model->agents, states, p.model->length);
  if (horizon > static_cast<std::size_t>(w.horizon) || codes == 0 || codes != w.codes) return Status::kCapacityExceeded;
  const detail::JointCoder coder{n, s_count, static_cast<std::size_t>(p.model->length) + 1, n * (n - 1) / 2};
  std::size_t counts[kMaxAgents];
  std::size_t used = 0;  // entries filled
  auto add = [&](std::size_t to, double weight) {
    std::int32_t& at = w.index[to];
    if (at < 0) {
      if (used >= w.entries) return false;
      at = static_cast<std::int32_t>(used);
      w.code[used] = static_cast<std::uint32_t>(to);
      w.alpha[used] = 0.0;
      ++used;
    }
    w.alpha[static_cast<std::size_t>(at)] += weight;
    return true;
  };
  // Leaves the index clean when a step being built is given up.
  auto forget = [&](std::size_t from) {
    for (std::size_t e = from; e < used; ++e) w.index[w.code[e]] = -1;
  };
  // Step 0: the agent's allowed states, the others' observed ones.
  w.begin[0] = 0;
  {
    JointState x;
    for (std::size_t i = 0; i < n; ++i) {
      x.before[i] = kHidden;
      x.interaction_step[i] = -1;
      x.active[i] = true;
      if (i != agent) x.state[i] = p.parts[i][0].state;
    }
    for (std::int32_t s = 0; s < states; ++s) {
      if (!detail::StateAllowed(p, agent, 0, s)) continue;
      const double weight = p.parts[agent][0].state_observed() ? 1.0 : p.mdps[agent].initial[static_cast<std::size_t>(s)];
      if (!(weight > 0.0)) continue;
      JointState y = x;
      y.state[agent] = s;
      StartInteractions(*p.model, y);
      if (!add(coder.Encode(y), weight)) {
        forget(0);
        return Status::kCapacityExceeded;
      }
    }
  }
  for (std::size_t t = 0;; ++t) {
    const std::size_t first = w.begin[t];
    w.begin[t + 1] = used;
    double total = 0.0;
    for (std::size_t e = first; e < used; ++e) {
      total += w.alpha[e];
      w.index[w.code[e]] = -1;
    }
    if (!(total > 0.0) || !IsFinite(total)) return Status::kNumericalFailure;
    if (used - first > w.per_step) return Status::kCapacityExceeded;
    for (std::size_t e = first; e < used; ++e) w.alpha[e] /= total;
    if (t == horizon) break;
    const std::size_t last = used;
    for (std::size_t e = first; e < last; ++e) {
      const double a = w.alpha[e];
      bool room = true;
      detail::ForEachSuccessor(p, w.lists, coder, t, w.code[e], counts,
                               [&](std::size_t to, double weight, const std::size_t*) { room = add(to, a * weight) && room; });
      if (!room) {
        forget(last);
        return Status::kCapacityExceeded;
      }
    }
  }
  // Backward: the code of step H is the single one of its list; then each step's code given the
  // next one's, and the agent's action given both.
  std::size_t chosen = w.code[w.begin[horizon]];
  for (std::size_t t = horizon; t-- > 0;) {
    const std::size_t first = w.begin[t];
    const std::size_t count = w.begin[t + 1] - first;
    for (std::size_t e = 0; e < count; ++e) {
      double into = 0.0;
      detail::ForEachSuccessor(p, w.lists, coder, t, w.code[first + e], counts,
                               [&](std::size_t to, double weight, const std::size_t*) {
                                 if (to == chosen) into += weight;
                               });
      w.weights[e] = w.alpha[first + e] * into;
    }
    IRL_RETURN_IF_ERROR(QuantiseWeights(w.weights.first(count), w.thresholds.first(count)));
    const std::size_t pick = first + SampleQuantised(w.thresholds.first(count), rng);
    if (t < out.size()) {
      // The agent's action: in proportion to its term towards the chosen next state.
      JointState next;
      coder.Decode(chosen, next);
      JointState here;
      coder.Decode(w.code[pick], here);
      const std::int32_t to = t + 1 < out.size() ? next.state[agent] : 0;
      const std::size_t m = detail::AgentSuccessors(p, w.lists, agent, t, here.state[agent], here.interaction_step[agent]);
      std::size_t slot = m;
      for (std::size_t k = 0; k < m; ++k) {
        if (w.lists.next_state[agent * s_count + k] == to) slot = k;
      }
      if (slot == m) return Status::kNumericalFailure;
      for (std::size_t act = 0; act < a_count; ++act) {
        w.weights[act] = w.lists.next_action[(agent * s_count + slot) * a_count + act];
      }
      IRL_RETURN_IF_ERROR(QuantiseWeights(w.weights.first(a_count), w.thresholds.first(a_count)));
      out[t] = Step{here.state[agent], static_cast<std::int32_t>(SampleQuantised(w.thresholds.first(a_count), rng))};
    }
    chosen = w.code[pick];
  }
  return Status::kOk;
}

}  // namespace irl
