#!/usr/bin/env bash
# Keeps a run's learner running (deploy/launch.sh --supervise; README "Fault tolerance"): runs
# the learner command and, when the learner ends abnormally (killed by a signal, or an exit
# code other than 0 and 2), starts it again from the run's checkpoint (the same command with
# --resume=<run folder>; afresh when there is no checkpoint yet), after a backoff that doubles
# from MNDQ_SUPERVISE_BACKOFF_S (1) up to 30 s (back to the start after a learner that lived
# 60 s). It gives up, saying why, after MNDQ_SUPERVISE_FAILURES (5) failures within
# MNDQ_SUPERVISE_WINDOW_S (600) s. A learner that ends with 0 (the run is over, or it was
# stopped) or 2 (bad input: starting it again would fail the same way) is not started again;
# one that ends with 3 (superseded by a standby that took over while it was taken for dead) is
# started again at once as a standby (--standby, run folder <run folder>/standby).
# SIGTERM/SIGINT go to the learner, and the supervisor ends with it.
#
#   deploy/supervise.sh --run_id=X --dir=RUN_FOLDER [--log=FILE] -- LEARNER_COMMAND...
#
# --log: the learner's output is appended there (default: the supervisor's own).
# Exit code: the learner's last (0, 2), or 1 when it gave up. It says what it does on stdout
# (launch.sh sends it to <run folder>/logs/supervisor.log).
set -uo pipefail
run_id="" dir="" log=/dev/stdout
while (($#)); do
  case "$1" in
    --run_id=*) run_id=${1#*=} ;;
    --dir=*) dir=${1#*=} ;;
    --log=*) log=${1#*=} ;;
    --) shift; break ;;
    *) echo "supervise.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
if [[ -z $run_id || -z $dir || $# == 0 ]]; then
  echo "supervise.sh: give --run_id, --dir and -- the learner command" >&2; exit 2
fi
command=("$@")
max_failures=${MNDQ_SUPERVISE_FAILURES:-5}
window_s=${MNDQ_SUPERVISE_WINDOW_S:-600}
backoff0=${MNDQ_SUPERVISE_BACKOFF_S:-1}
for v in "$max_failures" "$window_s"; do
  [[ $v =~ ^[1-9][0-9]*$ ]] || { echo "supervise.sh: MNDQ_SUPERVISE_FAILURES and _WINDOW_S must be positive integers" >&2; exit 2; }
done
[[ $backoff0 =~ ^[0-9]+(\.[0-9]+)?$ ]] || { echo "supervise.sh: MNDQ_SUPERVISE_BACKOFF_S=$backoff0: give seconds" >&2; exit 2; }

say() { echo "supervise.sh $(date '+%F %T'): run $run_id: $*"; }
child=0 stopping=0
trap 'stopping=1; ((child > 0)) && kill -TERM "$child" 2> /dev/null' TERM INT

failures=()  # when each failure happened (s since the epoch)
backoff=$backoff0
cmd=("${command[@]}")
while true; do
  started=$(date +%s)
  "${cmd[@]}" >> "$log" 2>&1 < /dev/null &
  child=$!
  say "learner started (pid $child): ${cmd[*]}"
  # wait returns early when a trapped signal comes; wait again for the learner itself.
  while true; do
    wait "$child"
    rc=$?
    kill -0 "$child" 2> /dev/null || break
  done
  child=0
  if ((stopping)); then say "stopped (the learner exited $rc)"; exit 0; fi
  if ((rc == 0)); then say "the learner finished (exit 0)"; exit 0; fi
  if ((rc == 2)); then say "the learner refused its input (exit 2): not starting it again"; exit 2; fi
  if ((rc == 3)); then
    # Superseded: another learner took over while this one was taken for dead. Back it up.
    cmd=("${command[@]}" --standby --out="$dir/standby")
    say "the learner was superseded by one that took over (exit 3): starting it again as a standby"
    continue
  fi
  how="exit $rc"
  ((rc > 128)) && how="killed by signal $((rc - 128))"
  now=$(date +%s)
  ((now - started >= 60)) && backoff=$backoff0
  kept=()
  for t in "${failures[@]}" "$now"; do ((now - t < window_s)) && kept+=("$t"); done
  failures=("${kept[@]}")
  if ((${#failures[@]} >= max_failures)); then
    say "giving up: the learner failed ${#failures[@]} times within ${window_s} s (last: $how); resume it with deploy/launch.sh --resume=$dir"
    exit 1
  fi
  cmd=("${command[@]}")
  if [[ -s $dir/checkpoint.pb ]]; then
    cmd+=("--resume=$dir")
    from="from $dir/checkpoint.pb"
  else
    from="afresh (no checkpoint yet)"
  fi
  say "the learner failed ($how; ${#failures[@]} of $max_failures within ${window_s} s): starting it again $from in $backoff s"
  sleep "$backoff" &
  wait $! || true
  if ((stopping)); then say "stopped"; exit 0; fi
  backoff=$(awk -v b="$backoff" 'BEGIN { b *= 2; print (b > 30 ? 30 : b) }')
done
