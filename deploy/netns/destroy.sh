#!/usr/bin/env bash
# Removes a test cluster (every namespace <prefix>-br, <prefix>-hK). Idempotent: nothing to
# remove is not an error. Stop the processes running in it first (they keep a host's namespace
# alive, cut off from the bridge, until they exit).
#   deploy/netns/destroy.sh [--prefix P]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
prefix=imp
case "${1:-}" in
  --prefix) prefix=${2:?}; shift 2 ;;
  -h|--help) sed -n '2,5p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
  "") ;;
  *) echo "destroy.sh: unknown option '$1'" >&2; exit 2 ;;
esac
netns_destroy "$prefix"
