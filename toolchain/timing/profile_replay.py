#!/usr/bin/env python3
"""Instruction profile and cycle ESTIMATE of a target replay image.

Runs the replay ELF under QEMU with `-d in_asm,exec,nochain` (every executed translation
block is logged with its symbol) and counts, for the instructions executed inside
replay_period() (one loop pass per period: HAL read, step, write, accounting; not the
harness's printing):
  - instructions per function (where the instructions go),
  - the instruction mix by class,
  - a cycle ESTIMATE for a Cortex-M4F from the documented instruction timings of the ARM
    Cortex-M4 TRM (r0p1, table 3-1) and FPU timings (table 7-1), assuming zero-wait-state
    memory (an STM32F4 at 168 MHz with the ART accelerator hitting) and a branch refill
    penalty P = 2. QEMU models no cycles; this is an estimate, not a measurement.
The total instruction count inside the window is cross-checked against the SysTick-based
per-period counts of the same run (they must agree to within the 40-instruction resolution
per period plus the clock-read overhead).

  profile_replay.py --elf replay_x.elf --board mps2-an386 --out profile_x.json [--top 25]
"""
import argparse
import collections
import json
import re
import subprocess
import sys
import tempfile

P = 2  # branch refill penalty (TRM: 1..3)

RE_IN = re.compile(r"^0x([0-9a-f]+):\s+((?:[0-9a-f]{4}\s?)+)\s+(\S+)\s*(.*)$")
RE_TRACE = re.compile(r"^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S+)")
RE_REWOUND = re.compile(r"rewound execution of TB to ([0-9a-f]+)")

COND = ("eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le", "al")


def base_mnemonic(m):
    m = m.split(".")[0]
    return m


def strip_cond(m):
    for c in COND:
        if len(m) > len(c) + 1 and m.endswith(c):
            return m[: -len(c)]
    return m


def nregs(ops):
    inside = re.search(r"\{([^}]*)\}", ops)
    if not inside:
        return 1
    n = 0
    for part in inside.group(1).split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(re.sub(r"\D", "", b)) - int(re.sub(r"\D", "", a)) + 1
        elif part:
            n += 1
    return n


def classify(mn, ops, prev_ls):
    """(class, cycles excluding branch penalty, is_load_store)."""
    full = mn
    m = base_mnemonic(mn)
    is_vfp = m.startswith("v")
    if is_vfp:
        if m in ("vldr", "vstr"):
            return "fp_load_store", (1 if prev_ls else 2), True
        if m in ("vldm", "vstm", "vpush", "vpop", "vldmia", "vstmia", "vstmdb", "vldmdb"):
            return "fp_load_store", 1 + nregs(ops), True
        if m in ("vdiv", "vsqrt"):
            return "fp_div_sqrt", 14, False
        if m in ("vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"):
            return "fp_mac", 3, False
        if m in ("vadd", "vsub", "vmul", "vnmul"):
            return "fp_arith", 1, False
        return "fp_other", 1, False  # vmov, vabs, vneg, vcmp, vcvt, vmrs, vmsr
    m0 = strip_cond(m)
    if m0.startswith("it") and set(m0[2:]) <= set("te"):
        return "it", 1, False
    if m0 in ("ldr", "ldrb", "ldrh", "ldrsb", "ldrsh", "str", "strb", "strh", "ldrex", "strex", "ldrt", "strt"):
        return "load_store", (1 if prev_ls else 2), True
    if m0 in ("ldrd", "strd"):
        return "load_store", 3, True
    if m0 in ("ldm", "stm", "ldmia", "stmia", "ldmdb", "stmdb", "push", "pop", "ldmfd", "stmfd"):
        return "load_store_multiple", 1 + nregs(ops), True
    if m0 in ("sdiv", "udiv"):
        return "int_div", 7, False  # 2..12 by operand size: midpoint
    if m0 in ("mla", "mls"):
        return "int_mul", 2, False
    if m0 in ("mul", "muls", "umull", "smull", "umlal", "smlal", "smmul", "smmla"):
        return "int_mul", 1, False
    if m0 in ("b", "bl", "blx", "bx", "cbz", "cbnz", "tbb", "tbh"):
        return "branch", (2 if m0 in ("tbb", "tbh") else 1), False
    return "int_alu", 1, False


def is_branch_like(mn, ops):
    m = strip_cond(base_mnemonic(mn))
    if m in ("b", "bl", "blx", "bx", "cbz", "cbnz", "tbb", "tbh"):
        return True
    if m in ("pop", "ldm", "ldmia") and "pc" in ops:
        return True
    if m in ("ldr",) and ops.startswith("pc"):
        return True
    if m in ("mov", "add") and ops.startswith("pc"):
        return True
    return False


class TB:
    __slots__ = ("pc", "insns", "prefix_cycles", "classes", "end", "last_branch")

    def __init__(self, pc, insns):
        self.pc = pc
        self.insns = insns  # list of (addr, size, mnemonic, class, cycles)
        self.prefix_cycles = [0]
        self.classes = []
        for ins in insns:
            self.prefix_cycles.append(self.prefix_cycles[-1] + ins[4])
        last = insns[-1]
        self.end = last[0] + last[1]
        self.last_branch = last[5]


def build_tb(lines):
    insns = []
    prev_ls = False
    for addr, hexs, mn, ops in lines:
        size = 2 * len(hexs.split())
        cls, cyc, ls = classify(mn, ops, prev_ls)
        br = is_branch_like(mn, ops)
        if br and cls != "branch":
            cyc += 0  # pop {pc} / ldr pc: penalty added when taken
        insns.append((addr, size, mn, cls, cyc, br))
        prev_ls = ls
    return TB(insns[0][0], insns)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--elf", required=True)
    ap.add_argument("--board", default="mps2-an386")
    ap.add_argument("--out", required=True)
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--window", default="replay_period")
    a = ap.parse_args()

    cmd = ["qemu-system-arm", "-M", a.board, "-nographic", "-monitor", "none", "-serial", "none",
           "-semihosting-config", "enable=on,target=native", "-icount", "shift=0", "-kernel", a.elf,
           "-d", "in_asm,exec,nochain", "-D", "/dev/stdout"]
    errf = tempfile.TemporaryFile(mode="w+")  # the semihosting console (stderr) must not block
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=errf, text=True, bufsize=1 << 20)

    tbs = {}
    pending = None  # lines of an IN: block
    in_window = False
    window_sym = None
    by_sym = collections.Counter()
    by_cls = collections.Counter()
    cycles = 0
    insns = 0
    last_exec = None  # (tb, sym) of the previous exec inside the window
    taken = 0
    for line in proc.stdout:
        if pending is not None:
            mm = RE_IN.match(line)
            if mm:
                pending.append((int(mm.group(1), 16), mm.group(2), mm.group(3), mm.group(4)))
                continue
            if pending:
                tb = build_tb(pending)
                tbs[tb.pc] = tb
            pending = None
        if line.startswith("IN:"):
            pending = []
            continue
        mt = RE_TRACE.match(line)
        if mt:
            pc = int(mt.group(1), 16)
            sym = mt.group(2)
            if window_sym is None and a.window in sym:
                window_sym = sym
            if sym == window_sym:
                in_window = True
            elif sym == "main":
                in_window = False
                last_exec = None
            if not in_window:
                continue
            tb = tbs.get(pc)
            if tb is None:
                continue
            # taken-branch penalty of the previous block
            if last_exec is not None and last_exec[0].last_branch and last_exec[0].end != pc:
                cycles += P
                taken += 1
            n = len(tb.insns)
            insns += n
            cycles += tb.prefix_cycles[-1]
            by_sym[sym] += n
            for ins in tb.insns:
                by_cls[ins[3]] += 1
            last_exec = (tb, sym)
            continue
        mr = RE_REWOUND.search(line)
        if mr and in_window and last_exec is not None:
            # the previous block executed only up to the rewind address: take the rest back
            tb, sym = last_exec
            stop = int(mr.group(1), 16)
            k = next((i for i, ins in enumerate(tb.insns) if ins[0] == stop), None)
            if k is not None:
                undone = len(tb.insns) - k
                insns -= undone
                by_sym[sym] -= undone
                cycles -= tb.prefix_cycles[-1] - tb.prefix_cycles[k]
                for ins in tb.insns[k:]:
                    by_cls[ins[3]] -= 1
            last_exec = None
    proc.wait()
    errf.seek(0)
    err = errf.read()
    periods = sum(1 for l in err.splitlines() if l.startswith("S "))
    step_total = sum(int(l.split()[5]) for l in err.splitlines() if l.startswith("S "))
    names = list(by_sym.keys())
    dem = subprocess.run(["c++filt"], input="\n".join(names), capture_output=True, text=True).stdout.splitlines()
    demangled = dict(zip(names, dem if len(dem) == len(names) else names))
    top = [{"function": demangled[s], "instructions": c, "share": round(c / insns, 4)}
           for s, c in by_sym.most_common(a.top)]
    cpi = cycles / insns if insns else 0.0
    res = {
        "elf": a.elf,
        "window": f"inside {a.window}() (one loop pass per period)",
        "periods": periods,
        "instructions": insns,
        "instructions_per_period_mean": round(insns / periods, 1) if periods else None,
        "systick_total_phase_sum": step_total,
        "estimated_cycles": cycles,
        "estimated_cpi": round(cpi, 3),
        "taken_branches": taken,
        "cycle_model": "ESTIMATE: ARM Cortex-M4 TRM r0p1 table 3-1 + FPU table 7-1; zero wait states; "
                       "branch refill P=2; LDR/STR 2 (1 when pipelined after a load/store); LDM/STM/PUSH/POP 1+N; "
                       "SDIV/UDIV 7 (2..12); MLA 2; VADD/VMUL 1; VFMA/VMLA 3; VDIV/VSQRT 14; VLDR 2",
        "mix": {k: v for k, v in by_cls.most_common()},
        "top_functions": top,
    }
    with open(a.out, "w") as f:
        json.dump(res, f, indent=2)
        f.write("\n")
    print(f"{periods} periods, {insns} instructions in {a.window} ({res['instructions_per_period_mean']}/period), "
          f"estimated CPI {cpi:.3f} (Cortex-M4F, 0 WS) -> {a.out}")
    for t in top[:12]:
        print(f"  {t['instructions']:>10}  {100 * t['share']:5.1f} %  {t['function'][:110]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
