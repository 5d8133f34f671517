#!/usr/bin/env bash
# Time to quality: the wall seconds until the learner's greedy policy reaches success >= S and
# collisions <= C per episode (its background evaluation, --until_quality=S,C, which also ends
# the run), for each set-up:
#
#   single   build/bin/mndq_train --actors=1 (a learner and one actor thread, one process)
#   N        one mndq_learner and N mndq_actor processes over Cyclone DDS on loopback
#   hosts    three network namespaces as three hosts joined by veth pairs on a bridge
#            (tests/deploy/netns_lib.sh): the learner in one, --hosts_actors actors split over
#            the other two, each namespace with its own Cyclone configuration made from
#            deploy/cyclonedds-hosts.xml.template; needs root and `ip netns`, else skipped
#            (saying why). The namespaces are removed at exit.
#
#   tools/time_to_quality.sh [--map=deploy/maps/gen_48x48_t6_p2.txt] [--until_quality=0.9,0.1]
#       [--setups=single,actors,hosts] [--actors=1,2,4,8] [--hosts_actors=2] [--cap=300]
#       [--eval_interval_s=1] [--repeats=1] [--seed=1] [--out=runs/time_to_quality]
#       [--csv=OUT/results.csv] [--plot=FILE.png] [--dds_domain=D] [--learner_flag=F ...]
#
# --learner_flag=F (repeatable) passes F to the learner (mndq_learner, and mndq_train in
# single), e.g. --learner_flag=--delta_tolerance=0.001.
#
# --setups: a comma list of single, N (N actor processes), actors (every N of --actors), hosts.
# Seconds to quality: the time of the tables of the first background evaluation that met the
# bar (stats.csv's eval_elapsed_s; for single, mndq_train's "background evaluation ... of the
# tables at X s ... --until_quality reached" line), on the learner's own clock from its start.
# An evaluation runs every --eval_interval_s on a copy of the tables, so the figure is known to
# within about that. A set-up that does not reach the bar within --cap seconds (the learner's
# --max_seconds; mndq_train is sent SIGTERM --cap wall seconds after its launch) is reported
# as "not reached in CAP s" with the best evaluation it had (the highest success among those
# within the collision bar, else the highest success; mndq_train reports only its newest).
# Also reported: wall_s, the process's wall time from launch to exit (DDS start-up, the final
# greedy evaluation and the run files included), and the episodes and transitions the learner
# had applied at that point: from the stats row (every 250 ms) nearest in time to the
# evaluated tables; for single, mndq_train's totals at its end, just after that evaluation.
# --repeats=R runs each set-up R times, repeat k with --seed=SEED+k-1, and reports medians (a
# repeat that did not reach the bar counts as infinitely slow: the median is "not reached" when
# half or more of the repeats did not reach it).
#
# Output: a table on stdout; --csv (default OUT/results.csv): one row per set-up; beside it
# results_runs.csv (the CSV's name with _runs): one row per run; the run folders and logs in
# OUT/<setup>-<repeat>/; --plot: a bar chart of the seconds per set-up
# (tools/plot_time_to_quality.py, matplotlib). Every DDS process uses
# CYCLONEDDS_URI=file://<repo>/deploy/cyclonedds.xml unless CYCLONEDDS_URI is set (hosts: the
# namespaces' own). Exit 0 when every run ended (reached or not), 1 when a run failed (a process
# exited with an error or left no result), 2 on a bad argument. On exit, SIGINT or SIGTERM it
# stops every process it started (SIGTERM, SIGKILL after 10 s) and nothing else.
set -euo pipefail
export LC_ALL=C
orig_pwd=$PWD
self="$(cd "$(dirname "$0")" && pwd)/$(basename "$0")"
cd "$(dirname "$self")/.."
repo=$PWD
me=time_to_quality.sh

usage() { sed -n '2,/^set -euo/p' "$self" | sed '$d' | sed 's/^# \{0,1\}//'; }
bad() { echo "$me: $*; see --help" >&2; exit 2; }
abs() { [[ $1 == /* ]] && echo "$1" || echo "$orig_pwd/$1"; }

map=deploy/maps/gen_48x48_t6_p2.txt quality=0.9,0.1 setups=single,actors,hosts actors=1,2,4,8
hosts_actors=2 cap=300 eval_interval=1 repeats=1 seed=1 out="" csv="" plot="" domain=$((200 + $$ % 30))
learner_flags=()
for arg in "$@"; do
  case "$arg" in
    -h | --help) usage; exit 0 ;;
    --map=*) map=${arg#*=} ;;
    --until_quality=*) quality=${arg#*=} ;;
    --setups=*) setups=${arg#*=} ;;
    --actors=*) actors=${arg#*=} ;;
    --hosts_actors=*) hosts_actors=${arg#*=} ;;
    --cap=*) cap=${arg#*=} ;;
    --eval_interval_s=*) eval_interval=${arg#*=} ;;
    --repeats=*) repeats=${arg#*=} ;;
    --seed=*) seed=${arg#*=} ;;
    --out=*) out=$(abs "${arg#*=}") ;;
    --csv=*) csv=$(abs "${arg#*=}") ;;
    --plot=*) plot=$(abs "${arg#*=}") ;;
    --dds_domain=*) domain=${arg#*=} ;;
    --learner_flag=*) learner_flags+=("${arg#*=}") ;;
    *) bad "unknown argument '$arg'" ;;
  esac
done

number='^([0-9]+\.?[0-9]*|\.[0-9]+)$'
bar_s=${quality%%,*} bar_c=${quality#*,}
[[ $quality == *,* && $bar_s =~ $number && $bar_c =~ $number ]] ||
  bad "--until_quality=$quality: give S,C (success, collisions per episode), as 0.9,0.1"
awk "BEGIN{exit !($bar_s <= 1)}" || bad "--until_quality=$quality: the success rate S is at most 1"
positive() { [[ $1 =~ $number ]] && awk "BEGIN{exit !($1 > 0)}"; }
positive "$cap" || bad "--cap=$cap: give seconds > 0"
positive "$eval_interval" || bad "--eval_interval_s=$eval_interval: give seconds > 0"
[[ $repeats =~ ^[1-9][0-9]*$ ]] || bad "--repeats=$repeats: give a whole number >= 1"
[[ $seed =~ ^[1-9][0-9]*$ ]] || bad "--seed=$seed: give a whole number >= 1"
[[ $hosts_actors =~ ^[1-9][0-9]*$ ]] || bad "--hosts_actors=$hosts_actors: give a whole number >= 1"
[[ $domain =~ ^[0-9]+$ ]] || bad "--dds_domain=$domain: give 0 to 230"
((domain <= 230)) || bad "--dds_domain=$domain: give 0 to 230"
[[ $actors =~ ^[1-9][0-9]*(,[1-9][0-9]*)*$ ]] || bad "--actors=$actors: give a comma list of actor counts, as 1,2,4,8"
# A map as given from the repository (deploy/maps/...) or from where the script was started.
if [[ ! -f $map ]]; then
  [[ -f $(abs "$map") ]] || bad "--map=$map: no such file"
  map=$(abs "$map")
fi

# The set-ups, in order, each once.
list=()
add_setup() { local s; for s in "${list[@]}"; do [[ $s == "$1" ]] && return; done; list+=("$1"); }
IFS=, read -r -a items <<< "$setups"
((${#items[@]})) || bad "--setups is empty"
for item in "${items[@]}"; do
  case "$item" in
    single | hosts) add_setup "$item" ;;
    actors) IFS=, read -r -a ns <<< "$actors"; for n in "${ns[@]}"; do add_setup "$n"; done ;;
    *) [[ $item =~ ^[1-9][0-9]*$ ]] || bad "--setups: '$item' is not single, actors, hosts or an actor count"
       add_setup "$item" ;;
  esac
done

out=${out:-$repo/runs/time_to_quality}
csv=${csv:-$out/results.csv}
[[ $csv == *.csv ]] && runs_csv=${csv%.csv}_runs.csv || runs_csv=$csv.runs.csv
if [[ -n $plot ]]; then
  [[ $plot == *.png ]] || bad "--plot=$plot: give a .png file"
  /usr/bin/python3 -c 'import matplotlib' 2> /dev/null ||
    { echo "$me: --plot needs /usr/bin/python3 with matplotlib (Debian: python3-matplotlib)" >&2; exit 1; }
fi
bin=build/bin
for b in mndq_train mndq_learner mndq_actor; do
  [[ -x $bin/$b ]] || { echo "$me: $bin/$b is missing: cmake --build build --target mndq_learner mndq_actor mndq_train" >&2; exit 1; }
done
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$repo/deploy/cyclonedds.xml}
mkdir -p "$out" "$(dirname "$csv")"

# --- Processes: only those this script started, stopped on any exit. ---------------------------
started=()
mndq_on_exit=()  # tests/deploy/netns_lib.sh registers the namespaces' removal here
ours() { kill -0 "$1" 2> /dev/null && grep -q mndq_ "/proc/$1/cmdline" 2> /dev/null; }
stop_pids() {  # SIGTERM to each pid still ours, SIGKILL to those left after 10 s
  local pid i left
  for pid in "$@"; do ! ours "$pid" || kill -TERM "$pid" 2> /dev/null || true; done
  for ((i = 0; i < 50; i++)); do
    left=0
    for pid in "$@"; do ours "$pid" && left=1; done
    ((left)) || break
    sleep 0.2
  done
  for pid in "$@"; do ! ours "$pid" || kill -KILL "$pid" 2> /dev/null || true; done
  for pid in "$@"; do wait "$pid" 2> /dev/null || true; done
  return 0
}
# shellcheck disable=SC2317  # run by the EXIT trap
cleanup() {
  trap - INT TERM
  ((${#started[@]})) && stop_pids "${started[@]}"
  local c
  for c in "${mndq_on_exit[@]}"; do eval "$c" || true; done
  return 0
}
trap cleanup EXIT
trap 'echo "" >&2; echo "$me: interrupted" >&2; exit 130' INT
trap 'echo "" >&2; echo "$me: terminated" >&2; exit 143' TERM

now_us() { local t=${EPOCHREALTIME/[.,]/}; echo "${t#0}"; }
seconds_since() { awk -v a="$1" -v b="$(now_us)" 'BEGIN{printf "%.3f", (b - a) / 1e6}'; }
# wait_stop PID START_US LIMIT_S: waits for PID to end; at LIMIT_S after START_US sends it
# SIGTERM, 30 s later SIGKILL. Sets rc to its exit status.
wait_stop() {
  local pid=$1 start=$2 limit_us termed=0 term_at=0 t
  limit_us=$(awk -v l="$3" 'BEGIN{printf "%d", l * 1e6}')
  while kill -0 "$pid" 2> /dev/null; do
    t=$(now_us)
    if ((!termed && t - start >= limit_us)); then
      ! ours "$pid" || kill -TERM "$pid" 2> /dev/null || true
      termed=1 term_at=$t
    fi
    if ((termed && t - term_at >= 30000000)); then ! ours "$pid" || kill -KILL "$pid" 2> /dev/null || true; fi
    sleep 0.2
  done
  rc=0
  wait "$pid" || rc=$?
}

# --- Network namespaces as hosts (tests/deploy/netns_lib.sh). ----------------------------------
hosts_ready="" hosts_skip=""
# shellcheck disable=SC2317  # called by tests/deploy/netns_lib.sh
fail() { netns_error=${netns_error:-$*}; return 1; }  # netns_lib's first failure: hosts skipped
prepare_hosts() {
  [[ -n $hosts_ready || -n $hosts_skip ]] && return 0
  if [[ $(id -u) -ne 0 ]]; then hosts_skip="needs root to create network namespaces"; return 0; fi
  if ! command -v ip > /dev/null || ! ip netns list > /dev/null 2>&1; then
    hosts_skip="needs 'ip netns' (Debian package iproute2)"; return 0
  fi
  # shellcheck source=tests/deploy/netns_lib.sh
  source tests/deploy/netns_lib.sh
  netns_error=""
  netns_hosts "t$$" 10.79.0 3 > /dev/null 2>&1 || true
  if [[ -z $netns_error ]]; then
    if command -v ping > /dev/null && ! ip netns exec "$(netns_ns 1)" ping -c 1 -W 2 10.79.0.2 > /dev/null 2>&1; then
      netns_error="host 1 cannot reach host 2 over the bridge"
    fi
  fi
  if [[ -n $netns_error ]]; then
    hosts_skip="'ip netns' failed: $netns_error"
    netns_cleanup > /dev/null 2>&1 || true
    return 0
  fi
  hosts_ready=1
}

# --- One run of a set-up. ------------------------------------------------------------------------
# Each sets: status (reached | not reached in CAP s | failed: why), t (seconds to quality), wall,
# episodes, transitions, counts_at (quality | end), ev_s, ev_c, ev_at (the evaluation that met
# the bar, else the best seen).
clear_result() { status="" t="" wall="" episodes="" transitions="" counts_at="" ev_s="" ev_c="" ev_at=""; }

run_single() {  # DIR SEED
  local dir=$1 s=$2 start pid line
  start=$(now_us)
  "$bin/mndq_train" --actors=1 --map="$map" --episodes=10000000 --until_quality="$quality" \
    --eval_interval_s="$eval_interval" --seed="$s" --out="$dir/run" ${learner_flags[@]+"${learner_flags[@]}"} \
    > "$dir/train.log" 2> "$dir/train.err" &
  pid=$!
  started+=("$pid")
  wait_stop "$pid" "$start" "$cap"
  wall=$(seconds_since "$start")
  if ((rc != 0)); then status="failed: mndq_train exited $rc ($dir/train.err)"; return; fi
  line=$(grep -E '^background evaluation \([0-9]+ episodes\) of the tables at ' "$dir/train.log" | tail -1 || true)
  if [[ $line =~ tables\ at\ ([0-9.]+)\ s:\ success\ ([0-9.]+)%,\ collisions\ ([0-9.]+) ]]; then
    ev_at=${BASH_REMATCH[1]}
    ev_s=$(awk -v p="${BASH_REMATCH[2]}" 'BEGIN{printf "%.4f", p / 100}')
    ev_c=$(awk -v c="${BASH_REMATCH[3]}" 'BEGIN{printf "%.4f", c}')
  fi
  [[ $(grep -E '^trained ' "$dir/train.log" || true) =~ :\ ([0-9]+)\ episodes, ]] && episodes=${BASH_REMATCH[1]}
  [[ $(grep -E ' applied, ' "$dir/train.log" || true) =~ ([0-9]+)\ applied, ]] && transitions=${BASH_REMATCH[1]}
  counts_at=end
  if [[ -z $episodes ]]; then status="failed: no summary in $dir/train.log"; return; fi
  if [[ $line == *"--until_quality reached"* ]] && awk "BEGIN{exit !($ev_at <= $cap)}"; then
    status=reached t=$ev_at
  else
    status="not reached in $cap s"
  fi
}

# The best evaluation (s, c) against (bs, bc): the highest success among those within the
# collision bar C, else the highest success; the fewer collisions between equal successes.
better='function better(s, c, bs, bc, C) {
  if ((c <= C) != (bc <= C)) return c <= C
  return s > bs || (s == bs && c < bc) }'
# From a learner's stats.csv: reached t episodes transitions counts_at ev_s ev_c ev_at.
parse_stats() {
  awk -F, -v S="$bar_s" -v C="$bar_c" -v cap="$cap" "$better"'
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i
              split("elapsed_s eval_elapsed_s eval_success_rate eval_mean_collisions episodes_total transitions_total", need, " ")
              for (k in need) if (!(need[k] in col)) { print "missing column " need[k] > "/dev/stderr"; bad = 1; exit }
              next }
    { n++; el[n] = $col["elapsed_s"]; ep[n] = $col["episodes_total"]; tr[n] = $col["transitions_total"]
      if ($col["eval_elapsed_s"] == "") next
      s = $col["eval_success_rate"] + 0; c = $col["eval_mean_collisions"] + 0; at = $col["eval_elapsed_s"] + 0
      if (!found && s >= S && c <= C && at <= cap) { found = 1; t = at; fs = s; fc = c }
      if (!best || better(s, c, bs, bc, C)) { best = 1; bs = s; bc = c; bt = at } }
    END { if (bad || n == 0) exit 1
          if (found) { k = 1
                       for (i = 2; i <= n; i++) if ((el[i] - t) ^ 2 < (el[k] - t) ^ 2) k = i
                       printf "1 %.3f %s %s quality %.4f %.4f %.3f\n", t, ep[k], tr[k], fs, fc, t }
          else if (best) printf "0 - %s %s end %.4f %.4f %.3f\n", ep[n], tr[n], bs, bc, bt
          else print 0, "-", ep[n], tr[n], "end", "-", "-", "-" }' "$1"
}

run_actors() {  # DIR SEED N hosts|loopback
  local dir=$1 s=$2 n=$3 where=$4 run start lpid i pid apids=() r
  run="ttq-$$-$(basename "$dir")"
  local learner=("$bin/mndq_learner" --run_id="$run" --dds_domain="$domain" --map="$map"
    --until_quality="$quality" --eval_interval_s="$eval_interval" --max_seconds="$cap"
    --max_episodes=2000000000 --stats_interval_ms=250 --seed="$s" --out="$dir/run"
    ${learner_flags[@]+"${learner_flags[@]}"})
  start=$(now_us)
  if [[ $where == hosts ]]; then
    in_ns 1 "${learner[@]}" > "$dir/learner.log" 2>&1 &
  else
    "${learner[@]}" > "$dir/learner.log" 2>&1 &
  fi
  lpid=$!
  started+=("$lpid")
  for ((i = 0; i < n; i++)); do
    local actor=("$bin/mndq_actor" --run_id="$run" --dds_domain="$domain" --actor_id="$i" --wait_s=30)
    if [[ $where == hosts ]]; then
      in_ns $((2 + i % 2)) "${actor[@]}" > "$dir/actor_$i.log" 2>&1 &
    else
      "${actor[@]}" > "$dir/actor_$i.log" 2>&1 &
    fi
    apids+=($!)
    started+=($!)
  done
  # The learner ends itself (the bar or --max_seconds); a minute more and it is stopped.
  wait_stop "$lpid" "$start" "$(awk -v c="$cap" 'BEGIN{print c + 60}')"
  wall=$(seconds_since "$start")
  local lrc=$rc
  # The actors stop on the learner's "done".
  for ((i = 0; i < 100; i++)); do
    r=0
    for pid in "${apids[@]}"; do kill -0 "$pid" 2> /dev/null && r=1; done
    ((r)) || break
    sleep 0.2
  done
  stop_pids "${apids[@]}"
  if ((lrc != 0)); then status="failed: mndq_learner exited $lrc ($dir/learner.log)"; return; fi
  if [[ ! -s $dir/run/stats.csv ]] || ! r=$(parse_stats "$dir/run/stats.csv"); then
    status="failed: no stats in $dir/run/stats.csv"; return
  fi
  local reached
  read -r reached t episodes transitions counts_at ev_s ev_c ev_at <<< "$r"
  [[ $t == - ]] && t=""
  [[ $ev_s == - ]] && ev_s="" ev_c="" ev_at=""
  if ((reached)); then status=reached; else status="not reached in $cap s"; fi
}

# --- The runs. -----------------------------------------------------------------------------------
describe() {
  case "$1" in
    single) echo "single (mndq_train --actors=1)" ;;
    hosts) echo "hosts (3 netns, $hosts_actors actors)" ;;
    1) echo "1 actor process" ;;
    *) echo "$1 actor processes" ;;
  esac
}
# The median of numbers, "inf" (not reached) counting as infinitely large; empty when it is inf.
median() {
  printf '%s\n' "$@" | sed 's/^inf$/1e300/' | sort -g | awk '{v[NR] = $1} END {
    m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    if (m < 1e299) print m }'
}
csv_field() { [[ $1 == *[,\"]* ]] && echo "\"${1//\"/\"\"}\"" || echo "$1"; }

echo "time to quality on $map: greedy success >= $bar_s and collisions <= $bar_c per episode;" \
  "evaluation every $eval_interval s; cap $cap s; $repeats repeat(s) from seed $seed; runs in $out"
echo "setup,repeat,seed,status,seconds_to_quality,wall_s,episodes,transitions,counts_at,eval_success,eval_collisions,eval_at_s,run_dir" > "$runs_csv"
declare -A row_status row_t row_wall row_ep row_tr row_ev row_es row_ec row_ea
any_failed=0
for setup in "${list[@]}"; do
  if [[ $setup == hosts ]]; then
    prepare_hosts
    if [[ -n $hosts_skip ]]; then
      echo "hosts set-up skipped: $hosts_skip"
      row_status[$setup]="skipped: $hosts_skip"
      continue
    fi
    [[ $CYCLONEDDS_URI == "file://$repo/deploy/cyclonedds.xml" ]] ||
      echo "hosts set-up: each namespace uses its own Cyclone configuration, not CYCLONEDDS_URI"
  fi
  ts=() walls=() eps=() trs=() reached=0 failed=0
  best_s="" best_c="" best_at=""
  for ((k = 1; k <= repeats; k++)); do
    dir=$out/$setup-$k
    rm -rf "$dir"
    mkdir -p "$dir"
    clear_result
    s=$((seed + k - 1))
    echo -n "$(describe "$setup"), repeat $k/$repeats (seed $s): " >&2
    case "$setup" in
      single) run_single "$dir" "$s" ;;
      hosts) run_actors "$dir" "$s" "$hosts_actors" hosts ;;
      *) run_actors "$dir" "$s" "$setup" loopback ;;
    esac
    echo "$status${t:+ at $t s}, wall $wall s" >&2
    fields=("$setup" "$k" "$s" "$status" "$t" "$wall" "$episodes" "$transitions" "$counts_at" "$ev_s" "$ev_c" "$ev_at" "$dir")
    line=""
    for f in "${fields[@]}"; do line+="$(csv_field "$f"),"; done
    echo "${line%,}" >> "$runs_csv"
    case "$status" in
      reached) reached=$((reached + 1)); ts+=("$t"); walls+=("$wall"); eps+=("$episodes"); trs+=("$transitions") ;;
      failed*) failed=$((failed + 1)); ts+=(inf); walls+=(inf); eps+=(inf); trs+=(inf) ;;
      *) ts+=(inf); walls+=(inf); eps+=(inf); trs+=(inf) ;;
    esac
    # The best evaluation over the repeats.
    if [[ -n $ev_s ]] && { [[ -z $best_s ]] ||
        awk -v s="$ev_s" -v c="$ev_c" -v bs="$best_s" -v bc="$best_c" -v C="$bar_c" \
          "$better"' BEGIN { exit !better(s + 0, c + 0, bs + 0, bc + 0, C + 0) }'; }; then
      best_s=$ev_s best_c=$ev_c best_at=$ev_at
    fi
  done
  if ((failed)); then
    any_failed=1
    row_status[$setup]="failed in $failed of $repeats runs (see $runs_csv)"
  else
    row_t[$setup]=$(median "${ts[@]}")
    if [[ -n ${row_t[$setup]} ]]; then
      row_status[$setup]=reached
      row_wall[$setup]=$(median "${walls[@]}")
      row_ep[$setup]=$(median "${eps[@]}")
      row_tr[$setup]=$(median "${trs[@]}")
    else
      row_status[$setup]="not reached in $cap s"
    fi
  fi
  row_ev[$setup]="$reached of $repeats"
  row_es[$setup]=$best_s row_ec[$setup]=$best_c row_ea[$setup]=$best_at
done

# --- The table and the CSV. ----------------------------------------------------------------------
echo "setup,description,status,runs_reached,seconds_to_quality,wall_s,episodes,transitions,best_eval_success,best_eval_collisions,best_eval_at_s,map,until_quality,cap_s,eval_interval_s,repeats" > "$csv"
printf '%-32s %-22s %9s %12s %14s  %s\n' setup "seconds to quality" "wall s" episodes transitions "best eval"
for setup in "${list[@]}"; do
  st=${row_status[$setup]}
  if [[ $st == reached ]]; then shown=${row_t[$setup]}; else shown=$st; fi
  ev="-"
  [[ -n ${row_es[$setup]:-} ]] &&
    ev="success ${row_es[$setup]}, collisions ${row_ec[$setup]} (tables at ${row_ea[$setup]} s)"
  [[ $setup == single && -n ${row_es[$setup]:-} && $st != reached ]] && ev="$ev, the newest"
  printf '%-32s %-22s %9s %12s %14s  %s\n' "$(describe "$setup")" "$shown" "${row_wall[$setup]:--}" \
    "${row_ep[$setup]:--}" "${row_tr[$setup]:--}" "$ev"
  fields=("$setup" "$(describe "$setup")" "$st" "${row_ev[$setup]:-}" "${row_t[$setup]:-}" "${row_wall[$setup]:-}"
    "${row_ep[$setup]:-}" "${row_tr[$setup]:-}" "${row_es[$setup]:-}" "${row_ec[$setup]:-}" "${row_ea[$setup]:-}"
    "$map" "$quality" "$cap" "$eval_interval" "$repeats")
  line=""
  for f in "${fields[@]}"; do line+="$(csv_field "$f"),"; done
  echo "${line%,}" >> "$csv"
done
((repeats > 1)) && echo "(medians of $repeats repeats; best eval: the best of any repeat)"
echo "episodes and transitions: the learner's at the stats row nearest the evaluated tables;" \
  "single: mndq_train's totals at its end"
echo "results: $csv (per run: $runs_csv)"
if [[ -n $plot ]]; then
  mkdir -p "$(dirname "$plot")"
  if /usr/bin/python3 tools/plot_time_to_quality.py "$csv" "$plot"; then
    echo "plot: $plot"
  else
    echo "$me: the plot failed" >&2
    any_failed=1
  fi
fi
exit $((any_failed))
