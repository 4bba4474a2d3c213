"""Speed of the hu2009 table simulation at its own sample rate (10 kHz, 4 corner pairs).

Prints:
* cold start (fresh numba cache: compile) and warm start (cache on disk: load) of the kernel,
  measured in fresh processes from import to the first advanced samples;
* real-time factor after JIT warm-up, pinned to one core, for the fuzzy self-tuning PID and
  the fixed PID (decoupling on), of the kernel alone and of ``Simulator.advance`` in 0.1 s
  chunks (kernel + trace dict); best and median of several repeats (the machine may be shared).

Target: ≥ 200× real time on one core. Run: ``python benchmarks/bench_table.py`` (about 20 s).
"""

from __future__ import annotations

import statistics
import tempfile

import numpy as np
from _timing import pin_to_one_core, start_time, timings

def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        cold = start_time("table", "hu2009", tmp)
    warm = min(start_time("table", "hu2009"), start_time("table", "hu2009"))
    print(f"start, fresh cache (compile): {cold:6.2f} s")
    print(f"start, cache on disk (load):  {warm:6.2f} s")

    pin_to_one_core()
    from maglev_core.presets import load_preset
    from maglev_core.table import Simulator
    from maglev_core.table import kernel as K
    from maglev_core.table.fuzzy_pid import RULES

    base = load_preset("hu2009").values
    sim_s = 2.0
    print(f"real-time factor at {base['sample_rate_hz']:.0f} Hz, {sim_s:g} s simulated per repeat, one core:")
    for controller in ("fuzzy-pid", "pid"):
        sim = Simulator({**base, "controller": controller})
        n = int(sim_s / sim.dt_s)
        out = np.empty((n, K.N_OUT))
        K.run(10, sim._co, sim._st, RULES, out)          # warm-up (already compiled/loaded)

        def kernel_only():
            K.run(n, sim._co, sim._st, RULES, out)

        chunk = int(round(0.1 / sim.dt_s))

        def advance_chunks():
            for _ in range(n // chunk):
                sim.advance(chunk)

        for label, fn in (("kernel", kernel_only), ("advance", advance_chunks)):
            best, med = timings(fn, repeat=7)
            print(f"  {controller:<9} {label:<8} best {sim_s / best:7.0f}x   median {sim_s / med:7.0f}x "
                  f"({best / n * 1e9:.0f} ns/sample best)")


if __name__ == "__main__":
    main()
