#!/usr/bin/env bash
# Runs a command inside a private network namespace whose only interface is loopback, with
# multicast routed to lo, so that no test packet can leave this machine. Root makes the namespace
# directly (unshare -n); a normal user makes it inside a user namespace of its own (unshare -rn:
# the command runs as root of that namespace, with rights over it and nothing else), where the
# kernel allows one. Where neither can be made, exits 77 (ctest's skip code) saying why.
# Usage: bash tools/netns.sh COMMAND [ARGS...]
set -euo pipefail
if [ "${DUALPOSE_IN_NETNS:-}" = 1 ]; then exec "$@"; fi
# Root tries the plain namespace first; a root without CAP_SYS_ADMIN (a container) falls back.
candidates=("-rn")
[ "$(id -u)" -ne 0 ] || candidates=("-n" "-rn")
for flags in "${candidates[@]}"; do
  if why=$(unshare "$flags" true 2>&1); then
    export DUALPOSE_IN_NETNS=1
    exec unshare "$flags" sh -c 'ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo; exec "$@"' netns "$@"
  fi
done
echo "netns.sh: skipped: no private network namespace can be made here (unshare $flags: $why):" \
  "the kernel refuses this user a user namespace (see user.max_user_namespaces," \
  "kernel.unprivileged_userns_clone, kernel.apparmor_restrict_unprivileged_userns)" >&2
exit 77
