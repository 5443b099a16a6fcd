// R16, R18: the patrol's transition features (a damaged wheel) and the feature solvers' agreement.
#include "trials_support.hpp"

namespace irl::experiments {

// ---------------------------------------------------------------------------------------------
// R16, R17, R18
// ---------------------------------------------------------------------------------------------

namespace {

using PatrolTransitionModel = TransitionFeatures<kPatrolStates, kPatrolActions>;
/// Room for Eq. 5.6's rows under any error model but Uniform: the intended outcome and the
/// (possibly repeated) outcomes of the other actions.
using PatrolLearnedMdp = FixedMdp<kPatrolStates, kPatrolActions, 8, kPatrolFeatures>;

/// Up to 64 000 steps: R18's exploration visits every state-action tens of times.
using ExplorationData = FixedTrajectories<640, 64000>;

constexpr std::uint64_t kStreamPatrolI = 1;
constexpr std::uint64_t kStreamPatrolJ = 2;
constexpr std::uint64_t kStreamTruth = 3;
constexpr std::uint64_t kStreamExplore = 4;

/// The patrol transition model of `program`: psi = PatrolIntendedNext, xi = the program's sets.
Status BuildPatrolModel(PatrolFeatureProgram program, PatrolTransitionModel& model) {
  IRL_RETURN_IF_ERROR(model.Reset(kPatrolStates, kPatrolActions, PatrolFeatureProgramFeatures(program)));
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    for (std::int32_t a = 0; a < kPatrolActions; ++a) {
      const auto action = static_cast<PatrolAction>(a);
      IRL_RETURN_IF_ERROR(model.Set(s, a, PatrolIntendedNext(s, action), PatrolFeatureProgramMask(program, s, action)));
    }
  }
  return Status::kOk;
}

/// The patrol MDP (true reward features) and the positions of its states.
struct PatrolWorld {
  std::unique_ptr<PatrolMdp> base = std::make_unique<PatrolMdp>();
  std::vector<double> positions = std::vector<double>(2 * static_cast<std::size_t>(kPatrolStates));
  PatrolOptions options{};
  Status Build() {
    IRL_RETURN_IF_ERROR(BuildPatrolMdp(options, *base));
    return PatrolStatePositions(options, positions);
  }
  [[nodiscard]] StatePositions Positions() const { return StatePositions{positions, kPatrolNearbyRadius}; }
};

/// The optimal policy of `weights` that mixes uniformly over the actions whose Q is within
/// 1e-9 (relative) of the best: on the patrol map a turn-around can start with Left or with
/// Right at equal value when both wheels are sound, and a deterministic tie-break would make
/// the patroller always turn the same way, so that one turn is seen three times as often as the
/// other. Rows of S x A probabilities.
Status TiedOptimalPolicy(const MdpView& mdp, std::span<const double> weights, std::vector<double>* policy) {
  std::vector<double> reward(mdp.sizes.rows());
  IRL_RETURN_IF_ERROR(ComputeReward(mdp, weights, reward));
  std::vector<double> scratch(static_cast<std::size_t>(mdp.num_states()));
  std::vector<double> values(scratch.size());
  std::vector<std::int32_t> greedy(scratch.size(), 0);
  ValueIterationWorkspace workspace;
  workspace.next_values = scratch;
  IRL_RETURN_IF_ERROR(SolveValueIteration(mdp, reward, {}, workspace, values, greedy, nullptr));
  policy->assign(mdp.sizes.rows(), 0.0);
  std::vector<double> q(static_cast<std::size_t>(mdp.num_actions()));
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    double best = -std::numeric_limits<double>::infinity();
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      const auto row = mdp.Row(s, a);
      double value = -std::numeric_limits<double>::infinity();
      if (mdp.SuccessorCount(s, a) > 0) {
        value = 0.0;
        for (int k = 0; k < mdp.SuccessorCount(s, a); ++k) {
          value += mdp.Probability(s, a, k) * values[static_cast<std::size_t>(mdp.Next(s, a, k))];
        }
        value = reward[row] + mdp.discount * value;
      }
      q[static_cast<std::size_t>(a)] = value;
      best = value > best ? value : best;
    }
    int ties = 0;
    const double tolerance = 1e-9 * (1.0 + std::fabs(best));
    for (const double v : q) ties += v >= best - tolerance ? 1 : 0;
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      if (q[static_cast<std::size_t>(a)] >= best - tolerance) (*policy)[mdp.Row(s, a)] = 1.0 / ties;
    }
  }
  return Status::kOk;
}

/// Simulates one patroller with true feature probabilities `truth` (Stop error model), follows
/// its optimal policy, hides the unseen cells and learns from what is left.
Status ObservePatroller(const PatrolWorld& world, const PatrolTransitionModel& model,
                        std::span<const double> truth, const PatrolWheelTrial& setup, std::uint64_t seed,
                        PatrollerEstimate* estimate, double* seconds) {
  auto real = std::make_unique<PatrolLearnedMdp>();
  IRL_RETURN_IF_ERROR(BuildTransitionFunction(world.base->view(), model, truth, ErrorModel::kStop,
                                              world.Positions(), 8, *real));
  std::vector<double> weights(kPatrolTrueWeights.begin(), kPatrolTrueWeights.end());
  std::vector<double> policy;
  IRL_RETURN_IF_ERROR(TiedOptimalPolicy(real->view(), weights, &policy));
  auto demonstrations = std::make_unique<Demonstrations>();
  {
    const MdpView mdp = real->view();
    Memory memory(SamplingWorkspace::Bytes(mdp.sizes));
    SamplingWorkspace sampling;
    IRL_RETURN_IF_ERROR(sampling.Create(memory.arena(), mdp.sizes));
    IRL_RETURN_IF_ERROR(PrepareSampling(mdp, policy, {}, sampling));
    Rng rng(seed);
    IRL_RETURN_IF_ERROR(SampleTrajectories(mdp, sampling, setup.trajectories, setup.length, rng, *demonstrations));
  }
  std::vector<std::uint8_t> hidden(static_cast<std::size_t>(kPatrolStates), 0);
  for (std::int32_t s = 0; s < kPatrolStates; ++s) {
    hidden[static_cast<std::size_t>(s)] = PatrolCellOf(s) < setup.first_visible_cell ? 1 : 0;
  }
  IRL_RETURN_IF_ERROR(OccludeStates(hidden, *demonstrations));

  const Stopwatch clock;
  std::array<FeatureConstraint, kPatrolActions> constraints{};
  ObservedTransitionCounts counts;
  IRL_RETURN_IF_ERROR(CountFeatureConstraints(model, *demonstrations, constraints, &counts));
  const std::span<const FeatureConstraint> used(constraints.data(), static_cast<std::size_t>(counts.constraints));
  Memory memory(ExactFeatureSolverWorkspace::Bytes(kPatrolTransitionFeatures, kPatrolActions));
  ExactFeatureSolverWorkspace workspace;
  IRL_RETURN_IF_ERROR(workspace.Create(memory.arena(), kPatrolTransitionFeatures, kPatrolActions));
  IRL_RETURN_IF_ERROR(SolveFeatureProbabilitiesExact(used, kPatrolTransitionFeatures, ExactFeatureSolverOptions{},
                                                     workspace, estimate->probabilities, nullptr));
  ErrorModelSelection selection;
  IRL_RETURN_IF_ERROR(ChooseErrorModel(model, *demonstrations, world.Positions(), &selection));
  *seconds += clock.Seconds();
  estimate->error_model = selection.best;
  estimate->transitions = counts.transitions;
  estimate->unintended = selection.unintended_transitions;
  estimate->constraints = counts.constraints;
  return Status::kOk;
}

}  // namespace

const char* ErrorModelField(ErrorModel model) {
  return host::NameOf(model).data();  // the registry's names are literals
}

PatrolWheelOutcome RunPatrolWheelTrial(const PatrolWheelTrial& setup, std::uint64_t seed) {
  PatrolWheelOutcome outcome;
  PatrolWorld world;
  auto model = std::make_unique<PatrolTransitionModel>();
  Status status = world.Build();
  if (status == Status::kOk) status = BuildPatrolModel(PatrolFeatureProgram::kPerAction, *model);
  const std::array<double, kPatrolTransitionFeatures> truth_i = {setup.healthy, setup.healthy, setup.healthy,
                                                                 setup.floor};
  std::array<double, kPatrolTransitionFeatures> truth_j = truth_i;
  if (setup.damaged) truth_j[static_cast<std::size_t>(PatrolTransitionFeature::kLeftWheel)] = setup.damaged_left_wheel;
  if (status == Status::kOk) {
    status = ObservePatroller(world, *model, truth_i, setup, SeedStream(seed, kStreamPatrolI), &outcome.i,
                              &outcome.seconds);
  }
  if (status == Status::kOk) {
    status = ObservePatroller(world, *model, truth_j, setup, SeedStream(seed, kStreamPatrolJ), &outcome.j,
                              &outcome.seconds);
  }
  outcome.status = status;
  return outcome;
}

std::string FeatureProgramName(PatrolFeatureProgram program) {
  return std::to_string(PatrolFeatureProgramConstraints(program));
}

bool ParseFeatureProgram(const std::string& name, PatrolFeatureProgram* program) {
  for (std::int32_t k = 0; k < kPatrolFeaturePrograms; ++k) {
    const auto p = static_cast<PatrolFeatureProgram>(k);
    if (name == FeatureProgramName(p)) {
      *program = p;
      return true;
    }
  }
  return false;
}

SolverAgreementOutcome RunSolverAgreementTrial(const SolverAgreementTrial& setup, std::uint64_t seed) {
  SolverAgreementOutcome outcome;
  const auto fail = [&outcome](Status s) {
    outcome.status = s;
    return outcome;
  };
  PatrolWorld world;
  auto model = std::make_unique<PatrolTransitionModel>();
  Status status = world.Build();
  if (status == Status::kOk) status = BuildPatrolModel(setup.program, *model);
  if (status != Status::kOk) return fail(status);
  const std::int32_t features = PatrolFeatureProgramFeatures(setup.program);
  outcome.features = features;
  Rng truth_rng(SeedStream(seed, kStreamTruth));
  std::vector<double> truth(static_cast<std::size_t>(features));
  for (double& p : truth) p = setup.low + (setup.high - setup.low) * truth_rng.NextDouble();
  auto real = std::make_unique<PatrolLearnedMdp>();
  status = BuildTransitionFunction(world.base->view(), *model, truth, ErrorModel::kOtherActions, world.Positions(),
                                   8, *real);
  if (status != Status::kOk) return fail(status);
  const MdpView mdp = real->view();
  std::vector<double> uniform(mdp.sizes.rows(), 1.0 / static_cast<double>(kPatrolActions));
  auto demonstrations = std::make_unique<ExplorationData>();
  {
    Memory memory(SamplingWorkspace::Bytes(mdp.sizes));
    SamplingWorkspace sampling;
    if ((status = sampling.Create(memory.arena(), mdp.sizes)) != Status::kOk) return fail(status);
    if ((status = PrepareSampling(mdp, uniform, {}, sampling)) != Status::kOk) return fail(status);
    Rng rng(SeedStream(seed, kStreamExplore));
    status = SampleTrajectories(mdp, sampling, setup.trajectories, setup.length, rng, *demonstrations);
    if (status != Status::kOk) return fail(status);
  }
  const std::int32_t capacity = PatrolFeatureProgramConstraints(setup.program);
  std::vector<FeatureConstraint> constraints(static_cast<std::size_t>(capacity));
  ObservedTransitionCounts counts;
  if ((status = CountFeatureConstraints(*model, *demonstrations, constraints, &counts)) != Status::kOk) {
    return fail(status);
  }
  outcome.constraints = counts.constraints;
  outcome.transitions = counts.transitions;
  const std::span<const FeatureConstraint> used(constraints.data(), static_cast<std::size_t>(counts.constraints));

  Memory memory(ExactFeatureSolverWorkspace::Bytes(features, capacity) +
                BernsteinFeatureSolverWorkspace::Bytes(features, capacity));
  ExactFeatureSolverWorkspace exact;
  BernsteinFeatureSolverWorkspace bernstein;
  if ((status = exact.Create(memory.arena(), features, capacity)) != Status::kOk) return fail(status);
  if ((status = bernstein.Create(memory.arena(), features, capacity)) != Status::kOk) return fail(status);
  std::vector<double> p_exact(static_cast<std::size_t>(features));
  std::vector<double> p_bernstein(p_exact.size());
  FeatureProbabilitySummary exact_summary;
  FeatureProbabilitySummary bernstein_summary;
  const int repeats = setup.repeats > 0 ? setup.repeats : 1;
  ExactFeatureSolverOptions bernstein_box;  // the same program as the Bernstein solver's
  bernstein_box.lower_bound = 0.5;
  {
    const Stopwatch clock;
    for (int r = 0; r < repeats && status == Status::kOk; ++r) {
      status = SolveFeatureProbabilitiesExact(used, features, bernstein_box, exact, p_exact, &exact_summary);
    }
    outcome.exact_seconds = clock.Seconds() / repeats;
  }
  if (status != Status::kOk) return fail(status);
  std::vector<double> p_full(p_exact.size());
  if ((status = SolveFeatureProbabilitiesExact(used, features, ExactFeatureSolverOptions{}, exact, p_full, nullptr)) !=
      Status::kOk) {
    return fail(status);
  }
  {
    const Stopwatch clock;
    for (int r = 0; r < repeats && status == Status::kOk; ++r) {
      status = SolveFeatureProbabilitiesBernstein(used, features, BernsteinFeatureSolverOptions{}, bernstein,
                                                  p_bernstein, &bernstein_summary);
    }
    outcome.bernstein_seconds = clock.Seconds() / repeats;
  }
  if (status != Status::kOk) return fail(status);
  outcome.bernstein_iterations = bernstein_summary.iterations;
  double difference = 0.0, exact_error = 0.0, bernstein_error = 0.0, full_difference = 0.0, full_error = 0.0;
  for (std::size_t f = 0; f < truth.size(); ++f) {
    difference += std::fabs(p_exact[f] - p_bernstein[f]);
    exact_error += std::fabs(p_exact[f] - truth[f]);
    bernstein_error += std::fabs(p_bernstein[f] - truth[f]);
    full_difference += std::fabs(p_full[f] - p_bernstein[f]);
    full_error += std::fabs(p_full[f] - truth[f]);
  }
  const auto n = static_cast<double>(truth.size());
  outcome.full_range_difference = full_difference / n;
  outcome.full_range_truth_error = full_error / n;
  outcome.mean_abs_difference = difference / n;
  outcome.exact_truth_error = exact_error / n;
  outcome.bernstein_truth_error = bernstein_error / n;
  outcome.exact_residual = exact_summary.constraint_residual;
  outcome.bernstein_residual = bernstein_summary.constraint_residual;
  return outcome;
}

}  // namespace irl::experiments
