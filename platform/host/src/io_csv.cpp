// Reader and writer of demonstrations CSV (header agent,traj,t,state,action).

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <vector>

#include "io_internal.hpp"
#include "irl/core/status.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/io.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"

namespace irl::host {
namespace {

using detail::Fail;

constexpr std::string_view kHeader = "agent,traj,t,state,action";
constexpr std::size_t kColumns = 5;
constexpr std::int64_t kMaxSteps = std::numeric_limits<std::int32_t>::max() - 1;

std::string Line(std::int64_t line) { return "line " + std::to_string(line); }

/// A cell as it appears in the file, quoted, with unprintable bytes escaped; at most 40 bytes.
std::string Quote(std::string_view cell) {
  constexpr std::size_t kShown = 40;
  std::string text = "\"";
  for (std::size_t i = 0; i < cell.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(cell[i]);
    if (c == '"' || c == '\\') {
      text += '\\';
      text += static_cast<char>(c);
    } else if (c < 0x20 || c >= 0x7f) {
      constexpr char kHex[] = "0123456789abcdef";
      text += "\\x";
      text += kHex[c >> 4];
      text += kHex[c & 0xF];
    } else {
      text += static_cast<char>(c);
    }
  }
  if (cell.size() > kShown) text += "...";
  return text + "\"";
}

bool AllDigits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

/// A non-negative 32-bit integer cell; an empty cell gives kHidden if `may_be_hidden`.
std::int32_t ParseCell(std::string_view cell, std::string_view column, bool may_be_hidden,
                       std::string_view name, std::int64_t line) {
  const std::string col(column);
  if (cell.empty()) {
    if (may_be_hidden) return kHidden;
    Fail(name, Line(line), col + " is empty; only state and action may be left empty (hidden)");
  }
  if (cell[0] == '-' && AllDigits(cell.substr(1))) {
    Fail(name, Line(line), col + " " + std::string(cell) + " is negative" +
                               (may_be_hidden ? "; leave the cell empty to mark it hidden" : ""));
  }
  if (!AllDigits(cell)) Fail(name, Line(line), col + " " + Quote(cell) + " is not a non-negative integer");
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (error != std::errc() || end != cell.data() + cell.size() ||
      value > std::numeric_limits<std::int32_t>::max()) {
    Fail(name, Line(line), col + " " + std::string(cell.substr(0, 40)) + " is too large (at most " +
                               std::to_string(std::numeric_limits<std::int32_t>::max()) + ")");
  }
  return static_cast<std::int32_t>(value);
}

std::string Trajectory(std::int32_t agent, std::int32_t traj) {
  return "agent " + std::to_string(agent) + ", traj " + std::to_string(traj);
}

std::int64_t PairKey(std::int32_t agent, std::int32_t traj) {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(static_cast<std::uint32_t>(agent)) << 32 |
                                   static_cast<std::uint32_t>(traj));
}

Demonstrations ParseDemonstrationsOrThrow(std::string_view text, std::string_view name) {
  text = detail::StripByteOrderMark(text);
  if (detail::IsBlank(text)) Fail(name, "", "file is empty");

  struct Run {
    std::int32_t agent;
    std::int32_t traj;
    std::int64_t first_line;
    std::size_t begin;
  };
  std::vector<Run> runs;
  std::vector<Step> steps;
  std::unordered_map<std::int64_t, std::int64_t> finished;  // (agent, traj) -> its first line
  std::int32_t last_t = -1;

  std::int64_t line = 0;
  std::size_t position = 0;
  while (position < text.size()) {
    ++line;
    std::size_t end = text.find('\n', position);
    if (end == std::string_view::npos) end = text.size();
    std::string_view row = text.substr(position, end - position);
    position = end + 1;
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);

    if (line == 1) {
      if (row != kHeader) {
        Fail(name, Line(1), "expected the header \"agent,traj,t,state,action\", found " + Quote(row));
      }
      continue;
    }
    if (row.empty()) Fail(name, Line(line), "empty line; every row needs 5 cells (agent,traj,t,state,action)");

    std::string_view cells[kColumns];
    std::size_t count = 0;
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = row.find(',', start);
      const std::string_view cell = row.substr(start, comma == std::string_view::npos ? row.npos : comma - start);
      if (count < kColumns) cells[count] = cell;
      ++count;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (count != kColumns) {
      Fail(name, Line(line), "expected 5 cells (agent,traj,t,state,action), found " + std::to_string(count));
    }
    const std::int32_t agent = ParseCell(cells[0], "agent", false, name, line);
    const std::int32_t traj = ParseCell(cells[1], "traj", false, name, line);
    const std::int32_t t = ParseCell(cells[2], "t", false, name, line);
    const std::int32_t state = ParseCell(cells[3], "state", true, name, line);
    const std::int32_t action = ParseCell(cells[4], "action", true, name, line);

    const bool continues = !runs.empty() && runs.back().agent == agent && runs.back().traj == traj;
    if (continues) {
      const Run& run = runs.back();
      if (t <= last_t) {
        Fail(name, Line(line), "repeats t " + std::to_string(t) + " of " + Trajectory(agent, traj) +
                                   " (first on line " + std::to_string(run.first_line + t) + ")");
      }
      if (t != last_t + 1) {
        Fail(name, Line(line), Trajectory(agent, traj) + " jumps from t " + std::to_string(last_t) +
                                   " to t " + std::to_string(t) +
                                   "; the rows of a trajectory must have t = 0, 1, 2, ... without gaps");
      }
    } else {
      if (!runs.empty()) finished.emplace(PairKey(runs.back().agent, runs.back().traj), runs.back().first_line);
      const auto seen = finished.find(PairKey(agent, traj));
      if (seen != finished.end()) {
        Fail(name, Line(line), Trajectory(agent, traj) + " began on line " + std::to_string(seen->second) +
                                   " and reappears after other rows; the rows of a trajectory must be "
                                   "consecutive");
      }
      if (t != 0) {
        Fail(name, Line(line), Trajectory(agent, traj) + " begins at t " + std::to_string(t) +
                                   "; the first row of a trajectory must have t 0");
      }
      runs.push_back(Run{agent, traj, line, steps.size()});
    }
    if (static_cast<std::int64_t>(steps.size()) >= kMaxSteps) {
      Fail(name, Line(line), "too many rows; at most " + std::to_string(kMaxSteps) + " steps are supported");
    }
    last_t = t;
    steps.push_back(Step{state, action});
  }
  if (line == 0) Fail(name, "", "file is empty");

  Demonstrations result;
  result.trajectories = std::make_unique<HostTrajectories>(runs.size(), steps.size());
  result.trajectory_ids.reserve(runs.size());
  result.first_lines.reserve(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::size_t stop = i + 1 < runs.size() ? runs[i + 1].begin : steps.size();
    if (result.trajectories->Begin(runs[i].agent) != Status::kOk) {
      Fail(name, Line(runs[i].first_line), "too many trajectories");
    }
    for (std::size_t k = runs[i].begin; k < stop; ++k) {
      if (result.trajectories->Append(steps[k]) != Status::kOk) {
        Fail(name, Line(runs[i].first_line), "too many steps");
      }
    }
    result.trajectory_ids.push_back(runs[i].traj);
    result.first_lines.push_back(runs[i].first_line);
  }
  return result;
}

std::string Cell(std::int32_t value) { return value == kHidden ? std::string() : std::to_string(value); }

}  // namespace

Result<Demonstrations> ParseDemonstrations(std::string_view text, std::string_view name) {
  return detail::Guard<Demonstrations>(name, [&] { return ParseDemonstrationsOrThrow(text, name); });
}

Result<Demonstrations> ReadDemonstrationsFile(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text) return text.error();
  return ParseDemonstrations(*text, path);
}

namespace {

Result<void> CheckDemonstrationsOrError(const Demonstrations& demonstrations, std::string_view name,
                                        const MdpView& mdp, std::string_view mdp_name) {
  if (!demonstrations.trajectories) return {};
  std::int32_t trajectory = 0;
  std::int32_t step = 0;
  const Status status = ValidateTrajectories(mdp, *demonstrations.trajectories, &trajectory, &step);
  if (status == Status::kOk) return {};
  const Step& x = demonstrations.trajectories->Trajectory(trajectory)[static_cast<std::size_t>(step)];
  const auto i = static_cast<std::size_t>(trajectory);
  const std::string where =
      Line((i < demonstrations.first_lines.size() ? demonstrations.first_lines[i] : 0) + step);
  const std::string model(mdp_name);
  const auto range = [](std::int32_t n, const char* plural) {
    return std::to_string(n) + " " + plural + " (0 to " + std::to_string(n - 1) + ")";
  };
  if (x.state < kHidden || x.state >= mdp.num_states()) {
    return Error{std::string(name), where,
                 "state " + std::to_string(x.state) + " is out of range; " + model + " has " +
                     range(mdp.num_states(), "states")};
  }
  if (x.action < kHidden || x.action >= mdp.num_actions()) {
    return Error{std::string(name), where,
                 "action " + std::to_string(x.action) + " is out of range; " + model + " has " +
                     range(mdp.num_actions(), "actions")};
  }
  if (status == Status::kNotApplicable) {
    return Error{std::string(name), where,
                 "action " + std::to_string(x.action) + " is not applicable in state " +
                     std::to_string(x.state) + " of " + model};
  }
  if (status == Status::kAfterTerminal) {
    return Error{std::string(name), where,
                 "state " + std::to_string(x.state) + " is terminal in " + model +
                     ", so the episode ends there, but the trajectory goes on"};
  }
  return Error{std::string(name), where, StatusMessage(status)};
}

}  // namespace

Result<void> CheckDemonstrationsMatch(const Demonstrations& demonstrations, std::string_view name,
                                      const MdpView& mdp, std::string_view mdp_name) {
  return detail::Guard<void>(name, [&] {
    const Result<void> checked = CheckDemonstrationsOrError(demonstrations, name, mdp, mdp_name);
    if (!checked) throw detail::InputError(checked.error());
  });
}

std::string FormatDemonstrations(const TrajectoryStorage& trajectories,
                                 std::span<const std::int32_t> trajectory_ids) {
  const bool use_ids = trajectory_ids.size() == static_cast<std::size_t>(trajectories.size());
  std::string text(kHeader);
  text += '\n';
  for (std::int32_t i = 0; i < trajectories.size(); ++i) {
    const std::string prefix = std::to_string(trajectories.Agent(i)) + "," +
                               std::to_string(use_ids ? trajectory_ids[static_cast<std::size_t>(i)] : i) + ",";
    const std::span<const Step> steps = trajectories.Trajectory(i);
    for (std::size_t t = 0; t < steps.size(); ++t) {
      text += prefix + std::to_string(t) + "," + Cell(steps[t].state) + "," + Cell(steps[t].action) + "\n";
    }
  }
  return text;
}

namespace {

Result<void> WriteDemonstrationsOrError(const std::string& path, const TrajectoryStorage& trajectories,
                                        std::span<const std::int32_t> trajectory_ids) {
  if (!trajectory_ids.empty() && trajectory_ids.size() != static_cast<std::size_t>(trajectories.size())) {
    return Error{path, "", "not written: " + std::to_string(trajectory_ids.size()) +
                               (trajectory_ids.size() == 1 ? " trajectory id for " : " trajectory ids for ") +
                               std::to_string(trajectories.size()) +
                               (trajectories.size() == 1 ? " trajectory" : " trajectories")};
  }
  std::unordered_map<std::int64_t, std::int32_t> seen;  // (agent, traj) -> trajectory index
  for (std::int32_t i = 0; i < trajectories.size(); ++i) {
    const std::int32_t agent = trajectories.Agent(i);
    const std::int32_t traj = trajectory_ids.empty() ? i : trajectory_ids[static_cast<std::size_t>(i)];
    if (agent < 0 || traj < 0) {
      return Error{path, "", "not written: trajectory " + std::to_string(i) + " has " + Trajectory(agent, traj) +
                                 "; ids must not be negative"};
    }
    const auto [it, fresh] = seen.emplace(PairKey(agent, traj), i);
    if (!fresh) {
      return Error{path, "", "not written: trajectories " + std::to_string(it->second) + " and " +
                                 std::to_string(i) + " both have " + Trajectory(agent, traj)};
    }
    for (const Step& x : trajectories.Trajectory(i)) {
      if (x.state < kHidden || x.action < kHidden) {
        return Error{path, "", "not written: trajectory " + std::to_string(i) + " has a negative state or action"};
      }
    }
  }
  return WriteTextFile(path, FormatDemonstrations(trajectories, trajectory_ids));
}

}  // namespace

Result<void> WriteDemonstrationsFile(const std::string& path, const TrajectoryStorage& trajectories,
                                     std::span<const std::int32_t> trajectory_ids) {
  return detail::Guard<void>(path, [&] {
    const Result<void> written = WriteDemonstrationsOrError(path, trajectories, trajectory_ids);
    if (!written) throw detail::InputError(written.error());
  });
}

}  // namespace irl::host
