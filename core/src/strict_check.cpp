// Compiles every core header under the strictest flags (no exceptions, no RTTI, -Wconversion,
// -Werror) and instantiates the fixed-size containers, so a violation fails the build. The core's
// include path holds the core alone, so a core header that reached into irl/domains would not
// compile here.
#include "irl/irl.hpp"

namespace irl {
template class FixedMdp<8, 4, 3, 5>;
template class DiscreteSampler<16>;
template class TextBuffer<64>;
template class TransitionFeatures<32, 4>;
}  // namespace irl
