#!/usr/bin/env bash
# Runs a command in host K of a test cluster (deploy/netns/create.sh), with the DDS layer told
# to use the cluster's interface (IMP_DDS_INTERFACE=10.77.0.0/24, so UDP only on it).
#   deploy/netns/run.sh [--prefix P] K CMD [ARGS...]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
prefix=imp
case "${1:-}" in
  --prefix) prefix=${2:?}; shift 2 ;;
  -h|--help|"") sed -n '2,4p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; [ -n "${1:-}" ]; exit $? ;;
esac
k=${1:?host number}; shift
[ $# -gt 0 ] || { echo "run.sh: no command" >&2; exit 2; }
ip netns list | awk '{print $1}' | grep -qx "$(netns_name "$prefix" "$k")" || { echo "run.sh: no host $k in cluster '$prefix'" >&2; exit 2; }
export IMP_DDS_INTERFACE=${IMP_DDS_INTERFACE:-$NETNS_SUBNET.0/24}
netns_exec "$prefix" "$k" "$@"
