#pragma once
/// \file
/// The learner registry: the one table of names for the reward learners, their E-steps and
/// M-steps and the transition error models, as `irl learn`, `irl learn-transitions`,
/// `irl_experiment` and the docs spell them. Each entry says which core options it stands for
/// and which command-line settings apply to it, so that a program can validate a choice and
/// refuse a flag that the chosen learner would ignore.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "irl/dynamics/error_models.hpp"
#include "irl/learning/demonstrations.hpp"
#include "irl/learning/hidden_data_em.hpp"
#include "irl/learning/maxent.hpp"
#include "irl/multi/mirl_star.hpp"
#include "irl/multi/multi_hidden_data_em.hpp"

namespace irl::host {

/// The three families of reward learner.
enum class LearnerFamily : std::uint8_t {
  kMaxEnt,        ///< SolveMaxEnt on the demonstrations' statistics
  kIrlStar,       ///< SolveIrlStar (section 4.2)
  kHiddenDataEm,  ///< SolveHiddenDataEm (section 4.3)
};

/// One reward learner.
struct LearnerEntry {
  std::string_view name;
  LearnerFamily family;
  HiddenSteps hidden_steps;  ///< kMaxEnt: refuse (maxent) or drop (maxent-drop) hidden steps
  EStepMethod e_step;        ///< kHiddenDataEm only
  GibbsSampler sampler;      ///< e_step kGibbs: which sampler
  int block_length;          ///< sampler kMultiStepBlocked: steps per block; else 0
  std::string_view summary;

  [[nodiscard]] constexpr bool sampled() const {
    return family == LearnerFamily::kHiddenDataEm && e_step == EStepMethod::kGibbs;
  }
  /// The E-step's settings of `options`: e_step, and for a sampled one its sampler and block.
  constexpr void ApplyTo(HiddenDataEmOptions& options) const {
    options.e_step = e_step;
    options.gibbs.sampler = sampler;
    if (block_length > 0) options.gibbs.block_length = block_length;
  }
  /// Settings that only some learners read; a program refuses them for the others.
  [[nodiscard]] constexpr bool takes_m_step() const { return family != LearnerFamily::kIrlStar; }
  [[nodiscard]] constexpr bool takes_l2() const { return family != LearnerFamily::kIrlStar; }
  [[nodiscard]] constexpr bool takes_policy_form() const { return family != LearnerFamily::kIrlStar; }
  [[nodiscard]] constexpr bool takes_restarts() const { return family == LearnerFamily::kHiddenDataEm; }
  [[nodiscard]] constexpr bool takes_seed() const { return family == LearnerFamily::kHiddenDataEm; }
  [[nodiscard]] constexpr bool takes_hidden_states() const { return family != LearnerFamily::kMaxEnt; }
};

inline constexpr LearnerEntry kLearners[] = {
    {"maxent", LearnerFamily::kMaxEnt, HiddenSteps::kRequireComplete, EStepMethod::kForwardBackward,
     GibbsSampler::kGibbs, 0, "MaxEnt IRL (section 2.5); every step must be observed"},
    {"maxent-drop", LearnerFamily::kMaxEnt, HiddenSteps::kDropHidden, EStepMethod::kForwardBackward,
     GibbsSampler::kGibbs, 0, "MaxEnt IRL on the observed steps, hidden ones left out"},
    {"irl-star", LearnerFamily::kIrlStar, HiddenSteps::kDropHidden, EStepMethod::kForwardBackward,
     GibbsSampler::kGibbs, 0, "IRL*: feature counts matched on the observed states only (section 4.2)"},
    {"hdem-enumerate", LearnerFamily::kHiddenDataEm, HiddenSteps::kDropHidden, EStepMethod::kEnumeration,
     GibbsSampler::kGibbs, 0, "Hidden Data EM, E-step by listing every completion (exponential; tiny problems)"},
    {"hdem-exact", LearnerFamily::kHiddenDataEm, HiddenSteps::kDropHidden, EStepMethod::kForwardBackward,
     GibbsSampler::kGibbs, 0, "Hidden Data EM, exact forward-backward E-step"},
    {"hdem-gibbs", LearnerFamily::kHiddenDataEm, HiddenSteps::kDropHidden, EStepMethod::kGibbs, GibbsSampler::kGibbs,
     0, "Hidden Data EM, Gibbs E-step (one hidden node at a time)"},
    {"hdem-blocked", LearnerFamily::kHiddenDataEm, HiddenSteps::kDropHidden, EStepMethod::kGibbs,
     GibbsSampler::kBlocked, 0, "Hidden Data EM, blocked Gibbs E-step (a step's state and action together)"},
    {"hdem-blocked-3", LearnerFamily::kHiddenDataEm, HiddenSteps::kDropHidden, EStepMethod::kGibbs,
     GibbsSampler::kMultiStepBlocked, 3, "Hidden Data EM, blocked Gibbs E-step over three steps at a time"},
};

/// One learner of several interacting experts (`irl learn --interaction`, chapter 6).
struct MultiLearnerEntry {
  std::string_view name;
  InteractionHandling interaction;  ///< the mIRL* learners
  bool hidden_data_em;              ///< multi-agent Hidden Data EM (the file's equilibrium known)
  JointEStep e_step;                ///< hidden_data_em only
  JointSampler sampler;             ///< e_step kGibbs only
  int agent_proposals;              ///< e_step kGibbs only: JointGibbsOptions::agent_proposals
  std::string_view summary;
};

inline constexpr MultiLearnerEntry kMultiLearners[] = {
    {"mirl-star", InteractionHandling::kIgnore, false, JointEStep::kGibbs, JointSampler::kBlocked, 0,
     "mIRL*: IRL* for each agent, interactions not modelled (section 6.1)"},
    {"mirl-star-ne", InteractionHandling::kKnownEquilibrium, false, JointEStep::kGibbs, JointSampler::kBlocked, 0,
     "mIRL*+ne: the interaction file's equilibrium overrides the policies at interactions (section 6.1.1)"},
    {"mirl-star-int", InteractionHandling::kWeighted, false, JointEStep::kGibbs, JointSampler::kBlocked, 0,
     "mIRL*+Int: every pure equilibrium of the game, weighted by omega (section 6.1.2)"},
    {"mhdem-enumerate", InteractionHandling::kKnownEquilibrium, true, JointEStep::kEnumeration, JointSampler::kBlocked, 0,
     "multi-agent Hidden Data EM, exact E-step listing every joint completion (tiny problems; section 6.3)"},
    {"mhdem-exact", InteractionHandling::kKnownEquilibrium, true, JointEStep::kForwardBackward, JointSampler::kBlocked, 0,
     "multi-agent Hidden Data EM, exact E-step by the multi-agent forward-backward (small problems; Eqs. 6.12, 6.13)"},
    {"mhdem-gibbs", InteractionHandling::kKnownEquilibrium, true, JointEStep::kGibbs, JointSampler::kGibbs, 0,
     "multi-agent Hidden Data EM, Gibbs E-step, one node at a time (section 6.3)"},
    {"mhdem-blocked", InteractionHandling::kKnownEquilibrium, true, JointEStep::kGibbs, JointSampler::kBlocked, 0,
     "multi-agent Hidden Data EM, blocked Gibbs: one agent's state and action at a step"},
    {"mhdem-ma-blocked", InteractionHandling::kKnownEquilibrium, true, JointEStep::kGibbs, JointSampler::kAgentsBlocked, 0,
     "multi-agent Hidden Data EM, multi-agent blocked Gibbs: every agent's state and action at a step"},
    {"mhdem-blocked-3", InteractionHandling::kKnownEquilibrium, true, JointEStep::kGibbs,
     JointSampler::kMultiStepBlocked, 0, "multi-agent Hidden Data EM, blocked Gibbs over 3 steps of one agent"},
    {"mhdem-blocked-mh", InteractionHandling::kKnownEquilibrium, true, JointEStep::kGibbs, JointSampler::kBlocked, 1,
     "multi-agent Hidden Data EM, blocked Gibbs plus a Metropolis-Hastings move per agent and sweep that proposes its "
     "whole part from its own posterior (beyond the dissertation)"},
    {"mhdem-agent-paths", InteractionHandling::kKnownEquilibrium, true, JointEStep::kGibbs, JointSampler::kAgentPaths, 0,
     "multi-agent Hidden Data EM, Gibbs over whole parts: each agent's part drawn exactly given the others' "
     "(beyond the dissertation)"},
    {"mhdem-int", InteractionHandling::kWeighted, true, JointEStep::kGibbs, JointSampler::kBlocked, 0,
     "multi-agent Hidden Data EM that also learns which pure equilibrium the agents play (blocked Gibbs)"},
};

/// One M-step (for kMaxEnt: the optimiser of the dual).
struct MStepEntry {
  std::string_view name;
  MStepMethod method;          ///< HiddenDataEmOptions::m_step_method
  MaxEntOptimizer optimizer;   ///< kFullDual: the optimiser of the dual
  StochasticMStep variant;     ///< kStochastic: which SGD
  bool ceres;                  ///< the host layer's L-BFGS on Ceres instead of a core optimiser
  bool for_maxent;             ///< also the optimiser of maxent and maxent-drop
  std::string_view summary;

  [[nodiscard]] constexpr bool stochastic() const { return method == MStepMethod::kStochastic; }
  /// The M-step's settings of `options` (not the Ceres hook, which the host program installs).
  constexpr void ApplyTo(HiddenDataEmOptions& options) const {
    options.m_step_method = method;
    options.m_step.method = optimizer;
    options.stochastic.variant = variant;
  }
};

inline constexpr MStepEntry kMSteps[] = {
    {"lbfgs", MStepMethod::kFullDual, MaxEntOptimizer::kLbfgs, StochasticMStep::kSgd, false, true,
     "the core's L-BFGS on the dual (the default; what firmware runs)"},
    {"lbfgs-ceres", MStepMethod::kFullDual, MaxEntOptimizer::kLbfgs, StochasticMStep::kSgd, true, true,
     "L-BFGS of the host layer, on Ceres"},
    {"aeg", MStepMethod::kFullDual, MaxEntOptimizer::kAdaptiveExponentiatedGradient, StochasticMStep::kSgd, false,
     true, "adaptive exponentiated gradient (Eq. 2.23)"},
    {"sgd", MStepMethod::kStochastic, MaxEntOptimizer::kLbfgs, StochasticMStep::kSgd, false, false,
     "per-step gradient with the learner's own visitation (Eq. 6.15)"},
    {"sgd-approx", MStepMethod::kStochastic, MaxEntOptimizer::kLbfgs, StochasticMStep::kSgdApprox, false, false,
     "per-step gradient, one-step projection of the E-step's states (Eq. 6.16)"},
    {"sgd-empirical", MStepMethod::kStochastic, MaxEntOptimizer::kLbfgs, StochasticMStep::kSgdEmpirical, false, false,
     "per-step gradient at the E-step's own states (section 6.3.2)"},
};

/// The transition learner's error models (section 5.2); "auto" chooses by likelihood.
struct ErrorModelEntry {
  std::string_view name;
  ErrorModel model;
};

inline constexpr ErrorModelEntry kErrorModels[] = {
    {"stop", ErrorModel::kStop},
    {"other-actions", ErrorModel::kOtherActions},
    {"nearby", ErrorModel::kNearbyStates},
    {"uniform", ErrorModel::kUniform},
};

/// The entry of `table` called `name`, or nullptr. Spelling with '_' for '-' (as older result
/// files do) is accepted too.
template <class Entry, std::size_t N>
[[nodiscard]] const Entry* FindByName(const Entry (&table)[N], std::string_view name) {
  for (const Entry& e : table) {
    if (e.name.size() != name.size()) continue;
    bool same = true;
    for (std::size_t k = 0; k < name.size() && same; ++k) {
      const char c = name[k] == '_' ? '-' : name[k];
      same = c == e.name[k];
    }
    if (same) return &e;
  }
  return nullptr;
}

/// The names of `table`, in order: for CLI::IsMember and for messages.
template <class Entry, std::size_t N>
[[nodiscard]] std::vector<std::string> NamesOf(const Entry (&table)[N]) {
  std::vector<std::string> names;
  names.reserve(N);
  for (const Entry& e : table) names.emplace_back(e.name);
  return names;
}

/// "a, b, c": the names of `table` for a message.
template <class Entry, std::size_t N>
[[nodiscard]] std::string JoinedNamesOf(const Entry (&table)[N]) {
  std::string text;
  for (const Entry& e : table) text += (text.empty() ? "" : ", ") + std::string(e.name);
  return text;
}

/// The registry's Hidden Data EM learner with these E-step settings, or nullptr.
[[nodiscard]] inline const LearnerEntry* LearnerOf(EStepMethod e_step, GibbsSampler sampler) {
  for (const LearnerEntry& e : kLearners) {
    if (e.family == LearnerFamily::kHiddenDataEm && e.e_step == e_step &&
        (e_step != EStepMethod::kGibbs || e.sampler == sampler)) {
      return &e;
    }
  }
  return nullptr;
}

/// The registry's built-in M-step with these settings (the core's optimisers), or nullptr.
[[nodiscard]] inline const MStepEntry* MStepOf(MStepMethod method, MaxEntOptimizer optimizer, StochasticMStep variant) {
  for (const MStepEntry& e : kMSteps) {
    if (e.ceres || e.method != method) continue;
    if (method == MStepMethod::kFullDual ? e.optimizer == optimizer : e.variant == variant) return &e;
  }
  return nullptr;
}

/// The registry's name of an error model, as `irl learn-transitions --error-model` takes it.
[[nodiscard]] inline std::string_view NameOf(ErrorModel model) {
  for (const ErrorModelEntry& e : kErrorModels) {
    if (e.model == model) return e.name;
  }
  return "unknown";
}

}  // namespace irl::host
