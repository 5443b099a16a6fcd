// Fuzz targets for the host file readers (platform/host/include/irl/host/io.hpp).
//
// Each target reads the input as the contents of a file and checks what every reader promises:
// no crash, no sanitizer report, and either a value or an Error that names the file, says what
// is wrong and makes a one-line message. A value then goes through the follow-up checks a user's
// file meets in the irl program (Check...Match against the fixed MDP below) and, where the
// format has a writer, is formatted and read back, which must give the same value.
//
// Built twice:
//  - with -DIRL_FUZZ_TARGET=<name> and -fsanitize=fuzzer it is the libFuzzer binary
//    irl_fuzz_<name> (tests/fuzz/CMakeLists.txt, IRL_FUZZ=ON, clang);
//  - without it, the table is linked into fuzz_replay_test, which runs every file of
//    tests/fuzz/corpus/<name>/ and tests/fuzz/regressions/<name>/ through the same code.
//
// To add a reader: write a `Outcome Fuzz<Reader>(const std::uint8_t*, std::size_t)` below, add
// one line for it to kTargets, add its name to IRL_FUZZ_TARGETS in tests/fuzz/CMakeLists.txt,
// and give it a seed corpus in tests/fuzz/corpus/<name>/ (valid_* files must load, invalid_*
// files must be rejected) and, if useful, a dictionary tests/fuzz/dictionaries/<name>.dict.

#include "readers.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "irl/core/status.hpp"
#include "irl/host/io.hpp"
#include "irl/host/result.hpp"
#include "irl/mdp/mdp.hpp"
#include "irl/mdp/trajectory.hpp"
#include "irl/multi/interaction.hpp"

namespace irl::host::fuzz {
namespace {

constexpr std::string_view kMdpName = "mdp.json";
// The names the readers are given for the fuzzed bytes.
constexpr std::string_view kJsonFile = "fuzz.json";
constexpr std::string_view kCsvFile = "fuzz.csv";

// The MDP that weights, policies, demonstrations and transition features are checked against:
// 3 states, 2 actions, 2 features; state 2 has only action 0, and (0, 0) is stochastic.
constexpr std::string_view kFixedMdp =
    "{\"format\": \"irl-mdp/1\", \"states\": 3, \"actions\": 2, \"discount\": 0.9, \"features\": 2,"
    " \"transitions\": [[0, 0, 1, 0.5], [0, 0, 2, 0.5], [0, 1, 0, 1], [1, 0, 2, 1], [1, 1, 0, 1],"
    " [2, 0, 2, 1]],"
    " \"feature_map\": [[2, 0, 0, 1], [0, 1, 1, -0.5]]}";

const HostMdp& FixedMdp() {
  static const std::unique_ptr<HostMdp> mdp = [] {
    Result<std::unique_ptr<HostMdp>> parsed = ParseMdp(kFixedMdp, kMdpName);
    if (!parsed) {
      std::fprintf(stderr, "the fixed MDP of readers.cpp does not load: %s\n", parsed.error().Message().c_str());
      std::abort();
    }
    return std::move(parsed).value();
  }();
  return *mdp;
}

std::string_view Text(const std::uint8_t* data, std::size_t size) {
  return size == 0 ? std::string_view() : std::string_view(reinterpret_cast<const char*>(data), size);
}

/// Adds to `outcome.violation` what is wrong, if anything, with an Error that `what` returned
/// for the file `file`.
void CheckError(const Error& error, std::string_view file, std::string_view what, Outcome& outcome) {
  const std::string message = error.Message();
  std::string problem;
  if (error.file != file) {
    problem = "the error names the file \"" + error.file + "\", not \"" + std::string(file) + "\"";
  } else if (error.problem.empty()) {
    problem = "the error has no problem";
  } else if (message.find_first_of("\r\n") != std::string::npos) {
    problem = "the message has a line break";
  } else if (std::any_of(message.begin(), message.end(), [](char c) {
               const auto byte = static_cast<unsigned char>(c);
               return byte < 0x20 || byte == 0x7f;
             })) {
    // The readers quote the input's bytes printably, so that a message cannot carry terminal
    // control sequences from a file.
    problem = "the message has a control character";
  }
  if (!problem.empty()) outcome.violation += std::string(what) + ": " + problem + " (" + message + "); ";
}

/// The reader's result: `loaded`, or the checked Error in `message`.
template <class T>
Outcome Read(const Result<T>& result, std::string_view file, std::string_view what) {
  Outcome outcome;
  outcome.loaded = result.ok();
  if (!result.ok()) {
    outcome.message = result.error().Message();
    CheckError(result.error(), file, what, outcome);
  }
  return outcome;
}

/// A follow-up check may pass or fail, but a failure must be a well-formed Error about `file`.
void FollowUp(const Result<void>& result, std::string_view file, std::string_view what, Outcome& outcome) {
  if (!result.ok()) CheckError(result.error(), file, what, outcome);
}

/// The same double, telling 0 from -0.
bool Same(double a, double b) { return a == b && std::signbit(a) == std::signbit(b); }

bool SameList(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!Same(a[i], b[i])) return false;
  }
  return true;
}

// ---- MDP ---------------------------------------------------------------------------------------

/// Everything FormatMdp writes: sizes, discount, every row's successors in slot order, the
/// features (0 and -0 alike, since zeros are not written) and the initial distribution.
bool SameMdp(const MdpView& a, const MdpView& b) {
  if (a.num_states() != b.num_states() || a.num_actions() != b.num_actions() ||
      a.num_features() != b.num_features() || !Same(a.discount, b.discount)) {
    return false;
  }
  for (std::int32_t s = 0; s < a.num_states(); ++s) {
    if (!Same(a.initial[static_cast<std::size_t>(s)], b.initial[static_cast<std::size_t>(s)])) return false;
    for (std::int32_t x = 0; x < a.num_actions(); ++x) {
      if (a.SuccessorCount(s, x) != b.SuccessorCount(s, x)) return false;
      for (int k = 0; k < a.SuccessorCount(s, x); ++k) {
        if (a.Next(s, x, k) != b.Next(s, x, k) || !Same(a.Probability(s, x, k), b.Probability(s, x, k))) return false;
      }
      for (std::int32_t f = 0; f < a.num_features(); ++f) {
        if (a.Feature(s, x, f) != b.Feature(s, x, f)) return false;
      }
    }
  }
  return true;
}

Outcome FuzzMdp(const std::uint8_t* data, std::size_t size) {
  constexpr std::string_view kFile = kJsonFile;
  const Result<std::unique_ptr<HostMdp>> mdp = ParseMdp(Text(data, size), kFile);
  Outcome outcome = Read(mdp, kFile, "ParseMdp");
  if (!mdp) return outcome;
  if (ValidateMdp((*mdp)->view()) != Status::kOk) outcome.violation += "ParseMdp returned an invalid MDP; ";
  const std::string text = FormatMdp((*mdp)->view());
  const Result<std::unique_ptr<HostMdp>> again = ParseMdp(text, "formatted.json");
  if (!again) {
    outcome.violation += "FormatMdp wrote a file ParseMdp rejects: " + again.error().Message() + "; ";
  } else if (!SameMdp((*mdp)->view(), (*again)->view())) {
    outcome.violation += "FormatMdp wrote a file that reads back to a different MDP; ";
  }
  return outcome;
}

// ---- Weights -----------------------------------------------------------------------------------

Outcome FuzzWeights(const std::uint8_t* data, std::size_t size) {
  constexpr std::string_view kFile = kJsonFile;
  const Result<std::vector<double>> weights = ParseWeights(Text(data, size), kFile);
  Outcome outcome = Read(weights, kFile, "ParseWeights");
  if (!weights) return outcome;
  FollowUp(CheckWeightsMatch(*weights, kFile, FixedMdp().view(), kMdpName), kFile, "CheckWeightsMatch", outcome);
  const Result<std::vector<double>> again = ParseWeights(FormatWeights(*weights), "formatted.json");
  if (!again) {
    outcome.violation += "FormatWeights wrote a file ParseWeights rejects: " + again.error().Message() + "; ";
  } else if (!SameList(*weights, *again)) {
    outcome.violation += "FormatWeights wrote a file that reads back to different weights; ";
  }
  return outcome;
}

// ---- Policies ----------------------------------------------------------------------------------

Outcome FuzzPolicy(const std::uint8_t* data, std::size_t size) {
  constexpr std::string_view kFile = kJsonFile;
  const Result<Policy> policy = ParsePolicy(Text(data, size), kFile);
  Outcome outcome = Read(policy, kFile, "ParsePolicy");
  if (!policy) return outcome;
  FollowUp(CheckPolicyMatches(*policy, kFile, FixedMdp().view(), kMdpName), kFile, "CheckPolicyMatches", outcome);
  // Written with values, as `irl solve` does; the reader ignores them.
  constexpr std::array<double, 3> kValues = {1.5, -0.25, 0.0};
  const Result<Policy> again = ParsePolicy(FormatPolicy(*policy, kValues), "formatted.json");
  if (!again) {
    outcome.violation += "FormatPolicy wrote a file ParsePolicy rejects: " + again.error().Message() + "; ";
  } else if (again->num_actions != policy->num_actions || again->actions != policy->actions ||
             !SameList(again->probabilities, policy->probabilities)) {
    outcome.violation += "FormatPolicy wrote a file that reads back to a different policy; ";
  }
  return outcome;
}

// ---- Demonstrations ----------------------------------------------------------------------------

bool SameDemonstrations(const Demonstrations& a, const Demonstrations& b) {
  const TrajectoryStorage& x = *a.trajectories;
  const TrajectoryStorage& y = *b.trajectories;
  if (x.size() != y.size() || a.trajectory_ids != b.trajectory_ids) return false;
  for (std::int32_t i = 0; i < x.size(); ++i) {
    if (x.Agent(i) != y.Agent(i)) return false;
    const std::span<const Step> p = x.Trajectory(i);
    const std::span<const Step> q = y.Trajectory(i);
    if (p.size() != q.size()) return false;
    for (std::size_t t = 0; t < p.size(); ++t) {
      if (p[t].state != q[t].state || p[t].action != q[t].action) return false;
    }
  }
  return true;
}

Outcome FuzzDemonstrations(const std::uint8_t* data, std::size_t size) {
  constexpr std::string_view kFile = kCsvFile;
  const Result<Demonstrations> demonstrations = ParseDemonstrations(Text(data, size), kFile);
  Outcome outcome = Read(demonstrations, kFile, "ParseDemonstrations");
  if (!demonstrations) return outcome;
  if (!demonstrations->trajectories) return Outcome{true, "", "ParseDemonstrations returned no trajectory set"};
  FollowUp(CheckDemonstrationsMatch(*demonstrations, kFile, FixedMdp().view(), kMdpName), kFile,
           "CheckDemonstrationsMatch", outcome);
  const std::string text = FormatDemonstrations(*demonstrations->trajectories, demonstrations->trajectory_ids);
  const Result<Demonstrations> again = ParseDemonstrations(text, "formatted.csv");
  if (!again) {
    outcome.violation +=
        "FormatDemonstrations wrote a file ParseDemonstrations rejects: " + again.error().Message() + "; ";
  } else if (!again->trajectories || !SameDemonstrations(*demonstrations, *again)) {
    outcome.violation += "FormatDemonstrations wrote a file that reads back to different trajectories; ";
  }
  return outcome;
}

// ---- Transition features -----------------------------------------------------------------------

Outcome FuzzTransitionFeatures(const std::uint8_t* data, std::size_t size) {
  constexpr std::string_view kFile = kJsonFile;
  const MdpView mdp = FixedMdp().view();
  const Result<TransitionFeatureFile> file = ParseTransitionFeatures(Text(data, size), kFile, mdp, kMdpName);
  Outcome outcome = Read(file, kFile, "ParseTransitionFeatures");
  if (!file) return outcome;
  // No writer: check what the reader promises about the value instead.
  if (!file->model || file->model->CheckAgainst(mdp) != Status::kOk) {
    outcome.violation += "ParseTransitionFeatures returned a model that does not fit the MDP; ";
  }
  if (file->names.empty() || file->names.size() > 64 ||
      (!file->positions.empty() && file->positions.size() != 2 * static_cast<std::size_t>(mdp.num_states())) ||
      !std::isfinite(file->nearby_radius) || file->nearby_radius < 0.0) {
    outcome.violation += "ParseTransitionFeatures returned names, positions or a radius it should reject; ";
  }
  return outcome;
}

// ---- Interaction -------------------------------------------------------------------------------

Outcome FuzzInteraction(const std::uint8_t* data, std::size_t size) {
  constexpr std::string_view kFile = kJsonFile;
  const Result<InteractionFile> file = ParseInteraction(Text(data, size), kFile);
  Outcome outcome = Read(file, kFile, "ParseInteraction");
  if (!file) return outcome;
  const Result<InteractionFile> again = ParseInteraction(FormatInteraction(*file), kFile);
  if (!again || again->agents != file->agents || again->place != file->place || again->length != file->length ||
      !Same(again->completion, file->completion) || again->strategy_names != file->strategy_names ||
      again->strategy_offsets != file->strategy_offsets || again->strategy_actions != file->strategy_actions ||
      !SameList(again->payoffs, file->payoffs) || again->equilibrium != file->equilibrium) {
    outcome.violation += "FormatInteraction does not read back to the same file; ";
  }
  const MdpView mdp = FixedMdp().view();
  const std::vector<MdpView> mdps(static_cast<std::size_t>(file->agents), mdp);
  const std::vector<std::string> names(mdps.size(), std::string(kMdpName));
  const Result<void> fits = CheckInteractionMatches(*file, kFile, mdps, names);
  FollowUp(fits, kFile, "CheckInteractionMatches", outcome);
  if (fits && ValidateInteraction(file->model(), mdps) != Status::kOk) {
    outcome.violation += "CheckInteractionMatches accepted a model the core refuses; ";
  }
  // The game's equilibria, where the enumeration is small enough for a fuzzer's time.
  double profiles = 1.0;
  for (std::int32_t i = 0; i < file->agents; ++i) profiles *= static_cast<double>(file->strategy_names.size());
  if (profiles <= 4096.0) {
    std::int32_t count = 0;
    const Status found = FindPureEquilibria(file->model().game, file->agents, {}, &count);
    if (found != Status::kOk && found != Status::kCapacityExceeded) {
      outcome.violation += "FindPureEquilibria refused a game the reader accepted; ";
    }
  }
  return outcome;
}

// One line per reader; the name is the binary's suffix and the corpus directory's name.
constexpr std::array<Target, 6> kTargets = {{
    {"mdp", kJsonFile, FuzzMdp},
    {"weights", kJsonFile, FuzzWeights},
    {"policy", kJsonFile, FuzzPolicy},
    {"demonstrations", kCsvFile, FuzzDemonstrations},
    {"transition_features", kJsonFile, FuzzTransitionFeatures},
    {"interaction", kJsonFile, FuzzInteraction},
}};

}  // namespace

std::span<const Target> Targets() { return kTargets; }

const Target* FindTarget(std::string_view name) {
  for (const Target& target : kTargets) {
    if (target.name == name) return &target;
  }
  return nullptr;
}

}  // namespace irl::host::fuzz

#if defined(IRL_FUZZ_TARGET)
// The libFuzzer entry point of irl_fuzz_<IRL_FUZZ_TARGET>.

#define IRL_FUZZ_STRINGIFY_(x) #x
#define IRL_FUZZ_STRINGIFY(x) IRL_FUZZ_STRINGIFY_(x)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using irl::host::fuzz::Outcome;
  using irl::host::fuzz::Target;
  static const Target* const target = [] {
    const Target* found = irl::host::fuzz::FindTarget(IRL_FUZZ_STRINGIFY(IRL_FUZZ_TARGET));
    if (found == nullptr) {
      std::fprintf(stderr, "no fuzz target named \"%s\" in readers.cpp\n", IRL_FUZZ_STRINGIFY(IRL_FUZZ_TARGET));
      std::abort();
    }
    return found;
  }();
  const Outcome outcome = target->run(data, size);
  if (!outcome.violation.empty()) {
    std::fprintf(stderr, "irl_fuzz_%s: %s\n", IRL_FUZZ_STRINGIFY(IRL_FUZZ_TARGET), outcome.violation.c_str());
    __builtin_trap();
  }
  return 0;
}
#endif
