#!/usr/bin/env bash
# End-to-end figures of a distributed run over Cyclone DDS on this machine: one learner and N
# actor processes (deploy/launch.sh) for a fixed time, then, from the run's files and logs:
# transitions/s processed by the learner (mean over the stats after the first second), lost
# and dropped, snapshot bytes, table traffic (keyframes and deltas, MB/s), table latency (learner send → actor swap) p50/p99 per actor,
# and the learner's peak RSS.
#
#   tools/throughput.sh [--actors=2] [--seconds=10] [--secure] [--dashboard] [learner flags...]
#
# --dashboard: with mndq_dashboard watching the run and a client of it (its page's state, and
# /metrics as Prometheus would scrape it, both every 0.5 s), to measure what watching costs.
# --secure: with DDS Security (launch.sh --secure; certificates made afresh in the temporary
# runs folder), to measure what authentication, access control and encryption cost.
# Stats come every 500 ms, so a 10 s run gives about 19 intervals after the first second.
set -euo pipefail
cd "$(dirname "$0")/.."
actors=2 seconds=10 secure=() flags=() dashboard=0
for arg in "$@"; do
  case "$arg" in
    --actors=*) actors="${arg#*=}" ;;
    --seconds=*) seconds="${arg#*=}" ;;
    --secure) secure=(--secure) ;;
    --dashboard) dashboard=1 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) flags+=("$arg") ;;
  esac
done
export MNDQ_RUNS_DIR=$(mktemp -d)
[[ -n ${MNDQ_KEEP:-} ]] || trap 'rm -rf "$MNDQ_RUNS_DIR"' EXIT
run="throughput-$$"
dir=$MNDQ_RUNS_DIR/$run
deploy/launch.sh "${secure[@]}" --run_id="$run" --actors="$actors" --max_episodes=2000000000 \
  --max_seconds="$seconds" --stats_interval_ms=500 "${flags[@]}" > /dev/null
learner=$(awk '$1=="learner"{print $2}' "$dir/pids")
if ((dashboard)); then
  build/bin/mndq_dashboard --run_id="$run" --port=0 > "$MNDQ_RUNS_DIR/dashboard.log" 2>&1 &
  dashboard_pid=$!
  trap 'kill "$dashboard_pid" "${client_pid:-}" 2> /dev/null || true; [[ -n ${MNDQ_KEEP:-} ]] || rm -rf "$MNDQ_RUNS_DIR"' EXIT
  for ((t = 0; t < 50; t++)); do
    url=$(grep -o 'http://[0-9.:]*/' "$MNDQ_RUNS_DIR/dashboard.log" || true)
    [[ -n $url ]] && break
    sleep 0.1
  done
  [[ -n $url ]] || { echo "throughput.sh: mndq_dashboard did not start" >&2; exit 1; }
  /usr/bin/python3 tools/dashboard_client.py "$url" > /dev/null 2>&1 &
  client_pid=$!
fi
while kill -0 "$learner" 2>/dev/null; do sleep 0.2; done
if ((dashboard)); then kill "$client_pid" "$dashboard_pid" 2> /dev/null || true; fi
for ((t = 0; t < 50; t++)); do
  alive=0
  while read -r name pid; do kill -0 "$pid" 2>/dev/null && alive=1; done < "$dir/pids"
  ((alive)) || break
  sleep 0.2
done
deploy/stop.sh "$run" > /dev/null || true

echo "run $run: learner + $actors actor processes, ${seconds} s, ${secure[*]:+DDS Security on, }$( ((dashboard)) && echo "mndq_dashboard and a client, ")flags: ${flags[*]:-(defaults)}"
awk -F, 'NR > 1 && $1 > 1.0 && $4 > 0 {s += $4; n++} END {
  if (n) printf "transitions/s processed by the learner: %.0f (mean of %d stats intervals)\n", s/n, n }' \
  "$dir/stats.csv"
tail -1 "$dir/stats.csv" | awk -F, '{printf "transitions total %d, episodes %d, dropped %d, lost %d\n", $3, $6, $12, $13}'
grep -h '^snapshot' "$dir/logs/learner.log" || true
# "tables sent: K keyframes (X MB), D deltas (Y MB, R rows): P% of …", and per second.
grep -h '^tables sent' "$dir/logs/learner.log" | awk -v s="$seconds" '{
  print; kf = $5; gsub(/[(]/, "", kf); d = $9; gsub(/[(]/, "", d)
  printf "table traffic: %.2f MB/s (full snapshots instead: %.2f MB/s)\n", (kf + d) / s,
    (kf + d) / s * 100 / ($(NF - 6) + 0) }' || true
for f in "$dir"/logs/actor_*.log; do
  a=$(basename "$f" .log)
  grep -ho '[0-9]* table swaps ([^)]*)' "$f" | sed "s/^/$a: /" || true
  grep -ho 'table latency.*' "$f" | sed "s/^/$a: /" || true
done
