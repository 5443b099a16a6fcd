#include "irl/host/example.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "irl/core/status.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl::host {
namespace {

constexpr int kSide = kExampleGridSide;
constexpr int kStates = kSide * kSide;
constexpr int kActions = 4;
constexpr int kFeatures = 3;
constexpr bool IsHazard(int s) { return s == 7 || s == 12 || s == 17; }

/// The cell reached from `s` by moving in direction `d` (0 north, 1 east, 2 south, 3 west);
/// a move off the grid stays in `s`.
int Move(int s, int d) {
  const int row = s / kSide;
  const int col = s % kSide;
  static constexpr int kRow[] = {-1, 0, 1, 0};
  static constexpr int kCol[] = {0, 1, 0, -1};
  const int r = row + kRow[d];
  const int c = col + kCol[d];
  return (r < 0 || r >= kSide || c < 0 || c >= kSide) ? s : r * kSide + c;
}

}  // namespace

std::unique_ptr<HostMdp> MakeExampleGridworld(std::vector<double>* weights) {
  auto mdp = std::make_unique<HostMdp>(MdpSizes{kStates, kActions, 3, kFeatures}, 0.9);
  bool ok = mdp->reset_status() == Status::kOk;
  const auto Check = [&ok](Status status) { ok = ok && status == Status::kOk; };
  for (int s = 0; ok && s < kStates; ++s) {
    for (int a = 0; a < kActions; ++a) {
      if (s == kExampleGoal) {
        Check(mdp->AddTransition(s, a, s, 1.0));
        Check(mdp->SetFeature(s, a, 0, 1.0));
        continue;
      }
      Check(mdp->AddTransition(s, a, Move(s, a), 0.8));
      Check(mdp->AddTransition(s, a, Move(s, (a + 1) % kActions), 0.1));
      Check(mdp->AddTransition(s, a, Move(s, (a + 3) % kActions), 0.1));
      if (IsHazard(s)) Check(mdp->SetFeature(s, a, 1, 1.0));
      Check(mdp->SetFeature(s, a, 2, 1.0));
    }
  }
  std::vector<double> initial(kStates, 0.0);
  for (int c = 0; c < kSide; ++c) initial[static_cast<std::size_t>((kSide - 1) * kSide + c)] = 1.0 / kSide;
  Check(mdp->SetInitial(initial));
  if (!ok) return nullptr;
  if (weights != nullptr) *weights = {1.0, -1.0, -0.1};
  mdp->positions.reserve(2 * kStates);
  for (int s = 0; s < kStates; ++s) {
    mdp->positions.push_back(s % kSide);  // x: the column
    mdp->positions.push_back(s / kSide);  // y: the row, 0 at the top
  }
  return mdp;
}

std::string ExampleTransitionFeaturesJson() {
  std::string intended;
  std::string uses;
  for (int s = 0; s < kStates; ++s) {
    for (int a = 0; a < kActions; ++a) {
      const bool goal = s == kExampleGoal;
      const std::string sa = std::to_string(s) + ", " + std::to_string(a);
      const std::string separator = intended.empty() ? "" : ",\n    ";
      intended += separator + "[" + sa + ", " + std::to_string(goal ? s : Move(s, a)) + "]";
      // Directions 0 and 2 are north and south, 1 and 3 east and west.
      uses += separator + "[" + sa + ", [" + (goal ? "" : a % 2 == 0 ? "0" : "1") + "]]";
    }
  }
  std::string positions;
  for (int s = 0; s < kStates; ++s) {
    positions += std::string(s ? ", " : "") + "[" + std::to_string(s % kSide) + ", " +
                 std::to_string(kSide - 1 - s / kSide) + "]";
  }
  return "{\"format\": \"irl-transition-features/1\", \"features\": [\"north_south\", \"east_west\"],\n"
         " \"intended\": [\n    " + intended + "],\n \"uses\": [\n    " + uses + "],\n \"positions\": [" + positions +
         "],\n \"nearby_radius\": 1.0}\n";
}

}  // namespace irl::host
