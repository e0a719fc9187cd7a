# shellcheck shell=bash
# deploy/netns/lib.sh: a test cluster of network namespaces, sourced by the scripts next to it
# and by tests/integration/scripts/netns_*.sh. Needs root and iproute2; touches no interface
# of the host (../shared/docs/NETWORK-RULES.md):
#   <prefix>-br          a namespace holding only the bridge br0
#   <prefix>-h1..hN      one namespace per "host": lo and imp0 (a veth whose other end, hK, is
#                        a port of br0), address 10.77.0.K/24, a route for multicast on imp0,
#                        no default route; nothing links to the host's own namespace
# Inside, use UDP only (IMP_DDS_INTERFACE=10.77.0.0/24: the DDS layer then turns shared memory
# off, since namespaces share /dev/shm). Link faults act on hK, the host's port of the bridge:
# a cut or random loss alone is a classic BPF filter of tc (both directions) that drops packets.
# Delay (with or without loss) uses the kernel's netem qdisc when it is there
# (netns_have_netem); without netem, imp-link-emulator (tools/netns/, user space) is inserted
# into the link instead: in <prefix>-br, hK leaves br0 and a veth pair dK <-> eK is made, dK in
# br0; the emulator forwards frames hK <-> eK with the delay and loss each way, its pid and log in
# $NETNS_STATE_DIR/<prefix>-hK.{pid,log} (default /run/imp-netns). restore, cut, another impair
# and netns_destroy stop it and put hK back into br0. The binary: $IMP_LINK_EMULATOR, else
# $IMP_BIN/tools/netns/imp-link-emulator, else <repo>/build/tools/netns/imp-link-emulator.

NETNS_SUBNET=10.77.0
NETNS_LIB_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
NETNS_STATE_DIR=${IMP_NETNS_STATE_DIR:-/run/imp-netns}

netns_check() {  # fails (status 1, a reason on stderr) when namespaces cannot be made here
  if [ "$(id -u)" != 0 ]; then echo "network namespaces need root" >&2; return 1; fi
  command -v ip >/dev/null || { echo "iproute2 (ip) is not installed" >&2; return 1; }
  ip netns list >/dev/null 2>&1 || { echo "ip netns is not available" >&2; return 1; }
  command -v tc >/dev/null || { echo "tc (iproute2) is not installed" >&2; return 1; }
  local probe="impprobe$$"
  if ! ip netns add "$probe" 2>/dev/null; then echo "cannot create a network namespace" >&2; return 1; fi
  local ok=1
  ip -n "$probe" link add br0 type bridge 2>/dev/null || ok=0
  ip -n "$probe" link add pa type veth peer name pb 2>/dev/null || ok=0
  ip netns del "$probe"
  [ "$ok" = 1 ] || { echo "the kernel cannot make bridges or veth pairs" >&2; return 1; }
}

netns_name() { echo "$1-h$2"; }  # PREFIX K

# netns_create PREFIX N: the bridge namespace and hosts 1..N (N <= 200). Fails if PREFIX-br exists.
netns_create() {
  local p=$1 n=$2 k ns
  [[ "$n" =~ ^[0-9]+$ ]] && [ "$n" -ge 1 ] && [ "$n" -le 200 ] || { echo "netns: N must be 1..200, got '$n'" >&2; return 2; }
  if ip netns list | awk '{print $1}' | grep -qx "$p-br"; then
    echo "netns: cluster '$p' exists already (deploy/netns/down.sh --prefix $p removes it)" >&2; return 1
  fi
  ip netns add "$p-br"
  ip -n "$p-br" link set lo up
  ip -n "$p-br" link add br0 type bridge
  # No IGMP snooping: multicast discovery floods to every port, as on a plain switch.
  ip -n "$p-br" link set br0 type bridge mcast_snooping 0 2>/dev/null || true
  ip -n "$p-br" link set br0 up
  for k in $(seq 1 "$n"); do
    ns=$(netns_name "$p" "$k")
    ip netns add "$ns"
    ip -n "$ns" link set lo up
    ip -n "$p-br" link add "h$k" type veth peer name imp0 netns "$ns"
    ip -n "$p-br" link set "h$k" master br0 up
    ip -n "$ns" addr add "$NETNS_SUBNET.$k/24" dev imp0
    ip -n "$ns" link set imp0 up
    ip -n "$ns" route add 224.0.0.0/4 dev imp0
  done
}

# netns_destroy PREFIX: deletes every namespace of the cluster. Idempotent; processes still in
# a host keep its namespace alive (unnamed) until they exit, but the bridge goes at once.
netns_destroy() {
  local p=$1 ns f k
  # The link emulators first (they live in $p-br), with their pid and log files.
  for f in "$NETNS_STATE_DIR/$p"-h*.pid "$NETNS_STATE_DIR/$p"-h*.log; do
    [ -f "$f" ] || continue
    k=${f#"$NETNS_STATE_DIR/$p"-h}
    k=${k%.*}
    [[ "$k" =~ ^[0-9]+$ ]] || continue
    _netns_emulator_stop "$p" "$k"
    rm -f "$NETNS_STATE_DIR/$p-h$k.log"
  done
  for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E "^$p-(br|h[0-9]+)\$"); do
    ip netns del "$ns" 2>/dev/null || true
  done
}

netns_hosts() { ip netns list 2>/dev/null | awk '{print $1}' | grep -E "^$1-h[0-9]+\$" | sort -V; }

# netns_exec PREFIX K CMD...: runs CMD in host K (exec: the pid stays CMD's).
netns_exec() { local p=$1 k=$2; shift 2; exec ip netns exec "$(netns_name "$p" "$k")" "$@"; }

netns_have_netem() {  # PREFIX K: can host K's port take a netem qdisc?
  local dev="h$2" ok=1
  ip netns exec "$1-br" tc qdisc add dev "$dev" root netem delay 1ms 2>/dev/null || ok=0
  ip netns exec "$1-br" tc qdisc del dev "$dev" root 2>/dev/null || true
  [ "$ok" = 1 ]
}

# A classic BPF program for tc's bpf classifier in direct-action mode: drop (TC_ACT_SHOT) when
# a random u32 (ld rand) is below the threshold, else go on (TC_ACT_UNSPEC). 0..100 percent.
_netns_drop_program() {
  local pct=$1 threshold
  threshold=$(awk -v p="$pct" 'BEGIN { t = p / 100 * 4294967296; if (t > 4294967295) t = 4294967295; printf "%.0f", t }')
  if [ "$pct" = 100 ]; then
    echo "1,6 0 0 2"
  else
    echo "4,32 0 0 4294963256,53 1 0 $threshold,6 0 0 2,6 0 0 4294967295"
  fi
}

# --- the user-space link emulator (kernels without netem) ---------------------------------------

_netns_emulator_state() { echo "$NETNS_STATE_DIR/$1-h$2"; }  # PREFIX K: path without .pid/.log

_netns_is_emulator() {  # PID: a live imp-link-emulator (a zombie's cmdline is empty)
  # stderr goes first: an emulator that exits between the test and the read made the shell
  # print "/proc/PID/cmdline: No such file or directory" for the failed input redirection.
  [ -n "$1" ] && [ -r "/proc/$1/cmdline" ] && tr '\0' ' ' 2>/dev/null <"/proc/$1/cmdline" | grep -q imp-link-emulator
}

# _netns_emulator_bin: the emulator's path, or status 3 naming every place looked at.
_netns_emulator_bin() {
  if [ -n "${IMP_LINK_EMULATOR:-}" ]; then
    [ -f "$IMP_LINK_EMULATOR" ] && [ -x "$IMP_LINK_EMULATOR" ] && { echo "$IMP_LINK_EMULATOR"; return 0; }
    echo "netns: the kernel has no netem qdisc and IMP_LINK_EMULATOR='$IMP_LINK_EMULATOR' is not an executable file (imp-link-emulator, the user-space delay)" >&2
    return 3
  fi
  local c tried=() repo
  repo=$(cd "$NETNS_LIB_DIR/../.." && pwd)
  for c in ${IMP_BIN:+"$IMP_BIN/tools/netns/imp-link-emulator"} "$repo/build/tools/netns/imp-link-emulator"; do
    [ -f "$c" ] && [ -x "$c" ] && { echo "$c"; return 0; }
    tried+=("$c")
  done
  echo "netns: the kernel has no netem qdisc, and imp-link-emulator (the user-space delay) is missing: looked for \$IMP_LINK_EMULATOR (unset)$(printf ', %s' "${tried[@]}") (build it: make imp-link-emulator in the build directory)" >&2
  return 3
}

_netns_emulator_stop() {  # PREFIX K: stops host K's emulator (TERM, KILL after 3 s), if any
  local state pid
  state=$(_netns_emulator_state "$1" "$2")
  [ -f "$state.pid" ] || return 0
  pid=$(cat "$state.pid" 2>/dev/null || true)
  if _netns_is_emulator "$pid"; then
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 1 30); do _netns_is_emulator "$pid" || break; sleep 0.1; done
    if _netns_is_emulator "$pid"; then kill -KILL "$pid" 2>/dev/null || true; fi
  fi
  rm -f "$state.pid"
}

# _netns_emulator_off PREFIX K: no emulator on host K's link: stopped, dK/eK deleted, hK in br0.
_netns_emulator_off() {
  local br="$1-br" k=$2
  _netns_emulator_stop "$1" "$k"
  if ip -n "$br" link show "d$k" >/dev/null 2>&1; then ip -n "$br" link del "d$k" 2>/dev/null || true; fi
  if ip -n "$br" link show "h$k" >/dev/null 2>&1 && ! ip -n "$br" link show "h$k" | grep -q ' master br0 '; then
    ip -n "$br" link set "h$k" master br0 up
  fi
}

# _netns_emulator_on PREFIX K DELAY_MS LOSS_PCT: imp-link-emulator between hK and eK (dK in br0).
_netns_emulator_on() {
  local p=$1 k=$2 delay=$3 loss=$4 br="$1-br" bin state pid dev
  bin=$(_netns_emulator_bin) || return 3
  mkdir -p "$NETNS_STATE_DIR" || { echo "netns: cannot create $NETNS_STATE_DIR (IMP_NETNS_STATE_DIR)" >&2; return 1; }
  state=$(_netns_emulator_state "$p" "$k")
  ip -n "$br" link add "d$k" type veth peer name "e$k"
  for dev in "d$k" "e$k"; do  # no IPv6 chatter of their own on the link
    ip netns exec "$br" sysctl -qw "net.ipv6.conf.$dev.disable_ipv6=1" >/dev/null 2>&1 || true
  done
  ip -n "$br" link set "h$k" nomaster
  ip -n "$br" link set "d$k" master br0 up
  ip -n "$br" link set "e$k" up
  ip -n "$br" link set "h$k" up
  # In the background, bounded by its own --max-seconds (default 3600). ip netns exec keeps the pid.
  ip netns exec "$br" "$bin" --a "h$k" --b "e$k" --delay-ms "$delay" --loss "$loss" --seed "$k" \
    </dev/null >"$state.log" 2>&1 &
  pid=$!
  echo "$pid" >"$state.pid"
  for _ in $(seq 1 50); do  # ready once its sockets are bound (it says "forwarding"), at most 5 s
    grep -q 'forwarding' "$state.log" 2>/dev/null && return 0
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "netns: imp-link-emulator on host $k's link did not start: $(tr '\n' ' ' <"$state.log")" >&2
  _netns_emulator_off "$p" "$k"
  return 1
}

# netns_link_counters PREFIX K: the emulator's counters line now (SIGUSR1), empty without one.
netns_link_counters() {
  local state pid before
  state=$(_netns_emulator_state "$1" "$2")
  pid=$(cat "$state.pid" 2>/dev/null || true)
  _netns_is_emulator "$pid" || return 0
  before=$(grep -c 'forwarded=' "$state.log" 2>/dev/null || true)
  kill -USR1 "$pid" 2>/dev/null || return 0
  for _ in $(seq 1 20); do
    [ "$(grep -c 'forwarded=' "$state.log" 2>/dev/null || true)" -gt "${before:-0}" ] && break
    sleep 0.1
  done
  grep 'forwarded=' "$state.log" | tail -n1 | sed 's/^imp-link-emulator: //'
}

_netns_filters_off() {  # PREFIX K
  local br="$1-br" dev="h$2"
  _netns_emulator_off "$1" "$2"
  ip netns exec "$br" tc qdisc del dev "$dev" clsact 2>/dev/null || true
  ip netns exec "$br" tc qdisc del dev "$dev" root 2>/dev/null || true
  ip netns exec "$(netns_name "$1" "$2")" tc qdisc del dev imp0 root 2>/dev/null || true
}

# netns_link PREFIX K ACTION [ARGS]: host K's link to the bridge.
#   cut                      drop every packet, both ways (the interfaces stay up)
#   restore | clear          remove every fault
#   impair [--loss PCT] [--delay MS] [--rate RATE]
#                            loss each way (tc bpf); with --delay: delay and loss each way by
#                            netem, or without netem by imp-link-emulator (exit 3 if it is not
#                            found); a rate limit (tbf, e.g. 10mbit) on the way to the host
netns_link() {
  local p=$1 k=$2 action=$3 br="$1-br" dev="h$2"
  shift 3
  ip netns exec "$br" ip link show "$dev" >/dev/null 2>&1 || { echo "netns: no host $k in cluster '$p'" >&2; return 2; }
  case "$action" in
    cut)
      _netns_filters_off "$p" "$k"
      ip netns exec "$br" tc qdisc add dev "$dev" clsact
      for dir in ingress egress; do
        ip netns exec "$br" tc filter add dev "$dev" "$dir" bpf da bytecode "$(_netns_drop_program 100)"
      done ;;
    restore|clear) _netns_filters_off "$p" "$k" ;;
    impair)
      local loss=0 delay=0 rate=""
      while [ $# -gt 0 ]; do
        case "$1" in
          --loss) loss=${2:?}; shift ;;
          --delay) delay=${2:?}; shift ;;
          --rate) rate=${2:?}; shift ;;
          *) echo "netns: impair: unknown option '$1'" >&2; return 2 ;;
        esac
        shift
      done
      awk -v l="$loss" 'BEGIN { exit !(l ~ /^[0-9]+(\.[0-9]+)?$/ && l >= 0 && l <= 100) }' || { echo "netns: --loss must be 0..100, got '$loss'" >&2; return 2; }
      [[ "$delay" =~ ^[0-9]+$ ]] || { echo "netns: --delay must be whole milliseconds, got '$delay'" >&2; return 2; }
      _netns_filters_off "$p" "$k"
      if [ "$delay" != 0 ] && ! netns_have_netem "$p" "$k"; then
        # No netem: the user-space emulator takes the delay and the loss, each way.
        _netns_emulator_on "$p" "$k" "$delay" "$loss" || return $?
        if [ -n "$rate" ]; then
          ip netns exec "$br" tc qdisc add dev "$dev" root tbf rate "$rate" burst 32kbit latency 400ms
        fi
        return 0
      fi
      if [ "$delay" != 0 ]; then
        # netem on both ends' egress: the delay and loss apply each way.
        ip netns exec "$br" tc qdisc add dev "$dev" root netem delay "${delay}ms" loss "${loss}%"
        ip netns exec "$(netns_name "$p" "$k")" tc qdisc replace dev imp0 root netem delay "${delay}ms" loss "${loss}%"
        return 0
      fi
      if [ -n "$rate" ]; then
        ip netns exec "$br" tc qdisc add dev "$dev" root tbf rate "$rate" burst 32kbit latency 400ms
      fi
      if [ "$loss" != 0 ]; then
        ip netns exec "$br" tc qdisc add dev "$dev" clsact
        for dir in ingress egress; do
          ip netns exec "$br" tc filter add dev "$dev" "$dir" bpf da bytecode "$(_netns_drop_program "$loss")"
        done
      fi ;;
    *) echo "netns: unknown link action '$action' (cut, restore, impair)" >&2; return 2 ;;
  esac
}

# netns_link_drops PREFIX K: packets the link's filters, or its emulator (loss, queue limit and
# full receive buffers, both ways), dropped so far (0 without either).
netns_link_drops() {
  local line
  line=$(netns_link_counters "$1" "$2")
  if [ -n "$line" ]; then
    grep -o 'dropped-[a-z]*=[0-9]*' <<<"$line" | awk -F= '{ s += $2 } END { print s + 0 }'
    return 0
  fi
  ip netns exec "$1-br" tc -s qdisc show dev "h$2" 2>/dev/null |
    awk '/qdisc clsact/ { c = 1; next } c && /dropped/ { gsub(/[(),]/, " "); for (i = 1; i <= NF; i++) if ($i == "dropped") { print $(i + 1); exit } }' |
    grep . || echo 0
}
