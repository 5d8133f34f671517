#!/usr/bin/env bash
# Multi-process test of DDS Security (README "Security"): deploy/launch.sh --secure runs a
# learner and 2 actors that train. Then processes without the run's credentials try to get in:
#   (a) an actor with no credentials (the plain deploy/cyclonedds.xml), and a monitor likewise;
#   (b) an actor whose certificate comes from another identity CA (same subject name, and the
#       run's own governance and permissions), and one with a whole other CA set;
#   (c) an actor identity trying to publish tables: mndq_learner under actor-0's identity (it
#       must fail to create its writers); the same with actor-0's key and permissions forged to
#       allow it, signed by another permissions CA (its writers exist, nobody matches them); and
#       build/bin/mndq_inject --topic=tables under actor-0's identity when it is built;
#   (d) an actor identity speaking for another actor: mndq_actor --actor_id=1 and mndq_inject
#       as actor 1 under actor-0's identity (DDS refuses them a writer in actor 1's partition).
# A standby under the learner's identity follows the deltas.
# None of them gets anything in: none joins, the learner's stats never list their actor ids,
# nothing is dropped or lost, every transition counted comes from the two real actors, and the
# actors only hold tables the learner published. On the wire (strace of one more actor's sends,
# when strace works here), the run id, in every sample without security, never shows in clear.
# Own run id and DDS domain (parallel-safe); kills
# only the pids it started.
set -uo pipefail
cd "$(dirname "$0")/../.." || exit 2
source tests/deploy/lib.sh
tmp=$(mktemp -d)
export MNDQ_RUNS_DIR=$tmp/runs MNDQ_SECURITY_DIR=$tmp/security
run="sectest-$$"
domain=$((180 + $$ % 40))  # not the other tests' domain 0; within 0-230 (secured domains)
dir=$MNDQ_RUNS_DIR/$run
sec=$MNDQ_SECURITY_DIR
bin=build/bin
on_exit 'kill_started; kill_pids_file "$dir/pids"; rm -rf "$tmp"'  # started: not by launch.sh

stats() {  # the newest stats message, as the monitor identity reads it
  CYCLONEDDS_URI=file://$sec/monitor.xml $bin/mndq_monitor --run_id="$run" --dds_domain="$domain" \
    --json --once --timeout_s=10
}
key() { grep -o "\"$1\": [0-9.]*" | head -1 | awk '{print $2}'; }  # key < json
stat() { stats | key "$1"; }  # for wait_for

# Bad input: exit code 2 and a message.
deploy/security/make_certs.sh > /dev/null 2>&1; [[ $? == 2 ]] || fail "make_certs.sh without a folder: not exit 2"
deploy/security/make_certs.sh "$tmp/x" --actors=many > /dev/null 2>&1
[[ $? == 2 ]] || fail "make_certs.sh --actors=many: not exit 2"

# The authorised run; identities for 4 actors (the traced actor below is actor 3).
deploy/security/make_certs.sh "$sec" --actors=4 > /dev/null || fail "make_certs.sh --actors=4"
ACTOR_FLAGS="--dds_domain=$domain" deploy/launch.sh --secure --run_id="$run" --actors=2 \
  --dds_domain="$domain" --max_episodes=1000000000 --max_seconds=90 --stats_interval_ms=200 \
  > /dev/null || fail "launch.sh --secure"
for f in identity_ca.pem permissions_ca.pem governance.p7s learner.xml actor-0.xml actor-1.xml monitor.xml; do
  [[ -s $sec/$f ]] || fail "launch.sh --secure did not make $sec/$f"
done
grep -q '<Security>' "$sec/actor-0.xml" || fail "actor-0.xml has no Security section"
wait_for actors_alive == 2 15 > /dev/null
wait_for episodes_total '>' 0 10 > /dev/null
before=$(stats)
echo "secure run: 2 actors alive, $(key episodes_total <<< "$before") episodes"

# A second CA set (another identity CA and permissions CA), for (b).
deploy/security/make_certs.sh "$tmp/rogue" --actors=1 > /dev/null || fail "make_certs.sh (second CA)"
sed -e "s|file:$tmp/rogue/permissions_ca.pem|file:$sec/permissions_ca.pem|" \
  -e "s|file:$tmp/rogue/governance.p7s|file:$sec/governance.p7s|" \
  -e "s|file:$tmp/rogue/actor-0.permissions.p7s|file:$sec/actor-0.permissions.p7s|" \
  "$tmp/rogue/actor-0.xml" > "$tmp/foreign-identity.xml"
grep -q "file:$sec/actor-0.permissions.p7s" "$tmp/foreign-identity.xml" || fail "foreign-identity.xml"

intruders=()
intruder() {  # name config actor_id: an actor that must never get in
  CYCLONEDDS_URI=$2 $bin/mndq_actor --run_id="$run" --actor_id="$3" --dds_domain="$domain" \
    --wait_s=5 > "$tmp/$1.log" 2>&1 &
  started $!
  intruders+=($!)
}
intruder no_credentials "file://$PWD/deploy/cyclonedds.xml" 5
intruder foreign_identity "file://$tmp/foreign-identity.xml" 6
intruder foreign_ca_set "file://$tmp/rogue/actor-0.xml" 7

# (c) Forged permissions: actor-0's real key and certificate with a grant of the learner's topics
# for its subject, signed by the second set's permissions CA (with that set's governance).
sed 's|<subject_name>CN=mndq-learner,O=MNDQ</subject_name>|<subject_name>CN=mndq-actor-0,O=MNDQ</subject_name>|' \
  "$sec/learner.permissions.xml" > "$tmp/forged.permissions.xml"
grep -q 'CN=mndq-actor-0' "$tmp/forged.permissions.xml" || fail "forged.permissions.xml"
openssl smime -sign -text -in "$tmp/forged.permissions.xml" -out "$tmp/forged.permissions.p7s" \
  -signer "$tmp/rogue/permissions_ca.pem" -inkey "$tmp/rogue/permissions_ca.key" || fail "openssl smime"
sed -e "s|file:$sec/permissions_ca.pem|file:$tmp/rogue/permissions_ca.pem|" \
  -e "s|file:$sec/governance.p7s|file:$tmp/rogue/governance.p7s|" \
  -e "s|file:$sec/actor-0.permissions.p7s|file:$tmp/forged.permissions.p7s|" \
  "$sec/actor-0.xml" > "$tmp/forged.xml"
CYCLONEDDS_URI=file://$tmp/forged.xml $bin/mndq_learner --run_id="$run" --dds_domain="$domain" \
  --out="$tmp/forger" --max_seconds=6 --stats_interval_ms=200 > "$tmp/forger.log" 2>&1 &
forger=$!
started "$forger"

# (c) An actor identity publishing tables: the learner under actor-0's credentials, on a run of
# its own (on this run it would stop earlier, as a second learner: proto/README.md "Identity").
CYCLONEDDS_URI=file://$sec/actor-0.xml timeout 20 $bin/mndq_learner --run_id="$run-impostor" \
  --dds_domain="$domain" --out="$tmp/impostor" --max_seconds=10 > "$tmp/impostor.log" 2>&1
rc=$?
[[ $rc == 1 ]] || fail "mndq_learner under an actor identity: exit $rc, not 1 ($(tail -2 "$tmp/impostor.log"))"
grep -q "Not Allowed By Security" "$tmp/impostor.log" ||
  fail "mndq_learner under an actor identity: no security denial: $(tail -2 "$tmp/impostor.log")"
[[ -e $tmp/impostor/stats.csv ]] && fail "the impostor learner wrote stats"
echo "(c) learner under actor-0's identity: exit $rc, $(grep -o 'dds_create_[a-z]*: Not Allowed By Security' "$tmp/impostor.log" | head -1)"
if [[ -x $bin/mndq_inject ]]; then
  CYCLONEDDS_URI=file://$sec/actor-0.xml timeout 20 $bin/mndq_inject --run_id="$run" \
    --dds_domain="$domain" --topic=tables --kind=replay > "$tmp/inject.log" 2>&1
  rc=$?
  ((rc != 0)) || fail "mndq_inject --topic=tables under actor-0's identity succeeded: $(tail -2 "$tmp/inject.log")"
  ((rc != 2)) || fail "mndq_inject refused the flags this test gives it (bad input): $(tail -2 "$tmp/inject.log")"
  echo "(c) mndq_inject --topic=tables under actor-0's identity: exit $rc: $(tail -1 "$tmp/inject.log")"
else
  echo "(c) $bin/mndq_inject not built: only the impostor learner"
fi

# (d) An actor identity speaking for another actor: actor-0's credentials may write
# transitions only in actor 0's partition, so an actor 1 under them (or mndq_inject claiming
# actor 1) gets no writer; the learner's stats below list only the two real actors.
CYCLONEDDS_URI=file://$sec/actor-0.xml timeout 20 $bin/mndq_actor --run_id="$run" --actor_id=1 \
  --dds_domain="$domain" --wait_s=10 > "$tmp/as_other.log" 2>&1
rc=$?
[[ $rc == 1 ]] || fail "actor 1 under actor-0's identity: exit $rc, not 1: $(tail -2 "$tmp/as_other.log")"
grep -q "Not Allowed By Security" "$tmp/as_other.log" ||
  fail "actor 1 under actor-0's identity: no security denial: $(tail -2 "$tmp/as_other.log")"
echo "(d) actor 1 under actor-0's identity: exit 1, $(grep -o 'dds_create_writer[^:]*: Not Allowed By Security' "$tmp/as_other.log" | head -1)"
if [[ -x $bin/mndq_inject ]]; then
  CYCLONEDDS_URI=file://$sec/actor-0.xml timeout 20 $bin/mndq_inject --run_id="$run" \
    --dds_domain="$domain" --topic=transitions --kind=silence --sender=1 > "$tmp/inject_as_1.log" 2>&1
  rc=$?
  [[ $rc == 1 ]] || fail "mndq_inject as actor 1 under actor-0's identity: exit $rc: $(tail -2 "$tmp/inject_as_1.log")"
  grep -q "Not Allowed By Security" "$tmp/inject_as_1.log" ||
    fail "mndq_inject as actor 1 under actor-0's identity: $(tail -2 "$tmp/inject_as_1.log")"
  echo "(d) mndq_inject as actor 1 under actor-0's identity: exit 1: $(grep -o "DDS refused.*" "$tmp/inject_as_1.log" | head -1)"
fi

wait "$forger"
rc=$?
summary=$(grep "^run $run:" "$tmp/forger.log")
[[ $rc == 0 && -n $summary ]] || fail "the learner with forged permissions did not run: exit $rc, $(tail -2 "$tmp/forger.log")"
[[ $summary == "run $run: 0 episodes, 0 transitions,"* ]] || fail "the forger received: $summary"
echo "(c) learner with actor-0's key and forged permissions: its writers and reader matched nobody ($summary)"

for i in "${!intruders[@]}"; do
  wait "${intruders[$i]}"
  rc=$?
  name=$(sed -n "$((i + 1))p" <<< $'no_credentials\nforeign_identity\nforeign_ca_set')
  [[ $rc == 1 ]] || fail "$name actor: exit $rc, not 1: $(tail -2 "$tmp/$name.log")"
  grep -q "joined run" "$tmp/$name.log" && fail "$name actor joined the run"
  echo "($name) actor: exit 1: $(grep -v '^[IWEF][0-9]' "$tmp/$name.log" | tail -1)"
done
CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds.xml $bin/mndq_monitor --run_id="$run" \
  --dds_domain="$domain" --json --once --timeout_s=3 > "$tmp/plain_monitor.log" 2>&1 &&
  fail "a monitor without credentials read the stats: $(head -c 200 "$tmp/plain_monitor.log")"
echo "(no_credentials) monitor: read nothing"

after=$(stats)
t1=$(key transitions_total <<< "$before"); t2=$(key transitions_total <<< "$after")
awk "BEGIN{exit !($t2 > $t1)}" || fail "training stopped ($t1 -> $t2)"
ids=$(grep -o '"actor_id": [0-9]*' <<< "$after" | awk '{print $2}' | sort -n | tr '\n' ' ')
[[ $ids == "0 1 " ]] || fail "the learner's stats list actors '$ids', not '0 1'"
[[ $(key dropped_total <<< "$after") == 0 ]] || fail "dropped: $(grep -o '"dropped": {[^}]*}' <<< "$after")"
[[ $(key lost_total <<< "$after") == 0 ]] || fail "lost batches"
per_actor=$(grep -o '"transitions": [0-9]*' <<< "$after" | awk '{s += $2} END {print s}')
[[ $per_actor == "$t2" ]] || fail "transitions_total $t2, but the two actors sent $per_actor"
version=$(key table_version <<< "$after")
for lag in $(grep -o '"policy_lag": [0-9]*' <<< "$after" | awk '{print $2}'); do
  ((lag <= version)) || fail "an actor's policy lag $lag exceeds the learner's version $version"
done
echo "learner: actors '$ids', transitions $t1 -> $t2 all from them, nothing dropped or lost"

# Encryption: what one more authorised actor sends, until the run's end stops it.
wire=""
if command -v strace > /dev/null && strace -qq -o /dev/null true 2> /dev/null; then
  CYCLONEDDS_URI=file://$sec/actor-3.xml strace -f -qq -e trace=sendmsg,sendto -e signal=none \
    -s 65536 -x -o "$tmp/wire.txt" $bin/mndq_actor --run_id="$run" --actor_id=3 \
    --dds_domain="$domain" > "$tmp/traced_actor.log" 2>&1 &
  wire=$!
  started "$wire"
  wait_until 10 grep -q "joined run" "$tmp/traced_actor.log"
  sleep 2
else
  echo "strace is missing or may not trace here: no look at the wire"
fi

# A standby under the learner's identity follows the active learner's deltas (it may read them).
CYCLONEDDS_URI=file://$sec/learner.xml $bin/mndq_learner --standby --run_id="$run" \
  --dds_domain="$domain" --out="$tmp/standby" > "$tmp/standby.log" 2>&1 &
standby=$!
started "$standby"
wait_until 15 grep -q "took the tables" "$tmp/standby.log" || fail "the secure standby took no tables: $(tail -2 "$tmp/standby.log")"
sleep 3  # past the 2 s of keyframes that welcome it
kill -TERM "$standby"
wait_gone 10 "$standby" || fail "the secure standby did not stop"
grep -q "no reader of the table deltas" "$tmp/standby.log" && fail "the secure standby may not read the deltas"
followed=$(grep -o 'it followed [0-9]* keyframes and [0-9]* deltas' "$tmp/standby.log" | tail -1)
(($(awk '{print $6}' <<< "$followed") > 0)) || fail "the secure standby followed no delta: ${followed:-no line}"
echo "standby under the learner's identity: $followed"

deploy/stop.sh "$run" > /dev/null || fail "stop.sh"
if [[ -n $wire ]]; then
  wait_gone 10 "$wire"
  grep -q "joined run" "$tmp/traced_actor.log" || fail "the traced actor did not join: $(tail -2 "$tmp/traced_actor.log")"
  read -r sends clear < <(python3 - "$tmp/wire.txt" "$run" <<'PY'
import codecs, re, sys
sends = clear = 0
for line in open(sys.argv[1], errors="replace"):
    data = b"".join(codecs.escape_decode(s)[0] for s in re.findall(r'"((?:[^"\\]|\\.)*)"', line))
    sends += 1
    clear += sys.argv[2].encode() in data
print(sends, clear)
PY
)
  ((sends > 100)) || fail "the traced actor sent only $sends datagrams"
  ((clear == 0)) || fail "the run id went out in clear in $clear of $sends datagrams"
  echo "wire: $sends datagrams of an authorised actor, none with the run id in clear"
fi
final=$(grep -o 'table version [0-9]*' "$dir/logs/learner.log" | tail -1 | awk '{print $3}')
for a in 0 1; do
  log=$dir/logs/actor_$a.log
  swaps=$(grep -o '[0-9]* table swaps' "$log" | awk '{print $1}')
  [[ -n $swaps && -n $final ]] || fail "actor $a or the learner did not report (swaps '$swaps', version '$final')"
  ((swaps <= final)) || fail "actor $a swapped $swaps tables, the learner published $final versions"
  grep -q "tables of a resumed learner" "$log" && fail "actor $a took tables of another learner"
done
for f in config.json episodes.csv stats.csv eval.json trajectory.csv; do
  [[ -s $dir/$f ]] || fail "the learner did not write $f"
done
(($(wc -l < "$dir/episodes.csv") > 1)) || fail "no episodes recorded"
echo "final: table version $final, greedy evaluation $(tr -d '\n ' < "$dir/eval.json" | head -c 120)"
echo "PASS"
