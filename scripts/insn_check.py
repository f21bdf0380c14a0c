#!/usr/bin/env python3
"""Enforce the instruction budgets of benches/instruction_budgets.toml.

Builds the bench binaries (`cargo bench --no-run`), then runs each budgeted
bench once under `valgrind --tool=callgrind` with
COOPARM_BENCH_COUNT=<id>:<warm-up calls>:<counted calls>
(benches/harness/mod.rs): the binary runs that one bench body, the warm-up
calls first, then the counted calls inside `harness::counted_calls`, the
only function callgrind collects in (`--toggle-collect`). The count per call
is callgrind's instruction total (Ir) divided by the counted calls. The same
binary on the same input executes the same instructions, on a busy machine
as on a quiet one (with the stack and heap alignment fixed, which glibc's
memcpy and memset depend on: `harness::main` and GLIBC_TUNABLES below), so
the gate has no noise to allow for.

Prints a table (count, baseline, change, budget) and exits non-zero when a
count is over its budget or a bench could not be counted.

    python3 scripts/insn_check.py                        # every budget
    python3 scripts/insn_check.py --only sdre/care_warm  # one (repeatable)
    python3 scripts/insn_check.py --budget sdre/psa_online=1000
                                   # a budget for this run only (tests the gate)
    python3 scripts/insn_check.py --rebaseline
                                   # writes the counts as baselines and
                                   # budget = baseline + margin_percent
"""
import argparse
import concurrent.futures
import json
import math
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUDGETS = ROOT / "benches" / "instruction_budgets.toml"
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
# The function the harness runs the counted calls in; callgrind demangles
# Rust names to `<bench crate>::harness::counted_calls`.
COLLECT = "*::harness::counted_calls"
ENTRY = re.compile(r'^"(?P<id>[^"]+)" = \{ bench = "(?P<bench>[^"]+)", '
                   r'baseline = (?P<baseline>\d+), budget = (?P<budget>\d+) \}$', re.M)


def load() -> tuple[dict, dict]:
    """The [count] settings and the budgets (id -> bench, baseline, budget)."""
    text = BUDGETS.read_text()
    data = tomllib.loads(text)
    count, entries = data.get("count", {}), data.get("budgets", {})
    for key in ("warmup_calls", "counted_calls", "margin_percent"):
        if not isinstance(count.get(key), int) or count[key] < (1 if key == "counted_calls" else 0):
            sys.exit(f"{BUDGETS}: [count] needs {key} = <whole number>"
                     f"{' of at least 1' if key == 'counted_calls' else ''}")
    if not entries:
        sys.exit(f"{BUDGETS}: no [budgets] entries")
    written = {m["id"] for m in ENTRY.finditer(text)}
    if written != set(entries):
        odd = sorted(set(entries) - written)
        sys.exit(f"{BUDGETS}: entries {odd} are not written as one line "
                 '"<id>" = { bench = "...", baseline = N, budget = N }')
    return count, entries


def build(benches: set[str]) -> dict[str, str]:
    """Builds the bench binaries; returns bench name -> executable."""
    cmd = ["cargo", "bench", "--no-run", "--locked", "--message-format=json-render-diagnostics"]
    for b in sorted(benches):
        cmd += ["--bench", b]
    out = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, text=True)
    if out.returncode != 0:
        sys.exit(f"`{' '.join(cmd)}` failed (exit {out.returncode})")
    exes = {}
    for line in out.stdout.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable") \
                and msg["target"]["kind"] == ["bench"]:
            exes[msg["target"]["name"]] = msg["executable"]
    missing = benches - set(exes)
    if missing:
        sys.exit(f"cargo built no executable for the benches {sorted(missing)}")
    return exes


def count(exe: str, bench_id: str, warmup: int, calls: int, out_dir: pathlib.Path) -> int:
    """Instructions of the counted calls of `bench_id` in `exe`, in all
    (an error: ValueError)."""
    # One file per process (%p): criterion forks to look for gnuplot, and
    # the fork, before its exec, writes a profile of its own (0 collected).
    stem = bench_id.replace("/", "__")
    for old in out_dir.glob(f"{stem}.*.callgrind"):
        old.unlink()
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_dir / stem}.%p.callgrind",
           "--collect-atstart=no", f"--toggle-collect={COLLECT}", exe]
    # Every allocation its own mapping (glibc's mmap threshold 0): the
    # fixture's heap history varies from run to run (the XML parser's hash
    # maps have random keys), and glibc's memcpy and memset take a few
    # instructions more or less with the alignment of their operands; page-
    # aligned blocks make the count exact. The counted calls allocate
    # nothing, so this changes no count but the alignment's.
    env = dict(os.environ, COOPARM_BENCH_COUNT=f"{bench_id}:{warmup}:{calls}",
               GLIBC_TUNABLES="glibc.malloc.mmap_threshold=0")
    run = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    marker = f"COOPARM_BENCH_COUNT: counted {bench_id}, {calls} calls"
    if run.returncode != 0 or marker not in run.stdout:
        tail = "\n".join(run.stdout.splitlines()[-15:])
        raise ValueError(f"{' '.join(cmd)} (exit {run.returncode}) did not count {bench_id}:\n{tail}")
    total = 0
    for profile in out_dir.glob(f"{stem}.*.callgrind"):
        found = re.search(r"^(?:totals|summary): (\d+)", profile.read_text(), re.M)
        total += int(found[1]) if found else 0
    if total == 0:
        raise ValueError(f"{out_dir / stem}.*.callgrind: no instructions collected in {COLLECT}")
    return total


def rebaseline(counts: dict[str, float], margin_percent: float) -> None:
    """Writes each count as its baseline and the budget as baseline + margin."""
    def entry(m: re.Match) -> str:
        if m["id"] not in counts:
            return m[0]
        base = round(counts[m["id"]])
        budget = math.ceil(base * (1 + margin_percent / 100))
        return f'"{m["id"]}" = {{ bench = "{m["bench"]}", baseline = {base}, budget = {budget} }}'
    BUDGETS.write_text(ENTRY.sub(entry, BUDGETS.read_text()))
    print(f"wrote {len(counts)} baselines and budgets to {BUDGETS.relative_to(ROOT)}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", action="append", metavar="ID", help="check only this bench id")
    parser.add_argument("--budget", action="append", default=[], metavar="ID=INSTRUCTIONS",
                        help="use this budget for this run instead of the file's")
    parser.add_argument("--rebaseline", action="store_true",
                        help="write the counts to the file as baselines, with their budgets")
    parser.add_argument("--jobs", type=int, default=2, help="valgrind runs at a time (default 2)")
    args = parser.parse_args()

    settings, entries = load()
    selected = args.only or list(entries)
    unknown = [i for i in selected if i not in entries]
    overrides = {}
    for item in args.budget:
        bench_id, _, value = item.partition("=")
        if bench_id not in entries or not value.isdigit():
            parser.error(f"--budget {item!r}: expected <budgeted id>=<instructions>")
        overrides[bench_id] = int(value)
    if unknown:
        parser.error(f"no instruction budget for {unknown}; the ids are {list(entries)}")
    if shutil.which("valgrind") is None:
        sys.exit("valgrind not found: install it (Debian: apt-get install valgrind)")

    exes = build({entries[i]["bench"] for i in selected})
    out_dir = TARGET / "insn"
    out_dir.mkdir(parents=True, exist_ok=True)
    warmup, calls = settings["warmup_calls"], settings["counted_calls"]
    start = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = {i: pool.submit(count, exes[entries[i]["bench"]], i, warmup, calls, out_dir)
                   for i in selected}
    counts, failed = {}, False
    print(f"instructions per call, mean of {calls} calls after {warmup} warm-up calls "
          f"(callgrind, {time.monotonic() - start:.0f} s)")
    print(f"{'benchmark':34} {'per call':>10} {'baseline':>10} {'change':>8} {'budget':>10} "
          f"{'margin':>7} {'all calls':>12}")
    for bench_id in selected:
        e = entries[bench_id]
        budget = overrides.get(bench_id, e["budget"])
        try:
            total = futures[bench_id].result()
        except ValueError as err:
            print(f"{bench_id:34} {'failed':>10}\n{err}")
            failed = True
            continue
        n = total / calls
        counts[bench_id] = n
        ok = n <= budget
        failed |= not ok
        change = f"{100.0 * (n / e['baseline'] - 1.0):+.2f}%" if e["baseline"] else "-"
        margin = f"{100.0 * (1.0 - n / budget):.1f}%" if budget else "-"
        print(f"{bench_id:34} {n:>10.0f} {e['baseline']:>10} {change:>8} {budget:>10} {margin:>7} "
              f"{total:>12}{'' if ok else '  OVER BUDGET'}")
    (out_dir / "counts.json").write_text(json.dumps(counts, indent=2) + "\n")
    if args.rebaseline:
        if failed and len(counts) < len(selected):
            print("not rebaselined: a bench could not be counted")
            return 1
        rebaseline(counts, settings["margin_percent"])
        return 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
