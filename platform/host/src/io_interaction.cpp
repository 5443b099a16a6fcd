// Reader of the interaction JSON ("irl-interaction/1") of chapter 6, and the arrangement of a
// demonstrations file's agents into joint trajectories.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io_internal.hpp"
#include "irl/core/status.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/io.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/multi/interaction.hpp"

namespace irl::host {
namespace {

using Json = nlohmann::json;
using detail::At;
using detail::DescribeJson;
using detail::Fail;
using detail::FormatNumber;
using detail::JsonIndex;
using detail::JsonInteger;
using detail::JsonNumber;
using detail::Require;
using detail::RequireArray;

constexpr std::string_view kFormat = "irl-interaction/1";
constexpr std::array<std::string_view, 9> kKeys = {"format",     "agents",     "place",    "length",     "completion",
                                                   "strategies", "payoffs",    "equilibrium", "description"};
/// Most strategies a file may have (the game is enumerated over strategies^agents profiles).
constexpr std::size_t kMaxStrategies = 64;



InteractionFile ParseOrThrow(std::string_view text, std::string_view name) {
  const Json root = detail::ParseJsonText(text, name);
  if (!root.is_object()) Fail(name, "", "an interaction file must hold a JSON object, found " + DescribeJson(root));
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (std::find(kKeys.begin(), kKeys.end(), it.key()) == kKeys.end()) {
      Fail(name, detail::JsonKeyText(it.key()),
           "unknown key (an irl-interaction/1 file has format, agents, place, length, completion, strategies, "
           "payoffs, equilibrium and description)");
    }
  }
  const Json& format = Require(root, "format", name, "expected \"irl-interaction/1\"");
  if (!format.is_string() || format.get<std::string>() != kFormat) {
    Fail(name, "format", "expected \"irl-interaction/1\", found " + DescribeJson(format));
  }
  InteractionFile file;
  const std::int64_t agents = JsonInteger(Require(root, "agents", name, "how many agents interact"), name, "agents",
                                          "agent count");
  if (agents < 2 || agents > kMaxAgents) {
    Fail(name, "agents", std::to_string(agents) + " agents: between 2 and " + std::to_string(kMaxAgents) + " are supported");
  }
  file.agents = static_cast<std::int32_t>(agents);

  const Json& place = RequireArray(Require(root, "place", name, "one place per MDP state"), name, "place");
  if (place.empty()) Fail(name, "place", "must give one place per MDP state, found none");
  for (std::size_t s = 0; s < place.size(); ++s) {
    const std::int64_t p = JsonInteger(place[s], name, At("place", s), "place");
    if (p < 0 || p > INT32_MAX) Fail(name, At("place", s), "place " + std::to_string(p) + " must be a non-negative 32-bit integer");
    file.place.push_back(static_cast<std::int32_t>(p));
  }

  if (const auto it = root.find("length"); it != root.end()) {
    const std::int64_t length = JsonInteger(*it, name, "length", "length");
    if (length < 1 || length > 1'000'000) Fail(name, "length", "length " + std::to_string(length) + " must be from 1 to 1000000 steps");
    file.length = static_cast<std::int32_t>(length);
  }
  if (const auto it = root.find("completion"); it != root.end()) {
    const double iota = JsonNumber(*it, name, "completion", "completion probability");
    if (!(iota > 0.0 && iota <= 1.0)) Fail(name, "completion", "completion " + FormatNumber(iota) + " must be in (0, 1]");
    file.completion = iota;
  }

  const Json& strategies =
      RequireArray(Require(root, "strategies", name, "the interaction behaviours, each {\"name\", \"actions\"}"), name,
                   "strategies");
  if (strategies.empty()) Fail(name, "strategies", "must list at least one strategy");
  if (strategies.size() > kMaxStrategies) {
    Fail(name, "strategies", std::to_string(strategies.size()) + " strategies is too many; at most " +
                                 std::to_string(kMaxStrategies) + " are supported");
  }
  std::set<std::string> names;
  file.strategy_offsets.push_back(0);
  for (std::size_t k = 0; k < strategies.size(); ++k) {
    const std::string path = At("strategies", k);
    const Json& entry = strategies[k];
    if (!entry.is_object()) Fail(name, path, "must be {\"name\": ..., \"actions\": [...]}, found " + DescribeJson(entry));
    for (auto it = entry.begin(); it != entry.end(); ++it) {
      if (it.key() != "name" && it.key() != "actions") {
        Fail(name, path + "." + detail::JsonKeyText(it.key()), "unknown key (a strategy has name and actions)");
      }
    }
    const Json& label = Require(entry, "name", name, path + " needs a name");
    if (!label.is_string() || label.get<std::string>().empty()) {
      Fail(name, path + ".name", "must be a non-empty string, found " + DescribeJson(label));
    }
    if (!names.insert(label.get<std::string>()).second) {
      Fail(name, path + ".name", "strategy name " + DescribeJson(label) + " appears more than once");
    }
    file.strategy_names.push_back(label.get<std::string>());
    const Json& actions = RequireArray(Require(entry, "actions", name, path + " needs its actions"), name, path + ".actions");
    if (actions.empty()) Fail(name, path + ".actions", "must list at least one action");
    for (std::size_t j = 0; j < actions.size(); ++j) {
      const std::int64_t a = JsonInteger(actions[j], name, At(path + ".actions", j), "action");
      if (a < 0 || a > INT32_MAX) Fail(name, At(path + ".actions", j), "action " + std::to_string(a) + " must be a non-negative 32-bit integer");
      file.strategy_actions.push_back(static_cast<std::int32_t>(a));
    }
    file.strategy_offsets.push_back(static_cast<std::int32_t>(file.strategy_actions.size()));
  }
  const std::size_t n = strategies.size();

  const Json& payoffs = RequireArray(
      Require(root, "payoffs", name, "payoffs[i][j] = [u_row, u_column] for strategies i and j"), name, "payoffs");
  if (payoffs.size() != n) {
    Fail(name, "payoffs", "has " + std::to_string(payoffs.size()) + " rows; there are " + std::to_string(n) +
                              " strategies (one row each)");
  }
  file.payoffs.reserve(n * n * 2);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string row_path = At("payoffs", i);
    const Json& row = RequireArray(payoffs[i], name, row_path);
    if (row.size() != n) {
      Fail(name, row_path, "has " + std::to_string(row.size()) + " entries; there are " + std::to_string(n) + " strategies");
    }
    for (std::size_t j = 0; j < n; ++j) {
      const std::string path = At(row_path, j);
      const Json& pair = row[j];
      if (!pair.is_array() || pair.size() != 2) Fail(name, path, "must be [u_row, u_column], found " + DescribeJson(pair));
      file.payoffs.push_back(JsonNumber(pair[0], name, At(path, 0), "payoff"));
      file.payoffs.push_back(JsonNumber(pair[1], name, At(path, 1), "payoff"));
    }
  }

  if (const auto it = root.find("equilibrium"); it != root.end()) {
    const Json& equilibrium = RequireArray(*it, name, "equilibrium");
    if (equilibrium.size() != static_cast<std::size_t>(file.agents)) {
      Fail(name, "equilibrium", "has " + std::to_string(equilibrium.size()) + " entries; there are " +
                                    std::to_string(file.agents) + " agents (one strategy index each)");
    }
    for (std::size_t i = 0; i < equilibrium.size(); ++i) {
      file.equilibrium.push_back(JsonIndex(equilibrium[i], name, At("equilibrium", i), "strategy",
                                           static_cast<std::int64_t>(n), "strategies"));
    }
  }
  return file;
}

}  // namespace

InteractionModel InteractionFile::model() const {
  InteractionModel m;
  m.agents = agents;
  m.place = place;
  m.length = length;
  m.completion = completion;
  m.strategy_offsets = strategy_offsets;
  m.strategy_actions = strategy_actions;
  m.game = InteractionGame{static_cast<std::int32_t>(strategy_names.size()), payoffs};
  return m;
}

Result<InteractionFile> ParseInteraction(std::string_view text, std::string_view name) {
  return detail::Guard<InteractionFile>(name, [&] { return ParseOrThrow(text, name); });
}

Result<InteractionFile> ReadInteractionFile(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text) return text.error();
  return ParseInteraction(*text, path);
}

Result<void> CheckInteractionMatches(const InteractionFile& file, std::string_view name, std::span<const MdpView> mdps,
                                     std::span<const std::string> mdp_names) {
  const auto fail = [&](std::string location, std::string problem) {
    return Result<void>(Error{std::string(name), std::move(location), std::move(problem)});
  };
  if (mdps.size() != static_cast<std::size_t>(file.agents)) {
    return fail("agents", "the file has " + std::to_string(file.agents) + " agents but " + std::to_string(mdps.size()) +
                              " MDP" + (mdps.size() == 1 ? " was" : "s were") +
                              " given (one --mdp per agent, or one for all)");
  }
  for (std::size_t i = 0; i < mdps.size(); ++i) {
    if (static_cast<std::size_t>(mdps[i].num_states()) != file.place.size()) {
      return fail("place", "has " + std::to_string(file.place.size()) + " entries; " + mdp_names[i] + " has " +
                               std::to_string(mdps[i].num_states()) + " states (one place each)");
    }
    if (i > 0 && mdps[i].num_actions() != mdps[0].num_actions()) {
      return fail("", mdp_names[i] + " has " + std::to_string(mdps[i].num_actions()) + " actions and " + mdp_names[0] +
                          " " + std::to_string(mdps[0].num_actions()) + ": the agents' MDPs must share states and actions");
    }
  }
  InteractionDefect d;
  const Status s = ValidateInteraction(file.model(), mdps, &d);
  if (s == Status::kOk) return Result<void>();
  const std::string strategy = d.strategy >= 0 ? At("strategies", static_cast<std::size_t>(d.strategy)) + ".actions" : "";
  const std::string mdp = d.agent >= 0 ? mdp_names[static_cast<std::size_t>(d.agent)] : "the MDPs";
  if (s == Status::kIndexOutOfRange && d.strategy >= 0) {
    return fail(strategy, "an action is out of range for " + mdp + " (" +
                              std::to_string(mdps[static_cast<std::size_t>(d.agent)].num_actions()) + " actions)");
  }
  if (s == Status::kNotApplicable) {
    return fail(strategy, "an action is not applicable in state " + std::to_string(d.state) + " of " + mdp +
                              " (interaction actions must be applicable in every non-terminal state)");
  }
  return fail("", std::string("the interaction does not fit the MDPs: ") + StatusMessage(s));
}

std::string FormatInteraction(const InteractionFile& file) {
  const auto ints = [](std::span<const std::int32_t> v) {
    std::string t = "[";
    for (std::size_t i = 0; i < v.size(); ++i) t += (i ? ", " : "") + std::to_string(v[i]);
    return t + "]";
  };
  std::string text = "{\"format\": \"irl-interaction/1\", \"agents\": " + std::to_string(file.agents) +
                     ",\n \"place\": " + ints(file.place) + ",\n \"length\": " + std::to_string(file.length) +
                     ", \"completion\": " + FormatNumber(file.completion) + ",\n \"strategies\": [";
  const std::size_t n = file.strategy_names.size();
  for (std::size_t k = 0; k < n; ++k) {
    const auto begin = static_cast<std::size_t>(file.strategy_offsets[k]);
    const auto end = static_cast<std::size_t>(file.strategy_offsets[k + 1]);
    text += std::string(k ? ",\n  " : "\n  ") + "{\"name\": " + Json(file.strategy_names[k]).dump() +
            ", \"actions\": " + ints(std::span<const std::int32_t>(file.strategy_actions).subspan(begin, end - begin)) + "}";
  }
  text += "],\n \"payoffs\": [";
  for (std::size_t i = 0; i < n; ++i) {
    text += i ? ",\n  [" : "\n  [";
    for (std::size_t j = 0; j < n; ++j) {
      text += std::string(j ? ", " : "") + "[" + FormatNumber(file.payoffs[(i * n + j) * 2]) + ", " +
              FormatNumber(file.payoffs[(i * n + j) * 2 + 1]) + "]";
    }
    text += "]";
  }
  text += "]";
  if (!file.equilibrium.empty()) text += ",\n \"equilibrium\": " + ints(file.equilibrium);
  return text + "}\n";
}

Result<std::unique_ptr<HostTrajectories>> ArrangeJointTrajectories(const Demonstrations& demonstrations,
                                                                    std::string_view name, std::int32_t agents) {
  const TrajectoryStorage& set = *demonstrations.trajectories;
  // traj id -> index of each agent's part.
  std::map<std::int32_t, std::vector<std::int32_t>> parts;
  for (std::int32_t k = 0; k < set.size(); ++k) {
    const std::int32_t agent = set.Agent(k);
    const std::string line = "line " + std::to_string(demonstrations.first_lines[static_cast<std::size_t>(k)]);
    if (agent >= agents) {
      return Error{std::string(name), line,
                   "agent " + std::to_string(agent) + " is beyond the interaction's " + std::to_string(agents) +
                       " agents (numbered from 0)"};
    }
    auto& slot = parts[demonstrations.trajectory_ids[static_cast<std::size_t>(k)]];
    if (slot.empty()) slot.assign(static_cast<std::size_t>(agents), -1);
    slot[static_cast<std::size_t>(agent)] = k;
  }
  for (const auto& [id, slot] : parts) {
    for (std::int32_t i = 0; i < agents; ++i) {
      if (slot[static_cast<std::size_t>(i)] < 0) {
        return Error{std::string(name), "",
                     "joint trajectory " + std::to_string(id) + " has no rows for agent " + std::to_string(i) +
                         " (every agent needs its rows in every traj, hidden cells where it was not seen)"};
      }
    }
  }
  auto joint = std::make_unique<HostTrajectories>(static_cast<std::size_t>(set.size()),
                                                  static_cast<std::size_t>(set.total_steps()));
  for (const auto& [id, slot] : parts) {
    for (std::int32_t i = 0; i < agents; ++i) {
      if (joint->Begin(i) != Status::kOk) return Error{std::string(name), "", "too many trajectories"};
      for (const Step& x : set.Trajectory(slot[static_cast<std::size_t>(i)])) {
        if (joint->Append(x) != Status::kOk) return Error{std::string(name), "", "too many steps"};
      }
    }
  }
  return joint;
}

}  // namespace irl::host
