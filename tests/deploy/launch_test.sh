#!/usr/bin/env bash
# Multi-process test of deploy/launch.sh and deploy/stop.sh: a learner and 2 actor processes
# over Cyclone DDS on loopback, started with --follow; a Ctrl-C (SIGINT to launch.sh's process
# group, as a terminal sends it) leaves the monitor: launch.sh says how to watch and stop the run
# and exits 0 at once, the run going on. The monitor shows both actors, transitions and table
# versions rising; a third actor started late joins; kill -9 of one actor leaves training going
# and the actor leaves the stats; the stop command launch.sh prints (with MNDQ_RUNS_DIR in it)
# leaves nothing running. Then two short launches: actors that exit 0 at once (ACTOR_FLAGS=--help)
# are no failure (exit 0); a bad flag in ACTOR_FLAGS is (exit 2, every process started gets
# SIGTERM); a bad learner flag is (exit 2 with the learner's reason, no actor started); a
# finished run resumed starts nothing (exit 0). On a DDS domain of its own, given to launch.sh
# once: the actors and the monitor command it prints get it too. Kills only the pids it started.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
export MNDQ_RUNS_DIR=$(mktemp -d)
run="launchtest-$$"
dir=$MNDQ_RUNS_DIR/$run
domain=$((100 + $$ % 50))  # not the other tests' domains (0; security_test: 180-219)
monitor="build/bin/mndq_monitor --dds_domain=$domain"

on_exit 'kill_pids_file "$dir/pids"; kill_pids_file "$dir-ok/pids"; kill_pids_file "$dir-bad/pids"; kill_pids_file "$dir-flag/pids"; kill_pids_file "$dir-done/pids"; rm -rf "$MNDQ_RUNS_DIR"'

stat() {  # key: the value of one key in the newest stats message (for wait_for)
  $monitor --run_id="$run" --json --once --timeout_s=10 | grep -o "\"$1\": [0-9.]*" | head -1 |
    awk '{print $2}'
}

# --follow, Ctrl-C'd as in a terminal: launch.sh in a session and process group of its own, with
# SIGINT at its default action (this shell's background jobs ignore it, and bash cannot trap a
# signal ignored when it started: setsid alone would not do).
sigint_default=(env --default-signal=INT)
env --default-signal=INT true 2> /dev/null ||
  sigint_default=(perl -e '$SIG{INT} = "DEFAULT"; exec @ARGV or die "exec $ARGV[0]: $!\n"' --)
follow_out=$MNDQ_RUNS_DIR/follow.out
setsid "${sigint_default[@]}" deploy/launch.sh --run_id="$run" --actors=2 \
  --map=deploy/maps/scene2_20x20.txt --dds_domain="$domain" --max_episodes=1000000000 \
  --max_seconds=90 --stats_interval_ms=200 --follow < /dev/null > "$follow_out" 2>&1 &
launch_pid=$!  # setsid execs in place (this shell's child is no group leader): the group's id
on_exit 'kill -TERM -- "-$launch_pid" 2> /dev/null'
[[ $(ps -o pgid= -p "$launch_pid" | tr -d ' ') == "$launch_pid" ]] ||
  fail "launch.sh (pid $launch_pid) does not lead a process group of its own"
wait_until 20 grep -q '^actors alive' "$follow_out" || fail "no monitor output: $(cat "$follow_out")"
kill -INT -- "-$launch_pid"
wait_gone 3 "$launch_pid" || fail "launch.sh --follow still running 3 s after a Ctrl-C: $(tail -3 "$follow_out")"
wait "$launch_pid"
rc=$?
out=$(cat "$follow_out")
((rc == 0)) || fail "launch.sh --follow exited $rc after a Ctrl-C: $out"
watch_cmd=$(sed -n 's/^  watch: *//p' <<< "$out" | head -1)
stop_cmd=$(sed -n 's/^  stop: *//p' <<< "$out" | head -1)
after=$(sed -n '/^actors alive/,$p' "$follow_out" | grep -v '^ *[0-9]')
grep -q "goes on" <<< "$after" && grep -qxF "  stop:   $stop_cmd" <<< "$after" &&
  grep -qxF "  watch:  $watch_cmd" <<< "$after" ||
  fail "after a Ctrl-C, launch.sh did not say the run goes on and how to watch and stop it: $after"
learner=$(awk '$1=="learner"{print $2}' "$dir/pids")
ours "$learner" || fail "the learner (pid $learner) did not outlive the Ctrl-C"
echo "Ctrl-C in --follow: launch.sh exited 0, the run goes on: $(grep "goes on" <<< "$after")"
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
for f in config.json episodes.csv stats.csv eval.json trajectory.csv risk.csv; do
  [[ -s $dir/$f ]] || fail "the learner did not write $f"
done
# config.json at the end: the most actors alive at once (3), not 0 (issue 15).
grep -q '"actors": 3' "$dir/config.json" || fail "config.json: $(grep '"actors"' "$dir/config.json")"
head -1 "$dir/episodes.csv" | grep -q '^episode,actor,reward' || fail "episodes.csv header"

# Two short launches side by side (runs of their own): actors that exit 0 before launch.sh looks
# (here at once: --help) did not fail, exit 0; a bad flag in ACTOR_FLAGS did: exit 2, the
# actor's log shown, every process started stopped (the learner by SIGTERM).
launch_short() {  # run actor_flags: a learner that waits for actors, and 2 actors
  ACTOR_FLAGS=$2 deploy/launch.sh --run_id="$1" --actors=2 --map=deploy/maps/scene2_20x20.txt \
    --dds_domain="$domain" --max_seconds=30 > "$MNDQ_RUNS_DIR/$1.out" 2>&1
  echo $? > "$MNDQ_RUNS_DIR/$1.rc"
}
launch_short "$run-ok" --help &
short_ok=$!
launch_short "$run-bad" --no_such_flag &
wait "$short_ok" "$!"
out=$(cat "$MNDQ_RUNS_DIR/$run-ok.out")
rc=$(cat "$MNDQ_RUNS_DIR/$run-ok.rc")
((rc == 0)) || fail "launch.sh with actors that exit 0 at once: exit $rc: $out"
grep -q "exited at once" <<< "$out" && fail "actors that exit 0 reported as failures: $out"
env -u MNDQ_RUNS_DIR bash -c "$(sed -n 's/^  stop: *//p' <<< "$out")" > /dev/null &
stop_ok=$!
out=$(cat "$MNDQ_RUNS_DIR/$run-bad.out")
rc=$(cat "$MNDQ_RUNS_DIR/$run-bad.rc")
((rc == 2)) || fail "launch.sh with a bad ACTOR_FLAGS: exit $rc, not 2: $out"
grep -q "actor_0 exited at once" <<< "$out" && grep -q no_such_flag <<< "$out" ||
  fail "launch.sh with a bad ACTOR_FLAGS did not show the actor's log: $out"
while read -r name pid; do
  wait_gone 10 "$pid" || fail "$name (pid $pid) of a failed launch still running"
done < "$dir-bad/pids"
grep -q "stopped by a signal" "$dir-bad/logs/learner.log" ||
  fail "the learner of a failed launch was not stopped by SIGTERM: $(tail -3 "$dir-bad/logs/learner.log")"
wait "$stop_ok" || fail "stop.sh $run-ok"
echo "actors that exit 0 at once: launch.sh exit 0; a bad ACTOR_FLAGS: exit 2, the run stopped"

# A learner flag refused: exit 2 with the learner's reason, no actor started.
deploy/launch.sh --run_id="$run-flag" --actors=1 --dds_domain="$domain" --alpha=7 \
  > "$MNDQ_RUNS_DIR/flag.out" 2>&1
rc=$?
((rc == 2)) && grep -q "the learner exited (code 2)" "$MNDQ_RUNS_DIR/flag.out" &&
  grep -q -- "--alpha=7" "$MNDQ_RUNS_DIR/flag.out" ||
  fail "launch.sh with a bad learner flag: exit $rc: $(cat "$MNDQ_RUNS_DIR/flag.out")"
! grep -q "^actor_0 " "$dir-flag/pids" || fail "an actor started beside a refused learner"
# A finished run resumed: the learner says so and exits 0 before DDS; launch.sh starts nothing
# (not the actors that would wait for a learner that is gone) and exits 0.
deploy/launch.sh --run_id="$run-done" --actors=1 --dds_domain="$domain" --max_episodes=5 \
  > /dev/null 2>&1 || fail "launch.sh of a 5-episode run"
wait_until 60 grep -q "^run folder:" "$dir-done/logs/learner.log" || fail "the 5-episode run did not end"
while read -r name pid; do
  wait_gone 20 "$pid" || fail "$name (pid $pid) of the finished run still running"
done < "$dir-done/pids"
actor_log=$(stat -c %s "$dir-done/logs/actor_0.log")
deploy/launch.sh --resume="$dir-done" --actors=1 > "$MNDQ_RUNS_DIR/done.out" 2>&1
rc=$?
((rc == 0)) && grep -q "is finished: .* holds 5 episodes" "$MNDQ_RUNS_DIR/done.out" &&
  grep -q "nothing else started" "$MNDQ_RUNS_DIR/done.out" ||
  fail "launch.sh --resume of a finished run: exit $rc: $(cat "$MNDQ_RUNS_DIR/done.out")"
[[ ! -s $dir-done/pids ]] || fail "the pids file of a finished run lists $(cat "$dir-done/pids")"
[[ $(stat -c %s "$dir-done/logs/actor_0.log") == "$actor_log" ]] || fail "an actor started for a finished run"
echo "a bad learner flag: exit 2, no actor; a finished run resumed: exit 0, nothing started"
echo "PASS"
