#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs (only those missing) and builds into build/.
# Idempotent: a second run installs nothing and rebuilds incrementally.
#   deploy/setup.sh [--no-build] [--build-type Release|Debug] [--jobs N]
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_type=Release
jobs=$(nproc)
do_build=1

usage() {
  sed -n '2,4p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}

while [ $# -gt 0 ]; do
  case "$1" in
    --no-build) do_build=0 ;;
    --build-type) build_type=${2:?--build-type needs a value}; shift ;;
    --jobs) jobs=${2:?--jobs needs a value}; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "setup.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

# Build and runtime dependencies (DESIGN.md). libmujoco-dev is for the benchmark only;
# liburdfdom-dev reads URDF arms (imp scene-from-urdf), graphviz renders docs/images/*.dot;
# clang and libclang-rt-14-dev (libFuzzer, -fsanitize=fuzzer) build tests/fuzz.
# libzstd-dev compresses the logger's MCAP chunks. openssl makes DDS-Security keystores
# (deploy/security/make-keystore.sh). iputils-ping measures the netns links' delay
# (integration.netns_lossy_link, tests/bench/netns_link_throughput.sh).
packages=(
  build-essential cmake pkg-config
  libbullet-dev libeigen3-dev libspdlog-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libnlopt-dev gnuplot-nox tcpdump
  libmujoco-dev valgrind
  libwebsocketpp-dev libasio-dev chromium nodejs
  liburdfdom-dev graphviz
  clang libclang-rt-14-dev
  libzstd-dev
  openssl
  iputils-ping
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

# npm comes with nodesource's nodejs, in its own package with Debian's.
if ! command -v npm >/dev/null 2>&1; then missing+=(npm); fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo=sudo; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all packages present"
fi

# The viewer's page (three.js) and its tests' Node packages, pinned by the lock file
# (tests/node-viewer/package-lock.json); reinstalled only when the lock file changed.
viewer_node="$here/tests/node-viewer"
if [ -f "$viewer_node/package-lock.json" ] &&
   { [ ! -f "$viewer_node/node_modules/.package-lock.json" ] ||
     [ "$viewer_node/package-lock.json" -nt "$viewer_node/node_modules/.package-lock.json" ]; }; then
  echo "setup.sh: npm ci in tests/node-viewer"
  (cd "$viewer_node" && npm ci --no-audit --no-fund)
fi

# The third-party MCAP readers of the logger's tests (@mcap/core, @foxglove/omgidl-serialization),
# pinned by tests/node/package-lock.json; reinstalled only when the lock file changed.
mcap_node="$here/tests/node"
if [ -f "$mcap_node/package-lock.json" ] &&
   { [ ! -f "$mcap_node/node_modules/.package-lock.json" ] ||
     [ "$mcap_node/package-lock.json" -nt "$mcap_node/node_modules/.package-lock.json" ]; }; then
  echo "setup.sh: npm ci in tests/node"
  (cd "$mcap_node" && npm ci --no-audit --no-fund)
fi

if [ "$do_build" -eq 1 ]; then
  cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE="$build_type"
  cmake --build "$here/build" -j "$jobs"
fi
