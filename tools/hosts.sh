#!/usr/bin/env bash
# Several hosts on one machine (README "Several hosts"): network namespaces h1..hN (N = 2 or 3),
# each with one interface eth0 (10.77.0.K/24) joined by a veth pair to a bridge in a namespace of
# its own. Nothing else is attached: no uplink, so no packet can leave the machine. The interface
# is called eth0 so that deploy/cyclonedds-lan.xml applies to it unchanged.
#
# `run` needs no root: it makes its hosts inside private namespaces of its own (user, network,
# mount, pid: unshare -rnmp), so that a normal user has the rights over them that ip netns, veth,
# the bridge and nftables need, and whatever the run leaves behind ends with it. Where the kernel
# refuses unprivileged user namespaces, a normal user's run exits 77 (ctest's skip code) saying so.
#
#   bash tools/hosts.sh run [--hosts N] [--on hK] -- COMMAND [ARGS...]
#       makes the namespaces (named TAG-h1.., TAG-br, TAG unique to this run), runs COMMAND with
#       DUALPOSE_HOSTS_TAG=TAG and DUALPOSE_HOSTS=N in its environment, then ends the processes
#       left in the namespaces and deletes them, also on failure or a signal; exits with
#       COMMAND's status. --on hK runs COMMAND inside host K, with CYCLONEDDS_URI set to
#       deploy/cyclonedds-lan.xml and DUALPOSE_IN_NETNS=1 (the namespace is private). COMMAND and
#       everything it starts see the hosts (exec, link, loss and dropped below work from there).
#   bash tools/hosts.sh exec TAG hK COMMAND [ARGS...]   COMMAND inside host K, CYCLONEDDS_URI set to
#                                                       $DUALPOSE_HOSTS_CYCLONEDDS_URI if set, else lan.xml
#   bash tools/hosts.sh link TAG hK down|up             cut or restore host K's cable (at the bridge)
#   bash tools/hosts.sh loss TAG hK PERCENT             drop PERCENT % of the UDP packets host K sends
#                                                       and receives, at random (nftables); 0 removes it
#   bash tools/hosts.sh dropped TAG hK                  how many packets that rule has dropped so far
#   bash tools/hosts.sh up TAG [N] / down TAG           make or delete the namespaces by hand, for
#                                                       every process of the machine to see (root only)
#   bash tools/hosts.sh addr K                          host K's address
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
prefix=dphosts          # every namespace this script makes is named dphosts-<pid>-...
lan_config="file://$root/deploy/cyclonedds-lan.xml"

die() { echo "hosts.sh: $*" >&2; exit 2; }
addr() { echo "10.77.0.$1"; }
skip() { echo "hosts.sh: skipped: $*" >&2; exit 77; }
# Root of the machine, not of a user namespace (tools/netns.sh makes one for a normal user).
machine_root() { [ "$(id -u)" -eq 0 ] && [ -w /run ]; }
need_machine_root() { machine_root || skip "$1 needs root (the namespaces outlive the command: use run)"; }

# `run`, first half: the same command again inside namespaces of its own. For a normal user, a
# user namespace (-r) gives the capabilities the rest needs, over these namespaces only (root has
# them: no user namespace, which would map root's files only). The network namespace is the one
# the hosts' namespaces are made from and torn down back into; the mount namespace holds a /run of
# its own for `ip netns`; in the pid namespace every process of the run ends with it (unshare
# --kill-child), also when this script is killed.
enter_private_namespaces() {  # enter_private_namespaces ARGS...: never returns
  local userns="" why
  if machine_root; then
    sweep_stale
  else
    why=$(unshare -r true 2>&1) || skip "not root, and this kernel refuses a normal user a user namespace (unshare -r: $why)"
    userns=-r
  fi
  DUALPOSE_HOSTS_PRIVATE=1 exec unshare $userns -nmp --fork --kill-child --mount-proc --propagation private \
    bash "$0" run "$@"
}

# `ip netns` keeps its names in /run/netns. A user namespace may not write /run: /run becomes an
# overlay (this mount namespace only) whose writes go to a tmpfs, every file of /run still there.
private_run_dir() {
  local scratch
  scratch=$(mktemp -d)
  mount -n -t tmpfs dphosts "$scratch"
  mkdir "$scratch/upper" "$scratch/work"
  if ! mount -n -t overlay dphosts -o "lowerdir=/run,upperdir=$scratch/upper,workdir=$scratch/work,userxattr" /run 2>/dev/null; then
    mount -n -t tmpfs dphosts /run  # a kernel without overlayfs in user namespaces: an empty /run
  fi
  # The overlay holds its tmpfs: the mount point and the directory can go.
  umount -n -l "$scratch"
  rmdir "$scratch"
  mkdir -p /run/netns
}

up() {  # up TAG N
  local tag=$1 n=$2 k
  case "$n" in 2 | 3) ;; *) die "--hosts must be 2 or 3, got $n" ;; esac
  ip netns add "$tag-br"
  ip -n "$tag-br" link set lo up
  # No IGMP snooping: the bridge floods multicast (SPDP discovery) to every port, like a plain switch.
  ip -n "$tag-br" link add br0 type bridge mcast_snooping 0
  ip -n "$tag-br" link set br0 up
  for k in $(seq 1 "$n"); do
    ip netns add "$tag-h$k"
    ip -n "$tag-h$k" link set lo up
    # The pair: eth0 in the host, hK in the bridge namespace (the switch port).
    ip -n "$tag-br" link add "h$k" type veth peer name eth0 netns "$tag-h$k"
    ip -n "$tag-br" link set "h$k" master br0 up
    ip -n "$tag-h$k" addr add "$(addr "$k")/24" dev eth0
    ip -n "$tag-h$k" link set eth0 multicast on up
    ip -n "$tag-h$k" route add 224.0.0.0/4 dev eth0
  done
}

down() {  # down TAG: ends what still runs in the namespaces, then deletes them
  local tag=$1 ns pids
  for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E "^$tag-(h[0-9]+|br)$" || true); do
    pids=$(ip netns pids "$ns" 2>/dev/null || true)
    # shellcheck disable=SC2086
    [ -z "$pids" ] || kill -KILL $pids 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}

# Namespaces of a run whose script was killed (SIGKILL skips the trap): their pid is gone.
# (`ip netns list` complains on stderr about namespaces other runs delete meanwhile: not ours.)
sweep_stale() {
  local ns pid
  for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E "^$prefix-[0-9]+-" || true); do
    pid=${ns#"$prefix"-}
    pid=${pid%%-*}
    kill -0 "$pid" 2>/dev/null || down "$prefix-$pid"
  done
}

host_ns() {  # host_ns TAG hK
  [[ $2 =~ ^h[0-9]+$ ]] || die "host must be h1, h2 or h3, got $2"
  ip netns list 2>/dev/null | awk '{print $1}' | grep -qx "$1-$2" || die "no namespace $1-$2"
  echo "$1-$2"
}

cmd=${1:-}
[ -n "$cmd" ] || die "usage: see the comment at the top of $0"
shift
case "$cmd" in
  run)
    [ "${DUALPOSE_HOSTS_PRIVATE:-}" = 1 ] || enter_private_namespaces "$@"
    unset DUALPOSE_HOSTS_PRIVATE
    private_run_dir
    # The namespace the run itself is in (COMMAND's without --on): loopback only, as tools/netns.sh.
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo
    n=3 on=""
    while [ $# -gt 0 ] && [ "$1" != "--" ]; do
      case "$1" in
        --hosts) n=$2; shift 2 ;;
        --on) on=$2; shift 2 ;;
        *) die "unknown option $1" ;;
      esac
    done
    [ "${1:-}" = "--" ] && shift
    [ $# -gt 0 ] || die "run: no COMMAND"
    tag="$prefix-$$-$RANDOM"
    trap 'down "$tag"' EXIT
    trap 'exit 130' INT
    trap 'exit 143' TERM
    up "$tag" "$n"
    export DUALPOSE_HOSTS_TAG=$tag DUALPOSE_HOSTS=$n
    status=0
    if [ -n "$on" ]; then
      ns=$(host_ns "$tag" "$on")
      CYCLONEDDS_URI=$lan_config DUALPOSE_IN_NETNS=1 ip netns exec "$ns" "$@" || status=$?
    else
      "$@" || status=$?
    fi
    exit "$status"
    ;;
  exec)
    [ $# -ge 3 ] || die "exec TAG hK COMMAND..."
    ns=$(host_ns "$1" "$2")
    shift 2
    CYCLONEDDS_URI=${DUALPOSE_HOSTS_CYCLONEDDS_URI:-$lan_config} DUALPOSE_IN_NETNS=1 exec ip netns exec "$ns" "$@"
    ;;
  link)
    [ $# -eq 3 ] || die "link TAG hK down|up"
    host_ns "$1" "$2" >/dev/null
    case "$3" in down | up) ;; *) die "link: down or up, got $3" ;; esac
    ip -n "$1-br" link set "$2" "$3"
    ;;
  loss)
    [ $# -eq 3 ] || die "loss TAG hK PERCENT"
    ns=$(host_ns "$1" "$2")
    [[ $3 =~ ^[0-9]+$ ]] && [ "$3" -le 100 ] || die "loss: PERCENT is 0..100, got $3"
    ip netns exec "$ns" nft delete table inet dualpose_loss 2>/dev/null || true
    if [ "$3" -gt 0 ]; then
      # This kernel has no netem: nftables' random number per packet does it.
      ip netns exec "$ns" nft -f - <<EOF
table inet dualpose_loss {
  chain input { type filter hook input priority 0; meta l4proto udp numgen random mod 100 < $3 counter drop; }
  chain output { type filter hook output priority 0; meta l4proto udp numgen random mod 100 < $3 counter drop; }
}
EOF
    fi
    ;;
  dropped)
    [ $# -eq 2 ] || die "dropped TAG hK"
    ns=$(host_ns "$1" "$2")
    ip netns exec "$ns" nft list table inet dualpose_loss 2>/dev/null |
      awk '/counter packets/ { for (i = 1; i < NF; i++) if ($i == "packets") n += $(i + 1) } END { print n + 0 }'
    ;;
  up)
    need_machine_root up
    sweep_stale
    [ $# -ge 1 ] || die "up TAG [N]"
    up "$1" "${2:-3}"
    ;;
  down)
    [ $# -eq 1 ] || die "down TAG"
    down "$1"
    ;;
  addr)
    addr "$1"
    ;;
  *) die "unknown command $cmd" ;;
esac
