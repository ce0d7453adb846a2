#!/usr/bin/env bash
# Installs what is missing, builds Adit (Release) into build/ and runs the main job.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

bash deploy/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"

# The main job so far: two processes exchanging a robot's announcement over Fast DDS on
# loopback (localhost-only profile), end to end over the generated types.
exec build/tests/test_wire_dds --gtest_brief=0
