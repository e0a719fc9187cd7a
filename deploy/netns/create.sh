#!/usr/bin/env bash
# Creates a test cluster of N network namespaces, <prefix>-h1..hN (10.77.0.1..N/24), on a
# bridge that lives in its own namespace <prefix>-br; no default route, no link to the host's
# interfaces (lib.sh has the layout). Root only.
#   deploy/netns/create.sh N [--prefix P]        (default prefix: imp)
# Then: deploy/netns/run.sh 2 CMD..., deploy/netns/link.sh 2 cut, deploy/netns/destroy.sh
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
prefix=imp n=""
while [ $# -gt 0 ]; do
  case "$1" in
    --prefix) prefix=${2:?}; shift ;;
    -h|--help) sed -n '2,7p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "create.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) n=$1 ;;
  esac
  shift
done
[ -n "$n" ] || { echo "create.sh: how many hosts? (see --help)" >&2; exit 2; }
netns_check || exit 1
# A half-made cluster is removed again.
trap 'rc=$?; [ $rc = 0 ] || netns_destroy "$prefix"; exit $rc' EXIT
netns_create "$prefix" "$n"
for ns in $(netns_hosts "$prefix"); do
  echo "$ns $(ip -n "$ns" -4 -o addr show dev imp0 | awk '{print $4}')"
done
