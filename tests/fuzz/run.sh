#!/bin/bash
# Builds the libFuzzer targets with clang into build-fuzz/ (a CMake project of its own, the
# main build being gcc) and runs each for a bounded time on a copy of the seed corpus.
#   tests/fuzz/run.sh [SECONDS_PER_TARGET]   default 10 (CI); the long run: 600
# Exit 0: no finding. 1: a target found a crash (its reproducer is in build-fuzz/findings/).
# 77: clang or libFuzzer is missing (ctest reports the test as skipped, with the reason).
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
seconds=${1:-10}
build=${IMP_FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${IMP_FUZZ_JOBS:-1}

if ! command -v clang++ >/dev/null 2>&1; then
  echo "SKIP: clang++ not found (deploy/setup.sh installs clang and libclang-rt-14-dev)"
  exit 77
fi
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' \
  > "$probe/p.cpp"
if ! clang++ -fsanitize=fuzzer "$probe/p.cpp" -o "$probe/p" 2>"$probe/err"; then
  echo "SKIP: clang++ cannot link -fsanitize=fuzzer (libclang-rt-14-dev missing?): $(head -c 300 "$probe/err")"
  exit 77
fi

echo "== building the fuzz targets in $build"
mkdir -p "$build"
cmake -S "$here" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
# IMP_FUZZ_TARGETS limits the run to some targets (ctest's bounded run skips the JSON readers,
# whose sanitized build of the physics and learner libraries takes most of the time; the gcc
# unit test json_mutation_test covers those readers in CI).
targets=${IMP_FUZZ_TARGETS:-fuzz_json_readers fuzz_idl_readers fuzz_dynamixel_parser}
target_args=()
for t in $targets; do target_args+=(--target "$t"); done
cmake --build "$build" -j"$jobs" "${target_args[@]}" >"$build/build.log" 2>&1 ||
  { tail -50 "$build/build.log"; exit 1; }

status=0
mkdir -p "$build/findings"
for target in $targets; do
  [ -x "$build/$target" ] || { echo "== $target: not built (see $build/configure.log)"; continue; }
  corpus_name=${target#fuzz_}; corpus_name=${corpus_name%_readers}; corpus_name=${corpus_name%_parser}
  work="$build/corpus/$target"
  mkdir -p "$work"
  cp -n "$here/corpus/$corpus_name"/* "$work"/ 2>/dev/null || true
  echo "== $target: $seconds s"
  # -rss_limit_mb and -timeout turn a runaway allocation or a hang into a finding.
  if ! (cd "$build/findings" && ASAN_OPTIONS=detect_leaks=1 "$build/$target" "$work" \
        -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
        -print_final_stats=1 >"$build/$target.log" 2>&1); then
    echo "== $target: FINDING (log: $build/$target.log)"
    tail -40 "$build/$target.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/$target.log" | sed "s/^/   /"
  fi
done
exit $status
