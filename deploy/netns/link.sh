#!/usr/bin/env bash
# Faults on host K's link to the bridge of a test cluster (deploy/netns/create.sh):
#   deploy/netns/link.sh [--prefix P] K cut          drop everything, both ways
#   deploy/netns/link.sh [--prefix P] K restore      remove every fault
#   deploy/netns/link.sh [--prefix P] K impair [--loss PCT] [--delay MS] [--rate RATE]
# Loss and cuts are tc bpf filters (no kernel module beyond cls_bpf); --delay (with --loss) uses
# the netem qdisc (sch_netem) when the kernel has it, else imp-link-emulator, a user-space
# forwarder inserted into the link ($IMP_LINK_EMULATOR, $IMP_BIN/tools/netns/, build/tools/netns/;
# exit 3 naming them when missing); restore or cut removes it. --rate uses tbf.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
prefix=imp
case "${1:-}" in
  --prefix) prefix=${2:?}; shift 2 ;;
  -h|--help|"") sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; [ -n "${1:-}" ]; exit $? ;;
esac
[ $# -ge 2 ] || { echo "link.sh: expected K ACTION (see --help)" >&2; exit 2; }
netns_link "$prefix" "$@"
