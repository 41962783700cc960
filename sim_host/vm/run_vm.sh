#!/bin/sh
# Boot the CAN VM, run GUEST_SCRIPT inside (cwd /out, vcan0..2 up, payload on PATH) and
# unpack everything the guest wrote to /out into OUT_DIR (guest.log included).
#   run_vm.sh CACHE_DIR OUT_DIR GUEST_SCRIPT [PAYLOAD_FILE ...]
#
# Accelerator (VM_ACCEL=auto|kvm|tcg, default auto). A /dev/kvm that can be opened is not
# proof that KVM runs a guest: on some machines every KVM guest hangs in the firmware. So KVM
# is used only under a boot watchdog: the guest's /init prints VMGUEST-BOOT on the console as
# its first act, and if that line has not appeared within VM_KVM_BOOT_S seconds (default 10;
# a KVM boot takes 1-2 s) the KVM guest is killed and, under auto, the run restarts under
# TCG. The verdict is cached per machine boot (CACHE_DIR/accel.<boot id>) so later runs of
# the same boot skip the probe (VM_ACCEL_CACHE names another directory for it). VM_ACCEL=kvm fails instead of falling back; VM_ACCEL=tcg never
# opens /dev/kvm.
#
# Every wait is bounded and names what it waits for:
#   boot  VMGUEST-BOOT on the console       VM_KVM_BOOT_S (10) under KVM, VM_BOOT_S (240) under TCG
#   ready VMGUEST-READY (CAN modules, vcan) VM_READY_S (120) after boot
#   run   the guest script and its results  VM_TIMEOUT (900) for the whole VM, boot included
# Serial CAN (VM_SLCAN_SOCK=/path/to/sock): a third serial port, guest /dev/ttyS2, is a unix
# socket server QEMU creates at that path (server=on, wait=off: the guest boots whether or not a
# peer has connected; the peer connects as a client once the path exists, e.g. an arm QEMU with
# `-chardev socket,path=SOCK`). The guest attaches the slcan line discipline to it before the
# guest script runs and exports the CAN interface's name as PIL_CAN_IF (mkinitramfs.sh). A
# restarted attempt (KVM rejected) recreates the socket: clients use reconnect=1 to follow it.
# Virtual CPUs (VM_SMP=auto|N, default auto). With 2 vCPUs a lockstep run's plant and node
# spin on a vCPU each (can_hil --wait auto: pinned, busy-polling receive waits), which TCG runs
# on their own host threads (thread=multi): no wake-up interrupt between the two sides of a
# frame: 1.0-2.9 times the speed of 1 vCPU on an idle host, in pairs of runs. But spinning
# vCPUs lose most of their speed when another process wants the host's CPUs, and blocking
# waits on 2 vCPUs are slower than on 1 (docs/can.md, "Two vCPUs with spinning receive
# waits"). So auto gives 2 vCPUs only when the host has 2 or more CPUs and 1.5 of them stayed
# idle over a 0.5 s sample at the start, and 1 with serial CAN (its peer, an arm QEMU, needs the
# host's other CPU). Runs beside other work (the CI suites) set VM_SMP=1.
# OUT_DIR/vm-accel.txt records the accelerator, the reason and the wall times of each phase;
# OUT_DIR/vm.log repeats every line this script prints.
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
CACHE=$1; OUT=$2; SCRIPT=$3; shift 3
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
: > "$OUT/vm.log"
# Progress: the guest's plant prints "hil-progress <text>" on the console about once a second
# (SIM_PROGRESS, sim_host/common/include/sim/progress.hpp). On a terminal that text is redrawn
# in place on stderr; either way its latest form is in OUT/progress.txt (the demo's status line
# reads it). A log line first clears a redrawn progress line.
PROG_DRAWN=
log() {
  if [ -n "$PROG_DRAWN" ]; then printf '\r\033[K' >&2; PROG_DRAWN=; fi
  echo "vm: $*" >&2; echo "vm: $*" >> "$OUT/vm.log"
}
PROG_LAST=
progress() {
  p=$(grep -a '^hil-progress ' "$WORK/console.txt" 2>/dev/null | tail -n 1 | tr -d '\r')
  [ -n "$p" ] && [ "$p" != "$PROG_LAST" ] || return 0
  PROG_LAST=$p
  printf '%s\n' "${p#hil-progress }" > "$OUT/progress.txt"
  if [ -t 2 ]; then printf '\r\033[Kvm: %s' "${p#hil-progress }" | cut -c1-160 | tr -d '\n' >&2; PROG_DRAWN=1; fi
}
fail() { log "$*"; exit 1; }

ACCEL_MODE=${VM_ACCEL:-auto}
case "$ACCEL_MODE" in auto|kvm|tcg) ;; *) fail "VM_ACCEL=$ACCEL_MODE: expected auto, kvm or tcg" ;; esac
num() { case "$2" in ''|*[!0-9]*) fail "$1=$2: expected a whole number of seconds" ;; esac; }
KVM_BOOT_S=${VM_KVM_BOOT_S:-10}; num VM_KVM_BOOT_S "$KVM_BOOT_S"
TCG_BOOT_S=${VM_BOOT_S:-240}; num VM_BOOT_S "$TCG_BOOT_S"
READY_S=${VM_READY_S:-120}; num VM_READY_S "$READY_S"
TOTAL_S=${VM_TIMEOUT:-900}; num VM_TIMEOUT "$TOTAL_S"
KVM_DEV=${VM_KVM_DEV:-/dev/kvm}
SLCAN_ARGS=; SLCAN_APPEND=
if [ -n "${VM_SLCAN_SOCK:-}" ]; then
  case "$VM_SLCAN_SOCK" in *,*) fail "VM_SLCAN_SOCK=$VM_SLCAN_SOCK: a path with a comma cannot be a QEMU option value" ;; esac
  [ -d "$(dirname "$VM_SLCAN_SOCK")" ] || fail "VM_SLCAN_SOCK=$VM_SLCAN_SOCK: its directory does not exist"
  SLCAN_ARGS="-chardev socket,id=slc,path=$VM_SLCAN_SOCK,server=on,wait=off -serial chardev:slc"
  SLCAN_APPEND="vm_slcan=ttyS2"
fi

# Host CPUs idle over 0.5 s (from /proc/stat: idle + iowait of all CPUs), e.g. 1.83.
idle_cpus() {
  a=$(head -n 1 /proc/stat); sleep 0.5; b=$(head -n 1 /proc/stat)
  echo "$a" "$b" | awk '{ n = (NF - 2) / 2; t = 0; i = 0
    for (k = 2; k <= n + 1; k++) { d = $(k + n + 1) - $k; t += d; if (k == 5 || k == 6) i += d }
    printf "%.2f", (t > 0 ? i / t : 0) * '"$(nproc)"' }'
}
SMP=${VM_SMP:-auto}
if [ "$SMP" = auto ]; then
  if [ -n "$SLCAN_ARGS" ]; then SMP=1; SMP_WHY="auto: serial CAN (the arm QEMU needs the other host CPU)"
  elif [ "$(nproc)" -lt 2 ]; then SMP=1; SMP_WHY="auto: the host has 1 CPU"
  else
    IDLE=$(idle_cpus)
    if awk -v i="$IDLE" 'BEGIN { exit !(i >= 1.5) }'; then SMP=2; SMP_WHY="auto: $IDLE of $(nproc) host CPUs idle"
    else SMP=1; SMP_WHY="auto: only $IDLE of $(nproc) host CPUs idle (2 spinning vCPUs would compete)"; fi
  fi
else
  SMP_WHY="VM_SMP=$SMP"
fi
case "$SMP" in ''|*[!0-9]*|0) fail "VM_SMP=$SMP: expected auto or a whole number of virtual CPUs, at least 1" ;; esac
if [ "$SMP" -gt 1 ]; then TCG_THREAD=",thread=multi"; else TCG_THREAD=; fi
log "virtual CPUs: $SMP ($SMP_WHY)"

"$HERE/fetch_kernel.sh" "$CACHE" >&2
CACHE=$(cd "$CACHE" && pwd)
WORK=$(mktemp -d)
QPID=
cleanup() {
  if [ -n "$QPID" ]; then kill -9 "$QPID" 2>/dev/null || true; fi
  rm -rf "$WORK"
  if [ -n "${VM_SLCAN_SOCK:-}" ]; then rm -f "$VM_SLCAN_SOCK"; fi
}
trap cleanup EXIT
trap 'log "interrupted; VM stopped"; exit 130' INT TERM HUP
"$HERE/mkinitramfs.sh" "$CACHE" "$WORK/initrd.cpio" "$SCRIPT" "$@"

# The guest CPU must offer the host's FMA/AVX2 or not, exactly: glibc's libm picks its
# sin/cos/exp/... variant by CPU feature (IFUNC), and the FMA variants round differently in
# the last bit, so the VM's plant would otherwise drift from the in-process trace.
if grep -qw fma /proc/cpuinfo && grep -qw avx2 /proc/cpuinfo; then TCG_CPU=max; else TCG_CPU=qemu64; fi

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
# Seconds elapsed since $1, as a whole number, for the bounds.
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%d", b - a }'; }

# ---- which accelerator -----------------------------------------------------------------
BOOT_ID=$(cat /proc/sys/kernel/random/boot_id 2>/dev/null || hostname)
mkdir -p "${VM_ACCEL_CACHE:-$CACHE}"
VERDICT="$(cd "${VM_ACCEL_CACHE:-$CACHE}" && pwd)/accel.$BOOT_ID"
REASON=
case "$ACCEL_MODE" in
  tcg) TRY=tcg; REASON="VM_ACCEL=tcg" ;;
  kvm)
    [ -r "$KVM_DEV" ] && [ -w "$KVM_DEV" ] || fail "VM_ACCEL=kvm but $KVM_DEV cannot be opened read-write"
    TRY=kvm; REASON="VM_ACCEL=kvm" ;;
  auto)
    if ! { [ -r "$KVM_DEV" ] && [ -w "$KVM_DEV" ]; }; then
      TRY=tcg; REASON="$KVM_DEV not usable (absent or no read-write access)"
    elif [ -f "$VERDICT" ] && [ "$(cut -d' ' -f1 "$VERDICT")" = tcg ]; then
      TRY=tcg; REASON="KVM rejected earlier on this machine boot ($(cut -d' ' -f2- "$VERDICT")); cached in $VERDICT"
    else
      TRY=kvm; REASON="$KVM_DEV usable; KVM on probation: guest must announce itself within ${KVM_BOOT_S} s"
    fi ;;
esac

# ---- one VM attempt ---------------------------------------------------------------------
# attempt ACCEL BOOT_BOUND: returns 0 when the VM ran to completion (results or not),
# 2 when the guest did not announce itself within BOOT_BOUND, 1 for any other failure.
attempt() {
  acc=$1; boot_bound=$2
  if [ "$acc" = kvm ]; then ACCEL_ARGS="-accel kvm -cpu host"; else ACCEL_ARGS="-accel tcg$TCG_THREAD -cpu ${VM_CPU:-$TCG_CPU}"; fi
  rm -f "$WORK/console.txt" "$WORK/results.txt"
  if [ -n "$SLCAN_ARGS" ]; then rm -f "$VM_SLCAN_SOCK"; log "serial CAN: guest /dev/ttyS2 on the socket server $VM_SLCAN_SOCK"; fi
  : > "$WORK/console.txt"
  log "booting $(cat "$CACHE/kernel.version") ($ACCEL_ARGS, -smp $SMP); waiting up to ${boot_bound} s for VMGUEST-BOOT on the console"
  T0=$(now)
  # shellcheck disable=SC2086
  qemu-system-x86_64 $ACCEL_ARGS -m 512 -smp "$SMP" -nographic -no-reboot \
    -kernel "$CACHE/vmlinuz" -initrd "$WORK/initrd.cpio" \
    -append "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init mitigations=off nopti $SLCAN_APPEND ${VM_APPEND:-}" \
    -serial file:"$WORK/console.txt" -serial file:"$WORK/results.txt" $SLCAN_ARGS -monitor none \
    -nic none >/dev/null 2>"$WORK/qemu.err" &
  QPID=$!
  phase=boot
  while :; do
    if ! kill -0 "$QPID" 2>/dev/null; then
      wait "$QPID" && qrc=0 || qrc=$?
      QPID=
      # A guest can announce itself, finish and power off between two polls: the console
      # says how far it got, so read it before judging the exit.
      if [ "$phase" = boot ] && grep -q VMGUEST-BOOT "$WORK/console.txt" 2>/dev/null; then
        BOOT_S=$(since "$T0"); phase=ready
        log "guest announced itself after $BOOT_S s under $acc (it had finished by then)"
      fi
      if [ "$phase" = ready ] && grep -q VMGUEST-READY "$WORK/console.txt" 2>/dev/null; then
        READY_AT=$(since "$T0"); phase=run
      fi
      if [ "$phase" = boot ]; then
        log "qemu exited ($qrc) before the guest announced itself: $(head -c 400 "$WORK/qemu.err" | tr '\n' ' ')"
        return 1
      fi
      [ "$qrc" -eq 0 ] || log "qemu exited with $qrc"
      break
    fi
    t=$(elapsed "$T0")
    case "$phase" in
      boot)
        if grep -q VMGUEST-BOOT "$WORK/console.txt" 2>/dev/null; then
          BOOT_S=$(since "$T0"); phase=ready
          log "guest announced itself after $BOOT_S s under $acc; waiting up to ${READY_S} s for VMGUEST-READY (CAN modules, vcan0..2)"
        elif [ "$t" -ge "$boot_bound" ]; then
          kill -9 "$QPID" 2>/dev/null || true; wait "$QPID" 2>/dev/null || true; QPID=
          log "no VMGUEST-BOOT on the console within ${boot_bound} s under $acc (console: $(tail -c 200 "$WORK/console.txt" | tr -cd '[:print:]' | tail -c 120))"
          return 2
        fi ;;
      ready)
        if grep -q VMGUEST-READY "$WORK/console.txt" 2>/dev/null; then
          READY_AT=$(since "$T0"); phase=run
          log "guest ready after $READY_AT s; running the guest script (the whole VM is bounded by VM_TIMEOUT=${TOTAL_S} s)"
        elif [ "$t" -ge $((${boot_bound} + READY_S)) ]; then
          kill -9 "$QPID" 2>/dev/null || true; wait "$QPID" 2>/dev/null || true; QPID=
          log "the guest booted but did not bring up CAN (no VMGUEST-READY) within ${READY_S} s; console in $OUT/vm-console.txt"
          cp "$WORK/console.txt" "$OUT/vm-console.txt" 2>/dev/null || true
          return 1
        fi ;;
      run)
        progress
        if [ "$t" -ge "$TOTAL_S" ]; then
          kill -9 "$QPID" 2>/dev/null || true; wait "$QPID" 2>/dev/null || true; QPID=
          log "the guest script did not finish within VM_TIMEOUT=${TOTAL_S} s (waiting for the results on the second serial port); VM stopped"
          break
        fi ;;
    esac
    sleep 0.2
  done
  RUN_S=$(since "$T0")
  return 0
}

BOOT_S=; READY_AT=; RUN_S=; KVM_PROBE_S=
if [ "$TRY" = kvm ]; then
  P0=$(now)
  if attempt kvm "$KVM_BOOT_S"; then
    rc=0
  else
    rc=$?
  fi
  if [ "$rc" -eq 2 ]; then
    KVM_PROBE_S=$(since "$P0")
    WHY="the KVM guest printed nothing within ${KVM_BOOT_S} s (hung at boot)"
    if [ "$ACCEL_MODE" = kvm ]; then
      printf 'accel none\nreason VM_ACCEL=kvm and %s\nkvm_probe_s %s\n' "$WHY" "$KVM_PROBE_S" > "$OUT/vm-accel.txt"
      fail "KVM rejected: $WHY; VM_ACCEL=kvm forbids the TCG fallback"
    fi
    echo "tcg $WHY ($(date -u +%Y-%m-%dT%H:%M:%SZ))" > "$VERDICT"
    log "KVM rejected: $WHY after ${KVM_PROBE_S} s; restarting under TCG (cached for this machine boot in $VERDICT)"
    ACC=tcg; REASON="KVM rejected: $WHY"
    attempt tcg "$TCG_BOOT_S" || fail "the TCG guest failed too (see above)"
  elif [ "$rc" -ne 0 ]; then
    fail "the KVM run failed (see above)"
  else
    ACC=kvm
    [ "$ACCEL_MODE" = auto ] && echo "kvm guest booted in $BOOT_S s" > "$VERDICT"
    REASON="$REASON; passed: booted in $BOOT_S s"
  fi
else
  ACC=tcg
  attempt tcg "$TCG_BOOT_S" || fail "the TCG guest did not run (see above)"
fi
log "accelerator $ACC: $REASON"
{
  echo "accel $ACC"
  echo "reason $REASON"
  echo "boot_s ${BOOT_S:-nan}"
  echo "ready_s ${READY_AT:-nan}"
  echo "total_s ${RUN_S:-nan}"
  echo "kvm_probe_s ${KVM_PROBE_S:-0}"
  echo "smp $SMP"
  echo "smp_reason $SMP_WHY"
} > "$OUT/vm-accel.txt"

cp "$WORK/console.txt" "$OUT/vm-console.txt" 2>/dev/null || true
if ! grep -q "===VM-RESULTS-END===" "$WORK/results.txt" 2>/dev/null; then
  log "no results from the guest (console in $OUT/vm-console.txt)"
  cat "$WORK/qemu.err" >&2 || true
  exit 1
fi
sed -n '/===VM-RESULTS-BEGIN===/,/===VM-RESULTS-END===/p' "$WORK/results.txt" | sed '1d;$d' | tr -d '\r' | base64 -d | tar -C "$OUT" -xzf -
log "done in $RUN_S s under $ACC; results in $OUT"
grep -q '^rc=0$' "$OUT/guest.log"
