#!/usr/bin/env bash
# The patrol task's success rates over methods, observation times and observabilities (R10, R13, R15):
# one `irl patrol --trials` per combination, each into its own resumable CSV, then one table.
#
#   patrol_sweep.sh IRL OUT_DIR [SEEDS] [METHODS] [OBSERVE_SECONDS] [OBSERVABILITIES] [EXTRA FLAGS...]
#
# Defaults: 40 seeds; known-policy random mirl-star mirl-star-int; 120 180 300 s; 0.25 0.5 0.75.
# Interrupted, it is run again with the same arguments and carries on where it stopped. The table
# (OUT_DIR/summary.csv, or summary-FLAGS.csv with extra flags, and standard output): method,
# observation, observability, attempts, goal reached, detected, timed out, success rate with its
# 95 % Wilson interval, mean LBA, mean learning seconds, and the extra flags. The extra flags also name each point's CSV and the
# summary, so that two sweeps that differ only in them (say --damaged-wheel 0.5 and 0.98) can
# share OUT_DIR; draw one or several summaries with tools/plot_patrol_sweep.py.
set -euo pipefail
irl="$1"
out="$2"
seeds="${3:-40}"
methods="${4:-known-policy random mirl-star mirl-star-int}"
observes="${5:-120 180 300}"
levels="${6:-0.25 0.5 0.75}"
shift $(( $# < 6 ? $# : 6 ))
mkdir -p "$out"
flags="$*"
tag="$(printf '%s' "$flags" | tr -c 'A-Za-z0-9.' '_')"
summary="$out/summary${tag:+-$tag}.csv"
echo "method,observe_seconds,observability,attempts,goal_reached,detected,timed_out,success_rate,ci_low,ci_high,mean_lba,mean_learning_seconds,flags" > "$summary"
for method in $methods; do
  for observe in $observes; do
    for level in $levels; do
      json="$("$irl" patrol --method "$method" --observe "$observe" --observability "$level" --trials "$seeds" --seed 1 \
        --csv "$out/$method-$observe-$level${tag:+-$tag}.csv" --quiet "$@")"
      /usr/bin/python3 - "$method" "$observe" "$level" "$json" "$flags" >> "$summary" <<'PY'
import json, sys
method, observe, level, text, flags = sys.argv[1:6]
d = json.loads(text)
lba = "" if d["mean_lba"] is None else str(d["mean_lba"])
print(",".join([method, observe, level, str(d["attempts"]), str(d["goal_reached"]), str(d["detected"]),
                str(d["timed_out"]), str(d["success_rate"]), str(d["success_ci95"][0]), str(d["success_ci95"][1]),
                lba, str(d["mean_learning_seconds"]), flags]))
PY
    done
  done
done
column -s, -t < "$summary"
