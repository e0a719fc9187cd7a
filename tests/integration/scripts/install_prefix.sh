#!/usr/bin/env bash
# `cmake --install <build> --prefix <tmp>` installs every executable, the profiles, scenes,
# trajectories, experiments and the systemd units; the installed `imp --help` works, the
# installed `imp episode` runs on an installed scene and trajectory, the installed experiment
# finds its scene (imp learn, tiny budget), the units start the installed programs, and
# `systemd-analyze verify` accepts them (when systemd-analyze is there).
set -euo pipefail
TEST_NAME=install_prefix
IMP_BIN=${IMP_BIN:-$(cd "$(dirname "$0")/../../.." && pwd)/build}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/imp-install.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
say() { echo "[$TEST_NAME] $*"; }
fail() { echo "[$TEST_NAME] FAIL: $*" >&2; exit 1; }
P=$TMP/prefix

say "CHECK: cmake --install $IMP_BIN --prefix $P"
cmake --install "$IMP_BIN" --prefix "$P" >"$TMP/install.log" 2>&1 || { tail -20 "$TMP/install.log" >&2; fail "cmake --install failed"; }
for exe in imp imp-physics imp-generator imp-learner imp-logger imp-discovery-server; do
  [ -x "$P/bin/$exe" ] || fail "bin/$exe was not installed"
  "$P/bin/$exe" --help >"$TMP/help.out" 2>&1 || fail "installed $exe --help exited $?"
  grep -qi "usage\|options" "$TMP/help.out" || fail "installed $exe --help printed no usage"
done
for d in profiles scenes trajectories experiments; do
  n=$(find "$P/share/imp/$d" -type f | wc -l)
  [ "$n" -gt 0 ] || fail "share/imp/$d is empty"
  say "  share/imp/$d: $n files"
done
[ -f "$P/share/imp/profiles/lan-multicast.xml" ] || fail "the LAN profile was not installed"

say "CHECK: installed imp episode on the installed paper-config1 scene and trajectory"
"$P/bin/imp" episode --scene "$P/share/imp/scenes/paper-config1.json" \
  --trajectory "$P/share/imp/trajectories/paper-config1.json" >"$TMP/episode.json" 2>"$TMP/episode.log" ||
  { cat "$TMP/episode.log" >&2; fail "installed imp episode failed"; }
grep -q '"status": *"ok"' "$TMP/episode.json" || fail "episode status is not ok: $(head -c 300 "$TMP/episode.json")"

say "CHECK: the installed experiment finds its scene and trajectory (imp learn --budget 5)"
(cd "$TMP" && "$P/bin/imp" learn "$P/share/imp/experiments/config1-kp.json" --budget 5 --out "$TMP/runs" --quiet) \
  >"$TMP/learn.log" 2>&1 || { tail "$TMP/learn.log" >&2; fail "imp learn on the installed experiment failed"; }

say "CHECK: systemd units installed, starting the installed programs"
for u in imp-physics imp-generator imp-learner imp-logger; do
  f="$P/lib/systemd/system/$u@.service"
  [ -f "$f" ] || fail "$u@.service was not installed"
  grep -q "^ExecStart=$P/bin/$u " "$f" || fail "$u@.service does not start $P/bin/$u: $(grep ExecStart= "$f")"
  grep -q '^KillSignal=SIGTERM' "$f" || fail "$u@.service: KillSignal is not SIGTERM"
  grep -q '^Restart=on-failure' "$f" || fail "$u@.service: Restart is not on-failure"
done
if command -v systemd-analyze >/dev/null; then
  for u in imp-physics imp-generator imp-learner imp-logger; do
    # A template is verified through an instance of it.
    cp "$P/lib/systemd/system/$u@.service" "$TMP/$u@.service"
    (cd "$TMP" && systemd-analyze verify --man=no "./$u@test.service") >"$TMP/verify.log" 2>&1 || true
    # Only complaints about this unit count (the container's own units may be incomplete).
    if grep -i "$u@" "$TMP/verify.log" | grep -vi "Failed to connect\|No such file or directory.*bus" | grep -q .; then
      cat "$TMP/verify.log" >&2
      fail "systemd-analyze verify rejects $u@.service"
    fi
  done
  say "  systemd-analyze verify: 4 units accepted"
else
  say "  systemd-analyze is not installed: units not verified"
fi
say "PASS"
