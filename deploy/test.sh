#!/usr/bin/env bash
# Installs what is missing, builds (Release, into build/) and runs the whole test suite.
#   deploy/test.sh [--jobs N]      (ctest arguments can follow after --)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=2
ctest_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) jobs=${2:?--jobs needs a value}; shift ;;
    -h|--help) sed -n '2,3p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; ctest_args=("$@"); break ;;
    *) echo "test.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
"$here/deploy/setup.sh" --jobs "$jobs"
ctest --test-dir "$here/build" --output-on-failure -j "$jobs" "${ctest_args[@]}"
