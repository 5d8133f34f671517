# The shell tests' common part (tests/deploy/*.sh, tests/install/*.sh), sourced, never run:
#
#   on_exit CMD...         run CMD at exit (pass or fail), the latest registered first
#   fail MSG               "FAIL: MSG" and the test's own fail_details (if it has one) on stderr, exit 1
#   started PID...         remember pids this test started (for kill_started)
#   ours PID               PID is alive and one of this project's processes (mndq_ in its command)
#   kill_ours PID...       SIGKILL each PID that is still ours: never a pid reused by another program
#   kill_started           kill_ours on every pid given to `started`
#   kill_pids_file FILE    kill_ours on every pid of a deploy/launch.sh pids file ("name pid" lines)
#   wait_until SECONDS CMD...   run CMD every 0.2 s until it succeeds; 1 if it never did in time
#   wait_gone SECONDS PID...    wait until no PID is alive; 1 if one still is after SECONDS
#   wait_for KEY OP VALUE SECONDS [POLL_S]   until `stat KEY` (the test's own function: one
#                          value of the run's newest stats) OP VALUE holds (awk: == > >= ...),
#                          polled every POLL_S (0.2) s; prints the value, or fails naming the last
#   progress WHAT [SECONDS]   `stat transitions_total` grows over SECONDS (2), or fails naming
#                          WHAT; prints "WHAT: transitions A -> B"
#
# A test sources it after `set -uo pipefail`; the EXIT trap is this file's, so a test registers
# its cleanup with on_exit instead of its own trap.

mndq_on_exit=()
mndq_started=()

on_exit() { mndq_on_exit+=("$*"); }
mndq_run_on_exit() {
  local i
  for ((i = ${#mndq_on_exit[@]} - 1; i >= 0; i--)); do eval "${mndq_on_exit[$i]}"; done
}
trap mndq_run_on_exit EXIT

fail() {  # on stderr: seen even where the caller sends stdout away (wait_for ... > /dev/null)
  echo "FAIL: $*" >&2
  if declare -F fail_details > /dev/null; then fail_details >&2; fi
  exit 1
}

started() { mndq_started+=("$@"); }
ours() { kill -0 "$1" 2> /dev/null && grep -q mndq_ "/proc/$1/cmdline" 2> /dev/null; }
kill_ours() {
  local pid
  for pid in "$@"; do
    grep -q mndq_ "/proc/$pid/cmdline" 2> /dev/null && kill -KILL "$pid" 2> /dev/null
  done
  return 0
}
kill_started() { kill_ours "${mndq_started[@]}"; }
kill_pids_file() {
  [[ -f $1 ]] || return 0
  local _ pid
  while read -r _ pid; do kill_ours "$pid"; done < "$1"
}

wait_until() {
  local seconds=$1 i
  shift
  for ((i = 0; i < seconds * 5; i++)); do
    "$@" && return 0
    sleep 0.2
  done
  "$@"
}
wait_gone() {
  local seconds=$1 pid i
  shift
  for pid in "$@"; do
    for ((i = 0; i < seconds * 5; i++)); do
      kill -0 "$pid" 2> /dev/null || break
      sleep 0.2
    done
    kill -0 "$pid" 2> /dev/null && return 1
  done
  return 0
}
wait_for() {
  local poll=${5:-0.2} v="" i n
  n=$(awk "BEGIN{print int($4 / $poll)}")
  for ((i = 0; i < n; i++)); do
    v=$(stat "$1")
    if [[ -n "$v" ]] && awk "BEGIN{exit !($v $2 $3)}"; then echo "$v"; return 0; fi
    sleep "$poll"
  done
  fail "$1 $2 $3 not reached within $4 s (last: ${v:-none})"
}
progress() {
  local t1 t2
  t1=$(stat transitions_total); sleep "${2:-2}"; t2=$(stat transitions_total)
  awk "BEGIN{exit !(${t2:-0} > ${t1:-0})}" || fail "$1: no training (transitions $t1 -> $t2)"
  echo "$1: transitions $t1 -> $t2"
}
