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
if [[ $(id -u) -ne 0 ]]; then echo "SKIP: needs root to create network namespaces"; exit 77; fi
if ! command -v ip >/dev/null || ! ip netns list >/dev/null 2>&1; then
  echo "SKIP: needs 'ip netns' (Debian package iproute2)"; exit 77
fi

tag=$$
ns_l="mndq$tag-l" ns_1="mndq$tag-a1" ns_2="mndq$tag-a2"
work=$(mktemp -d)
run="netns-$tag"
pids=()
fail_details() { tail -3 "$work"/*.log 2>/dev/null; }
cleanup() {
  # The processes first, and gone, then their namespaces. (Every pid is killed: each is the
  # `ip netns exec` this test started, exec'd into one of its mndq_ binaries.)
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null; done
  wait_gone 5 "${pids[@]}"
  for ns in "$ns_l" "$ns_1" "$ns_2"; do ip netns del "$ns" 2>/dev/null; done
  rm -rf "$work"
}
on_exit cleanup

# 10.77.0.1 learner (bridge), 10.77.0.2 and .3 actors.
ip netns add "$ns_l" && ip netns add "$ns_1" && ip netns add "$ns_2" || fail "ip netns add"
ip -n "$ns_l" link set lo up
ip -n "$ns_l" link add br0 type bridge
ip -n "$ns_l" addr add 10.77.0.1/24 dev br0
ip -n "$ns_l" link set br0 up
n=2
for ns in "$ns_1" "$ns_2"; do
  ip link add "v$tag-$n" type veth peer name "b$tag-$n" || fail "veth"
  ip link set "v$tag-$n" netns "$ns"
  ip link set "b$tag-$n" netns "$ns_l"
  ip -n "$ns_l" link set "b$tag-$n" master br0 up
  ip -n "$ns" link set lo up
  ip -n "$ns" addr add "10.77.0.$n/24" dev "v$tag-$n"
  ip -n "$ns" link set "v$tag-$n" up
  n=$((n + 1))
done

config() {  # own address → a Cyclone config naming all three peers
  sed -e "s/@LOCAL_ADDRESS@/$1/" -e "s/@LEARNER_HOST@/10.77.0.1/" \
      -e "s/@ACTOR_HOST_1@/10.77.0.2/" -e "s/@ACTOR_HOST_2@/10.77.0.3/" \
      deploy/cyclonedds-hosts.xml.template > "$work/$1.xml"
  echo "file://$work/$1.xml"
}
in_ns() {  # ns address command... (exec: started with &, $! is then the command's own pid)
  local ns=$1 addr=$2; shift 2
  local uri
  uri=$(config "$addr")
  exec ip netns exec "$ns" env CYCLONEDDS_URI="$uri" "$@"
}
stat() {
  (in_ns "$ns_l" 10.77.0.1 build/bin/mndq_monitor --run_id="$run" --json --once --timeout_s=10) |
    grep -o "\"$1\": [0-9.]*" | head -1 | awk '{print $2}'
}

in_ns "$ns_l" 10.77.0.1 build/bin/mndq_learner --run_id="$run" --out="$work/run" \
  --map=deploy/maps/scene2_10x10.txt --max_episodes=1000000000 --max_seconds=90 \
  --stats_interval_ms=250 > "$work/learner.log" 2>&1 &
pids+=($!)
in_ns "$ns_1" 10.77.0.2 build/bin/mndq_actor --run_id="$run" --actor_id=1 --wait_s=20 \
  > "$work/actor1.log" 2>&1 &
pids+=($!)
in_ns "$ns_2" 10.77.0.3 build/bin/mndq_actor --run_id="$run" --actor_id=2 --wait_s=20 \
  > "$work/actor2.log" 2>&1 &
pids+=($!)
wait_for actors_alive == 2 20 0.5 > /dev/null
echo "learner and 2 actors in 3 namespaces: both actors alive"

ip -n "$ns_1" link set "v$tag-2" down
wait_for actors_alive == 1 15 0.5 > /dev/null
t1=$(stat transitions_total); sleep 1; t2=$(stat transitions_total)
awk "BEGIN{exit !($t2 > $t1)}" || fail "the learner stopped learning without actor 1"
kill -0 "${pids[0]}" || fail "the learner died"
echo "actor 1's link down: 1 actor alive, the learner goes on ($t1 -> $t2)"

ip -n "$ns_1" link set "v$tag-2" up
wait_for actors_alive == 2 30 0.5 > /dev/null
echo "actor 1's link up: it came back"
for pid in "${pids[@]}"; do kill -TERM "$pid"; done
for pid in "${pids[@]}"; do
  wait_gone 10 "$pid" || fail "pid $pid did not stop on SIGTERM within 10 s"
done
echo "PASS"
