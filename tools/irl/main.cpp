// The `irl` command-line program: solve, sample, evaluate, learn, learn-transitions and example
// on the file formats of docs/formats.md. Results go to standard output (or --out), progress and
// a one-line summary to standard error (--quiet: errors only). Bad input of any kind ends with
// status 2 and one line on standard error; nothing escapes main.
//
// Flags are spelled alike in every subcommand: --mdp, --demos, --weights, --out, --seed,
// --hidden-states, --quiet, --progress-interval. Two earlier spellings still work and are left
// out of --help: --hide-states (sample) and --mstep (learn).

#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <type_traits>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "irl/host/learners.hpp"
#include "irl/version.hpp"

namespace {

/// The message with line breaks turned into spaces, so that an error is one line.
std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

constexpr const char* kExampleSetup = "  irl example --out ex\n";

/// --quiet on every subcommand; --progress-interval on those that report progress.
void AddVerbosity(CLI::App* command, irl::tools::Verbosity& verbosity, bool progress) {
  command->add_flag("--quiet", verbosity.quiet,
                    progress ? "print nothing on standard error but errors (no progress lines, no summary)"
                             : "print nothing on standard error but errors (no summary line)");
  if (progress) {
    command->add_option("--progress-interval", verbosity.progress_interval,
                        "least seconds between two progress lines on standard error (default 1; 0: a line at every "
                        "EM iteration, chunk or stage, and a still-running line at most once a second)")
        ->check(CLI::NonNegativeNumber);
  }
}

/// An older spelling of an option, accepted but not listed in --help; it writes the same value.
template <class T>
void AddHiddenAlias(CLI::App* command, const std::string& name, T& target) {
  CLI::Option* alias = command->add_option(name, target)->group("");
  if constexpr (!std::is_same_v<T, std::string>) alias->delimiter(',');
}

int Run(int argc, char** argv) {
  CLI::App app{"Onboard IRL: learn reward weights (and transition functions) from demonstrations with\n"
               "hidden steps; solve, sample and evaluate MDPs given as irl-mdp/1 JSON files.\n"
               "Results are written as JSON or CSV to standard output (or --out FILE); progress\n"
               "goes to standard error. Bad input ends with exit status 2 and a one-line message.",
               "irl"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("irl ") + irl::kVersion);

  irl::tools::SolveOptions solve;
  CLI::App* solve_cmd = app.add_subcommand(
      "solve", "Optimal policy and values for a reward R(s, a) = sum_k w_k phi_k(s, a).");
  solve_cmd->add_option("--mdp", solve.mdp, "MDP file (irl-mdp/1 JSON)")->required();
  solve_cmd->add_option("--weights", solve.weights, "reward weights file {\"weights\": [...]}")->required();
  solve_cmd->add_flag("--soft", solve.soft,
                      "soft (maximum-entropy) value iteration: the policy is the states x actions matrix "
                      "of probabilities; without it, one optimal action per state");
  solve_cmd->add_option("--out", solve.out, "write {\"policy\": [...], \"values\": [...]} here, not to stdout");
  AddVerbosity(solve_cmd, solve.verbosity, false);
  solve_cmd->footer(std::string("Example:\n") + kExampleSetup +
                    "  irl solve --mdp ex/mdp.json --weights ex/weights.json --out ex/policy.json\n"
                    "  irl solve --mdp ex/mdp.json --weights ex/weights.json --soft");

  irl::tools::SampleOptions sample;
  CLI::App* sample_cmd = app.add_subcommand(
      "sample", "Demonstrations CSV sampled from the optimal or the soft policy, with some states hidden.");
  sample_cmd->add_option("--mdp", sample.mdps, "MDP file (irl-mdp/1 JSON); with --interaction one per agent, or one for all")
      ->required()
      ->allow_extra_args(false);
  sample_cmd->add_option("--weights", sample.weights_files, "true reward weights file; with --interaction one per agent, or one for all")
      ->required()
      ->allow_extra_args(false);
  sample_cmd->add_option("--interaction", sample.interaction,
                         "interaction file (irl-interaction/1 JSON): sample joint trajectories of its agents, who play "
                         "its equilibrium at interactions");
  sample_cmd->add_option("--trajectories", sample.trajectories, "number of trajectories (at least 1)")->required();
  sample_cmd->add_option("--length", sample.length,
                         "steps per trajectory (at least 1); an episode that reaches a terminal state ends there")
      ->required();
  sample_cmd->add_option("--expert", sample.expert,
                         "whose actions: optimal (the optimal policy's, default) or soft (drawn from the maximum-"
                         "entropy policy that irl solve --soft prints, as a person's would vary)");
  std::string seed;
  sample_cmd->add_option("--seed", seed, "seed of the generator, an integer in [0, 2^64); the same seed gives the same file")
      ->required();
  sample_cmd
      ->add_option("--hidden-states", sample.hide_states,
                   "comma-separated states in which the agent cannot be seen: state and action are left empty there")
      ->delimiter(',');
  AddHiddenAlias(sample_cmd, "--hide-states", sample.hide_states);
  sample_cmd->add_option("--out", sample.out, "write the CSV here, not to stdout");
  AddVerbosity(sample_cmd, sample.verbosity, true);
  sample_cmd->footer(std::string("Example:\n") + kExampleSetup +
                     "  irl sample --mdp ex/mdp.json --weights ex/weights.json --trajectories 10 "
                     "--length 20 --seed 1 --hidden-states 11,12,13 --out ex/demos.csv");

  irl::tools::EvaluateOptions evaluate;
  CLI::App* evaluate_cmd = app.add_subcommand(
      "evaluate", "Inverse learning error (ILE) and learned behaviour accuracy (LBA) of a learned "
                  "reward or policy against the true reward.");
  evaluate_cmd->add_option("--mdp", evaluate.mdp, "MDP file (irl-mdp/1 JSON)")->required();
  evaluate_cmd->add_option("--true-weights", evaluate.true_weights, "true reward weights file")->required();
  CLI::Option* learned = evaluate_cmd->add_option(
      "--learned-weights", evaluate.learned_weights,
      "learned reward weights file; its optimal policy is evaluated");
  CLI::Option* policy = evaluate_cmd->add_option(
      "--policy", evaluate.policy,
      "policy file {\"policy\": [a0, a1, ...]} or {\"policy\": [[p..], ...]}, e.g. irl solve output");
  learned->excludes(policy);
  policy->excludes(learned);
  evaluate_cmd->add_option("--out", evaluate.out, "write {\"ile\": x, \"lba\": y} here, not to stdout");
  AddVerbosity(evaluate_cmd, evaluate.verbosity, false);
  evaluate_cmd->footer(std::string("Example:\n") + kExampleSetup +
                       "  irl evaluate --mdp ex/mdp.json --true-weights ex/weights.json "
                       "--learned-weights ex/weights.json\n"
                       "  irl solve --mdp ex/mdp.json --weights ex/weights.json --soft --out ex/soft.json\n"
                       "  irl evaluate --mdp ex/mdp.json --true-weights ex/weights.json --policy ex/soft.json");

  irl::tools::LearnOptions learn;
  CLI::App* learn_cmd = app.add_subcommand(
      "learn", "Learn reward weights from demonstrations (hidden steps are empty CSV cells).");
  learn_cmd->add_option("--mdp", learn.mdps, "MDP file (irl-mdp/1 JSON); its reward is what is learned; with "
                                             "--interaction one per agent, or one for all")
      ->required()
      ->allow_extra_args(false);
  learn_cmd->add_option("--demos", learn.demos, "demonstrations CSV (agent,traj,t,state,action); without --interaction "
                                                "all agents' trajectories are taken as one expert's")
      ->required();
  learn_cmd->add_option("--interaction", learn.interaction,
                        "interaction file (irl-interaction/1 JSON): learn each of its agents from the joint "
                        "trajectories (rows with the same traj), with mirl-star, mirl-star-ne or mirl-star-int");
  learn_cmd->add_flag("--trace", learn.trace, "mirl-star-int: add the omega of each iteration and its entropy");
  // The choices and their descriptions come from the learner registry (irl/host/learners.hpp).
  std::string algorithm_help = "the learner:";
  for (const irl::host::LearnerEntry& e : irl::host::kLearners) {
    algorithm_help += std::string(" ") + std::string(e.name) + " (" + std::string(e.summary) + ");";
  }
  algorithm_help += " with --interaction:";
  for (const irl::host::MultiLearnerEntry& e : irl::host::kMultiLearners) {
    algorithm_help += std::string(" ") + std::string(e.name) + " (" + std::string(e.summary) + ");";
  }
  algorithm_help.back() = '.';
  std::vector<std::string> algorithm_names = irl::host::NamesOf(irl::host::kLearners);
  for (const std::string& name : irl::host::NamesOf(irl::host::kMultiLearners)) algorithm_names.push_back(name);
  learn_cmd->add_option("--algorithm", learn.algorithm, algorithm_help)
      ->required()
      ->check(CLI::IsMember(algorithm_names));
  std::string m_step_help = "how the MaxEnt dual is minimised (maxent, maxent-drop; the hdem M-step):";
  for (const irl::host::MStepEntry& e : irl::host::kMSteps) {
    m_step_help += std::string(" ") + std::string(e.name) + " (" + std::string(e.summary) +
                   (e.for_maxent ? "" : "; hdem only") + ");";
  }
  m_step_help.back() = '.';
  learn_cmd->add_option("--m-step", learn.m_step, m_step_help)
      ->check(CLI::IsMember(irl::host::NamesOf(irl::host::kMSteps)));
  AddHiddenAlias(learn_cmd, "--mstep", learn.m_step);
  learn_cmd->add_option("--sgd-policy", learn.sgd_policy,
                        "the sgd M-steps' soft-max policy: time-indexed (finite-horizon, default; each refresh costs "
                        "one sweep per step of the longest trajectory) or stationary (discounted, as in the "
                        "dissertation; each refresh costs soft value iteration's sweeps, independent of the length)");
  learn_cmd->add_option("--policy", learn.policy,
                        "the learner's model: time-indexed (finite horizon, a soft-max policy per step to go, the "
                        "default) or stationary (discounted with the MDP's discount, infinite horizon, one policy: S x A "
                        "of memory instead of L x S x A); maxent, maxent-drop and the hdem algorithms (whose sgd "
                        "M-steps then use the stationary policy too); irl-star is stationary");
  std::string learn_seed = "1";
  learn_cmd->add_option("--seed", learn_seed, "seed of the random starting weights and of the Gibbs chains; with --interaction, of the joint projections (default 1)");
  learn_cmd->add_option("--max-seconds", learn.max_seconds,
                        "stop at this time and return the best weights so far (termination \"deadline\"); 0: no limit");
  learn_cmd->add_option("--restarts", learn.restarts, "Hidden Data EM runs from random weights; the highest-entropy is kept");
  learn_cmd->add_option("--l2", learn.l2,
                        "precision of a Gaussian prior on the weights (1 / variance), for maxent, maxent-drop and "
                        "the hdem algorithms: it keeps the weights finite when the demonstrations come from a "
                        "deterministic expert, and its pull fades as demonstrations accumulate; 0: none")
      ->capture_default_str();
  learn_cmd->add_option("--hidden-states", learn.hidden_states,
                        "comma-separated states where a hidden agent can be (the occluded states); IRL* observes the rest")
      ->delimiter(',');
  learn_cmd->add_option("--out", learn.out, "write the JSON result here, not to stdout");
  AddVerbosity(learn_cmd, learn.verbosity, true);
  learn_cmd->footer(std::string("Example:\n") + kExampleSetup +
                    "  irl sample --mdp ex/mdp.json --weights ex/weights.json --trajectories 20 --length 15 "
                    "--seed 1 --hidden-states 11,12,13 --out ex/demos.csv\n"
                    "  irl learn --mdp ex/mdp.json --demos ex/demos.csv --algorithm hdem-exact --hidden-states 11,12,13 "
                    "--restarts 5 --out ex/learned.json\n"
                    "  irl evaluate --mdp ex/mdp.json --true-weights ex/weights.json --learned-weights ex/learned.json\n"
                    "Progress (restart, EM iteration) goes to standard error about once a second; --quiet stops it.");

  irl::tools::LearnTransitionsOptions transitions;
  CLI::App* transitions_cmd = app.add_subcommand(
      "learn-transitions",
      "Learn an agent's transition function from demonstrations with hidden steps: the probabilities of "
      "its transition features (maximum entropy, chapter 5) and the error model of its unintended moves.");
  transitions_cmd->add_option("--mdp", transitions.mdp,
                              "MDP file (irl-mdp/1 JSON): states, actions, features and discount; its transitions "
                              "only say which actions are applicable")
      ->required();
  transitions_cmd->add_option("--demos", transitions.demos, "demonstrations CSV (agent,traj,t,state,action)")
      ->required();
  transitions_cmd->add_option("--features", transitions.features,
                              "transition-features file (irl-transition-features/1 JSON): intended outcome and "
                              "features of every applicable state-action")
      ->required();
  transitions_cmd->add_option("--method", transitions.method,
                              "exact (penalty method on the squared Lagrangian, default) or bernstein (the "
                              "Bernstein-polynomial geometric program)");
  transitions_cmd->add_option("--error-model", transitions.error_model,
                              "where a failed transition goes: auto (the most likely on the data, default), stop, "
                              "other-actions, nearby (needs positions in the features file), uniform");
  transitions_cmd->add_option("--out-mdp", transitions.out_mdp,
                              "write the MDP with the learned transition function here (Eq. 5.6), for irl learn");
  transitions_cmd->add_option("--out", transitions.out, "write the JSON result here, not to stdout");
  AddVerbosity(transitions_cmd, transitions.verbosity, true);
  transitions_cmd->footer(
      std::string("Example (irl example also writes ex/features.json, the gridworld's transition features):\n") +
      kExampleSetup +
      "  irl sample --mdp ex/mdp.json --weights ex/weights.json --trajectories 200 --length 20 --seed 1 "
      "--hidden-states 11,12,13 --out ex/demos.csv\n"
      "  irl learn-transitions --mdp ex/mdp.json --demos ex/demos.csv --features ex/features.json "
      "--out-mdp ex/learned_mdp.json\n"
      "  irl learn --mdp ex/learned_mdp.json --demos ex/demos.csv --algorithm hdem-exact --hidden-states 11,12,13\n"
      "Prints {\"probabilities\": [...], \"error_model\": \"stop\", \"log_likelihoods\": {\"stop\": x, ...}, "
      "\"constraints\": n, \"seconds\": t}; a log-likelihood is null when the model cannot explain an observed "
      "move.");

  irl::tools::ExampleOptions example;
  CLI::App* example_cmd = app.add_subcommand(
      "example", "Write the built-in example, a 5 x 5 gridworld with a goal and hazards, as "
                 "DIR/mdp.json, DIR/weights.json (the true reward) and DIR/features.json (its transition "
                 "features, for learn-transitions); and the patrol map of two interacting patrollers as "
                 "DIR/patrol_mdp.json, DIR/patrol_weights.json and DIR/patrol_interaction.json (the hallway "
                 "game of Table 6.1), for learn --interaction.");
  example_cmd->add_option("--out", example.out, "directory to write to (created if missing)")->required();
  AddVerbosity(example_cmd, example.verbosity, false);
  example_cmd->footer(std::string("Example:\n") + kExampleSetup +
                      "  irl solve --mdp ex/mdp.json --weights ex/weights.json");

  irl::tools::PatrolCommandOptions patrol;
  std::string patrol_seed = "7";
  CLI::App* patrol_cmd = app.add_subcommand(
      "patrol", "Run one attempt of the patrol penetration task (chapter 7): two simulated patrollers walk the "
                "small map, the observer watches part of the hallway from its vantage point, learns their rewards "
                "(and transition functions) with --method or is given them, predicts them, plans a path on the "
                "time-extended MDP, waits and walks it. Prints one JSON object: goal_reached, detected, timed_out, "
                "mission_seconds, learning_seconds, lba, weights, ...");
  patrol_cmd->add_option("--map", patrol.map, "the map (small: 31 hallway cells, 124 patroller states)");
  patrol_cmd->add_option("--method", patrol.method,
                         "known-policy, known-r-t, known-r-70 (-80, -90, -95), random, mirl-star, mirl-star-ne, "
                         "mirl-star-int, fixed-t-70 (-80, -90, -95), mirl-star-t-int, dbn-em, hdem-gibbs, hdem-blocked, "
                         "hdem-ma-blocked, hdem-blocked-3 or mhdem-int (default mirl-star-int; docs/patrol.md)");
  patrol_cmd->add_option("--observe", patrol.observe, "seconds of observation before learning (default 180)")
      ->check(CLI::PositiveNumber);
  patrol_cmd->add_option("--observability", patrol.observability,
                         "fraction of the hallway the observer sees from its vantage point (default 0.5)")
      ->check(CLI::Range(0.0, 1.0));
  patrol_cmd->add_option("--seed", patrol_seed, "seed of the patrollers' run, the observer and the learner (default 7)");
  patrol_cmd->add_option("--time-limit", patrol.time_limit, "mission seconds before the attempt fails (default 1200)")
      ->check(CLI::PositiveNumber);
  patrol_cmd->add_option("--horizon", patrol.horizon, "steps of the time-extended MDP (default 60)")
      ->check(CLI::Range(1, 1000));
  patrol_cmd->add_option("--rollouts", patrol.rollouts, "joint projections averaged by the prediction (default 1)")
      ->check(CLI::Range(1, 100000));
  std::string patrol_cpu_scale = "1";
  patrol_cmd->add_option("--cpu-scale", patrol_cpu_scale,
                         "mission seconds charged per second of the observer's computing: a factor (default 1; larger "
                         "for a slower target) or a robot processor, cortex-m7 (600 MHz) or cortex-a72 (1.5 GHz), "
                         "whose factor for the method comes from the firmware program's measurements "
                         "(firmware_demo/README.md)");
  patrol_cmd->add_flag("--no-clock", patrol.no_clock,
                       "charge no mission time for computing, so that an attempt is the same on every machine");
  patrol_cmd->add_flag("--equilibrium-mixture", patrol.equilibrium_mixture,
                       "mirl-star-int (and fixed-t-*, mirl-star-t-int, dbn-em): draw each projection's equilibrium by "
                       "omega instead of predicting with the one of the largest omega");
  patrol_cmd->add_option("--start", patrol.start,
                         "when the observer leaves its vantage point: best (when the plan of the best discounted value "
                         "leaves, the default) or earliest (the first step at which leaving has a positive value)");
  patrol_cmd->add_option("--l2", patrol.l2,
                         "the Hidden Data EM methods: precision of the M-step's Gaussian prior on the weights "
                         "(default 0.03, chosen for the patrol's single observation; irl learn's is 3)")
      ->check(CLI::NonNegativeNumber);
  patrol_cmd->add_option("--search-iterations", patrol.search_iterations,
                         "the mIRL* methods (mirl-star, mirl-star-ne, mirl-star-int, fixed-t-*, mirl-star-t-int, dbn-em): most "
                         "Nelder-Mead iterations of the search (default 125, section 7.1.5's limit; 0: only its budget of "
                         "1500 evaluations)")
      ->check(CLI::NonNegativeNumber);
  patrol_cmd->add_option("--damaged-wheel", patrol.damaged_wheel,
                         "the second patroller's left wheel succeeds with this probability (section 7.3's damaged "
                         "wheel); both patrollers' transition functions then come from transition features, sound "
                         "wheels and navigation 0.98 and the floor 0.99 (without it both walk the map's 92.5 %)");
  patrol_cmd->add_flag("--shared-transitions", patrol.shared_transitions,
                       "mirl-star-t-int and known-r-t: learn one transition function from both patrollers' observed steps (as the "
                       "firmware program does) instead of one per patroller");
  patrol_cmd->add_option("--transition-prior", patrol.transition_prior,
                         "mirl-star-t-int and known-r-t: the Beta prior's pseudo-count on each seen success rate of "
                         "the transition features, the constraints weighed by their attempts (default 0.5; 0: the "
                         "dissertation's program, the rates as seen and the constraints weighed alike)")
      ->check(CLI::NonNegativeNumber);
  patrol_cmd->add_option("--dbn-candidates", patrol.dbn_candidates,
                         "dbn-em: the outcomes its table may give a state-action: all (every state, a full table, the "
                         "default) or neighbours (the states the map's actions lead to from it)");
  patrol_cmd->add_option("--picture", patrol.picture,
                         "draw the attempt as a PNG: the map, what the observer sees, the last forecast, the "
                         "patrollers' visits and the observer's walk");
  patrol_cmd->add_option("--observations", patrol.observations,
                         "write what the observer saw during its observation as a demonstrations CSV (one joint "
                         "trajectory, hidden steps empty), which irl learn reads");
  patrol_cmd->add_option("--out", patrol.out, "write the JSON here instead of standard output");
  patrol_cmd->add_option("--trials", patrol.trials,
                         "run N attempts, with seeds --seed to --seed + N - 1, and print their success rate with a 95 % "
                         "interval")
      ->check(CLI::Range(1, 1000000));
  patrol_cmd->add_option("--csv", patrol.csv,
                         "with --trials: one row per attempt, appended as each ends; an existing file with the same "
                         "settings is resumed, its attempts not run again");
  AddVerbosity(patrol_cmd, patrol.verbosity, true);
  patrol_cmd->footer("Example:\n  irl patrol --map small --method mirl-star-int --observe 180 --observability 0.5 --seed 7");

  app.footer(std::string("Example:\n") + kExampleSetup +
             "  irl solve --mdp ex/mdp.json --weights ex/weights.json\n"
             "Run irl SUBCOMMAND --help for the options of each subcommand.");

  const std::string first = argc > 1 ? argv[1] : "";
  if (!first.empty() && first[0] != '-' && first != "solve" && first != "sample" && first != "evaluate" &&
      first != "learn" && first != "learn-transitions" && first != "example" && first != "patrol") {
    std::cerr << "irl: unknown subcommand \"" << OneLine(first.substr(0, 40))
              << "\"; expected solve, sample, evaluate, learn, learn-transitions, example or patrol (see irl --help)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help or --version, printed to stdout
  } catch (const CLI::ParseError& e) {
    std::string where = "irl";
    for (const CLI::App* sub : app.get_subcommands()) where += " " + sub->get_name();
    std::cerr << "irl: " << OneLine(e.what()) << " (see " << where << " --help)\n";
    return 2;
  }

  if (solve_cmd->parsed()) irl::tools::RunSolve(solve);
  if (sample_cmd->parsed()) {
    sample.seed = irl::tools::ParseSeed(seed);
    if (sample.interaction.empty()) {
      if (sample.mdps.size() != 1 || sample.weights_files.size() != 1) {
        throw irl::tools::BadInput("--mdp, --weights: give one of each (several only with --interaction)");
      }
      sample.mdp = sample.mdps[0];
      sample.weights = sample.weights_files[0];
      irl::tools::RunSample(sample);
    } else {
      irl::tools::RunSampleJoint(sample);
    }
  }
  if (evaluate_cmd->parsed()) irl::tools::RunEvaluate(evaluate);
  if (learn_cmd->parsed()) {
    learn.seed = irl::tools::ParseSeed(learn_seed);
    learn.l2_given = learn_cmd->count("--l2") > 0;
    learn.m_step_given = learn_cmd->count("--m-step") + learn_cmd->count("--mstep") > 0;
    learn.policy_given = learn_cmd->count("--policy") > 0;
    learn.restarts_given = learn_cmd->count("--restarts") > 0;
    learn.sgd_policy_given = learn_cmd->count("--sgd-policy") > 0;
    learn.seed_given = learn_cmd->count("--seed") > 0;
    learn.hidden_states_given = learn_cmd->count("--hidden-states") > 0;
    if (learn.interaction.empty()) {
      if (learn.mdps.size() != 1) throw irl::tools::BadInput("--mdp: give one (several only with --interaction)");
      if (learn.trace) throw irl::tools::BadInput("--trace: only mirl-star-int, with --interaction, has a trace");
      learn.mdp = learn.mdps[0];
      irl::tools::RunLearn(learn);
    } else {
      irl::tools::RunLearnJoint(learn);
    }
  }
  if (transitions_cmd->parsed()) irl::tools::RunLearnTransitions(transitions);
  if (example_cmd->parsed()) irl::tools::RunExample(example);
  if (patrol_cmd->parsed()) {
    patrol.seed = irl::tools::ParseSeed(patrol_seed);
    patrol.l2_given = patrol_cmd->count("--l2") > 0;
    patrol.search_iterations_given = patrol_cmd->count("--search-iterations") > 0;
    patrol.transition_prior_given = patrol_cmd->count("--transition-prior") > 0;
    patrol.dbn_candidates_given = patrol_cmd->count("--dbn-candidates") > 0;
    patrol.damaged_wheel_given = patrol_cmd->count("--damaged-wheel") > 0;
    irl::tools::ParseCpuScale(patrol_cpu_scale, patrol);
    irl::tools::RunPatrol(patrol);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const irl::tools::BadInput& e) {
    std::cerr << "irl: " << OneLine(e.what()) << "\n";
    return 2;
  } catch (const irl::tools::Failure& e) {
    std::cerr << "irl: " << OneLine(e.what()) << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "irl: out of memory; the input is too large for this machine\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "irl: unexpected error: " << OneLine(e.what()) << "\n";
    return 1;
  } catch (...) {
    std::cerr << "irl: unexpected error\n";
    return 1;
  }
}
