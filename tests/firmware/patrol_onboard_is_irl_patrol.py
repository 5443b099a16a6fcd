#!/usr/bin/env python3
"""The firmware's patrol observer decides what `irl patrol` decides on the same attempt.

Runs the firmware program (lean workspaces, the model in constant tables, the log embedded) and
`irl patrol --no-clock` on the attempt its log comes from (its seed, observability and 2-second
steps, as the program reports them: seed 7, 0.5, 180 s), the host's observer with its default
workspaces, the model built in RAM and its two-thread pool, twice: with `--method mirl-star-int`,
whose learned weights and omega must be the firmware's to the bit, with the same equilibrium and
start step; and with `--method mhdem-int` (multi-agent Hidden Data EM, Blocked Gibbs, the
equilibrium learned), whose weights and equilibrium posterior must be the firmware's second
learner's to the bit, with the same equilibrium; and with `--method mirl-star-t-int`, whose
transition function, learned from the same observations at its first decision, must have the
firmware's feature probabilities to the bit and its error model.

usage: patrol_onboard_is_irl_patrol.py IRL PROGRAM
"""
import json
import struct
import subprocess
import sys


def bits(x):
    return "0x%016x" % struct.unpack("<Q", struct.pack("<d", x))[0]


def main():
    irl, program = sys.argv[1], sys.argv[2]
    firmware = json.loads(subprocess.run([program], check=True, capture_output=True, text=True).stdout)
    log = firmware["log"]  # the attempt the embedded log comes from

    def irl_patrol(method, *extra):
        return json.loads(subprocess.run(
            [irl, "patrol", "--map", "small", "--method", method,
             "--observe", str(2 * log["steps"]), "--observability", str(log["observability"]),
             "--seed", str(log["seed"]), "--no-clock", "--quiet", *extra],
            check=True, capture_output=True, text=True).stdout)

    host = irl_patrol("mirl-star-int")
    em = irl_patrol("mhdem-int")
    # The firmware learns one transition function from both patrollers' steps.
    learned_t = irl_patrol("mirl-star-t-int", "--shared-transitions")
    failures = []

    def same(what, a, b):
        if a != b:
            failures.append("%s: irl patrol %s, firmware %s" % (what, a, b))

    same("status", "ok", firmware["status"])
    same("weights (bits)", [[bits(x) for x in agent] for agent in host["weights"]], firmware["weights_bits"])
    same("omega (bits)", [bits(x) for x in host["omega"]], firmware["omega_bits"])
    same("equilibrium", host["equilibrium"], firmware["equilibrium"])
    same("start step", host["start_step"], firmware["start_step"])
    same("observed steps", host["observed_steps"], firmware["log"]["observed_steps"])
    same("mhdem-int weights (bits)", [[bits(x) for x in agent] for agent in em["weights"]],
         firmware["hidden_data_em_weights_bits"])
    same("mhdem-int posterior (bits)", [bits(x) for x in em["omega"]], firmware["hidden_data_em_posterior_bits"])
    same("mhdem-int equilibrium", em["equilibrium"], firmware["hidden_data_em_equilibrium"])
    same("mirl-star-t-int decisions (one: its T is learned from the firmware's log)", 1, learned_t["plans"])
    for agent in range(2):
        same("mirl-star-t-int feature probabilities of patroller %d (bits)" % agent,
             [bits(x) for x in learned_t["feature_probabilities"][agent]], firmware["feature_probabilities_bits"])
        same("mirl-star-t-int error model of patroller %d" % agent, learned_t["error_model"][agent],
             firmware["transitions"]["error_model"])
    if failures:
        print("\n".join(failures))
        return 1
    print("the firmware's weights, omega, equilibrium %s and start step %d are irl patrol's mirl-star-int's;"
          % (firmware["equilibrium"], firmware["start_step"]))
    print("its Hidden Data EM weights, posterior and equilibrium %s are irl patrol's mhdem-int's;"
          % (firmware["hidden_data_em_equilibrium"],))
    print("its transition function (error model %s) is that of irl patrol's mirl-star-t-int --shared-transitions"
          % (firmware["transitions"]["error_model"],))
    return 0


if __name__ == "__main__":
    sys.exit(main())
