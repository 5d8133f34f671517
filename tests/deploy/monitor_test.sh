#!/bin/bash
# mndq_monitor against a live run (issue 15): a mistyped run id exits 1 saying so (and naming
# --list); --list shows the run with its learner and actors; when the learner is killed the
# monitor says it is silent and gone, and keeps waiting (it did freeze on the last stats, then
# exit as for a mistyped id); a new learner of the run is followed; its "done" ends the monitor
# with exit 0.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
tmp=$(mktemp -d)
run="monitortest-$$"
domain=$((60 + $$ % 30))  # not the other tests' domains (0, 17, 100-219)
bin=build/bin
fail_details() { tail -5 "$tmp"/*.log "$tmp"/*.txt 2> /dev/null; }
on_exit 'kill_started; rm -rf "$tmp"'
dds=(--run_id="$run" --dds_domain=$domain)

# A run id that is not there: exit 1, and the hint.
$bin/mndq_monitor --run_id="$run-typo" --dds_domain=$domain --timeout_s=1 > "$tmp/typo.txt" 2>&1
rc=$?
((rc == 1)) || fail "a mistyped run id exited $rc, not 1"
grep -q "no stats of run $run-typo within 1 s" "$tmp/typo.txt" || fail "the mistyped run id: $(cat "$tmp/typo.txt")"
grep -q -- "--list" "$tmp/typo.txt" || fail "the mistyped run id's message does not name --list"

learner() {  # a learner of the run into folder $1
  $bin/mndq_learner "${dds[@]}" --map=deploy/maps/scene2_10x10.txt --max_episodes=1000000000 \
    --max_seconds=120 --stats_interval_ms=250 --out="$tmp/$1" > "$tmp/$1.log" 2>&1 &
  learner_pid=$!; started "$learner_pid"
}
learner run1
$bin/mndq_actor "${dds[@]}" --actor_id=0 --orphan_timeout_s=60 > "$tmp/actor.log" 2>&1 &
started $!
# Not a terminal: the screen is printed whole at each stats message.
$bin/mndq_monitor "${dds[@]}" --timeout_s=30 > "$tmp/screen.txt" 2> "$tmp/monitor.log" &
monitor=$!; started "$monitor"
$bin/mndq_monitor "${dds[@]}" --json --timeout_s=30 > "$tmp/stats.jsonl" 2> "$tmp/json.log" &
json=$!; started "$json"
trained() { grep -q '"episodes_total": [1-9]' "$tmp/stats.jsonl"; }
wait_until 30 trained || fail "no stats with episodes within 30 s"
grep -q "mndq on deploy/maps/scene2_10x10.txt, seed 1" "$tmp/screen.txt" || fail "no run header on the screen"
grep -q "episodes  *[0-9,]* of 1,000,000,000 (" "$tmp/screen.txt" || fail "no progress towards --max_episodes"

$bin/mndq_monitor --list --dds_domain=$domain > "$tmp/list.txt" 2>&1 || fail "--list failed: $(cat "$tmp/list.txt")"
grep -q "^  $run  (1 learner process, 1 actor)" "$tmp/list.txt" || fail "--list: $(cat "$tmp/list.txt")"
echo "list: $(tr '\n' ' ' < "$tmp/list.txt")"

# The learner killed: said silent and gone (after DDS's lease, 3 s), and the monitors wait.
kill -KILL "$learner_pid"
silent() { grep -q "its DDS participant is gone" "$tmp/screen.txt"; }
wait_until 20 silent || fail "the monitor did not say the learner is gone"
grep -q "LEARNER SILENT      no stats for" "$tmp/screen.txt" || fail "no LEARNER SILENT line"
grep -q "has sent no stats for .* (its DDS participant is gone); waiting" "$tmp/json.log" ||
  fail "the --json monitor did not say the learner is silent: $(tail -2 "$tmp/json.log")"
sleep 2
kill -0 "$monitor" 2> /dev/null || fail "the monitor exited while the learner was silent"
kill -0 "$json" 2> /dev/null || fail "the --json monitor exited while the learner was silent"
echo "silent: $(grep -m1 'LEARNER SILENT' "$tmp/screen.txt")"

# A new learner of the run: followed (its stats after the silent line), and its end ends both.
lines=$(wc -l < "$tmp/stats.jsonl")
learner run2
followed() { (($(wc -l < "$tmp/stats.jsonl") > lines + 2)); }
wait_until 30 followed || fail "the monitor did not follow the new learner"
kill -TERM "$learner_pid"
wait_gone 20 "$monitor" "$json" || fail "the monitors did not end with the run"
wait "$monitor"; rc=$?
((rc == 0)) || fail "the monitor exited $rc after the run was done"
grep -q "run $run is done." "$tmp/screen.txt" || fail "the monitor did not say the run is done"

# A learner left at the default --max_episodes (1000, a first try's) says so when it ends.
dds=(--run_id="$run-default" --dds_domain=$domain)
$bin/mndq_learner "${dds[@]}" --map=deploy/maps/scene2_10x10.txt --out="$tmp/default" \
  > "$tmp/default.log" 2>&1 &
learner_pid=$!; started "$learner_pid"
$bin/mndq_actor "${dds[@]}" --actor_id=0 > "$tmp/actor_default.log" 2>&1 &
started $!
wait_gone 60 "$learner_pid" || fail "the learner did not end at its 1000 episodes"
grep -q "(ended at --max_episodes=1000, the default: give --max_episodes=N or --max_seconds=S" \
  "$tmp/default.log" || fail "the learner did not say it ended at the default: $(grep '^run ' "$tmp/default.log")"
echo "default limit: $(grep -o 'ended at --max_episodes=1000, the default' "$tmp/default.log")"
echo "PASS"
