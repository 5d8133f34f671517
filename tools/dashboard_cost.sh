#!/usr/bin/env bash
# What watching a run costs the learner (issue 15: at most 2%): tools/throughput.sh without and
# with --dashboard (mndq_dashboard and a client fetching its state and /metrics every 0.5 s),
# alternated, PAIRS times (odd pairs without first, even ones with); each run's transitions/s,
# then the means and their ratio.
#
#   tools/dashboard_cost.sh [--pairs=6] [--seconds=10] [throughput.sh flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
pairs=6 seconds=10 flags=()
for arg in "$@"; do
  case "$arg" in
    --pairs=*) pairs="${arg#*=}" ;;
    --seconds=*) seconds="${arg#*=}" ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) flags+=("$arg") ;;
  esac
done
[[ $pairs =~ ^[1-9][0-9]*$ ]] || { echo "dashboard_cost.sh: --pairs=$pairs: a positive number" >&2; exit 2; }
rate() { tools/throughput.sh --seconds="$seconds" "$@" | awk '/processed by the learner/ {print $6}'; }
echo "pair  without  with  change"
sum_without=0 sum_with=0
for ((i = 1; i <= pairs; i++)); do
  # Which goes first alternates too: the second run of a pair was seen to gain a few percent.
  if ((i % 2)); then
    a=$(rate "${flags[@]}")
    b=$(rate --dashboard "${flags[@]}")
  else
    b=$(rate --dashboard "${flags[@]}")
    a=$(rate "${flags[@]}")
  fi
  awk -v i="$i" -v a="$a" -v b="$b" 'BEGIN {printf "%4d  %7d  %7d  %+.1f%%\n", i, a, b, 100 * (b - a) / a}'
  sum_without=$((sum_without + a)) sum_with=$((sum_with + b))
done
awk -v a="$sum_without" -v b="$sum_with" -v n="$pairs" 'BEGIN {
  printf "mean  %7d  %7d  %+.1f%%\n", a / n, b / n, 100 * (b - a) / a }'
