#!/bin/sh
# Boot the CAN VM, run GUEST_SCRIPT inside (cwd /out, vcan0..2 up, payload on PATH) and
# unpack everything the guest wrote to /out into OUT_DIR (guest.log included).
#   run_vm.sh CACHE_DIR OUT_DIR GUEST_SCRIPT [PAYLOAD_FILE ...]
# Uses KVM when /dev/kvm is usable, TCG otherwise. VM_TIMEOUT (s, default 900) bounds the run.
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
CACHE=$1; OUT=$2; SCRIPT=$3; shift 3
"$HERE/fetch_kernel.sh" "$CACHE" >&2
mkdir -p "$OUT"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
"$HERE/mkinitramfs.sh" "$CACHE" "$WORK/initrd.cpio" "$SCRIPT" "$@"
# The guest CPU must offer the host's FMA/AVX2 or not, exactly: glibc's libm picks its
# sin/cos/exp/... variant by CPU feature (IFUNC), and the FMA variants round differently in
# the last bit, so the VM's plant would otherwise drift from the in-process trace.
if grep -qw fma /proc/cpuinfo && grep -qw avx2 /proc/cpuinfo; then TCG_CPU=max; else TCG_CPU=qemu64; fi
ACCEL="-accel tcg -cpu ${VM_CPU:-$TCG_CPU}"
if [ -r /dev/kvm ] && [ -w /dev/kvm ]; then ACCEL="-accel kvm -cpu host"; fi
echo "vm: booting $(cat "$CACHE/kernel.version") ($ACCEL)" >&2
T0=$(date +%s.%N)
timeout "${VM_TIMEOUT:-900}" qemu-system-x86_64 $ACCEL -m 512 -smp "${VM_SMP:-1}" -nographic -no-reboot \
  -kernel "$CACHE/vmlinuz" -initrd "$WORK/initrd.cpio" \
  -append "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init mitigations=off nopti ${VM_APPEND:-}" \
  -serial file:"$WORK/console.txt" -serial file:"$WORK/results.txt" -monitor none \
  -nic none >/dev/null 2>"$WORK/qemu.err" || echo "vm: qemu exited with $?" >&2
T1=$(date +%s.%N)
cp "$WORK/console.txt" "$OUT/vm-console.txt" 2>/dev/null || true
if ! grep -q "===VM-RESULTS-END===" "$WORK/results.txt" 2>/dev/null; then
  echo "vm: no results from the guest (console in $OUT/vm-console.txt)" >&2
  cat "$WORK/qemu.err" >&2 || true
  exit 1
fi
sed -n '/===VM-RESULTS-BEGIN===/,/===VM-RESULTS-END===/p' "$WORK/results.txt" | sed '1d;$d' | tr -d '\r' | base64 -d | tar -C "$OUT" -xzf -
echo "vm: done in $(echo "$T1 - $T0" | bc 2>/dev/null || echo '?') s; results in $OUT" >&2
grep -q '^rc=0$' "$OUT/guest.log"
