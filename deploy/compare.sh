#!/usr/bin/env bash
# The paper's comparison: adit-dispatch and one adit-agent process over Fast DDS on loopback
# (localhost-only profile, a domain id of its own) on the `receding` scenario (a wall 1.3 m
# further back than in the historical map), first with the adaptive planner and then with the
# baseline that tracks the global tour, with the same seed. Writes to the output folder the
# per-tick CSV and summary JSON of each run, compare.md and compare.json (the table: time until
# the viewing-distance error stays below 0.25 m, the error after it, utility, views, path) and
# compare.svg (viewing distance vs d_view with the +-0.25 m band, Gamma_s vs Gamma_t, utility
# over the inspection), and prints the table. Exit status 0 when the acceptance holds (both
# runs completed, adaptive below 0.25 m within 5 s of inspection, baseline never).
#
# Usage: deploy/compare.sh [--speed X] [--seed N] [--out DIR] [--no-build]
#   --speed X   simulated seconds per real second (default 10; 0: as fast as the CPU allows)
#   --seed N    the agents' seed (default 1)
#   --out DIR   output folder (default build/compare; its earlier outputs are replaced)
#   --no-build  use the executables already in build/ (no bootstrap, no build)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

usage() { sed -n '12,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
speed=10
seed=1
out="$root/build/compare"
build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --speed | --seed | --out)
      if [ $# -lt 2 ]; then
        echo "compare.sh: $1 needs a value" >&2
        usage >&2
        exit 2
      fi
      case "$1" in
        --speed) speed="$2" ;;
        --seed) seed="$2" ;;
        --out) out="$2" ;;
      esac
      shift 2
      ;;
    --no-build) build=0; shift ;;
    -h | --help) usage; exit 0 ;;
    *)
      echo "compare.sh: unknown option '$1'; accepted: --speed X, --seed N, --out DIR, --no-build" >&2
      exit 2
      ;;
  esac
done
# The values themselves are checked by adit-agent (it names the flag and what is accepted).

if [ "$build" -eq 1 ]; then
  bash deploy/bootstrap.sh
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j"$(nproc)" --target adit-agent adit-dispatch adit-scenario
fi
for exe in build/agent/adit-agent build/server/adit-dispatch build/agent/sim/adit-scenario; do
  if [ ! -x "$exe" ]; then
    echo "compare.sh: $exe is not built; run without --no-build" >&2
    exit 1
  fi
done

mkdir -p "$out"
out="$(cd "$out" && pwd)"
# Only what this script writes there is removed (the folder may be any one).
rm -rf "$out/receding" "$out"/{adaptive,baseline}{.csv,.json,-observed.bt} \
  "$out"/compare.{md,json,svg} "$out"/{agent,dispatch}-{adaptive,baseline}.log
build/agent/sim/adit-scenario generate receding "$out/receding" >/dev/null

# A domain id of our own (0..232; PLATFORM.md traps 2-3), and never the discovery server.
domain=$((100 + $$ % 120))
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
trap 'exit 130' INT
trap 'exit 143' TERM

status=0
for mode in adaptive baseline; do
  echo "== receding, $mode mode (seed $seed, domain $domain, ${speed}x real time)"
  build/agent/adit-agent --scenario "$out/receding" --domain "$domain" --mode "$mode" \
    --speed "$speed" --seed "$seed" >"$out/agent-$mode.log" 2>&1 &
  agent_pid=$!
  rc=0
  build/server/adit-dispatch run --scenario "$out/receding" --domain "$domain" \
    --out "$out" --label "$mode" --timeout 300 >"$out/dispatch-$mode.log" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ]; then
    grep -v -e '^Reading binary octree' -e '^ done' "$out/dispatch-$mode.log" || true
    echo "compare.sh: adit-dispatch ($mode) exited with status $rc; agent log: $out/agent-$mode.log" >&2
    status=1
  fi
  cleanup
done

echo
echo "== receding: adaptive vs baseline (seed $seed)"
rc=0
build/server/adit-dispatch compare "$out/adaptive.json" "$out/baseline.json" \
  --accept-within 5 --markdown "$out/compare.md" --json "$out/compare.json" \
  --svg "$out/compare.svg" --title "receding: adaptive vs baseline (seed $seed)" || rc=$?
[ "$rc" -eq 0 ] || status=1
exit "$status"
