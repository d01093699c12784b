#!/usr/bin/env bash
# Runs a command inside a private network namespace whose only interface is loopback, with
# multicast routed to lo, so that no test packet can leave this machine (needs root).
# Usage: bash tools/netns.sh COMMAND [ARGS...]
set -euo pipefail
if [ "${DUALPOSE_IN_NETNS:-}" = 1 ]; then exec "$@"; fi
export DUALPOSE_IN_NETNS=1
exec unshare -n sh -c 'ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo; exec "$@"' netns "$@"
