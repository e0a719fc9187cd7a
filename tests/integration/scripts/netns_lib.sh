# shellcheck shell=bash disable=SC2034
# netns_lib.sh: sourced by the netns_*.sh tests (not a test itself). A cluster of network
# namespaces of their own (deploy/netns/lib.sh: <prefix>-h1..h3 on a private bridge in
# 10.77.0.0/24, no link to the host's interfaces), the services inside them with UDP only
# (IMP_DDS_INTERFACE=10.77.0.0/24: the DDS layer turns shared memory off), and common.sh's
# temp dir, process cleanup, embedded run and best.json comparison. The EXIT trap removes the
# namespaces, then stops the processes (also on failure or when ctest kills the script).
# Skips (exit 77, "SKIP: <reason>") when not root or when namespaces cannot be made.
# Set TEST_NAME, DOMAIN and NETNS_HOSTS before sourcing.

NETNS_SCRIPT_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck disable=SC1091
source "$NETNS_SCRIPT_DIR/../../../deploy/netns/lib.sh"
if ! NETNS_WHY=$(netns_check 2>&1); then
  echo "[$TEST_NAME] SKIP: $NETNS_WHY"
  exit 77
fi
# shellcheck disable=SC1091
source "$NETNS_SCRIPT_DIR/common.sh"
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
NETNS_PREFIX="imp$$t"
# NETNS_ON_EXIT: a command the script sets to stop what common.sh does not know (up.sh's).
NETNS_ON_EXIT=true
trap 'rc=$?; set +e; eval "$NETNS_ON_EXIT"; netns_destroy "$NETNS_PREFIX"; (exit $rc); cleanup' EXIT
netns_create "$NETNS_PREFIX" "${NETNS_HOSTS:-3}" || fail "cannot create the namespaces"
export IMP_DDS_INTERFACE=$NETNS_SUBNET.0/24
# NETNS_DISCOVERY=peers: unicast discovery to every host's address (IMP_DDS_PEERS, no
# multicast) instead of multicast on the bridge.
if [ "${NETNS_DISCOVERY:-multicast}" = peers ]; then
  IMP_DDS_PEERS=$(seq -s, -f "$NETNS_SUBNET.%g" 1 "${NETNS_HOSTS:-3}")
  export IMP_DDS_PEERS
fi

# in_host K NAME LIMIT CMD...: start_bg inside host K (ip netns exec keeps the pid).
in_host() {
  local k=$1 name=$2 limit=$3
  shift 3
  start_bg "$name" "$limit" ip netns exec "$(netns_name "$NETNS_PREFIX" "$k")" "$@"
}
host_generator() { # K NAME
  in_host "$1" "$2" "$SERVICE_LIMIT" "$GEN_BIN" --id "$2" --domain "$DOMAIN" --log-level info
}
host_logger() { # K NAME DIR
  in_host "$1" "$2" "$SERVICE_LIMIT" "$LOGGER_BIN" --id "$2" --domain "$DOMAIN" --dir "$3" --log-level info
}
host_worker() { # K NAME SLOTS
  in_host "$1" "$2" "$SERVICE_LIMIT" "$PHYS_BIN" --id "$2" --domain "$DOMAIN" --slots "$3" --log-level info
}
host_learner() { # K NAME OUTDIR ARGS...
  local k=$1 name=$2 out=$3
  shift 3
  mkdir -p "$out"
  in_host "$k" "$name" "$LEARNER_LIMIT" "$LEARNER_BIN" "$EXPERIMENT" --id "$name" --domain "$DOMAIN" \
    --out "$out" --log-level info "$@"
}

# expect_learner_matches_embedded T0 WHAT: the learner started as "learner" with its runs under
# $TMP/dist exits 0, and its run completed $BUDGET evaluations with the embedded run's ($EMB)
# best, bit for bit. Sets DIST (the run directory) and T_DIST (seconds since T0).
expect_learner_matches_embedded() {
  check "learner exits 0"
  wait_exit learner
  T_DIST=$(elapsed "$1")
  DIST=$(run_dir "$TMP/dist")
  [ -n "$DIST" ] || fail "learner created no run directory"
  expect_completed "$DIST" "$BUDGET" "$2"
  expect_same_best "$DIST" "$EMB" "$2"
}

# expect_network NAME ADDRESS: the service's log says it used the interface ADDRESS (UDP only).
expect_network() {
  grep -q "interface $2" "$TMP/$1.log" || fail "$1 did not run on interface $2: $(grep -m1 'started on domain' "$TMP/$1.log")"
}

