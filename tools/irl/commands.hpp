#pragma once
// The subcommands of the `irl` program. Each Run* function reads its inputs, does its work and
// writes its JSON or CSV result to standard output or to the --out file. Bad input of any kind
// throws BadInput (exit status 2); a solver that fails on valid input throws Failure (status 1).

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "irl/domains/patrol_dynamics.hpp"
#include "irl/domains/patrol_task.hpp"
#include "irl/learning/maxent.hpp"

namespace irl::tools {

/// Input that cannot be used: a flag, a file or a combination of them. The message is one line
/// that names the file (or flag), the place in it and the problem.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A computation that failed on input that was accepted.
class Failure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest trajectories x length that `irl sample` produces.
inline constexpr std::int64_t kMaxSampleSteps = 10'000'000;
/// Largest state count for which `irl evaluate` solves the dense S x S system exactly (32 MB);
/// larger MDPs are evaluated iteratively on the sparse table.
inline constexpr std::int32_t kMaxDenseEvaluateStates = 2'000;

/// What every subcommand prints on standard error besides errors.
struct Verbosity {
  bool quiet = false;              ///< --quiet: no progress and no summary line
  double progress_interval = 1.0;  ///< --progress-interval: least seconds between progress lines
};

struct SolveOptions {
  Verbosity verbosity;
  std::string mdp;
  std::string weights;
  std::string out;    ///< empty: standard output
  bool soft = false;  ///< maximum-entropy (soft) value iteration and its stochastic policy
};

struct SampleOptions {
  Verbosity verbosity;
  std::string mdp;
  std::string weights;
  std::string out;
  int trajectories = 0;
  int length = 0;  ///< steps per trajectory at most: an episode ends at a terminal state
  std::uint64_t seed = 0;
  std::vector<int> hide_states;
  std::string expert = "optimal";
  std::string interaction;                ///< irl-interaction/1 file: sample joint demonstrations
  std::vector<std::string> mdps;          ///< every --mdp (several only with --interaction)
  std::vector<std::string> weights_files; ///< every --weights  ///< optimal (value iteration) or soft (irl solve --soft's policy)
};

struct EvaluateOptions {
  Verbosity verbosity;
  std::string mdp;
  std::string true_weights;
  std::string learned_weights;  ///< exactly one of learned_weights and policy is set
  std::string policy;
  std::string out;
};

struct LearnOptions {
  Verbosity verbosity;
  std::string mdp;
  std::string demos;
  std::string algorithm;          ///< maxent, maxent-drop, irl-star, hdem-enumerate, hdem-exact, ...
  /// lbfgs (the core's), lbfgs-ceres, aeg (maxent, maxent-drop, hdem-*); sgd, sgd-approx, sgd-empirical (hdem-*)
  std::string m_step = "lbfgs";
  bool m_step_given = false;  ///< --m-step was on the command line
  std::string policy = "time-indexed";  ///< the learner's model: time-indexed or stationary
  bool policy_given = false;            ///< --policy was on the command line
  std::string sgd_policy = "time-indexed";  ///< the sgd M-steps' policy: time-indexed or stationary
  bool sgd_policy_given = false;            ///< --sgd-policy was on the command line
  std::uint64_t seed = 1;
  double max_seconds = 0.0;       ///< 0: no limit
  int restarts = 1;
  bool restarts_given = false;       ///< --restarts was on the command line
  bool seed_given = false;           ///< --seed was on the command line
  bool hidden_states_given = false;  ///< --hidden-states was on the command line
  double l2 = MaxEntOptions{}.l2;  ///< precision of the Gaussian prior on the weights (maxent and hdem)
  bool l2_given = false;           ///< --l2 was on the command line
  std::vector<int> hidden_states;  ///< where a hidden agent can be (Hidden Data EM); empty: anywhere
  std::string out;
  std::string interaction;         ///< irl-interaction/1 file: learn the agents of joint demonstrations
  std::vector<std::string> mdps;   ///< every --mdp (several only with --interaction)
  bool trace = false;              ///< --trace: the omega trace of mirl-star-int
};

struct LearnTransitionsOptions {
  Verbosity verbosity;
  std::string mdp;
  std::string demos;
  std::string features;             ///< transition-features JSON (irl-transition-features/1)
  std::string method = "exact";     ///< exact (the core penalty method + BFGS), bernstein
  std::string error_model = "auto";  ///< auto, stop, other-actions, nearby, uniform
  std::string out_mdp;              ///< empty: no MDP written
  std::string out;
};

struct ExampleOptions {
  Verbosity verbosity;
  std::string out;  ///< a directory, created if missing
};

/// The value of --seed: decimal digits of an integer in [0, 2^64). Throws BadInput otherwise.
std::uint64_t ParseSeed(const std::string& text);

/// `irl patrol`: one attempt of the patrol penetration task.
struct PatrolCommandOptions {
  Verbosity verbosity;
  std::string map = "small";
  std::string method = "mirl-star-int";
  double observe = 180.0;
  double observability = 0.5;
  std::uint64_t seed = 7;
  double time_limit = 1200.0;
  int horizon = 60;
  int rollouts = 1;
  double cpu_scale = 1.0;
  /// --cpu-scale NAME: a robot processor of host::kPatrolCpuTargets, whose factor for the
  /// method replaces cpu_scale.
  std::string cpu_target;
  bool no_clock = false;
  bool equilibrium_mixture = false;
  std::string picture;  ///< --picture FILE.png
  std::string observations;  ///< --observations FILE.csv: what the observer saw
  double l2 = 0.03;     ///< --l2, the Hidden Data EM methods (host::PatrolRunOptions::l2)
  bool l2_given = false;
  /// --search-iterations, the mIRL* methods (host::PatrolRunOptions::search_iterations)
  int search_iterations = kPatrolMirlStarIterations;
  bool search_iterations_given = false;
  /// --transition-prior, mirl-star-t-int and known-r-t (host::PatrolRunOptions::transition_prior)
  double transition_prior = kPatrolTransitionPrior;
  bool transition_prior_given = false;
  /// --dbn-candidates, dbn-em: all or neighbours (host::PatrolRunOptions::dbn_candidates)
  std::string dbn_candidates = "all";
  bool dbn_candidates_given = false;
  double damaged_wheel = 0.0;       ///< --damaged-wheel P (host::PatrolRunOptions::damaged_left_wheel)
  bool damaged_wheel_given = false;
  bool shared_transitions = false;  ///< --shared-transitions (mirl-star-t-int, known-r-t)
  std::string start = "best";  ///< --start best|earliest
  std::string out;
  int trials = 0;    ///< --trials N: attempts with seeds seed .. seed + N - 1
  std::string csv;   ///< --csv FILE: one row per attempt, appended as each ends; resumed
};

/// `irl solve`: {"policy": [...], "values": [...]} of the optimal (or soft-optimal) policy.
void RunSolve(const SolveOptions& options);
/// `irl sample`: a demonstrations CSV drawn from the optimal policy, with states hidden.
void RunSample(const SampleOptions& options);
/// `irl evaluate`: {"ile": x, "lba": y} of a learned reward or policy against the true reward.
void RunEvaluate(const EvaluateOptions& options);
/// `irl learn`: {"weights": [...], "policy": [...], "termination": "...", "iterations": n,
/// "seconds": t} of the chosen learner on a demonstrations file.
void RunLearn(const LearnOptions& options);
/// `irl sample --interaction`: joint demonstrations of several agents played with the file's
/// equilibrium.
void RunSampleJoint(const SampleOptions& options);
/// `irl learn --interaction`: {"algorithm", "agents": [{"weights", "policy"}, ...], "omega",
/// "equilibrium", ...} of mirl-star, mirl-star-ne or mirl-star-int on joint demonstrations.
void RunLearnJoint(const LearnOptions& options);
/// `irl learn-transitions`: {"probabilities": [...], "error_model": "...", "log_likelihoods":
/// {...}, "constraints": n, "seconds": t} of the transition-feature probabilities learned from
/// the observed steps (chapter 5), and optionally the MDP with the learned T (Eq. 5.6).
void RunLearnTransitions(const LearnTransitionsOptions& options);
/// `irl example`: writes DIR/mdp.json, DIR/weights.json and DIR/features.json (the transition
/// features of the gridworld's moves, for learn-transitions) of the built-in gridworld.
void RunExample(const ExampleOptions& options);

/// `irl patrol`: {"goal_reached", "detected", "timed_out", "mission_seconds",
/// "learning_seconds", "lba", "weights", ...} of one attempt (irl/host/patrol.hpp).
/// Reads `--cpu-scale`: a positive factor into options.cpu_scale, or a target's name
/// (host::kPatrolCpuTargets) into options.cpu_target; BadInput otherwise.
void ParseCpuScale(const std::string& text, PatrolCommandOptions& options);
void RunPatrol(const PatrolCommandOptions& options);

}  // namespace irl::tools
