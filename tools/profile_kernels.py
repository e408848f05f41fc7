"""Where the tire kernel's time goes, by machine instruction (Linux `perf`).

    perf record -F 5000 -o /tmp/kernel.data python tools/profile_kernels.py run [--seconds 8] [--lateral]
                                                   [--slip 0.05] [--load-N 2000]
    python tools/profile_kernels.py report /tmp/kernel.data [--blocks 12]

`run` advances the default tire at 27 m/s, s = 0.05, 2000 N (or --slip, --load-N) (with
--lateral also 0.5 m/s sideways: the lateral state on, as in a car) and
saves the compiled kernel's machine code (the executable mapping holding
`tire_call.advance_call`, which `kernels.advance` is compiled into, with its
address) to /tmp/mjtire_kernel.{bin,base}.
numba's code lives in anonymous memory that perf cannot name, so `report`
takes perf's sampled instruction addresses, counts them per 256-byte block
of that code and prints the hottest blocks with their hottest instructions
(objdump's disassembly).  A block is read by its instructions: a vdivsd
and exp/log calls are the friction solve's Newton loop, long runs of
vfmadd over (%reg,%idx,8) the column sweeps, `sar $0x3f` with `and` before
loads a negative-index check the compiler could not drop.  Not part of CI.
"""

from __future__ import annotations

import argparse
import ctypes
import re
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

DUMP = Path("/tmp/mjtire_kernel")


def run(seconds: float, lateral: bool, slip: float, load_N: float) -> None:
    import dataclasses

    from mjtire import rig
    from mjtire import tire_call as TC
    from mjtire.tire import Tire

    tire = Tire()
    wheel = rig.wheel_state(27.0, slip, 0.0, load_N, tire.rolling_radius_m)
    tire.synchronize(0.0, dataclasses.replace(wheel, vy_mps=0.5) if lateral else wheel)
    for _ in range(300):
        tire.advance(1e-3)
    cres = next(iter(TC.advance_call.overloads.values()))
    entry = cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name)
    for line in Path("/proc/self/maps").read_text().splitlines():
        lo, hi = (int(x, 16) for x in line.split()[0].split("-"))
        if lo <= entry < hi:
            DUMP.with_suffix(".bin").write_bytes(ctypes.string_at(lo, hi - lo))
            DUMP.with_suffix(".base").write_text(f"{lo:x} {hi:x}\n")
            break
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        tire.advance(1e-3)


def report(data: str, blocks: int) -> None:
    lo, hi = (int(x, 16) for x in DUMP.with_suffix(".base").read_text().split())
    ips = subprocess.run(["perf", "script", "-i", data, "-F", "ip"], capture_output=True, text=True, check=True)
    hits, total = Counter(), 0
    for s in ips.stdout.split():
        total += 1
        ip = int(s, 16)
        if lo <= ip < hi:
            hits[ip - lo] += 1
    inside = sum(hits.values())
    print(f"{inside} of {total} samples ({100 * inside / max(total, 1):.0f} %) in the kernel's code")
    asm = subprocess.run(["objdump", "-D", "-b", "binary", "-mi386:x86-64", str(DUMP.with_suffix(".bin"))],
                         capture_output=True, text=True, check=True).stdout
    text = {}
    for line in asm.splitlines():
        m = re.match(r"\s+([0-9a-f]+):\s+(?:[0-9a-f]{2} )+\s*(.*)", line)
        if m and m.group(2).strip():
            text[int(m.group(1), 16)] = m.group(2).strip()
    per_block = Counter()
    for off, k in hits.items():
        per_block[off // 256 * 256] += k
    for block, k in per_block.most_common(blocks):
        print(f"\nblock {block:#x}: {100 * k / inside:.1f} %")
        top = sorted((a for a in hits if block <= a < block + 256), key=lambda a: -hits[a])[:8]
        for a in sorted(top):
            print(f"  {a:#7x} {hits[a]:6d}  {text.get(a, '?')[:70]}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="verb", required=True)
    r = sub.add_parser("run")
    r.add_argument("--seconds", type=float, default=8.0)
    r.add_argument("--lateral", action="store_true")
    r.add_argument("--slip", type=float, default=0.05)
    r.add_argument("--load-N", type=float, default=2000.0)
    p = sub.add_parser("report")
    p.add_argument("data")
    p.add_argument("--blocks", type=int, default=12)
    args = ap.parse_args(argv)
    if args.verb == "run":
        run(args.seconds, args.lateral, args.slip, args.load_N)
    else:
        report(args.data, args.blocks)
    return 0


if __name__ == "__main__":
    sys.exit(main())
