#!/usr/bin/env bash
# Soak test: a distributed run of 3 actors on scene2_20x20 for --minutes (10) or --seconds, one
# actor killed with kill -9 and started again every 10-30 s, and
#   --learners=2 (the default): a standby learner beside the active one; the active learner
#                killed with kill -9 every --learner_kill_s (120) s and started again as the new
#                standby (mndq_learner --standby, which takes the new active one's state);
#   --learners=1: no standby; the learner killed once, halfway, and resumed from its checkpoint
#                (written every 5 s) 5 s later;
#   --clean:     nothing killed (the same run otherwise: what the others are compared with).
# Prints what it saw: kills, transitions in, lost (the final active learner's count, and every
# "missing" its learners logged), dropped, the longest stall (the longest time between two stats
# messages that show training: a takeover's cost as a user sees it), and the final greedy
# evaluation. --check (the 60-second version in ctest, soak_test) exits 1 when a goal is missed:
# with a standby nothing lost and no stall above the lease plus 1 s; 3 actors alive at the end.
#   tools/soak.sh [--minutes=10 | --seconds=N] [--learners=1|2] [--learner_kill_s=120] [--clean] [--check]
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=600 learners=2 kill_every=120 check=0 clean=0
usage="usage: [--minutes=10 | --seconds=N] [--learners=1|2] [--learner_kill_s=120] [--clean] [--check]"
for arg in "$@"; do
  case "$arg" in
    --minutes=*) seconds=$((${arg#*=} * 60)) ;;
    --seconds=*) seconds="${arg#*=}" ;;
    --learners=*) learners="${arg#*=}" ;;
    --learner_kill_s=*) kill_every="${arg#*=}" ;;
    --check) check=1 ;;
    --clean) clean=1 ;;
    *) echo "soak.sh: unknown argument $arg ($usage)" >&2; exit 2 ;;
  esac
done
for v in "$seconds" "$kill_every"; do
  [[ $v =~ ^[1-9][0-9]*$ ]] || { echo "soak.sh: $v is not a whole number of seconds ($usage)" >&2; exit 2; }
done
[[ $learners =~ ^[12]$ ]] || { echo "soak.sh: --learners=$learners: give 1 or 2" >&2; exit 2; }
export MNDQ_RUNS_DIR=${MNDQ_RUNS_DIR:-$(mktemp -d)}
run="soak-$$"
domain=$((140 + $$ % 20))
dir=$MNDQ_RUNS_DIR/$run
bin=build/bin
lease=3
launch=(--run_id="$run" --dds_domain="$domain" --actors=3 --map=deploy/maps/scene2_20x20.txt
        --max_episodes=2000000000 --checkpoint_interval_s=5 --stats_interval_ms=100)
((learners == 2)) && launch=(--learners=2 "${launch[@]}")
deploy/launch.sh "${launch[@]}" > "$dir.launch.log" 2>&1 || { cat "$dir.launch.log"; exit 1; }
pid_of() { awk -v n="$1" '$1==n{print $2}' "$dir/pids" | tail -1; }
monitor_pid=""
finish() {  # on any exit: nothing of the run left running
  [[ -n $monitor_pid ]] && kill "$monitor_pid" 2> /dev/null
  deploy/stop.sh "$run" > /dev/null 2>&1
}
trap finish EXIT
# Every stats message, with the time it came.
$bin/mndq_monitor --run_id="$run" --dds_domain="$domain" --json --timeout_s=60 2> /dev/null |
  python3 -u -c 'import sys, time
for line in sys.stdin: print(f"{time.time():.3f} {line}", end="", flush=True)' > "$dir/stats.jsonl" &
monitor_pid=$!

start=$(date +%s); end=$((start + seconds))
next_actor=$((start + 10 + RANDOM % 20)) next_learner=$((start + kill_every)) half=$((start + seconds / 2))
actor_kills=0 learner_kills=0 failed=""
active=$(pid_of learner) active_log=$dir/logs/learner.log
standby=$(pid_of standby) standby_log=$dir/logs/standby.log
RANDOM=$$
while (($(date +%s) < end)); do
  sleep 1
  now=$(date +%s)
  ((clean)) && continue
  if ((now >= next_actor)); then
    id=$((RANDOM % 3))
    kill -KILL "$(pid_of actor_$id)" 2> /dev/null
    $bin/mndq_actor --run_id="$run" --dds_domain="$domain" --actor_id="$id" \
      >> "$dir/logs/actor_$id.log" 2>&1 < /dev/null &
    disown
    echo "actor_$id $!" >> "$dir/pids"
    actor_kills=$((actor_kills + 1)) next_actor=$((now + 10 + RANDOM % 20))
  fi
  if ((learners == 2 && now >= next_learner && now + 15 < end)); then
    # The active one killed; the standby takes over; the killed one comes back as the standby.
    kill -KILL "$active"
    before=$(grep -c "taking over" "$standby_log")
    for ((i = 0; i < 100; i++)); do
      (($(grep -c "taking over" "$standby_log") > before)) && break
      sleep 0.1
    done
    (($(grep -c "taking over" "$standby_log") > before)) || failed+=" the standby did not take over;"
    learner_kills=$((learner_kills + 1))
    active=$standby active_log=$standby_log
    standby_log=$dir/logs/standby-$learner_kills.log
    setsid $bin/mndq_learner --standby --run_id="$run" --dds_domain="$domain" \
      --out="$dir/standby-$learner_kills" >> "$standby_log" 2>&1 < /dev/null &
    standby=$!
    disown
    echo "standby $standby" >> "$dir/pids"
    next_learner=$((now + kill_every))
  elif ((learners == 1 && learner_kills == 0 && now >= half)); then
    kill -KILL "$active"
    sleep 5
    setsid $bin/mndq_learner --resume="$dir" >> "$active_log" 2>&1 < /dev/null &
    active=$!
    disown
    echo "learner $active" >> "$dir/pids"
    learner_kills=1
  fi
done
$bin/mndq_monitor --run_id="$run" --dds_domain="$domain" --json --once > "$dir/last_stats.json"
kill "$monitor_pid" 2> /dev/null
deploy/stop.sh "$run" > /dev/null
what=$( ((learners == 2)) && echo "active learner kills (a standby took over each)" || echo "learner kills and resumes")
echo "soak $run: $seconds s, learners $learners; actor kills and restarts: $actor_kills, $what: $learner_kills"
val() { grep -o "\"$1\": [0-9.]*" "$dir/last_stats.json" | head -1 | awk '{print $2}'; }
lost=$(val lost_total) lost=${lost:-0}
for k in transitions_total episodes_total lost_total dropped_total actors_alive epoch; do
  v=$(val "$k")
  echo -n "$k ${v:-0}  "
done
echo
missing=$(cat "$dir"/logs/learner.log "$dir"/logs/standby*.log 2> /dev/null |
  grep -o "[0-9]* batch(es) missing" | awk '{s += $1} END {print s + 0}')
echo "batches missing in the learners' logs: $missing (a standby's are taken again with the state)"
stall=$(python3 - "$dir/stats.jsonl" << 'EOF'
import json, sys
last = None; worst = (0.0, 0.0)
for line in open(sys.argv[1]):
    t, _, body = line.partition(" ")
    try:
        s = json.loads(body)
    except ValueError:
        continue
    key = (s.get("epoch", 0), s.get("transitions_total", 0))
    if last is not None and key[0] == last[1][0] and key[1] > last[1][1]:
        worst = max(worst, (float(t) - last[0], last[0]))
    if last is None or key[0] != last[1][0] or key[1] > last[1][1]:
        if last is None or key[0] == last[1][0]:
            last = (float(t), key)
        else:
            last = (last[0], key)  # a new learner: progress counts from its first rise
print(f"{worst[0]:.2f}")
EOF
)
echo "longest stall: $stall s without training in the stats (lease $lease s)"
grep -h '^greedy' "$active_log" | tail -1
echo "run folder: $dir"
if ((check)); then
  [[ -n $failed ]] && { echo "soak.sh: FAIL:$failed"; exit 1; }
  alive=$(val actors_alive)
  [[ ${alive:-0} == 3 ]] || { echo "soak.sh: FAIL: ${alive:-0} actors alive at the end"; exit 1; }
  if ((learners == 2)); then
    [[ $lost == 0 ]] || { echo "soak.sh: FAIL: $lost batches lost"; exit 1; }
    awk "BEGIN{exit !($stall <= $lease + 1)}" || { echo "soak.sh: FAIL: a stall of $stall s"; exit 1; }
  fi
  echo "soak.sh: goals met"
fi
