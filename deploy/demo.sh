#!/usr/bin/env bash
# Installs what is missing, builds Adit (Release) into build/ and runs the main job:
# adit-dispatch (standing in for the server) and one adit-agent process over Fast DDS on
# loopback (localhost-only profile, a fresh domain id) on the `receding` scenario, first in
# adaptive and then in baseline mode, ending with a side-by-side table. Per-tick measures
# are written as CSV to build/demo/ (adaptive.csv, baseline.csv), summaries as JSON.
# Usage: deploy/demo.sh [speed factor of the simulated clock, default 10]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
speed="${1:-10}"

bash deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target adit-agent adit-dispatch adit-scenario

out="$root/build/demo"
rm -rf "$out"
mkdir -p "$out"
build/agent/sim/adit-scenario generate receding "$out/receding" >/dev/null

# A domain id of our own (0..232; PLATFORM.md traps 2-3), and never the discovery server.
domain=$(( 100 + $$ % 120 ))
unset ROS_DISCOVERY_SERVER
shm_before="$(ls /dev/shm 2>/dev/null | sort || true)"
agent_pid=""
cleanup() {
  if [ -n "$agent_pid" ] && kill -0 "$agent_pid" 2>/dev/null; then
    kill -TERM "$agent_pid" 2>/dev/null || true
    wait "$agent_pid" 2>/dev/null || true
  fi
  agent_pid=""
  # Remove only the shared-memory files that appeared during this run (Fast DDS SHM).
  comm -13 <(printf '%s\n' "$shm_before") <(ls /dev/shm 2>/dev/null | sort) |
    grep '^fastrtps_' | while read -r f; do rm -f "/dev/shm/$f"; done || true
}
trap cleanup EXIT

status=0
for mode in adaptive baseline; do
  echo "== receding, $mode mode (domain $domain, ${speed}x real time)"
  build/agent/adit-agent --scenario "$out/receding" --domain "$domain" --mode "$mode" \
    --speed "$speed" >"$out/agent-$mode.log" 2>&1 &
  agent_pid=$!
  rc=0
  build/server/adit-dispatch run --scenario "$out/receding" --domain "$domain" \
    --out "$out" --label "$mode" --timeout 120 >"$out/dispatch-$mode.log" 2>&1 || rc=$?
  grep -v -e '^Reading binary octree' -e '^ done' "$out/dispatch-$mode.log" || true
  if [ "$rc" -ne 0 ]; then
    echo "demo: adit-dispatch ($mode) exited with status $rc; agent log: $out/agent-$mode.log" >&2
    status=1
  fi
  cleanup
done

echo
echo "== receding surface: adaptive vs baseline (per-tick CSV in $out)"
build/server/adit-dispatch compare "$out/adaptive.json" "$out/baseline.json"
exit "$status"
