#!/usr/bin/env bash
# Stops a run: every mndq_learner, mndq_actor, mndq_monitor and deploy/supervise.sh process of
# the run, found by its command line (deploy/run_processes.sh: started by deploy/launch.sh or by hand) and in
# runs/<run_id>/pids. SIGTERM to a supervisor first (it stops its learner), to the learners next (a learner broadcasts "done", which stops
# the actors, and writes its files), then to every actor and monitor still running; waits up to
# 10 s for each, then SIGKILL. Says what became of each. Only this project's processes are touched.
#
#   deploy/stop.sh <run_id>
#
# Exit code 0 when nothing of the run is left running (also when nothing was), 1 when something
# is, 2 when there is no such run (no process and no runs/<run_id>/).
set -uo pipefail
cd "$(dirname "$0")/.."
source deploy/run_processes.sh
runs=${MNDQ_RUNS_DIR:-runs}  # where run folders go
if [[ $# -ne 1 || $1 == -h || $1 == --help ]]; then
  sed -n '2,/^set -uo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
  [[ $# -eq 1 ]] && exit 0
  exit 2
fi
run_id=$1

ours() { kill -0 "$1" 2>/dev/null && grep -q mndq_ "/proc/$1/cmdline" 2>/dev/null; }

# name pid, each process once: the command lines' and the pids file's (still ours).
procs=$(
  {
    run_processes "$run_id"
    [[ -f $runs/$run_id/pids ]] && while read -r name pid; do ours "$pid" && echo "$name $pid"; done < "$runs/$run_id/pids"
  } | sort -u -k2,2
)
if [[ -z $procs ]]; then
  if [[ ! -d $runs/$run_id ]]; then
    echo "stop.sh: no run '$run_id': no process of it runs, and there is no $runs/$run_id/" >&2
    exit 2
  fi
  echo "run $run_id: nothing running"
  exit 0
fi

stop_one() {  # name pid
  local name=$1 pid=$2
  if ! ours "$pid"; then echo "$name (pid $pid): already gone"; return; fi
  kill -TERM "$pid"
  for ((t = 0; t < 100; t++)); do
    ours "$pid" || { echo "$name (pid $pid): stopped"; return; }
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null
  echo "$name (pid $pid): did not stop within 10 s, killed"
}

# A supervisor first (it would start the learner again), then the learners, then the rest.
while read -r name pid; do [[ $name == supervisor ]] && stop_one "$name" "$pid"; done <<< "$procs"
while read -r name pid; do [[ $name == learner ]] && stop_one "$name" "$pid"; done <<< "$procs"
while read -r name pid; do [[ $name != learner && $name != supervisor ]] && stop_one "$name" "$pid"; done <<< "$procs"
left=$(run_processes "$run_id")
if [[ -n $left ]]; then
  echo "stop.sh: still running of run $run_id: $(tr '\n' ' ' <<< "$left")" >&2
  exit 1
fi
echo "run $run_id: nothing left running"
