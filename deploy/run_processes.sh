# The processes of a run, found by their command lines (sourced by launch.sh and stop.sh):
#
#   run_processes RUN_ID [DOMAIN]
#
# prints "name pid" for every live mndq_learner ("learner"; "standby" with --standby), mndq_actor ("actor_<id>"),
# mndq_monitor ("monitor") and deploy/supervise.sh ("supervisor") of run RUN_ID: started by deploy/launch.sh or by hand, whatever
# pids file there is. A process names its run with --run_id (a learner resumed with --resume=DIR:
# DIR's folder name) and its domain with --dds_domain (default 0; a resumed learner without one
# takes the checkpoint's, so it matches any DOMAIN). Without DOMAIN, any domain matches.

# One flag's value in a NUL-separated command line on stdin: --name=V, -name=V or --name V.
mndq_flag_value() {
  local name=$1 prev="" arg
  while IFS= read -r -d '' arg; do
    case "$arg" in
      --"$name"=* | -"$name"=*) echo "${arg#*=}"; return ;;
    esac
    if [[ $prev == "--$name" || $prev == "-$name" ]]; then echo "$arg"; return; fi
    prev=$arg
  done
}

run_processes() {
  local run_id=$1 domain=${2:-} cmdline pid exe name id resume d
  for cmdline in /proc/[0-9]*/cmdline; do
    pid=${cmdline#/proc/}
    pid=${pid%/cmdline}
    exe=$({ tr '\0' '\n' < "$cmdline" | head -1; } 2> /dev/null) || continue
    # The supervisor is a script: bash's first argument.
    [[ ${exe##*/} == bash ]] && exe=$({ tr '\0' '\n' < "$cmdline" | sed -n 2p; } 2> /dev/null)
    case "${exe##*/}" in
      supervise.sh) name=supervisor ;;
      mndq_learner) name=learner ;;
      mndq_actor) name=actor ;;
      mndq_monitor) name=monitor ;;
      *) continue ;;
    esac
    id=$({ mndq_flag_value run_id < "$cmdline"; } 2> /dev/null)
    resume=$({ mndq_flag_value resume < "$cmdline"; } 2> /dev/null)
    [[ -z $id && -n $resume ]] && id=$(basename "$resume")
    [[ $id == "$run_id" ]] || continue
    if [[ -n $domain ]]; then
      d=$({ mndq_flag_value dds_domain < "$cmdline"; } 2> /dev/null)
      [[ -z $d && -n $resume ]] && d=$domain  # the checkpoint's
      [[ ${d:-0} == "$domain" ]] || continue
    fi
    [[ $name == actor ]] && name=actor_$({ mndq_flag_value actor_id < "$cmdline"; } 2> /dev/null)
    [[ $name == learner ]] && tr '\0' '\n' < "$cmdline" 2> /dev/null | grep -qx -- '--standby\(=true\)\?' && name=standby
    kill -0 "$pid" 2> /dev/null && echo "$name $pid"
  done
  return 0  # (launch.sh runs under set -e)
}

# free_standby_dir RUN_FOLDER: a run folder for one more standby learner: RUN_FOLDER/standby,
# or RUN_FOLDER/standby-2, -3 … when that one is taken (by a standby that may be active now).
free_standby_dir() {
  local d=$1/standby n=2
  while [[ -e $d ]]; do d=$1/standby-$n; n=$((n + 1)); done
  echo "$d"
}

# standby_command RUN_ID DOMAIN OUT LEARNER_COMMAND...: the command of a standby learner of the
# run made from a learner's (what comes before its mndq_learner, as an env prefix, is kept; its
# flags are not: a standby takes the run's from the active learner).
standby_command() {
  local run_id=$1 domain=$2 out=$3 arg
  shift 3
  for arg in "$@"; do
    echo -n "$arg"; echo -ne '\0'
    [[ ${arg##*/} == mndq_learner ]] && break
  done
  printf '%s\0' --standby --run_id="$run_id" --dds_domain="$domain" --out="$out"
}
