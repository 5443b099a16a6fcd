// R7: ball sorting, learned from the human model, run on the robot.
#include "trials_support.hpp"

namespace irl::experiments {

// ---------------------------------------------------------------------------------------------

BallSortingOutcome RunBallSortingTrial(const BallSortingTrial& setup, std::uint64_t seed) {
  BallSortingOutcome outcome;
  auto fail = [&outcome](Status status) {
    outcome.status = status;
    outcome.expected = BallSortingScore{kNan, kNan, kNan, kNan};
    outcome.simulated = BallSortingScore{kNan, kNan, kNan, kNan};
    return outcome;
  };
  const BallSortingExpertOptions expert;
  HumanDemonstrationOptions human;
  human.balls_per_type = setup.balls_per_type;
  auto observed = std::make_unique<Demonstrations>();
  auto complete = std::make_unique<Demonstrations>();
  Rng human_rng(SeedStream(seed, 2));
  Status status = GenerateHumanDemonstrations(expert, human, human_rng, *observed, complete.get());
  if (status != Status::kOk) return fail(status);
  // The learner's model of the human: durations counted from the complete demonstrations.
  BallSortingTimeTable times;
  if ((status = EstimateBallSortingTimeTable(*complete, setup.duration_pseudo_count, times)) != Status::kOk) {
    return fail(status);
  }
  auto storage = std::make_unique<BallSortingExpertMdp>();
  if ((status = BuildBallSortingExpertMdp(expert, times, *storage)) != Status::kOk) return fail(status);
  const MdpView mdp = storage->view();
  constexpr int kLength = kBallSortingDemonstrationSteps;
  std::vector<double> weights;
  int iterations = 0;
  const Stopwatch clock;
  switch (setup.learner) {
    case Learner::kMaxEntDrop:
      status = LearnMaxEnt(mdp, *observed, HiddenSteps::kDropHidden, kLength, &weights, &iterations);
      break;
    case Learner::kMaxEntComplete:
      status = LearnMaxEnt(mdp, *complete, HiddenSteps::kRequireComplete, kLength, &weights, &iterations);
      break;
    case Learner::kIrlStar:
      status = LearnIrlStar(mdp, *observed, {}, kLength, setup.irl_star_evaluations, setup.irl_star_start,
                            SeedStream(seed, 4), &weights, &iterations);
      break;
    case Learner::kHiddenDataEm:
      status = LearnHiddenDataEm(mdp, *observed, {}, kLength, SeedStream(seed, 4), &weights, &iterations);
      break;
  }
  outcome.seconds = clock.Seconds();
  if (status != Status::kOk) return fail(status);
  for (std::size_t f = 0; f < outcome.weights.size(); ++f) outcome.weights[f] = weights[f];
  // Transfer to the robot and score its optimal policy.
  auto robot = std::make_unique<BallSortingRobotMdp>();
  if ((status = BuildBallSortingRobotMdp(BallSortingRobotOptions{}, *robot)) != Status::kOk) return fail(status);
  std::vector<double> robot_weights(kBallSortingRobotFeatures);
  if ((status = BallSortingRobotWeights(weights, robot_weights)) != Status::kOk) return fail(status);
  std::vector<std::int32_t> policy;
  if ((status = OptimalPolicy(robot->view(), robot_weights, &policy)) != Status::kOk) return fail(status);
  for (std::size_t type = 0; type < outcome.robot_actions.size(); ++type) outcome.robot_actions[type] = policy[type];
  if ((status = ScoreRobotSortingPolicy(robot->view(), policy, setup.balls_per_type, &outcome.expected)) !=
      Status::kOk) {
    return fail(status);
  }
  Rng robot_rng(SeedStream(seed, 5));
  if ((status = SimulateRobotSorting(robot->view(), policy, setup.balls_per_type, robot_rng, &outcome.simulated)) !=
      Status::kOk) {
    return fail(status);
  }
  return outcome;
}

}  // namespace irl::experiments
