#pragma once
// Shared by the domain tests: a domain's MDP built with its options and solved under its true
// weights by value iteration.

#include <cstdint>
#include <memory>
#include <vector>

#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"

namespace irl::testing {

template <class Mdp>
struct SolvedDomain {
  Mdp mdp;
  std::vector<double> reward;
  std::vector<double> values;
  std::vector<std::int32_t> policy;
};

/// Builds the MDP with `build(options, storage)`, takes its true weights from
/// `true_weights(options, span)` and solves it; null if any step fails or value iteration does
/// not converge.
template <class Mdp, class Options, class Build, class TrueWeights>
std::unique_ptr<SolvedDomain<Mdp>> SolveDomain(const Options& options, Build build, TrueWeights true_weights,
                                               std::int32_t features) {
  auto solved = std::make_unique<SolvedDomain<Mdp>>();
  if (build(options, solved->mdp) != Status::kOk) return nullptr;
  const MdpView mdp = solved->mdp.view();
  std::vector<double> weights(static_cast<std::size_t>(features));
  if (true_weights(options, weights) != Status::kOk) return nullptr;
  solved->reward.resize(mdp.sizes.rows());
  if (ComputeReward(mdp, weights, solved->reward) != Status::kOk) return nullptr;
  std::vector<double> scratch(static_cast<std::size_t>(mdp.num_states()));
  ValueIterationWorkspace workspace;
  workspace.next_values = scratch;
  solved->values.resize(scratch.size());
  solved->policy.resize(scratch.size());
  ValueIterationSummary summary;
  if (SolveValueIteration(mdp, solved->reward, {}, workspace, solved->values, solved->policy, &summary) !=
          Status::kOk ||
      summary.termination != Termination::kConverged) {
    return nullptr;
  }
  return solved;
}

}  // namespace irl::testing
