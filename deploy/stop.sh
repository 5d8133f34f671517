#!/usr/bin/env bash
# Stops a run started by deploy/launch.sh: SIGTERM to the learner (it broadcasts "done",
# which stops the actors, and writes its files), then to every actor still running; waits up
# to 10 s for each, then SIGKILL. Only the pids in runs/<run_id>/pids are touched, and only
# while they are still this project's processes.
#
#   deploy/stop.sh <run_id>
set -uo pipefail
cd "$(dirname "$0")/.."
runs=${MNDQ_RUNS_DIR:-runs}  # where run folders go
if [[ $# -ne 1 || $1 == -h || $1 == --help ]]; then
  sed -n '2,/^set -uo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
  [[ $# -eq 1 ]] && exit 0
  exit 2
fi
run_id=$1
if [[ ! -f $runs/$run_id/pids ]]; then
  echo "stop.sh: no run '$run_id' (no $runs/$run_id/pids)" >&2; exit 2
fi

ours() { kill -0 "$1" 2>/dev/null && grep -q mndq_ "/proc/$1/cmdline" 2>/dev/null; }

stop_one() {  # name pid
  local name=$1 pid=$2
  if ! ours "$pid"; then echo "$name (pid $pid): not running"; return; fi
  kill -TERM "$pid"
  for ((t = 0; t < 100; t++)); do
    ours "$pid" || { echo "$name (pid $pid): stopped"; return; }
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null
  echo "$name (pid $pid): did not stop within 10 s, killed"
}

while read -r name pid; do [[ $name == learner ]] && stop_one "$name" "$pid"; done < "$runs/$run_id/pids"
while read -r name pid; do [[ $name != learner ]] && stop_one "$name" "$pid"; done < "$runs/$run_id/pids"
left=0
while read -r name pid; do ours "$pid" && left=1; done < "$runs/$run_id/pids"
if ((left)); then echo "stop.sh: some processes of run $run_id are still running" >&2; exit 1; fi
echo "run $run_id: nothing left running"
