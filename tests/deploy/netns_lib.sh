# Hosts as network namespaces (tests/deploy/netns_test.sh, standby_netns_test.sh), sourced after
# tests/deploy/lib.sh, never run:
#
#   netns_require              skips the test (exit 77, saying why) without root or `ip netns`
#   netns_hosts TAG SUBNET N   N namespaces "mndqTAG-1".."mndqTAG-N" with addresses SUBNET.1..N
#                              (SUBNET: three octets, as 10.77.0), each joined by a veth pair to
#                              a bridge in a namespace of its own ("mndqTAG-sw"); each host's
#                              Cyclone config names every host as a peer (no multicast). Removed
#                              at exit (on_exit), after the test's own cleanup.
#   netns_ns I                 host I's namespace
#   netns_port I up|down       host I's port on the bridge: down cuts it off from every host
#   netns_block I J            no traffic between hosts I and J (both ways); netns_unblock I J
#   in_ns I COMMAND...         exec COMMAND in host I with its Cyclone config (started with &,
#                              $! is then the command's own pid)
# Traffic stays inside the namespaces.

netns_require() {
  if [[ $(id -u) -ne 0 ]]; then echo "SKIP: needs root to create network namespaces"; exit 77; fi
  if ! command -v ip > /dev/null || ! ip netns list > /dev/null 2>&1; then
    echo "SKIP: needs 'ip netns' (Debian package iproute2)"; exit 77
  fi
}

netns_tag="" netns_subnet="" netns_count=0 netns_dir=""
netns_ns() { echo "mndq$netns_tag-$1"; }
netns_cleanup() {
  local i
  ip netns del "mndq$netns_tag-sw" 2> /dev/null
  for ((i = 1; i <= netns_count; i++)); do ip netns del "$(netns_ns "$i")" 2> /dev/null; done
  rm -rf "$netns_dir"
}

netns_hosts() {
  netns_tag=$1 netns_subnet=$2 netns_count=$3
  netns_dir=$(mktemp -d)
  # Registered first: runs after the test's own cleanup (which stops the processes first).
  mndq_on_exit=("netns_cleanup" "${mndq_on_exit[@]}")
  local sw="mndq$netns_tag-sw" i ns peers=""
  ip netns add "$sw" || fail "ip netns add $sw"
  ip -n "$sw" link add br0 type bridge && ip -n "$sw" link set br0 up || fail "bridge"
  for ((i = 1; i <= netns_count; i++)); do
    ns=$(netns_ns "$i")
    ip netns add "$ns" || fail "ip netns add $ns"
    ip link add "v$netns_tag-$i" type veth peer name "b$netns_tag-$i" || fail "veth"
    ip link set "v$netns_tag-$i" netns "$ns"
    ip link set "b$netns_tag-$i" netns "$sw"
    ip -n "$sw" link set "b$netns_tag-$i" master br0 up
    ip -n "$ns" link set lo up
    ip -n "$ns" addr add "$netns_subnet.$i/24" dev "v$netns_tag-$i"
    ip -n "$ns" link set "v$netns_tag-$i" up
    peers+="<Peer address=\"$netns_subnet.$i\"/>"
  done
  for ((i = 1; i <= netns_count; i++)); do
    # The template's peers replaced by these hosts'.
    sed -e "s/@LOCAL_ADDRESS@/$netns_subnet.$i/" -e '/<Peer address="@/d' \
        -e "s|<Peers>|<Peers>$peers|" deploy/cyclonedds-hosts.xml.template > "$netns_dir/$i.xml"
  done
}

netns_port() { ip -n "mndq$netns_tag-sw" link set "b$netns_tag-$1" "$2"; }
netns_block() {
  ip -n "$(netns_ns "$1")" route add blackhole "$netns_subnet.$2/32" &&
    ip -n "$(netns_ns "$2")" route add blackhole "$netns_subnet.$1/32"
}
netns_unblock() {
  ip -n "$(netns_ns "$1")" route del blackhole "$netns_subnet.$2/32"
  ip -n "$(netns_ns "$2")" route del blackhole "$netns_subnet.$1/32"
}

in_ns() {
  local i=$1
  shift
  exec ip netns exec "$(netns_ns "$i")" env CYCLONEDDS_URI="file://$netns_dir/$i.xml" "$@"
}
