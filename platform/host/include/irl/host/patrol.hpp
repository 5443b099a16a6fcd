#pragma once
/// \file
/// One attempt of the patrol penetration task on the host (`irl patrol`): the small map's two
/// patrollers simulated with their true policies and equilibrium, the observer of
/// irl/domains/patrol_task.hpp with a learner chosen by name, the platform clock charged to the
/// mission and the host's two-thread pool for the learners that use it.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "irl/domains/patrol_dynamics.hpp"
#include "irl/domains/patrol_task.hpp"

namespace irl::host {

/// The observer's methods (`irl patrol --method`).
enum class PatrolMethod : std::uint8_t {
  kKnownPolicy,  ///< the true weights and equilibrium (the upper bound of section 7.1.2)
  /// Known R/T (section 7.3.1): the true weights and equilibrium, the patrollers' T learned
  /// as mirl-star-t-int learns it; the upper bound of the methods that learn T.
  kKnownRT,
  /// Known R with a fixed T (section 7.3.1): the true weights and equilibrium, every move and
  /// turn assumed to succeed with 70, 80, 90 or 95 % (else the patroller stays).
  kKnownR70,
  kKnownR80,
  kKnownR90,
  kKnownR95,
  kRandom,       ///< observations ignored, a random wait, the shortest path (the lower bound)
  kMirlStar,     ///< mIRL*: interactions neither learned nor predicted
  kMirlStarNe,   ///< mIRL*+ne: the equilibrium played is given
  kMirlStarInt,  ///< mIRL*+Int: every pure equilibrium weighed, the most likely one predicted
  /// mIRL*+Int with the patrollers' T not known but assumed: every move and turn succeeds with
  /// 70, 80, 90 or 95 % (else the patroller stays), in learning and in prediction (the fixed-T
  /// baselines of section 7.3); the patrollers' true rate is 92.5 %.
  kFixedT70,
  kFixedT80,
  kFixedT90,
  kFixedT95,
  /// mIRL*/T+Int: the patrollers' T learned from the same observations first (chapter 5: the
  /// transition features' success probabilities by the exact program, the error model by
  /// Eq. 5.5), then mIRL*+Int and the prediction with it.
  kMirlStarTInt,
  /// DBN_EM (section 7.3.1): each patroller's T(s, a, s') learned as a table by EM from the
  /// observed steps, with no transition features (irl/dynamics/dbn_em.hpp), then mIRL*+Int
  /// and the prediction with it.
  kDbnEm,
  kHdemGibbs,    ///< multi-agent Hidden Data EM (section 6.3, equilibrium known), Gibbs E-step
  kHdemBlocked,  ///< ... blocked Gibbs: one agent's state and action at a step
  kHdemMaBlocked,  ///< ... multi-agent blocked Gibbs: every agent's state and action at a step
  kHdemBlocked3,   ///< ... blocked Gibbs over three steps of one agent
  kMhdemInt,       ///< multi-agent Hidden Data EM that also learns the equilibrium (blocked Gibbs)
};

/// A robot processor for `irl patrol --cpu-scale NAME`: how many times longer than `irl patrol`
/// on this project's build machine (an AMD EPYC virtual machine, the learner on two threads)
/// the processor takes for the same decision on one core, from the firmware program's
/// measurements (firmware_demo/README.md): the Cortex-M7 at 600 MHz from its instruction counts
/// under QEMU at a cycle per instruction, the Cortex-A72 at 1.5 GHz an estimate from
/// instruction counts. The factor depends on the learner: Hidden Data EM's M-steps run on both
/// host threads, mIRL*+Int's evaluations gain little from the second, and the host runs Hidden
/// Data EM's soft value iterations at a lower instruction rate than mIRL*'s value iterations,
/// while the estimates charge both alike.
struct PatrolCpuTarget {
  std::string_view name;
  double mirl_star;        ///< the mIRL* methods (and those that learn nothing)
  double hidden_data_em;   ///< the Hidden Data EM methods
};

inline constexpr PatrolCpuTarget kPatrolCpuTargets[] = {
    {"host", 1.0, 1.0},
    // mIRL*+Int: about 0.84 s (0.69 to 0.99) against 0.083 s; Hidden Data EM about 9.4 s (8.4 to 10.5) against 0.80 s.
    {"cortex-a72", 10.0, 12.0},
    // mIRL*+Int: 2.28e9 instructions, 3.8 s, against 0.083 s; Hidden Data EM 23.6e9, 39 s, against 0.80 s.
    {"cortex-m7", 45.0, 49.0},
};

struct PatrolMethodEntry {
  std::string_view name;
  PatrolMethod method;
  std::string_view summary;
};

/// The success probability the observer assumes for the patrollers' moves under `method`: the
/// fixed-T methods' 0.7 to 0.95 (fixed-t-*, known-r-70 to -95), else the true one
/// (PatrolOptions::success_probability).
[[nodiscard]] double PatrolAssumedSuccess(PatrolMethod method);

/// Whether `method` is one of multi-agent Hidden Data EM's (hdem-*, mhdem-int).
[[nodiscard]] constexpr bool PatrolUsesHiddenDataEm(PatrolMethod method) { return method >= PatrolMethod::kHdemGibbs; }
/// Whether `method` searches for the weights with mIRL*'s Nelder-Mead (mirl-star*, fixed-t-*, dbn-em).
[[nodiscard]] constexpr bool PatrolSearchesWeights(PatrolMethod method) {
  return method >= PatrolMethod::kMirlStar && method < PatrolMethod::kHdemGibbs;
}
/// Whether `method` learns the patrollers' transition functions from its observations.
[[nodiscard]] constexpr bool PatrolLearnsTransitions(PatrolMethod method) {
  return method == PatrolMethod::kKnownRT || method == PatrolMethod::kMirlStarTInt || method == PatrolMethod::kDbnEm;
}
/// Whether `method` is given the patrollers' true weights and equilibrium (known-policy, known-r-*).
[[nodiscard]] constexpr bool PatrolKnowsWeights(PatrolMethod method) { return method <= PatrolMethod::kKnownR95; }

/// The factor of the target called `name` for `method`; 0 when there is no such target.
[[nodiscard]] double PatrolCpuScale(std::string_view name, PatrolMethod method);

/// "host, cortex-a72, cortex-m7".
[[nodiscard]] std::string PatrolCpuTargetNames();

inline constexpr PatrolMethodEntry kPatrolMethods[] = {
    {"known-policy", PatrolMethod::kKnownPolicy, "the patrollers' true policies and equilibrium (upper bound)"},
    {"known-r-t", PatrolMethod::kKnownRT,
     "Known R/T: the true weights and equilibrium, the patrollers' transition function learned as mirl-star-t-int does"},
    {"known-r-70", PatrolMethod::kKnownR70, "Known R: the true weights and equilibrium, every move assumed to succeed 70 %"},
    {"known-r-80", PatrolMethod::kKnownR80, "Known R: the true weights and equilibrium, every move assumed to succeed 80 %"},
    {"known-r-90", PatrolMethod::kKnownR90, "Known R: the true weights and equilibrium, every move assumed to succeed 90 %"},
    {"known-r-95", PatrolMethod::kKnownR95, "Known R: the true weights and equilibrium, every move assumed to succeed 95 %"},
    {"random", PatrolMethod::kRandom, "observations ignored; a random wait, then the shortest path (lower bound)"},
    {"mirl-star", PatrolMethod::kMirlStar, "mIRL*: each patroller learned alone, interactions not predicted"},
    {"mirl-star-ne", PatrolMethod::kMirlStarNe, "mIRL*+ne: the equilibrium played given, weights learned"},
    {"mirl-star-int", PatrolMethod::kMirlStarInt,
     "mIRL*+Int: every pure equilibrium weighed by omega; the one of the largest omega predicted"},
    {"fixed-t-70", PatrolMethod::kFixedT70, "mIRL*+Int with every move assumed to succeed 70 % of the time"},
    {"fixed-t-80", PatrolMethod::kFixedT80, "mIRL*+Int with every move assumed to succeed 80 % of the time"},
    {"fixed-t-90", PatrolMethod::kFixedT90, "mIRL*+Int with every move assumed to succeed 90 % of the time"},
    {"fixed-t-95", PatrolMethod::kFixedT95, "mIRL*+Int with every move assumed to succeed 95 % of the time"},
    {"mirl-star-t-int", PatrolMethod::kMirlStarTInt,
     "mIRL*/T+Int: the patrollers' transition function learned from the observations, then mIRL*+Int with it"},
    {"dbn-em", PatrolMethod::kDbnEm,
     "DBN_EM: each patroller's transition table learned by EM without transition features, then mIRL*+Int with it"},
    {"hdem-gibbs", PatrolMethod::kHdemGibbs, "multi-agent Hidden Data EM, equilibrium given, Gibbs E-step (section 7.2)"},
    {"hdem-blocked", PatrolMethod::kHdemBlocked,
     "multi-agent Hidden Data EM, equilibrium given, blocked Gibbs: one agent's state and action at a step"},
    {"hdem-ma-blocked", PatrolMethod::kHdemMaBlocked,
     "multi-agent Hidden Data EM, equilibrium given, multi-agent blocked Gibbs: every agent at a step"},
    {"hdem-blocked-3", PatrolMethod::kHdemBlocked3,
     "multi-agent Hidden Data EM, equilibrium given, blocked Gibbs over three steps of one agent"},
    {"mhdem-int", PatrolMethod::kMhdemInt,
     "multi-agent Hidden Data EM that learns the equilibrium too (blocked Gibbs; beyond the dissertation)"},
};

/// The entry of `name`, or nullptr.
[[nodiscard]] const PatrolMethodEntry* FindPatrolMethod(std::string_view name);
/// "known-policy, known-r-t, ..." for messages.
[[nodiscard]] std::string PatrolMethodNames();

/// The outcomes dbn-em's table may give a state-action (`irl patrol --dbn-candidates`).
enum class PatrolDbnCandidates : std::uint8_t {
  kAllStates,   ///< every state: a full table T(s, a, .) over the 124 states, as the dissertation's DBN
  kNeighbours,  ///< the states the map's actions lead to from s (the cells ahead, the turns, staying)
};

/// Settings of one attempt.
struct PatrolRunOptions {
  std::string map = "small";
  PatrolMethod method = PatrolMethod::kMirlStarInt;
  double observe_seconds = 180.0;
  double observability = 0.5;
  std::uint64_t seed = 7;
  double time_limit_seconds = 1200.0;  ///< 20 minutes (section 7.1.1)
  std::int32_t horizon = 60;           ///< steps of the time-extended MDP
  std::int32_t rollouts = 1;           ///< projections averaged by the forecast
  double cpu_scale = 1.0;              ///< mission seconds per measured second of computing
  std::int32_t threads = 2;            ///< the learner's pool
  std::int32_t warmup = 60;            ///< steps the patrollers walk before the observation starts
  /// mirl-star-int: draw each projection's equilibrium by omega (the mixture of Eq. 6.6) instead
  /// of predicting with the equilibrium of the largest omega only.
  bool equilibrium_mixture = false;
  /// When the observer leaves its start (domains/patrol_task.hpp).
  PatrolStartRule start_rule = PatrolStartRule::kBestValue;
  /// The Hidden Data EM methods: precision of the M-step's Gaussian prior (MaxEntOptions::l2);
  /// kPatrolHiddenDataEmL2 (domains/patrol_task.hpp) says why 0.03.
  double l2 = kPatrolHiddenDataEmL2;
  /// The mIRL* methods: most Nelder-Mead iterations (NelderMeadOptions::max_iterations; 0: only
  /// the evaluation budget); kPatrolMirlStarIterations (domains/patrol_task.hpp) says why 125.
  std::int32_t search_iterations = kPatrolMirlStarIterations;
  /// Above 0: the patrollers' true transition functions come from transition features (section
  /// 7.3: left wheel, right wheel, navigation, floor; Eq. 5.1, the Stop error model), sound ones
  /// kPatrolSoundWheel and kPatrolSoundFloor, and the second patroller's left wheel succeeds with
  /// this probability (R15's damaged wheel; Known Policy knows it, the other methods do not).
  /// 0: both walk the map's T, 92.5 % (section 7.2).
  double damaged_left_wheel = 0.0;
  /// mirl-star-t-int and known-r-t: learn one transition function from both patrollers'
  /// observed steps and give it to both (as the firmware program does), not one per patroller.
  bool shared_transitions = false;
  /// mirl-star-t-int and known-r-t: the pseudo-count of the Beta prior on each seen success rate
  /// of the transition features, with the constraints weighed by their attempts
  /// (PatrolDynamicsOptions, kPatrolTransitionPrior says why 0.5); 0: the dissertation's program,
  /// the rates as seen and the constraints weighed alike.
  double transition_prior = kPatrolTransitionPrior;
  /// dbn-em: the outcomes its table may give a state-action; a state-action never seen keeps
  /// its uniform start over them.
  PatrolDbnCandidates dbn_candidates = PatrolDbnCandidates::kAllStates;
  /// When not empty, a PNG of the attempt is written here (docs/patrol.md: the picture).
  std::string picture;
  /// When not empty, what the observer saw during its observation is written here as a
  /// demonstrations CSV (docs/formats.md): one joint trajectory, a part per patroller, hidden
  /// steps as empty cells. `irl learn` reads it; firmware_demo embeds one.
  std::string observations;
  /// A clock that returns 0 always: the computing costs no mission time, so that an attempt is
  /// the same on every machine (tests); the measured seconds are then reported as 0.
  bool frozen_clock = false;
};

/// What an attempt did.
struct PatrolRunResult {
  PatrolAttemptOutcome outcome{};
  std::vector<double> weights;           ///< N x F learned (true for known-policy and known-r-*, empty for random)
  std::vector<double> lba;               ///< per patroller; empty for random
  std::vector<std::int32_t> equilibrium; ///< the most likely profile at interactions; empty if none
  std::vector<double> omega;             ///< mirl-star-int: omega of each pure equilibrium (FindPureEquilibria's order)
  std::vector<std::int32_t> true_equilibrium;
  std::vector<std::int32_t> visible_cells;  ///< hallway cells the observer sees
  std::int32_t observed_steps = 0;          ///< patroller steps seen during the observation
  /// mirl-star-t-int and known-r-t: each patroller's learned transition function at the last
  /// decision, its features' probabilities (left wheel, right wheel, navigation, floor) and
  /// error model; empty otherwise.
  std::vector<std::vector<double>> feature_probabilities;
  std::vector<std::string> error_model;
  /// dbn-em: per patroller at the last decision, the EM iterations, the observations' log
  /// likelihood and the state-action rows seen with their outcome (of the 496); empty otherwise.
  std::vector<std::int32_t> dbn_em_iterations;
  std::vector<double> dbn_em_log_likelihood;
  std::vector<std::int32_t> dbn_em_rows_seen;
  std::int32_t agents = 2;
  std::int32_t features = kPatrolFeatures;
  std::string learner_status = "ok";

  /// The LBA averaged over the patrollers; 0 when there is none (random).
  [[nodiscard]] double MeanLba() const {
    double mean = 0.0;
    for (const double x : lba) mean += x / static_cast<double>(lba.size());
    return mean;
  }
};

/// Throws std::invalid_argument with a one-line message naming the flag if `options` cannot run.
void ValidatePatrolOptions(const PatrolRunOptions& options);

/// Runs one attempt (ValidatePatrolOptions first). Throws std::invalid_argument with a one-line message on bad options
/// (an unknown map, an observation longer than the time limit, a non-positive scale) and
/// std::runtime_error if a solver fails on valid input.
[[nodiscard]] PatrolRunResult RunPatrolAttempt(const PatrolRunOptions& options);

/// The result as one JSON object (one line, keys in a fixed order); "path" lists the observer's
/// cells from its departure as [x, y] map coordinates (cells, x east, y north, the centre at 0, 0).
[[nodiscard]] std::string PatrolResultJson(const PatrolRunOptions& options, const PatrolRunResult& result);

}  // namespace irl::host
