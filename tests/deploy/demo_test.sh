#!/usr/bin/env bash
# The short demo in CI: deploy/demo.sh over the built binaries must exit 0 with the mission
# completed, every task in a final state, the watch naming each allocation with its
# traversable distance, and the report written with each task in it.
# Usage: demo_test.sh DEMO_SH BUILD_DIR OUT_DIR
set -uo pipefail
demo="$1"
build="$2"
out="$3"
fail() {
  echo "demo_test: $*" >&2
  [ -f "$out/watch.log" ] && { echo "--- watch.log" >&2; cat "$out/watch.log" >&2; }
  for f in "$out"/logs/*; do
    [ -f "$f" ] && { echo "--- $f (last lines)" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}
rm -rf "$out"
rc=0
bash "$demo" --no-build --build-dir "$build" --out "$out" --robots 2 \
  --tasks C20-east,C20-face --speed 0 >"$out.stdout" 2>&1 || rc=$?
cat "$out.stdout"
[ "$rc" -eq 0 ] || fail "deploy/demo.sh exited with $rc"
grep -qE '^mission [0-9]+ completed: 2 completed, 0 given up; every task reached a final state$' \
  "$out/watch.log" || fail "the watch does not end with the mission completed, every task final"
grep -qE "allocate   task [0-9]+ 'C20-(east|face)' -> quadruped-[12]: traversable distance [0-9]+[.][0-9] m" \
  "$out/watch.log" || fail "the watch names no allocation with its traversable distance"
[ "$(grep -cE '^  result     task [0-9]+ .* completed by quadruped-[12]' "$out/watch.log")" -eq 2 ] ||
  fail "not two results 'completed' in the watch"
report=$(ls "$out"/report/mission-*.html 2>/dev/null | head -n 1)
[ -n "$report" ] && [ -s "$report" ] || fail "no report in $out/report"
grep -q 'C20-east' "$report" && grep -q 'C20-face' "$report" || fail "a task is missing in $report"
echo "demo_test: ok"
