#!/usr/bin/env bash
# The main job: a fleet mission on a simulated mine, through adit-server and the adit CLI.
# Installs what is missing, builds (Release) into build/ (only what the demo runs), then
# starts adit-server (its own config, database and logs in the output folder, REST API on a
# free loopback port, its own DDS domain, localhost-only profile) and one adit-agent per
# robot of the scenario (built-in simulator) over Fast DDS on loopback; as root, all of it
# runs in a network namespace with only loopback. It imports the site (`adit site import`),
# starts a mission over its tasks (`adit mission start`), follows it live (`adit mission
# watch`: allocations with their traversable distance, re-allocations, re-offers, progress,
# results, a final table) and writes the report (`adit report mission`). Every process it
# started is stopped by its pid on exit, error or Ctrl-C.
#
# On `mine` the mission shows each behaviour of the paper: C50-east's slab is gone (the
# adaptive planner tracks the real surface), cross drift 80 is closed by a rock fall
# (C80-west is reached around it) and the demo adds C110-face, a wall the historical map
# shows reachable but a rock fall has cut off: each quadruped in turn reports it unreachable,
# it goes back to the pool, and it is given up with the reason when no robot can do it.
#
# Exit status: 0 when every task reached a final state (completed, or given up with a
# reason) and the report was written; 1 otherwise; 2 for a usage error.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

usage() {
  cat <<EOF
Usage: deploy/demo.sh [options]
  --scenario NAME   scenario of adit-scenario (default: mine)
  --robots N        the first N robots of the scenario's fleet (default: all of them)
  --speed X         simulated seconds per real second, 0: as fast as the CPUs allow
                    (default: 25)
  --tasks NAMES     only these tasks, comma-separated names (default: every task, and on
                    mine the added C110-face)
  --out DIR         working folder: config, database, logs, report (default: ./adit-demo)
  --build-dir DIR   build folder (default: build/ of the repository)
  --no-build        use the binaries already in the build folder (no bootstrap, no build)
  --keep-running    leave the server and the agents up at the end (prints how to query
                    and how to stop them); then not in a network namespace
  -h, --help        this help
EOF
}

scenario=mine
robots=""
speed=25
tasks=""
out="$PWD/adit-demo"
build_dir="$root/build"
do_build=1
keep=0
args=("$@")
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario="${2:?--scenario: expected a name}"; shift 2 ;;
    --robots) robots="${2:?--robots: expected a number}"; shift 2 ;;
    --speed) speed="${2:?--speed: expected a number}"; shift 2 ;;
    --tasks) tasks="${2:?--tasks: expected task names}"; shift 2 ;;
    --out) out="${2:?--out: expected a folder}"; shift 2 ;;
    --build-dir) build_dir="${2:?--build-dir: expected a folder}"; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --keep-running) keep=1; shift ;;
    -h | --help) usage; exit 0 ;;
    *) echo "demo: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
if [ -n "$robots" ] && ! [[ "$robots" =~ ^[1-9][0-9]*$ ]]; then
  echo "demo: --robots: '$robots' is not a whole number >= 1" >&2
  exit 2
fi
if ! [[ "$speed" =~ ^[0-9]+([.][0-9]+)?$ ]]; then
  echo "demo: --speed: '$speed' is not a number >= 0" >&2
  exit 2
fi
mkdir -p "$out"
out="$(cd "$out" && pwd)"
build_dir="$(mkdir -p "$build_dir" && cd "$build_dir" && pwd)"

if [ "$do_build" -eq 1 ] && [ -z "${ADIT_DEMO_IN_NETNS:-}" ]; then
  bash "$root/deploy/bootstrap.sh"
  cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build_dir" -j"$(nproc)" --target adit-server adit-agent adit adit-scenario
fi

# As root, the rest runs in a network namespace with only loopback (as deploy/test.sh runs
# the tests): nothing of Fast DDS can leave the machine or meet another run's participants.
# Not with --keep-running: the processes left up must be reachable from this shell (the
# localhost-only DDS profile keeps them on loopback all the same).
if [ -z "${ADIT_DEMO_IN_NETNS:-}" ] && [ "$keep" -eq 0 ] && [ "$(id -u)" -eq 0 ] && command -v unshare >/dev/null 2>&1 &&
  unshare -n true 2>/dev/null; then
  export ADIT_DEMO_IN_NETNS=1
  exec unshare -n bash -c 'ip link set lo up && exec "$@"' _ bash "${BASH_SOURCE[0]}" \
    "${args[@]}" --out "$out" --build-dir "$build_dir" --no-build
fi

server_exe="$build_dir/server/adit-server"
agent_exe="$build_dir/agent/adit-agent"
adit_exe="$build_dir/server/cli/adit"
scenario_exe="$build_dir/agent/sim/adit-scenario"
for exe in "$server_exe" "$agent_exe" "$adit_exe" "$scenario_exe"; do
  if [ ! -x "$exe" ]; then
    echo "demo: $exe is missing (run without --no-build, or give --build-dir)" >&2
    exit 1
  fi
done

# The working folder: only one this script made is emptied.
if [ -n "$(ls -A "$out")" ] && [ ! -e "$out/.adit-demo" ]; then
  echo "demo: $out is not empty and not a demo folder; give another --out" >&2
  exit 1
fi
find "$out" -mindepth 1 -delete
touch "$out/.adit-demo"
mkdir -p "$out/logs"

# A DDS domain of our own (0..232, PLATFORM.md traps 2-3), never the discovery server.
domain=$((100 + $$ % 120))
unset ROS_DISCOVERY_SERVER
shm_before="$(ls /dev/shm 2>/dev/null | sort || true)"
pids=()
server_pid=""
stopped=0
stop_all() {
  [ "$stopped" -eq 1 ] && return
  stopped=1
  local p
  for p in "${pids[@]}" $server_pid; do
    kill -TERM "$p" 2>/dev/null || true
  done
  for p in "${pids[@]}" $server_pid; do
    wait "$p" 2>/dev/null || true
  done
  # Only the Fast DDS shared-memory files that appeared during this run and that no process
  # still has open (another run's are left alone).
  comm -13 <(printf '%s\n' "$shm_before") <(ls /dev/shm 2>/dev/null | sort) |
    grep -E '^(fastrtps_|fast_datasharing)' | while read -r f; do
      if ! find /proc/[0-9]*/fd -lname "/dev/shm/$f" 2>/dev/null | grep -q .; then
        rm -f "/dev/shm/$f"
      fi
    done || true
}
on_signal() {
  echo "demo: interrupted; stopping what it started" >&2
  stop_all
  exit 130
}
trap stop_all EXIT
trap on_signal INT TERM

t_start=$(date +%s.%N)
"$scenario_exe" generate "$scenario" "$out/scenario" >/dev/null

# The scenario's fleet: the robot names of its manifest (written by adit-scenario, 2-space
# indent), the first --robots of them.
mapfile -t fleet < <(awk '/^  "robots": \[/ {in_r = 1; next} in_r && /^  \]/ {exit}
  in_r && /^      "name": "/ {sub(/^      "name": "/, ""); sub(/",?$/, ""); print}' \
  "$out/scenario/scenario.json")
if [ -n "$robots" ]; then
  if [ "$robots" -gt "${#fleet[@]}" ]; then
    echo "demo: --robots $robots: scenario '$scenario' has ${#fleet[@]} robots (${fleet[*]})" >&2
    exit 2
  fi
  fleet=("${fleet[@]:0:$robots}")
fi

cat >"$out/site.toml" <<EOF
# adit-server configuration of the demo (deploy/demo.sh)
[database]
path = "adit.db"
[dds]
profile = "local"
domain = $domain
[fleet]
# generous: on a busy 2-core machine an agent may be slow to send its state
lease_s = 30
[api]
bind = "127.0.0.1"
port = 0
[log]
file = "logs/server.log"
EOF

echo "== adit-server (domain $domain, config $out/site.toml)"
"$server_exe" run --config "$out/site.toml" --port-file "$out/port" >"$out/logs/server.out" 2>&1 &
server_pid=$!
for _ in $(seq 1200); do
  [ -s "$out/port" ] && break
  kill -0 "$server_pid" 2>/dev/null || break
  sleep 0.1
done
if [ ! -s "$out/port" ]; then
  echo "demo: adit-server did not come up; its log:" >&2
  tail -n 20 "$out/logs/server.out" >&2
  exit 1
fi
url="http://127.0.0.1:$(cat "$out/port")"
adit() { "$adit_exe" --server "$url" "$@"; }

echo "== ${#fleet[@]} agents: ${fleet[*]} (simulated, $([ "$speed" = 0 ] && echo "as fast as the CPUs allow" || echo "${speed}x real time"))"
for r in "${fleet[@]}"; do
  "$agent_exe" --scenario "$out/scenario" --robot "$r" --domain "$domain" --speed "$speed" \
    >"$out/logs/$r.log" 2>&1 &
  pids+=($!)
done

echo "== adit site import"
adit site import "$out/scenario" | tee "$out/logs/import.out"
map="$scenario"
declare -A task_id=()
while read -r id name; do task_id[$name]=$id; done < <(
  sed -n "s/^task \([0-9]*\) '\([^']*\)' on map .*/\1 \2/p" "$out/logs/import.out")

# On mine: a wall that the historical map shows reachable and the true world has cut off.
if [ "$scenario" = mine ] && { [ -z "$tasks" ] || [[ ",$tasks," == *,C110-face,* ]]; }; then
  echo "== adit task add C110-face (the dead-end face of cross drift 110)"
  added="$(adit task add --map "$map" --name C110-face --platform ground \
    --polygon "108.5,-40,2.5;111.5,-40,2.5;111.5,-40,0.5;108.5,-40,0.5")"
  echo "$added"
  task_id[C110-face]="$(sed -n "s/^task \([0-9]*\) .*/\1/p" <<<"$added")"
fi

ids=""
if [ -n "$tasks" ]; then
  IFS=, read -r -a wanted <<<"$tasks"
  for n in "${wanted[@]}"; do
    if [ -z "${task_id[$n]:-}" ]; then
      echo "demo: --tasks: no task '$n' in scenario '$scenario'; accepted: ${!task_id[*]}" >&2
      exit 2
    fi
    ids="${ids:+$ids,}${task_id[$n]}"
  done
else
  ids="$(printf '%s\n' "${task_id[@]}" | sort -n | paste -sd, -)"
fi

echo "== waiting for the fleet to announce itself"
for _ in $(seq 600); do
  n="$(adit robot list 2>/dev/null | grep -c ' available ' || true)"
  [ "$n" -ge "${#fleet[@]}" ] && break
  sleep 0.5
done
adit robot list

echo "== adit mission start"
started="$(adit mission start --map "$map" --name "demo on $scenario" --tasks "$ids")"
echo "$started"
mission="$(sed -n "s/^mission \([0-9]*\) .*/\1/p" <<<"$started")"
t_mission=$(date +%s.%N)

echo "== adit mission watch $mission"
watch_rc=0
adit mission watch "$mission" --every 5 | tee "$out/watch.log" || watch_rc=${PIPESTATUS[0]}
t_end=$(date +%s.%N)
status=0
if [ "$watch_rc" -ne 0 ] && ! grep -q "every task reached a final state" "$out/watch.log"; then
  echo "demo: the mission did not end with every task in a final state (adit mission watch: $watch_rc)" >&2
  status=1
fi

echo "== report"
report="$out/report/mission-$mission.html"
if adit report mission "$mission" --out "$out/report" >/dev/null && [ -s "$report" ]; then
  echo "report written to $report (one self-contained HTML file: open it in a browser)"
else
  echo "demo: adit report mission $mission failed" >&2
  status=1
fi

awk -v m="$mission" -v a="$t_start" -v b="$t_mission" -v e="$t_end" 'BEGIN {
  printf "mission %s: %.0f s from its start to its end; the demo %.0f s in all\n", m, e - b, e - a }'

if [ "$keep" -eq 1 ]; then
  trap - EXIT INT TERM
  cat <<EOF
== left running (server pid $server_pid, agents ${pids[*]}); the files are in $out
  $adit_exe --server $url status
  $adit_exe --server $url mission show $mission
  $adit_exe --server $url history task ${task_id[C20-east]:-1}
to stop them: kill ${pids[*]} $server_pid
EOF
  exit "$status"
fi
exit "$status"
