#!/usr/bin/env bash
# Run a semihosting ELF on a QEMU mps2 board and return the guest's exit status.
#   toolchain/qemu-run.sh <mps2-an386|mps2-an385> <image.elf> [extra qemu args]
# -icount shift=0: one instruction = 1 ns of virtual time, deterministic; SysTick then counts
# instructions (DWT CYCCNT reads 0 under QEMU).
set -euo pipefail
board=$1; elf=$2; shift 2
exec timeout --foreground "${QEMU_TIMEOUT:-300}" qemu-system-arm -M "$board" -nographic -monitor none \
  -serial none -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" "$@"
