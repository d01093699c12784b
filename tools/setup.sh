#!/usr/bin/env bash
# Installs every Debian package dualpose needs (idempotent) and builds it into build/.
# Usage: bash tools/setup.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config git iproute2
  libeigen3-dev
  cyclonedds-dev cyclonedds-tools
  liblcm-dev liblcm-bin liblcm-java libjchart2d-java default-jdk-headless
  libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev
  python3 openssl nftables
  python3-dev pybind11-dev python3-numpy python3-pytest python3-scipy python3-matplotlib  # python/, tests/python
  clang-format clang-tidy
  libboost-dev chromium
  clang libclang-rt-14-dev  # libFuzzer and the sanitizers' runtimes for tests/fuzz (tools/fuzz.sh)
  libzstd-dev liblz4-dev    # MCAP chunk compression (client/mcap)
)
# Node.js and npm for the Foxglove tests (tests/foxglove): Debian's, unless a node is already there.
command -v node >/dev/null && command -v npm >/dev/null || packages+=(nodejs npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || {
      echo "setup: missing Debian packages: ${missing[*]}. Installing them needs root and sudo is not" \
        "installed: as root, run apt-get install -y --no-install-recommends ${missing[*]} (or this script)" >&2
      exit 1
    }
    SUDO=sudo
  fi
  echo "setup: installing ${missing[*]}" >&2
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# The ROS 2 tests' independent serializer (tests/ros2/node): pinned npm packages, when node is here.
if command -v npm >/dev/null 2>&1 && command -v node >/dev/null 2>&1; then
  ros2_js=tests/ros2/node
  if [ ! -d "$ros2_js/node_modules" ] || [ "$ros2_js/package-lock.json" -nt "$ros2_js/node_modules" ]; then
    (cd "$ros2_js" && npm ci --no-audit --no-fund) ||
      echo "setup: npm ci in $ros2_js failed: the ROS 2 serializer tests will skip" >&2
  fi
fi

# The Foxglove tests' npm packages, exactly as locked (tests/foxglove/package-lock.json).
if ! cmp -s tests/foxglove/package-lock.json tests/foxglove/node_modules/.installed-from-lock; then
  (cd tests/foxglove && npm ci --no-audit --no-fund && cp package-lock.json node_modules/.installed-from-lock)
fi
# The MCAP tests' reference libraries (@mcap/core, @mcap/support, @foxglove/omgidl-*), as locked.
if ! cmp -s tests/mcap/package-lock.json tests/mcap/node_modules/.installed-from-lock; then
  (cd tests/mcap && npm ci --no-audit --no-fund && cp package-lock.json node_modules/.installed-from-lock)
fi

if [ "${1:-}" != "--no-build" ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE:-Release}
  cmake --build build -j"$(nproc)"
fi
