#!/usr/bin/env bash
# The resume path as a user runs it (issue 12, item 1), on a DDS domain of its own (not 0):
#  - launch.sh starts a learner and 2 actors; launching the run again is refused (exit 2),
#    naming what runs;
#  - kill -9 of the learner; `launch.sh --resume=DIR --actors=2` starts the learner only (the
#    actors are alive and say so), on the run's domain from its checkpoint; the actors follow it
#    and training goes on; run again, it starts nothing;
#  - `mndq_learner --resume=DIR` by hand needs no other flag either: after another kill -9 it
#    comes back on the run's domain, and stop.sh, which finds the run's processes by their
#    command lines, stops it (not in the pids file) and both actors, and says so for each.
# Kills only the pids it started or that launch.sh wrote.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
export MNDQ_RUNS_DIR=$(mktemp -d)
run="resumetest-$$"
domain=$((120 + $$ % 40))
dir=$MNDQ_RUNS_DIR/$run
bin=build/bin

fail_details() { tail -5 "$dir"/logs/*.log "$MNDQ_RUNS_DIR"/*.log 2> /dev/null; }
on_exit 'kill_pids_file "$dir/pids"; kill_started; rm -rf "$MNDQ_RUNS_DIR"'
stat() {  # key: the value of one key in the newest stats message (for wait_for)
  $bin/mndq_monitor --run_id="$run" --dds_domain="$domain" --json --once --timeout_s=10 |
    grep -o "\"$1\": [0-9.]*" | head -1 | awk '{print $2}'
}
pid_of() { awk -v n="$1" '$1==n{print $2}' "$dir/pids" | tail -1; }

deploy/launch.sh --run_id="$run" --actors=2 --dds_domain="$domain" --max_episodes=1000000000 \
  --max_seconds=300 --checkpoint_interval_s=1 --stats_interval_ms=200 > "$MNDQ_RUNS_DIR/launch.log" 2>&1 ||
  fail "launch.sh: $(cat "$MNDQ_RUNS_DIR/launch.log")"
wait_for actors_alive == 2 15 > /dev/null
grep -q "\"dds_domain\": $domain" "$dir/config.json" || fail "config.json holds no DDS domain $domain"
progress "started"

# The same run launched again: refused, naming what runs.
deploy/launch.sh --run_id="$run" --actors=2 --dds_domain="$domain" > "$MNDQ_RUNS_DIR/again.log" 2>&1
rc=$?
((rc == 2)) || fail "launch.sh of a running run: exit $rc, not 2"
grep -q "is running (learner pid $(pid_of learner), actor_0 pid" "$MNDQ_RUNS_DIR/again.log" ||
  fail "launch.sh of a running run did not name its processes: $(cat "$MNDQ_RUNS_DIR/again.log")"
echo "launched again: exit 2, $(head -1 "$MNDQ_RUNS_DIR/again.log" | cut -c1-100)..."

# The learner dies; launch.sh --resume brings back what is missing: the learner only.
sleep 1.5
[[ -s $dir/checkpoint.pb ]] || fail "no checkpoint written"
actor0=$(pid_of actor_0) actor1=$(pid_of actor_1)
kill -KILL "$(pid_of learner)"
sleep 1
deploy/launch.sh --resume="$dir" --actors=2 > "$MNDQ_RUNS_DIR/resume.log" 2>&1 ||
  fail "launch.sh --resume: $(cat "$MNDQ_RUNS_DIR/resume.log")"
grep -q "actor_0 (pid $actor0) is alive: not started" "$MNDQ_RUNS_DIR/resume.log" ||
  fail "launch.sh --resume did not leave actor 0 alone: $(cat "$MNDQ_RUNS_DIR/resume.log")"
grep -q "started learner;" "$MNDQ_RUNS_DIR/resume.log" || fail "launch.sh --resume: $(cat "$MNDQ_RUNS_DIR/resume.log")"
[[ $(pid_of actor_0) == "$actor0" && $(pid_of actor_1) == "$actor1" ]] || fail "the pids file lost the actors"
wait_until 10 grep -q "on DDS domain $domain," "$dir/logs/learner.log" ||
  fail "the resumed learner is not on domain $domain: $(grep 'learner of run' "$dir/logs/learner.log" | tail -1)"
wait_for actors_alive == 2 15 > /dev/null
progress "launch.sh --resume (learner only; actors $actor0 $actor1 followed it)"
deploy/launch.sh --resume="$dir" --actors=2 > "$MNDQ_RUNS_DIR/resume2.log" 2>&1 ||
  fail "launch.sh --resume of a whole run: $(cat "$MNDQ_RUNS_DIR/resume2.log")"
grep -q "nothing started" "$MNDQ_RUNS_DIR/resume2.log" || fail "launch.sh --resume of a whole run: $(cat "$MNDQ_RUNS_DIR/resume2.log")"
echo "launch.sh --resume with everything alive: nothing started"

# By hand: mndq_learner --resume=DIR, no other flag, comes back on the run's domain.
sleep 1.5
kill -KILL "$(pid_of learner)"
sleep 1
setsid $bin/mndq_learner --resume="$dir" >> "$dir/logs/learner.log" 2>&1 < /dev/null &
by_hand=$!
started "$by_hand"
wait_for actors_alive == 2 15 > /dev/null
progress "mndq_learner --resume=DIR by hand"

# stop.sh finds all three by their command lines and stops them.
deploy/stop.sh "$run" > "$MNDQ_RUNS_DIR/stop.log" 2>&1 || fail "stop.sh: $(cat "$MNDQ_RUNS_DIR/stop.log")"
grep -q "learner (pid $by_hand): stopped" "$MNDQ_RUNS_DIR/stop.log" ||
  fail "stop.sh did not stop the learner started by hand: $(cat "$MNDQ_RUNS_DIR/stop.log")"
for pid in "$by_hand" "$actor0" "$actor1"; do
  ! ours "$pid" || fail "pid $pid still runs after stop.sh"
  grep -q "(pid $pid): \(stopped\|already gone\)" "$MNDQ_RUNS_DIR/stop.log" || fail "stop.sh did not report pid $pid"
done
grep -q "nothing left running" "$MNDQ_RUNS_DIR/stop.log" || fail "stop.sh: $(cat "$MNDQ_RUNS_DIR/stop.log")"
echo "stop.sh: $(tr '\n' ';' < "$MNDQ_RUNS_DIR/stop.log")"
deploy/stop.sh "$run" | grep -q "nothing running" || fail "stop.sh of a stopped run"
deploy/stop.sh "no-such-run-$$" > /dev/null 2>&1
(($? == 2)) || fail "stop.sh of an unknown run: not exit 2"
echo "PASS"
