// The interaction reader (irl-interaction/1), its writer, and joint demonstrations.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "irl/domains/patrol.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/io.hpp"

namespace irl::host {
namespace {

constexpr const char* kGood = R"({"format": "irl-interaction/1", "agents": 2, "place": [0, 0, 1, 1],
  "length": 2, "completion": 0.5,
  "strategies": [{"name": "pass", "actions": [0]}, {"name": "wait", "actions": [1, 0]}],
  "payoffs": [[[1, 1], [2, 0]], [[0, 2], [0, 0]]], "equilibrium": [0, 1], "description": "a test"})";

std::string Edit(const std::string& from, const std::string& to) {
  std::string text = kGood;
  const auto at = text.find(from);
  if (at == std::string::npos) return "edit not found: " + from;
  return text.replace(at, from.size(), to);
}

TEST(InteractionReader, ReadsEveryPartAndWritesItBack) {
  const auto file = ParseInteraction(kGood, "game.json");
  ASSERT_TRUE(file.ok()) << file.error().Message();
  EXPECT_EQ(file->agents, 2);
  EXPECT_EQ(file->place, (std::vector<std::int32_t>{0, 0, 1, 1}));
  EXPECT_EQ(file->length, 2);
  EXPECT_EQ(file->completion, 0.5);
  EXPECT_EQ(file->strategy_names, (std::vector<std::string>{"pass", "wait"}));
  EXPECT_EQ(file->strategy_offsets, (std::vector<std::int32_t>{0, 1, 3}));
  EXPECT_EQ(file->strategy_actions, (std::vector<std::int32_t>{0, 1, 0}));
  EXPECT_EQ(file->payoffs, (std::vector<double>{1, 1, 2, 0, 0, 2, 0, 0}));
  EXPECT_EQ(file->equilibrium, (std::vector<std::int32_t>{0, 1}));
  const auto again = ParseInteraction(FormatInteraction(*file), "written.json");
  ASSERT_TRUE(again.ok()) << again.error().Message();
  EXPECT_EQ(again->place, file->place);
  EXPECT_EQ(again->payoffs, file->payoffs);
  EXPECT_EQ(again->strategy_actions, file->strategy_actions);
  EXPECT_EQ(again->equilibrium, file->equilibrium);
  EXPECT_EQ(again->completion, file->completion);
}

TEST(InteractionReader, LengthAndCompletionDefaultToTheDissertations) {
  const auto file = ParseInteraction(Edit(R"("length": 2, "completion": 0.5,)", ""), "game.json");
  ASSERT_TRUE(file.ok()) << file.error().Message();
  EXPECT_EQ(file->length, 3);
  EXPECT_EQ(file->completion, 0.33);
}

struct Bad {
  std::string text;
  std::string message;
};

TEST(InteractionReader, RejectsBadFilesWithTheirOwnMessage) {
  const std::vector<Bad> cases = {
      {Edit("irl-interaction/1", "irl-interaction/2"), "game.json: format: expected \"irl-interaction/1\", found \"irl-interaction/2\""},
      {Edit(R"("agents": 2)", R"("agents": 1)"), "game.json: agents: 1 agents: between 2 and 8 are supported"},
      {Edit("[0, 0, 1, 1]", "[0, -1, 1, 1]"), "game.json: place[1]: place -1 must be a non-negative 32-bit integer"},
      {Edit(R"("length": 2)", R"("length": 0)"), "game.json: length: length 0 must be from 1 to 1000000 steps"},
      {Edit("0.5,", "0,"), "game.json: completion: completion 0.0 must be in (0, 1]"},
      {Edit(R"("actions": [0])", R"("actions": [])"), "game.json: strategies[0].actions: must list at least one action"},
      {Edit(R"("name": "wait")", R"("name": "pass")"), "game.json: strategies[1].name: strategy name \"pass\" appears more than once"},
      {Edit("[[0, 2], [0, 0]]", "[[0, 2]]"), "game.json: payoffs[1]: has 1 entries; there are 2 strategies"},
      {Edit("[2, 0]", "[2]"), "game.json: payoffs[0][1]: must be [u_row, u_column], found an array of 1 entry"},
      {Edit("[0, 1], \"desc", "[0, 2], \"desc"), "game.json: equilibrium[1]: strategy 2 is out of range; there are 2 strategies (0 to 1)"},
      {Edit("[0, 1], \"desc", "[0], \"desc"), "game.json: equilibrium: has 1 entries; there are 2 agents (one strategy index each)"},
      {Edit(R"("description")", R"("colour")"), "game.json: colour: unknown key (an irl-interaction/1 file has format, agents, place, length, completion, strategies, payoffs, equilibrium and description)"},
      {Edit(R"("payoffs": [[[1, 1], [2, 0]], [[0, 2], [0, 0]]], )", ""), "game.json: missing required key \"payoffs\" (payoffs[i][j] = [u_row, u_column] for strategies i and j)"},
  };
  for (const Bad& c : cases) {
    const auto file = ParseInteraction(c.text, "game.json");
    ASSERT_FALSE(file.ok()) << c.message;
    EXPECT_EQ(file.error().Message(), c.message);
  }
}

TEST(InteractionReader, ChecksTheFileAgainstTheMdps) {
  HostMdp patrol(PatrolOptions::sizes(), 0.95);
  ASSERT_EQ(BuildPatrolMdp(PatrolOptions{}, patrol), Status::kOk);
  const std::vector<MdpView> two{patrol.view(), patrol.view()};
  const std::vector<std::string> names{"a.json", "b.json"};
  const auto small = ParseInteraction(kGood, "game.json");
  ASSERT_TRUE(small.ok());
  const auto wrong = CheckInteractionMatches(*small, "game.json", two, names);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().Message(), "game.json: place: has 4 entries; a.json has 124 states (one place each)");
  InteractionFile file = *small;
  file.place.assign(124, 0);
  file.strategy_actions[2] = 7;
  const auto action = CheckInteractionMatches(file, "game.json", two, names);
  ASSERT_FALSE(action.ok());
  EXPECT_EQ(action.error().Message(), "game.json: strategies[1].actions: an action is out of range for a.json (4 actions)");
  file.strategy_actions[2] = 0;
  EXPECT_TRUE(CheckInteractionMatches(file, "game.json", two, names).ok());
  const auto one = CheckInteractionMatches(file, "game.json", std::vector<MdpView>{patrol.view()}, names);
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.error().Message(),
            "game.json: agents: the file has 2 agents but 1 MDP was given (one --mdp per agent, or one for all)");
}

TEST(JointDemonstrations, AreArrangedByTrajAndAgent) {
  // traj 5 before traj 2 in the file, agent 1 before agent 0: arranged by traj id, then agent.
  const auto demos = ParseDemonstrations("agent,traj,t,state,action\n1,5,0,3,1\n0,5,0,2,0\n0,2,0,1,0\n0,2,1,,\n1,2,0,0,1\n",
                                         "d.csv");
  ASSERT_TRUE(demos.ok()) << demos.error().Message();
  const auto joint = ArrangeJointTrajectories(*demos, "d.csv", 2);
  ASSERT_TRUE(joint.ok()) << joint.error().Message();
  const TrajectoryStorage& set = **joint;
  ASSERT_EQ(set.size(), 4);
  EXPECT_EQ(set.Agent(0), 0);
  EXPECT_EQ(set.Trajectory(0).size(), 2u);  // traj 2, agent 0
  EXPECT_EQ(set.Trajectory(0)[0], (Step{1, 0}));
  EXPECT_EQ(set.Trajectory(1)[0], (Step{0, 1}));  // traj 2, agent 1
  EXPECT_EQ(set.Trajectory(2)[0], (Step{2, 0}));  // traj 5, agent 0
  EXPECT_EQ(set.Trajectory(3)[0], (Step{3, 1}));
  const auto missing = ArrangeJointTrajectories(*demos, "d.csv", 3);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().Message(),
            "d.csv: joint trajectory 2 has no rows for agent 2 (every agent needs its rows in every traj, hidden cells "
            "where it was not seen)");
  const auto beyond = ArrangeJointTrajectories(*demos, "d.csv", 1);
  ASSERT_FALSE(beyond.ok());
  EXPECT_EQ(beyond.error().Message(), "d.csv: line 2: agent 1 is beyond the interaction's 1 agents (numbered from 0)");
}

}  // namespace
}  // namespace irl::host
