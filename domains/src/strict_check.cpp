// Compiles every domain header under the strictest flags (no exceptions, no RTTI, -Wconversion,
// -Werror) and instantiates the domains' fixed-size MDPs, so a violation fails the build.
#include "irl/domains/domains.hpp"
#include "irl/dynamics/transition_features.hpp"

namespace irl {
template class FixedMdp<kPatrolStates, kPatrolActions, kPatrolSuccessors, kPatrolFeatures>;
template class TransitionFeatures<kPatrolStates, kPatrolActions>;
template class FixedMdp<kFugitiveDefaultStates, kFugitiveActions, kFugitiveSuccessors, kFugitiveFeatures>;
template class FixedMdp<kBallSortingExpertStates, kBallSortingExpertActions, kBallSortingExpertSuccessors,
                        kBallSortingExpertFeatures>;
template class FixedMdp<kBallSortingRobotStates, kBallSortingRobotActions, kBallSortingRobotSuccessors,
                        kBallSortingRobotFeatures>;
}  // namespace irl
