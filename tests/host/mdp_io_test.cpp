// MDP JSON: round trips, what a good file reads as, and one specific message per malformed file.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "irl/host/example.hpp"
#include "irl/host/io.hpp"
#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"

namespace irl::host {
namespace {

using testing::ExpectError;
using testing::ExpectSameMdp;

// Three states, two actions; action 1 is not applicable in states 1 and 2.
const std::string kGood =
    "{\"format\": \"irl-mdp/1\", \"states\": 3, \"actions\": 2, \"discount\": 0.9, \"features\": 2,\n"
    " \"transitions\": [[0, 0, 1, 1.0], [0, 1, 0, 0.5], [0, 1, 2, 0.5], [1, 0, 2, 1.0], [2, 0, 2, 1.0]],\n"
    " \"feature_map\": [[0, 0, 0, 1.0], [2, 0, 1, -2.5]],\n"
    " \"initial\": [1.0, 0, 0]}\n";

/// kGood with the first occurrence of `from` replaced by `to`.
std::string Edit(const std::string& from, const std::string& to) {
  std::string text = kGood;
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "the test's base file has no \"" << from << "\"";
    return text;
  }
  return text.replace(at, from.size(), to);
}

TEST(MdpReader, ReadsEveryPartOfAGoodFile) {
  const auto result = ParseMdp(kGood, "mdp.json");
  ASSERT_TRUE(result.ok()) << result.error().Message();
  const MdpView mdp = (*result)->view();
  EXPECT_EQ(mdp.num_states(), 3);
  EXPECT_EQ(mdp.num_actions(), 2);
  EXPECT_EQ(mdp.num_features(), 2);
  EXPECT_EQ(mdp.max_successors(), 2);  // the largest row count: state 0, action 1
  EXPECT_EQ(mdp.discount, 0.9);
  EXPECT_EQ(mdp.Transition(0, 0, 1), 1.0);
  EXPECT_EQ(mdp.Transition(0, 1, 0), 0.5);
  EXPECT_EQ(mdp.Transition(0, 1, 2), 0.5);
  EXPECT_TRUE(mdp.IsApplicable(1, 0));
  EXPECT_FALSE(mdp.IsApplicable(1, 1));
  EXPECT_FALSE(mdp.IsApplicable(2, 1));
  EXPECT_EQ(mdp.Feature(0, 0, 0), 1.0);
  EXPECT_EQ(mdp.Feature(2, 0, 1), -2.5);
  EXPECT_EQ(mdp.Feature(0, 1, 0), 0.0);
  EXPECT_EQ(mdp.initial[0], 1.0);
  EXPECT_EQ(mdp.initial[1], 0.0);
}

TEST(MdpReader, DefaultsToAUniformInitialDistribution) {
  const auto result = ParseMdp(Edit(",\n \"initial\": [1.0, 0, 0]", ""), "mdp.json");
  ASSERT_TRUE(result.ok()) << result.error().Message();
  for (const double p : (*result)->view().initial) EXPECT_DOUBLE_EQ(p, 1.0 / 3.0);
}

TEST(MdpReader, AddsUpRowsThatRepeatANextState) {
  const auto result = ParseMdp(Edit("[0, 0, 1, 1.0]", "[0, 0, 1, 0.25], [0, 0, 1, 0.75]"), "mdp.json");
  ASSERT_TRUE(result.ok()) << result.error().Message();
  const MdpView mdp = (*result)->view();
  EXPECT_EQ(mdp.SuccessorCount(0, 0), 1);
  EXPECT_EQ(mdp.Transition(0, 0, 1), 1.0);
  EXPECT_EQ(mdp.max_successors(), 2);
}

TEST(MdpReader, AcceptsCrlfLineEndingsAndAByteOrderMark) {
  std::string text = "\xEF\xBB\xBF";
  for (const char c : kGood) {
    if (c == '\n') text += '\r';
    text += c;
  }
  const auto result = ParseMdp(text, "mdp.json");
  ASSERT_TRUE(result.ok()) << result.error().Message();
  EXPECT_EQ((*result)->view().Feature(2, 0, 1), -2.5);
}

TEST(MdpReader, AcceptsIntegralNumbersWrittenWithAFraction) {
  const auto result = ParseMdp(Edit("\"states\": 3", "\"states\": 3.0"), "mdp.json");
  ASSERT_TRUE(result.ok()) << result.error().Message();
  EXPECT_EQ((*result)->view().num_states(), 3);
}

TEST(MdpReader, AcceptsADiscountOfOne) {
  const auto result = ParseMdp(Edit("\"discount\": 0.9", "\"discount\": 1"), "mdp.json");
  ASSERT_TRUE(result.ok()) << result.error().Message();
  EXPECT_EQ((*result)->view().discount, 1.0);
}

/// kGood with state 2 ending the episode (its self-loop removed) and `list` as "terminal".
std::string WithTerminal(const std::string& list) {
  std::string text = Edit(", [2, 0, 2, 1.0]]", "]");
  const std::size_t end = text.rfind('}');
  return text.replace(end, 1, ", \"terminal\": " + list + "}");
}

TEST(MdpReader, ReadsTerminalStates) {
  const auto result = ParseMdp(WithTerminal("[2]"), "mdp.json");
  ASSERT_TRUE(result.ok()) << result.error().Message();
  const MdpView mdp = (*result)->view();
  EXPECT_TRUE(mdp.IsTerminal(2));
  EXPECT_FALSE(mdp.IsTerminal(0));
  EXPECT_FALSE(mdp.IsTerminal(1));
  EXPECT_TRUE(mdp.IsApplicable(2, 1));  // every action is applicable in a terminal state
  EXPECT_FALSE(mdp.IsApplicable(1, 1));
  EXPECT_EQ(mdp.Transition(2, 0, 2), 0.0);
  EXPECT_EQ(mdp.Feature(2, 0, 1), -2.5);
  EXPECT_EQ(mdp.max_successors(), 2);
}

TEST(MdpRoundTrip, KeepsTerminalStates) {
  const auto first = ParseMdp(WithTerminal("[2]"), "mdp.json");
  ASSERT_TRUE(first.ok()) << first.error().Message();
  const std::string text = FormatMdp((*first)->view());
  EXPECT_NE(text.find("\"terminal\": [2]"), std::string::npos) << text;
  EXPECT_EQ(text.find("[2, 0, 2, 0]"), std::string::npos) << text;  // no exit rows written
  const auto second = ParseMdp(text, "again.json");
  ASSERT_TRUE(second.ok()) << second.error().Message();
  ExpectSameMdp((*first)->view(), (*second)->view());
  EXPECT_TRUE((*second)->view().IsTerminal(2));
}

TEST(MdpReader, NamesTheRowsOfATerminalStateThatHasTransitions) {
  ExpectError(ParseMdp(WithTerminal("[0]"), "mdp.json"),
              "mdp.json: terminal[0]: state 0 is terminal, so no transition follows it, but 3 rows start with "
              "it: transitions[0], transitions[1], transitions[2]");
  ExpectError(ParseMdp(WithTerminal("[2, 3]"), "mdp.json"),
              "mdp.json: terminal[1]: state 3 is out of range; there are 3 states (0 to 2)");
  ExpectError(ParseMdp(WithTerminal("[2, 2]"), "mdp.json"),
              "mdp.json: terminal[1]: state 2 is already listed at terminal[0]");
  ExpectError(ParseMdp(WithTerminal("2"), "mdp.json"), "mdp.json: terminal: must be an array, found 2");
}

/// The 3-state test MDP with `"positions": list` added.
std::string WithPositions(const std::string& list) {
  std::string text = kGood;
  const std::size_t end = text.rfind('}');
  return text.replace(end, 1, ", \"positions\": " + list + "}");
}

TEST(MdpReader, ReadsPositionsAndTheWriterKeepsThem) {
  const auto result = ParseMdp(WithPositions("[[0, 0], [1.5, 0], [3, -2]]"), "mdp.json");
  ASSERT_TRUE(result.ok()) << result.error().Message();
  EXPECT_EQ((*result)->positions, (std::vector<double>{0.0, 0.0, 1.5, 0.0, 3.0, -2.0}));
  const std::string text = FormatMdp((*result)->view(), (*result)->positions);
  EXPECT_NE(text.find("\"positions\": [[0.0, 0.0], [1.5, 0.0], [3.0, -2.0]]"), std::string::npos) << text;
  const auto again = ParseMdp(text, "again.json");
  ASSERT_TRUE(again.ok()) << again.error().Message();
  EXPECT_EQ((*again)->positions, (*result)->positions);
  // Without the key there are none, and the writer writes none.
  const auto plain = ParseMdp(kGood, "plain.json");
  ASSERT_TRUE(plain.ok()) << plain.error().Message();
  EXPECT_TRUE((*plain)->positions.empty());
  EXPECT_EQ(FormatMdp((*plain)->view()).find("positions"), std::string::npos);
}

TEST(MdpReader, NamesWhatIsWrongWithPositions) {
  ExpectError(ParseMdp(WithPositions("[[0, 0], [1, 0]]"), "mdp.json"),
              "mdp.json: positions: has 2 entries, but the MDP has 3 states (one [x, y] each)");
  ExpectError(ParseMdp(WithPositions("[[0, 0], [1, 0], [2]]"), "mdp.json"),
              "mdp.json: positions[2]: must be [x, y], found an array of 1 entry");
  ExpectError(ParseMdp(WithPositions("[[0, 0], [1, 0], [2, \"up\"]]"), "mdp.json"),
              "mdp.json: positions[2][1]: y must be a number, found \"up\"");
}

TEST(MdpRoundTrip, WriteThenReadGivesTheSameRandomMdps) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    RandomMdpOptions options;
    options.states = 12;
    options.actions = 3;
    options.max_successors = 4;
    options.features = 5;
    HostMdp original(options.sizes());
    std::vector<double> weights(5);
    Rng rng(seed);
    ASSERT_EQ(GenerateRandomMdp(options, rng, original, weights), Status::kOk);
    std::vector<double> initial(12);
    for (std::size_t s = 0; s < 12; ++s) initial[s] = static_cast<double>(s + 1) / 78.0;
    ASSERT_EQ(original.SetInitial(initial), Status::kOk);
    const std::string text = FormatMdp(original.view());
    const auto copy = ParseMdp(text, "random.json");
    ASSERT_TRUE(copy.ok()) << copy.error().Message();
    ExpectSameMdp(original.view(), (*copy)->view());
    EXPECT_EQ(FormatMdp((*copy)->view()), text);
  }
}

TEST(MdpRoundTrip, WriteFileThenReadFileGivesTheExample) {
  const auto dir = testing::ScratchDirectory();
  std::vector<double> weights;
  const auto example = MakeExampleGridworld(&weights);
  ASSERT_NE(example, nullptr);
  const std::string path = (dir / "mdp.json").string();
  const auto written = WriteMdpFile(path, example->view());
  ASSERT_TRUE(written.ok()) << written.error().Message();
  const auto read = ReadMdpFile(path);
  ASSERT_TRUE(read.ok()) << read.error().Message();
  ExpectSameMdp(example->view(), (*read)->view());
  EXPECT_EQ((*read)->view().max_successors(), 3);
  EXPECT_TRUE((*read)->positions.empty());  // not passed to WriteMdpFile
  ASSERT_TRUE(WriteMdpFile(path, example->view(), example->positions).ok());
  const auto with_positions = ReadMdpFile(path);
  ASSERT_TRUE(with_positions.ok()) << with_positions.error().Message();
  ASSERT_EQ((*with_positions)->positions.size(), 50u);
  EXPECT_EQ((*with_positions)->positions[2 * 4], 4.0);      // state 4, the goal: column 4
  EXPECT_EQ((*with_positions)->positions[2 * 4 + 1], 0.0);  // of the top row
}

TEST(MdpWriter, RefusesAnInvalidMdp) {
  const auto dir = testing::ScratchDirectory();
  HostMdp mdp(MdpSizes{2, 1, 1, 0}, 0.5);
  ASSERT_EQ(mdp.AddTransition(0, 0, 1, 1.0), Status::kOk);
  const std::string path = (dir / "bad.json").string();
  ExpectError(WriteMdpFile(path, mdp.view()), path + ": not written: state 1 has no applicable action");
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(MdpReader, NamesAMissingFile) {
  const auto dir = testing::ScratchDirectory();
  const std::string path = (dir / "absent.json").string();
  ExpectError(ReadMdpFile(path), path + ": cannot open: no such file");
}

TEST(MdpReader, NamesADirectoryGivenAsAFile) {
  const auto dir = testing::ScratchDirectory();
  ExpectError(ReadMdpFile(dir.string()), dir.string() + ": cannot read: it is a directory, not a file");
}

TEST(MdpReader, NamesAnEmptyFileOnDisk) {
  const auto dir = testing::ScratchDirectory();
  const std::string path = (dir / "empty.json").string();
  ASSERT_TRUE(WriteTextFile(path, "").ok());
  ExpectError(ReadMdpFile(path), path + ": file is empty");
}

TEST(MdpReader, RejectsEveryTruncationOfAGoodFile) {
  // kGood ends with "}\n"; every shorter prefix than "...}" is incomplete JSON.
  for (std::size_t n = 0; n + 1 < kGood.size(); ++n) {
    const auto result = ParseMdp(kGood.substr(0, n), "mdp.json");
    ASSERT_FALSE(result.ok()) << "prefix of " << n << " bytes";
    const std::string message = result.error().Message();
    EXPECT_EQ(message.rfind("mdp.json: ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(MdpReader, AcceptsOnlyValidModelsUnderRandomByteEdits) {
  Rng rng(2024);
  const std::string bytes = "0123456789-.,[]{}\": eE";
  int rejected = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::string text = kGood;
    const auto at = rng.UniformBelow(static_cast<std::uint32_t>(text.size()));
    const auto byte = bytes[rng.UniformBelow(static_cast<std::uint32_t>(bytes.size()))];
    switch (rng.UniformBelow(3)) {
      case 0: text[at] = byte; break;
      case 1: text.erase(at, 1); break;
      default: text.insert(text.begin() + at, byte); break;
    }
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + text);
    const auto result = ParseMdp(text, "mdp.json");
    if (result.ok()) {
      EXPECT_EQ(ValidateMdp((*result)->view()), Status::kOk);
      continue;
    }
    ++rejected;
    const std::string message = result.error().Message();
    EXPECT_EQ(message.rfind("mdp.json: ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_GT(rejected, 1000);  // most single-byte edits break a file this dense
}

// ---- Malformed files: each with its own message --------------------------------------------------

struct MalformedCase {
  std::string name;
  std::string text;
  std::string message;
};

std::ostream& operator<<(std::ostream& os, const MalformedCase& c) { return os << c.name; }

/// 300 states in a ring plus one state-action with 256 distinct successors.
std::string TooManySuccessors() {
  std::string text =
      "{\"format\": \"irl-mdp/1\", \"states\": 300, \"actions\": 1, \"discount\": 0.5, \"features\": 0,"
      " \"feature_map\": [], \"transitions\": [";
  for (int s = 1; s < 300; ++s) {
    const std::string state = std::to_string(s);
    text.append("[").append(state).append(", 0, ").append(state).append(", 1], ");
  }
  for (int k = 0; k < 256; ++k) {
    text.append("[0, 0, ").append(std::to_string(k)).append(", 0.00390625]").append(k < 255 ? ", " : "");
  }
  return text.append("]}");
}

std::vector<MalformedCase> MalformedMdps() {
  return {
      {"EmptyFile", "", "mdp.json: file is empty"},
      {"FileOfOnlyWhitespace", " \n\t\r\n", "mdp.json: file is empty"},
      {"InvalidJsonWithLineAndColumn", "{\n  \"states\": ,\n}",
       "mdp.json: line 2, column 13: invalid JSON: unexpected ','; expected '[', '{', or a literal"},
      {"InvalidJsonAfterCrlfLines", "{\r\n\"states\": 3,\r\n\"actions\": tru\r\n}",
       "mdp.json: line 3, column 15: invalid JSON: invalid literal; last read: '\"actions\": tru<U+000D>'"},
      {"TrailingGarbage", kGood + "x",
       "mdp.json: line 5, column 1: invalid JSON: unexpected text after the end of the JSON value"},
      {"SecondJsonValue", kGood + "{}",
       "mdp.json: line 5, column 1: invalid JSON: unexpected text after the end of the JSON value"},
      {"NaNLiteral", Edit("0.9,", "NaN,"),
       "mdp.json: line 1, column 64: invalid JSON: invalid literal; last read: '\"discount\": N'"},
      {"NumberThatOverflows", Edit("[1, 0, 2, 1.0]", "[1, 0, 2, 1e400]"),
       "mdp.json: line 2, column 76: invalid JSON: number overflow parsing '1e400'"},
      {"UnclosedArrays", std::string(1000, '['),
       "mdp.json: line 1, column 1001: invalid JSON: unexpected end of input; expected '[', '{', or a literal"},
      {"TopLevelArray", "[]", "mdp.json: an MDP file must hold a JSON object, found an empty array"},
      {"WrongFormat", Edit("irl-mdp/1", "irl-mdp/2"), "mdp.json: format: expected \"irl-mdp/1\", found \"irl-mdp/2\""},
      {"FormatThatIsNotAString", Edit("\"irl-mdp/1\"", "1"), "mdp.json: format: expected \"irl-mdp/1\", found 1"},
      {"MissingFormat", Edit("\"format\": \"irl-mdp/1\", ", ""),
       "mdp.json: missing required key \"format\" (expected \"irl-mdp/1\")"},
      {"UnknownKey", Edit("\"initial\"", "\"intial\""),
       "mdp.json: intial: unknown key (an irl-mdp/1 file has format, states, actions, discount, features, "
       "transitions, feature_map, initial, terminal and positions)"},
      {"RepeatedKey", Edit("\"actions\": 2,", "\"actions\": 2, \"actions\": 2,"),
       "mdp.json: actions: key appears more than once in the same object"},
      {"MissingStates", Edit("\"states\": 3, ", ""), "mdp.json: missing required key \"states\""},
      {"StatesGivenAsAString", Edit("\"states\": 3", "\"states\": \"3\""),
       "mdp.json: states: must be an integer, found \"3\""},
      {"StatesThatAreNotAnInteger", Edit("\"states\": 3", "\"states\": 2.5"),
       "mdp.json: states: must be an integer, found 2.5"},
      {"StatesGivenAsABoolean", Edit("\"states\": 3", "\"states\": true"),
       "mdp.json: states: must be an integer, found true"},
      {"ZeroStates", Edit("\"states\": 3", "\"states\": 0"), "mdp.json: states: must be at least 1, found 0"},
      {"AbsurdlyManyStates", Edit("\"states\": 3", "\"states\": 1e12"),
       "mdp.json: states: 1000000000000 is too large; at most 1000000 states x actions are supported"},
      {"StatesBeyondSixtyFourBits", Edit("\"states\": 3", "\"states\": 99999999999999999999"),
       "mdp.json: states: 1e+20 is too large"},
      {"TooManyStateActionPairs", Edit("\"states\": 3, \"actions\": 2", "\"states\": 1000, \"actions\": 1001"),
       "mdp.json: actions: 1000 states x 1001 actions is too large; at most 1000000 states x actions are "
       "supported"},
      {"NegativeFeatureCount", Edit("\"features\": 2", "\"features\": -1"),
       "mdp.json: features: must be at least 0, found -1"},
      {"TooManyFeatureEntries", Edit("\"states\": 3, \"actions\": 2, \"discount\": 0.9, \"features\": 2",
                                     "\"states\": 1000, \"actions\": 1000, \"discount\": 0.9, \"features\": 17"),
       "mdp.json: features: 1000000 states x actions x 17 features is too large; at most 16000000 feature "
       "entries are supported"},
      {"MissingDiscount", Edit("\"discount\": 0.9, ", ""), "mdp.json: missing required key \"discount\""},
      {"DiscountAboveOne", Edit("\"discount\": 0.9", "\"discount\": 1.5"),
       "mdp.json: discount: discount 1.5 is not in [0, 1]"},
      {"NegativeDiscount", Edit("\"discount\": 0.9", "\"discount\": -0.1"),
       "mdp.json: discount: discount -0.1 is not in [0, 1]"},
      {"DiscountGivenAsNull", Edit("\"discount\": 0.9", "\"discount\": null"),
       "mdp.json: discount: must be a number, found null"},
      {"MissingTransitions",
       Edit(" \"transitions\": [[0, 0, 1, 1.0], [0, 1, 0, 0.5], [0, 1, 2, 0.5], [1, 0, 2, 1.0], [2, 0, 2, 1.0]],\n",
            ""),
       "mdp.json: missing required key \"transitions\""},
      {"TransitionsThatAreNotAnArray",
       Edit("[[0, 0, 1, 1.0], [0, 1, 0, 0.5], [0, 1, 2, 0.5], [1, 0, 2, 1.0], [2, 0, 2, 1.0]]", "{}"),
       "mdp.json: transitions: must be an array, found an object"},
      {"TransitionRowWithThreeEntries", Edit("[0, 1, 0, 0.5]", "[0, 1, 0]"),
       "mdp.json: transitions[1]: must be [state, action, next_state, probability], found an array of 3 entries"},
      {"TransitionRowThatIsANumber", Edit("[0, 1, 0, 0.5]", "7"),
       "mdp.json: transitions[1]: must be [state, action, next_state, probability], found 7"},
      {"StateIndexThatIsNotAnInteger", Edit("[0, 1, 0, 0.5]", "[0.5, 1, 0, 0.5]"),
       "mdp.json: transitions[1][0]: state must be an integer, found 0.5"},
      {"StateIndexOutOfRange", Edit("[1, 0, 2, 1.0]", "[3, 0, 2, 1.0]"),
       "mdp.json: transitions[3][0]: state 3 is out of range; there are 3 states (0 to 2)"},
      {"NegativeAction", Edit("[1, 0, 2, 1.0]", "[1, -1, 2, 1.0]"),
       "mdp.json: transitions[3][1]: action -1 is out of range; there are 2 actions (0 to 1)"},
      {"NextStateOutOfRange", Edit("[1, 0, 2, 1.0]", "[1, 0, 9, 1.0]"),
       "mdp.json: transitions[3][2]: next state 9 is out of range; there are 3 states (0 to 2)"},
      {"ProbabilityAboveOne", Edit("[1, 0, 2, 1.0]", "[1, 0, 2, 1.5]"),
       "mdp.json: transitions[3][3]: probability 1.5 is not in [0, 1]"},
      {"NegativeProbability", Edit("[0, 1, 2, 0.5]", "[0, 1, 2, -0.5]"),
       "mdp.json: transitions[2][3]: probability -0.5 is not in [0, 1]"},
      {"ProbabilityGivenAsAString", Edit("[0, 1, 2, 0.5]", "[0, 1, 2, \"0.5\"]"),
       "mdp.json: transitions[2][3]: probability must be a number, found \"0.5\""},
      {"RowThatDoesNotSumToOne", Edit("[0, 1, 2, 0.5]", "[0, 1, 2, 0.4]"),
       "mdp.json: transitions[1]: the probabilities of state 0, action 1 sum to 0.9, not 1 (tolerance 1e-6)"},
      {"RowThatSumsToOneOnlyRoughly", Edit("[0, 1, 2, 0.5]", "[0, 1, 2, 0.50001]"),
       "mdp.json: transitions[1]: the probabilities of state 0, action 1 sum to 1.00001, not 1 (tolerance 1e-6)"},
      {"StateWithNoApplicableAction", Edit(", [1, 0, 2, 1.0]", ""),
       "mdp.json: transitions: state 1 has no applicable action (no row starts with it; an absorbing state "
       "needs a row to itself, and a state that ends the episode is listed in terminal)"},
      {"StateActionWithMoreThan255Successors", TooManySuccessors(),
       "mdp.json: transitions[299]: state 0, action 0 has 256 distinct next states; at most 255 are supported"},
      {"MissingFeatureMap", Edit(" \"feature_map\": [[0, 0, 0, 1.0], [2, 0, 1, -2.5]],\n", ""),
       "mdp.json: missing required key \"feature_map\""},
      {"FeatureRowWithFiveEntries", Edit("[2, 0, 1, -2.5]", "[2, 0, 1, -2.5, 0]"),
       "mdp.json: feature_map[1]: must be [state, action, feature, value], found an array of 5 entries"},
      {"FeatureIndexOutOfRange", Edit("[2, 0, 1, -2.5]", "[2, 0, 2, -2.5]"),
       "mdp.json: feature_map[1][2]: feature 2 is out of range; there are 2 features (0 to 1)"},
      {"FeatureOfAModelWithNoFeatures", Edit("\"features\": 2", "\"features\": 0"),
       "mdp.json: feature_map[0][2]: feature 0 is out of range; there are no features"},
      {"FeatureValueGivenAsNull", Edit("[2, 0, 1, -2.5]", "[2, 0, 1, null]"),
       "mdp.json: feature_map[1][3]: feature value must be a number, found null"},
      {"FeatureSetTwice", Edit("[2, 0, 1, -2.5]", "[2, 0, 1, -2.5], [2, 0, 1, 3]"),
       "mdp.json: feature_map[2]: state 2, action 0, feature 1 is already set by feature_map[1]"},
      {"InitialOfTheWrongLength", Edit("[1.0, 0, 0]", "[1.0, 0]"),
       "mdp.json: initial: has 2 entries, but there are 3 states"},
      {"NegativeInitialProbability", Edit("[1.0, 0, 0]", "[1.0, -0.5, 0.5]"),
       "mdp.json: initial[1]: probability -0.5 is not in [0, 1]"},
      {"InitialThatDoesNotSumToOne", Edit("[1.0, 0, 0]", "[0.5, 0.25, 0]"),
       "mdp.json: initial: the initial probabilities sum to 0.75, not 1 (tolerance 1e-6)"},
      {"InitialThatIsAString", Edit("[1.0, 0, 0]", "\"uniform\""),
       "mdp.json: initial: must be an array, found \"uniform\""},
      {"NestedRepeatedKey", Edit("\"feature_map\": [[0, 0, 0, 1.0]", "\"feature_map\": [{\"a\": 1, \"a\": 2}"),
       "mdp.json: feature_map[0].a: key appears more than once in the same object"},
      {"InvalidUtf8InAString", Edit("irl-mdp/1", "irl-\xff"),
       "mdp.json: line 1, column 17: invalid JSON: invalid string: ill-formed UTF-8 byte; last read: "
       "'\"irl-<0xFF>'"},
  };
}

class MalformedMdp : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedMdp, IsRejectedWithItsOwnMessage) {
  ExpectError(ParseMdp(GetParam().text, "mdp.json"), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(MdpReader, MalformedMdp, ::testing::ValuesIn(MalformedMdps()),
                         [](const ::testing::TestParamInfo<MalformedCase>& info) { return info.param.name; });

// ---- Defects found by irl::ValidateMdp ---------------------------------------------------------------

/// A two-state, one-action MDP over plain arrays, so that a test can break any part of it.
struct RawMdp {
  std::int32_t next[4] = {1, 0, 0, 1};
  double probability[4] = {1.0, 0.0, 1.0, 0.0};
  std::uint8_t count[2] = {1, 1};
  double features[2] = {1.0, 0.0};
  double initial[2] = {0.5, 0.5};
  MdpSizes sizes{2, 1, 2, 1};
  double discount = 0.9;

  [[nodiscard]] MdpView view() const {
    return MdpView{sizes, discount, next, probability, count, features, initial};
  }
};

std::string Describe(const RawMdp& raw) {
  MdpDefect defect;
  const MdpView view = raw.view();
  if (ValidateMdp(view, &defect) == Status::kOk) return "valid";
  return DescribeMdpDefect(view, defect);
}

TEST(MdpDefectMessage, NamesEachKindOfDefect) {
  RawMdp raw;
  EXPECT_EQ(Describe(raw), "valid");
  raw = RawMdp{};
  raw.sizes.states = 0;
  EXPECT_EQ(Describe(raw),
            "the sizes (0 states, 1 actions, 2 successors, 1 features) are not valid: states, actions and "
            "successors (at most 255) must be positive, features not negative");
  raw = RawMdp{};
  raw.discount = 2.0;
  EXPECT_EQ(Describe(raw), "discount 2.0 is not in [0, 1]");
  raw = RawMdp{};
  raw.sizes.states = 3;
  EXPECT_EQ(Describe(raw), "the model's arrays are smaller than its sizes");
  raw = RawMdp{};
  raw.count[1] = 3;
  EXPECT_EQ(Describe(raw), "state 1, action 0 has 3 successors, more than its capacity of 2");
  raw = RawMdp{};
  raw.next[2] = 5;
  EXPECT_EQ(Describe(raw), "state 1, action 0 leads to state 5, which is out of range; there are 2 states (0 to 1)");
  raw = RawMdp{};
  raw.probability[0] = 1.25;
  EXPECT_EQ(Describe(raw), "state 0, action 0: successor 0 has probability 1.25, not in [0, 1]");
  raw = RawMdp{};
  raw.probability[2] = 0.75;
  EXPECT_EQ(Describe(raw), "the probabilities of state 1, action 0 sum to 0.75, not 1 (tolerance 1e-6)");
  raw = RawMdp{};
  raw.count[0] = 0;
  EXPECT_EQ(Describe(raw), "state 0 has no applicable action");
  raw = RawMdp{};
  raw.features[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Describe(raw), "state 1, action 0: feature 0 is nan, not a finite number");
  raw = RawMdp{};
  raw.initial[1] = -0.5;
  EXPECT_EQ(Describe(raw), "the initial probability of state 1 is -0.5, not in [0, 1]");
  raw = RawMdp{};
  raw.initial[1] = 0.25;
  EXPECT_EQ(Describe(raw), "the initial probabilities sum to 0.75, not 1 (tolerance 1e-6)");
}

}  // namespace
}  // namespace irl::host
