#!/usr/bin/env bash
# Several hosts (issue 5): three network namespaces joined by veth pairs on a bridge, with
# their own addresses, a learner in one and an actor in each of the others, each with a
# generated Cyclone config that names the peers (no multicast). Trains for a few seconds, then
# takes one actor's link down and up again: the learner goes on, the actor comes back.
# Needs root and `ip netns`; says why and skips (exit 77) where those are missing. Removes the
# namespaces and kills what it started, also when it fails. Traffic stays inside the namespaces.
set -uo pipefail
cd "$(dirname "$0")/../.."
source tests/deploy/lib.sh
source tests/deploy/netns_lib.sh
netns_require

tag=$$
work=$(mktemp -d)
run="netns-$tag"
pids=()
fail_details() { tail -3 "$work"/*.log 2>/dev/null; }
cleanup() {
  # The processes first, and gone (netns_lib then removes the namespaces). Every pid is the
  # `ip netns exec` this test started, exec'd into one of its mndq_ binaries.
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null; done
  wait_gone 5 "${pids[@]}"
  rm -rf "$work"
}
on_exit cleanup
# Host 1 the learner, hosts 2 and 3 the actors.
netns_hosts "$tag" 10.77.0 3

stat() {
  (in_ns 1 build/bin/mndq_monitor --run_id="$run" --json --once --timeout_s=10) |
    grep -o "\"$1\": [0-9.]*" | head -1 | awk '{print $2}'
}

in_ns 1 build/bin/mndq_learner --run_id="$run" --out="$work/run" \
  --map=deploy/maps/scene2_10x10.txt --max_episodes=1000000000 --max_seconds=90 \
  --stats_interval_ms=250 > "$work/learner.log" 2>&1 &
pids+=($!)
in_ns 2 build/bin/mndq_actor --run_id="$run" --actor_id=1 --wait_s=20 \
  > "$work/actor1.log" 2>&1 &
pids+=($!)
in_ns 3 build/bin/mndq_actor --run_id="$run" --actor_id=2 --wait_s=20 \
  > "$work/actor2.log" 2>&1 &
pids+=($!)
wait_for actors_alive == 2 20 0.5 > /dev/null
echo "learner and 2 actors in 3 namespaces: both actors alive"

netns_port 2 down
wait_for actors_alive == 1 15 0.5 > /dev/null
t1=$(stat transitions_total); sleep 1; t2=$(stat transitions_total)
awk "BEGIN{exit !($t2 > $t1)}" || fail "the learner stopped learning without actor 1"
kill -0 "${pids[0]}" || fail "the learner died"
echo "actor 1's link down: 1 actor alive, the learner goes on ($t1 -> $t2)"

netns_port 2 up
wait_for actors_alive == 2 30 0.5 > /dev/null
echo "actor 1's link up: it came back"
for pid in "${pids[@]}"; do kill -TERM "$pid"; done
for pid in "${pids[@]}"; do
  wait_gone 10 "$pid" || fail "pid $pid did not stop on SIGTERM within 10 s"
done
echo "PASS"
