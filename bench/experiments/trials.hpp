#pragma once
/// \file
/// One trial of each reproduction experiment (R1-R9, R16-R18 of docs/gallery/README.md, and the L2
/// sweep that chooses the default L2 weight and restarts) as a plain function of its setup and
/// a seed. The sweeps run many of them and write the CSV rows; the reproduction tests run a few
/// and assert the dissertation's claims on the numbers.
///
/// Seeds. A trial draws the problem (a random MDP), the expert's demonstrations, the occlusion
/// and the learner's own randomness from separate streams of its one seed (SeedStream), so
/// that trials with the same seed share what they should: the R1 trial with 10 trajectories and
/// the R2 trial with 0 occluded states see the same MDP and the same trajectories (and so give
/// the same numbers), every method of R3-R5 learns from the same demonstrations, and a trial
/// with more trajectories sees the same first ones plus new ones.
///
/// Scoring. Every learned weight vector is scored the same way: its reward is solved optimally
/// by value iteration on the expert's MDP, and that deterministic policy is evaluated under the
/// true reward (ILE and LBA, section 2.6). In the ball-sorting task the weights are transferred
/// to the robot's MDP instead and its optimal policy is scored as in Table 4.1.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "irl/domains/domains.hpp"
#include "irl/host/learners.hpp"
#include "irl/irl.hpp"
#include "statistics.hpp"

namespace irl::experiments {

/// An independent 64-bit seed for `stream` of the trial seed `seed` (SplitMix64 of both).
[[nodiscard]] std::uint64_t SeedStream(std::uint64_t seed, std::uint64_t stream);

/// The learners of chapter 4 and the baselines of section 4.4.2.
enum class Learner : std::uint8_t {
  kMaxEntDrop,      ///< "MaxEnt IRL": MaxEnt with the occluded steps dropped (HiddenSteps::kDropHidden)
  kIrlStar,         ///< IRL* (Eq. 4.1, Q - V objective)
  kHiddenDataEm,    ///< Hidden Data EM with the forward-backward E-step
  kMaxEntComplete,  ///< MaxEnt on the complete trajectories ("occlusion-free control")
};

/// "maxent_drop", "irl_star", "hdem" or "maxent_complete" (the names in the CSV files).
[[nodiscard]] const char* LearnerName(Learner learner);
/// Reads a LearnerName; false if it is not one.
[[nodiscard]] bool ParseLearner(const std::string& name, Learner* learner);

/// Where IRL*'s Nelder-Mead starts. Its program is not convex and its objective depends on the
/// weights through the optimal policy, so the start matters. At zero weights every action ties:
/// Q - V vanishes on every observed step, and when no feature is observed (ball sorting, where
/// every feature sits on a hidden grab or release) the objective is exactly 0 there, a global
/// minimum that says nothing.
enum class IrlStarStart : std::uint8_t {
  kZero,    ///< all weights 0; the initial simplex steps along each feature
  kRandom,  ///< uniform in [-1, 1] from the trial's learner stream, as Hidden Data EM starts
};

[[nodiscard]] const char* IrlStarStartName(IrlStarStart start);
[[nodiscard]] bool ParseIrlStarStart(const std::string& name, IrlStarStart* start);

/// How one learning run went, scored against the true reward.
struct LearningOutcome {
  Status status = Status::kOk;  ///< the first failure of the trial, or kOk
  LearningMetrics metrics{};    ///< ILE and LBA of the learned reward's optimal policy
  double seconds = 0.0;         ///< time spent in the learner alone
  int total_steps = 0;          ///< steps in the demonstrations
  int hidden_steps = 0;         ///< steps whose state is hidden
  int iterations = 0;           ///< optimiser evaluations (IRL*, MaxEnt) or EM iterations
  std::vector<double> weights;  ///< the learned weights
};

// ---------------------------------------------------------------------------------------------
// R1, R2: IRL* on random MDPs (Figs. 2.6 and 4.1)
// ---------------------------------------------------------------------------------------------

/// A random MDP with 6 states and 4 actions (1 to 3 successors per state-action, 4 binary
/// features of density 0.5, discount 0.9, true weights uniform in [-1, 1]), solved optimally; the
/// expert's `trajectories` trajectories of `length` steps from a uniform start; the first
/// `occluded_states` states of a random permutation (drawn once per trial, so the hidden sets are
/// nested as the count grows) hidden in every trajectory; IRL* told which states it cannot see.
struct RandomMdpTrial {
  int trajectories = 10;
  int length = 10;
  int occluded_states = 0;
  IrlStarStart irl_star_start = IrlStarStart::kZero;
};

[[nodiscard]] LearningOutcome RunRandomMdpTrial(const RandomMdpTrial& setup, std::uint64_t seed);

// ---------------------------------------------------------------------------------------------
// L2: the weight of the MaxEnt L2 term and the restarts of Hidden Data EM
// ---------------------------------------------------------------------------------------------

/// Who demonstrates.
enum class ExpertKind : std::uint8_t {
  kOptimal,  ///< the optimal deterministic policy of value iteration (`irl sample --expert optimal`)
  kSoft,     ///< the stationary soft-max policy of discounted soft value iteration (`--expert soft`)
};

/// "optimal" or "soft".
[[nodiscard]] const char* ExpertKindName(ExpertKind expert);
[[nodiscard]] bool ParseExpertKind(const std::string& name, ExpertKind* expert);

/// The learners compared in the L2 sweep, as `irl learn --algorithm` names them.
enum class L2Method : std::uint8_t {
  kMaxEntDrop,  ///< MaxEnt with the hidden steps dropped, from zero weights, with the L2 term
  kIrlStar,     ///< IRL* told which states are unobserved; it has no L2 term
  kHdemExact,   ///< Hidden Data EM, forward-backward E-step, the hidden states as candidates
  kHdemGibbs,   ///< Hidden Data EM, single-site Gibbs E-step with GibbsOptions' defaults
};

/// "maxent_drop", "irl_star", "hdem_exact", "hdem_gibbs" (the CSV's names; ParseL2Method also
/// takes the `irl` program's "maxent-drop" etc.).
[[nodiscard]] const char* L2MethodName(L2Method method);
[[nodiscard]] bool ParseL2Method(const std::string& name, L2Method* method);

/// R2's problem with two experts: the random 6 x 4 MDP of RunRandomMdpTrial (same generator,
/// features and seed streams), `trajectories` trajectories of `length` steps from `expert`,
/// and the first `occluded_states` states of R2's random permutation hidden in every
/// trajectory (so with the optimal expert and IRL* this is R2's trial at that point). The
/// soft expert's trajectories are drawn from the same stream as the optimal one's. The hidden
/// states are Hidden Data EM's candidates (`irl learn --hidden-states`) and IRL*'s unobserved
/// states. The learners run with the options `irl learn` gives them (the library's defaults) but
/// for `l2` (MaxEnt and both Hidden Data EMs) and `restarts` (Hidden Data EM). Hidden Data EM
/// with the exact E-step runs a second time with the same options from another seed, and the
/// two learned rewards' optimal policies are compared.
struct L2Trial {
  ExpertKind expert = ExpertKind::kOptimal;
  L2Method method = L2Method::kHdemExact;
  double l2 = 0.0;
  int restarts = 1;  ///< Hidden Data EM's (HiddenDataEmOptions' default)
  int trajectories = 10;
  int length = 10;
  int occluded_states = 2;
};

struct L2Outcome {
  Status status = Status::kOk;
  LearningMetrics metrics{};   ///< of the learned reward's optimal policy
  double max_abs_weight = 0.0;  ///< largest |weight| learned
  /// Some |weight| reached the bound of the M-step's optimiser (AegOptions::max_magnitude, where
  /// MinimizeAeg caps w+ and w-); always false for IRL*, whose Nelder-Mead has no bound.
  bool at_cap = false;
  /// The unregularised MaxEnt dual at the learned weights (the entropy Hidden Data EM keeps its
  /// restart by; for MaxEnt the dual of the dropped-step statistics); NaN for IRL*.
  double entropy = 0.0;
  double seconds = 0.0;  ///< time in the learner (the first run only, for Hidden Data EM exact)
  int iterations = 0;    ///< optimiser evaluations (MaxEnt, IRL*) or EM iterations over all restarts
  int total_steps = 0;
  int hidden_steps = 0;
  /// Hidden Data EM exact only (false and NaN for the others): whether the second seed's run
  /// learned a reward with the same optimal policy in every state, and that run's ILE.
  bool second_seed_same_policy = false;
  double second_seed_ile = 0.0;
  std::vector<double> weights;
};

[[nodiscard]] L2Outcome RunL2Trial(const L2Trial& setup, std::uint64_t seed);

// ---------------------------------------------------------------------------------------------
// R3, R4, R5: the fugitive grid (Fig. 4.4)
// ---------------------------------------------------------------------------------------------

/// What the UAV cannot see.
enum class FugitiveOcclusion : std::uint8_t {
  kNone,        ///< Fig. 4.4a
  kLastColumn,  ///< Fig. 4.4b: both terminal sectors and the sector below them, in every trajectory
  kUav,         ///< Fig. 4.4c: a new random window for each trajectory (the UAV moves)
};

[[nodiscard]] const char* FugitiveOcclusionName(FugitiveOcclusion occlusion);

/// The 4 x 3 fugitive grid with its true weights, the fugitive's optimal deterministic policy,
/// `trajectories` trajectories of `length` steps from a uniform start, the occlusion, and one
/// learner. Learners that are told the occlusion: IRL* (its Obs(S)) and Hidden Data EM (its
/// hidden-state candidates) under kLastColumn; under kUav the mask changes from trajectory to
/// trajectory and neither is told (the core takes one mask for all trajectories).
struct FugitiveTrial {
  Learner learner = Learner::kHiddenDataEm;
  FugitiveOcclusion occlusion = FugitiveOcclusion::kNone;
  int trajectories = 10;
  int length = 5;
  IrlStarStart irl_star_start = IrlStarStart::kZero;
  /// The Gaussian prior's precision for MaxEnt and Hidden Data EM (MaxEntOptions::l2); 0 is the
  /// dissertation's program.
  double l2 = MaxEntOptions{}.l2;
  /// HiddenDataEmOptions::complete_data_shortcut.
  bool em_shortcut = true;
};

[[nodiscard]] LearningOutcome RunFugitiveTrial(const FugitiveTrial& setup, std::uint64_t seed);

// ---------------------------------------------------------------------------------------------
// R6: time to learn with the exact and the sampled E-step (Fig. 4.6)
// ---------------------------------------------------------------------------------------------

/// The fugitive grid as in R3, with random occlusion: each step of each trajectory is hidden
/// (state and action) with probability `hide_probability`, independently. Hidden Data EM runs a
/// fixed number of EM iterations (the dissertation fixes them for MCEM, section 4.3.2) from
/// one start, with the given E-step. Enumeration is capped: a trajectory with more than
/// `max_completions` completions ((S A)^hidden steps = 48^h) fails at once (cap "size"), and the
/// whole learning stops after `time_limit_seconds` (cap "time", checked between EM iterations).
struct EStepTimingTrial {
  /// A Hidden Data EM learner of the registry: its E-step is timed (hdem-exact by default).
  const host::LearnerEntry* method = &host::kLearners[4];
  int trajectories = 2;
  int length = 5;
  double hide_probability = 0.25;
  int em_iterations = 5;
  std::uint64_t max_completions = 5308416;  ///< 48^4: up to four hidden steps per trajectory
  double time_limit_seconds = 60.0;
};

/// The learner registry's names: "hdem-enumerate", "hdem-exact", "hdem-gibbs", "hdem-blocked",
/// "hdem-blocked-3".
[[nodiscard]] const char* EStepMethodName(const host::LearnerEntry* method);
/// The Hidden Data EM learner called `name` ('_' read as '-'), or false.
[[nodiscard]] bool ParseEStepMethod(const std::string& name, const host::LearnerEntry** method);

struct EStepTimingOutcome {
  Status status = Status::kOk;
  std::string cap = "none";       ///< "none", "size" or "time"
  double seconds = 0.0;           ///< time to learn (NaN when capped by size)
  double e_step_seconds = 0.0;    ///< one more E-step at the learned weights (NaN when capped)
  double completions = 0.0;       ///< sum over trajectories of 48^h: the size of Z per E-step
  int total_steps = 0;
  int hidden_steps = 0;
  int em_iterations = 0;          ///< EM iterations run
  std::uint64_t gibbs_draws = 0;  ///< draws of the measured sampled E-step (0 for exact ones)
  LearningMetrics metrics{};
};

[[nodiscard]] EStepTimingOutcome RunEStepTimingTrial(const EStepTimingTrial& setup, std::uint64_t seed);

// ---------------------------------------------------------------------------------------------
// R7: ball sorting (Table 4.1, Tables A.1 and A.2)
// ---------------------------------------------------------------------------------------------

/// The human sorts `balls_per_type` balls of each type (24 by default) following the human model
/// of irl/domains/ball_sorting.hpp; grabs and releases are hidden (every state is seen). As in
/// appendix A.1.1 the learner's expert MDP takes its duration distributions from the complete
/// demonstrations (EstimateBallSortingTimeTable with `duration_pseudo_count`). The learned
/// weights are copied to the robot MDP (soft sorts succeed 83 %, firm 89 %, dropped-ball weight
/// 0) and the robot's optimal policy is scored on the same balls, by expectation and by one
/// simulated run (whole balls, like Table 4.1).
struct BallSortingTrial {
  Learner learner = Learner::kHiddenDataEm;
  int balls_per_type = kBallsPerType;
  double duration_pseudo_count = 1.0;
  int irl_star_evaluations = 1500;  ///< Nelder-Mead budget of IRL* (its default)
  /// Random here: no feature is observed, so zero weights are an exact and uninformative minimum
  /// of IRL*'s objective (see IrlStarStart); Table A.1's IRL* weights are non-zero on features
  /// that are never observed, so the dissertation's run did not start at zero either.
  IrlStarStart irl_star_start = IrlStarStart::kRandom;
};

struct BallSortingOutcome {
  Status status = Status::kOk;
  std::array<double, kBallSortingExpertFeatures> weights{};  ///< learned (Table A.1's columns)
  std::array<std::int32_t, kBallTypes> robot_actions{};      ///< per ball type (Table A.2)
  BallSortingScore expected{};   ///< exact expectation over the robot's outcomes
  BallSortingScore simulated{};  ///< one run
  double seconds = 0.0;          ///< time spent in the learner
};

[[nodiscard]] BallSortingOutcome RunBallSortingTrial(const BallSortingTrial& setup, std::uint64_t seed);

/// "bin1_firm", "bin1_soft", "bin2_firm", "bin2_soft".
[[nodiscard]] const char* RobotActionName(std::int32_t action);

// ---------------------------------------------------------------------------------------------
// R8, R9: the stochastic-gradient M-steps of Hidden Data EM (Figs. 7.13 and 7.14)
// ---------------------------------------------------------------------------------------------

/// "aeg", "sgd", "sgd-approx" or "sgd-empirical", as `irl learn --m-step` spells them.
[[nodiscard]] const char* MStepMethodName(const host::MStepEntry* method);
/// The registry's M-step called `name` ('_' read as '-'), or false; lbfgs-ceres is not one (the
/// trials run the core's M-steps).
[[nodiscard]] bool ParseMStepMethod(const std::string& name, const host::MStepEntry** method);
/// The registry's entries the sweeps use by default.
[[nodiscard]] const host::LearnerEntry* RegistryLearner(std::string_view name);
[[nodiscard]] const host::MStepEntry* RegistryMStep(std::string_view name);

/// A random MDP with `states` states (6 for R8, 25 for R9) and 4 actions (1 to 3 successors per
/// state-action, discount 0.9) whose reward features are indicators, one per state-action pair
/// (section 7.2.3: SGD-Empirical cannot learn state-only features), with true weights uniform
/// in [-1, 1]; the expert's optimal deterministic policy; `trajectories` trajectories of
/// `length` steps from a uniform start; the first `occluded_states` states of a random
/// permutation hidden in every trajectory and given to Hidden Data EM as the candidates of its
/// hidden steps. Hidden Data EM runs with the Gibbs E-step (section 7.2.3: "solved using Gibbs
/// sampling", the single-site sampler, not the blocked one of section 7.2) and the stochastic
/// M-step `method` (StochasticMStepOptions: 10,000 per-step updates, the policy recomputed on
/// its default schedule, every max(10, length) updates for the time-indexed policy and every 10
/// for the stationary one), from one random start.
struct MStepTrial {
  const host::MStepEntry* method = &host::kMSteps[5];  ///< sgd-empirical
  int states = 6;  ///< 6 or 25
  int trajectories = 10;
  int length = 10;
  int occluded_states = 0;
  const host::LearnerEntry* e_step = &host::kLearners[5];  ///< hdem-gibbs
  int em_iterations = 30;          ///< at most (HiddenDataEmOptions' default)
  double weight_tolerance = 1e-4;  ///< 0: exactly em_iterations (the timing sweep R9)
  int sgd_iterations = 10000;      ///< per-step updates per M-step
  /// SGD as the dissertation computes it, mu_t recomputed from mu_0 at every update (section
  /// 7.2.3), with the library's time-indexed policy (StochasticMStepOptions explains both
  /// choices; the dissertation's stationary policy is `--sgd-policy stationary`, which in R8 gave
  /// SGD-Empirical the lowest error only at 0 to 2 and 4 occluded states).
  SgdPolicy sgd_policy = SgdPolicy::kTimeIndexed;
  SgdVisitation sgd_visitation = SgdVisitation::kRecursive;
  /// The Gaussian prior's precision (MaxEntOptions::l2); 0 is the dissertation's program.
  double l2 = MaxEntOptions{}.l2;
};

[[nodiscard]] const char* SgdPolicyName(SgdPolicy policy);
[[nodiscard]] bool ParseSgdPolicy(const std::string& name, SgdPolicy* policy);
[[nodiscard]] const char* SgdVisitationName(SgdVisitation visitation);
[[nodiscard]] bool ParseSgdVisitation(const std::string& name, SgdVisitation* visitation);

struct MStepOutcome {
  Status status = Status::kOk;
  LearningMetrics metrics{};
  double seconds = 0.0;         ///< time to learn (Hidden Data EM, all iterations)
  double m_step_seconds = 0.0;  ///< one more M-step from the learned weights on the last E-step
  /// The same two as CPU time of the running thread, which other work on the machine does not
  /// inflate (both run on one thread).
  double cpu_seconds = 0.0;
  double m_step_cpu_seconds = 0.0;
  /// The state-distribution push-forwards of that one more M-step (OptimizerSummary).
  std::int64_t m_step_visitation_steps = 0;
  std::int64_t m_step_policy_sweeps = 0;  ///< OptimizerSummary::policy_sweeps of that M-step
  int em_iterations = 0;
  int total_steps = 0;
  int hidden_steps = 0;
};

[[nodiscard]] MStepOutcome RunMStepTrial(const MStepTrial& setup, std::uint64_t seed);

// ---------------------------------------------------------------------------------------------
// R16, R17: a damaged wheel and the error model (Figs. 7.17b, c; section 7.3.2)
// ---------------------------------------------------------------------------------------------

/// Two patrollers, I and J, on the 124-state patrol map (irl/domains/patrol.hpp) with the
/// differential-drive transition features (left wheel, right wheel, navigation, floor; Forward
/// drives both wheels, Left only the right one, Right only the left one, Stop none). Their true
/// feature probabilities: wheels and navigation `healthy`, floor `floor`, so Forward succeeds
/// with 0.98^3 0.99 = 0.93, about the map's 0.925; J's left wheel `damaged_left_wheel` when
/// `damaged`. T is Eq. 5.1 with the Stop error model (section 7.3). Each follows the optimal
/// policy of the true reward on its own T (uniform over tied optimal actions, so a sound
/// patroller starts a turn-around with Left or Right alike), `trajectories` trajectories of `length` steps from a
/// uniform start, and the observer sees only the hallway cells [first_visible_cell, 30] (the
/// lower vertical hallway and the south section: a corner and a turn-around cell); every other
/// step is hidden, state and action. The observer counts the constraints, solves the exact
/// program (lower bound 0.5) and chooses the error model by likelihood among the four of
/// section 7.3.2 (Nearby States radius 1 m).
struct PatrolWheelTrial {
  bool damaged = true;
  double healthy = 0.98;
  double floor = 0.99;
  double damaged_left_wheel = 0.7;
  int trajectories = 10;
  int length = 200;
  int first_visible_cell = 19;
};

/// What the observer learned about one patroller.
struct PatrollerEstimate {
  std::array<double, kPatrolTransitionFeatures> probabilities{};  ///< left, right, navigation, floor
  ErrorModel error_model = ErrorModel::kStop;
  int transitions = 0;    ///< observed transitions
  int unintended = 0;     ///< of which missed the intended outcome
  int constraints = 0;    ///< distinct feature sets observed
};

struct PatrolWheelOutcome {
  Status status = Status::kOk;
  PatrollerEstimate i{};
  PatrollerEstimate j{};
  double seconds = 0.0;  ///< solving and choosing the error model, both patrollers
};

[[nodiscard]] PatrolWheelOutcome RunPatrolWheelTrial(const PatrolWheelTrial& setup, std::uint64_t seed);

/// "stop", "other-actions", "nearby", "uniform": the registry's names.
[[nodiscard]] const char* ErrorModelField(ErrorModel model);

// ---------------------------------------------------------------------------------------------
// R18: exact against Bernstein at 4, 124 and 496 constraints (section 7.3.5, Fig. 7.19)
// ---------------------------------------------------------------------------------------------

/// One patroller on the patrol map with the feature program `program` (PatrolFeatureProgram:
/// 4 features / 4 sets, 9 / 124, 12 / 496). True feature probabilities uniform in [low, high],
/// drawn per trial; T is Eq. 5.1 with the Other Actions error model, so that a failure is
/// visible for every state-action (under Stop, the failures of Stop and of Forward into a wall
/// end where a success does, q = 1 pins their features to 1, and in the 496-set program the
/// 124 Stop sets would pin all 12 features). The patroller explores: each action uniformly at
/// random (a patrol policy uses one action per state and would exercise 1 in 4 sets), nothing
/// hidden, `trajectories` trajectories of `length` steps from a uniform start (20 000 steps,
/// about 40 per state-action: with few observations a state-action's feature set is often seen
/// to succeed every time, and the reduction's q = 1 rule then pins its features to 1). Both solvers
/// get the same constraints; each is timed over `repeats` solves (the mean is reported).
struct SolverAgreementTrial {
  PatrolFeatureProgram program = PatrolFeatureProgram::kPerAction;
  double low = 0.6;
  double high = 0.95;
  int trajectories = 100;
  int length = 200;
  int repeats = 3;
};

struct SolverAgreementOutcome {
  Status status = Status::kOk;
  int features = 0;
  int constraints = 0;                ///< distinct feature sets observed
  int transitions = 0;
  double mean_abs_difference = 0.0;   ///< mean over features of |exact - Bernstein|
  double exact_truth_error = 0.0;     ///< mean over features of |exact - true|
  double bernstein_truth_error = 0.0; ///< mean over features of |Bernstein - true|
  double exact_seconds = 0.0;         ///< one solve, mean over the repeats
  double bernstein_seconds = 0.0;
  double exact_residual = 0.0;        ///< max constraint misfit
  double bernstein_residual = 0.0;
  int bernstein_iterations = 0;       ///< Newton iterations of one solve
  /// The exact program on Eq. 5.3's full range [0, 1] (the solver's default), where the fields
  /// above solve it on Bernstein's [0.5, 1] so that both answer the same program.
  double full_range_difference = 0.0;   ///< mean over features of |exact on [0, 1] - Bernstein|
  double full_range_truth_error = 0.0;  ///< mean over features of |exact on [0, 1] - true|
};

[[nodiscard]] SolverAgreementOutcome RunSolverAgreementTrial(const SolverAgreementTrial& setup, std::uint64_t seed);

/// "4", "124", "496": the number of feature sets of a program.
[[nodiscard]] std::string FeatureProgramName(PatrolFeatureProgram program);
[[nodiscard]] bool ParseFeatureProgram(const std::string& name, PatrolFeatureProgram* program);

// ---------------------------------------------------------------------------------------------
// R10, R11, R12: interacting patrollers (sections 7.1.3, 7.1.5, 7.1.6; Figs. 7.4, 7.8, 7.9)
// ---------------------------------------------------------------------------------------------

/// `agents` patrollers on the 124-state patrol map (PatrolOptions defaults, true weights, uniform
/// random start) play the hallway game of Table 6.1 (PatrolInteraction) with the pure
/// equilibrium `equilibrium` of FindPureEquilibria's list (for two agents index 2 is (Sidestep,
/// Stop), the one of section 7.1.2); `trajectories` joint trajectories of `length` steps. The
/// observer sees the round(observability x 31) cells nearest the centre cell along the hallway
/// (all 31 at 1); elsewhere states and actions are hidden. Each method learns with Nelder-Mead
/// from zero weights, limited to `max_iterations` iterations (125 in section 7.1.5), with
/// `rollouts` joint episodes per projection, on `threads` threads.
struct MultiPatrolTrial {
  int agents = 2;
  double observability = 0.5;
  int trajectories = 1;
  int length = 180;
  int equilibrium = 2;
  int max_iterations = 125;
  int rollouts = 16;
  int threads = 1;  ///< the learner's pool; the sweeps already run trials on both cores
  bool run_plain = true;  ///< mirl-star
  bool run_known = true;  ///< mirl-star-ne
  bool run_int = true;    ///< mirl-star-int
};

/// One method's result: mean LBA over the agents, time, and for mirl-star-int the equilibrium
/// found and the entropy of omega after each iteration.
struct MultiPatrolMethod {
  Status status = Status::kOk;
  double lba = std::numeric_limits<double>::quiet_NaN();
  double seconds = 0.0;
  int iterations = 0;
  int evaluations = 0;
  int equilibrium = -1;   ///< index into the equilibria (mirl-star-int)
  double omega_true = std::numeric_limits<double>::quiet_NaN();  ///< omega of the generating equilibrium (mirl-star-int)
  std::vector<double> entropy;  ///< per iteration (mirl-star-int)
};

struct MultiPatrolOutcome {
  Status status = Status::kOk;
  int equilibria = 0;          ///< pure equilibria of the game for this many agents
  int interacting_steps = 0;   ///< agent-steps in interactions, all of them
  int observed_interacting = 0;  ///< of which the observer saw as interacting
  int visible_cells = 0;
  MultiPatrolMethod plain{};   ///< mirl-star
  MultiPatrolMethod known{};   ///< mirl-star-ne
  MultiPatrolMethod weighted{};  ///< mirl-star-int
};

[[nodiscard]] MultiPatrolOutcome RunMultiPatrolTrial(const MultiPatrolTrial& setup, std::uint64_t seed);

}  // namespace irl::experiments
