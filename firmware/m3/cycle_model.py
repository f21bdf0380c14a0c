#!/usr/bin/env python3
"""Cycle estimate of the protocol work of one control cycle on the Due.

Inputs: the instruction counts of m3/cycles.c under QEMU -icount (one line
per operation, "  op_<name> <instructions>  <what>"), QEMU's execution trace
of the same image run once per operation (-singlestep -d exec,cpu,nochain:
the PC and the registers before every instruction), and the image's
disassembly (objdump -d). For each operation the trace gives every
instruction executed, whether it branched, and the address of every load
and store; the counts of the trace must equal -icount's.

The cycles come from two models of the SAM3X8E at 84 MHz, whose flash needs
FWS = 4 wait states (a read takes FWS + 1 cycles):

  core     Cortex-M3 cycles per instruction at zero wait states (Cortex-M3
           TRM, ARM DDI 0337, "Instruction timings", the table and the
           notes on pairing load and store instructions that follow it):
           1; single loads and stores 2; LDM/STM/PUSH/POP 1 + N; LDRD/STRD
           3; a taken branch 1 + P; MLA/MLS 2, long multiplies 5, divides
           12; an instruction whose IT condition fails 1; an unaligned
           access one cycle more per extra bus word. The notes add:
           "STR Rx,[Ry,#imm] is always one cycle" (the write buffer takes
           the data; with no writeback, register offset or PC base), except
           in the worst case, where the write buffer is full and it takes
           2; a load or store after a single load (LDR, LDRB, ...) whose
           result does not form its address is one cycle less ("LDR [any]
           are pipelined when possible"; nothing is pipelined after a
           store, nor around LDRD/STRD); any load or store whose address
           uses the result of the data operation just before it one cycle
           more ("no forwarding path"); LDR PC,[any] is 2 + 3 ("at least
           five cycles"), TBB/TBH 2 for the load + 1 for the add + 3 ("at
           least six cycles"); LDR Rx,[PC,#imm] one cycle more in the worst
           case ("might add a cycle because of contention with the fetch
           unit"). P, the pipeline refill of other branches, POP with PC
           among them (1 + N + P), is 1 to 3 cycles (TRM): 2 in the
           realistic model, 3 in the worst case.
  flash    the Enhanced Embedded Flash Controller (SAM3X/SAM3A datasheet,
           EEFC, "Read Operations"): the flash is read 128 bits (one
           16-byte line) at a time in FWS + 1 cycles. Realistic: two
           128-bit code buffers, the line being executed and the next one,
           prefetched as soon as the core enters a line (sequential code
           optimisation), so a sequential line change stalls only until
           that prefetch is done (FWS cycles after it started, as a demand
           fetch stalls FWS cycles) and a jump to a line in neither buffer
           stalls FWS cycles; one 128-bit data buffer, so a flash data read
           (literal pool, const table, TBB/TBH table) stalls FWS cycles
           unless it is in the line of the previous flash data read. Worst
           case: no buffer helps: every change of code line, every taken
           branch and every flash data read stalls FWS cycles.

Addresses below 0x20000000 (the Cortex-M code region, the flash on the Due)
are flash; the rest (SRAM, 0x20000000 up) has no wait states. Code copied
to SRAM (section .ramfunc, at 0x2007xxxx on the Due) is fetched over the
core's System bus, the bus of its data accesses to SRAM, instead of the
ICode bus (Cortex-M3 TRM, "Bus interfaces"): no flash wait states, but

  sram     data accesses have priority over instruction fetches on the
           System bus, so a fetch cannot overlap them: every bus transfer
           of a load or store (each word of LDM/STM/PUSH/POP, two of
           LDRD/STRD, one more per extra word of an unaligned access) made
           by an instruction fetched from SRAM costs one more cycle, as if
           the fetch unit always needed the bus in that cycle (its 3-word
           buffer hides none of them: conservative). The System bus
           registers instruction fetches (one cycle of latency more than on
           ICode), so an instruction reached by a taken branch in SRAM costs
           one more cycle. Worst case, in addition: fetches cannot go
           back to back, so every 32-bit instruction fetched from SRAM
           costs one more cycle. Flash code reached from SRAM code (a
           return) finds neither code buffer of the flash controller
           holding its line.
"""

import argparse
import re
import subprocess
import sys
from dataclasses import dataclass, field

FLASH_END = 0x20000000
LINE = 16  # bytes per flash read: 128 bits

REG = {f"r{i}": i for i in range(13)}
REG.update({"sb": 9, "sl": 10, "fp": 11, "ip": 12, "sp": 13, "lr": 14, "pc": 15})
COND = ("eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt",
        "gt", "le", "al")
LOADS = {"ldr": 4, "ldrb": 1, "ldrh": 2, "ldrsb": 1, "ldrsh": 2, "ldrex": 4}
STORES = {"str": 4, "strb": 1, "strh": 2}
DATA_OPS = {"add", "adc", "sub", "sbc", "rsb", "and", "orr", "orn", "eor", "bic", "mvn", "mov",
            "lsl", "lsr", "asr", "ror", "rrx", "mul", "mla", "mls", "cmp", "cmn", "tst", "teq",
            "uxtb", "uxth", "sxtb", "sxth", "ubfx", "sbfx", "bfi", "bfc", "clz", "rev", "rev16",
            "revsh", "neg", "movw", "movt", "adr", "rbit", "ssat", "usat"}
MULTIPLE = ("ldm", "ldmia", "ldmfd", "ldmdb", "stm", "stmia", "stmdb", "stmea")
# Not data operations: no register result that a later address could wait for.
NOT_DATA = {"cmp", "cmn", "tst", "teq", "it", "nop", "b", "bl", "bx", "blx", "cbz", "cbnz",
            "tbb", "tbh", "ldrd", "strd", "push", "pop", "dmb", "dsb", "isb", "wfi", "wfe",
            "bkpt", "svc", "cpsid", "cpsie", "msr"} | set(MULTIPLE) | set(LOADS) | set(STORES)
# STR Rt, [Rn] or [Rn, #imm]: an immediate offset, no writeback
STORE_IMM = re.compile(r"^\w+, \[\w+(?:, #-?\w+)?\]$")
BASES = sorted(
    set(LOADS) | set(STORES)
    | {"ldrd", "strd", "ldm", "ldmia", "ldmdb", "ldmfd", "stm", "stmia", "stmdb", "stmea",
       "push", "pop", "b", "bl", "bx", "blx", "cbz", "cbnz", "tbb", "tbh", "mla", "mls",
       "umull", "smull", "umlal", "smlal", "udiv", "sdiv", "mov", "add"},
    key=len, reverse=True)


@dataclass
class Insn:
    """One instruction executed, as the models need it."""

    pc: int
    size: int
    core: int  # cycles at zero wait states, refills not included
    taken: bool  # the flow does not continue at pc + size
    after_jump: bool  # reached by a taken branch
    single: bool  # a single load or store that executed
    bus_words: int  # data transfers on the bus (words), 0 if none
    flash_reads: list = field(default_factory=list)  # data addresses read from flash
    addr_regs: set = field(default_factory=set)  # registers forming its address
    loaded: set = field(default_factory=set)  # registers it loads
    load: bool = False  # a single load (LDR, LDRB, ...) that executed
    store_imm: bool = False  # a single store with an immediate offset, no writeback
    written: set = field(default_factory=set)  # registers a data operation wrote
    refill: int = 0  # the least pipeline refill when it branches (blocking operations)
    pc_literal: bool = False  # a load relative to the PC


class ModelError(Exception):
    """The inputs do not fit together; the message says how."""


def base_mnemonic(mnem):
    """('ldrb', 'ls') from 'ldrbls.w': the operation and its condition."""
    m = mnem.split(".")[0]
    if m.startswith("it"):
        return "it", ""
    for b in BASES:
        if m == b:
            return b, ""
        if m.startswith(b) and m[len(b):] in COND:
            return b, m[len(b):]
    # a data operation in an IT block: 'lsreq', 'eorne', 'addseq'
    if m[-2:] in COND and (m[:-2] in DATA_OPS or m[:-3] in DATA_OPS and m[-3] == "s"):
        return m[:-2], m[-2:]
    return m, ""


def cond_holds(cond, xpsr):
    n, z, c, v = (xpsr >> 31) & 1, (xpsr >> 30) & 1, (xpsr >> 29) & 1, (xpsr >> 28) & 1
    return {
        "": True, "al": True, "eq": z, "ne": not z, "cs": c, "hs": c, "cc": not c, "lo": not c,
        "mi": n, "pl": not n, "vs": v, "vc": not v, "hi": c and not z, "ls": (not c) or z,
        "ge": n == v, "lt": n != v, "gt": (not z) and n == v, "le": z or n != v,
    }[cond]


def disassemble(objdump, elf):
    """{address: (size, mnemonic, operands, comment)} and {symbol: address}."""
    out = subprocess.run([objdump, "-d", elf], check=True, capture_output=True,
                         text=True).stdout
    insns, syms = {}, {}
    ins_re = re.compile(r"^\s*([0-9a-f]+):\t([0-9a-f]{4}(?: [0-9a-f]{4})?)\s*\t(\S+)\t?([^@;]*)(.*)$")
    sym_re = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")
    for line in out.splitlines():
        m = ins_re.match(line)
        if m:
            insns[int(m.group(1), 16)] = (len(m.group(2).split()) * 2, m.group(3),
                                          m.group(4).strip(), m.group(5))
            continue
        m = sym_re.match(line)
        if m:
            syms[m.group(2)] = int(m.group(1), 16)
    return insns, syms


def read_trace(path):
    """Yields (pc, registers r0-r15, xpsr) before each instruction executed."""
    pc, regs = None, {}
    with open(path, encoding="ascii", errors="replace") as f:
        for line in f:
            if line.startswith("Trace "):
                pc = int(line.split("[", 1)[1].split("/")[1], 16)
                regs = {}
            elif line.startswith("R") and pc is not None:
                for tok in line.split():
                    name, val = tok.split("=")
                    regs[int(name[1:])] = int(val, 16)
            elif line.startswith("XPSR=") and pc is not None:
                yield pc, [regs[i] for i in range(16)], int(line[5:13], 16)
                pc = None


def windows(trace, starts):
    """{name: [(pc, regs, xpsr), ...]} from the entry of the last call of each
    function named in starts to its return, and the record after the return
    (in the caller)."""
    by_addr = {a: n for n, a in starts.items()}
    found, cur, end = {}, None, None
    for rec in trace:
        pc = rec[0]
        if cur is None:
            if pc in by_addr:
                cur, end = by_addr[pc], rec[1][14] & ~1
                found[cur] = [rec]
        elif pc == end:
            found[cur].append(rec)
            cur = None
        else:
            found[cur].append(rec)
    missing = [n for n in starts if n not in found]
    if missing or cur is not None:
        raise ModelError(f"the trace lacks a complete call of {missing or [cur]}: was the image "
                         "run with the argument 'trace'?")
    return found


def reg_value(name, pc, regs):
    r = REG[name]
    return (pc + 4) if r == 15 else regs[r]


def reg_list(ops):
    inside = ops[ops.index("{") + 1:ops.index("}")]
    out = []
    for part in inside.split(","):
        part = part.strip()
        if "-" in part:
            lo, hi = (REG[x.strip()] for x in part.split("-"))
            out.extend(range(lo, hi + 1))
        else:
            out.append(REG[part])
    return out


def accesses(base, ops, comment, pc, regs):
    """[(address, size, is_load)] of the instruction, and the registers loaded."""
    if base in ("push", "pop"):
        regs_l = reg_list(ops)
        n = len(regs_l)
        sp = regs[13]
        if base == "push":
            return [(sp - 4 * n + 4 * k, 4, False) for k in range(n)], []
        return [(sp + 4 * k, 4, True) for k in range(n)], regs_l
    if base in ("ldm", "ldmia", "ldmfd", "ldmdb", "stm", "stmia", "stmdb", "stmea"):
        rn = REG[ops.split(",")[0].strip().rstrip("!")]
        regs_l = reg_list(ops)
        n = len(regs_l)
        start = regs[rn] - 4 * n if base.endswith("db") else regs[rn]
        load = base.startswith("ldm")
        return [(start + 4 * k, 4, load) for k in range(n)], regs_l if load else []
    if base in ("tbb", "tbh"):
        m = re.match(r"\[(\w+), (\w+)(?:, lsl #1)?\]", ops)
        addr = reg_value(m.group(1), pc, regs) + reg_value(m.group(2), pc, regs) * (
            2 if base == "tbh" else 1)
        return [(addr, 2 if base == "tbh" else 1, True)], []
    if base in LOADS or base in STORES or base in ("ldrd", "strd"):
        load = base.startswith("ldr")
        dests = [REG[x.strip()] for x in ops.split("[")[0].split(",") if x.strip()]
        size = 4 if base in ("ldrd", "strd") else (LOADS.get(base) or STORES[base])
        lit = re.search(r"\(([0-9a-f]+) <", comment)
        if lit and "[pc" in ops:
            addr = int(lit.group(1), 16)
        else:
            m = re.match(r"\[(\w+)(?:, (#-?\w+|\w+)(?:, lsl #(\d))?)?\](!?)(?:, #-?\w+)?$",
                         ops[ops.index("["):])
            if not m:
                raise ModelError(f"cannot read the address of '{base} {ops}' at {pc:#x}")
            addr = reg_value(m.group(1), pc, regs)
            if "[pc" in ops:
                addr &= ~3
            off = m.group(2)
            if off is not None and not ops[ops.index("]") + 1:].startswith(","):
                if off.startswith("#"):
                    addr += int(off[1:], 0)
                else:
                    addr += reg_value(off, pc, regs) << int(m.group(3) or 0)
            addr &= 0xFFFFFFFF
        if base in ("ldrd", "strd"):
            return [(addr, 4, load), (addr + 4, 4, load)], dests if load else []
        return [(addr, size, load)], dests if load else []
    return [], []


def classify(win, insns):
    """The Insn records of one window of the trace."""
    out = []
    after_jump = True  # the window starts at a call
    for k in range(len(win) - 1):
        pc, regs, xpsr = win[k]
        nxt = win[k + 1][0]
        if pc not in insns:
            raise ModelError(f"no instruction at {pc:#x} in the disassembly")
        size, mnem, ops, comment = insns[pc]
        base, cond = base_mnemonic(mnem)
        taken = nxt != pc + size
        executes = cond_holds(cond, xpsr) if base != "b" else True
        acc, loaded = ([], []) if not executes else accesses(base, ops, comment, pc, regs)
        single = base in LOADS or base in STORES
        writes_pc = 15 in loaded or (base in ("mov", "add") and ops.startswith("pc"))
        if taken and not (base in ("b", "bl", "bx", "blx", "cbz", "cbnz", "tbb", "tbh")
                          or writes_pc):
            raise ModelError(f"'{mnem} {ops}' at {pc:#x} changed the flow to {nxt:#x}")
        if not executes:
            core = 1
        elif base in ("push", "pop", "ldm", "ldmia", "ldmfd", "ldmdb", "stm", "stmia", "stmdb",
                      "stmea"):
            core = 1 + len(acc)
        elif base in ("ldrd", "strd"):
            core = 3
        elif base in ("tbb", "tbh"):
            core = 3  # the load 2, the add 1 (TRM: "at least six cycles" with the refill)
        elif single:
            core = 2
        elif base in ("mla", "mls"):
            core = 2
        elif base in ("umull", "smull", "umlal", "smlal"):
            core = 5
        elif base in ("udiv", "sdiv"):
            core = 12
        else:
            core = 1
        # unaligned: one more bus transfer per extra word touched
        for addr, sz, _ in acc:
            core += ((addr + sz - 1) >> 2) - (addr >> 2)
        flash_reads = [a for a, _, load in acc if load and a < FLASH_END]
        if any(a < FLASH_END for a, _, load in acc if not load):
            raise ModelError(f"'{mnem} {ops}' at {pc:#x} writes to flash")
        addr_regs = set()
        if base in ("push", "pop"):
            addr_regs = {13}
        elif base in MULTIPLE:
            addr_regs = {REG[ops.split(",")[0].strip().rstrip("!")]}
        elif "[" in ops and (single or base in ("ldrd", "strd", "tbb", "tbh")):
            addr_regs = {REG[x.strip()] for x in re.findall(r"\b(r\d+|sb|sl|fp|ip|sp|lr)\b",
                                                              ops[ops.index("["):])}
        bus_words = sum(1 + ((addr + sz - 1) >> 2) - (addr >> 2) for addr, sz, _ in acc)
        written = set()
        if executes and base not in NOT_DATA and not acc:
            dests = ops.split(",")[:2 if base in ("umull", "smull", "umlal", "smlal") else 1]
            written = {REG[d.strip()] for d in dests if d.strip() in REG}
        out.append(Insn(pc, size, core, taken, after_jump, single and executes, bus_words,
                        flash_reads, addr_regs, set(loaded),
                        load=executes and base in LOADS,
                        store_imm=executes and base in STORES and bool(STORE_IMM.match(ops)),
                        written=written,
                        refill=3 if base in ("tbb", "tbh") or 15 in loaded and single else 0,
                        pc_literal=executes and single and "[pc" in ops))
        after_jump = taken
    return out


def model(ins, fws, p, realistic):
    """(cycles, flash code stall cycles, flash data stall cycles, cycles of
    each instruction, System bus cycles of SRAM code) of one operation."""
    t = 0
    each = []
    cur = nxt = dline = prev_line = None
    nxt_ready = 0
    stalls_code = stalls_data = stalls_sram = 0
    prev = None
    for x in ins:
        t0 = t
        if x.pc >= FLASH_END:
            # fetched from SRAM over the System bus: its data transfers hold
            # the fetch up, a jump's target takes the registered fetch's
            # extra cycle, and (worst case) no back-to-back fetches
            sram = x.bus_words + (1 if x.after_jump else 0)
            if not realistic and x.size == 4:
                sram += 1
            t += sram
            stalls_sram += sram
            cur = nxt = prev_line = None  # the flash code buffers are not refilled
            lines = []
        else:
            # instruction fetch from flash, one 128-bit line or two
            lines = sorted({x.pc // LINE, (x.pc + x.size - 1) // LINE})
        for i, line in enumerate(lines):
            if realistic:
                if line == cur:
                    continue
                s = max(0, nxt_ready - t) if line == nxt else fws
                t += s
                stalls_code += s
                # the prefetch of the next line starts now and, like a
                # demand fetch (FWS stall cycles, the read's last cycle
                # overlapping the instruction's own), costs FWS cycles:
                # so that no stall remains at FWS = 0
                cur, nxt, nxt_ready = line, line + 1, t + fws
            else:
                if line != prev_line or (i == 0 and x.after_jump):
                    t += fws
                    stalls_code += fws
                prev_line = line
        # data reads from flash
        for addr in x.flash_reads:
            line = addr // LINE
            if realistic and line == dline:
                continue
            t += fws
            stalls_data += fws
            dline = line
        c = x.core + (max(p, x.refill) if x.taken else 0)
        if realistic and x.store_imm:
            c -= 1  # STR Rt, [Rn, #imm] is one cycle (the write buffer takes the data)
        elif (realistic and x.single and prev is not None and prev.load
              and not (x.addr_regs & prev.loaded)):
            c -= 1  # pipelined with the load before it
        if prev is not None and x.addr_regs & prev.written:
            c += 1  # its address waits for the data operation just before it
        if not realistic and x.pc_literal:
            c += 1  # the literal load contends with the fetch unit
        t += c
        prev = x
        each.append(t - t0)
    return t, stalls_code, stalls_data, each, stalls_sram


def by_function(ins, each, syms):
    """[(function, instructions, cycles)], most cycles first."""
    starts = sorted((a, n) for n, a in syms.items())
    names = [n for _, n in starts]
    addrs = [a for a, _ in starts]
    acc = {}
    for x, c in zip(ins, each):
        lo, hi = 0, len(addrs)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if addrs[mid] <= x.pc else (lo, mid)
        n = acc.setdefault(names[lo], [0, 0])
        n[0] += 1
        n[1] += c
    return sorted(((f, v[0], v[1]) for f, v in acc.items()), key=lambda r: -r[2])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--counts", required=True, help="output of the -icount run of cycles.elf")
    ap.add_argument("--trace", required=True, help="QEMU -d exec,cpu,nochain log of the trace run")
    ap.add_argument("--elf", required=True)
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--cpu-mhz", type=float, required=True)
    ap.add_argument("--fws", type=int, required=True, help="flash wait states (EEFC_FMR.FWS)")
    ap.add_argument("--period-us", type=float, required=True)
    ap.add_argument("--budget-percent", type=float, required=True,
                    help="the realistic estimate must not exceed this share of the period")
    ap.add_argument("--listing", metavar="OP",
                    help="also list every instruction of operation OP with its cycles")
    a = ap.parse_args()

    counts, what = {}, {}
    with open(a.counts, encoding="utf-8") as f:
        for line in f:
            m = re.match(r"^\s+(op_\w+) (\d+)  (.*)$", line)
            if m:
                counts[m.group(1)] = int(m.group(2))
                what[m.group(1)] = m.group(3)
    if not counts:
        raise ModelError(f"{a.counts} has no instruction counts (did the -icount run fail?)")
    insns, syms = disassemble(a.objdump, a.elf)
    missing = [n for n in counts if n not in syms]
    if missing:
        raise ModelError(f"{a.elf} has no function {missing}")
    wins = windows(read_trace(a.trace), {n: syms[n] for n in counts})

    rows = []
    for name in counts:
        ins = classify(wins[name], insns)
        if len(ins) != counts[name]:
            raise ModelError(f"{name}: the trace has {len(ins)} instructions, -icount counted "
                             f"{counts[name]}: the two runs did not do the same work")
        real = model(ins, a.fws, 2, True)
        worst = model(ins, a.fws, 3, False)
        rows.append((name, len(ins), sum(1 for x in ins if x.taken),
                     sum(len(x.flash_reads) for x in ins), real, worst, by_function(ins, real[3], syms)))
        if a.listing == name:
            for x, c, w in zip(ins, real[3], worst[3]):
                size, mnem, ops, _ = insns[x.pc]
                print(f"{x.pc:8x} {c:3} {w:3} {'T' if x.taken else ' '} "
                      f"{'F' if x.flash_reads else ' '} {mnem} {ops}")

    hz = a.cpu_mhz * 1e6
    period = a.period_us * 1e-6

    def pct(cycles):
        return 100.0 * cycles / hz / period

    print(f"Cycle model: Cortex-M3 at {a.cpu_mhz:g} MHz, flash FWS = {a.fws} "
          f"({a.fws + 1} cycles per 128-bit read), {a.period_us:g} us control period")
    print(f"  {'operation':<10} {'insns':>6} {'taken':>6} {'flash':>6} {'realistic':>10} "
          f"{'(code/data/sram)':>19} {'worst':>7}")
    tot = [0, 0, 0, 0, 0]
    for name, n, taken, fr, real, worst, _ in rows:
        print(f"  {name:<10} {n:>6} {taken:>6} {fr:>6} {real[0]:>10} "
              f"{f'({real[1]}/{real[2]}/{real[4]})':>19} {worst[0]:>7}   {what[name]}")
        for i, v in enumerate((n, taken, fr, real[0], worst[0])):
            tot[i] += v
    print(f"  {'total':<10} {tot[0]:>6} {tot[1]:>6} {tot[2]:>6} {tot[3]:>10} {'':>19} {tot[4]:>7}")
    print("  (insns: instructions; taken: branches taken; flash: data reads from flash; "
          "cycles realistic and worst case;\n   code/data/sram: of the realistic cycles, flash "
          "stalls of code and data, System bus cycles of code in SRAM)")
    print("  realistic cycles by function (instructions):")
    for name, *_, funcs in rows:
        print(f"    {name}: " + ", ".join(f"{f} {c} ({n})" for f, n, c in funcs))
    for label, cyc in (("one cycle per instruction (reference)", tot[0]),
                       ("realistic", tot[3]), ("worst case", tot[4])):
        print(f"  {label + ':':<40} {cyc:>6} cycles = {cyc / hz * 1e6:7.2f} us = "
              f"{pct(cyc):5.2f} % of the period")
    if pct(tot[3]) > a.budget_percent:
        print(f"cycles-check: the realistic estimate, {pct(tot[3]):.2f} % of the period, is over "
              f"budget ({a.budget_percent:g} %)")
        return 1
    print(f"cycles-check: the realistic estimate, {pct(tot[3]):.2f} % of the period, is within "
          f"the {a.budget_percent:g} % budget")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except ModelError as e:
        print(f"cycle_model: {e}", file=sys.stderr)
        sys.exit(2)
