#!/usr/bin/env bash
# Installs the Debian 12 packages Adit needs, only those missing. Idempotent; silent when
# nothing is missing. Works as root, or through sudo otherwise.
set -euo pipefail

PACKAGES=(
  # toolchain
  cmake g++ make ccache git clang-format
  # middleware and libraries (PLATFORM.md)
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libompl-dev liboctomap-dev libdynamicedt3d-dev libsqlite3-dev
  libnanoflann-dev liblzf-dev nlohmann-json3-dev libembree-dev libcli11-dev
  libtomlplusplus-dev libspdlog-dev libcpp-httplib-dev libssl-dev zlib1g-dev libbrotli-dev
  libpcl-dev pkg-config
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev libyaml-cpp-dev iproute2 util-linux sqlite3
  libpng-dev chromium
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
  else
    echo "bootstrap: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
fi

echo "bootstrap: installing ${#missing[@]} Debian package(s): ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
  "${missing[@]}" >/dev/null
echo "bootstrap: done"
