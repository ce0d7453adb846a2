#!/usr/bin/env bash
# Installs what is missing, builds with warnings as errors and runs the whole test suite.
# Usage: deploy/test.sh [extra ctest arguments]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash deploy/bootstrap.sh

build="${ADIT_BUILD_DIR:-$root/build}"
# ccache (when installed) keys compilations by paths relative to the checkout, so a fresh clone
# elsewhere reuses what an earlier build of the same sources compiled.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DADIT_WERROR=ON >/dev/null
cmake --build "$build" -j"$(nproc)"

# Run the suite inside a private network namespace with only loopback when we can (root
# with unshare): a test left on Fast DDS's default transports then finds no peer and fails
# loudly instead of sending packets off this machine (PLATFORM.md trap 1).
cd "$build"
ctest_cmd=(ctest --output-on-failure -j2 --timeout 600 "$@")
if [ "$(id -u)" -eq 0 ] && command -v unshare >/dev/null 2>&1 && unshare -n true 2>/dev/null; then
  exec unshare -n bash -c 'ip link set lo up && exec "$@"' _ "${ctest_cmd[@]}"
fi
exec "${ctest_cmd[@]}"
