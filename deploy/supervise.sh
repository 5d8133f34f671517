#!/usr/bin/env bash
# Keeps a run's learner running (deploy/launch.sh --supervise; README "Fault tolerance"): runs
# the learner command and, when the learner ends abnormally (killed by a signal, or an exit
# code other than 0 and 2), starts it again from the run's checkpoint (the same command with
# --resume=<run folder>; afresh when there is no checkpoint yet), after a backoff that doubles
# from MNDQ_SUPERVISE_BACKOFF_S (1) up to 30 s (back to the start after a learner that lived
# 60 s). It gives up, saying why, after MNDQ_SUPERVISE_FAILURES (5) failures within
# MNDQ_SUPERVISE_WINDOW_S (600) s. A learner that ends with 0 (the run is over, or it was
# stopped) or 2 (bad input: starting it again would fail the same way) is not started again;
# one that ends with 3 (superseded by a standby that took over while it was taken for dead, or
# refused because another learner of the run is active) is started again at once as a standby
# (--standby, run folder <run folder>/standby, or standby-2 … when taken), and so is one that
# fails while a standby of the run is alive (that standby takes over; this one backs it up).
# SIGTERM/SIGINT go to the learner, and the supervisor ends with it.
#
#   deploy/supervise.sh --run_id=X --dir=RUN_FOLDER [--log=FILE] -- LEARNER_COMMAND...
#
# --log: the learner's output is appended there (default: the supervisor's own).
# Exit code: the learner's last (0, 2), or 1 when it gave up. It says what it does on stdout
# (launch.sh sends it to <run folder>/logs/supervisor.log).
set -uo pipefail
source "$(dirname "$0")/run_processes.sh"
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
# The run's DDS domain: the command's, else the run folder's stored settings, else 0.
domain=""
for a in "${command[@]}"; do [[ $a == --dds_domain=* ]] && domain=${a#*=}; done
[[ -z $domain ]] && domain=$(grep -o '"dds_domain": *[0-9]*' "$dir/config.json" 2> /dev/null | grep -o '[0-9]*$')
domain=${domain:-0}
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
    # Another learner is the active one: back it up, from its state over DDS.
    mapfile -d '' cmd < <(standby_command "$run_id" "$domain" "$(free_standby_dir "$dir")" "${command[@]}")
    say "another learner of the run is active (exit 3): starting this one again as a standby"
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
  standby=$(run_processes "$run_id" | awk '$1 == "standby" {print $2; exit}')
  # The newest checkpoint of the run's learners (a standby that took over writes its own).
  newest=$(ls -t "$dir/checkpoint.pb" "$dir"/standby*/checkpoint.pb 2> /dev/null | head -1)
  cmd=("${command[@]}")
  if [[ -n $standby ]]; then
    # A standby is alive: it takes over (or took over); this one backs it up.
    mapfile -d '' cmd < <(standby_command "$run_id" "$domain" "$(free_standby_dir "$dir")" "${command[@]}")
    from="as a standby (standby pid $standby takes over)"
  elif [[ -n $newest ]]; then
    # --resume replaces the command's own run address (and a resumed learner's).
    mapfile -d '' cmd < <(printf '%s\0' "${command[@]}" | grep -zv -e '^--resume=' -e '^--run_id=' -e '^--out=')
    cmd+=("--resume=$(dirname "$newest")")
    from="from $newest"
  else
    from="afresh (no checkpoint yet)"
  fi
  say "the learner failed ($how; ${#failures[@]} of $max_failures within ${window_s} s): starting it again $from in $backoff s"
  sleep "$backoff" &
  wait $! || true
  if ((stopping)); then say "stopped"; exit 0; fi
  backoff=$(awk -v b="$backoff" 'BEGIN { b *= 2; print (b > 30 ? 30 : b) }')
done
