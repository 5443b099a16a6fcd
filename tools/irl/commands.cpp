#include "commands.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "irl/host/ceres_feature_solver.hpp"
#include "irl/host/example.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/io.hpp"
#include "irl/host/learners.hpp"
#include "irl/host/lbfgs_m_step.hpp"
#include "irl/host/patrol.hpp"
#include "irl/host/result.hpp"
#include "irl/host/thread_pool.hpp"
#include "irl/domains/patrol.hpp"
#include "irl/irl.hpp"
#include "irl/platform/clock.hpp"
#include "progress.hpp"

namespace irl::tools {
namespace {

using host::Error;
using host::HostArena;
using host::HostMdp;
using host::Result;

/// The value of a host-layer result, or BadInput with its one-line message.
template <class T>
T Take(Result<T> result) {
  if (!result) throw BadInput(result.error().Message());
  return std::move(result).value();
}

/// BadInput with the message of a failed host-layer result.
void Check(const Result<void>& result) {
  if (!result) throw BadInput(result.error().Message());
}

/// Turns a core status on accepted input into a Failure.
void Expect(Status status, const std::string& what) {
  if (status != Status::kOk) throw Failure(what + " failed: " + StatusMessage(status));
}

/// A double as JSON prints it (round-trip precision), or nan / inf.
std::string Number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return nlohmann::json(value).dump();
}

/// Bad input blamed on a weights file whose numbers are too large to solve with.
[[noreturn]] void WeightsTooLarge(const std::string& weights_path, const std::string& what) {
  throw BadInput(Error{weights_path, "weights", what + "; the weights are too large"}.Message());
}

/// Expect() for a solver, whose numerical failure on accepted input means values that overflow.
void ExpectSolved(Status status, const std::string& what, const std::string& weights_path) {
  if (status == Status::kNumericalFailure) WeightsTooLarge(weights_path, what + " overflowed");
  Expect(status, what);
}

/// BadInput blamed on the weights unless every entry is finite.
void RequireFinite(std::span<const double> values, const std::string& what, const std::string& weights_path) {
  for (const double v : values) {
    if (!std::isfinite(v)) WeightsTooLarge(weights_path, what + " overflowed");
  }
}

/// Writes `text` to `out`, or to standard output when `out` is empty.
void Emit(const std::string& text, const std::string& out) {
  if (out.empty()) {
    std::cout << text;
    std::cout.flush();
    if (!std::cout) throw Failure("cannot write to standard output");
    return;
  }
  Check(host::WriteTextFile(out, text));
}

std::unique_ptr<HostMdp> LoadMdp(const std::string& path) { return Take(host::ReadMdpFile(path)); }

std::vector<double> LoadWeights(const std::string& path, const MdpView& mdp, const std::string& mdp_path) {
  std::vector<double> weights = Take(host::ReadWeightsFile(path));
  Check(host::CheckWeightsMatch(weights, path, mdp, mdp_path));
  return weights;
}

/// The infinite-horizon solvers need discount < 1.
void RequireDiscounted(const MdpView& mdp, const std::string& mdp_path, const char* command) {
  if (!(mdp.discount < 1.0)) {
    throw BadInput(Error{mdp_path, "discount",
                         "discount " + Number(mdp.discount) + " must be below 1 for irl " + command +
                             " (infinite-horizon values)"}
                       .Message());
  }
}

/// R(s, a) for every state-action; fails with BadInput if a reward is not finite.
std::vector<double> Reward(const MdpView& mdp, std::span<const double> weights, const std::string& weights_path) {
  std::vector<double> reward(mdp.sizes.rows());
  Expect(ComputeReward(mdp, weights, reward), "computing the reward");
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      const double r = reward[mdp.Row(s, a)];
      if (!std::isfinite(r)) {
        WeightsTooLarge(weights_path, "the reward of state " + std::to_string(s) + ", action " +
                                          std::to_string(a) + " is " + Number(r));
      }
    }
  }
  return reward;
}

struct HardSolution {
  std::vector<double> values;
  std::vector<std::int32_t> policy;
  ValueIterationSummary summary;
};

HardSolution SolveHard(const MdpView& mdp, std::span<const double> reward, const std::string& weights_path) {
  HardSolution solution;
  solution.values.resize(static_cast<std::size_t>(mdp.num_states()));
  solution.policy.resize(static_cast<std::size_t>(mdp.num_states()));
  HostArena memory(ValueIterationWorkspace::Bytes(mdp.num_states()));
  ValueIterationWorkspace workspace;
  Expect(workspace.Create(memory.arena(), mdp.num_states()), "allocating value iteration");
  ExpectSolved(SolveValueIteration(mdp, reward, ValueIterationOptions{}, workspace, solution.values,
                                   solution.policy, &solution.summary),
               "value iteration", weights_path);
  RequireFinite(solution.values, "value iteration", weights_path);
  return solution;
}

void ReportSweeps(const Progress& progress, const char* solver, int iterations, Termination termination,
                  double final_change) {
  if (termination == Termination::kConverged) {
    progress.Summary(std::string(solver) + " converged after " + std::to_string(iterations) + " sweeps");
  } else {
    progress.Summary(std::string(solver) + " stopped (" + TerminationName(termination) + ") after " +
                     std::to_string(iterations) + " sweeps without converging; last change " + Number(final_change));
  }
}

}  // namespace

std::uint64_t ParseSeed(const std::string& text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || text[0] == '-' || text[0] == '+' || error != std::errc() || stop != end) {
    throw BadInput("--seed: \"" + text.substr(0, 40) + "\" is not an integer in [0, 18446744073709551615]");
  }
  return value;
}

/// The soft (maximum-entropy) policy of `reward`: pi(a | s) proportional to exp Q_soft(s, a),
/// from discounted soft value iteration, with its values.
struct SoftSolution {
  std::vector<double> values;
  std::vector<double> policy;  ///< S * A
  SoftValueIterationSummary summary;
};

SoftSolution SolveSoft(const MdpView& mdp, std::span<const double> reward, const std::string& weights_path) {
  SoftSolution solution;
  HostArena memory(SoftValueIterationWorkspace::Bytes(mdp.num_states(), mdp.num_actions()));
  SoftValueIterationWorkspace workspace;
  Expect(workspace.Create(memory.arena(), mdp.num_states(), mdp.num_actions()), "allocating soft value iteration");
  solution.values.resize(static_cast<std::size_t>(mdp.num_states()));
  solution.policy.resize(mdp.sizes.rows());
  ExpectSolved(SolveSoftValueIteration(mdp, reward, SoftValueIterationOptions{}, workspace, solution.values,
                                       solution.policy, &solution.summary),
               "soft value iteration", weights_path);
  RequireFinite(solution.values, "soft value iteration", weights_path);
  RequireFinite(solution.policy, "soft value iteration", weights_path);
  return solution;
}

void RunSolve(const SolveOptions& options) {
  const Progress progress("solve", options.verbosity.quiet, options.verbosity.progress_interval);
  const std::unique_ptr<HostMdp> model = LoadMdp(options.mdp);
  const MdpView mdp = model->view();
  const std::vector<double> weights = LoadWeights(options.weights, mdp, options.mdp);
  RequireDiscounted(mdp, options.mdp, "solve");
  const std::vector<double> reward = Reward(mdp, weights, options.weights);

  host::Policy policy;
  if (options.soft) {
    SoftSolution solution = SolveSoft(mdp, reward, options.weights);
    policy.num_actions = mdp.num_actions();
    policy.probabilities = std::move(solution.policy);
    Emit(host::FormatPolicy(policy, solution.values), options.out);
    ReportSweeps(progress, "soft value iteration", solution.summary.iterations, solution.summary.termination,
                 solution.summary.final_change);
    return;
  }
  HardSolution solution = SolveHard(mdp, reward, options.weights);
  policy.actions = std::move(solution.policy);
  Emit(host::FormatPolicy(policy, solution.values), options.out);
  ReportSweeps(progress, "value iteration", solution.summary.iterations, solution.summary.termination,
               solution.summary.final_change);
}

void RunSample(const SampleOptions& options) {
  if (options.trajectories < 1) {
    throw BadInput("--trajectories: " + std::to_string(options.trajectories) + " must be at least 1");
  }
  if (options.length < 1) throw BadInput("--length: " + std::to_string(options.length) + " must be at least 1");
  const std::int64_t steps = static_cast<std::int64_t>(options.trajectories) * options.length;
  if (steps > kMaxSampleSteps) {
    throw BadInput("--trajectories x --length: " + std::to_string(steps) + " steps exceed the limit of " +
                   std::to_string(kMaxSampleSteps));
  }
  Progress progress("sample", options.verbosity.quiet, options.verbosity.progress_interval);
  const std::unique_ptr<HostMdp> model = LoadMdp(options.mdp);
  const MdpView mdp = model->view();
  const std::vector<double> weights = LoadWeights(options.weights, mdp, options.mdp);
  RequireDiscounted(mdp, options.mdp, "sample");
  std::vector<std::uint8_t> hidden(static_cast<std::size_t>(mdp.num_states()), 0);
  for (const int s : options.hide_states) {
    if (s < 0 || s >= mdp.num_states()) {
      throw BadInput("--hidden-states: state " + std::to_string(s) + " is out of range; " + options.mdp +
                     " has " + std::to_string(mdp.num_states()) + " states (0 to " +
                     std::to_string(mdp.num_states() - 1) + ")");
    }
    hidden[static_cast<std::size_t>(s)] = 1;
  }

  if (options.expert != "optimal" && options.expert != "soft") {
    throw BadInput("--expert: \"" + options.expert.substr(0, 40) + "\" is not one of optimal, soft");
  }
  const std::vector<double> reward = Reward(mdp, weights, options.weights);
  std::vector<double> policy(mdp.sizes.rows());
  if (options.expert == "soft") {
    policy = SolveSoft(mdp, reward, options.weights).policy;
  } else {
    const HardSolution solution = SolveHard(mdp, reward, options.weights);
    Expect(DeterministicToStochastic(mdp, solution.policy, policy), "converting the optimal policy");
  }
  HostArena memory(SamplingWorkspace::Bytes(mdp.sizes));
  SamplingWorkspace workspace;
  Expect(workspace.Create(memory.arena(), mdp.sizes), "allocating the sampler");
  Expect(PrepareSampling(mdp, policy, {}, workspace), "preparing the sampler");
  host::HostTrajectories trajectories(static_cast<std::size_t>(options.trajectories),
                                      static_cast<std::size_t>(steps));
  Rng rng(options.seed);
  // In chunks of about 100,000 steps, so that a long run can report between them; the draws
  // are the same as in one call, which samples the trajectories one after another from `rng`.
  const int chunk = std::max(1, 100'000 / options.length);
  for (int done = 0; done < options.trajectories;) {
    const int count = std::min(chunk, options.trajectories - done);
    Expect(SampleTrajectories(mdp, workspace, count, options.length, rng, trajectories), "sampling");
    done += count;
    progress.Report("sampled " + std::to_string(done) + " of " + std::to_string(options.trajectories) +
                    " trajectories");
  }
  int finished = 0;
  for (std::int32_t i = 0; i < trajectories.size(); ++i) {
    finished += mdp.IsTerminal(trajectories.Trajectory(i).back().state) ? 1 : 0;
  }
  Expect(OccludeStates(hidden, trajectories), "hiding states");
  const std::string text = host::FormatDemonstrations(trajectories);
  progress.Report("formatted " + std::to_string(trajectories.total_steps()) + " steps as CSV");
  Emit(text, options.out);
  progress.Summary(std::to_string(options.trajectories) + (options.trajectories == 1 ? " trajectory" : " trajectories") +
                   " of at most " + std::to_string(options.length) + " steps from the " + options.expert +
                   " expert (" + std::to_string(finished) + " ended in a terminal state, " +
                   std::to_string(trajectories.total_steps()) + " steps in all), seed " +
                   std::to_string(options.seed) + ", " + std::to_string(options.hide_states.size()) +
                   " hidden states");
}

void RunEvaluate(const EvaluateOptions& options) {
  if (options.learned_weights.empty() == options.policy.empty()) {
    throw BadInput("evaluate: give exactly one of --learned-weights and --policy (see irl evaluate --help)");
  }
  const std::unique_ptr<HostMdp> model = LoadMdp(options.mdp);
  const MdpView mdp = model->view();
  const std::vector<double> true_weights = LoadWeights(options.true_weights, mdp, options.mdp);
  RequireDiscounted(mdp, options.mdp, "evaluate");
  const std::vector<double> true_reward = Reward(mdp, true_weights, options.true_weights);

  host::Policy learned;
  if (!options.learned_weights.empty()) {
    const std::vector<double> weights = LoadWeights(options.learned_weights, mdp, options.mdp);
    learned.actions =
        SolveHard(mdp, Reward(mdp, weights, options.learned_weights), options.learned_weights).policy;
  } else {
    learned = Take(host::ReadPolicyFile(options.policy));
    Check(host::CheckPolicyMatches(learned, options.policy, mdp, options.mdp));
  }

  // Up to kMaxDenseEvaluateStates states the dense system is solved exactly; above, Gauss-Seidel
  // on the sparse table, to 1e-10 in value, with no limit but memory.
  const PolicyEvaluationMethod method = mdp.num_states() <= kMaxDenseEvaluateStates
                                            ? PolicyEvaluationMethod::kDense
                                            : PolicyEvaluationMethod::kIterative;
  HostArena memory(MetricsWorkspace::Bytes(mdp.num_states(), mdp.num_actions(), method));
  MetricsWorkspace workspace;
  Expect(workspace.Create(memory.arena(), mdp.num_states(), mdp.num_actions(), method), "allocating the metrics");
  LearningMetrics metrics;
  if (learned.stochastic()) {
    ExpectSolved(EvaluateLearnedPolicy(mdp, true_reward, std::span<const double>(learned.probabilities),
                                       workspace, &metrics),
                 "evaluating under the true reward", options.true_weights);
  } else {
    ExpectSolved(EvaluateLearnedPolicy(mdp, true_reward, std::span<const std::int32_t>(learned.actions),
                                       workspace, &metrics),
                 "evaluating under the true reward", options.true_weights);
  }
  if (metrics.evaluation != Termination::kConverged) {
    throw Failure("evaluating under the true reward: Gauss-Seidel did not reach its tolerance in " +
                  std::to_string(workspace.evaluation.max_sweeps) + " sweeps (a discount very close to 1?)");
  }
  if (!std::isfinite(metrics.ile)) WeightsTooLarge(options.true_weights, "evaluating under the true reward overflowed");
  Emit("{\"ile\": " + Number(metrics.ile) + ", \"lba\": " + Number(metrics.lba) + "}\n", options.out);
}

void RunExample(const ExampleOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(options.out);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw BadInput(options.out + ": cannot write the example there: it exists and is not a directory");
  }
  fs::create_directories(dir, ec);
  if (ec) throw BadInput(options.out + ": cannot create the directory: " + ec.message());
  std::vector<double> weights;
  const std::unique_ptr<HostMdp> mdp = host::MakeExampleGridworld(&weights);
  if (!mdp) throw Failure("building the example gridworld failed");
  const std::string mdp_path = (dir / "mdp.json").string();
  const std::string weights_path = (dir / "weights.json").string();
  const std::string features_path = (dir / "features.json").string();
  Check(host::WriteMdpFile(mdp_path, mdp->view(), mdp->positions));
  Check(host::WriteWeightsFile(weights_path, weights));
  Check(host::WriteTextFile(features_path, host::ExampleTransitionFeaturesJson()));
  // The patrol map of sections 7.2 and 7.3 with the hallway game of Table 6.1, for the
  // multi-agent learners; the patrollers play (Sidestep, Stop) as in section 7.1.2.
  const PatrolOptions patrol_options;
  HostMdp patrol(PatrolOptions::sizes(), patrol_options.discount);
  Expect(BuildPatrolMdp(patrol_options, patrol), "building the patrol MDP");
  std::vector<double> patrol_weights(kPatrolFeatures);
  Expect(PatrolTrueWeights(patrol_options, patrol_weights), "the patrol weights");
  const PatrolInteraction game;
  host::InteractionFile interaction;
  interaction.agents = 2;
  interaction.place.assign(game.place.begin(), game.place.end());
  interaction.length = game.length;
  interaction.completion = game.completion;
  for (const char* name : PatrolInteraction::kNames) interaction.strategy_names.emplace_back(name);
  interaction.strategy_offsets.assign(game.offsets.begin(), game.offsets.end());
  interaction.strategy_actions.assign(game.actions.begin(), game.actions.end());
  interaction.payoffs.assign(game.payoffs.begin(), game.payoffs.end());
  interaction.equilibrium = {PatrolInteraction::kSidestep, PatrolInteraction::kStop};
  const std::string patrol_path = (dir / "patrol_mdp.json").string();
  const std::string patrol_weights_path = (dir / "patrol_weights.json").string();
  const std::string interaction_path = (dir / "patrol_interaction.json").string();
  Check(host::WriteMdpFile(patrol_path, patrol.view()));
  Check(host::WriteWeightsFile(patrol_weights_path, patrol_weights));
  Check(host::WriteTextFile(interaction_path, host::FormatInteraction(interaction)));
  const Progress progress("example", options.verbosity.quiet, 0.0);
  progress.Summary("wrote " + mdp_path + " (5 x 5 gridworld, 25 states, 4 actions, 3 features), " + weights_path +
                   ", " + features_path + ", and the patrol of two interacting patrollers: " + patrol_path +
                   " (124 states), " + patrol_weights_path + " and " + interaction_path);
}

namespace {

/// A line before reading a demonstrations file of more than 64 MiB, which takes seconds (the
/// reader is one call, with nothing to report until it returns).
void AnnounceLargeFile(const Progress& progress, const std::string& path) {
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > (std::uintmax_t{64} << 20)) {
    progress.Summary("reading " + path + " (" + std::to_string(bytes >> 20) + " MiB)");
  }
}

/// The longest trajectory of a set.
int LongestTrajectory(const TrajectoryStorage& set) {
  int longest = 0;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    longest = std::max(longest, static_cast<int>(set.Trajectory(i).size()));
  }
  return longest;
}

/// The file line of the first hidden step, for the message that complete data is required.
std::string FirstHiddenStep(const host::Demonstrations& demos, const std::string& path) {
  const TrajectoryStorage& set = *demos.trajectories;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    const std::span<const Step> steps = set.Trajectory(i);
    for (std::size_t t = 0; t < steps.size(); ++t) {
      if (!steps[t].state_observed() || !steps[t].action_observed()) {
        return Error{path, "line " + std::to_string(demos.first_lines[static_cast<std::size_t>(i)] +
                                                    static_cast<std::int64_t>(t)),
                     "a hidden state or action; --algorithm maxent needs complete data (use maxent-drop, "
                     "irl-star or an hdem algorithm)"}
            .Message();
      }
    }
  }
  return path + ": hidden data";
}

struct Learned {
  std::vector<double> weights;
  Termination termination = Termination::kIterationLimit;
  int iterations = 0;
  int weights_at_cap = 0;       ///< weights at the optimiser's magnitude bound
  double cap = 0.0;             ///< that bound
  double objective = std::numeric_limits<double>::quiet_NaN();       ///< minimised objective; NaN: none
  double entropy = std::numeric_limits<double>::quiet_NaN();         ///< Hidden Data EM's; NaN: none
  double log_likelihood = std::numeric_limits<double>::quiet_NaN();  ///< of the observations; NaN: none
};

/// How many of `weights` lie at the bound `cap` (within 0.1 %).
int CountAtCap(const std::vector<double>& weights, double cap) {
  int n = 0;
  for (const double w : weights) n += std::fabs(w) >= 0.999 * cap ? 1 : 0;
  return n;
}

/// Reports Hidden Data EM's iterations (EmIterationObserver) as progress lines.
struct EmReporter {
  Progress* progress;
  int restarts;

  static void Notify(void* context, int restart, int iteration, double largest_change) {
    const auto* self = static_cast<const EmReporter*>(context);
    if (!self->progress->Due()) return;
    try {
      self->progress->Report("restart " + std::to_string(restart + 1) + " of " + std::to_string(self->restarts) +
                             ", EM iteration " + std::to_string(iteration) + ": largest weight change " +
                             Short(largest_change));
    } catch (...) {  // a line that cannot be built is not worth stopping the solve for
    }
  }
};

}  // namespace

void RunLearn(const LearnOptions& options) {
  const host::LearnerEntry* learner = host::FindByName(host::kLearners, options.algorithm);
  if (learner == nullptr && host::FindByName(host::kMultiLearners, options.algorithm) != nullptr) {
    throw BadInput("--algorithm " + options.algorithm + ": learns several interacting agents; give --interaction");
  }
  if (learner == nullptr) {
    throw BadInput("--algorithm: \"" + options.algorithm.substr(0, 40) + "\" is not one of " +
                   host::JoinedNamesOf(host::kLearners));
  }
  const host::MStepEntry* m_step_entry = host::FindByName(host::kMSteps, options.m_step);
  if (m_step_entry == nullptr) {
    throw BadInput("--m-step: \"" + options.m_step.substr(0, 40) + "\" is not one of " +
                   host::JoinedNamesOf(host::kMSteps));
  }
  const bool hdem = learner->family == host::LearnerFamily::kHiddenDataEm;
  const bool maxent = learner->family == host::LearnerFamily::kMaxEnt;
  // A setting the chosen learner would not read is an error, not silently ignored.
  const auto refuse = [&](bool given, bool applies, const std::string& flag, const std::string& users) {
    if (given && !applies) throw BadInput(flag + ": " + options.algorithm + " does not use it; it applies to " + users);
  };
  refuse(options.m_step_given, learner->takes_m_step(), "--m-step", "maxent, maxent-drop and the hdem algorithms");
  refuse(options.restarts_given, learner->takes_restarts(), "--restarts", "the hdem algorithms");
  refuse(options.seed_given, learner->takes_seed(), "--seed",
         "the hdem algorithms (their random starting weights and Gibbs chains)");
  refuse(options.hidden_states_given, learner->takes_hidden_states(), "--hidden-states",
         "irl-star and the hdem algorithms (maxent-drop leaves hidden steps out wherever they are)");
  // lbfgs is the core's L-BFGS (the one firmware runs), lbfgs-ceres the host layer's on Ceres.
  const bool lbfgs = m_step_entry->ceres;
  const bool core_lbfgs = !lbfgs && m_step_entry->optimizer == MaxEntOptimizer::kLbfgs;
  if (maxent && !m_step_entry->for_maxent) {
    throw BadInput("--m-step " + options.m_step + ": " + options.algorithm +
                   " minimises the MaxEnt dual with lbfgs, lbfgs-ceres or aeg; the sgd M-steps are for the hdem "
                   "algorithms");
  }
  const MaxEntOptimizer optimizer =
      core_lbfgs ? MaxEntOptimizer::kLbfgs : MaxEntOptimizer::kAdaptiveExponentiatedGradient;
  SgdPolicy sgd_policy = SgdPolicy::kTimeIndexed;
  if (options.sgd_policy == "stationary") {
    sgd_policy = SgdPolicy::kStationary;
  } else if (options.sgd_policy != "time-indexed") {
    throw BadInput("--sgd-policy: \"" + options.sgd_policy.substr(0, 40) + "\" is not one of time-indexed, stationary");
  }
  const bool stochastic = m_step_entry->stochastic();
  if (options.sgd_policy_given && !stochastic) {
    throw BadInput("--sgd-policy " + options.sgd_policy + ": only the sgd, sgd-approx and sgd-empirical M-steps have a "
                   "policy to choose");
  }
  MaxEntPolicy form = MaxEntPolicy::kTimeIndexed;
  if (options.policy == "stationary") {
    form = MaxEntPolicy::kStationary;
  } else if (options.policy != "time-indexed") {
    throw BadInput("--policy: \"" + options.policy.substr(0, 40) + "\" is not one of time-indexed, stationary");
  }
  if (options.algorithm == "irl-star" && options.policy_given && form != MaxEntPolicy::kStationary) {
    throw BadInput("--policy time-indexed: irl-star's policy is the stationary optimal one of its weights");
  }
  // The stationary model has one policy, which the sgd M-steps then follow too.
  if (form == MaxEntPolicy::kStationary && stochastic) {
    if (options.sgd_policy_given && sgd_policy != SgdPolicy::kStationary) {
      throw BadInput("--sgd-policy " + options.sgd_policy + ": with --policy stationary the sgd M-steps follow the "
                     "stationary policy");
    }
    sgd_policy = SgdPolicy::kStationary;
  }
  if (!(options.max_seconds >= 0.0)) throw BadInput("--max-seconds: must be 0 (no limit) or positive");
  if (options.restarts < 1) throw BadInput("--restarts: " + std::to_string(options.restarts) + " must be at least 1");
  if (!(options.l2 >= 0.0 && std::isfinite(options.l2))) throw BadInput("--l2: must be 0 or a positive number");
  if (options.l2_given && options.algorithm == "irl-star") {
    throw BadInput("--l2: irl-star has no L2 term (its policy is the optimal one of the weights, which does not "
                   "change with their scale); it applies to maxent, maxent-drop and the hdem algorithms");
  }

  Progress progress("learn", options.verbosity.quiet, options.verbosity.progress_interval);
  const std::unique_ptr<HostMdp> model = LoadMdp(options.mdp);
  const MdpView mdp = model->view();
  RequireDiscounted(mdp, options.mdp, "learn");
  AnnounceLargeFile(progress, options.demos);
  host::Demonstrations demos = Take(host::ReadDemonstrationsFile(options.demos));
  Check(host::CheckDemonstrationsMatch(demos, options.demos, mdp, options.mdp));
  const TrajectoryStorage& set = *demos.trajectories;
  if (set.size() == 0) throw BadInput(options.demos + ": no trajectories (the file has only its header)");
  std::vector<std::uint8_t> candidates;
  for (const int s : options.hidden_states) {
    if (s < 0 || s >= mdp.num_states()) {
      throw BadInput("--hidden-states: state " + std::to_string(s) + " is out of range; " + options.mdp + " has " +
                     std::to_string(mdp.num_states()) + " states");
    }
    candidates.resize(static_cast<std::size_t>(mdp.num_states()), 0);
    candidates[static_cast<std::size_t>(s)] = 1;
  }
  if (stochastic && m_step_entry->variant == StochasticMStep::kSgdEmpirical) {
    // SGD-Empirical compares action choices at the E-step's own states, so a feature that does
    // not depend on the action (section 6.3.2: "state-only features") gets no gradient.
    int state_only = 0;
    for (std::int32_t f = 0; f < mdp.num_features(); ++f) {
      bool varies = false;
      for (std::int32_t s = 0; s < mdp.num_states() && !varies; ++s) {
        double first = 0.0;
        bool have_first = false;
        for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
          if (!mdp.IsApplicable(s, a)) continue;
          if (!have_first) {
            first = mdp.Feature(s, a, f);
            have_first = true;
          } else if (mdp.Feature(s, a, f) != first) {
            varies = true;
          }
        }
      }
      state_only += varies ? 0 : 1;
    }
    if (state_only > 0) {
      std::cerr << "irl learn: note: " << state_only << " of " << mdp.num_features()
                << " features do not depend on the action; --m-step sgd-empirical leaves their weights unchanged\n";
    }
  }
  const int horizon = LongestTrajectory(set);
  // Step t of a demonstration weighs discount^t: the MDP's in the stationary form, 1 otherwise.
  const double model_discount = form == MaxEntPolicy::kStationary ? mdp.discount : 1.0;
  const std::string activity = options.algorithm + (hdem || maxent ? " with M-step " + options.m_step : "") + " on " +
                               std::to_string(set.size()) + " trajectories: still running";
  progress.SetActivity(activity.c_str());
  const Deadline deadline = progress.Watch(options.max_seconds);
  const std::uint64_t start = platform::NowNanoseconds();
  const auto features = static_cast<std::size_t>(mdp.num_features());
  Learned learned;
  learned.weights.assign(features, 0.0);

  if (maxent) {
    const HiddenSteps handling = learner->hidden_steps;
    HostArena memory(DemonstrationStatistics::Bytes(mdp.sizes, horizon) + MaxEntWorkspace::Bytes(mdp.sizes, horizon));
    DemonstrationStatistics stats;
    MaxEntWorkspace workspace;
    Expect(stats.Create(memory.arena(), mdp.sizes, horizon), "allocating the statistics");
    Expect(workspace.Create(memory.arena(), mdp.sizes, horizon), "allocating MaxEnt IRL");
    const Status status = ComputeDemonstrationStatistics(mdp, set, handling, model_discount, stats);
    if (status == Status::kHiddenData) throw BadInput(FirstHiddenStep(demos, options.demos));
    Expect(status, "counting the demonstrations' features");
    if (lbfgs) {
      host::MaxEntLbfgsOptions solver;
      solver.deadline = deadline;
      solver.l2 = options.l2;
      solver.policy = form;
      host::MaxEntLbfgsSummary summary;
      Expect(host::SolveMaxEntLbfgs(mdp, stats, solver, workspace, learned.weights, &summary), "MaxEnt IRL (L-BFGS)");
      learned.termination = summary.termination;
      learned.iterations = summary.iterations;
      learned.objective = summary.best_value;
      learned.cap = std::numeric_limits<double>::infinity();
    } else {
      MaxEntOptions solver;
      solver.policy = form;
      solver.method = optimizer;
      solver.optimizer.deadline = deadline;
      solver.lbfgs.deadline = deadline;
      solver.l2 = options.l2;
      OptimizerSummary summary;
      Expect(SolveMaxEnt(mdp, stats, solver, workspace, learned.weights, &summary), "MaxEnt IRL");
      learned.termination = summary.termination;
      learned.iterations = summary.iterations;
      learned.objective = summary.best_value;
      learned.cap = core_lbfgs ? solver.lbfgs.max_magnitude : solver.optimizer.max_magnitude;
    }
  } else if (learner->family == host::LearnerFamily::kIrlStar) {
    HostArena memory(IrlStarWorkspace::Bytes(mdp.sizes, horizon));
    IrlStarWorkspace workspace;
    Expect(workspace.Create(memory.arena(), mdp.sizes, horizon), "allocating IRL*");
    IrlStarOptions star;
    star.optimizer.deadline = deadline;
    std::vector<std::uint8_t> observed;
    if (!candidates.empty()) {
      observed.resize(candidates.size());
      for (std::size_t s = 0; s < candidates.size(); ++s) observed[s] = candidates[s] != 0 ? 0 : 1;
      star.observed_states = observed;
    }
    OptimizerSummary summary;
    Expect(SolveIrlStar(mdp, set, star, workspace, learned.weights, &summary), "IRL*");
    learned.termination = summary.termination;
    learned.iterations = summary.iterations;
      learned.objective = summary.best_value;
  } else {
    HiddenDataEmOptions em;
    em.restarts = options.restarts;
    em.seed = options.seed;
    em.gibbs.seed = options.seed;
    em.deadline = deadline;
    em.hidden_candidates = candidates;
    m_step_entry->ApplyTo(em);
    learner->ApplyTo(em);
    em.m_step.l2 = options.l2;
    em.m_step.method = optimizer;
    em.m_step.policy = form;
    em.stochastic.policy = sgd_policy;
    const bool sampled = learner->sampled();
    const std::int32_t chain_steps = sampled ? set.total_steps() : 0;
    const int block = sampled ? em.gibbs.block_length : 0;
    HostArena memory(HiddenDataEmWorkspace::Bytes(mdp.sizes, horizon, chain_steps, block));
    HiddenDataEmWorkspace workspace;
    Expect(workspace.Create(memory.arena(), mdp.sizes, horizon, chain_steps, block), "allocating Hidden Data EM");
    HiddenDataEmSummary summary;
    const host::MaxEntLbfgsOptions m_step_lbfgs;
    if (lbfgs) em.m_step_hook = host::LbfgsMStepHook(&m_step_lbfgs);
    // Each EM iteration is reported. With complete data and the built-in aeg M-step, EM solves
    // MaxEnt once and has no iterations: that case reports through the deadline's clock alone.
    EmReporter reporter{&progress, em.restarts};
    const bool iterates = HasHiddenSteps(set) || lbfgs || stochastic;
    if (!progress.quiet()) {
      em.observer = EmIterationObserver{&EmReporter::Notify, &reporter};
      if (iterates) progress.SetHeartbeatFactor(3);
    }
    const Status status = SolveHiddenDataEm(mdp, set, em, workspace, learned.weights, &summary);
    if (status == Status::kCapacityExceeded && em.e_step == EStepMethod::kEnumeration) {
      throw BadInput(options.demos + ": a trajectory has more than " + std::to_string(em.max_completions) +
                     " completions for hdem-enumerate; use hdem-exact");
    }
    if (status == Status::kNumericalFailure) {
      throw BadInput(options.demos + ": the observations are impossible under the MDP's transitions" +
                     (candidates.empty() ? std::string() : std::string(" and --hidden-states")));
    }
    Expect(status, "Hidden Data EM");
    learned.termination = summary.termination;
    learned.iterations = summary.iterations;
    learned.weights_at_cap = summary.weights_at_cap;
    learned.cap = stochastic   ? em.stochastic.max_magnitude
                  : core_lbfgs ? em.m_step.lbfgs.max_magnitude
                               : em.m_step.optimizer.max_magnitude;
    learned.entropy = summary.best_entropy;
    if (!sampled) learned.log_likelihood = summary.log_likelihood;
  }
  const double seconds = platform::SecondsSince(start);
  if (learned.weights_at_cap == 0 && learned.cap > 0.0 && std::isfinite(learned.cap)) {
    learned.weights_at_cap = CountAtCap(learned.weights, learned.cap);
  }
  if (learned.weights_at_cap > 0) {
    std::cerr << "irl learn: note: " << learned.weights_at_cap << " of " << features
              << " weights reached the bound of " << Number(learned.cap)
              << ": no soft-max policy matches the demonstrations' feature counts (a deterministic expert?), so "
                 "the answer depends on the bound; --l2 keeps the weights finite\n";
  }

  const HardSolution solution = SolveHard(mdp, Reward(mdp, learned.weights, options.demos), options.demos);
  std::string text = "{\"weights\": [";
  for (std::size_t f = 0; f < features; ++f) text += (f ? ", " : "") + Number(learned.weights[f]);
  text += "], \"policy\": [";
  for (std::size_t s = 0; s < solution.policy.size(); ++s) text += (s ? ", " : "") + std::to_string(solution.policy[s]);
  // How the result was made, then how it came out. A member that does not apply to the learner
  // is null, so that every result has the same members.
  const auto number_or_null = [](double v) { return std::isnan(v) ? std::string("null") : Number(v); };
  const auto name_or_null = [](bool applies, const std::string& name) {
    return applies ? "\"" + name + "\"" : std::string("null");
  };
  text += "], \"algorithm\": \"" + std::string(learner->name) + "\"" +
          ", \"m_step\": " + name_or_null(learner->takes_m_step(), std::string(m_step_entry->name)) +
          ", \"seed\": " + (learner->takes_seed() ? std::to_string(options.seed) : std::string("null")) +
          ", \"restarts\": " + (learner->takes_restarts() ? std::to_string(options.restarts) : std::string("null")) +
          ", \"form\": \"" + (learner->takes_policy_form() ? options.policy : std::string("stationary")) + "\"" +
          ", \"l2\": " + Number(learner->takes_l2() ? options.l2 : 0.0) + ", \"version\": \"" + kVersion + "\"" +
          ", \"termination\": \"" + std::string(TerminationName(learned.termination)) +
          "\", \"iterations\": " + std::to_string(learned.iterations) + ", \"seconds\": " + Short(seconds) +
          ", \"objective\": " + number_or_null(learned.objective) + ", \"entropy\": " + number_or_null(learned.entropy) +
          ", \"log_likelihood\": " + number_or_null(learned.log_likelihood) +
          ", \"weights_at_cap\": " + std::to_string(learned.weights_at_cap) + "}\n";
  Emit(text, options.out);
  const std::string method = hdem ? " with M-step " + options.m_step
                             : maxent ? " with optimizer " + options.m_step
                                      : std::string();
  progress.Summary(options.algorithm + method + " on " + std::to_string(set.size()) + " trajectories: " +
                   TerminationName(learned.termination) + " after " + std::to_string(learned.iterations) +
                   " iterations in " + Short(seconds) + " s");
}

namespace {

/// A log-likelihood for JSON: the number, or null when it is -infinity (the model cannot
/// explain some observed transition, or is unavailable).
std::string LogLikelihood(double value) { return std::isfinite(value) ? Number(value) : "null"; }

/// The error model named on the command line (the registry's names); `auto` gives false.
bool ParseErrorModel(const std::string& text, ErrorModel* model) {
  if (text == "auto") return false;
  const host::ErrorModelEntry* entry = host::FindByName(host::kErrorModels, text);
  if (entry == nullptr || text.find('_') != std::string::npos) {
    throw BadInput("--error-model: \"" + text.substr(0, 40) + "\" is not one of auto, " +
                   host::JoinedNamesOf(host::kErrorModels));
  }
  *model = entry->model;
  return true;
}

}  // namespace

void RunLearnTransitions(const LearnTransitionsOptions& options) {
  if (options.method != "exact" && options.method != "bernstein") {
    throw BadInput("--method: \"" + options.method.substr(0, 40) + "\" is not one of exact, bernstein");
  }
  ErrorModel forced = ErrorModel::kStop;
  const bool fixed_model = ParseErrorModel(options.error_model, &forced);

  Progress progress("learn-transitions", options.verbosity.quiet, options.verbosity.progress_interval);
  const std::unique_ptr<HostMdp> base = LoadMdp(options.mdp);
  const MdpView mdp = base->view();
  AnnounceLargeFile(progress, options.demos);
  host::Demonstrations demos = Take(host::ReadDemonstrationsFile(options.demos));
  Check(host::CheckDemonstrationsMatch(demos, options.demos, mdp, options.mdp));
  progress.Report("read " + options.demos + ": " + std::to_string(demos.trajectories->size()) + " trajectories, " +
                  std::to_string(demos.trajectories->total_steps()) + " steps");
  const host::TransitionFeatureFile file = Take(host::ReadTransitionFeaturesFile(options.features, mdp, options.mdp));
  const TransitionFeatureStorage& model = *file.model;
  const StatePositions positions = file.state_positions();
  if (fixed_model && forced == ErrorModel::kNearbyStates && !positions.available()) {
    throw BadInput(Error{options.features, "positions",
                         "missing; --error-model nearby needs the states' positions"}
                       .Message());
  }
  const TrajectoryStorage& set = *demos.trajectories;

  const std::uint64_t start = platform::NowNanoseconds();
  std::vector<FeatureConstraint> constraints(std::max<std::size_t>(mdp.sizes.rows(), 1));
  ObservedTransitionCounts counts;
  Expect(CountFeatureConstraints(model, set, constraints, &counts), "counting the observed transitions");
  constraints.resize(static_cast<std::size_t>(counts.constraints));
  progress.Report("counted " + std::to_string(counts.transitions) + " observed transitions in " +
                  std::to_string(counts.constraints) + " constraints");
  const std::string activity = "the " + options.method + " feature program over " +
                               std::to_string(counts.constraints) + " constraints: still running";
  progress.SetActivity(activity.c_str());
  const std::int32_t features = model.num_features();
  std::vector<double> probabilities(static_cast<std::size_t>(features), 1.0);
  FeatureProbabilitySummary summary;
  const auto m = static_cast<std::int32_t>(constraints.size());
  if (options.method == "exact") {
    HostArena memory(ExactFeatureSolverWorkspace::Bytes(features, m));
    ExactFeatureSolverWorkspace workspace;
    Expect(workspace.Create(memory.arena(), features, m), "allocating the exact solver");
    ExactFeatureSolverOptions solver;
    solver.deadline = progress.Watch(0.0);
    Expect(SolveFeatureProbabilitiesExact(constraints, features, solver, workspace, probabilities, &summary),
           "the exact feature program");
  } else {
    HostArena memory(BernsteinFeatureSolverWorkspace::Bytes(features, m));
    BernsteinFeatureSolverWorkspace workspace;
    Expect(workspace.Create(memory.arena(), features, m), "allocating the Bernstein solver");
    BernsteinFeatureSolverOptions solver;
    solver.deadline = progress.Watch(0.0);
    Expect(SolveFeatureProbabilitiesBernstein(constraints, features, solver, workspace, probabilities, &summary),
           "the Bernstein feature program");
  }
  progress.Report("solved the " + options.method + " program; residual " + Short(summary.constraint_residual));
  ErrorModelSelection selection;
  Expect(ChooseErrorModel(model, set, positions, &selection), "scoring the error models");
  progress.Report("scored the error models on " + std::to_string(selection.unintended_transitions) +
                  " unintended transitions");
  const ErrorModel chosen = fixed_model ? forced : selection.best;
  const double seconds = platform::SecondsSince(start);

  if (!options.out_mdp.empty()) {
    // The successor slots per state-action that Eq. 5.6 needs depend on the error model (2 for
    // Stop, up to S for Uniform): start small and double until the table fits.
    std::unique_ptr<HostMdp> learned;
    for (std::int32_t successors = 2;; successors = std::min(2 * successors, 255)) {
      MdpSizes sizes = mdp.sizes;
      sizes.successors = successors;
      learned = std::make_unique<HostMdp>(sizes, mdp.discount);
      Expect(learned->reset_status(), "allocating the learned MDP");
      const Status built = BuildTransitionFunction(mdp, model, probabilities, chosen, positions, successors, *learned);
      if (built == Status::kOk) break;
      if (built != Status::kCapacityExceeded) Expect(built, "building the learned transition function");
      if (successors == 255) {
        throw BadInput("--error-model " + std::string(host::NameOf(chosen)) +
                       ": the learned transition function has more than 255 successors for some state-action, "
                       "more than an MDP file holds");
      }
    }
    Check(host::WriteMdpFile(options.out_mdp, learned->view(), base->positions));
  }

  std::string text = "{\"probabilities\": [";
  for (std::size_t f = 0; f < probabilities.size(); ++f) text += (f ? ", " : "") + Number(probabilities[f]);
  text += "], \"error_model\": \"" + std::string(host::NameOf(chosen)) + "\", \"log_likelihoods\": {";
  for (int k = 0; k < kErrorModelCount; ++k) {
    const auto e = static_cast<ErrorModel>(k);
    text += std::string(k ? ", " : "") + "\"" + std::string(host::NameOf(e)) + "\": " + LogLikelihood(selection.LogLikelihood(e));
  }
  text += "}, \"constraints\": " + std::to_string(counts.constraints) + ", \"seconds\": " + Short(seconds) + "}\n";
  Emit(text, options.out);
  progress.Summary(options.method + " on " + std::to_string(counts.transitions) + " observed transitions (" +
                   std::to_string(counts.successes) + " intended) in " + std::to_string(counts.constraints) +
                   " constraints; residual " + Number(summary.constraint_residual) + "; error model " +
                   std::string(host::NameOf(chosen)) + " (" + std::to_string(selection.unintended_transitions) + " unintended)");
}

}  // namespace irl::tools

// ---- Several interacting agents (chapter 6) ------------------------------------------------------

namespace irl::tools {
namespace {

/// The agents' MDPs: one --mdp per agent, or one for all.
struct JointMdps {
  std::vector<std::unique_ptr<HostMdp>> storage;
  std::vector<MdpView> views;
  std::vector<std::string> names;  ///< the path each agent's MDP came from
};

JointMdps LoadJointMdps(const std::vector<std::string>& paths, std::int32_t agents, const std::string& interaction) {
  if (paths.size() != 1 && paths.size() != static_cast<std::size_t>(agents)) {
    throw BadInput("--mdp: " + std::to_string(paths.size()) + " given; " + interaction + " has " +
                   std::to_string(agents) + " agents (give one --mdp for all, or one per agent)");
  }
  JointMdps m;
  for (const std::string& path : paths) m.storage.push_back(LoadMdp(path));
  for (std::int32_t i = 0; i < agents; ++i) {
    const std::size_t k = paths.size() == 1 ? 0 : static_cast<std::size_t>(i);
    m.views.push_back(m.storage[k]->view());
    m.names.push_back(paths[k]);
  }
  return m;
}

std::string JsonList(std::span<const double> values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i > 0 ? ", " : "") + Number(values[i]);
  return text + "]";
}

std::string JsonList(std::span<const std::int32_t> values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i > 0 ? ", " : "") + std::to_string(values[i]);
  return text + "]";
}

}  // namespace

void RunSampleJoint(const SampleOptions& options) {
  if (options.trajectories < 1) {
    throw BadInput("--trajectories: " + std::to_string(options.trajectories) + " must be at least 1");
  }
  if (options.length < 1) throw BadInput("--length: " + std::to_string(options.length) + " must be at least 1");
  Progress progress("sample", options.verbosity.quiet, options.verbosity.progress_interval);
  const host::InteractionFile file = Take(host::ReadInteractionFile(options.interaction));
  const std::int32_t n = file.agents;
  const std::int64_t steps = static_cast<std::int64_t>(options.trajectories) * options.length * n;
  if (steps > kMaxSampleSteps) {
    throw BadInput("--trajectories x --length x agents: " + std::to_string(steps) + " steps exceed the limit of " +
                   std::to_string(kMaxSampleSteps));
  }
  const JointMdps mdps = LoadJointMdps(options.mdps, n, options.interaction);
  Check(host::CheckInteractionMatches(file, options.interaction, mdps.views, mdps.names));
  if (file.equilibrium.empty()) {
    throw BadInput(Error{options.interaction, "equilibrium",
                         "missing; irl sample needs the strategy each agent plays at interactions"}
                       .Message());
  }
  if (options.weights_files.size() != 1 && options.weights_files.size() != static_cast<std::size_t>(n)) {
    throw BadInput("--weights: " + std::to_string(options.weights_files.size()) + " given; " + options.interaction +
                   " has " + std::to_string(n) + " agents (give one --weights for all, or one per agent)");
  }
  if (options.expert != "optimal" && options.expert != "soft") {
    throw BadInput("--expert: \"" + options.expert.substr(0, 40) + "\" is not one of optimal, soft");
  }
  const std::size_t states = static_cast<std::size_t>(mdps.views[0].num_states());
  std::vector<std::uint8_t> hidden(states, 0);
  for (const int s : options.hide_states) {
    if (s < 0 || static_cast<std::size_t>(s) >= states) {
      throw BadInput("--hidden-states: state " + std::to_string(s) + " is out of range; " + mdps.names[0] + " has " +
                     std::to_string(states) + " states (0 to " + std::to_string(states - 1) + ")");
    }
    hidden[static_cast<std::size_t>(s)] = 1;
  }
  std::size_t bytes = 0;
  for (const MdpView& m : mdps.views) bytes += SamplingWorkspace::Bytes(m.sizes);
  HostArena memory(bytes);
  std::vector<SamplingWorkspace> samplers(static_cast<std::size_t>(n));
  for (std::int32_t i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const MdpView& mdp = mdps.views[u];
    const std::string& weights_path = options.weights_files[options.weights_files.size() == 1 ? 0 : u];
    RequireDiscounted(mdp, mdps.names[u], "sample");
    const std::vector<double> weights = LoadWeights(weights_path, mdp, mdps.names[u]);
    const std::vector<double> reward = Reward(mdp, weights, weights_path);
    std::vector<double> policy(mdp.sizes.rows());
    if (options.expert == "soft") {
      policy = SolveSoft(mdp, reward, weights_path).policy;
    } else {
      const HardSolution solution = SolveHard(mdp, reward, weights_path);
      Expect(DeterministicToStochastic(mdp, solution.policy, policy), "converting the optimal policy");
    }
    Expect(samplers[u].Create(memory.arena(), mdp.sizes), "allocating the sampler");
    Expect(PrepareSampling(mdp, policy, {}, samplers[u]), "preparing the sampler");
  }
  const InteractionModel model = file.model();
  const JointAgents agents{mdps.views, samplers, file.equilibrium};
  host::HostTrajectories trajectories(static_cast<std::size_t>(options.trajectories) * static_cast<std::size_t>(n),
                                      static_cast<std::size_t>(steps));
  std::vector<Step> scratch(static_cast<std::size_t>(n) * static_cast<std::size_t>(options.length));
  Rng rng(options.seed);
  Expect(SampleJointTrajectories(model, agents, options.trajectories, options.length, rng, scratch, trajectories),
         "sampling");
  std::int64_t interacting = 0;
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(trajectories.total_steps()));
  Expect(MarkObservedInteractions(model, trajectories, flags), "finding the interactions");
  for (const std::uint8_t f : flags) interacting += f;
  Expect(OccludeStates(hidden, trajectories), "hiding states");
  std::vector<std::int32_t> ids(static_cast<std::size_t>(trajectories.size()));
  for (std::size_t k = 0; k < ids.size(); ++k) ids[k] = static_cast<std::int32_t>(k / static_cast<std::size_t>(n));
  Emit(host::FormatDemonstrations(trajectories, ids), options.out);
  progress.Summary(std::to_string(options.trajectories) + " joint trajectories of " + std::to_string(n) +
                   " agents, at most " + std::to_string(options.length) + " steps each, from the " + options.expert +
                   " experts; " + std::to_string(interacting) + " agent-steps in interactions; seed " +
                   std::to_string(options.seed) + ", " + std::to_string(options.hide_states.size()) + " hidden states");
}

namespace {

/// host::CheckDemonstrationsMatch for each agent's trajectories against that agent's MDP.
void CheckEachAgent(const host::Demonstrations& demos, const std::string& name, std::span<const MdpView> mdps,
                    std::span<const std::string> mdp_names) {
  const TrajectoryStorage& set = *demos.trajectories;
  for (std::size_t i = 0; i < mdps.size(); ++i) {
    host::Demonstrations own;
    own.trajectories = std::make_unique<host::HostTrajectories>(static_cast<std::size_t>(set.size()),
                                                                static_cast<std::size_t>(set.total_steps()));
    for (std::int32_t k = 0; k < set.size(); ++k) {
      if (set.Agent(k) != static_cast<std::int32_t>(i)) continue;
      Expect(own.trajectories->Begin(set.Agent(k)), "copying the demonstrations");
      for (const Step& x : set.Trajectory(k)) Expect(own.trajectories->Append(x), "copying the demonstrations");
      own.trajectory_ids.push_back(demos.trajectory_ids[static_cast<std::size_t>(k)]);
      own.first_lines.push_back(demos.first_lines[static_cast<std::size_t>(k)]);
    }
    Check(host::CheckDemonstrationsMatch(own, name, mdps[i], mdp_names[i]));
  }
}

/// irl learn --interaction with an mhdem learner: the file's equilibrium known; --hidden-states
/// lists where a hidden agent can be.
void RunMultiHiddenDataEm(const LearnOptions& options, const host::MultiLearnerEntry& learner,
                          const host::InteractionFile& file, std::span<const MdpView> mdps, const TrajectoryStorage& joint,
                          std::span<const MdpSizes> sizes, std::span<const std::uint8_t> observed,
                          const std::vector<std::int32_t>& candidates_equilibria, Progress& progress) {
  const auto width = static_cast<std::size_t>(file.agents);
  const bool learned = !candidates_equilibria.empty();
  MultiHiddenDataEmCapacity capacity;
  capacity.agents = file.agents;
  capacity.joint_trajectories = static_cast<std::size_t>(joint.size()) / width;
  capacity.equilibria = std::max<std::int32_t>(1, static_cast<std::int32_t>(candidates_equilibria.size() / width));
  capacity.horizon = std::max(1, LongestTrajectory(joint));
  // The largest block: (S A)^N for the multi-agent block, (S A)^3 for three steps of one agent,
  // S A otherwise (capped: a larger block is refused by the E-step as it meets it).
  const double rows = static_cast<double>(sizes[0].rows());
  double block = rows;
  if (learner.sampler == JointSampler::kAgentsBlocked) block = std::pow(rows, static_cast<double>(width));
  if (learner.sampler == JointSampler::kMultiStepBlocked) block = rows * rows * rows;
  capacity.block_candidates = std::max(static_cast<std::size_t>(std::min(block, 4.0e6)),
                                       candidates_equilibria.size() / width);  // the equilibrium's draw
  if (learner.e_step == JointEStep::kForwardBackward) {
    // The forward messages of the longest joint trajectory: (H + 1) x codes doubles.
    constexpr double kMessageLimit = 1024.0 * 1024.0 * 1024.0;  // bytes
    const std::size_t codes = JointChainCodes(file.agents, sizes[0].states, file.length);
    const double bytes = static_cast<double>(codes) * 8.0 * (static_cast<double>(capacity.horizon) + 1.0);
    if (codes == 0 || bytes > kMessageLimit) {
      throw BadInput(options.algorithm + ": the joint chain of " + std::to_string(file.agents) + " agents on " +
                    std::to_string(sizes[0].states) + " states with interactions of " + std::to_string(file.length) +
                    " steps has " + (codes == 0 ? std::string("too many") : std::to_string(codes)) +
                    " codes per step, " + (codes == 0 ? std::string("far more than") : std::to_string(std::llround(bytes / 1048576.0)) + " MiB of") +
                    " forward messages for " + std::to_string(capacity.horizon) +
                    " steps (at most 1024 MiB); it is the exact reference for small problems: use mhdem-blocked or "
                    "mhdem-blocked-3");
    }
    capacity.joint_codes = codes;
  }
  if (learner.sampler == JointSampler::kAgentPaths) {
    // An index over every code of the joint chain (4 bytes each), and sparse messages.
    constexpr double kIndexLimit = 1024.0 * 1024.0 * 1024.0;  // bytes
    const std::size_t codes = JointChainCodes(file.agents, sizes[0].states, file.length);
    if (codes == 0 || static_cast<double>(codes) * 4.0 > kIndexLimit) {
      throw BadInput(options.algorithm + ": the joint chain of " + std::to_string(file.agents) + " agents on " +
                     std::to_string(sizes[0].states) + " states with interactions of " + std::to_string(file.length) +
                     " steps has " + (codes == 0 ? std::string("too many") : std::to_string(codes)) +
                     " codes, more than its index takes (1024 MiB); use mhdem-blocked-mh or mhdem-blocked");
    }
    capacity.interaction_length = file.length;
  }
  HostArena memory(MultiHiddenDataEmWorkspace::Bytes(sizes, capacity));
  auto workspace = std::make_unique<MultiHiddenDataEmWorkspace>();
  Expect(workspace->Create(memory.arena(), sizes, capacity), "allocating the learner");
  host::ThreadPool pool(2);
  MultiHiddenDataEmOptions solver;
  solver.e_step = learner.e_step;
  solver.gibbs.sampler = learner.sampler;
  solver.gibbs.agent_proposals = learner.agent_proposals;
  solver.gibbs.seed = options.seed;
  solver.equilibrium = file.equilibrium;
  solver.equilibria = candidates_equilibria;
  std::vector<std::uint8_t> candidates;
  if (!observed.empty()) {
    candidates.resize(observed.size());
    for (std::size_t k = 0; k < observed.size(); ++k) candidates[k] = observed[k] != 0 ? 0 : 1;
    solver.hidden_candidates = candidates;
  }
  solver.executor = pool.executor();
  // The platform clock, not the progress reporter's: the agents' M-steps read the deadline on
  // the pool's threads.
  solver.deadline = options.max_seconds > 0.0 ? platform::DeadlineAfterSeconds(options.max_seconds) : Deadline{};
  std::size_t features = 0;
  for (const MdpView& m : mdps) features += static_cast<std::size_t>(m.num_features());
  std::vector<double> weights(features, 0.0);
  MultiHiddenDataEmSummary summary;
  const std::uint64_t start = platform::NowNanoseconds();
  const Status status = SolveMultiHiddenDataEm(file.model(), mdps, joint, solver, *workspace, weights, &summary);
  if (status == Status::kCapacityExceeded) {
    throw Failure(options.algorithm + ": a block or the enumeration has more completions than this learner takes; use "
                                      "mhdem-blocked or mhdem-gibbs");
  }
  Expect(status, options.algorithm);
  const double seconds = platform::SecondsSince(start);
  std::string text = "{\"algorithm\": \"" + options.algorithm + "\", \"agents\": [";
  std::size_t offset = 0;
  const std::size_t rows_count = sizes[0].rows();
  for (std::size_t i = 0; i < width; ++i) {
    const auto f = static_cast<std::size_t>(mdps[i].num_features());
    std::vector<std::int32_t> policy(static_cast<std::size_t>(mdps[i].num_states()));
    Expect(MostProbableActions(mdps[i], workspace->policy(i, rows_count), policy), "the policy");
    text += std::string(i > 0 ? ", " : "") + "{\"weights\": " +
            JsonList(std::span<const double>(weights).subspan(offset, f)) + ", \"policy\": " + JsonList(policy) + "}";
    offset += f;
  }
  if (learned) {
    const std::size_t count = candidates_equilibria.size() / width;
    text += "], \"omega\": " + JsonList(workspace->posterior.first(count)) + ", \"equilibria\": [";
    for (std::size_t e = 0; e < count; ++e) {
      text += (e > 0 ? ", " : "") +
              JsonList(std::span<const std::int32_t>(candidates_equilibria).subspan(e * width, width));
    }
    text += "], \"equilibrium\": " +
            JsonList(std::span<const std::int32_t>(candidates_equilibria)
                         .subspan(static_cast<std::size_t>(summary.equilibrium) * width, width));
  } else {
    text += "], \"omega\": [1], \"equilibrium\": " + JsonList(file.equilibrium);
  }
  text += ", \"termination\": \"" +
          std::string(TerminationName(summary.termination)) + "\", \"iterations\": " +
          std::to_string(summary.iterations) + ", \"draws\": " + std::to_string(summary.draws) +
          (summary.proposals > 0 ? ", \"proposals\": " + std::to_string(summary.proposals) + ", \"accepted\": " +
                                       std::to_string(summary.accepted)
                                 : std::string()) +
          ", \"seed\": " +
          std::to_string(options.seed) + ", \"seconds\": " + Number(std::round(seconds * 1000.0) / 1000.0) +
          ", \"version\": \"" + kVersion + "\"}\n";
  Emit(text, options.out);
  progress.Summary(options.algorithm + " " + TerminationName(summary.termination) + " after " +
                   std::to_string(summary.iterations) + " EM iterations in " +
                   Number(std::round(seconds * 1000.0) / 1000.0) + " s");
}

}  // namespace

void RunLearnJoint(const LearnOptions& options) {
  const host::MultiLearnerEntry* learner = host::FindByName(host::kMultiLearners, options.algorithm);
  if (learner == nullptr) {
    throw BadInput("--algorithm " + options.algorithm.substr(0, 40) + ": with --interaction the learner is one of " +
                   host::JoinedNamesOf(host::kMultiLearners));
  }
  const auto refuse = [&](bool given, const std::string& flag) {
    if (given) throw BadInput(flag + ": " + options.algorithm + " does not use it");
  };
  refuse(options.m_step_given, "--m-step");
  refuse(options.restarts_given, "--restarts");
  refuse(options.l2_given, "--l2");
  refuse(options.sgd_policy_given, "--sgd-policy");
  refuse(options.policy_given, "--policy");
  if (options.trace && (learner->interaction != InteractionHandling::kWeighted || learner->hidden_data_em)) {
    throw BadInput("--trace: only mirl-star-int has an omega trace");
  }
  Progress progress("learn", options.verbosity.quiet, options.verbosity.progress_interval);
  const host::InteractionFile file = Take(host::ReadInteractionFile(options.interaction));
  const std::int32_t n = file.agents;
  const auto width = static_cast<std::size_t>(n);
  const JointMdps mdps = LoadJointMdps(options.mdps, n, options.interaction);
  Check(host::CheckInteractionMatches(file, options.interaction, mdps.views, mdps.names));
  for (std::size_t i = 0; i < width; ++i) RequireDiscounted(mdps.views[i], mdps.names[i], "learn");
  AnnounceLargeFile(progress, options.demos);
  const host::Demonstrations demos = Take(host::ReadDemonstrationsFile(options.demos));
  const std::unique_ptr<host::HostTrajectories> joint = Take(host::ArrangeJointTrajectories(demos, options.demos, n));
  CheckEachAgent(demos, options.demos, mdps.views, mdps.names);
  if (joint->size() == 0) throw BadInput(options.demos + ": no trajectories to learn from");
  const InteractionModel model = file.model();

  // The equilibria: the file's for mirl-star-ne, every pure one of the game for mirl-star-int.
  std::vector<std::int32_t> equilibria;
  if (learner->interaction == InteractionHandling::kKnownEquilibrium) {
    if (file.equilibrium.empty()) {
      throw BadInput(Error{options.interaction, "equilibrium",
                           "missing; " + options.algorithm + " needs the equilibrium played"}
                         .Message());
    }
    equilibria = file.equilibrium;
  } else if (learner->interaction == InteractionHandling::kWeighted) {
    double profiles = 1.0;
    for (std::int32_t i = 0; i < n; ++i) profiles *= static_cast<double>(model.strategies());
    if (profiles > static_cast<double>(kMaxProfiles)) {
      throw BadInput(Error{options.interaction, "strategies",
                           std::to_string(model.strategies()) + " strategies for " + std::to_string(n) +
                               " agents make too many profiles to enumerate (at most " +
                               std::to_string(kMaxProfiles) + ")"}
                         .Message());
    }
    std::int32_t count = 0;
    const Status found = FindPureEquilibria(model.game, n, {}, &count);
    if (found != Status::kOk && found != Status::kCapacityExceeded) {
      throw BadInput(Error{options.interaction, "payoffs", std::string("the game cannot be solved: ") + StatusMessage(found)}
                         .Message());
    }
    if (count == 0) {
      throw BadInput(Error{options.interaction, "payoffs", "the game has no pure Nash equilibrium for mirl-star-int to weigh"}
                         .Message());
    }
    equilibria.resize(static_cast<std::size_t>(count) * width);
    Expect(FindPureEquilibria(model.game, n, equilibria, &count), "finding the equilibria");
  }
  const std::size_t states = static_cast<std::size_t>(mdps.views[0].num_states());
  std::vector<std::uint8_t> observed;
  if (options.hidden_states_given) {
    observed.assign(width * states, 1);
    for (const int s : options.hidden_states) {
      if (s < 0 || static_cast<std::size_t>(s) >= states) {
        throw BadInput("--hidden-states: state " + std::to_string(s) + " is out of range; " + mdps.names[0] + " has " +
                       std::to_string(states) + " states (0 to " + std::to_string(states - 1) + ")");
      }
      for (std::size_t i = 0; i < width; ++i) observed[i * states + static_cast<std::size_t>(s)] = 0;
    }
  }

  std::vector<MdpSizes> sizes;
  for (const MdpView& m : mdps.views) sizes.push_back(m.sizes);
  if (learner->hidden_data_em) {
    RunMultiHiddenDataEm(options, *learner, file, mdps.views, *joint, sizes, observed,
                         learner->interaction == InteractionHandling::kWeighted ? equilibria : std::vector<std::int32_t>{},
                         progress);
    return;
  }
  MirlStarCapacity capacity;
  capacity.agents = n;
  capacity.equilibria = std::max<std::int32_t>(1, static_cast<std::int32_t>(equilibria.size() / width));
  capacity.trajectories = static_cast<std::size_t>(joint->size());
  capacity.steps = static_cast<std::size_t>(joint->total_steps());
  capacity.horizon = std::max(1, LongestTrajectory(*joint));
  MirlStarOptions solver;
  solver.interaction = learner->interaction;
  capacity.trace_rows = options.trace ? solver.optimizer.max_evaluations : 0;
  HostArena memory(MirlStarWorkspace::Bytes(sizes, capacity));
  auto workspace = std::make_unique<MirlStarWorkspace>();
  Expect(workspace->Create(memory.arena(), sizes, capacity), "allocating the learner");
  host::ThreadPool pool(2);
  solver.equilibria = equilibria;
  solver.observed_states = observed;
  solver.executor = pool.executor();
  solver.seed = options.seed;
  // The platform clock, not the progress reporter's: mirl-star's searches read the deadline on
  // the pool's threads.
  solver.optimizer.deadline =
      options.max_seconds > 0.0 ? platform::DeadlineAfterSeconds(options.max_seconds) : Deadline{};
  std::size_t features = 0;
  for (const MdpView& m : mdps.views) features += static_cast<std::size_t>(m.num_features());
  std::vector<double> weights(features, 0.0);
  MirlStarSummary summary;
  const std::uint64_t start = platform::NowNanoseconds();
  progress.Report("learning " + std::to_string(n) + " agents from " + std::to_string(joint->size() / n) +
                  " joint trajectories" +
                  (equilibria.empty() ? std::string() : " with " + std::to_string(equilibria.size() / width) + " equilibria"));
  Expect(SolveMirlStar(model, mdps.views, *joint, solver, *workspace, weights, &summary), options.algorithm);
  const double seconds = platform::SecondsSince(start);

  std::string text = "{\"algorithm\": \"" + options.algorithm + "\", \"agents\": [";
  std::size_t offset = 0;
  for (std::size_t i = 0; i < width; ++i) {
    const auto f = static_cast<std::size_t>(mdps.views[i].num_features());
    text += std::string(i > 0 ? ", " : "") + "{\"weights\": " + JsonList(std::span<const double>(weights).subspan(offset, f)) +
            ", \"policy\": " + JsonList(workspace->policy(i)) + "}";
    offset += f;
  }
  text += "]";
  const std::size_t count = equilibria.size() / width;
  if (learner->interaction == InteractionHandling::kWeighted) {
    text += ", \"omega\": " + JsonList(workspace->best_omega.first(count)) + ", \"equilibria\": [";
    for (std::size_t e = 0; e < count; ++e) {
      text += (e > 0 ? ", " : "") + JsonList(std::span<const std::int32_t>(equilibria).subspan(e * width, width));
    }
    text += "], \"equilibrium\": " +
            JsonList(std::span<const std::int32_t>(equilibria).subspan(static_cast<std::size_t>(summary.equilibrium) * width, width));
  } else if (learner->interaction == InteractionHandling::kKnownEquilibrium) {
    text += ", \"omega\": [1], \"equilibrium\": " + JsonList(equilibria);
  } else {
    text += ", \"omega\": null, \"equilibrium\": null";
  }
  if (options.trace) {
    const auto rows = static_cast<std::size_t>(summary.trace_rows);
    text += ", \"entropy_trace\": " + JsonList(workspace->entropy_trace.first(rows)) + ", \"omega_trace\": [";
    for (std::size_t r = 0; r < rows; ++r) {
      text += (r > 0 ? ", " : "") + JsonList(workspace->omega_trace.subspan(r * count, count));
    }
    text += "]";
  }
  text += ", \"termination\": \"" + std::string(TerminationName(summary.optimizer.termination)) +
          "\", \"iterations\": " + std::to_string(summary.optimizer.iterations) +
          ", \"evaluations\": " + std::to_string(summary.optimizer.evaluations) + ", \"objective\": " +
          Number(summary.objective) + ", \"seed\": " + std::to_string(options.seed) + ", \"seconds\": " +
          Number(std::round(seconds * 1000.0) / 1000.0) + ", \"version\": \"" + kVersion + "\"}\n";
  Emit(text, options.out);
  progress.Summary(options.algorithm + " " + TerminationName(summary.optimizer.termination) + " after " +
                   std::to_string(summary.optimizer.iterations) + " iterations in " +
                   Number(std::round(seconds * 1000.0) / 1000.0) + " s");
}

namespace {

/// The CSV columns of `irl patrol --trials`: the settings first, so that a resumed file can be
/// checked against the command that resumes it, then the outcome.
constexpr const char* kPatrolCsvHeader =
    "map,method,observe_seconds,observability,rollouts,horizon,cpu_scale,time_limit,start,clock,seed,goal_reached,"
    "detected,"
    "timed_out,mission_seconds,learning_seconds,planning_seconds,lba,start_step,end_step,equilibrium";

std::string PatrolSettingsColumns(const PatrolCommandOptions& o) {
  // The transition learners' prior is recorded whether given or not: files written before it
  // existed were learned with the rates as seen, and are not resumed under it.
  const bool learns_features = o.method == "mirl-star-t-int" || o.method == "known-r-t";
  return o.map + "," + o.method + (o.equilibrium_mixture ? "-mixture" : "") + "," + Number(o.observe) + "," + Number(o.observability) + "," +
         std::to_string(o.rollouts) + "," + std::to_string(o.horizon) + "," + Number(o.cpu_scale) + "," +
         Number(o.time_limit) + "," + o.start + "," + (o.no_clock ? "none" : "measured") +
         (o.l2_given ? ";l2=" + Number(o.l2) : "") +
         (o.search_iterations_given ? ";search_iterations=" + std::to_string(o.search_iterations) : "") +
         (o.damaged_wheel_given ? ";damaged_wheel=" + Number(o.damaged_wheel) : "") +
         (o.shared_transitions ? ";shared_transitions" : "") +
         (learns_features ? ";transition_prior=" + Number(o.transition_prior) : "") +
         (o.method == "dbn-em" ? ";dbn_candidates=" + o.dbn_candidates : "");
}

std::string PatrolCsvRow(const PatrolCommandOptions& o, std::uint64_t seed, const host::PatrolRunResult& r) {
  const PatrolAttemptOutcome& x = r.outcome;
  std::string equilibrium;
  for (const std::int32_t k : r.equilibrium) {
    if (!equilibrium.empty()) equilibrium += ' ';
    equilibrium += std::to_string(k);
  }
  const auto round3 = [](double v) { return Number(std::round(v * 1000.0) / 1000.0); };
  return PatrolSettingsColumns(o) + "," + std::to_string(seed) + "," + (x.goal_reached ? "1" : "0") + "," +
         (x.detected ? "1" : "0") + "," + (x.timed_out ? "1" : "0") + "," + round3(x.mission_seconds) + "," +
         round3(x.learning_seconds) + "," + round3(x.planning_seconds) + "," + (r.lba.empty() ? "" : Number(r.MeanLba())) +
         "," + std::to_string(x.start_step) + "," + std::to_string(x.end_step) + "," + equilibrium + "\n";
}

/// One finished attempt read back from a CSV.
struct PatrolCsvAttempt {
  std::uint64_t seed = 0;
  bool goal_reached = false;
  bool detected = false;
  bool timed_out = false;
  double lba = -1.0;
  double learning_seconds = 0.0;
};

/// The attempts of an existing --csv file, checked line by line against the settings.
std::vector<PatrolCsvAttempt> ReadPatrolCsv(const PatrolCommandOptions& o) {
  std::vector<PatrolCsvAttempt> done;
  std::error_code ec;
  if (!std::filesystem::exists(o.csv, ec) || std::filesystem::file_size(o.csv, ec) == 0) return done;
  const std::string text = Take(host::ReadTextFile(o.csv));
  std::size_t line_start = 0;
  int line = 0;
  const std::string settings = PatrolSettingsColumns(o) + ",";
  while (line_start < text.size()) {
    std::size_t end = text.find('\n', line_start);
    if (end == std::string::npos) {
      throw BadInput(o.csv + ":" + std::to_string(line + 1) +
                     ": the last line has no line end (an attempt cut off while it was written?); remove it");
    }
    std::string row = text.substr(line_start, end - line_start);
    if (!row.empty() && row.back() == '\r') row.pop_back();
    line_start = end + 1;
    ++line;
    if (line == 1) {
      if (row != kPatrolCsvHeader) {
        throw BadInput(o.csv + ":1: not a patrol trials file (the header should be " + kPatrolCsvHeader + ")");
      }
      continue;
    }
    if (row.empty()) continue;
    if (row.compare(0, settings.size(), settings) != 0) {
      // The row's settings: its first ten columns.
      std::size_t end = 0;
      for (int c = 0; c < 10 && end != std::string::npos; ++c) end = row.find(',', end == 0 ? 0 : end + 1);
      const std::string written = row.substr(0, std::min<std::size_t>(end == std::string::npos ? row.size() : end, 200));
      throw BadInput(o.csv + ":" + std::to_string(line) + ": written with other settings (" + written +
                     "); resume with the same --map, --method, --observe, --observability, --rollouts, "
                     "--horizon, --cpu-scale, --time-limit, --start, --no-clock, --l2, --search-iterations, "
                     "--damaged-wheel, --shared-transitions, --transition-prior and --dbn-candidates, or write "
                     "to another file");
    }
    std::vector<std::string> cells;
    std::size_t k = settings.size();
    while (true) {
      const std::size_t comma = row.find(',', k);
      cells.push_back(row.substr(k, comma == std::string::npos ? std::string::npos : comma - k));
      if (comma == std::string::npos) break;
      k = comma + 1;
    }
    if (cells.size() != 11) {
      throw BadInput(o.csv + ":" + std::to_string(line) + ": expected 21 columns, found " +
                     std::to_string(cells.size() + 10) + " (an attempt cut off while it was written? remove the line)");
    }
    for (std::size_t c = 1; c <= 3; ++c) {
      if (cells[c] != "0" && cells[c] != "1") {
        throw BadInput(o.csv + ":" + std::to_string(line) + ": goal_reached, detected and timed_out must be 0 or 1");
      }
    }
    PatrolCsvAttempt a;
    try {
      a.seed = ParseSeed(cells[0]);
      a.goal_reached = cells[1] == "1";
      a.detected = cells[2] == "1";
      a.timed_out = cells[3] == "1";
      std::size_t used = 0;
      a.learning_seconds = std::stod(cells[5], &used);
      if (used != cells[5].size()) throw std::invalid_argument("learning_seconds");
      a.lba = cells[7].empty() ? -1.0 : std::stod(cells[7], &used);
      if (!cells[7].empty() && used != cells[7].size()) throw std::invalid_argument("lba");
    } catch (const std::exception&) {
      throw BadInput(o.csv + ":" + std::to_string(line) + ": a seed, an outcome or a number cannot be read");
    }
    done.push_back(a);
  }
  return done;
}

/// The Wilson score interval of `k` successes in `n` at 95 %.
std::pair<double, double> WilsonInterval(int k, int n) {
  if (n == 0) return {0.0, 1.0};
  const double z = 1.959963984540054;
  const double p = static_cast<double>(k) / n;
  const double d = 1.0 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / d;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / d;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

host::PatrolRunOptions PatrolRun(const PatrolCommandOptions& options, const host::PatrolMethodEntry& method,
                                 std::uint64_t seed) {
  host::PatrolRunOptions run;
  run.map = options.map;
  run.method = method.method;
  run.observe_seconds = options.observe;
  run.observability = options.observability;
  run.seed = seed;
  run.time_limit_seconds = options.time_limit;
  run.horizon = options.horizon;
  run.rollouts = options.rollouts;
  run.cpu_scale = options.cpu_scale;
  run.frozen_clock = options.no_clock;
  run.equilibrium_mixture = options.equilibrium_mixture;
  run.picture = options.picture;
  run.observations = options.observations;
  run.l2 = options.l2;
  run.search_iterations = options.search_iterations;
  run.damaged_left_wheel = options.damaged_wheel;
  run.shared_transitions = options.shared_transitions;
  run.transition_prior = options.transition_prior;
  run.dbn_candidates =
      options.dbn_candidates == "neighbours" ? host::PatrolDbnCandidates::kNeighbours : host::PatrolDbnCandidates::kAllStates;
  run.start_rule = options.start == "earliest" ? PatrolStartRule::kEarliestPositive : PatrolStartRule::kBestValue;
  return run;
}

host::PatrolRunResult Attempt(const host::PatrolRunOptions& run) {
  try {
    return host::RunPatrolAttempt(run);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  } catch (const std::runtime_error& e) {
    throw Failure(e.what());
  }
}

}  // namespace

void ParseCpuScale(const std::string& text, PatrolCommandOptions& options) {
  for (const host::PatrolCpuTarget& t : host::kPatrolCpuTargets) {
    if (t.name == text) {
      options.cpu_target = text;
      return;
    }
  }
  double factor = 0.0;
  std::size_t used = 0;
  try {
    factor = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !(factor > 0.0) || !std::isfinite(factor)) {
    throw BadInput("--cpu-scale " + text.substr(0, 40) + ": a positive factor or one of " +
                   host::PatrolCpuTargetNames());
  }
  options.cpu_scale = factor;
}

void RunPatrol(const PatrolCommandOptions& given) {
  PatrolCommandOptions options = given;
  const host::PatrolMethodEntry* method = host::FindPatrolMethod(options.method);
  if (method == nullptr) {
    throw BadInput("--method " + options.method.substr(0, 40) + ": the methods are " + host::PatrolMethodNames());
  }
  if (!options.cpu_target.empty()) options.cpu_scale = host::PatrolCpuScale(options.cpu_target, method->method);
  if (options.l2_given && !host::PatrolUsesHiddenDataEm(method->method)) {
    throw BadInput("--l2: " + options.method + " does not use it (only the Hidden Data EM methods)");
  }
  if (options.damaged_wheel_given && !(options.damaged_wheel > 0.0 && options.damaged_wheel <= 1.0)) {
    std::ostringstream given;
    given << options.damaged_wheel;
    throw BadInput("--damaged-wheel " + given.str() + ": a success probability in (0, 1]");
  }
  if (options.shared_transitions && method->method != host::PatrolMethod::kMirlStarTInt &&
      method->method != host::PatrolMethod::kKnownRT) {
    throw BadInput("--shared-transitions: " + options.method +
                   " does not learn the transition features (only mirl-star-t-int and known-r-t)");
  }
  if (options.equilibrium_mixture &&
      (!host::PatrolSearchesWeights(method->method) || method->method == host::PatrolMethod::kMirlStar ||
       method->method == host::PatrolMethod::kMirlStarNe)) {
    throw BadInput("--equilibrium-mixture: " + options.method +
                   " does not weigh the equilibria by omega (only mirl-star-int, fixed-t-*, mirl-star-t-int and "
                   "dbn-em)");
  }
  if (options.dbn_candidates != "all" && options.dbn_candidates != "neighbours") {
    throw BadInput("--dbn-candidates " + options.dbn_candidates.substr(0, 40) + ": all or neighbours");
  }
  if (options.dbn_candidates_given && method->method != host::PatrolMethod::kDbnEm) {
    throw BadInput("--dbn-candidates: " + options.method + " does not use it (only dbn-em)");
  }
  if (options.transition_prior_given && method->method != host::PatrolMethod::kMirlStarTInt &&
      method->method != host::PatrolMethod::kKnownRT) {
    throw BadInput("--transition-prior: " + options.method +
                   " does not learn the transition features (only mirl-star-t-int and known-r-t)");
  }
  if (options.search_iterations_given && !host::PatrolSearchesWeights(method->method)) {
    throw BadInput("--search-iterations: " + options.method + " does not use it (only the mIRL* methods)");
  }
  if (options.start != "earliest" && options.start != "best") {
    throw BadInput("--start " + options.start.substr(0, 40) + ": best or earliest");
  }
  Progress progress("patrol", options.verbosity.quiet, options.verbosity.progress_interval);
  if (options.trials == 0) {
    if (!options.csv.empty()) throw BadInput("--csv: only with --trials");
    const host::PatrolRunOptions run = PatrolRun(options, *method, options.seed);
    progress.Report("observing for " + Number(options.observe) + " s, then " + options.method);
    const host::PatrolRunResult result = Attempt(run);
    Emit(host::PatrolResultJson(run, result), options.out);
    const PatrolAttemptOutcome& o = result.outcome;
    progress.Summary(std::string(o.goal_reached ? "goal reached" : o.detected ? "detected" : "timed out") + " at " +
                     Number(o.mission_seconds) + " s of mission time; learning took " +
                     Number(std::round(o.learning_seconds * 1000.0) / 1000.0) + " s");
    return;
  }
  if (options.trials < 0 || options.trials > 1000000) throw BadInput("--trials: between 1 and 1000000 attempts");
  if (!options.picture.empty()) throw BadInput("--picture: draws one attempt; not with --trials");
  if (!options.observations.empty()) throw BadInput("--observations: writes one attempt's; not with --trials");
  if (options.csv.empty()) throw BadInput("--trials: give --csv FILE for the attempts (one row each, resumable)");
  if (options.seed > std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(options.trials - 1)) {
    throw BadInput("--seed: the seeds of --trials " + std::to_string(options.trials) + " would pass 2^64 - 1");
  }
  // Settings are checked once before any attempt, so that a bad flag fails at once.
  try {
    host::ValidatePatrolOptions(PatrolRun(options, *method, options.seed));
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  std::vector<PatrolCsvAttempt> done = ReadPatrolCsv(options);
  std::vector<bool> have(static_cast<std::size_t>(options.trials), false);
  std::vector<PatrolCsvAttempt> mine;
  for (const PatrolCsvAttempt& a : done) {
    if (a.seed >= options.seed && a.seed - options.seed < static_cast<std::uint64_t>(options.trials) &&
        !have[a.seed - options.seed]) {
      have[a.seed - options.seed] = true;
      mine.push_back(a);
    }
  }
  std::error_code ec;
  if (!std::filesystem::exists(options.csv, ec) || std::filesystem::file_size(options.csv, ec) == 0) {
    Check(host::WriteTextFile(options.csv, std::string(kPatrolCsvHeader) + "\n"));
  }
  std::ofstream csv(options.csv, std::ios::app | std::ios::binary);
  if (!csv) throw BadInput(options.csv + ": cannot be opened for appending");
  const int resumed = static_cast<int>(mine.size());
  if (resumed > 0) progress.Report(std::to_string(resumed) + " of " + std::to_string(options.trials) +
                                   " attempts already in " + options.csv);
  int reached_so_far = 0;
  for (const PatrolCsvAttempt& m : mine) reached_so_far += m.goal_reached ? 1 : 0;
  for (int k = 0; k < options.trials; ++k) {
    if (have[static_cast<std::size_t>(k)]) continue;
    const std::uint64_t seed = options.seed + static_cast<std::uint64_t>(k);
    const host::PatrolRunResult r = Attempt(PatrolRun(options, *method, seed));
    csv << PatrolCsvRow(options, seed, r);
    csv.flush();
    if (!csv) throw Failure(options.csv + ": cannot be written");
    PatrolCsvAttempt a;
    a.seed = seed;
    a.goal_reached = r.outcome.goal_reached;
    a.detected = r.outcome.detected;
    a.timed_out = r.outcome.timed_out;
    a.learning_seconds = r.outcome.learning_seconds;
    a.lba = r.lba.empty() ? -1.0 : r.MeanLba();
    mine.push_back(a);
    reached_so_far += a.goal_reached ? 1 : 0;
    const int finished = static_cast<int>(mine.size());
    const int width = 30;
    const int filled = finished * width / options.trials;
    progress.Report("[" + std::string(static_cast<std::size_t>(filled), '#') +
                    std::string(static_cast<std::size_t>(width - filled), '.') + "] " + std::to_string(finished) + "/" +
                    std::to_string(options.trials) + ", " + std::to_string(reached_so_far) + " reached the goal");
  }
  int reached = 0, detected = 0, timed_out = 0, with_lba = 0;
  double lba = 0.0, learning = 0.0;
  for (const PatrolCsvAttempt& m : mine) {
    reached += m.goal_reached ? 1 : 0;
    detected += m.detected ? 1 : 0;
    timed_out += m.timed_out ? 1 : 0;
    if (m.lba >= 0.0) {
      lba += m.lba;
      ++with_lba;
    }
    learning += m.learning_seconds;
  }
  const int n = static_cast<int>(mine.size());
  const auto [low, high] = WilsonInterval(reached, n);
  const auto round4 = [](double v) { return Number(std::round(v * 10000.0) / 10000.0); };
  const std::string text =
      "{\"map\": \"" + options.map + "\", \"method\": \"" + options.method + "\", \"attempts\": " + std::to_string(n) +
      ", \"resumed\": " + std::to_string(resumed) + ", \"goal_reached\": " + std::to_string(reached) +
      ", \"detected\": " + std::to_string(detected) + ", \"timed_out\": " + std::to_string(timed_out) +
      ", \"success_rate\": " + round4(n > 0 ? static_cast<double>(reached) / n : 0.0) + ", \"success_ci95\": [" +
      round4(low) + ", " + round4(high) + "], \"mean_lba\": " + (with_lba > 0 ? round4(lba / with_lba) : "null") +
      ", \"mean_learning_seconds\": " + round4(n > 0 ? learning / n : 0.0) + ", \"csv\": \"" + options.csv + "\"}\n";
  Emit(text, options.out);
  progress.Summary(std::to_string(reached) + " of " + std::to_string(n) + " attempts reached the goal");
}

}  // namespace irl::tools
