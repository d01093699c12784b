#!/usr/bin/env bash
# The main job on a fresh machine: installs what is missing, builds, then runs the service with a
# demo coning twist source and a live view of the poses, all on a loopback-only Cyclone DDS
# configuration (deploy/cyclonedds-loopback.xml): no packet leaves this machine. The service also
# serves its 3D web view and a Foxglove WebSocket on 127.0.0.1 (port 8765, or --web-port PORT).
# Usage: bash tools/demo.sh [dualpose demo options, e.g. --duration 30 --web-port 8765]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$PWD/deploy/cyclonedds-loopback.xml}"
port=8765
for ((i = 1; i <= $#; i++)); do [ "${!i}" = --web-port ] && { j=$((i + 1)); port=${!j}; }; done
[ "$port" != 0 ] && echo "demo: open http://127.0.0.1:$port/ in a browser (or Foxglove: ws://127.0.0.1:$port)" >&2
exec build/bin/dualpose demo "$@"
