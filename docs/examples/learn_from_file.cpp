// Learns reward weights from a demonstrations CSV with hidden steps: Hidden Data EM with the
// exact (forward-backward) E-step. Usage: learn_from_file MDP.json DEMOS.csv
#include <algorithm>
#include <cstdio>
#include <vector>

#include "irl/host/io.hpp"
#include "irl/irl.hpp"

int main(int argc, char** argv) {
  if (argc != 3) return std::fprintf(stderr, "usage: learn_from_file MDP.json DEMOS.csv\n"), 2;
  const auto model = irl::host::ReadMdpFile(argv[1]);
  if (!model) return std::fprintf(stderr, "%s\n", model.error().Message().c_str()), 2;
  const irl::MdpView mdp = (*model)->view();
  const auto demos = irl::host::ReadDemonstrationsFile(argv[2]);
  if (!demos) return std::fprintf(stderr, "%s\n", demos.error().Message().c_str()), 2;
  const auto match = irl::host::CheckDemonstrationsMatch(*demos, argv[2], mdp, argv[1]);
  if (!match) return std::fprintf(stderr, "%s\n", match.error().Message().c_str()), 2;
  const irl::TrajectoryStorage& set = *demos->trajectories;

  int horizon = 0;  // the workspace is sized for the longest trajectory
  for (std::int32_t i = 0; i < set.size(); ++i) horizon = std::max(horizon, int(set.Trajectory(i).size()));
  irl::host::HostArena memory(irl::HiddenDataEmWorkspace::Bytes(mdp.sizes, horizon));
  irl::HiddenDataEmWorkspace workspace;
  if (workspace.Create(memory.arena(), mdp.sizes, horizon) != irl::Status::kOk) return 1;

  irl::HiddenDataEmOptions options;  // E-step kForwardBackward, M-step the full dual by L-BFGS
  options.restarts = 5;
  std::vector<double> weights(static_cast<std::size_t>(mdp.num_features()));
  irl::HiddenDataEmSummary summary;
  const irl::Status status = irl::SolveHiddenDataEm(mdp, set, options, workspace, weights, &summary);
  if (status != irl::Status::kOk) return std::fprintf(stderr, "%s\n", irl::StatusMessage(status)), 1;

  std::printf("weights:");
  for (const double w : weights) std::printf(" %.4f", w);
  std::printf("\n%s after %d EM iterations, best restart %d\n", irl::TerminationName(summary.termination),
              summary.iterations, summary.best_restart + 1);
  return 0;
}
