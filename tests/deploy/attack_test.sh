#!/usr/bin/env bash
# Attacks on a run's trust (issue 11), each failing on the code before it: an mndq_learner and
# two mndq_actor processes train on scene2_10x10 (DDS domain 17) while mndq_inject attacks,
# one kind after another:
#   identities     made-up actor ids and processes (bounded state, honest actors go on)
#   impossible     well-formed transitions the map cannot produce (refused, not learned)
#   fake_episodes  episode records with no transitions behind them (not counted)
#   silence        actor 0's real process identity with a sequence far ahead (impostor)
#   rogue_learner  the run's configuration and next-epoch tables saying "done" (foreign)
#   huge_valid     real batches padded to what the transitions type allows (1 MiB), 100/s
#   passive_reader a reader of the actors' transitions that never reads (actors report it)
#   participants   200 processes on the domain (the old limit was 120): each gets a participant
#                  index, and the run goes on
# After each: every process alive, the receiver counted the reason, training runs at no less
# than half its clean rate during the attack and at 65% of it after (the clean rate is
# measured first; a monitor streams the stats; the margin is this shared 2-core machine's
# noise: docs/security.md has the rates measured). At the end: the learner's peak RSS below
# 300 MB, the final greedy policy succeeds in at least 90% of 50 episodes (as a clean run's
# does), and the run's episodes are the honest actors' only.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
tmp=$(mktemp -d)
run="attacktest-$$"
domain=17
bin=build/bin
fail_details() { tail -3 "$tmp"/*.log 2> /dev/null; }
on_exit 'kill_started; rm -rf "$tmp"'
dds=(--run_id="$run" --dds_domain=$domain)

# The scripted patrolman: the final policy is held to a clean run's bar, set for it (against the
# learned one a long clean run's greedy success is 0.8 to 0.91: README "Results").
$bin/mndq_learner "${dds[@]}" --map=deploy/maps/scene2_10x10.txt --patrolman=scripted \
  --max_episodes=1000000000 --max_seconds=600 --stats_interval_ms=250 --checkpoint_interval_s=5 --out="$tmp/run" \
  > "$tmp/learner.log" 2>&1 &
learner=$!; started "$learner"
actors=()
for i in 0 1; do
  $bin/mndq_actor "${dds[@]}" --actor_id=$i > "$tmp/actor$i.log" 2>&1 &
  actors+=($!); started $!
done
$bin/mndq_monitor "${dds[@]}" --json --timeout_s=120 > "$tmp/stats.jsonl" 2> "$tmp/monitor.log" &
monitor=$!; started "$monitor"

# The newest stats line's field (python expression on `s`).
stat() { tail -1 "$tmp/stats.jsonl" 2> /dev/null | python3 -c "
import json, sys
try: s = json.loads(sys.stdin.readline())
except Exception: sys.exit()
print($1)" 2> /dev/null; }
# Transitions per second over the last N seconds of stats (from the totals, not one interval).
rate() {
  python3 - "$tmp/stats.jsonl" "$1" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
last = rows[-1]
first = next((r for r in rows if r['elapsed_s'] >= last['elapsed_s'] - float(sys.argv[2])), rows[0])
dt = last['elapsed_s'] - first['elapsed_s']
print(int((int(last.get('transitions_total', 0)) - int(first.get('transitions_total', 0))) / dt) if dt > 0 else 0)
EOF
}
dropped() { stat "s.get('dropped', {}).get('$1', 0)"; }
actor_dropped() { stat "sum(int(a.get('dropped', {}).get('$1', 0)) for a in s['actors'] if a['actor_id'] in (0, 1))"; }
alive() {
  kill -0 "$learner" 2> /dev/null || fail "the learner died ($1)"
  for a in "${actors[@]}"; do kill -0 "$a" 2> /dev/null || fail "an actor died ($1)"; done
}

trained() { (($(stat "int(s.get('episodes_total', 0))") > 1000)); }
wait_until 30 trained 2> /dev/null || fail "no training within 30 s"
sleep 3
clean=$(rate 3)
echo "clean: $clean transitions/s"
((clean > 0)) || fail "no clean rate"

# attack NAME WHERE:REASON INJECT-ARGS...: the attack for 4 s, the rate in its last 2 s and,
# from 1 s after it, over 3 s.
attack() {
  local name=$1 where=${2%%:*} reason=${2#*:}
  shift 2
  local before after during later
  before=$([[ $where == learner ]] && dropped "$reason" || actor_dropped "$reason")
  $bin/mndq_inject "${dds[@]}" --seconds=4 --wait_s=10 "$@" >> "$tmp/inject.log" 2>&1 &
  local inject=$!; started "$inject"
  sleep 3.5
  during=$(rate 2)
  wait "$inject" || fail "$name: mndq_inject failed: $(tail -2 "$tmp/inject.log")"
  sleep 4
  later=$(rate 3)
  after=$([[ $where == learner ]] && dropped "$reason" || actor_dropped "$reason")
  alive "$name"
  echo "$name: $where '$reason' drops ${before:-0} -> ${after:-0}; transitions/s during $during, after $later (clean $clean)"
  [[ $reason == - ]] || ((${after:-0} > ${before:-0})) || fail "$name: $where did not count '$reason'"
  ((during * 2 >= clean)) || fail "$name: $during transitions/s during the attack, below half of $clean"
  ((later * 100 >= clean * 65)) || fail "$name: $later transitions/s after the attack, below 65% of $clean"
}

attack identities learner:identities --topic=transitions --kind=identities --interval_ms=0 --count=40000
attack impossible learner:impossible --topic=transitions --kind=impossible --interval_ms=2 --count=0
attack fake_episodes learner:episode --topic=transitions --kind=fake_episodes --interval_ms=2 --count=0
attack silence learner:impostor --topic=transitions --kind=silence --interval_ms=2 --count=0
attack rogue_learner actor:foreign --topic=tables --kind=rogue_learner --interval_ms=2 --count=0
attack huge_valid learner:quarantined --topic=transitions --kind=huge_valid --interval_ms=10 --count=0
# passive_reader: what cannot be prevented without DDS Security (docs/security.md): a reliable
# reader that never reads holds the actors' writes (Cyclone 0.10 never gives up on a reader that
# does not acknowledge). Checked: the actors see it and say so, and once it is
# gone the run trains at its rate again. (The rate during it is printed, not checked.)
$bin/mndq_inject "${dds[@]}" --topic=transitions --kind=passive_reader --seconds=3 >> "$tmp/inject.log" 2>&1 &
inject=$!; started "$inject"
sleep 2.5
during=$(rate 2)
wait "$inject" || fail "passive_reader: mndq_inject failed: $(tail -2 "$tmp/inject.log")"
sleep 5  # its participant's DDS lease (3 s) when it left without deleting it
later=$(rate 3)
alive passive_reader
# (Its batches held, an actor says so in its log at once; its stats carry it once batches flow.)
for i in 0 1; do
  grep -q "reader(s) of our transitions are not the learner's" "$tmp/actor$i.log" ||
    fail "passive_reader: actor $i did not report the foreign reader"
done
echo "passive_reader: actors reported a foreign reader; transitions/s during $during (not prevented without Security), after $later (clean $clean)"
((later * 100 >= clean * 65)) || fail "passive_reader: $later transitions/s after the attack, below 65% of $clean"
# Nothing a sender did moved an honest actor's stream.
for id in 0 1; do
  [[ $(stat "next(int(a.get('duplicates', 0)) for a in s['actors'] if a['actor_id'] == $id)") == 0 ]] ||
    fail "actor $id has duplicates: its sequence was moved"
done
[[ $(stat "int(s.get('other_learners', 0))") == 0 ]] || fail "the rogue learner is still seen"

# A second learner of the run, started by mistake: refused (exit 2, naming the live one), and
# it touched nothing of the run's folder.
$bin/mndq_learner "${dds[@]}" --map=deploy/maps/scene2_10x10.txt --out="$tmp/second" \
  > "$tmp/second.log" 2>&1
rc=$?
((rc == 2)) || fail "a second learner of the run exited $rc, not 2: $(tail -2 "$tmp/second.log")"
grep -q "already has a live learner" "$tmp/second.log" || fail "the second learner did not say why"
[[ ! -e $tmp/second/episodes.csv ]] || fail "the second learner wrote episodes.csv"
echo "second learner: $(tail -1 "$tmp/second.log")"
alive "the second learner"

# 200 processes on the domain (the old limit was 120): every one gets a participant index (a
# process that cannot exits 1, and so does mndq_inject), and the run trains on after them.
$bin/mndq_inject "${dds[@]}" --kind=participants --count=200 --seconds=15 > "$tmp/participants.log" 2>&1 ||
  fail "200 processes could not all join the domain: $(tail -2 "$tmp/participants.log")"
alive participants
e1=$(stat "int(s.get('episodes_total', 0))")
sleep 3
e2=$(stat "int(s.get('episodes_total', 0))")
((e2 > e1)) || fail "training stopped after 200 processes joined (episodes $e1 -> $e2)"
echo "participants: 200 processes joined the domain; training went on (episodes $e1 -> $e2)"

hwm=$(awk '/VmHWM/{print $2}' "/proc/$learner/status")
echo "learner peak RSS $hwm kB"
((hwm < 300000)) || fail "learner peak RSS $hwm kB"
kill -TERM "$learner"
wait "$learner"; rc=$?
((rc == 0)) || fail "learner exit code $rc"
for a in "${actors[@]}"; do wait "$a"; done
$bin/mndq_eval --checkpoint="$tmp/run/checkpoint.pb" --episodes=50 --out="$tmp/eval" \
  > "$tmp/eval.log" 2>&1 || fail "mndq_eval: $(tail -2 "$tmp/eval.log")"
python3 -c "
import json, sys
e = json.load(open('$tmp/eval/eval.json'))
print('final greedy policy: success', e['success_rate'])
sys.exit(0 if e['success_rate'] >= 0.9 else 1)" || fail "the final policy is worse than a clean run's"
python3 -c "
import csv, sys
bad = [r for r in csv.DictReader(open('$tmp/run/episodes.csv')) if r['actor'] not in ('0', '1', '2')]
sys.exit(1 if bad else 0)" || fail "episodes.csv holds episodes of no honest actor"
echo "PASS"
