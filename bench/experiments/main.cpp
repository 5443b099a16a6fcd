// irl_experiment: the sweeps that reproduce the dissertation's figures (R1-R9, R16-R18 of
// docs/gallery/README.md), and l2, which measures the L2 weights and restart counts that the learners'
// defaults are chosen from. Each writes one CSV row per finished trial and resumes where it
// stopped; tools/plot_experiment.py turns a CSV into the figure.

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "sweeps.hpp"

namespace {

using irl::experiments::Experiments;
using irl::experiments::Flags;

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: irl_experiment EXPERIMENT [flags]\n"
               "       irl_experiment all [flags]     (every experiment, each to its default file)\n"
               "\n"
               "experiments:\n");
  for (const auto& e : Experiments()) {
    std::fprintf(out, "  %s  %-9s  %4d trials per point (--full: %d)\n", e.name, e.figure, e.default_trials,
                 e.full_trials);
  }
  std::fprintf(out,
               "\n"
               "flags:\n"
               "  --out FILE           results file (default %s/EXPERIMENT.csv)\n"
               "  --trials N           trials per experiment point\n"
               "  --full               the full-size trial counts above\n"
               "  --max-seconds S      start no trial after S seconds; rerun to resume\n"
               "  --seed S             seed of trial 0 (trial t uses S + t; default 1)\n"
               "  --threads N          worker threads (default 2)\n"
               "  --points A,B,...     the experiment points (trajectory or occluded-state counts, lengths,\n"
               "                       L2 weights)\n"
               "  --trial-delay-ms MS  pause before each trial (for testing interruption)\n"
               "\n"
               "experiment flags:\n",
               irl::experiments::DefaultOutputDirectory().c_str());
  for (const auto& e : Experiments()) std::fprintf(out, "  %s: %s\n", e.name, e.extra_flags);
  std::fprintf(out,
               "\n"
               "A results file gets one row per finished trial; trials already in it are skipped, so an\n"
               "interrupted sweep continues where it stopped. Exit status: 0 all trials done, 3 time limit\n"
               "reached (rerun to resume), 2 bad input or I/O error.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return 0;
  }
  // The common flags, and those of the named experiment (all of them for "all"): a flag of
  // another experiment is refused, not ignored.
  std::vector<std::string> value_flags = irl::experiments::CommonValueFlags();
  for (const std::string& f : irl::experiments::ExtraValueFlags()) {
    if (name == "all" || irl::experiments::TakesFlag(name, f)) value_flags.push_back(f);
  }
  Flags flags;
  std::string error = flags.Parse(argc, argv, 2, value_flags, irl::experiments::CommonBooleanFlags());
  if (!error.empty()) {
    std::fprintf(stderr, "irl_experiment: %s\n", error.c_str());
    return 2;
  }
  if (flags.Has("help")) {
    PrintUsage(stdout);
    return 0;
  }
  std::vector<std::string> names;
  if (name == "all") {
    if (flags.Has("out")) {
      std::fprintf(stderr, "irl_experiment: --out cannot be used with \"all\"\n");
      return 2;
    }
    for (const auto& e : Experiments()) names.emplace_back(e.name);
  } else {
    names.push_back(name);
  }
  irl::experiments::SweepOptions options;
  options.max_seconds = flags.Double("max-seconds", std::numeric_limits<double>::infinity(), 0.0,
                                     std::numeric_limits<double>::infinity(), &error);
  options.threads = static_cast<int>(flags.Int("threads", 2, 1, 64, &error));
  options.trial_delay_ms = static_cast<int>(flags.Int("trial-delay-ms", 0, 0, 600000, &error));
  if (!error.empty()) {
    std::fprintf(stderr, "irl_experiment: %s\n", error.c_str());
    return 2;
  }
  std::vector<irl::experiments::Sweep> sweeps(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!irl::experiments::MakeSweep(names[i], flags, &sweeps[i], &error)) {
      std::fprintf(stderr, "irl_experiment: %s\n", error.c_str());
      if (error.rfind("unknown experiment", 0) == 0) PrintUsage(stderr);
      return 2;
    }
  }
  const double budget = options.max_seconds;
  double used = 0.0;
  int status = 0;
  for (const irl::experiments::Sweep& sweep : sweeps) {
    irl::experiments::SweepOptions run = options;
    run.out = flags.String("out", irl::experiments::DefaultOutputDirectory() + "/" + sweep.name + ".csv");
    run.max_seconds = std::isinf(budget) ? budget : (budget > used ? budget - used : 0.0);
    irl::experiments::SweepReport report;
    const int code = irl::experiments::RunSweep(sweep, run, &report, &error);
    used += report.seconds;
    if (code == 2) {
      std::fprintf(stderr, "irl_experiment: %s\n", error.c_str());
      return 2;
    }
    if (code != 0) status = code;
  }
  return status;
}
