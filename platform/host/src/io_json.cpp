// Readers and writers of the JSON formats: MDP ("irl-mdp/1"), weights and policies.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io_internal.hpp"
#include "irl/core/status.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/io.hpp"
#include "irl/mdp/mdp.hpp"

namespace irl::host {
namespace {

using Json = nlohmann::json;
using detail::Fail;
using detail::FormatNumber;

// ---- Paths and descriptions --------------------------------------------------------------------

std::string At(std::string_view path, std::size_t index) {
  return std::string(path) + "[" + std::to_string(index) + "]";
}

/// "1 entry", "3 entries": `n` and the singular or plural noun.
std::string Entries(std::size_t n) { return std::to_string(n) + (n == 1 ? " entry" : " entries"); }

/// The first `limit` bytes of `text`, or fewer so as not to split a UTF-8 sequence.
std::string_view Prefix(std::string_view text, std::size_t limit) {
  if (text.size() <= limit) return text;
  while (limit > 0 && (static_cast<unsigned char>(text[limit]) & 0xC0) == 0x80) --limit;
  return text.substr(0, limit);
}

/// `text` with every ASCII control character (line breaks and escape sequences included)
/// written as \u00XX, so that a message quoting the input cannot act on the terminal.
std::string EscapeControls(std::string_view text) {
  std::string escaped;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      constexpr char kHex[] = "0123456789abcdef";
      escaped += "\\u00";
      escaped += kHex[byte >> 4];
      escaped += kHex[byte & 0xF];
    } else {
      escaped += c;
    }
  }
  return escaped;
}

/// A key of the input as it appears in a location: control characters escaped, at most 40
/// bytes of it.
std::string KeyText(std::string_view key) {
  constexpr std::size_t kShown = 40;
  const std::string_view shown = Prefix(key, kShown);
  return EscapeControls(shown) + (shown.size() < key.size() ? "..." : "");
}

/// A short rendering of a value for "found ..." in messages.
std::string Describe(const Json& value) {
  switch (value.type()) {
    case Json::value_t::string: {
      // nlohmann escapes the control characters below 0x20 but not DEL (0x7f).
      std::string text = EscapeControls(value.dump(-1, ' ', false, Json::error_handler_t::replace));
      if (text.size() > 40) text = std::string(Prefix(text, 36)) + "...\"";
      return text;
    }
    case Json::value_t::boolean: return value.get<bool>() ? "true" : "false";
    case Json::value_t::null: return "null";
    case Json::value_t::array:
      return value.empty() ? "an empty array" : "an array of " + Entries(value.size());
    case Json::value_t::object: return "an object";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return value.dump();
    default: return "a value of type " + std::string(value.type_name());
  }
}

// ---- Parsing with positions --------------------------------------------------------------------

struct LineColumn {
  std::size_t line = 1;
  std::size_t column = 1;
};

/// Line and column (1-based) of the 1-based byte position `byte` in `text`.
LineColumn PositionOf(std::string_view text, std::size_t byte) {
  const std::size_t index = std::min(byte == 0 ? 0 : byte - 1, text.size());
  LineColumn where;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < index; ++i) {
    if (text[i] == '\n') {
      ++where.line;
      line_start = i + 1;
    }
  }
  where.column = index - line_start + 1;
  return where;
}

std::string LineColumnText(LineColumn where) {
  return "line " + std::to_string(where.line) + ", column " + std::to_string(where.column);
}

/// nlohmann's message without its "[json.exception...]" tag and position prefix.
std::string Reason(std::string message) {
  if (!message.empty() && message.front() == '[') {
    const std::size_t close = message.find("] ");
    if (close != std::string::npos) message.erase(0, close + 2);
  }
  if (message.rfind("parse error", 0) == 0) {
    const std::size_t colon = message.find(": ");
    if (colon != std::string::npos) message.erase(0, colon + 2);
  }
  constexpr std::string_view kValue = "syntax error while parsing value - ";
  if (message.rfind(kValue, 0) == 0) message.erase(0, kValue.size());
  constexpr std::string_view kTrailing = "; expected end of input";
  if (message.size() >= kTrailing.size() &&
      message.compare(message.size() - kTrailing.size(), kTrailing.size(), kTrailing) == 0) {
    return "unexpected text after the end of the JSON value";
  }
  // The quoted input may hold any bytes; keep the message printable ASCII.
  std::string printable;
  for (const char c : message) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      printable += c;
    } else {
      constexpr char kHex[] = "0123456789ABCDEF";
      printable += "<0x";
      printable += kHex[byte >> 4];
      printable += kHex[byte & 0xF];
      printable += '>';
    }
  }
  return printable;
}

/// Tracks where the parser is, to name the first key repeated within one object.
class DuplicateKeyFinder {
 public:
  bool OnEvent(Json::parse_event_t event, const Json& parsed) {
    using Event = Json::parse_event_t;
    switch (event) {
      case Event::object_start: frames_.emplace_back().array = false; break;
      case Event::array_start: frames_.emplace_back().array = true; break;
      case Event::object_end:
      case Event::array_end:
        if (!frames_.empty()) frames_.pop_back();
        CountElement();
        break;
      case Event::key:
        if (!frames_.empty()) {
          Frame& top = frames_.back();
          top.key = parsed.get<std::string>();
          if (!top.keys.insert(top.key).second && duplicate_.empty()) duplicate_ = Path();
        }
        break;
      case Event::value: CountElement(); break;
    }
    return true;
  }

  /// The path of the first repeated key, or empty if none.
  [[nodiscard]] const std::string& duplicate() const { return duplicate_; }

 private:
  struct Frame {
    bool array = false;
    std::size_t index = 0;
    std::string key;
    std::set<std::string> keys;
  };

  void CountElement() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }

  [[nodiscard]] std::string Path() const {
    std::string path;
    for (const Frame& frame : frames_) {
      if (frame.array) {
        path += "[" + std::to_string(frame.index) + "]";
      } else {
        path += (path.empty() ? "" : ".") + KeyText(frame.key);
      }
    }
    return path;
  }

  std::vector<Frame> frames_;
  std::string duplicate_;
};

Json ParseJson(std::string_view text, std::string_view name) {
  text = detail::StripByteOrderMark(text);
  if (detail::IsBlank(text)) Fail(name, "", "file is empty");
  DuplicateKeyFinder finder;
  Json root;
  try {
    root = Json::parse(
        text.begin(), text.end(),
        [&finder](int /*depth*/, Json::parse_event_t event, Json& parsed) {
          return finder.OnEvent(event, parsed);
        },
        /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const Json::parse_error& e) {
    Fail(name, LineColumnText(PositionOf(text, e.byte)), "invalid JSON: " + Reason(e.what()));
  } catch (const Json::exception& e) {
    // Number overflow carries no position; find the number it quotes.
    std::string reason = Reason(e.what());
    std::string location;
    const std::size_t open = reason.find('\'');
    const std::size_t close = reason.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      const std::size_t found = text.find(reason.substr(open + 1, close - open - 1));
      if (found != std::string_view::npos) location = LineColumnText(PositionOf(text, found + 1));
    }
    Fail(name, location, "invalid JSON: " + reason);
  }
  if (!finder.duplicate().empty()) {
    Fail(name, finder.duplicate(), "key appears more than once in the same object");
  }
  return root;
}

// ---- Typed access ------------------------------------------------------------------------------

const Json& RequireKey(const Json& object, std::string_view key, std::string_view name,
                       std::string_view hint = {}) {
  const auto it = object.find(key);
  if (it == object.end()) {
    std::string problem = "missing required key \"" + std::string(key) + "\"";
    if (!hint.empty()) problem += " (" + std::string(hint) + ")";
    Fail(name, "", problem);
  }
  return *it;
}

/// "what " or nothing, to start a message about a value the path already names.
std::string Subject(std::string_view what) { return what.empty() ? std::string() : std::string(what) + " "; }

const Json& RequireArray(const Json& value, std::string_view name, const std::string& path) {
  if (!value.is_array()) Fail(name, path, "must be an array, found " + Describe(value));
  return value;
}

/// An integer: a JSON integer, or a number with an integral value such as 3.0 or 1e12.
std::int64_t GetInteger(const Json& value, std::string_view name, const std::string& path,
                        std::string_view what) {
  constexpr double kLimit = 9.2e18;
  if (value.is_number_unsigned()) {
    const auto n = value.get<std::uint64_t>();
    if (n > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      Fail(name, path, Subject(what) + value.dump() + " is too large");
    }
    return static_cast<std::int64_t>(n);
  }
  if (value.is_number_integer()) return value.get<std::int64_t>();
  if (value.is_number_float()) {
    const double d = value.get<double>();
    if (std::isfinite(d) && std::floor(d) == d && std::fabs(d) < kLimit) {
      return static_cast<std::int64_t>(d);
    }
    if (std::isfinite(d) && std::floor(d) == d) {
      Fail(name, path, Subject(what) + value.dump() + " is too large");
    }
  }
  Fail(name, path, Subject(what) + "must be an integer, found " + Describe(value));
}

double GetNumber(const Json& value, std::string_view name, const std::string& path,
                 std::string_view what) {
  if (!value.is_number()) {
    Fail(name, path, Subject(what) + "must be a number, found " + Describe(value));
  }
  const double d = value.get<double>();
  if (!std::isfinite(d)) Fail(name, path, Subject(what) + FormatNumber(d) + " is not finite");
  return d;
}

double GetProbability(const Json& value, std::string_view name, const std::string& path) {
  const double p = GetNumber(value, name, path, "probability");
  if (!(p >= 0.0 && p <= 1.0)) Fail(name, path, "probability " + FormatNumber(p) + " is not in [0, 1]");
  return p;
}

/// "there are 6 states (0 to 5)", "there is 1 state (0)" or "there are no features".
std::string Count(std::int64_t n, std::string_view plural) {
  if (n == 0) return "there are no " + std::string(plural);
  if (n == 1) return "there is 1 " + std::string(plural.substr(0, plural.size() - 1)) + " (0)";
  return "there are " + std::to_string(n) + " " + std::string(plural) + " (0 to " + std::to_string(n - 1) + ")";
}

std::int32_t GetIndex(const Json& value, std::string_view name, const std::string& path,
                      std::string_view what, std::int64_t count, std::string_view plural) {
  const std::int64_t i = GetInteger(value, name, path, what);
  if (i < 0 || i >= count) {
    Fail(name, path, std::string(what) + " " + std::to_string(i) + " is out of range; " + Count(count, plural));
  }
  return static_cast<std::int32_t>(i);
}

std::string SumProblem(std::string_view subject, double sum) {
  return std::string(subject) + " sum to " + FormatNumber(sum) + ", not 1 (tolerance 1e-6)";
}

bool SumsToOne(double sum) { return std::fabs(sum - 1.0) <= kRowSumTolerance; }

// ---- MDP -----------------------------------------------------------------------------------------

constexpr std::string_view kMdpFormat = "irl-mdp/1";
constexpr std::array<std::string_view, 10> kMdpKeys = {"format",      "states",      "actions",
                                                       "discount",    "features",    "transitions",
                                                       "feature_map", "initial",     "terminal",
                                                       "positions"};

struct TransitionRow {
  std::int32_t state;
  std::int32_t action;
  std::int32_t next;
  double probability;
};

struct FeatureRow {
  std::int32_t state;
  std::int32_t action;
  std::int32_t feature;
  double value;
};

std::int64_t GetSize(const Json& root, std::string_view key, std::string_view name, std::int64_t minimum) {
  const std::string path(key);
  const std::int64_t n = GetInteger(RequireKey(root, key, name), name, path, "");
  if (n < minimum) {
    Fail(name, path, "must be at least " + std::to_string(minimum) + ", found " + std::to_string(n));
  }
  return n;
}

std::unique_ptr<HostMdp> ParseMdpOrThrow(std::string_view text, std::string_view name) {
  const Json root = ParseJson(text, name);
  if (!root.is_object()) Fail(name, "", "an MDP file must hold a JSON object, found " + Describe(root));
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (std::find(kMdpKeys.begin(), kMdpKeys.end(), it.key()) == kMdpKeys.end()) {
      Fail(name, KeyText(it.key()),
           "unknown key (an irl-mdp/1 file has format, states, actions, discount, features, "
           "transitions, feature_map, initial, terminal and positions)");
    }
  }

  const Json& format = RequireKey(root, "format", name, "expected \"irl-mdp/1\"");
  if (!format.is_string() || format.get<std::string>() != kMdpFormat) {
    Fail(name, "format", "expected \"irl-mdp/1\", found " + Describe(format));
  }

  const std::int64_t states = GetSize(root, "states", name, 1);
  const auto max_rows = static_cast<std::int64_t>(kMaxMdpRows);
  if (states > max_rows) {
    Fail(name, "states", std::to_string(states) + " is too large; at most " +
                             std::to_string(kMaxMdpRows) + " states x actions are supported");
  }
  const std::int64_t actions = GetSize(root, "actions", name, 1);
  if (actions > max_rows || states * actions > max_rows) {
    Fail(name, "actions", std::to_string(states) + " states x " + std::to_string(actions) +
                              " actions is too large; at most " + std::to_string(kMaxMdpRows) +
                              " states x actions are supported");
  }
  const std::int64_t rows = states * actions;
  const std::int64_t features = GetSize(root, "features", name, 0);
  const auto max_entries = static_cast<std::int64_t>(kMaxMdpEntries);
  if (features > max_entries || rows * features > max_entries) {
    Fail(name, "features", std::to_string(rows) + " states x actions x " + std::to_string(features) +
                               " features is too large; at most " + std::to_string(kMaxMdpEntries) +
                               " feature entries are supported");
  }
  const double discount = GetNumber(RequireKey(root, "discount", name), name, "discount", "");
  if (!(discount >= 0.0 && discount <= 1.0)) {
    Fail(name, "discount", "discount " + FormatNumber(discount) + " is not in [0, 1]");
  }

  // Terminal states: distinct indices; such a state has no transition rows.
  std::vector<std::int32_t> terminal;
  std::vector<std::size_t> terminal_entry(static_cast<std::size_t>(states), SIZE_MAX);
  const auto terminal_it = root.find("terminal");
  if (terminal_it != root.end()) {
    const Json& list = RequireArray(*terminal_it, name, "terminal");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = At("terminal", i);
      const std::int32_t s = GetIndex(list[i], name, path, "state", states, "states");
      std::size_t& entry = terminal_entry[static_cast<std::size_t>(s)];
      if (entry != SIZE_MAX) {
        Fail(name, path, "state " + std::to_string(s) + " is already listed at " + At("terminal", entry));
      }
      entry = i;
      terminal.push_back(s);
    }
  }

  // Transitions: each row checked on its own, then the rows of each (state, action) together.
  const Json& transitions = RequireArray(RequireKey(root, "transitions", name), name, "transitions");
  std::vector<TransitionRow> table;
  table.reserve(transitions.size());
  for (std::size_t i = 0; i < transitions.size(); ++i) {
    const std::string path = At("transitions", i);
    const Json& row = transitions[i];
    if (!row.is_array() || row.size() != 4) {
      Fail(name, path, "must be [state, action, next_state, probability], found " + Describe(row));
    }
    table.push_back(TransitionRow{GetIndex(row[0], name, At(path, 0), "state", states, "states"),
                                  GetIndex(row[1], name, At(path, 1), "action", actions, "actions"),
                                  GetIndex(row[2], name, At(path, 2), "next state", states, "states"),
                                  GetProbability(row[3], name, At(path, 3))});
  }
  for (const std::int32_t s : terminal) {
    std::string rows_of_s;
    int listed = 0;
    for (std::size_t i = 0; i < table.size(); ++i) {
      if (table[i].state != s) continue;
      if (listed < 5) rows_of_s += (listed > 0 ? ", " : "") + At("transitions", i);
      ++listed;
    }
    if (listed > 0) {
      Fail(name, At("terminal", terminal_entry[static_cast<std::size_t>(s)]),
           "state " + std::to_string(s) + " is terminal, so no transition follows it, but " +
               std::to_string(listed) + (listed == 1 ? " row starts" : " rows start") + " with it: " + rows_of_s +
               (listed > 5 ? ", ..." : ""));
    }
  }
  std::vector<std::size_t> order(table.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto row_of = [actions](const TransitionRow& r) {
    return static_cast<std::int64_t>(r.state) * actions + r.action;
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return row_of(table[x]) < row_of(table[y]);
  });
  std::int64_t successors = terminal.empty() ? 0 : 1;  // a terminal state's rows hold one exit slot
  std::vector<bool> applicable(static_cast<std::size_t>(states), false);
  for (const std::int32_t s : terminal) applicable[static_cast<std::size_t>(s)] = true;
  std::vector<std::int32_t> nexts;
  for (std::size_t begin = 0; begin < order.size();) {
    const TransitionRow& first = table[order[begin]];
    std::size_t end = begin;
    double sum = 0.0;
    nexts.clear();
    while (end < order.size() && row_of(table[order[end]]) == row_of(first)) {
      sum += table[order[end]].probability;
      nexts.push_back(table[order[end]].next);
      ++end;
    }
    std::sort(nexts.begin(), nexts.end());
    const auto distinct = static_cast<std::int64_t>(std::unique(nexts.begin(), nexts.end()) - nexts.begin());
    const std::string where = At("transitions", order[begin]);
    const std::string subject =
        "state " + std::to_string(first.state) + ", action " + std::to_string(first.action);
    if (!SumsToOne(sum)) Fail(name, where, SumProblem("the probabilities of " + subject, sum));
    if (distinct > 255) {
      Fail(name, where, subject + " has " + std::to_string(distinct) +
                            " distinct next states; at most 255 are supported");
    }
    successors = std::max(successors, distinct);
    applicable[static_cast<std::size_t>(first.state)] = true;
    begin = end;
  }
  for (std::int64_t s = 0; s < states; ++s) {
    if (!applicable[static_cast<std::size_t>(s)]) {
      Fail(name, "transitions", "state " + std::to_string(s) +
                                    " has no applicable action (no row starts with it; an absorbing "
                                    "state needs a row to itself, and a state that ends the episode "
                                    "is listed in terminal)");
    }
  }
  if (rows * successors > max_entries) {
    Fail(name, "transitions", std::to_string(rows) + " states x actions x " + std::to_string(successors) +
                                  " successors is too large; at most " + std::to_string(kMaxMdpEntries) +
                                  " successor slots are supported");
  }

  const Json& feature_map = RequireArray(RequireKey(root, "feature_map", name), name, "feature_map");
  std::vector<FeatureRow> feature_rows;
  feature_rows.reserve(feature_map.size());
  std::unordered_map<std::int64_t, std::size_t> feature_seen;
  for (std::size_t i = 0; i < feature_map.size(); ++i) {
    const std::string path = At("feature_map", i);
    const Json& row = feature_map[i];
    if (!row.is_array() || row.size() != 4) {
      Fail(name, path, "must be [state, action, feature, value], found " + Describe(row));
    }
    const FeatureRow f{GetIndex(row[0], name, At(path, 0), "state", states, "states"),
                       GetIndex(row[1], name, At(path, 1), "action", actions, "actions"),
                       GetIndex(row[2], name, At(path, 2), "feature", features, "features"),
                       GetNumber(row[3], name, At(path, 3), "feature value")};
    const std::int64_t key = (static_cast<std::int64_t>(f.state) * actions + f.action) * features + f.feature;
    const auto [it, fresh] = feature_seen.emplace(key, i);
    if (!fresh) {
      Fail(name, path, "state " + std::to_string(f.state) + ", action " + std::to_string(f.action) +
                           ", feature " + std::to_string(f.feature) + " is already set by " +
                           At("feature_map", it->second));
    }
    feature_rows.push_back(f);
  }

  std::vector<double> initial;
  const auto initial_it = root.find("initial");
  if (initial_it != root.end()) {
    const Json& values = RequireArray(*initial_it, name, "initial");
    if (static_cast<std::int64_t>(values.size()) != states) {
      Fail(name, "initial", "has " + Entries(values.size()) + ", but there are " +
                                std::to_string(states) + " states");
    }
    double sum = 0.0;
    for (std::size_t s = 0; s < values.size(); ++s) {
      initial.push_back(GetProbability(values[s], name, At("initial", s)));
      sum += initial.back();
    }
    if (!SumsToOne(sum)) Fail(name, "initial", SumProblem("the initial probabilities", sum));
  }

  const MdpSizes sizes{static_cast<std::int32_t>(states), static_cast<std::int32_t>(actions),
                       static_cast<std::int32_t>(successors), static_cast<std::int32_t>(features)};
  auto mdp = std::make_unique<HostMdp>(sizes, discount);
  if (mdp->reset_status() != Status::kOk) {
    Fail(name, "", std::string("cannot hold this MDP: ") + StatusMessage(mdp->reset_status()));
  }
  for (std::size_t i = 0; i < table.size(); ++i) {
    const TransitionRow& r = table[i];
    const Status status = mdp->AddTransition(r.state, r.action, r.next, r.probability);
    if (status != Status::kOk) Fail(name, At("transitions", i), StatusMessage(status));
  }
  for (std::size_t i = 0; i < terminal.size(); ++i) {
    const Status status = mdp->SetTerminal(terminal[i]);
    if (status != Status::kOk) Fail(name, At("terminal", i), StatusMessage(status));
  }
  for (std::size_t i = 0; i < feature_rows.size(); ++i) {
    const FeatureRow& f = feature_rows[i];
    const Status status = mdp->SetFeature(f.state, f.action, f.feature, f.value);
    if (status != Status::kOk) Fail(name, At("feature_map", i), StatusMessage(status));
  }
  if (!initial.empty()) {
    const Status status = mdp->SetInitial(initial);
    if (status != Status::kOk) Fail(name, "initial", StatusMessage(status));
  }
  if (const auto it = root.find("positions"); it != root.end()) {
    const Json& list = RequireArray(*it, name, "positions");
    if (list.size() != static_cast<std::size_t>(states)) {
      Fail(name, "positions", "has " + Entries(list.size()) + ", but the MDP has " + std::to_string(states) +
                                  " states (one [x, y] each)");
    }
    mdp->positions.reserve(2 * list.size());
    for (std::size_t s = 0; s < list.size(); ++s) {
      const std::string path = At("positions", s);
      const Json& xy = list[s];
      if (!xy.is_array() || xy.size() != 2) Fail(name, path, "must be [x, y], found " + Describe(xy));
      mdp->positions.push_back(GetNumber(xy[0], name, At(path, 0), "x"));
      mdp->positions.push_back(GetNumber(xy[1], name, At(path, 1), "y"));
    }
  }
  MdpDefect defect;
  if (ValidateMdp(mdp->view(), &defect) != Status::kOk) {
    Fail(name, "", DescribeMdpDefect(mdp->view(), defect));
  }
  return mdp;
}

// ---- Writing -------------------------------------------------------------------------------------

std::string Integer(std::int64_t n) { return std::to_string(n); }

std::string NumberList(std::span<const double> values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) text += ", ";
    text += FormatNumber(values[i]);
  }
  return text + "]";
}

/// "[\n    row,\n    row\n  ]" or "[]".
std::string RowBlock(const std::vector<std::string>& rows) {
  if (rows.empty()) return "[]";
  std::string text = "[\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    text += "    " + rows[i] + (i + 1 < rows.size() ? ",\n" : "\n");
  }
  return text + "  ]";
}

std::vector<double> ParseWeightsOrThrow(std::string_view text, std::string_view name) {
  const Json root = ParseJson(text, name);
  if (!root.is_object()) Fail(name, "", "a weights file must hold a JSON object, found " + Describe(root));
  const Json& list = RequireArray(RequireKey(root, "weights", name), name, "weights");
  std::vector<double> weights;
  weights.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    weights.push_back(GetNumber(list[i], name, At("weights", i), "weight"));
  }
  return weights;
}

Policy ParsePolicyOrThrow(std::string_view text, std::string_view name) {
  const Json root = ParseJson(text, name);
  if (!root.is_object()) Fail(name, "", "a policy file must hold a JSON object, found " + Describe(root));
  const Json& list = RequireArray(RequireKey(root, "policy", name), name, "policy");
  if (list.empty()) Fail(name, "policy", "is empty; expected one entry per state");
  Policy policy;
  if (!list[0].is_array()) {
    policy.actions.reserve(list.size());
    for (std::size_t s = 0; s < list.size(); ++s) {
      const std::string path = At("policy", s);
      if (list[s].is_array()) {
        Fail(name, path, "must be an action index like policy[0], found " + Describe(list[s]));
      }
      const std::int64_t a = GetInteger(list[s], name, path, "action");
      if (a < 0) Fail(name, path, "action " + std::to_string(a) + " is negative");
      if (a > std::numeric_limits<std::int32_t>::max()) {
        Fail(name, path, "action " + std::to_string(a) + " is too large");
      }
      policy.actions.push_back(static_cast<std::int32_t>(a));
    }
    return policy;
  }
  const std::size_t width = list[0].size();
  if (width == 0) Fail(name, "policy[0]", "is an empty row; expected one probability per action");
  if (width > kMaxMdpRows || list.size() * width > kMaxMdpRows) {
    Fail(name, "policy", "is too large; at most " + std::to_string(kMaxMdpRows) + " states x actions are supported");
  }
  policy.num_actions = static_cast<std::int32_t>(width);
  policy.probabilities.reserve(list.size() * width);
  for (std::size_t s = 0; s < list.size(); ++s) {
    const std::string path = At("policy", s);
    const Json& row = list[s];
    if (!row.is_array()) Fail(name, path, "must be a row of probabilities like policy[0], found " + Describe(row));
    if (row.size() != width) {
      Fail(name, path, "has " + Entries(row.size()) + ", but policy[0] has " + std::to_string(width));
    }
    double sum = 0.0;
    for (std::size_t a = 0; a < width; ++a) {
      policy.probabilities.push_back(GetProbability(row[a], name, At(path, a)));
      sum += policy.probabilities.back();
    }
    if (!SumsToOne(sum)) Fail(name, path, SumProblem("the probabilities", sum));
  }
  return policy;
}

}  // namespace

std::string DescribeMdpDefect(const MdpView& mdp, const MdpDefect& defect) {
  const MdpSizes& z = mdp.sizes;
  const std::string subject =
      "state " + std::to_string(defect.state) + ", action " + std::to_string(defect.action);
  const bool arrays_fit = mdp.next.size() >= z.slots() && mdp.probability.size() >= z.slots() &&
                          mdp.successor_count.size() >= z.rows() &&
                          mdp.features.size() >= z.feature_entries() &&
                          mdp.initial.size() >= static_cast<std::size_t>(std::max(z.states, 0));
  const bool has_state = defect.state >= 0 && defect.state < z.states && arrays_fit;
  const bool has_row = has_state && defect.action >= 0 && defect.action < z.actions;
  switch (defect.status) {
    case Status::kOk: return "no defect";
    case Status::kInvalidArgument:
      if (z.states <= 0 || z.actions <= 0 || z.successors <= 0 || z.features < 0 || z.successors > 255) {
        return "the sizes (" + Integer(z.states) + " states, " + Integer(z.actions) + " actions, " +
               Integer(z.successors) + " successors, " + Integer(z.features) +
               " features) are not valid: states, actions and successors (at most 255) must be "
               "positive, features not negative";
      }
      return "discount " + FormatNumber(mdp.discount) + " is not in [0, 1]";
    case Status::kCapacityExceeded: return "the model's arrays are smaller than its sizes";
    case Status::kTooManySuccessors:
      return subject + " has " + Integer(defect.index) + " successors, more than its capacity of " +
             Integer(z.successors);
    case Status::kIndexOutOfRange:
      return subject + " leads to state " + Integer(defect.index) + ", which is out of range; " +
             Count(z.states, "states");
    case Status::kBadProbability:
      if (defect.action < 0) {
        return "the initial probability of state " + Integer(defect.state) +
               (has_state ? " is " + FormatNumber(mdp.initial[static_cast<std::size_t>(defect.state)]) : "") +
               ", not in [0, 1]";
      }
      return subject + ": successor " + Integer(defect.index) + " has probability " +
             (has_row ? FormatNumber(mdp.Probability(defect.state, defect.action, defect.index)) : "?") +
             ", not in [0, 1]";
    case Status::kRowNotNormalised: {
      double sum = 0.0;
      if (defect.state < 0) {
        if (arrays_fit) {
          for (std::int32_t s = 0; s < z.states; ++s) sum += mdp.initial[static_cast<std::size_t>(s)];
        }
        return SumProblem("the initial probabilities", sum);
      }
      if (has_row) {
        for (int k = 0; k < mdp.SuccessorCount(defect.state, defect.action); ++k) {
          sum += mdp.Probability(defect.state, defect.action, k);
        }
      }
      return SumProblem("the probabilities of " + subject, sum);
    }
    case Status::kNoApplicableAction: return "state " + Integer(defect.state) + " has no applicable action";
    case Status::kNumericalFailure:
      return subject + ": feature " + Integer(defect.index) + " is " +
             (has_row && defect.index >= 0 && defect.index < z.features
                  ? FormatNumber(mdp.Feature(defect.state, defect.action, defect.index))
                  : std::string("?")) +
             ", not a finite number";
    default: return StatusMessage(defect.status);
  }
}

Result<std::unique_ptr<HostMdp>> ParseMdp(std::string_view text, std::string_view name) {
  return detail::Guard<std::unique_ptr<HostMdp>>(name, [&] { return ParseMdpOrThrow(text, name); });
}

Result<std::unique_ptr<HostMdp>> ReadMdpFile(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text) return text.error();
  return ParseMdp(*text, path);
}

std::string FormatMdp(const MdpView& mdp, std::span<const double> positions) {
  const MdpSizes& z = mdp.sizes;
  std::vector<std::string> transitions;
  std::vector<std::string> features;
  std::string terminal;
  for (std::int32_t s = 0; s < z.states; ++s) {
    const bool ends = mdp.IsTerminal(s);
    if (ends) terminal += (terminal.empty() ? "" : ", ") + Integer(s);
    for (std::int32_t a = 0; a < z.actions; ++a) {
      const std::string prefix = "[" + Integer(s) + ", " + Integer(a) + ", ";
      for (int k = 0; k < (ends ? 0 : mdp.SuccessorCount(s, a)); ++k) {
        transitions.push_back(prefix + Integer(mdp.Next(s, a, k)) + ", " +
                              FormatNumber(mdp.Probability(s, a, k)) + "]");
      }
      for (std::int32_t f = 0; f < z.features; ++f) {
        const double value = mdp.Feature(s, a, f);
        if (value != 0.0) features.push_back(prefix + Integer(f) + ", " + FormatNumber(value) + "]");
      }
    }
  }
  std::string text = "{\n";
  text += "  \"format\": \"irl-mdp/1\",\n";
  text += "  \"states\": " + Integer(z.states) + ",\n";
  text += "  \"actions\": " + Integer(z.actions) + ",\n";
  text += "  \"discount\": " + FormatNumber(mdp.discount) + ",\n";
  text += "  \"features\": " + Integer(z.features) + ",\n";
  text += "  \"transitions\": " + RowBlock(transitions) + ",\n";
  text += "  \"feature_map\": " + RowBlock(features) + ",\n";
  text += "  \"initial\": " + NumberList(mdp.initial);
  if (!terminal.empty()) text += ",\n  \"terminal\": [" + terminal + "]";
  if (positions.size() == 2 * static_cast<std::size_t>(z.states) && z.states > 0) {  // else none
    text += ",\n  \"positions\": [";
    for (std::size_t s = 0; 2 * s + 1 < positions.size(); ++s) {
      text += (s ? ", [" : "[") + FormatNumber(positions[2 * s]) + ", " + FormatNumber(positions[2 * s + 1]) + "]";
    }
    text += "]";
  }
  text += "\n}\n";
  return text;
}

Result<void> WriteMdpFile(const std::string& path, const MdpView& mdp, std::span<const double> positions) {
  return detail::Guard<void>(path, [&] {
    MdpDefect defect;
    if (ValidateMdp(mdp, &defect) != Status::kOk) Fail(path, "", "not written: " + DescribeMdpDefect(mdp, defect));
    if (!positions.empty() && positions.size() != 2 * static_cast<std::size_t>(mdp.num_states())) {
      Fail(path, "positions", "not written: " + std::to_string(positions.size()) + " numbers for " +
                                  std::to_string(mdp.num_states()) + " states (two each)");
    }
    const Result<void> written = WriteTextFile(path, FormatMdp(mdp, positions));
    if (!written) throw detail::InputError(written.error());
  });
}

Result<std::vector<double>> ParseWeights(std::string_view text, std::string_view name) {
  return detail::Guard<std::vector<double>>(name, [&] { return ParseWeightsOrThrow(text, name); });
}

Result<std::vector<double>> ReadWeightsFile(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text) return text.error();
  return ParseWeights(*text, path);
}

Result<void> CheckWeightsMatch(std::span<const double> weights, std::string_view name,
                               const MdpView& mdp, std::string_view mdp_name) {
  return detail::Guard<void>(name, [&] {
    if (weights.size() == static_cast<std::size_t>(mdp.num_features())) return;
    Fail(name, "weights", "has " + Entries(weights.size()) + ", but " + std::string(mdp_name) + " has " +
                              std::to_string(mdp.num_features()) + " features");
  });
}

std::string FormatWeights(std::span<const double> weights) {
  return "{\"weights\": " + NumberList(weights) + "}\n";
}

Result<void> WriteWeightsFile(const std::string& path, std::span<const double> weights) {
  return detail::Guard<void>(path, [&] {
    for (std::size_t i = 0; i < weights.size(); ++i) {
      if (!std::isfinite(weights[i])) {
        Fail(path, At("weights", i), "not written: weight " + FormatNumber(weights[i]) + " is not finite");
      }
    }
    const Result<void> written = WriteTextFile(path, FormatWeights(weights));
    if (!written) throw detail::InputError(written.error());
  });
}

Result<Policy> ParsePolicy(std::string_view text, std::string_view name) {
  return detail::Guard<Policy>(name, [&] { return ParsePolicyOrThrow(text, name); });
}

Result<Policy> ReadPolicyFile(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text) return text.error();
  return ParsePolicy(*text, path);
}

namespace {

Result<void> CheckPolicyMatchesOrError(const Policy& policy, std::string_view name, const MdpView& mdp,
                                       std::string_view mdp_name) {
  const std::string file(name);
  const std::string model(mdp_name);
  if (policy.num_states() != mdp.num_states()) {
    return Error{file, "policy",
                 "has " + Entries(static_cast<std::size_t>(policy.num_states())) + ", but " + model + " has " +
                     std::to_string(mdp.num_states()) + " states"};
  }
  if (!policy.stochastic()) {
    for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
      const std::int32_t a = policy.actions[static_cast<std::size_t>(s)];
      const std::string path = At("policy", static_cast<std::size_t>(s));
      if (a < 0 || a >= mdp.num_actions()) {
        return Error{file, path, "action " + std::to_string(a) + " is out of range; " + model + " has " +
                                     std::to_string(mdp.num_actions()) + " actions"};
      }
      if (!mdp.IsApplicable(s, a)) {
        return Error{file, path, "action " + std::to_string(a) + " is not applicable in state " +
                                     std::to_string(s) + " of " + model};
      }
    }
    return {};
  }
  if (policy.num_actions != mdp.num_actions()) {
    return Error{file, "policy[0]",
                 "has " + Entries(static_cast<std::size_t>(policy.num_actions)) + ", but " + model + " has " +
                     std::to_string(mdp.num_actions()) + " actions"};
  }
  for (std::int32_t s = 0; s < mdp.num_states(); ++s) {
    for (std::int32_t a = 0; a < mdp.num_actions(); ++a) {
      const double p = policy.probabilities[mdp.Row(s, a)];
      if (p > 0.0 && !mdp.IsApplicable(s, a)) {
        return Error{file, At(At("policy", static_cast<std::size_t>(s)), static_cast<std::size_t>(a)),
                     "probability " + FormatNumber(p) + " on action " + std::to_string(a) +
                         ", which is not applicable in state " + std::to_string(s) + " of " + model};
      }
    }
  }
  return {};
}

}  // namespace

Result<void> CheckPolicyMatches(const Policy& policy, std::string_view name, const MdpView& mdp,
                                std::string_view mdp_name) {
  return detail::Guard<void>(name, [&] {
    const Result<void> checked = CheckPolicyMatchesOrError(policy, name, mdp, mdp_name);
    if (!checked) throw detail::InputError(checked.error());
  });
}

std::string FormatPolicy(const Policy& policy, std::span<const double> values) {
  std::string text = "{\n  \"policy\": ";
  if (policy.stochastic()) {
    std::vector<std::string> rows;
    const auto width = static_cast<std::size_t>(policy.num_actions);
    for (std::size_t s = 0; s < static_cast<std::size_t>(policy.num_states()); ++s) {
      rows.push_back(NumberList(std::span<const double>(policy.probabilities).subspan(s * width, width)));
    }
    text += RowBlock(rows);
  } else {
    text += "[";
    for (std::size_t s = 0; s < policy.actions.size(); ++s) {
      text += (s > 0 ? ", " : "") + Integer(policy.actions[s]);
    }
    text += "]";
  }
  if (!values.empty()) text += ",\n  \"values\": " + NumberList(values);
  return text + "\n}\n";
}

namespace detail {

Json ParseJsonText(std::string_view text, std::string_view name) { return ParseJson(text, name); }

std::string DescribeJson(const Json& value) { return Describe(value); }

std::string JsonKeyText(std::string_view key) { return KeyText(key); }

std::int64_t JsonInteger(const Json& value, std::string_view name, const std::string& path,
                         std::string_view what) {
  return GetInteger(value, name, path, what);
}

double JsonNumber(const Json& value, std::string_view name, const std::string& path, std::string_view what) {
  return GetNumber(value, name, path, what);
}

std::int32_t JsonIndex(const Json& value, std::string_view name, const std::string& path, std::string_view what,
                       std::int64_t count, std::string_view plural) {
  return GetIndex(value, name, path, what, count, plural);
}

}  // namespace detail

}  // namespace irl::host
