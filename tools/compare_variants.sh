#!/usr/bin/env bash
# Prints a Markdown table: each algorithm on each bundled scene, 10 seeds, 300 episodes,
# greedy evaluation (100 episodes) after training: mean success rate, mean collisions per
# episode, and how many seeds reach the issue-2 bar (success >= 0.9, collisions <= 0.1).
#   tools/compare_variants.sh [seeds] [algos...]
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-10}
shift || true
if [[ ! "$seeds" =~ ^[1-9][0-9]*$ ]]; then
  echo "compare_variants.sh: seeds=$seeds: give a number of seeds >= 1 (usage: [seeds] [algos...])" >&2
  exit 2
fi
algos=("$@")
((${#algos[@]})) || algos=(mndq exp1 exp2 exp3 qlearning dynaq qlearning_mne)
maps=(scene1_10x10 scene2_10x10 scene1_20x20 scene2_20x20)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for a in "${algos[@]}"; do  # a wrong name stops here, with mndq_train's message
  build/bin/mndq_train --algo="$a" --episodes=0 --eval_episodes=0 --out="$out/check" > /dev/null || exit 2
done
printf '| algo |'; for m in "${maps[@]}"; do printf ' %s |' "$m"; done; echo
printf '|---|'; for m in "${maps[@]}"; do printf -- '---|'; done; echo
for a in "${algos[@]}"; do
  printf '| %s |' "$a"
  for m in "${maps[@]}"; do
    for s in $(seq 1 "$seeds"); do
      if ! build/bin/mndq_train --map="deploy/maps/$m.txt" --algo="$a" --seed="$s" \
          --out="$out/$a-$m-$s" > "$out/log" 2>&1; then
        echo >&2; tail -1 "$out/log" >&2; exit 2
      fi
      cat "$out/$a-$m-$s/eval.json"
    done | awk '/success_rate/ {gsub(/,/,""); s+=$2; sr=$2}
                /mean_collisions/ {gsub(/,/,""); c+=$2; n++; if (sr>=0.9 && $2<=0.1) ok++}
                END {printf " %.2f / %.2f (%d/%d) |", s/n, c/n, ok, n}'
  done
  echo
done
