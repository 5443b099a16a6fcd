// Transition-feature solvers (section 7.3.5, Fig. 7.19): the exact program (penalty method with
// BFGS on L') and the Bernstein geometric program (barrier Newton) at the dissertation's three
// sizes: 4 constraints on 4 features (one per action of the patroller), 124 on 9 features (one
// per state, 4 features each) and 496 on 12 features (one per state-action; there are only 495
// distinct 4-subsets of 12, so the last constraint has 3 features). The rates q come from 60
// simulated attempts per constraint, so the larger programs are inconsistent, as with real data,
// or (consistent = 1) are the exact products of the true probabilities.
// Issue goal at 496 constraints: exact under 10 ms, Bernstein under 0.5 ms, one core.

#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "irl/core/arena.hpp"
#include "irl/core/random.hpp"
#include "irl/dynamics/dynamics.hpp"

namespace {

using irl::FeatureBit;
using irl::FeatureConstraint;
using irl::TransitionFeatureMask;

struct Program {
  int features = 0;
  std::vector<FeatureConstraint> constraints;
};

Program MakeProgram(int constraints, bool consistent, std::uint64_t seed, int fixed_features = 0) {
  Program p;
  std::vector<TransitionFeatureMask> masks;
  if (fixed_features > 0) {
    // `constraints` sets spread evenly over the 4-subsets of `fixed_features` features (then
    // 3-subsets once the 4-subsets run out), so that only the number of constraints varies.
    p.features = fixed_features;
    std::vector<TransitionFeatureMask> all;
    for (int size : {4, 3}) {
      for (TransitionFeatureMask m = 1; m < irl::FeatureBit(p.features); ++m) {
        if (irl::FeatureCount(m) == size) all.push_back(m);
      }
    }
    std::size_t four_count = 0;
    for (const TransitionFeatureMask m : all) four_count += irl::FeatureCount(m) == 4 ? 1 : 0;
    const auto want = static_cast<std::size_t>(constraints);
    if (want <= four_count) {
      for (std::size_t i = 0; i < want; ++i) masks.push_back(all[i * four_count / want]);
    } else {
      masks.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(want < all.size() ? want : all.size()));
    }
  } else if (constraints == 4) {
    p.features = 4;  // left wheel, right wheel, navigation, floor
    masks = {FeatureBit(0) | FeatureBit(1) | FeatureBit(2) | FeatureBit(3),  // forward
             FeatureBit(1) | FeatureBit(2) | FeatureBit(3),                  // pivot left: right wheel
             FeatureBit(0) | FeatureBit(2) | FeatureBit(3),                  // pivot right: left wheel
             FeatureBit(3)};                                                 // stop
  } else {
    p.features = constraints <= 126 ? 9 : 12;
    for (TransitionFeatureMask m = 1; m < irl::FeatureBit(p.features) && static_cast<int>(masks.size()) < constraints;
         ++m) {
      if (irl::FeatureCount(m) == 4) masks.push_back(m);
    }
    for (TransitionFeatureMask m = 1; m < irl::FeatureBit(p.features) && static_cast<int>(masks.size()) < constraints;
         ++m) {
      if (irl::FeatureCount(m) == 3) masks.push_back(m);
    }
  }
  irl::Rng rng(seed);
  std::vector<double> truth(static_cast<std::size_t>(p.features));
  for (double& t : truth) t = 0.8 + 0.19 * rng.NextDouble();
  for (const TransitionFeatureMask m : masks) {
    const double q = irl::TransitionFeatureStorage::MaskProduct(m, truth);
    if (consistent) {
      p.constraints.push_back(FeatureConstraint{m, q * 1e6, 1e6});
      continue;
    }
    double successes = 0.0;
    for (int i = 0; i < 60; ++i) successes += rng.NextDouble() < q ? 1.0 : 0.0;
    if (successes >= 60.0) successes = 59.0;  // keep every constraint informative
    p.constraints.push_back(FeatureConstraint{m, successes, 60.0});
  }
  return p;
}

template <bool kExact, int kFixedFeatures = 0>
void BM_FeatureProbabilities(benchmark::State& state) {
  const Program program = MakeProgram(static_cast<int>(state.range(0)), state.range(1) != 0, 7, kFixedFeatures);
  const auto m = static_cast<std::int32_t>(program.constraints.size());
  std::vector<std::byte> memory(irl::ExactFeatureSolverWorkspace::Bytes(program.features, m) +
                                irl::BernsteinFeatureSolverWorkspace::Bytes(program.features, m) + 1024);
  irl::Arena arena(memory.data(), memory.size());
  irl::ExactFeatureSolverWorkspace exact;
  irl::BernsteinFeatureSolverWorkspace bernstein;
  if (exact.Create(arena, program.features, m) != irl::Status::kOk ||
      bernstein.Create(arena, program.features, m) != irl::Status::kOk) {
    state.SkipWithError("workspace");
    return;
  }
  std::vector<double> p(static_cast<std::size_t>(program.features));
  irl::FeatureProbabilitySummary summary;
  for (auto _ : state) {
    irl::Status status;
    if constexpr (kExact) {
      status = irl::SolveFeatureProbabilitiesExact(program.constraints, program.features, {}, exact, p, &summary);
    } else {
      status = irl::SolveFeatureProbabilitiesBernstein(program.constraints, program.features, {}, bernstein, p,
                                                       &summary);
    }
    if (status != irl::Status::kOk) {
      state.SkipWithError("solve failed");
      return;
    }
    benchmark::DoNotOptimize(p.data());
    benchmark::ClobberMemory();
  }
  state.counters["constraints"] = static_cast<double>(m);
  state.counters["features"] = program.features;
  state.counters["iterations"] = summary.iterations;
  state.counters["evaluations"] = summary.evaluations;
  state.counters["rounds"] = summary.outer_iterations;
  state.counters["converged"] = summary.termination == irl::Termination::kConverged ? 1.0 : 0.0;
  state.counters["residual"] = summary.constraint_residual;
  state.counters["constraints_per_second"] =
      benchmark::Counter(static_cast<double>(m), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ExactFeatureProbabilities(benchmark::State& state) { BM_FeatureProbabilities<true>(state); }
void BM_BernsteinFeatureProbabilities(benchmark::State& state) { BM_FeatureProbabilities<false>(state); }
// The same with 12 features throughout, so that only the number of constraints grows.
void BM_ExactFeatureProbabilities12(benchmark::State& state) { BM_FeatureProbabilities<true, 12>(state); }
void BM_BernsteinFeatureProbabilities12(benchmark::State& state) { BM_FeatureProbabilities<false, 12>(state); }

// Args: {constraints, consistent}. consistent = 1 uses q = the exact product (no sampling noise).
BENCHMARK(BM_ExactFeatureProbabilities)
    ->ArgNames({"constraints", "consistent"})
    ->ArgsProduct({{4, 124, 496}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BernsteinFeatureProbabilities)
    ->ArgNames({"constraints", "consistent"})
    ->ArgsProduct({{4, 124, 496}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);


// Twelve features whatever the number of constraints (12 = one per feature, 124, 496).
BENCHMARK(BM_ExactFeatureProbabilities12)
    ->ArgNames({"constraints", "consistent"})
    ->ArgsProduct({{12, 124, 496}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BernsteinFeatureProbabilities12)
    ->ArgNames({"constraints", "consistent"})
    ->ArgsProduct({{12, 124, 496}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
