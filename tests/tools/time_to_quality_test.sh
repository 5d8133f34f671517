#!/usr/bin/env bash
# tools/time_to_quality.sh on scene2_10x10 (reached within a second or two here): set-ups
# single and 1 (a learner and one actor process over DDS), a 60 s cap. The CSV has one row per
# set-up with a number of seconds, the per-run CSV one row per run, the plot is drawn; a bad
# flag exits 2; SIGTERM stops the script (exit 143) and every process it started.
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
script_pid=""
cleanup() {
  [[ -n $script_pid ]] && kill -TERM "$script_pid" 2> /dev/null
  rm -rf "$work"
  return 0
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# The processes of one run of the script (their run ids are ttq-<its pid>-...).
left_of() {
  local f
  for f in /proc/[0-9]*/cmdline; do
    { tr '\0' ' ' < "$f"; } 2> /dev/null | grep -q -- "--run_id=ttq-$1-" && echo "${f//[^0-9]/}"
  done
  return 0
}

rc=0
tools/time_to_quality.sh --no_such_flag > /dev/null 2> "$work/bad.err" || rc=$?
((rc == 2)) || fail "a bad flag exited $rc, not 2"
grep -q "unknown argument '--no_such_flag'" "$work/bad.err" || fail "no message for a bad flag: $(cat "$work/bad.err")"
rc=0
tools/time_to_quality.sh --cap=-1 > /dev/null 2>&1 || rc=$?
((rc == 2)) || fail "--cap=-1 exited $rc, not 2"
tools/time_to_quality.sh --help | grep -q -- "--setups" || fail "--help does not name --setups"
echo "bad flags exit 2"

rc=0
tools/time_to_quality.sh --map=deploy/maps/scene2_10x10.txt --setups=single,1 --cap=60 \
  --out="$work/out" --csv="$work/results.csv" --plot="$work/ttq.png" > "$work/stdout" 2> "$work/stderr" &
script_pid=$!
wait "$script_pid" || rc=$?
pid=$script_pid script_pid=""
((rc == 0)) || { cat "$work/stdout" "$work/stderr" >&2; fail "time_to_quality.sh exited $rc"; }
cat "$work/stdout"
[[ -z $(left_of "$pid") ]] || fail "processes left: $(left_of "$pid")"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  { rows++; seen[$1] = 1
    t = $col["seconds_to_quality"]
    if ($col["status"] != "reached" || t !~ /^[0-9]+(\.[0-9]+)?$/ || t + 0 <= 0) {
      print "row " $1 ": status " $col["status"] ", seconds " t; bad = 1 } }
  END { if (rows != 2 || !seen["single"] || !seen["1"]) { print rows " rows"; bad = 1 }
        exit bad }' "$work/results.csv" || fail "results.csv: $(cat "$work/results.csv")"
[[ $(wc -l < "$work/results_runs.csv") -eq 3 ]] || fail "results_runs.csv: $(cat "$work/results_runs.csv")"
[[ -s $work/ttq.png ]] || fail "no plot"
grep -q '^single ' "$work/stdout" || fail "no single row in the table on stdout"
grep -q '^1 actor process ' "$work/stdout" || fail "no 1-actor row in the table on stdout"
echo "results.csv: a row per set-up with its seconds; the per-run CSV; the plot"

# SIGTERM while a learner and an actor run (64x64: the bar is not reached in a few seconds).
tools/time_to_quality.sh --setups=1 --cap=60 --out="$work/term" --csv="$work/term.csv" \
  > "$work/term.out" 2>&1 &
script_pid=$!
for ((i = 0; i < 100; i++)); do
  [[ -s $work/term/1-1/run/stats.csv ]] && break
  sleep 0.2
done
[[ -n $(left_of "$script_pid") ]] || fail "no learner or actor running: $(cat "$work/term.out")"
kill -TERM "$script_pid"
rc=0
wait "$script_pid" || rc=$?
pid=$script_pid script_pid=""
((rc == 143)) || fail "SIGTERM: exit $rc, not 143: $(cat "$work/term.out")"
for ((i = 0; i < 25; i++)); do [[ -z $(left_of "$pid") ]] && break; sleep 0.2; done
[[ -z $(left_of "$pid") ]] || fail "SIGTERM left processes: $(left_of "$pid")"
echo "SIGTERM: exit 143, nothing left running"
echo "PASS"
