#!/usr/bin/env bash
# Multi-process test of deploy/launch.sh and deploy/stop.sh: a learner and 2 actor processes
# over Cyclone DDS on loopback. The monitor shows both actors, transitions and table versions
# rising; a third actor started late joins; kill -9 of one actor leaves training going and the
# actor leaves the stats; the stop command launch.sh prints (with MNDQ_RUNS_DIR in it) leaves
# nothing running. On a DDS domain of its own, given to launch.sh once: the actors and the
# monitor command it prints get it too. Kills only the pids it started.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
export MNDQ_RUNS_DIR=$(mktemp -d)
run="launchtest-$$"
dir=$MNDQ_RUNS_DIR/$run
domain=$((100 + $$ % 50))  # not the other tests' domains (0; security_test: 180-219)
monitor="build/bin/mndq_monitor --dds_domain=$domain"

on_exit 'kill_pids_file "$dir/pids"; rm -rf "$MNDQ_RUNS_DIR"'

stat() {  # key: the value of one key in the newest stats message (for wait_for)
  $monitor --run_id="$run" --json --once --timeout_s=10 | grep -o "\"$1\": [0-9.]*" | head -1 |
    awk '{print $2}'
}

out=$(deploy/launch.sh --run_id="$run" --actors=2 --map=deploy/maps/scene2_20x20.txt \
  --dds_domain="$domain" --max_episodes=1000000000 --max_seconds=90 --stats_interval_ms=200) ||
  fail "launch.sh: $out"
watch_cmd=$(sed -n 's/^  watch: *//p' <<< "$out")
stop_cmd=$(sed -n 's/^  stop: *//p' <<< "$out")
[[ $watch_cmd == *"--dds_domain=$domain"* ]] || fail "the watch command lacks the domain: $watch_cmd"
[[ $stop_cmd == "MNDQ_RUNS_DIR=$MNDQ_RUNS_DIR deploy/stop.sh $run" ]] || fail "stop command: $stop_cmd"
[[ $(wc -l < "$dir/pids") == 3 ]] || fail "pids file: $(cat "$dir/pids")"

wait_for actors_alive == 2 10 >/dev/null
t1=$(stat transitions_total); v1=$(stat table_version)
sleep 1.5
t2=$(stat transitions_total); v2=$(stat table_version)
echo "transitions $t1 -> $t2, table version $v1 -> $v2"
awk "BEGIN{exit !($t2 > $t1 && $v2 > $v1)}" || fail "transitions or versions not rising"

build/bin/mndq_actor --run_id="$run" --actor_id=2 --dds_domain="$domain" > "$dir/logs/actor_2.log" 2>&1 &
echo "actor_2 $!" >> "$dir/pids"
wait_for actors_alive == 3 10 >/dev/null
echo "a third actor joined"

victim=$(awk '$1=="actor_1"{print $2}' "$dir/pids")
kill -KILL "$victim"
wait_for actors_alive == 2 10 >/dev/null
t3=$(stat transitions_total); sleep 1; t4=$(stat transitions_total)
awk "BEGIN{exit !($t4 > $t3)}" || fail "training stopped after the kill"
$monitor --run_id="$run" --json --once | grep -q '"actor_id": 1, "alive": false' ||
  fail "the killed actor is still alive in the stats"
echo "kill -9 of actor 1: it left the stats, training goes on ($t3 -> $t4)"

# The printed command, as a user pastes it into a shell without MNDQ_RUNS_DIR.
env -u MNDQ_RUNS_DIR bash -c "$stop_cmd" || fail "the printed stop command: $stop_cmd"
while read -r name pid; do
  ours "$pid" && fail "$name (pid $pid) still running"
done < "$dir/pids"
for f in config.json episodes.csv stats.csv eval.json trajectory.csv; do
  [[ -s $dir/$f ]] || fail "the learner did not write $f"
done
head -1 "$dir/episodes.csv" | grep -q '^episode,actor,reward' || fail "episodes.csv header"
echo "PASS"
