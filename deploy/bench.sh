#!/usr/bin/env bash
# The benchmark suite: installs what is missing, builds the benchmarks (Release, build/), runs
# each in tests/bench/ and prints one Markdown table of the figures that matter (goal, figure,
# unit, met; deploy/bench_table.py). Google Benchmark's JSON goes to build/bench/NAME.json
# (bench_wire, which prints its figures, to build/bench/bench_wire.txt), each run's console to
# build/bench/NAME.log, the table to build/bench/table.md. The real data (TSPLIB, Jinchuan)
# is found as ../shared/data or ADIT_DATA_DIR; without it those benchmarks say "skipped".
# bench_storage and bench_api share the 2 M-row history database, built once (about a
# minute) and reused by later runs: build/bench/history.db unless --db names another file.
#
# Usage: deploy/bench.sh [--quick] [--only NAME...] [--db FILE]
#   --quick       a short --benchmark_min_time (0.05 s) where a benchmark does not fix its own
#   --only NAME   run only these benchmarks (one or more of the names below)
#   --db FILE     the history database for bench_storage and bench_api (ADIT_BENCH_DB)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

all=(bench_core bench_tour_allocation bench_mapping bench_storage bench_wire bench_sim
  bench_agent bench_server bench_api)
usage() { sed -n '11,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; echo "  names: ${all[*]}"; }
quick=0
only=()
db=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --only)
      shift
      while [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; do
        known=0
        for b in "${all[@]}"; do [ "$b" = "$1" ] && known=1; done
        if [ "$known" -eq 0 ]; then
          echo "bench.sh: --only: no benchmark '$1'; accepted: ${all[*]}" >&2
          exit 2
        fi
        only+=("$1")
        shift
      done
      if [ "${#only[@]}" -eq 0 ]; then
        echo "bench.sh: --only needs one or more names; accepted: ${all[*]}" >&2
        exit 2
      fi
      ;;
    --db)
      if [ $# -lt 2 ]; then
        echo "bench.sh: --db needs a file" >&2
        exit 2
      fi
      db="$2"
      shift 2
      ;;
    -h | --help) usage; exit 0 ;;
    *)
      echo "bench.sh: unknown option '$1'; accepted: --quick, --only NAME..., --db FILE" >&2
      exit 2
      ;;
  esac
done
[ "${#only[@]}" -gt 0 ] || only=("${all[@]}")

bash deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target "${only[@]}"

out="$root/build/bench"
mkdir -p "$out"
if [ -z "$db" ]; then db="$out/history.db"; fi
mkdir -p "$(dirname "$db")"
export ADIT_BENCH_DB="$(cd "$(dirname "$db")" && pwd)/$(basename "$db")"
unset ROS_DISCOVERY_SERVER  # bench_wire's processes: the localhost-only profile, own domains
for b in "${all[@]}"; do rm -f "$out/$b.json" "$out/$b.txt" "$out/$b.log"; done

status=0
for b in "${only[@]}"; do
  echo "== $b"
  rc=0
  if [ "$b" = bench_wire ]; then
    build/tests/bench/bench_wire >"$out/bench_wire.txt" 2>"$out/bench_wire.log" || rc=$?
  else
    args=(--benchmark_out="$out/$b.json" --benchmark_out_format=json)
    [ "$quick" -eq 1 ] && args+=(--benchmark_min_time=0.05)
    "build/tests/bench/$b" "${args[@]}" >"$out/$b.log" 2>&1 || rc=$?
  fi
  if [ "$rc" -ne 0 ]; then
    echo "bench.sh: $b exited with status $rc (log: $out/$b.log)" >&2
    status=1
  fi
done

echo
python3 deploy/bench_table.py "$out" | tee "$out/table.md"
exit "$status"
