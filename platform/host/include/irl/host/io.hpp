#pragma once
/// \file
/// Readers and writers for the file formats of docs/formats.md: MDP JSON ("irl-mdp/1"), weights JSON,
/// demonstrations CSV, policy JSON (the output of `irl solve`) and transition-features JSON
/// ("irl-transition-features/1", chapter 5).
///
/// Every reader comes in two forms: `Parse...(text, name)` reads a file's contents and uses
/// `name` in its messages; `Read...File(path)` reads the file first. A reader either returns the
/// value or an Error naming the file, the place (CSV line, JSON line and column for syntax
/// errors, JSON path such as `transitions[3][2]` otherwise) and the problem, e.g.
/// `mdp.json: transitions[3][3]: probability 1.5 is not in [0, 1]`. No exception escapes.
/// Line endings may be LF or CRLF; a leading UTF-8 byte order mark is skipped.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "irl/dynamics/error_models.hpp"
#include "irl/host/host_mdp.hpp"
#include "irl/host/result.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"
#include "irl/multi/interaction.hpp"

namespace irl::host {

/// Largest file a reader accepts, in bytes (1 GiB).
inline constexpr std::size_t kMaxFileBytes = std::size_t{1} << 30;
/// Largest states x actions an MDP file may declare; checked before anything is allocated.
inline constexpr std::size_t kMaxMdpRows = 1'000'000;
/// Largest states x actions x successors, and states x actions x features, of an MDP file.
inline constexpr std::size_t kMaxMdpEntries = 16'000'000;

/// The whole contents of a file. Fails if it does not exist, is a directory, cannot be read, or
/// is larger than kMaxFileBytes.
[[nodiscard]] Result<std::string> ReadTextFile(const std::string& path);
/// Writes `text` to `path`, replacing it. Fails if the file cannot be created or written.
[[nodiscard]] Result<void> WriteTextFile(const std::string& path, std::string_view text);

// ---- MDP -------------------------------------------------------------------------------------

/// The message for a defect reported by irl::ValidateMdp, e.g. "the probabilities of state 2,
/// action 1 sum to 0.9, not 1 (tolerance 1e-6)"; `mdp` supplies the numbers it quotes.
[[nodiscard]] std::string DescribeMdpDefect(const MdpView& mdp, const MdpDefect& defect);

/// Reads MDP JSON (format "irl-mdp/1"). The successor capacity K of the result is the largest
/// number of distinct next states of any (state, action); rows repeating a next state add up.
/// Checks: the format string; states and actions positive integers, features a non-negative
/// integer, with S A <= kMaxMdpRows and S A K, S A F <= kMaxMdpEntries; discount in [0, 1];
/// every row's indices in range and probability in [0, 1]; each used (state, action)'s rows
/// summing to 1 within 1e-6; every state with an applicable action; feature values finite, no
/// (state, action, feature) twice; `initial` (optional, default uniform) S non-negative numbers
/// summing to 1 within 1e-6; `positions` (optional) one [x, y] of finite numbers per state,
/// kept in HostMdp::positions; no unknown or repeated key. Finally irl::ValidateMdp.
[[nodiscard]] Result<std::unique_ptr<HostMdp>> ParseMdp(std::string_view text, std::string_view name);
/// ReadTextFile + ParseMdp.
[[nodiscard]] Result<std::unique_ptr<HostMdp>> ReadMdpFile(const std::string& path);

/// MDP JSON for a valid MDP: one transition or feature row per line, probabilities and values
/// printed so that they read back to the same doubles, every non-zero feature, and `initial`.
/// With `positions` (x, y per state, as HostMdp::positions: 2 S numbers; any other count writes
/// none) the file gets its optional "positions" key.
[[nodiscard]] std::string FormatMdp(const MdpView& mdp, std::span<const double> positions = {});
/// Checks the MDP with irl::ValidateMdp (and that `positions`, if any, has 2 S numbers), then
/// writes FormatMdp to `path`.
[[nodiscard]] Result<void> WriteMdpFile(const std::string& path, const MdpView& mdp,
                                        std::span<const double> positions = {});

// ---- Weights ---------------------------------------------------------------------------------

/// Reads `{"weights": [w0, w1, ...]}`: finite numbers (the list may be empty). Other keys are
/// ignored, so results that carry more than the weights can be read.
[[nodiscard]] Result<std::vector<double>> ParseWeights(std::string_view text, std::string_view name);
/// ReadTextFile + ParseWeights.
[[nodiscard]] Result<std::vector<double>> ReadWeightsFile(const std::string& path);
/// Fails unless there is one weight per feature of the MDP; `mdp_name` names the MDP's file.
[[nodiscard]] Result<void> CheckWeightsMatch(std::span<const double> weights, std::string_view name,
                                             const MdpView& mdp, std::string_view mdp_name);
/// `{"weights": [...]}` with round-trip precision.
[[nodiscard]] std::string FormatWeights(std::span<const double> weights);
/// Checks that every weight is finite, then writes FormatWeights to `path`.
[[nodiscard]] Result<void> WriteWeightsFile(const std::string& path, std::span<const double> weights);

// ---- Policies --------------------------------------------------------------------------------

/// A policy in one of the core's two forms (see irl/solvers/policy_evaluation.hpp).
struct Policy {
  /// Deterministic form: one action per state. Empty for a stochastic policy.
  std::vector<std::int32_t> actions;
  /// Stochastic form: pi(a | s) row-major, num_states() x num_actions. Empty when deterministic.
  std::vector<double> probabilities;
  /// Row length of the stochastic form; 0 for a deterministic policy.
  std::int32_t num_actions = 0;

  [[nodiscard]] bool stochastic() const { return num_actions > 0; }
  [[nodiscard]] std::int32_t num_states() const {
    return static_cast<std::int32_t>(stochastic() ? probabilities.size() / static_cast<std::size_t>(num_actions)
                                                  : actions.size());
  }
};

/// Reads `{"policy": [a0, a1, ...]}` (deterministic: non-negative action indices) or
/// `{"policy": [[p00, p01, ...], ...]}` (stochastic: rows of equal length, probabilities in
/// [0, 1] summing to 1 within 1e-6). Other keys, such as the "values" that `irl solve` writes,
/// are ignored.
[[nodiscard]] Result<Policy> ParsePolicy(std::string_view text, std::string_view name);
/// ReadTextFile + ParsePolicy.
[[nodiscard]] Result<Policy> ReadPolicyFile(const std::string& path);
/// Fails unless the policy fits the MDP: one entry (or row) per state, rows of A entries, every
/// action (or positive probability) applicable in its state.
[[nodiscard]] Result<void> CheckPolicyMatches(const Policy& policy, std::string_view name,
                                              const MdpView& mdp, std::string_view mdp_name);
/// `{"policy": [...], "values": [...]}` (values left out when empty), one stochastic row per line.
[[nodiscard]] std::string FormatPolicy(const Policy& policy, std::span<const double> values = {});

// ---- Demonstrations --------------------------------------------------------------------------

/// Trajectories read from a demonstrations CSV, with what is needed to point back into the file.
struct Demonstrations {
  /// The steps; trajectory i belongs to agent trajectories->Agent(i).
  std::unique_ptr<HostTrajectories> trajectories;
  /// The `traj` column of trajectory i.
  std::vector<std::int32_t> trajectory_ids;
  /// The file line of step 0 of trajectory i (step t is on line first_lines[i] + t).
  std::vector<std::int64_t> first_lines;
};

/// Reads a demonstrations CSV: the header `agent,traj,t,state,action`, then one row per step
/// with five cells. agent, traj and t are non-negative integers; state and action are
/// non-negative integers or empty (hidden, irl::kHidden). The rows of one (agent, traj) are
/// consecutive with t = 0, 1, 2, ...; a pair may not reappear after another one. Rejects empty
/// lines (other than the final line break), stray cells, non-numeric cells and numbers beyond
/// 32 bits. A file with only the header gives no trajectories.
[[nodiscard]] Result<Demonstrations> ParseDemonstrations(std::string_view text, std::string_view name);
/// ReadTextFile + ParseDemonstrations.
[[nodiscard]] Result<Demonstrations> ReadDemonstrationsFile(const std::string& path);
/// irl::ValidateTrajectories with the offending line in the message: observed states and
/// actions in range, observed actions applicable in observed states.
[[nodiscard]] Result<void> CheckDemonstrationsMatch(const Demonstrations& demonstrations,
                                                    std::string_view name, const MdpView& mdp,
                                                    std::string_view mdp_name);
/// The CSV text of a trajectory set; trajectory i gets the `traj` id trajectory_ids[i], or i when
/// `trajectory_ids` is empty. Hidden states and actions are empty cells. Lines end with LF.
[[nodiscard]] std::string FormatDemonstrations(const TrajectoryStorage& trajectories,
                                               std::span<const std::int32_t> trajectory_ids = {});
/// Writes FormatDemonstrations to `path`. Fails if trajectory_ids is given with the wrong size.
[[nodiscard]] Result<void> WriteDemonstrationsFile(const std::string& path,
                                                   const TrajectoryStorage& trajectories,
                                                   std::span<const std::int32_t> trajectory_ids = {});

// ---- Interactions (chapter 6) -----------------------------------------------------------------

/// An interaction file (format "irl-interaction/1"): the model of irl/multi/interaction.hpp.
struct InteractionFile {
  std::int32_t agents = 2;
  std::vector<std::int32_t> place;  ///< one per MDP state
  std::int32_t length = 3;          ///< default 3 (section 7.1.2)
  double completion = 0.33;         ///< iota, default 0.33 (section 6.3)
  std::vector<std::string> strategy_names;
  std::vector<std::int32_t> strategy_offsets;  ///< strategies + 1
  std::vector<std::int32_t> strategy_actions;
  std::vector<double> payoffs;  ///< strategies^2 * 2: [(i * n + j) * 2 + player]
  std::vector<std::int32_t> equilibrium;  ///< empty, or one strategy per agent

  /// A view of the file's data; valid while the file lives.
  [[nodiscard]] InteractionModel model() const;
};

/// Reads interaction JSON: `{"format": "irl-interaction/1", "agents": N, "place": [...],
/// "length": L, "completion": iota, "strategies": [{"name": ..., "actions": [...]}, ...],
/// "payoffs": [[[u_row, u_col], ...], ...], "equilibrium": [k_0, ...], "description": ...}`.
/// Checks the format, 2 to kMaxAgents agents, non-negative places, length >= 1 (default 3),
/// completion in (0, 1] (default 0.33), 1 to 64 uniquely named strategies of at least one
/// non-negative action each, an n x n table of [u_row, u_column] pairs of finite numbers, and an
/// equilibrium of one strategy index per agent. Unknown keys are rejected.
[[nodiscard]] Result<InteractionFile> ParseInteraction(std::string_view text, std::string_view name);
/// ReadTextFile + ParseInteraction.
[[nodiscard]] Result<InteractionFile> ReadInteractionFile(const std::string& path);
/// Fails unless the file fits the agents' MDPs (one each, named by mdp_names): one place per
/// state, the same actions, every strategy action in range and applicable in every
/// non-terminal state.
[[nodiscard]] Result<void> CheckInteractionMatches(const InteractionFile& file, std::string_view name,
                                                   std::span<const MdpView> mdps,
                                                   std::span<const std::string> mdp_names);
/// The interaction JSON of `file`, which ParseInteraction reads back to the same file.
[[nodiscard]] std::string FormatInteraction(const InteractionFile& file);

/// The demonstrations in the joint layout of irl/multi/interaction.hpp: the rows with the same
/// `traj` form one joint trajectory, ordered by traj id, its parts by agent. Fails (naming the
/// file `name`) on an agent number >= agents, or a traj without rows for some agent.
[[nodiscard]] Result<std::unique_ptr<HostTrajectories>> ArrangeJointTrajectories(
    const Demonstrations& demonstrations, std::string_view name, std::int32_t agents);

// ---- Transition features ---------------------------------------------------------------------

/// A transition-features file read against an MDP: the model psi / xi of chapter 5 and what the
/// Nearby States error model needs.
struct TransitionFeatureFile {
  /// The features' names, in index order (at most kMaxTransitionFeatures = 64).
  std::vector<std::string> names;
  /// psi(s, a) and xi^{s,a} for exactly the state-actions applicable in the MDP.
  std::unique_ptr<HostTransitionFeatures> model;
  /// x, y of every state (2 S numbers), or empty when the file has no `positions`.
  std::vector<double> positions;
  /// `nearby_radius`, default 1.
  double nearby_radius = 1.0;

  /// The positions and radius in the form the error models take (empty when there are none).
  [[nodiscard]] StatePositions state_positions() const { return StatePositions{positions, nearby_radius}; }
};

/// Reads transition-features JSON (format "irl-transition-features/1") for `mdp`:
/// `{"format": ..., "features": [names], "intended": [[s, a, s_next], ...],
///   "uses": [[s, a, [f, ...]], ...], "positions": [[x, y], ...], "nearby_radius": r}`.
/// Checks: the format string; 1 to 64 distinct non-empty feature names; every `intended` and
/// `uses` entry's shape, indices in range, and (s, a) applicable in `mdp` (it has transitions);
/// no (s, a) twice in either list, no feature twice in one `uses` list; every applicable (s, a)
/// in both lists; `positions` (optional) one [x, y] of finite numbers per state; `nearby_radius`
/// (optional) a finite number >= 0; no unknown or repeated key. Messages name the file, the
/// JSON path (`uses[3][2][1]`) and the problem; `mdp_name` names the MDP's file in them.
[[nodiscard]] Result<TransitionFeatureFile> ParseTransitionFeatures(std::string_view text, std::string_view name,
                                                                    const MdpView& mdp, std::string_view mdp_name);
/// ReadTextFile + ParseTransitionFeatures.
[[nodiscard]] Result<TransitionFeatureFile> ReadTransitionFeaturesFile(const std::string& path, const MdpView& mdp,
                                                                       std::string_view mdp_name);

}  // namespace irl::host
