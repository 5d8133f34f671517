#!/usr/bin/env bash
# Soak test (not in CI): a distributed run for --minutes (10) with 3 actors, one actor killed
# with kill -9 and started again every 20 s on average, and the learner killed with kill -9
# once, halfway, and resumed from its checkpoint 5 s later. Prints what it saw: transitions
# in, lost, dropped, restarts survived, the final greedy evaluation.
#   tools/soak.sh [--minutes=10]
set -uo pipefail
cd "$(dirname "$0")/.."
minutes=10
for arg in "$@"; do
  case "$arg" in
    --minutes=*) minutes="${arg#*=}" ;;
    *) echo "soak.sh: unknown argument $arg (usage: [--minutes=10])" >&2; exit 2 ;;
  esac
done
export MNDQ_RUNS_DIR=${MNDQ_RUNS_DIR:-$(mktemp -d)}
run="soak-$$"
dir=$MNDQ_RUNS_DIR/$run
deploy/launch.sh --run_id="$run" --actors=3 --map=deploy/maps/scene2_20x20.txt \
  --max_episodes=2000000000 --checkpoint_interval_s=5 > /dev/null || exit 1
pid_of() { awk -v n="$1" '$1==n{print $2}' "$dir/pids" | tail -1; }
start=$(date +%s); end=$((start + minutes * 60)); half=$((start + minutes * 30))
actor_restarts=0 learner_restarts=0 resumed=0
RANDOM=$$
while (($(date +%s) < end)); do
  sleep $((10 + RANDOM % 20))
  id=$((RANDOM % 3))
  kill -KILL "$(pid_of actor_$id)" 2>/dev/null
  build/bin/mndq_actor --run_id="$run" --actor_id="$id" >> "$dir/logs/actor_$id.log" 2>&1 &
  disown
  echo "actor_$id $!" >> "$dir/pids"
  actor_restarts=$((actor_restarts + 1))
  if ((!resumed && $(date +%s) >= half)); then
    kill -KILL "$(pid_of learner)"
    sleep 5
    setsid build/bin/mndq_learner --resume="$dir" >> "$dir/logs/learner.log" 2>&1 < /dev/null &
    echo "learner $!" >> "$dir/pids"
    learner_restarts=1 resumed=1
  fi
done
build/bin/mndq_monitor --run_id="$run" --json --once > "$dir/last_stats.json"
deploy/stop.sh "$run" > /dev/null
echo "soak $run: $minutes min, actor kills and restarts: $actor_restarts, learner kills and resumes: $learner_restarts"
grep -oE '"(transitions_total|episodes_total|lost_total|dropped_total|actors_alive)": [0-9]+' \
  "$dir/last_stats.json" | tr '\n' ' '; echo
grep -h '^run \|^greedy' "$dir/logs/learner.log" | tail -2
echo "run folder: $dir"
