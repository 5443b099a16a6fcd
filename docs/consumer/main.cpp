// Solves a two-state MDP through the installed headers and checks the answer, V = (9, 10):
// state 1 pays 1 per step, action 1 moves between the states, action 0 stays; discount 0.9.
#include <cstdio>

#include "irl/irl.hpp"
#include "irl/platform/clock.hpp"

int main() {
  irl::FixedMdp<2, 2, 1, 1> mdp;
  if (mdp.Reset(irl::MdpSizes{2, 2, 1, 1}, 0.9) != irl::Status::kOk) return 1;
  if (mdp.AddTransition(0, 0, 0, 1.0) != irl::Status::kOk) return 1;
  if (mdp.AddTransition(0, 1, 1, 1.0) != irl::Status::kOk) return 1;
  if (mdp.AddTransition(1, 0, 1, 1.0) != irl::Status::kOk) return 1;
  if (mdp.AddTransition(1, 1, 0, 1.0) != irl::Status::kOk) return 1;
  const double reward[4] = {0.0, 0.0, 1.0, 1.0};
  irl::FixedArena<irl::ValueIterationWorkspace::Bytes(2)> memory;
  irl::ValueIterationWorkspace workspace;
  if (workspace.Create(memory.arena(), 2) != irl::Status::kOk) return 1;
  double values[2];
  std::int32_t policy[2];
  irl::ValueIterationOptions options;
  options.deadline = irl::platform::DeadlineAfterSeconds(5.0);
  if (irl::SolveValueIteration(mdp.view(), reward, options, workspace, values, policy, nullptr) !=
      irl::Status::kOk) {
    return 1;
  }
  std::printf("V = (%.6f, %.6f), policy = (%d, %d)\n", values[0], values[1], policy[0], policy[1]);
  const bool ok = values[0] > 8.999999 && values[0] < 9.000001 && values[1] > 9.999999 &&
                  values[1] < 10.000001 && policy[0] == 1 && policy[1] == 0;
  return ok ? 0 : 1;
}
