#!/bin/sh
# The VM runner's accelerator watchdog (sim_host/vm/run_vm.sh) against a hanging KVM.
#   vm_accel_test.sh SOURCE_DIR KERNEL_CACHE WORK_DIR
# A fake qemu-system-x86_64 earlier on PATH never prints anything when asked for
# `-accel kvm` (what a broken /dev/kvm does: the guest hangs in the firmware). Under TCG it
# runs the real QEMU (case 1: the real guest boots and runs a script) or plays a guest that
# answers at once (cases 2-5, to keep the test short). A writable regular file stands in for
# /dev/kvm so the probe happens on machines without one.
#   1 auto, no verdict yet: KVM rejected within VM_KVM_BOOT_S + 3 s, the real TCG guest runs
#     the script, vm-accel.txt says tcg and why, no qemu is left behind.
#   2 auto again: the cached verdict skips KVM altogether.
#   3 VM_ACCEL=kvm: fails within the bound, no fallback, says so.
#   4 VM_ACCEL=tcg: never starts a KVM guest.
#   4b a guest that announces itself, delivers its results and exits between two of the
#      runner's polls: a finished run, not "exited before the guest announced itself".
#   5 a guest that hangs under TCG too: fails within VM_BOOT_S + 3 s and names the wait.
#   6 a bad VM_ACCEL value: refused with a message.
set -eu
SRC=$1; CACHE=$2; W=$3
RUN_VM="$SRC/sim_host/vm/run_vm.sh"
REAL_QEMU=$(command -v qemu-system-x86_64) || { echo "FAIL: qemu-system-x86_64 not installed"; exit 1; }
rm -rf "$W"; mkdir -p "$W/bin"
export FAKE_LOG="$W/qemu-calls.log" REAL_QEMU
: > "$FAKE_LOG"
cat > "$W/bin/qemu-system-x86_64" <<'FAKE'
#!/bin/sh
# Fake QEMU: logs each call; hangs silently under KVM; under TCG real or simulated.
echo "$$ $*" >> "$FAKE_LOG"
case " $* " in
  *" -accel kvm "*) exec sleep 3600 ;;
esac
[ "${FAKE_TCG:-real}" = real ] && exec "$REAL_QEMU" "$@"
[ "${FAKE_TCG}" = hang ] && exec sleep 3600
# simulated guest: announce, get ready, deliver a result archive on the second serial port
# (FAKE_TCG=late: all of it only after 0.3 s, then exit at once, i.e. between two of the
# runner's 0.2 s polls, so the runner first sees a QEMU that has already exited)
n=0; prev=
for a in "$@"; do
  if [ "$prev" = -serial ]; then n=$((n + 1)); eval "S$n=\${a#file:}"; fi
  prev=$a
done
d=$(mktemp -d); echo "simulated guest" > "$d/guest.log"; echo "rc=0" >> "$d/guest.log"
printf 'VMGUEST-BOOT\nVMGUEST-READY sim\n' > "$d/console"
{ echo "===VM-RESULTS-BEGIN==="; tar -C "$d" -czf - guest.log | base64; echo "===VM-RESULTS-END==="; } > "$d/results"
[ "${FAKE_TCG}" = late ] && sleep 0.3
cat "$d/results" > "$S2"; cat "$d/console" > "$S1"
rm -rf "$d"
FAKE
chmod +x "$W/bin/qemu-system-x86_64"
: > "$W/fake-kvm"
echo 'echo guest-script-ran' > "$W/guest.sh"
export PATH="$W/bin:$PATH" VM_KVM_DEV="$W/fake-kvm" VM_ACCEL_CACHE="$W/verdicts" VM_KVM_BOOT_S=4
fails=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fails=$((fails + 1)); }
kvm_calls() { grep -c -- '-accel kvm' "$FAKE_LOG" || true; }
field() { sed -n "s/^$2 //p" "$1/vm-accel.txt" 2>/dev/null; }
run() {  # run CASE: run_vm.sh into $W/CASE; sets RC and WALL
  t0=$(date +%s.%N)
  if timeout 600 "$RUN_VM" "$CACHE" "$W/$1" "$W/guest.sh" > "$W/$1.out" 2>&1; then RC=0; else RC=$?; fi
  WALL=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  sed 's/^/     | /' "$W/$1.out"
}

echo "== 1: auto, hanging KVM, real TCG guest"
FAKE_TCG=real run c1
probe=$(field "$W/c1" kvm_probe_s)
[ "$RC" -eq 0 ] && ok "run succeeded after the fallback (wall $WALL s)" || bad "run failed (rc $RC)"
grep -q "KVM rejected" "$W/c1.out" && ok "log says KVM was rejected" || bad "no 'KVM rejected' in the log"
[ "$(field "$W/c1" accel)" = tcg ] && ok "vm-accel.txt: accel tcg, reason '$(field "$W/c1" reason)'" || bad "vm-accel.txt does not say tcg"
awk -v p="${probe:-999}" 'BEGIN { exit !(p <= 4 + 3) }' && ok "KVM given up after $probe s (bound 4 + 3 s)" || bad "KVM probe took ${probe:-?} s"
grep -q guest-script-ran "$W/c1/guest.log" 2>/dev/null && ok "the guest script ran under TCG" || bad "guest.log lacks the script's output"
sleep 0.5
left=
for p in $(cut -d' ' -f1 "$FAKE_LOG"); do kill -0 "$p" 2>/dev/null && left="$left $p"; done
[ -z "$left" ] && ok "no qemu left behind" || bad "qemu processes left behind:$left"

echo "== 2: auto again, verdict cached"
before=$(kvm_calls)
FAKE_TCG=sim run c2
[ "$RC" -eq 0 ] && ok "run succeeded (wall $WALL s)" || bad "run failed (rc $RC)"
[ "$(kvm_calls)" = "$before" ] && ok "no KVM guest started" || bad "KVM was tried again despite the verdict"
field "$W/c2" reason | grep -q cached && ok "reason: $(field "$W/c2" reason)" || bad "reason does not mention the cached verdict"

echo "== 3: VM_ACCEL=kvm, hanging KVM"
VM_ACCEL=kvm FAKE_TCG=sim run c3
[ "$RC" -ne 0 ] && ok "refused (rc $RC) after $WALL s" || bad "forced KVM on a hanging accelerator reported success"
grep -q "forbids the TCG fallback" "$W/c3.out" && ok "says the fallback is forbidden" || bad "no reason given"
awk -v w="$WALL" 'BEGIN { exit !(w <= 4 + 30) }' && ok "within the bound" || bad "took $WALL s"

echo "== 4: VM_ACCEL=tcg"
rm -rf "$W/verdicts"; before=$(kvm_calls)
VM_ACCEL=tcg FAKE_TCG=sim run c4
[ "$RC" -eq 0 ] && ok "run succeeded" || bad "run failed (rc $RC)"
[ "$(kvm_calls)" = "$before" ] && ok "no KVM guest started" || bad "VM_ACCEL=tcg started a KVM guest"
[ "$(field "$W/c4" accel)" = tcg ] && ok "vm-accel.txt: accel tcg" || bad "vm-accel.txt does not say tcg"

echo "== 4b: a guest that boots, delivers and exits between two polls"
VM_ACCEL=tcg FAKE_TCG=late run c4b
[ "$RC" -eq 0 ] && ok "run succeeded (wall $WALL s)" || bad "run failed (rc $RC): a finished guest taken for one that never booted"
grep -q "simulated guest" "$W/c4b/guest.log" 2>/dev/null && ok "its results were unpacked" || bad "its results were not unpacked"

echo "== 5: TCG guest that never boots"
VM_ACCEL=tcg VM_BOOT_S=3 FAKE_TCG=hang run c5
[ "$RC" -ne 0 ] && ok "failed (rc $RC) after $WALL s" || bad "a hung TCG guest reported success"
grep -q "no VMGUEST-BOOT on the console within 3 s under tcg" "$W/c5.out" && ok "names what it waited for" || bad "the message does not say what was awaited"
awk -v w="$WALL" 'BEGIN { exit !(w <= 3 + 30) }' && ok "within the bound" || bad "took $WALL s"

echo "== 6: bad VM_ACCEL"
VM_ACCEL=hvf run c6
[ "$RC" -ne 0 ] && grep -q "expected auto, kvm or tcg" "$W/c6.out" && ok "refused with a message" || bad "VM_ACCEL=hvf accepted"

for p in $(cut -d' ' -f1 "$FAKE_LOG"); do kill -9 "$p" 2>/dev/null || true; done
[ "$fails" -eq 0 ] && echo "vm_accel_test: all passed" || echo "vm_accel_test: $fails failed"
[ "$fails" -eq 0 ]
