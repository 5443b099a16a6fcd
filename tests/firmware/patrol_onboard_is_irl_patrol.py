#!/usr/bin/env python3
"""The firmware's patrol observer decides what `irl patrol` decides on the same attempt.

Runs the firmware program (lean workspaces, the model in constant tables, the log embedded) and
`irl patrol --method mirl-star-int --no-clock` on the attempt its log comes from (its seed,
observability and 2-second steps, as the program reports them: seed 7, 0.5, 180 s), the host's
observer with its default workspaces and the model built in RAM, and requires the same learned
weights and omega to the bit, the same equilibrium and the same start step.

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
    host = json.loads(subprocess.run(
        [irl, "patrol", "--map", "small", "--method", "mirl-star-int",
         "--observe", str(2 * log["steps"]), "--observability", str(log["observability"]),
         "--seed", str(log["seed"]), "--no-clock", "--quiet"],
        check=True, capture_output=True, text=True).stdout)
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
    if failures:
        print("\n".join(failures))
        return 1
    print("the firmware's weights, omega, equilibrium %s and start step %d are irl patrol's"
          % (firmware["equilibrium"], firmware["start_step"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
