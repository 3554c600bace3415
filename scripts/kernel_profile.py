"""Where the modal kernel's time goes: a sampling profile of the compiled step by function and by
hot spot (docs/benchmarks.md, "Against the targets").

numba's machine code has no symbols a profiler can read, so this script compiles the kernel afresh
(into a temporary cache), writes where each compiled function starts, runs the bundled case, and
then maps the profiler's samples onto those functions. Needs Linux ``perf`` (software clock: no
hardware counters required):

    perf record -e cpu-clock -F 4000 -o /tmp/pcenv.perf .venv/bin/python scripts/kernel_profile.py run
    perf script -i /tmp/pcenv.perf -F ip | .venv/bin/python scripts/kernel_profile.py report

``run [SCENARIO [KEY=VALUE ...]]`` (default: en50318 speed_kmh=300) writes /tmp/pcenv_kernel_syms.json.
Functions inlined into ``run_steps`` count as ``run_steps``; its hottest 32-byte spans are listed
with their offsets (``objdump -D -b binary -mi386:x86-64`` on /tmp/pcenv_run_steps.bin shows them).
"""

from __future__ import annotations

import bisect
import collections
import json
import os
import sys
import tempfile

SYMS = "/tmp/pcenv_kernel_syms.json"
CODE = "/tmp/pcenv_run_steps.bin"


def run(args: list[str]) -> None:
    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="pcenv-numba-")  # compiled here, so located
    import ctypes
    import time

    from pcenv.config import load_scenario
    from pcenv.solver.build import build_system, modal_options
    from pcenv.solver.modal import kernel as modal_kernel
    from pcenv.solver.modal import ModalStepper

    name, overrides = (args[0], args[1:]) if args else ("en50318", ["speed_kmh=300"])
    s = load_scenario(name, overrides)
    st = ModalStepper(build_system(s), s.solver.dt_s, s.solver.hht_alpha, **modal_options(s.solver))
    n = int(round(s.duration_s / s.solver.dt_s))
    st.run(20)
    lib = next(iter(modal_kernel.run_steps.overloads.values())).library
    syms = {f.name: lib.get_pointer_to_function(f.name) for f in lib.get_defined_functions()}
    syms = {k: v for k, v in syms.items() if v}
    main = [v for k, v in syms.items() if "6kernel9run_steps" in k and not k.startswith(("cpython", "cfunc"))]
    after = sorted(v for v in syms.values() if v > main[0])
    open(CODE, "wb").write(ctypes.string_at(main[0], after[0] - main[0]))
    with open(SYMS, "w") as fh:
        json.dump(syms, fh)
    t0 = time.perf_counter()
    reps = 30
    for _ in range(reps):
        st.reset()
        st.run(n)
    print(f"{name}: {(time.perf_counter() - t0) / (reps * n) * 1e6:.2f} us per step (under the profiler)")


def report() -> None:
    syms = json.load(open(SYMS))
    items = sorted((v, k) for k, v in syms.items())
    starts = [v for v, _ in items]
    main = [v for v, k in items if "6kernel9run_steps" in k and not k.startswith(("cpython", "cfunc"))][0]
    by_fn, spots = collections.Counter(), collections.Counter()
    for line in sys.stdin:
        ip = int(line.strip(), 16)
        i = bisect.bisect_right(starts, ip) - 1
        if i < 0 or ip - starts[i] > 0x40000:
            continue  # outside the kernel (Python, numpy, the set-up)
        by_fn[_short(items[i][1])] += 1
        if starts[i] == main:
            spots[(ip - main) // 32 * 32] += 1
    total = sum(by_fn.values())
    if not total:
        raise SystemExit("no samples in the kernel: was `run` profiled, and is the symbol file from that run?")
    print(f"{total} samples in the kernel")
    for name, n in by_fn.most_common():
        print(f"{100 * n / total:6.1f} %  {name}")
    print("hottest spans of run_steps (offset: share of all kernel samples)")
    for off, n in spots.most_common(8):
        print(f"  {off:#07x}: {100 * n / total:5.1f} %")


def _short(mangled: str) -> str:
    """`_ZN5pcenv6solver9modal_ops7predictB3v40...` -> modal_ops.predict."""
    if not mangled.startswith("_ZN"):
        return mangled
    parts, k = [], 3
    while k < len(mangled) and mangled[k].isdigit():
        j = k
        while mangled[j].isdigit():
            j += 1
        n = int(mangled[k:j])
        parts.append(mangled[j:j + n])
        k = j + n
    return ".".join(parts[-2:])


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] not in ("run", "report"):
        raise SystemExit(__doc__)
    run(sys.argv[2:]) if sys.argv[1] == "run" else report()
