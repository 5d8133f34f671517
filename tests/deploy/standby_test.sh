#!/usr/bin/env bash
# A standby learner (issue 12, item 2), on a DDS domain of its own:
#  - launch.sh --learners=2 starts a learner, a standby (which takes the learner's tables over
#    DDS) and 2 actors; the standby publishes nothing: the monitor sees one learner;
#  - kill -9 of the active learner: the standby takes over within the lease (3 s) plus 1 s, the
#    actors follow it, training goes on, the table version goes on, and nothing is lost (the
#    standby had every batch);
#  - launch.sh --resume: the learner comes back as the new standby (the standby, active now, is
#    alive), and a second --resume starts nothing; SIGSTOP of the active one: the new standby
#    takes over; SIGCONT: the paused one sees the actors follow the new one and exits 3 without
#    taking them back; training goes on, nothing lost;
#  - a standby follows the active learner's deltas; with standbys alive the active learner
#    sends deltas, keyframes only to welcome a new standby.
# Kills only what it started or what launch.sh wrote.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
source deploy/run_processes.sh
export MNDQ_RUNS_DIR=$(mktemp -d)
run="standbytest-$$"
domain=$((100 + $$ % 20))
dir=$MNDQ_RUNS_DIR/$run
bin=build/bin

fail_details() { tail -5 "$dir"/logs/*.log 2> /dev/null; }
on_exit 'kill -CONT $(run_processes "$run" | awk "{print \$2}") 2> /dev/null; kill_pids_file "$dir/pids"; kill_started; kill_ours $(run_processes "$run" | awk "{print \$2}"); rm -rf "$MNDQ_RUNS_DIR"'
json() { $bin/mndq_monitor --run_id="$run" --dds_domain="$domain" --json --once --timeout_s=10; }
stat() { json | grep -o "\"$1\": [0-9.]*" | head -1 | awk '{print $2}'; }
of() { awk -v n="$1" '$1 == n {print $2}' "$dir/pids" | tail -1; }
# Seconds from a date in the shell's clock to the first log line matching PATTERN in FILE.
took() {
  python3 - "$1" "$2" "$3" << 'EOF'
import re, sys, datetime
since, pattern, path = float(sys.argv[1]), sys.argv[2], sys.argv[3]
for line in open(path, errors="replace"):
    m = re.match(r"[IWEF](\d{8}) (\d\d:\d\d:\d\d\.\d+)", line)
    if m and re.search(pattern, line):
        t = datetime.datetime.strptime(m.group(1) + " " + m.group(2), "%Y%m%d %H:%M:%S.%f")
        print(round(t.replace(tzinfo=datetime.timezone.utc).timestamp() - since, 2)); break
EOF
}

deploy/launch.sh --learners=2 --run_id="$run" --actors=2 --dds_domain="$domain" \
  --max_episodes=1000000000 --max_seconds=300 --checkpoint_interval_s=2 --stats_interval_ms=200 \
  > "$MNDQ_RUNS_DIR/launch.log" 2>&1 || fail "launch.sh --learners=2: $(cat "$MNDQ_RUNS_DIR/launch.log")"
grep -q "took the tables of learner" "$dir/logs/standby.log" || fail "the standby took no tables"
wait_for actors_alive == 2 15 > /dev/null
progress "learner and standby"
ol=$(stat other_learners)
[[ ${ol:-0} == 0 ]] || fail "the standby is seen as another learner ($ol)"
for a in 0 1; do
  grep -q "are not the learner's" "$dir/logs/actor_$a.log" && fail "actor $a took the standby for a stranger's reader"
done
v1=$(stat table_version) e1=$(stat episodes_total)
nice_of() { ps -L -o ni= -p "$1" | tr -d ' ' | sort -u | tr '\n' ' ' | sed 's/ $//'; }
[[ $(nice_of "$(of standby)") == 10 ]] || fail "the standby's threads run at nice $(nice_of "$(of standby)"), not 10"

# kill -9 of the active learner: the standby takes over.
active=$(of learner) standby=$(of standby)
t0=$(date +%s.%N)
kill -KILL "$active"
wait_until 10 grep -q "taking over as the active learner" "$dir/logs/standby.log" || fail "the standby did not take over"
takeover=$(took "$t0" "taking over" "$dir/logs/standby.log")
awk "BEGIN{exit !($takeover <= 4)}" || fail "the standby took over after $takeover s (lease 3 s + 1 s)"
# Until then it followed the active learner's deltas, not only its keyframes.
followed=$(grep -o 'it followed [0-9]* keyframes and [0-9]* deltas' "$dir/logs/standby.log" | head -1)
(($(awk '{print $6}' <<< "$followed") > 0)) || fail "the standby followed no delta: ${followed:-no line}"
wait_for actors_alive == 2 15 > /dev/null
progress "kill -9 of learner $active: standby $standby took over after $takeover s ($followed)"
v2=$(stat table_version)
((v2 > v1)) || fail "the table version went back ($v1 -> $v2)"
e2=$(stat episodes_total)
if (($(id -u) == 0)); then  # (without privileges it stays at 10, and says so)
  [[ $(nice_of "$standby") == 0 ]] || fail "the standby that took over runs at nice $(nice_of "$standby"), not 0"
fi
((e2 > e1)) || fail "the run's episode count went back ($e1 -> $e2): the standby did not go on from it"
lost=$(stat lost_total); lost=${lost:-0}
[[ $lost == 0 ]] || fail "$lost batches lost across the takeover"
echo "version $v1 -> $v2, episodes $e1 -> $e2, lost $lost"

# launch.sh --resume: the learner is gone, the standby took over: the learner comes back as the
# new standby (it takes the active one's state), and again nothing more is started.
deploy/launch.sh --resume="$dir" --actors=2 > "$MNDQ_RUNS_DIR/resume.log" 2>&1 || fail "launch.sh --resume: $(cat "$MNDQ_RUNS_DIR/resume.log")"
grep -q "starting the learner again as its standby" "$MNDQ_RUNS_DIR/resume.log" ||
  fail "launch.sh --resume did not start the learner as a standby: $(cat "$MNDQ_RUNS_DIR/resume.log")"
second=$(of standby)
[[ $second != "$standby" ]] || fail "no new standby in the pids file"
wait_until 10 grep -q "took the tables of learner $(grep -o 'DDS participant [0-9]*' "$dir/logs/standby.log" | head -1 | awk '{print $3}')" "$dir/logs/standby-2.log" ||
  fail "the second standby took no tables of the active one: $(tail -2 "$dir/logs/standby-2.log")"
deploy/launch.sh --resume="$dir" --actors=2 > "$MNDQ_RUNS_DIR/resume2.log" 2>&1 || fail "launch.sh --resume again: $(cat "$MNDQ_RUNS_DIR/resume2.log")"
grep -q "one of them active: the learner not started" "$MNDQ_RUNS_DIR/resume2.log" ||
  fail "launch.sh --resume with both learners alive: $(cat "$MNDQ_RUNS_DIR/resume2.log")"
echo "launch.sh --resume: the learner came back as the new standby ($second)"
sleep 1
t0=$(date +%s.%N)
kill -STOP "$standby"
wait_until 10 grep -q "taking over as the active learner" "$dir/logs/standby-2.log" || fail "the second standby did not take over"
takeover=$(took "$t0" "taking over" "$dir/logs/standby-2.log")
sleep 1
kill -CONT "$standby"
wait_gone 15 "$standby" || fail "the paused learner did not step down after SIGCONT"
wait "$standby" 2> /dev/null
grep -q "superseded by learner" "$dir/logs/standby.log" || fail "the paused learner did not say it was superseded"
wait_for actors_alive == 2 15 > /dev/null
progress "SIGSTOP of $standby: $second took over after $takeover s; after SIGCONT the paused one stepped down"
lost=$(stat lost_total); lost=${lost:-0}
[[ $lost == 0 ]] || fail "$lost batches lost across the pause"
for a in 0 1; do kill -0 "$(of "actor_$a")" || fail "actor $a died"; done

# Two standbys (one by launch.sh --resume, one by hand); kill -9 of the active: one takes over.
deploy/launch.sh --resume="$dir" --actors=2 > "$MNDQ_RUNS_DIR/resume3.log" 2>&1 || fail "launch.sh --resume: $(cat "$MNDQ_RUNS_DIR/resume3.log")"
$bin/mndq_learner --standby --run_id="$run" --dds_domain="$domain" --out="$dir/standby-by-hand" \
  > "$dir/logs/standby-by-hand.log" 2>&1 &
started $!
wait_until 15 grep -q "took the tables" "$dir/logs/standby-3.log" || fail "standby-3 took no tables"
wait_until 15 grep -q "took the tables" "$dir/logs/standby-by-hand.log" || fail "the standby by hand took no tables"
kill -KILL "$second"
wait_until 10 grep -q "taking over" "$dir/logs/standby-3.log" "$dir/logs/standby-by-hand.log" || fail "neither standby took over"
sleep 4
n=$(cat "$dir/logs/standby-3.log" "$dir/logs/standby-by-hand.log" | grep -c "taking over")
[[ $n == 1 ]] || fail "$n of two standbys took over"
wait_for actors_alive == 2 15 > /dev/null
progress "two standbys, kill -9 of the active one: one took over, the other stays a standby"
lost=$(stat lost_total); lost=${lost:-0}
[[ $lost == 0 ]] || fail "$lost batches lost across the takeover"
sleep 3  # past the 2 s of keyframes that welcome the other standby (counted below)
deploy/stop.sh "$run" > "$MNDQ_RUNS_DIR/stop.log" 2>&1 || fail "stop.sh: $(cat "$MNDQ_RUNS_DIR/stop.log")"
# With a standby alive the active learner still sends deltas (a standby follows them too):
# keyframes only for 2 s after a new standby shows and every --keyframe_interval_s, not at
# every broadcast. (A keyframe's version goes out as a delta too, so a keyframe at every
# broadcast would give about as many deltas as keyframes.)
winner=$(grep -l "taking over" "$dir/logs/standby-3.log" "$dir/logs/standby-by-hand.log" | head -1)
sent=$(grep -ho 'tables sent: .*' "$winner" | tail -1)
keyframes=$(grep -o '[0-9]* keyframes' <<< "$sent" | awk '{print $1}')
deltas=$(grep -o '[0-9]* deltas' <<< "$sent" | awk '{print $1}')
((2 * ${deltas:-0} > 3 * ${keyframes:-0})) || fail "with a standby alive: ${sent:-no tables sent line in $winner}"
echo "with a standby alive: $sent"
echo "PASS"
