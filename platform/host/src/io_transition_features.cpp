// Reader of the transition-features JSON ("irl-transition-features/1") of chapter 5.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io_internal.hpp"
#include "irl/core/status.hpp"
#include "irl/dynamics/transition_features.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/io.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl::host {
namespace {

using Json = nlohmann::json;
using detail::At;
using detail::DescribeJson;
using detail::Fail;
using detail::FormatNumber;
using detail::JsonIndex;
using detail::JsonNumber;
using detail::Require;
using detail::RequireArray;

constexpr std::string_view kFormat = "irl-transition-features/1";
constexpr std::array<std::string_view, 6> kKeys = {"format", "intended", "uses", "features", "positions",
                                                   "nearby_radius"};

std::string StateAction(std::int32_t s, std::int32_t a) {
  return "state " + std::to_string(s) + ", action " + std::to_string(a);
}


/// Reads the state and action of an `intended` or `uses` entry and checks that the MDP can take
/// the action there and that no earlier entry named the same state-action.
std::size_t StateActionRow(const Json& entry, std::string_view name, const std::string& path, const MdpView& mdp,
                           std::string_view mdp_name, std::vector<std::int64_t>& first_entry, std::size_t index,
                           std::string_view list) {
  const std::int32_t s = JsonIndex(entry[0], name, At(path, 0), "state", mdp.num_states(), "states");
  const std::int32_t a = JsonIndex(entry[1], name, At(path, 1), "action", mdp.num_actions(), "actions");
  if (!mdp.HasTransitions(s, a)) {
    Fail(name, path, StateAction(s, a) + (mdp.IsTerminal(s) ? " is in a terminal state of " : " is not applicable in ") +
                         std::string(mdp_name) + " (it has no transitions)");
  }
  const std::size_t row = mdp.Row(s, a);
  if (first_entry[row] >= 0) {
    Fail(name, path, StateAction(s, a) + " already appears at " +
                         At(list, static_cast<std::size_t>(first_entry[row])));
  }
  first_entry[row] = static_cast<std::int64_t>(index);
  return row;
}

TransitionFeatureFile ParseOrThrow(std::string_view text, std::string_view name, const MdpView& mdp,
                                   std::string_view mdp_name) {
  const Json root = detail::ParseJsonText(text, name);
  if (!root.is_object()) {
    Fail(name, "", "a transition-features file must hold a JSON object, found " + DescribeJson(root));
  }
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (std::find(kKeys.begin(), kKeys.end(), it.key()) == kKeys.end()) {
      Fail(name, detail::JsonKeyText(it.key()),
           "unknown key (an irl-transition-features/1 file has format, features, intended, uses, "
           "positions and nearby_radius)");
    }
  }
  const Json& format = Require(root, "format", name, "expected \"irl-transition-features/1\"");
  if (!format.is_string() || format.get<std::string>() != kFormat) {
    Fail(name, "format", "expected \"irl-transition-features/1\", found " + DescribeJson(format));
  }

  TransitionFeatureFile file;
  const Json& features = RequireArray(Require(root, "features", name, "the names of the transition features"),
                                      name, "features");
  if (features.empty()) Fail(name, "features", "must name at least one feature");
  if (features.size() > static_cast<std::size_t>(kMaxTransitionFeatures)) {
    Fail(name, "features", std::to_string(features.size()) + " features is too many; at most " +
                               std::to_string(kMaxTransitionFeatures) + " are supported");
  }
  std::set<std::string> seen_names;
  for (std::size_t f = 0; f < features.size(); ++f) {
    const Json& value = features[f];
    if (!value.is_string()) Fail(name, At("features", f), "must be a string, found " + DescribeJson(value));
    std::string feature = value.get<std::string>();
    if (feature.empty()) Fail(name, At("features", f), "a feature name may not be empty");
    if (!seen_names.insert(feature).second) {
      Fail(name, At("features", f), "feature name " + DescribeJson(value) + " appears more than once");
    }
    file.names.push_back(std::move(feature));
  }
  const auto feature_count = static_cast<std::int32_t>(file.names.size());

  file.model = std::make_unique<HostTransitionFeatures>(mdp.num_states(), mdp.num_actions());
  if (file.model->Reset(mdp.num_states(), mdp.num_actions(), feature_count) != Status::kOk) {
    Fail(name, "", "the model does not fit the MDP's sizes");
  }
  const std::size_t rows = mdp.sizes.rows();
  std::vector<std::int64_t> intended_at(rows, -1);
  std::vector<std::int64_t> uses_at(rows, -1);
  std::vector<std::int32_t> intended_state(rows, kHidden);
  std::vector<TransitionFeatureMask> uses_mask(rows, 0);

  const Json& intended = RequireArray(Require(root, "intended", name, "psi(s, a) of every applicable state-action"),
                                      name, "intended");
  for (std::size_t i = 0; i < intended.size(); ++i) {
    const std::string path = At("intended", i);
    const Json& entry = intended[i];
    if (!entry.is_array() || entry.size() != 3) {
      Fail(name, path, "must be [state, action, next_state], found " + DescribeJson(entry));
    }
    const std::size_t row = StateActionRow(entry, name, path, mdp, mdp_name, intended_at, i, "intended");
    intended_state[row] = JsonIndex(entry[2], name, At(path, 2), "next state", mdp.num_states(), "states");
  }

  const Json& uses = RequireArray(Require(root, "uses", name, "the features of every applicable state-action"),
                                  name, "uses");
  for (std::size_t i = 0; i < uses.size(); ++i) {
    const std::string path = At("uses", i);
    const Json& entry = uses[i];
    if (!entry.is_array() || entry.size() != 3) {
      Fail(name, path, "must be [state, action, [feature, ...]], found " + DescribeJson(entry));
    }
    const std::size_t row = StateActionRow(entry, name, path, mdp, mdp_name, uses_at, i, "uses");
    const std::string list_path = At(path, 2);
    const Json& list = RequireArray(entry[2], name, list_path);
    TransitionFeatureMask mask = 0;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::int32_t f = JsonIndex(list[k], name, At(list_path, k), "feature", feature_count, "features");
      if ((mask & FeatureBit(f)) != 0) {
        Fail(name, At(list_path, k), "feature " + std::to_string(f) + " appears more than once");
      }
      mask |= FeatureBit(f);
    }
    uses_mask[row] = mask;
  }

  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      if (!mdp.HasTransitions(s, a)) continue;
      const std::size_t row = mdp.Row(s, a);
      if (intended_at[row] < 0) {
        Fail(name, "intended", StateAction(s, a) + " is applicable in " + std::string(mdp_name) +
                                   " but has no intended outcome");
      }
      if (uses_at[row] < 0) {
        Fail(name, "uses", StateAction(s, a) + " is applicable in " + std::string(mdp_name) +
                               " but has no feature list (give [] for none)");
      }
      if (file.model->Set(s, a, intended_state[row], uses_mask[row]) != Status::kOk) {
        Fail(name, At("uses", static_cast<std::size_t>(uses_at[row])), "the entry does not fit the model");
      }
    }
  }

  if (const auto it = root.find("positions"); it != root.end()) {
    const Json& positions = RequireArray(*it, name, "positions");
    if (positions.size() != static_cast<std::size_t>(mdp.num_states())) {
      Fail(name, "positions", "has " + std::to_string(positions.size()) + " entries; " + std::string(mdp_name) +
                                  " has " + std::to_string(mdp.num_states()) + " states (one [x, y] each)");
    }
    file.positions.reserve(2 * positions.size());
    for (std::size_t s = 0; s < positions.size(); ++s) {
      const std::string path = At("positions", s);
      const Json& xy = positions[s];
      if (!xy.is_array() || xy.size() != 2) Fail(name, path, "must be [x, y], found " + DescribeJson(xy));
      file.positions.push_back(JsonNumber(xy[0], name, At(path, 0), "x"));
      file.positions.push_back(JsonNumber(xy[1], name, At(path, 1), "y"));
    }
  }
  if (const auto it = root.find("nearby_radius"); it != root.end()) {
    const double r = JsonNumber(*it, name, "nearby_radius", "radius");
    if (!(r >= 0.0)) Fail(name, "nearby_radius", "radius " + FormatNumber(r) + " must not be negative");
    file.nearby_radius = r;
  }
  return file;
}

}  // namespace

Result<TransitionFeatureFile> ParseTransitionFeatures(std::string_view text, std::string_view name,
                                                      const MdpView& mdp, std::string_view mdp_name) {
  return detail::Guard<TransitionFeatureFile>(name, [&] { return ParseOrThrow(text, name, mdp, mdp_name); });
}

Result<TransitionFeatureFile> ReadTransitionFeaturesFile(const std::string& path, const MdpView& mdp,
                                                         std::string_view mdp_name) {
  Result<std::string> text = ReadTextFile(path);
  if (!text) return text.error();
  return ParseTransitionFeatures(*text, path, mdp, mdp_name);
}

}  // namespace irl::host
