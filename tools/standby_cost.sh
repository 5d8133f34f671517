#!/usr/bin/env bash
# What a standby learner costs the active one (docs/fault_tolerance.md "A standby learner"):
# a learner and 2 actors on scene2_20x20 on DDS domain 25, 14 s each, without and with a
# standby (mndq_learner --standby) on this host, alternated ROUNDS (3) times; prints the
# learner's transitions/s over seconds 4-12 of each run and the mean ratio.
#
#   tools/standby_cost.sh [ROUNDS]
set -uo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "standby_cost.sh: ROUNDS must be a positive number" >&2; exit 2; }
bin=build/bin
tmp=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill -KILL "$p" 2> /dev/null; done; rm -rf "$tmp"' EXIT
total() { $bin/mndq_monitor "$@" --json --once --timeout_s=10 | grep -o '"transitions_total": [0-9]*' | awk '{print $2}'; }
once() {  # with_standby: prints transitions/s
  local run="standbycost-$$-$RANDOM" a b
  local d=(--run_id="$run" --dds_domain=25)
  $bin/mndq_learner "${d[@]}" --map=deploy/maps/scene2_20x20.txt --max_episodes=1000000000 \
    --max_seconds=14 --stats_interval_ms=500 --out="$tmp/$run" > "$tmp/$run.log" 2>&1 &
  local learner=$!; pids+=("$learner")
  sleep 0.5
  if (($1)); then
    $bin/mndq_learner "${d[@]}" --standby --out="$tmp/$run-standby" > "$tmp/$run-standby.log" 2>&1 &
    pids+=($!)
    sleep 1
  fi
  for i in 0 1; do $bin/mndq_actor "${d[@]}" --actor_id=$i > /dev/null 2>&1 & pids+=($!); done
  sleep 4; a=$(total "${d[@]}")
  sleep 8; b=$(total "${d[@]}")
  wait "$learner"
  echo $(((b - a) / 8))
}
sum=0
for ((r = 1; r <= rounds; r++)); do
  plain=$(once 0); sleep 2; standby=$(once 1); sleep 2
  echo "round $r: without a standby $plain transitions/s, with $standby"
  sum=$(awk -v s="$sum" -v a="$plain" -v b="$standby" 'BEGIN { print s + b / a }')
done
awk -v s="$sum" -v n="$rounds" 'BEGIN { printf "with / without, mean of %d: %.3f\n", n, s / n }'
