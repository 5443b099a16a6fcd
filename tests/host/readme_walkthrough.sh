#!/usr/bin/env bash
# The first commands a reader of the README runs, end to end through the built program:
#   readme_walkthrough.sh IRL_PROGRAM SCRATCH_DIR
set -euo pipefail
irl="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
cd "$work"

fail() { echo "walkthrough: $*" >&2; exit 1; }

"$irl" example --out ex
"$irl" solve --mdp ex/mdp.json --weights ex/weights.json --out ex/policy.json
"$irl" sample --mdp ex/mdp.json --weights ex/weights.json --trajectories 10 --length 20 --seed 1 \
  --hidden-states 11,12,13 --out ex/demos.csv
[ "$(wc -l < ex/demos.csv)" -eq 201 ] || fail "expected 201 lines in demos.csv"
[ "$(head -n 1 ex/demos.csv)" = "agent,traj,t,state,action" ] || fail "bad CSV header"
if grep -Eq '^[0-9]+,[0-9]+,[0-9]+,1[123],' ex/demos.csv; then fail "a hidden state is visible"; fi

result="$("$irl" evaluate --mdp ex/mdp.json --true-weights ex/weights.json --learned-weights ex/weights.json)"
[ "$result" = '{"ile": 0.0, "lba": 1.0}' ] || fail "evaluate of the true weights printed $result"
result="$("$irl" evaluate --mdp ex/mdp.json --true-weights ex/weights.json --policy ex/policy.json)"
[ "$result" = '{"ile": 0.0, "lba": 1.0}' ] || fail "evaluate of the optimal policy printed $result"

printf '{"format": "irl-mdp/1", "states": 2}' > broken.json
set +e
"$irl" solve --mdp broken.json --weights ex/weights.json > out.txt 2> err.txt
status=$?
set -e
[ "$status" -eq 2 ] || fail "broken input gave status $status, not 2"
[ "$(wc -l < err.txt)" -eq 1 ] || fail "broken input gave more than one line on stderr"
[ "$(cat err.txt)" = 'irl: broken.json: missing required key "actions"' ] || fail "message was: $(cat err.txt)"
[ ! -s out.txt ] || fail "broken input printed to stdout"
echo "walkthrough: ok"
