// Demonstrations CSV: round trips, hidden cells, matching against an MDP, malformed files.

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "irl/host/io.hpp"
#include "irl/domains/domains.hpp"
#include "irl/irl.hpp"

namespace irl::host {
namespace {

using testing::ExpectError;

const std::string kHeader = "agent,traj,t,state,action\n";

TEST(DemonstrationsReader, ReadsStepsHiddenCellsAgentsAndLines) {
  const std::string text = kHeader +
                           "0,7,0,2,1\n"
                           "0,7,1,,\n"
                           "0,7,2,3,\n"
                           "1,7,0,,0\n"
                           "0,8,0,4,2\n"
                           "0,8,1,5,0\n";
  const auto read = ParseDemonstrations(text, "d.csv");
  ASSERT_TRUE(read.ok()) << read.error().Message();
  const TrajectoryStorage& set = *read->trajectories;
  ASSERT_EQ(set.size(), 3);
  EXPECT_EQ(set.total_steps(), 6);
  EXPECT_EQ(set.Agent(0), 0);
  EXPECT_EQ(set.Agent(1), 1);
  EXPECT_EQ(set.Agent(2), 0);
  EXPECT_EQ(read->trajectory_ids, (std::vector<std::int32_t>{7, 7, 8}));
  EXPECT_EQ(read->first_lines, (std::vector<std::int64_t>{2, 5, 6}));
  ASSERT_EQ(set.Trajectory(0).size(), 3u);
  EXPECT_EQ(set.Trajectory(0)[0], (Step{2, 1}));
  EXPECT_EQ(set.Trajectory(0)[1], (Step{kHidden, kHidden}));
  EXPECT_EQ(set.Trajectory(0)[2], (Step{3, kHidden}));
  EXPECT_EQ(set.Trajectory(1)[0], (Step{kHidden, 0}));
  EXPECT_EQ(set.Trajectory(2)[1], (Step{5, 0}));
}

TEST(DemonstrationsReader, AcceptsCrlfAByteOrderMarkAndNoFinalLineBreak) {
  const auto read = ParseDemonstrations("\xEF\xBB\xBF" "agent,traj,t,state,action\r\n0,0,0,1,0\r\n0,0,1,,", "d.csv");
  ASSERT_TRUE(read.ok()) << read.error().Message();
  ASSERT_EQ(read->trajectories->size(), 1);
  EXPECT_EQ(read->trajectories->Trajectory(0)[0], (Step{1, 0}));
  EXPECT_EQ(read->trajectories->Trajectory(0)[1], (Step{kHidden, kHidden}));
}

TEST(DemonstrationsReader, ReadsAHeaderAloneAsNoTrajectories) {
  const auto read = ParseDemonstrations(kHeader, "d.csv");
  ASSERT_TRUE(read.ok()) << read.error().Message();
  EXPECT_EQ(read->trajectories->size(), 0);
  EXPECT_EQ(read->trajectories->total_steps(), 0);
}

TEST(DemonstrationsRoundTrip, SampledAndOccludedTrajectoriesReadBackEqual) {
  RandomMdpOptions options;
  options.states = 8;
  options.actions = 3;
  options.features = 2;
  HostMdp mdp(options.sizes());
  std::vector<double> weights(2);
  Rng rng(5);
  ASSERT_EQ(GenerateRandomMdp(options, rng, mdp, weights), Status::kOk);
  const MdpView view = mdp.view();
  std::vector<double> uniform(view.sizes.rows(), 1.0 / 3.0);
  HostArena memory(SamplingWorkspace::Bytes(view.sizes));
  SamplingWorkspace workspace;
  ASSERT_EQ(workspace.Create(memory.arena(), view.sizes), Status::kOk);
  ASSERT_EQ(PrepareSampling(view, uniform, {}, workspace), Status::kOk);
  HostTrajectories set(6, 60);
  ASSERT_EQ(SampleTrajectories(view, workspace, 4, 10, rng, set, 0), Status::kOk);
  ASSERT_EQ(SampleTrajectories(view, workspace, 2, 10, rng, set, 3), Status::kOk);
  const std::vector<std::uint8_t> hidden = {0, 1, 0, 0, 1, 0, 0, 0};
  ASSERT_EQ(OccludeStates(hidden, set), Status::kOk);
  const std::vector<std::int32_t> ids = {10, 11, 12, 13, 10, 11};

  const auto dir = testing::ScratchDirectory();
  const std::string path = (dir / "demos.csv").string();
  ASSERT_TRUE(WriteDemonstrationsFile(path, set, ids).ok());
  const auto read = ReadDemonstrationsFile(path);
  ASSERT_TRUE(read.ok()) << read.error().Message();
  const TrajectoryStorage& copy = *read->trajectories;
  ASSERT_EQ(copy.size(), set.size());
  EXPECT_EQ(read->trajectory_ids, ids);
  int hidden_steps = 0;
  for (std::int32_t i = 0; i < set.size(); ++i) {
    EXPECT_EQ(copy.Agent(i), set.Agent(i));
    ASSERT_EQ(copy.Trajectory(i).size(), 10u);
    for (std::size_t t = 0; t < 10; ++t) {
      EXPECT_EQ(copy.Trajectory(i)[t], set.Trajectory(i)[t]);
      hidden_steps += copy.Trajectory(i)[t].state_observed() ? 0 : 1;
    }
  }
  EXPECT_GT(hidden_steps, 0);  // states 1 and 4 were visited and hidden
  EXPECT_TRUE(CheckDemonstrationsMatch(*read, path, view, "mdp.json").ok());
  EXPECT_EQ(FormatDemonstrations(copy, read->trajectory_ids), FormatDemonstrations(set, ids));
}

TEST(DemonstrationsWriter, NumbersTrajectoriesWhenNoIdsAreGiven) {
  HostTrajectories set(2, 3);
  ASSERT_EQ(set.Begin(0), Status::kOk);
  ASSERT_EQ(set.Append(Step{1, 2}), Status::kOk);
  ASSERT_EQ(set.Append(Step{kHidden, kHidden}), Status::kOk);
  ASSERT_EQ(set.Begin(4), Status::kOk);
  ASSERT_EQ(set.Append(Step{3, kHidden}), Status::kOk);
  EXPECT_EQ(FormatDemonstrations(set), kHeader + "0,0,0,1,2\n0,0,1,,\n4,1,0,3,\n");
}

TEST(DemonstrationsWriter, RefusesIdsThatWouldReadBackAsOneTrajectory) {
  HostTrajectories set(2, 2);
  ASSERT_EQ(set.Begin(0), Status::kOk);
  ASSERT_EQ(set.Append(Step{1, 2}), Status::kOk);
  ASSERT_EQ(set.Begin(0), Status::kOk);
  ASSERT_EQ(set.Append(Step{1, 2}), Status::kOk);
  const std::vector<std::int32_t> same = {5, 5};
  ExpectError(WriteDemonstrationsFile("d.csv", set, same),
              "d.csv: not written: trajectories 0 and 1 both have agent 0, traj 5");
  const std::vector<std::int32_t> one = {5};
  ExpectError(WriteDemonstrationsFile("d.csv", set, one), "d.csv: not written: 1 trajectory id for 2 trajectories");
}

TEST(DemonstrationsReader, ChecksStatesAndActionsAgainstTheMdp) {
  const auto mdp = ParseMdp(
      "{\"format\": \"irl-mdp/1\", \"states\": 2, \"actions\": 2, \"discount\": 0.5, \"features\": 0,"
      " \"transitions\": [[0, 0, 0, 1], [0, 1, 1, 1], [1, 0, 0, 1]], \"feature_map\": []}",
      "mdp.json");
  ASSERT_TRUE(mdp.ok()) << mdp.error().Message();
  const MdpView view = (*mdp)->view();
  const auto check = [&](const std::string& rows) {
    const auto read = ParseDemonstrations(kHeader + rows, "d.csv");
    EXPECT_TRUE(read.ok()) << read.error().Message();
    return CheckDemonstrationsMatch(*read, "d.csv", view, "mdp.json");
  };
  EXPECT_TRUE(check("0,0,0,0,1\n0,0,1,1,0\n0,0,2,,1\n").ok());
  ExpectError(check("0,0,0,0,1\n0,0,1,2,0\n"),
              "d.csv: line 3: state 2 is out of range; mdp.json has 2 states (0 to 1)");
  ExpectError(check("0,0,0,0,0\n1,0,0,1,0\n1,0,1,0,2\n"),
              "d.csv: line 4: action 2 is out of range; mdp.json has 2 actions (0 to 1)");
  ExpectError(check("0,0,0,0,0\n0,0,1,1,1\n"), "d.csv: line 3: action 1 is not applicable in state 1 of mdp.json");
}

TEST(DemonstrationsReader, NamesAMissingFile) {
  const auto dir = testing::ScratchDirectory();
  const std::string path = (dir / "none.csv").string();
  ExpectError(ReadDemonstrationsFile(path), path + ": cannot open: no such file");
}

TEST(DemonstrationsReader, HandlesEveryTruncationOfAGoodFile) {
  const std::string text = kHeader + "0,0,0,12,3\n0,0,1,,\n0,0,2,7,1\n1,4,0,2,0\n";
  int accepted = 0;
  for (std::size_t n = 0; n <= text.size(); ++n) {
    const auto result = ParseDemonstrations(text.substr(0, n), "d.csv");
    if (result.ok()) {
      ++accepted;
      continue;
    }
    const std::string message = result.error().Message();
    EXPECT_TRUE(message.rfind("d.csv: line ", 0) == 0 || message == "d.csv: file is empty") << message;
  }
  // A cut inside a row leaves a row too short, an empty cell or a shorter number; the cuts that
  // end on a row boundary, or just after its last comma, or in a last cell read as valid files.
  EXPECT_GT(accepted, 5);
  EXPECT_LT(accepted, static_cast<int>(text.size()));
}

struct MalformedCase {
  std::string name;
  std::string text;
  std::string message;
};

std::ostream& operator<<(std::ostream& os, const MalformedCase& c) { return os << c.name; }

class MalformedDemonstrations : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedDemonstrations, IsRejectedWithItsOwnMessage) {
  ExpectError(ParseDemonstrations(GetParam().text, "d.csv"), GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    DemonstrationsReader, MalformedDemonstrations,
    ::testing::ValuesIn(std::vector<MalformedCase>{
        {"EmptyFile", "", "d.csv: file is empty"},
        {"MissingHeader", "0,0,0,1,0\n",
         "d.csv: line 1: expected the header \"agent,traj,t,state,action\", found \"0,0,0,1,0\""},
        {"HeaderWithSpaces", "agent, traj, t, state, action\n",
         "d.csv: line 1: expected the header \"agent,traj,t,state,action\", found \"agent, traj, t, state, "
         "action\""},
        {"HeaderWithARepeatedColumn", "agent,traj,t,state,state\n",
         "d.csv: line 1: expected the header \"agent,traj,t,state,action\", found \"agent,traj,t,state,state\""},
        {"HeaderInAnotherOrder", "traj,agent,t,state,action\n0,0,0,1,0\n",
         "d.csv: line 1: expected the header \"agent,traj,t,state,action\", found \"traj,agent,t,state,action\""},
        {"TooFewCells", kHeader + "0,0,0,1\n",
         "d.csv: line 2: expected 5 cells (agent,traj,t,state,action), found 4"},
        {"TooManyCells", kHeader + "0,0,0,1,0,\n",
         "d.csv: line 2: expected 5 cells (agent,traj,t,state,action), found 6"},
        {"EmptyLineBetweenRows", kHeader + "0,0,0,1,0\n\n0,0,1,1,0\n",
         "d.csv: line 3: empty line; every row needs 5 cells (agent,traj,t,state,action)"},
        {"BlankLinesAtTheEnd", kHeader + "0,0,0,1,0\n\n",
         "d.csv: line 3: empty line; every row needs 5 cells (agent,traj,t,state,action)"},
        {"NonNumericAgent", kHeader + "a,0,0,1,0\n", "d.csv: line 2: agent \"a\" is not a non-negative integer"},
        {"EmptyAgent", kHeader + ",0,0,1,0\n",
         "d.csv: line 2: agent is empty; only state and action may be left empty (hidden)"},
        {"NegativeTraj", kHeader + "0,-3,0,1,0\n", "d.csv: line 2: traj -3 is negative"},
        {"NegativeStateForHidden", kHeader + "0,0,0,-1,0\n",
         "d.csv: line 2: state -1 is negative; leave the cell empty to mark it hidden"},
        {"FractionalT", kHeader + "0,0,0.5,1,0\n", "d.csv: line 2: t \"0.5\" is not a non-negative integer"},
        {"SignedNumber", kHeader + "0,0,0,+1,0\n", "d.csv: line 2: state \"+1\" is not a non-negative integer"},
        {"SpaceInACell", kHeader + "0,0,0, 1,0\n", "d.csv: line 2: state \" 1\" is not a non-negative integer"},
        {"QuotedCell", kHeader + "0,0,0,\"1\",0\n",
         "d.csv: line 2: state \"\\\"1\\\"\" is not a non-negative integer"},
        {"ControlCharacterInACell", kHeader + "0,0,0,1\t,0\n",
         "d.csv: line 2: state \"1\\x09\" is not a non-negative integer"},
        {"NumberBeyondThirtyTwoBits", kHeader + "0,0,0,2147483648,0\n",
         "d.csv: line 2: state 2147483648 is too large (at most 2147483647)"},
        {"NumberBeyondSixtyFourBits", kHeader + "0,0,0,99999999999999999999,0\n",
         "d.csv: line 2: state 99999999999999999999 is too large (at most 2147483647)"},
        {"TrajectoryThatDoesNotStartAtZero", kHeader + "0,0,1,1,0\n",
         "d.csv: line 2: agent 0, traj 0 begins at t 1; the first row of a trajectory must have t 0"},
        {"GapInT", kHeader + "0,0,0,1,0\n0,0,1,1,0\n0,0,3,1,0\n",
         "d.csv: line 4: agent 0, traj 0 jumps from t 1 to t 3; the rows of a trajectory must have t = 0, 1, 2, "
         "... without gaps"},
        {"DuplicateRow", kHeader + "0,0,0,1,0\n0,0,1,1,0\n0,0,1,1,0\n",
         "d.csv: line 4: repeats t 1 of agent 0, traj 0 (first on line 3)"},
        {"TGoingBackwards", kHeader + "0,0,0,1,0\n0,0,1,1,0\n0,0,2,1,0\n0,0,0,1,0\n",
         "d.csv: line 5: repeats t 0 of agent 0, traj 0 (first on line 2)"},
        {"TrajectoryThatReappears", kHeader + "0,0,0,1,0\n0,1,0,1,0\n0,0,1,1,0\n",
         "d.csv: line 4: agent 0, traj 0 began on line 2 and reappears after other rows; the rows of a "
         "trajectory must be consecutive"},
        {"CarriageReturnAlone", kHeader + "0,0,0,1,0\r0,0,1,1,0\n",
         "d.csv: line 2: expected 5 cells (agent,traj,t,state,action), found 9"},
    }),
    [](const ::testing::TestParamInfo<MalformedCase>& info) { return info.param.name; });

}  // namespace
}  // namespace irl::host
