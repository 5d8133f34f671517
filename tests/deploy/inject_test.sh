#!/usr/bin/env bash
# Hostile input over DDS (issue 6): an mndq_learner and an mndq_actor process train while
# mndq_inject publishes every kind of hostile message on every topic, one after another. After
# each: both processes are alive, the receiver counted the drop by the kind's reason (the
# learner for transitions, the actor for tables and configurations, as the learner's stats
# show what it reports, a monitor for stats), training went on. An actor drops the tables of
# any process but the learner it follows as "foreign" before it parses them (issue 11), so on
# tables every kind but run_id counts as that; actor_test and the fuzz targets check the
# actor's parsing of each. At the end: both exit 0, the
# final tables are finite (mndq_eval refuses a checkpoint with NaN or inf), the learner's and
# the actor's peak RSS stayed below 200 MB. Kills only the pids it started.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
tmp=$(mktemp -d)
run="injecttest-$$"
bin=build/bin
fail_details() {
  tail -3 "$tmp"/*.log 2>/dev/null
  grep -h "dropped a" "$tmp/actor.log" | tail -3
}
on_exit 'kill_started; rm -rf "$tmp"'

$bin/mndq_learner --run_id="$run" --map=deploy/maps/scene2_10x10.txt --max_episodes=1000000000 \
  --max_seconds=280 --stats_interval_ms=200 --checkpoint_interval_s=5 --out="$tmp/run" \
  > "$tmp/learner.log" 2>&1 &
learner=$!; started "$learner"
$bin/mndq_actor --run_id="$run" --actor_id=0 > "$tmp/actor.log" 2>&1 &
actor=$!; started "$actor"
$bin/mndq_monitor --run_id="$run" --timeout_s=30 > "$tmp/monitor.log" 2>&1 &
monitor=$!; started "$monitor"

stats() { $bin/mndq_monitor --run_id="$run" --json --once --timeout_s=10 2>/dev/null; }
# count WHERE REASON: a drop count in the newest stats (learner: the learner's own; actor: what
# actor 0 reports; monitor: the monitor's "dropped here" line).
count() {
  if [[ $1 == monitor ]]; then
    grep 'stats messages dropped here' "$tmp/monitor.log" | tail -1 |
      python3 -c "import re,sys; m=re.search(r' $2 ([\d,]+)', sys.stdin.read()); print(m.group(1).replace(',', '') if m else 0)"
  else
    stats | python3 -c "
import json, sys
s = json.loads(sys.stdin.readline())
d = s['dropped'] if '$1' == 'learner' else next(a['dropped'] for a in s['actors'] if a['actor_id'] == 0)
print(d.get('$2', 0))"
  fi
}
episodes() { stats | python3 -c "import json,sys; print(json.loads(sys.stdin.readline())['episodes_total'])"; }

for ((i = 0; i < 50; i++)); do [[ $(episodes) -gt 0 ]] 2>/dev/null && break; sleep 0.2; done
[[ $(episodes) -gt 0 ]] || fail "no training before the injection"

# topic receiver kind:reason[,reason] ...
plan=(
  "transitions learner random:decode truncated:decode huge:decode,dims nan:nonfinite dims:dims,range run_id:run_id schema:schema replay:duplicate,sequence flood:decode impossible:impossible fake_episodes:episode"
  "tables actor random:foreign truncated:foreign huge:foreign nan:foreign dims:foreign run_id:run_id schema:foreign replay:foreign flood:foreign"
  "config actor random:decode truncated:decode huge:decode,range nan:range dims:range run_id:run_id schema:schema replay:conflict flood:decode"
  "stats monitor random:decode truncated:decode huge:decode,dims nan:nonfinite dims:range run_id:run_id schema:schema replay:duplicate,sequence flood:decode"
)
start=$(date +%s)
for line in "${plan[@]}"; do
  read -r topic where kinds <<< "$line"
  e1=$(episodes)
  for kr in $kinds; do
    kind=${kr%%:*}; reasons=${kr#*:}
    declare -A before=()
    for r in ${reasons//,/ }; do before[$r]=$(count "$where" "$r"); done
    # On tables, config and stats a reader keeps only the newest sample per sender (KEEP_LAST
    # 1, and the injector sends under the learner's key): a message replaced before the
    # receiver takes it is never seen, by design. So a reason that did not rise after one
    # injection gets up to two more; it must rise in one of them.
    for ((attempt = 1; attempt <= 3; attempt++)); do
      $bin/mndq_inject --run_id="$run" --topic="$topic" --kind="$kind" --seconds=0.5 --wait_s=5 \
        >> "$tmp/inject.log" 2>&1 || fail "mndq_inject --topic=$topic --kind=$kind"
      missing=()
      for r in ${reasons//,/ }; do
        after=0
        for ((i = 0; i < 25; i++)); do  # the counts arrive with the next stats (200 ms)
          after=$(count "$where" "$r")
          ((after > before[$r])) && break
          sleep 0.2
        done
        ((after > before[$r])) || missing+=("'$r' (${before[$r]} -> $after)")
      done
      ((${#missing[@]} == 0)) && break
      echo "$topic/$kind: attempt $attempt: $where's ${missing[*]} drops did not rise"
    done
    ((${#missing[@]} == 0)) ||
      fail "$topic/$kind: $where's ${missing[*]} drops did not rise in 3 injections"
    kill -0 "$learner" 2>/dev/null || fail "the learner died under $topic/$kind"
    kill -0 "$actor" 2>/dev/null || fail "the actor died under $topic/$kind"
    unset before
  done
  e2=$(episodes)
  ((e2 > e1)) || fail "training stopped under the $topic kinds (episodes $e1 -> $e2)"
  echo "$topic: every kind dropped and counted by $where; episodes $e1 -> $e2"
done
kill -0 "$monitor" 2>/dev/null || fail "the monitor died"
echo "injection took $(( $(date +%s) - start )) s"

# Memory: the learner measured 24 MB peak with 2 actors (README "Speed") and 44 MB with 16;
# 200 MB is the README's learner target, and a bound on what the flood could have queued.
for p in learner actor; do
  hwm=$(awk '/VmHWM/{print $2}' "/proc/${!p}/status")
  echo "$p peak RSS $hwm kB"
  ((hwm < 200000)) || fail "$p peak RSS $hwm kB"
done

kill -TERM "$learner"
wait "$learner"; rc=$?
((rc == 0)) || fail "learner exit code $rc"
wait "$actor"; rc=$?
((rc == 0)) || fail "actor exit code $rc"
grep -q "dropped [1-9]" "$tmp/actor.log" || fail "the actor's exit log does not count its drops"
$bin/mndq_eval --checkpoint="$tmp/run/checkpoint.pb" --episodes=20 --out="$tmp/eval" \
  > "$tmp/eval.log" 2>&1 || fail "mndq_eval refused the final tables: $(cat "$tmp/eval.log")"
python3 -c "
import json, math, sys
e = json.load(open('$tmp/run/eval.json'))
sys.exit(0 if all(math.isfinite(float(v)) for v in e.values()) else 1)" || fail "eval.json not finite"
tail -1 "$tmp/run/stats.csv" | python3 -c "import sys; r=sys.stdin.read().strip().split(','); sys.exit(0 if int(r[11]) > 0 else 1)" ||
  fail "stats.csv does not count the drops"
echo "PASS"
