#!/usr/bin/env bash
# launch.sh --supervise (issue 12, item 4), on a DDS domain of its own:
#  - kill -9 of the learner: deploy/supervise.sh starts it again from its checkpoint, the actor
#    follows it, training goes on;
#  - stop.sh stops the supervisor first, so the learner is not started again: nothing is left;
#  - resumed under a supervisor that gives up after 3 failures in 60 s: three kills in a row
#    and it gives up, saying why, with exit 1; a learner that refuses its input (exit 2) is
#    not started again;
#  - with a standby (--learners=2): kill -9 of the learner, the standby takes over, and the
#    supervisor starts the learner again as the new standby, which takes over when that one dies.
# Kills only what it started or what launch.sh wrote.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
source deploy/run_processes.sh
export MNDQ_RUNS_DIR=$(mktemp -d)
export MNDQ_SUPERVISE_FAILURES=3 MNDQ_SUPERVISE_WINDOW_S=60 MNDQ_SUPERVISE_BACKOFF_S=0.5
run="supervisetest-$$"
domain=$((160 + $$ % 20))
dir=$MNDQ_RUNS_DIR/$run
bin=build/bin

fail_details() { tail -5 "$dir"/logs/*.log 2> /dev/null; }
on_exit 'kill_pids_file "$dir/pids"; kill_ours $(run_processes "$run" | awk "{print \$2}"); rm -rf "$MNDQ_RUNS_DIR"'
stat() {
  $bin/mndq_monitor --run_id="$run" --dds_domain="$domain" --json --once --timeout_s=10 |
    grep -o "\"$1\": [0-9.]*" | head -1 | awk '{print $2}'
}
of() { run_processes "$run" | awk -v n="$1" '$1 == n {print $2; exit}'; }
new_learner() { local p; p=$(of learner); [[ -n $p && $p != "$1" ]]; }

deploy/launch.sh --supervise --run_id="$run" --actors=1 --dds_domain="$domain" \
  --max_episodes=1000000000 --max_seconds=300 --checkpoint_interval_s=1 --stats_interval_ms=200 \
  > "$MNDQ_RUNS_DIR/launch.log" 2>&1 || fail "launch.sh --supervise: $(cat "$MNDQ_RUNS_DIR/launch.log")"
supervisor=$(of supervisor)
[[ -n $supervisor ]] || fail "no supervisor runs"
wait_for actors_alive == 1 15 > /dev/null
sleep 1.5  # a checkpoint
first=$(of learner)
kill -KILL "$first"
wait_until 20 new_learner "$first" || fail "the supervisor did not start the learner again"
grep -q "killed by signal 9.*starting it again from $dir/checkpoint.pb" "$dir/logs/supervisor.log" ||
  fail "supervisor.log: $(tail -2 "$dir/logs/supervisor.log")"
wait_for actors_alive == 1 20 > /dev/null
progress "learner $first killed, started again as $(of learner) from the checkpoint"

deploy/stop.sh "$run" > "$MNDQ_RUNS_DIR/stop.log" 2>&1 || fail "stop.sh: $(cat "$MNDQ_RUNS_DIR/stop.log")"
grep -q "supervisor (pid $supervisor): stopped" "$MNDQ_RUNS_DIR/stop.log" || fail "stop.sh: $(cat "$MNDQ_RUNS_DIR/stop.log")"
sleep 2
[[ -z $(run_processes "$run") ]] || fail "left running after stop.sh: $(run_processes "$run" | tr '\n' ' ')"
echo "stop.sh: $(tr '\n' ';' < "$MNDQ_RUNS_DIR/stop.log")"

# Under a supervisor again, resumed; three failures within the window and it gives up.
deploy/launch.sh --supervise --resume="$dir" --actors=1 > "$MNDQ_RUNS_DIR/resume.log" 2>&1 ||
  fail "launch.sh --supervise --resume: $(cat "$MNDQ_RUNS_DIR/resume.log")"
supervisor=$(of supervisor)
for k in 1 2 3; do
  wait_until 20 new_learner "" || fail "no learner to kill ($k)"
  victim=$(of learner)
  wait_until 10 grep -q "on DDS domain $domain," "$dir/logs/learner.log" || fail "the learner is not on domain $domain"
  kill -KILL "$victim"
  ((k < 3)) && { wait_until 20 new_learner "$victim" || fail "no restart after failure $k"; }
done
wait_gone 10 "$supervisor" || fail "the supervisor did not give up"
wait "$supervisor" 2> /dev/null  # not our child: its exit code is in its log
grep -q "giving up: the learner failed 3 times within 60 s (last: killed by signal 9)" "$dir/logs/supervisor.log" ||
  fail "supervisor.log: $(tail -2 "$dir/logs/supervisor.log")"
echo "gave up: $(grep 'giving up' "$dir/logs/supervisor.log" | sed 's/.*run [^:]*: //')"

# Bad input is not retried: exit 2 once, and the supervisor ends with 2.
deploy/supervise.sh --run_id="$run" --dir="$dir" -- $bin/mndq_learner --run_id="$run" --stats_interval_ms=0 \
  > "$MNDQ_RUNS_DIR/bad.log" 2>&1
rc=$?
((rc == 2)) || fail "supervise.sh of a learner with a bad flag: exit $rc, not 2"
(($(grep -c "learner started" "$MNDQ_RUNS_DIR/bad.log") == 1)) || fail "a bad flag was retried: $(cat "$MNDQ_RUNS_DIR/bad.log")"
echo "bad input: started once, exit 2"
deploy/stop.sh "$run" > /dev/null || fail "stop.sh at the end"

# With a standby: kill -9 of the supervised learner; the standby takes over and the supervisor
# starts the learner again as the new standby, which takes over in turn when the first dies.
run="supervisestandby-$$" dir=$MNDQ_RUNS_DIR/supervisestandby-$$
on_exit 'kill_pids_file "$dir/pids"; kill_ours $(run_processes "$run" | awk "{print \$2}")'
deploy/launch.sh --supervise --learners=2 --run_id="$run" --actors=1 --dds_domain="$domain" \
  --max_episodes=1000000000 --max_seconds=300 --checkpoint_interval_s=1 --stats_interval_ms=200 \
  > "$MNDQ_RUNS_DIR/launch2.log" 2>&1 || fail "launch.sh --supervise --learners=2: $(cat "$MNDQ_RUNS_DIR/launch2.log")"
wait_for actors_alive == 1 15 > /dev/null
first=$(of learner) standby=$(of standby)
kill -KILL "$first"
standbys() { (($(run_processes "$run" | grep -c '^standby ') == 2)); }
wait_until 20 standbys || fail "the supervisor did not start the learner again as a standby: $(tail -2 "$dir/logs/supervisor.log")"
grep -q "killed by signal 9.*as a standby (standby pid $standby takes over)" "$dir/logs/supervisor.log" ||
  fail "supervisor.log: $(tail -2 "$dir/logs/supervisor.log")"
wait_until 20 grep -q "taking over" "$dir/logs/standby.log" || fail "the standby did not take over"
wait_until 20 grep -q "took the tables" "$dir/logs/learner.log" || fail "the learner started again as a standby took no tables"
progress "learner $first killed: standby $standby took over, the supervisor started the learner again as a standby"
kill -KILL "$standby"
wait_until 10 grep -q "taking over" "$dir/logs/learner.log" || fail "the supervised standby did not take over"
wait_for actors_alive == 1 15 > /dev/null
progress "standby $standby killed: the supervised learner took over again"
deploy/stop.sh "$run" > /dev/null || fail "stop.sh at the end"
echo "PASS"
