#!/usr/bin/env bash
# Starts a distributed run: one mndq_learner and N mndq_actor processes in the background,
# over Cyclone DDS (deploy/cyclonedds.xml: loopback only, unless CYCLONEDDS_URI is set).
#
#   deploy/launch.sh --run_id=X --actors=N [--follow] [learner flags...]
#   deploy/launch.sh --resume=runs/X --actors=N [--follow]
#   deploy/launch.sh --secure --run_id=X --actors=N [--follow] [learner flags...]
#   deploy/launch.sh --supervise --run_id=X --actors=N ...   (also with --resume)
#   deploy/launch.sh --learners=2 --run_id=X --actors=N ...  (a standby learner too)
#
# --resume goes on with the run whose checkpoint.pb is in that folder (the run id is the
# folder's name; the learner needs no other flag: the run's DDS domain, limits and intervals are
# in its checkpoint): it starts what of the run is not alive, the learner if it is gone and each
# of actors 0 … N-1 that is not running (--actors=0: the learner only). The learner's run folder is runs/X/ (its
# --out); logs go to runs/X/logs/, pids to
# runs/X/pids (MNDQ_RUNS_DIR replaces runs/). --follow shows the live monitor until the run ends, then the learner's summary;
# a Ctrl-C leaves the monitor (exit 0) and prints the watch and stop commands again: the run goes on.
# The actors start once the learner is up (it logs "learner of run"). A learner that exits before
# that with a code other than 0 or 3, or an actor that exits at once with a code other than 0 (a
# bad flag), stops what this started: exit 2. A learner that exits 0 first (a resumed run that is
# finished) leaves nothing started: exit 0; 3 (another learner carries the run on): the actors
# join that one.
# ACTOR_FLAGS (environment) adds flags to every actor, e.g. ACTOR_FLAGS="--batch_size=512"; a
# --dds_domain among the learner flags goes to the actors and the monitor as well.
# --secure turns DDS Security on (README "Security"): deploy/security/make_certs.sh makes the CAs,
# identities and permissions in MNDQ_SECURITY_DIR (runs/security/; reused when there) and each
# process gets CYCLONEDDS_URI pointing at its role's configuration there (learner.xml,
# actor-<i>.xml); the monitor command printed carries monitor.xml.
# --learners=2 adds a standby learner (mndq_learner --standby, run folder runs/X/standby/, log
# runs/X/logs/standby.log) that takes over when the learner dies (README "Fault tolerance").
# --supervise starts the learner under deploy/supervise.sh, which starts it again from its
# checkpoint when it fails (with backoff; it gives up after 5 failures in 10 minutes, saying why
# in runs/X/logs/supervisor.log).
# Stop a run with deploy/stop.sh X.
set -euo pipefail
cd "$(dirname "$0")/.."
source deploy/run_processes.sh
runs=${MNDQ_RUNS_DIR:-runs}  # where run folders go

run_id="" actors="" follow=0 resume="" secure=0 supervise=0 learners=1 learner_flags=()
for arg in "$@"; do
  case "$arg" in
    --run_id=*) run_id="${arg#*=}" ;;
    --actors=*) actors="${arg#*=}" ;;
    --follow) follow=1 ;;
    --secure) secure=1 ;;
    --supervise) supervise=1 ;;
    --learners=*) learners="${arg#*=}" ;;
    --resume=*) resume="${arg#*=}" ;;
    --out=*) echo "launch.sh: --out is runs/<run_id>; do not pass it" >&2; exit 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) learner_flags+=("$arg") ;;
  esac
done
if [[ -n "$resume" ]]; then
  if [[ ! -f $resume/checkpoint.pb ]]; then
    echo "launch.sh: --resume=$resume: no checkpoint.pb there" >&2; exit 2
  fi
  [[ -z "$run_id" ]] && run_id=$(basename "$resume")
  runs=$(dirname "$resume")
fi
if [[ -z "$run_id" ]]; then
  echo "launch.sh: --run_id is required (see --help)" >&2; exit 2
fi
if [[ ! "$run_id" =~ ^[A-Za-z0-9_-][A-Za-z0-9._-]{0,63}$ ]]; then
  echo "launch.sh: --run_id=$run_id: give 1-64 characters of A-Z a-z 0-9 . _ -" >&2; exit 2
fi
if [[ -z "$actors" ]]; then
  echo "launch.sh: --actors=N is required (0 to 64; see --help)" >&2; exit 2
fi
if [[ ! "$actors" =~ ^[0-9]+$ ]] || ((actors > 64)); then
  echo "launch.sh: --actors=$actors: give a number of actors from 0 to 64" >&2; exit 2
fi

if [[ ! "$learners" =~ ^[12]$ ]]; then
  echo "launch.sh: --learners=$learners: give 1, or 2 for a standby learner" >&2; exit 2
fi

bin=build/bin
if [[ ! -x $bin/mndq_learner || ! -x $bin/mndq_actor || ! -x $bin/mndq_monitor ]]; then
  echo "launch.sh: building first"
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build build >/dev/null

# Without --secure every process keeps the environment's CYCLONEDDS_URI (or the project's file).
sec="" uri_learner=() uri_monitor=()
if ((secure)); then
  sec=${MNDQ_SECURITY_DIR:-$runs/security}
  deploy/security/make_certs.sh "$sec" --actors="$((actors > 0 ? actors : 1))" > /dev/null ||
    { echo "launch.sh: --secure: deploy/security/make_certs.sh $sec failed" >&2; exit 2; }
  sec=$(cd "$sec" && pwd)
  mkdir -p "$runs"
  if [[ $sec == "$(cd "$runs" && pwd)/$run_id" ]]; then
    echo "launch.sh: --secure: the run folder would be the security folder $sec; pick another run id" >&2
    exit 2
  fi
  uri_learner=(env "CYCLONEDDS_URI=file://$sec/learner.xml")
  uri_monitor=(env "CYCLONEDDS_URI=file://$sec/monitor.xml")
fi

dir=$runs/$run_id
# The learner's --dds_domain goes to the actors and the monitor too (ACTOR_FLAGS comes after it);
# on resume the run's own (config.json's settings), unless given.
domain_flag=()
for f in "${learner_flags[@]}"; do [[ $f == --dds_domain=* ]] && domain_flag=("$f"); done
if [[ -n "$resume" && ${#domain_flag[@]} == 0 ]]; then
  # (A run folder older than the stored settings has none: then the flags' domain, 0.)
  stored=$(grep -o '"dds_domain": *[0-9]*' "$dir/config.json" 2>/dev/null | grep -o '[0-9]*$' || true)
  [[ -n $stored ]] && domain_flag=("--dds_domain=$stored")
fi
domain=${domain_flag[0]:-=0}
domain=${domain#*=}

# What of the run is alive now (found by command line, deploy/run_processes.sh).
alive=$(run_processes "$run_id" "$domain")
if [[ -z "$resume" && -n $alive ]]; then
  echo "launch.sh: run $run_id is running ($(awk '{printf "%s%s pid %s", (NR > 1 ? ", " : ""), $1, $2}' <<< "$alive")); stop it with deploy/stop.sh $run_id, or resume what is missing with --resume=$dir" >&2
  exit 2
fi
alive_pid() { awk -v n="$1" '$1 == n {print $2; exit}' <<< "$alive"; }
if [[ -z "$resume" ]] && [[ -e $dir/episodes.csv || -e $dir/stats.csv || -e $dir/logs ]]; then
  # An earlier run of this id: keep it, under another name.
  old="$dir.$(date +%Y%m%d-%H%M%S)"
  mv "$dir" "$old"
  echo "launch.sh: $dir held an earlier run; moved it to $old"
fi
mkdir -p "$dir/logs"
# The pids file: what of the run is alive now, and what this starts.
echo -n "$alive${alive:+$'\n'}" > "$dir/pids"
started=() actor_pids=()  # what this starts: names; the actors' pids (children of this script)

# log_end LOG: where what is appended to LOG from now on starts (a byte offset for logged).
log_end() { echo $(($(stat -c %s "$1" 2> /dev/null || echo 0) + 1)); }

# logged PID LOG FROM PATTERN SECONDS: 0 once LOG, from byte FROM on, holds PATTERN (or after
# SECONDS: the caller goes on with a slow process); 1 when PID is gone before that.
logged() {
  local t
  for ((t = 0; t < $5 * 20; t++)); do
    grep -q "$4" <(tail -c +"$3" "$2" 2> /dev/null) && return 0
    kill -0 "$1" 2> /dev/null || return 1
    sleep 0.05
  done
}

# start_standby OUT LOG: a standby learner (mndq_learner --standby) into run folder OUT, its
# output appended to LOG; returns once it took the active learner's tables (up to 10 s).
start_standby() {
  local from
  from=$(log_end "$2")
  setsid "${uri_learner[@]}" "$bin/mndq_learner" --standby --run_id="$run_id" "${domain_flag[@]}" \
    --out="$1" >> "$2" 2>&1 < /dev/null &
  local pid=$!
  echo "standby $pid" >> "$dir/pids"
  started+=(standby)
  logged "$pid" "$2" "$from" "took the tables" 10 ||
    { echo "launch.sh: the standby learner exited:" >&2; tail -5 "$2" >&2; exit 2; }
}

# Each process in its own session: a Ctrl-C in this terminal does not reach it; stop.sh does.
if [[ -n $(alive_pid supervisor) ]]; then
  echo "supervisor (pid $(alive_pid supervisor)) is alive: it starts the learner; not started"
elif [[ -n $(alive_pid learner) ]]; then
  echo "learner (pid $(alive_pid learner)) is alive: not started"
elif [[ -n "$resume" ]] && (($(grep -c '^standby ' <<< "$alive") >= 2)); then
  echo "standbys (pids $(awk '$1 == "standby" {printf "%s%s", (n++ ? ", " : ""), $2}' <<< "$alive")) are alive, one of them active: the learner not started"
elif [[ -n "$resume" && -n $(alive_pid standby) ]]; then
  # The learner is gone and a standby is alive: that one takes over (or took over); the learner
  # comes back as its standby, from its state over DDS (the checkpoint here is older).
  out=$(free_standby_dir "$dir")
  echo "standby (pid $(alive_pid standby)) is alive and takes over from the learner that is gone; starting the learner again as its standby ($out, log $dir/logs/${out##*/}.log)"
  start_standby "$out" "$dir/logs/${out##*/}.log"
else
  if [[ -n "$resume" ]]; then
    learner_flags+=("--resume=$dir")
    echo "--- resumed $(date)" >> "$dir/logs/learner.log"
  else
    learner_flags+=("--run_id=$run_id" "--out=$dir")
  fi
  learner_cmd=("${uri_learner[@]}" "$bin/mndq_learner" "${learner_flags[@]}")
  log_start=$(log_end "$dir/logs/learner.log")
  if ((supervise)); then
    # It restarts the learner when it fails (deploy/supervise.sh); stop.sh stops it first.
    setsid deploy/supervise.sh --run_id="$run_id" --dir="$dir" --log="$dir/logs/learner.log" \
      -- "${learner_cmd[@]}" >> "$dir/logs/supervisor.log" 2>&1 < /dev/null &
    learner_pid=$!
    echo "supervisor $learner_pid" >> "$dir/pids"
    started+=(supervisor)
  else
    setsid "${learner_cmd[@]}" >> "$dir/logs/learner.log" 2>&1 < /dev/null &
    learner_pid=$!
    echo "learner $learner_pid" >> "$dir/pids"
    started+=(learner)
  fi
  # Ready when it logs "learner of run" (after its DDS set-up and its second's look for another
  # learner of the run); the actors start after that, or not at all when it exits first:
  #   0  a resumed run that is finished (nothing to do: nothing else started),
  #   3  a resumed run another learner carries on (the actors join that one),
  #   else bad flags or a failure (exit 2, its log shown).
  if ! logged "$learner_pid" "$dir/logs/learner.log" "$log_start" "learner of run" 30; then
    rc=0
    wait "$learner_pid" || rc=$?
    if ((rc == 0)); then
      tail -c +"$log_start" "$dir/logs/learner.log" | grep -v "^--- resumed" | tail -3 || true
      echo "launch.sh: the learner had nothing to do; nothing else started"
      echo -n "$alive${alive:+$'\n'}" > "$dir/pids"  # it is gone: not this run's any more
      exit 0
    elif ((rc == 3)); then
      tail -c +"$log_start" "$dir/logs/learner.log" | tail -1 || true
    else
      echo "launch.sh: the learner exited (code $rc):" >&2
      tail -20 "$dir/logs/learner.log" >&2
      exit 2
    fi
  fi
fi
# --learners=2: a standby learner (mndq_learner --standby), ready before the actors send, so
# that it has every batch the active one has.
if ((learners == 2)) && [[ -z $(alive_pid standby) ]]; then
  start_standby "$(free_standby_dir "$dir")" "$dir/logs/standby.log"
elif ((learners == 2)); then
  echo "standby (pid $(alive_pid standby)) is alive: not started"
fi
for ((i = 0; i < actors; i++)); do
  if [[ -n $(alive_pid "actor_$i") ]]; then
    echo "actor_$i (pid $(alive_pid "actor_$i")) is alive: not started"
    continue
  fi
  uri_actor=()
  [[ -n $sec ]] && uri_actor=(env "CYCLONEDDS_URI=file://$sec/actor-$i.xml")
  # shellcheck disable=SC2086
  setsid "${uri_actor[@]}" "$bin/mndq_actor" --run_id="$run_id" --actor_id="$i" "${domain_flag[@]}" ${ACTOR_FLAGS:-} \
    >> "$dir/logs/actor_$i.log" 2>&1 < /dev/null &
  # $! is the actor's: setsid execs it in place (this script's child leads no process group).
  echo "actor_$i $!" >> "$dir/pids"
  started+=("actor_$i")
  actor_pids+=("actor_$i $!")
done

# A bad flag in ACTOR_FLAGS shows at once: the actors exit with code 2. An actor that is gone
# with exit code 0 did not fail (the run ended already).
sleep 0.3
for name_pid in "${actor_pids[@]}"; do
  name=${name_pid% *} pid=${name_pid#* }
  kill -0 "$pid" 2>/dev/null && continue
  rc=0
  wait "$pid" || rc=$?
  if ((rc == 0)); then
    echo "$name (pid $pid) ended already, exit code 0 (log $dir/logs/$name.log)"
    continue
  fi
  echo "launch.sh: $name exited at once (exit code $rc):" >&2
  cat "$dir/logs/$name.log" >&2
  # What this started only: the pids file begins with what was alive before (--resume).
  tail -n +$((${alive:+$(printf '%s\n' "$alive" | wc -l)} + 1)) "$dir/pids" |
    while read -r _ other; do kill -TERM "$other" 2>/dev/null || true; done
  exit 2
done

if ((${#started[@]} == 0)); then
  echo "run $run_id: everything asked for is alive; nothing started"
else
  echo "run $run_id: started ${started[*]}; logs in $dir/logs/, pids in $dir/pids"
fi
# The commands to watch and stop this run, as given: its DDS domain, its runs folder.
runs_env=""
[[ $runs != runs ]] && runs_env="MNDQ_RUNS_DIR=$runs "
watch_stop="  watch:  ${sec:+CYCLONEDDS_URI=file://$sec/monitor.xml }$bin/mndq_monitor --run_id=$run_id${domain_flag:+ ${domain_flag[0]}}
  stop:   ${runs_env}deploy/stop.sh $run_id"
echo "$watch_stop"
if ((follow)); then
  # A Ctrl-C (SIGINT to this terminal's foreground group: this script and the monitor) leaves the
  # monitor and this script; the run goes on: its processes are in sessions of their own.
  interrupted=0
  trap 'interrupted=1' INT
  "${uri_monitor[@]}" "$bin/mndq_monitor" --run_id="$run_id" "${domain_flag[@]}" --timeout_s=30 || true
  if ((interrupted)); then
    echo "launch.sh: left the monitor; run $run_id goes on (a Ctrl-C reaches neither its learner nor its actors)"
    echo "$watch_stop"
    exit 0
  fi
  # The monitor ended by itself (the run is done): wait for the learner's files and summary.
  learner_pid=$(awk '$1=="supervisor" || $1=="learner" {print $2; exit}' "$dir/pids")
  while ((!interrupted)) && kill -0 "$learner_pid" 2>/dev/null; do sleep 0.2 || true; done  # (a Ctrl-C ends the sleep)
  trap - INT
  if ((interrupted)); then
    echo "launch.sh: left before the learner ended; it goes on (its summary: $dir/logs/learner.log)"
    echo "$watch_stop"
    exit 0
  fi
  grep -v '^[IWEF][0-9]' "$dir/logs/learner.log" || true
fi
