#!/usr/bin/env bash
# Two learners never both act as active (issue 12, item 2), across network partitions: three
# network namespaces as three hosts (tests/deploy/netns_lib.sh), the active learner on host 1,
# a standby on host 2, two actors on host 3.
#  a. the standby cut off from every host (longer than the 3 s lease): it hears no actor call
#     for a learner, so it stays a standby; back on the network it takes the active learner's
#     state again (it missed batches), and counts nothing lost;
#  b. the two learners cut off from each other, the actors reaching both: the actors stay with
#     their learner and call for none, so the standby stays a standby;
#  c. the active learner cut off: the actors lose it and call; the standby takes over within the
#     lease plus 1 s and they follow it, nothing lost; back on the network, the old learner sees
#     the actors follow the new one and steps down (exit 3).
# Needs root and `ip netns` (skips, exit 77, otherwise). Kills only what it started.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
source tests/deploy/netns_lib.sh
netns_require

tag=$$
work=$(mktemp -d)
run="standbynetns-$tag"
bin=build/bin
fail_details() { tail -4 "$work"/*.log 2> /dev/null; }
on_exit 'kill_started; [[ -n ${KEEP:-} ]] || rm -rf "$work"'
netns_hosts "$tag" 10.78.0 3

stat() {  # from the actors' host: what the learner they reach publishes
  (in_ns 3 $bin/mndq_monitor --run_id="$run" --json --once --timeout_s=10) |
    grep -o "\"$1\": [0-9.]*" | head -1 | awk '{print $2}'
}
never() {  # never PATTERN FILE WHAT
  if grep -q "$1" "$2"; then fail "$3: $(grep -m1 "$1" "$2")"; fi
}

in_ns 1 $bin/mndq_learner --run_id="$run" --out="$work/learner" --map=deploy/maps/scene2_10x10.txt \
  --max_episodes=1000000000 --max_seconds=150 --stats_interval_ms=250 > "$work/learner.log" 2>&1 &
learner=$!
started "$learner"
wait_until 15 grep -q "learner of run" "$work/learner.log"
in_ns 2 $bin/mndq_learner --standby --run_id="$run" --out="$work/standby" \
  > "$work/standby.log" 2>&1 &
standby=$!
started "$standby"
for a in 1 2; do
  in_ns 3 $bin/mndq_actor --run_id="$run" --actor_id="$a" --wait_s=20 > "$work/actor$a.log" 2>&1 &
  started $!
done
wait_until 20 grep -q "took the tables of learner" "$work/standby.log" || fail "the standby took no tables"
wait_for actors_alive == 2 20 0.5 > /dev/null
progress "start" 1 > /dev/null
echo "active learner on host 1, standby on host 2, 2 actors on host 3"

# a. The standby cut off.
netns_port 2 down
sleep 6
progress "standby cut off" 1 > /dev/null
never "taking over" "$work/standby.log" "the standby cut off took over"
netns_port 2 up
wait_until 30 grep -q "taking the active learner's state again" "$work/standby.log" ||
  fail "the standby did not notice what it missed"
took_again() { (($(grep -c "took the tables of learner" "$work/standby.log") >= 2)); }
wait_until 20 took_again ||
  fail "the standby did not take the state again"
never "taking over" "$work/standby.log" "the standby took over after the partition"
echo "a. standby cut off for 6 s: stayed a standby; back, it took the state again"

# b. The learners cut off from each other, the actors reaching both.
netns_block 1 2 || fail "blackhole routes"
sleep 6
progress "learners apart" 1 > /dev/null
never "taking over" "$work/standby.log" "the standby took over while the actors had their learner"
netns_unblock 1 2
sleep 2
echo "b. learners apart for 6 s, actors with both: the standby stayed a standby"

# c. The active learner cut off.
t0=$(date +%s)
netns_port 1 down
wait_until 10 grep -q "taking over as the active learner" "$work/standby.log" ||
  fail "the standby did not take over from the cut-off learner"
took=$(($(date +%s) - t0))
((took <= 5)) || fail "the standby took over after $took s (lease 3 s + 1 s, in whole seconds)"
wait_for actors_alive == 2 20 0.5 > /dev/null
progress "after the takeover" 1 > /dev/null
lost=$(stat lost_total)
[[ ${lost:-0} == 0 ]] || fail "$lost batches lost across the partitions and the takeover"
netns_port 1 up
wait_gone 40 "$learner" || fail "the cut-off learner did not step down once back"
wait "$learner"
rc=$?
[[ $rc == 3 ]] || fail "the old learner exited $rc, not 3 (superseded)"
grep -q "superseded by learner" "$work/learner.log" || fail "the old learner did not say why"
progress "after the old learner stepped down" 1 > /dev/null
for a in 1 2; do never "is gone: no learner" "$work/actor$a.log" "actor $a gave up"; done
echo "c. active cut off: the standby took over in ${took} s (lost ${lost:-0}); back, the old one stepped down (exit 3)"
echo "PASS"
