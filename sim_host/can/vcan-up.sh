#!/bin/sh
# Bring up virtual CAN interfaces on a normal Linux host (root or CAP_NET_ADMIN):
#   sim_host/can/vcan-up.sh [IF ...]        default: vcan0 vcan1 vcan2
# Exit 0 when every interface is up; 1 when the kernel has no vcan (then use --bus vm).
set -u
[ $# -gt 0 ] || set -- vcan0 vcan1 vcan2
modprobe vcan 2>/dev/null || true
rc=0
for IF in "$@"; do
  if ! ip link show "$IF" >/dev/null 2>&1; then
    ip link add dev "$IF" type vcan 2>/dev/null || { echo "vcan-up: cannot create $IF (no vcan in this kernel? use --bus vm)" >&2; rc=1; continue; }
  fi
  ip link set up "$IF" && echo "vcan-up: $IF up"
done
exit $rc
