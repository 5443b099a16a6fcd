#!/usr/bin/env bash
# irl learn's stationary MaxEnt against an independent maximum causal entropy implementation
# (tools/maxcausalent_reference.py) on episodes that end at a terminal goal: at the weights irl
# learns without the prior, the reference's gradient (empirical minus expected discounted counts)
# must vanish, and both learn the expert's behaviour.
#   maxcausalent_reference_test.sh IRL_PROGRAM PYTHON REFERENCE_SCRIPT SCRATCH_DIR
set -euo pipefail
irl="$1"
python="$2"
reference="$3"
work="$4"
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "maxcausalent_reference: $*" >&2; exit 1; }

# The example gridworld with its goal made terminal, and a soft expert that heads for it.
"$irl" example --out ex --quiet
"$python" - <<'PY'
import json
m = json.load(open('ex/mdp.json'))
m['transitions'] = [r for r in m['transitions'] if r[0] != 4]
m['terminal'] = [4]
json.dump(m, open('goal.json', 'w'))
json.dump({"weights": [10.0, -5.0, -1.0]}, open('true.json', 'w'))
PY
"$irl" sample --mdp goal.json --weights true.json --trajectories 200 --length 100 --seed 3 --expert soft \
  --out episodes.csv --quiet
"$irl" learn --mdp goal.json --demos episodes.csv --algorithm maxent --policy stationary --l2 0 --out learned.json \
  --quiet
"$python" "$reference" goal.json episodes.csv --gradient-at learned.json > gradient.json
cat gradient.json
"$python" -c "
import json, sys
g = json.load(open('gradient.json'))['gradient']
sys.exit(0 if max(abs(x) for x in g) < 1e-5 else 1)" || fail "the reference's gradient at irl learn's weights is not 0"
evaluation="$("$irl" evaluate --mdp goal.json --true-weights true.json --learned-weights learned.json)"
echo "$evaluation"
[ "$evaluation" = '{"ile": 0.0, "lba": 1.0}' ] || fail "irl learn's stationary MaxEnt scores $evaluation"
echo "maxcausalent_reference: ok"
