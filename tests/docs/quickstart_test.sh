#!/usr/bin/env bash
# Runs, in order and in a scratch directory, every line of docs/quickstart.md that starts with
# "$ irl ", with `irl` the built program; each must succeed.
#   quickstart_test.sh IRL_PROGRAM QUICKSTART_MD SCRATCH_DIR
set -euo pipefail
program="$1"
doc="$2"
work="$3"
rm -rf "$work"
mkdir -p "$work"
cd "$work"
irl() { "$program" "$@"; }

count=0
while IFS= read -r line; do
  command="${line#\$ }"
  echo "+ $command"
  if ! eval "$command" > out.txt 2> err.txt; then
    echo "quickstart: failed: $command" >&2
    cat err.txt >&2
    exit 1
  fi
  count=$((count + 1))
done < <(grep -E '^\$ irl ' "$doc")
[ "$count" -ge 8 ] || { echo "quickstart: only $count commands found in $doc" >&2; exit 1; }
echo "quickstart: $count commands ok"
