#!/usr/bin/env bash
# Crash test of a distributed run over Cyclone DDS on loopback (issue 5):
#  - kill -9 of an actor, and the same actor id started again: it joins as a new process, the
#    sequence accounting is not confused (nothing counted lost);
#  - kill -9 of the learner: the actors do not crash, stay small, say the learner is gone and
#    wait; mndq_learner --resume brings the run back from its checkpoint, the actors reconnect,
#    the table version goes on, what was lost is counted;
#  - the resumed run's greedy evaluation meets the quality bar.
# Kills only the pids it started.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
export MNDQ_RUNS_DIR=$(mktemp -d)
run="crashtest-$$"
dir=$MNDQ_RUNS_DIR/$run
monitor=build/bin/mndq_monitor

fail_details() { tail -5 "$dir"/logs/*.log 2>/dev/null; }
on_exit 'kill_pids_file "$dir/pids"; rm -rf "$MNDQ_RUNS_DIR"'
stat() {  # key: the value of one key in the newest stats message (for wait_for)
  $monitor --run_id="$run" --json --once --timeout_s=10 | grep -o "\"$1\": [0-9.]*" | head -1 | awk '{print $2}'
}
pid_of() { awk -v n="$1" '$1==n{print $2}' "$dir/pids" | tail -1; }

ACTOR_FLAGS="--orphan_timeout_s=60" deploy/launch.sh --run_id="$run" --actors=2 \
  --map=deploy/maps/scene2_20x20.txt --max_episodes=1000000000 --max_seconds=120 \
  --checkpoint_interval_s=1 --stats_interval_ms=200 > /dev/null || fail "launch.sh"
wait_for actors_alive == 2 10 >/dev/null

# An actor dies and the same id comes back.
kill -KILL "$(pid_of actor_1)"
build/bin/mndq_actor --run_id="$run" --actor_id=1 --orphan_timeout_s=60 >> "$dir/logs/actor_1.log" 2>&1 &
echo "actor_1 $!" >> "$dir/pids"
sleep 4
wait_for actors_alive == 2 10 >/dev/null
lost=$(stat lost_total)
[[ $lost == 0 ]] || fail "an actor restart was counted as $lost lost batches"
echo "actor 1 killed and restarted: 2 actors alive, 0 lost"

# The learner dies.
sleep 2
[[ -s $dir/checkpoint.pb ]] || fail "no checkpoint written"
kill -KILL "$(pid_of learner)"
sleep 6
for a in actor_0 actor_1; do
  pid=$(pid_of $a)
  kill -0 "$pid" 2>/dev/null || fail "$a died with the learner"
  rss=$(awk '/VmRSS/{print $2}' "/proc/$pid/status")
  ((rss < 200000)) || fail "$a grew to $rss kB while the learner was gone"
  grep -q "is gone" "$dir/logs/$a.log" || fail "$a did not say the learner is gone"
done
echo "learner killed: both actors alive, small, waiting"

version_before=$(build/bin/mndq_eval --checkpoint="$dir/checkpoint.pb" --episodes=1 --out="$dir/pre" |
  grep -o 'table version [0-9]*' | awk '{print $3}')
setsid build/bin/mndq_learner --resume="$dir" >> "$dir/logs/learner.log" 2>&1 < /dev/null &
echo "learner $!" >> "$dir/pids"
wait_for actors_alive == 2 15 >/dev/null
t1=$(stat transitions_total); sleep 2; t2=$(stat transitions_total)
v=$(stat table_version)
awk "BEGIN{exit !($t2 > $t1 && $v > $version_before)}" ||
  fail "no progress after resume (transitions $t1 -> $t2, version $version_before -> $v)"
echo "resumed from version $version_before: version $v, transitions $t1 -> $t2, lost $(stat lost_total) (counted)"

deploy/stop.sh "$run" > /dev/null || fail "stop.sh"
success=$(grep -o '"success_rate": [0-9.]*' "$dir/eval.json" | awk '{print $2}')
collisions=$(grep -o '"mean_collisions": [0-9.]*' "$dir/eval.json" | awk '{print $2}')
echo "after the resume: greedy success $success, collisions $collisions"
awk "BEGIN{exit !($success >= 0.9 && $collisions <= 0.1)}" || fail "quality below the bar"
echo "PASS"
