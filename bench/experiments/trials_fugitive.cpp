// R3, R4, R5: the fugitive gridworld without occlusion, with its last column hidden, under a UAV.
#include "trials_support.hpp"

namespace irl::experiments {

// ---------------------------------------------------------------------------------------------

LearningOutcome RunFugitiveTrial(const FugitiveTrial& setup, std::uint64_t seed) {
  LearningOutcome outcome;
  if (setup.trajectories < 1 || setup.length < 1) return Failed(Status::kInvalidArgument, outcome);
  auto problem = std::make_unique<FugitiveProblem>();
  Status status = MakeFugitiveProblem(problem.get());
  if (status != Status::kOk) return Failed(status, outcome);
  const MdpView mdp = problem->mdp();
  const auto states = static_cast<std::size_t>(mdp.num_states());
  auto demonstrations = std::make_unique<Demonstrations>();
  Rng demo_rng(SeedStream(seed, 2));
  if ((status = SampleExpert(mdp, problem->policy, setup.trajectories, setup.length, demo_rng, *demonstrations)) !=
      Status::kOk) {
    return Failed(status, outcome);
  }
  std::vector<std::uint8_t> hidden(states, 0);
  std::vector<std::uint8_t> observed(states, 1);
  std::vector<std::uint8_t> per_trajectory;  // UAV: one mask per trajectory
  switch (setup.occlusion) {
    case FugitiveOcclusion::kNone: break;
    case FugitiveOcclusion::kLastColumn:
      status = FugitiveLastColumnOcclusion(problem->options, hidden);
      if (status == Status::kOk) status = OccludeStates(hidden, *demonstrations);
      for (std::size_t s = 0; s < states; ++s) observed[s] = hidden[s] != 0 ? 0 : 1;
      break;
    case FugitiveOcclusion::kUav: {
      // One UAV position per trajectory (the same draws as OccludeFugitiveByUav), and the mask
      // of each kept, so that Hidden Data EM knows where the fugitive can be in each trajectory.
      Rng uav_rng(SeedStream(seed, 3));
      per_trajectory.assign(states * static_cast<std::size_t>(demonstrations->size()), 0);
      for (std::int32_t i = 0; i < demonstrations->size() && status == Status::kOk; ++i) {
        const std::span<std::uint8_t> mask =
            std::span<std::uint8_t>(per_trajectory).subspan(static_cast<std::size_t>(i) * states, states);
        status = SampleFugitiveUavOcclusion(problem->options, FugitiveUavOptions{}, uav_rng, mask);
        for (Step& step : demonstrations->MutableTrajectory(i)) {
          if (step.state != kHidden && mask[static_cast<std::size_t>(step.state)] != 0) step = Step{};
        }
      }
      break;
    }
  }
  if (status != Status::kOk) return Failed(status, outcome);
  CountSteps(*demonstrations, &outcome.total_steps, &outcome.hidden_steps);
  const bool fixed_mask = setup.occlusion != FugitiveOcclusion::kUav;
  const std::span<const std::uint8_t> obs = fixed_mask ? std::span<const std::uint8_t>(observed)
                                                       : std::span<const std::uint8_t>();
  const std::span<const std::uint8_t> candidates =
      setup.occlusion == FugitiveOcclusion::kLastColumn ? std::span<const std::uint8_t>(hidden)
      : setup.occlusion == FugitiveOcclusion::kUav      ? std::span<const std::uint8_t>(per_trajectory)
                                                        : std::span<const std::uint8_t>();
  const Stopwatch clock;
  switch (setup.learner) {
    case Learner::kMaxEntDrop:
      status = LearnMaxEnt(mdp, *demonstrations, HiddenSteps::kDropHidden, setup.length, &outcome.weights,
                           &outcome.iterations, setup.l2);
      break;
    case Learner::kMaxEntComplete:
      status = LearnMaxEnt(mdp, *demonstrations, HiddenSteps::kRequireComplete, setup.length, &outcome.weights,
                           &outcome.iterations, setup.l2);
      break;
    case Learner::kIrlStar:
      status = LearnIrlStar(mdp, *demonstrations, obs, setup.length, 0, setup.irl_star_start, SeedStream(seed, 4), &outcome.weights,
                            &outcome.iterations);
      break;
    case Learner::kHiddenDataEm:
      status = LearnHiddenDataEm(mdp, *demonstrations, candidates, setup.length, SeedStream(seed, 4),
                                 &outcome.weights, &outcome.iterations, setup.l2, setup.em_shortcut);
      break;
  }
  outcome.seconds = clock.Seconds();
  if (status != Status::kOk) return Failed(status, outcome);
  if ((status = Score(mdp, problem->reward, outcome.weights, &outcome.metrics)) != Status::kOk) {
    return Failed(status, outcome);
  }
  return outcome;
}

}  // namespace irl::experiments
