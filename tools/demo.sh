#!/usr/bin/env bash
# The main job on a fresh machine: installs what is missing, builds, then runs the service with a
# demo coning twist source and a live view of the poses, all on a loopback-only Cyclone DDS
# configuration (deploy/cyclonedds-loopback.xml): no packet leaves this machine.
# Usage: bash tools/demo.sh [dualpose demo options, e.g. --duration 30]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$PWD/deploy/cyclonedds-loopback.xml}"
exec build/bin/dualpose demo "$@"
