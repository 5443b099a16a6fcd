#!/usr/bin/env bash
# docs/examples/learn_from_file.cpp on the example gridworld, checked against the irl program:
#   learn_from_file_test.sh IRL_PROGRAM LEARN_FROM_FILE SCRATCH_DIR
set -euo pipefail
irl="$1"
program="$2"
work="$3"
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "learn_from_file: $*" >&2; exit 1; }

"$irl" example --out ex --quiet
"$irl" sample --mdp ex/mdp.json --weights ex/weights.json --trajectories 20 --length 15 --seed 1 \
  --hidden-states 11,12,13 --out ex/demos.csv --quiet
"$program" ex/mdp.json ex/demos.csv > out.txt
cat out.txt
[ "$(wc -l < out.txt)" -eq 2 ] || fail "expected two lines"
line="$(head -n 1 out.txt)"
[[ "$line" =~ ^weights:\ (-?[0-9]+\.[0-9]{4})\ (-?[0-9]+\.[0-9]{4})\ (-?[0-9]+\.[0-9]{4})$ ]] || fail "bad line: $line"
[[ "$(tail -n 1 out.txt)" =~ ^(converged|iteration_limit)\ after\ [0-9]+\ EM\ iterations,\ best\ restart\ [1-5]$ ]] ||
  fail "bad summary: $(tail -n 1 out.txt)"

# The same learner through the irl program (its defaults are the core's), to four decimals.
"$irl" learn --mdp ex/mdp.json --demos ex/demos.csv --algorithm hdem-exact --restarts 5 --quiet > learned.json
weights="$(sed -E 's/.*"weights": \[([^]]*)\].*/\1/' learned.json | tr -d ',')"
expected="weights:$(for w in $weights; do printf ' %.4f' "$w"; done)"
[ "$line" = "$expected" ] || fail "printed '$line', irl learn gives '$expected'"

# The goal is worth more than a hazard, as in the true weights (1, -1, -0.1).
read -r _ goal hazard _ <<< "$line"
awk -v g="$goal" -v h="$hazard" 'BEGIN { exit !(g > h) }' || fail "goal $goal is not above hazard $hazard"

# Bad input: the reader's one-line message and status 2.
set +e
"$program" ex/mdp.json missing.csv 2> err.txt
status=$?
set -e
[ "$status" -eq 2 ] || fail "a missing file gave status $status"
[ "$(cat err.txt)" = "missing.csv: cannot open: no such file" ] || fail "message was: $(cat err.txt)"
echo "learn_from_file: ok"
