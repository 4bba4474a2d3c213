"""Speed of the analysis the dashboard recomputes on every slider change (target: < 200 ms).

Prints the median and worst time of ``stability_badge`` and ``kg_root_locus`` for xu2017,
and of the RC speed sweep (cached by the dashboard), and the whole rotor's Campbell diagram
(31 speeds × all modes, xu2017-rotor; target for the dashboard ≤ 0.5 s). Run: ``python benchmarks/bench_analysis.py``.
"""

from __future__ import annotations

import statistics
import time

from maglev_core.analysis import kg_root_locus, stability_badge
from maglev_core.analysis.bearing.speed_sweep import sweep
from maglev_core.presets import load_preset


def measure(fn, values, repeat):
    fn(values)  # first call: imports and caches
    times = []
    for k in range(repeat):
        t0 = time.perf_counter()
        fn({**values, "kp": values["kp"] * (1 + 0.01 * k)})  # a new value each time, as a slider gives
        times.append(time.perf_counter() - t0)
    return statistics.median(times), max(times)


def main() -> None:
    v = load_preset("xu2017").values
    for name, fn, repeat in (("stability_badge", stability_badge, 20), ("kg_root_locus", kg_root_locus, 10),
                             ("speed_sweep.sweep", sweep, 3)):
        med, worst = measure(fn, v, repeat)
        print(f"{name:<18} median {1e3 * med:7.1f} ms   worst {1e3 * worst:7.1f} ms")
    from maglev_core.analysis.rotor.campbell import campbell

    med, worst = measure(campbell, load_preset("xu2017-rotor").values, 5)
    print(f"{'rotor campbell':<18} median {1e3 * med:7.1f} ms   worst {1e3 * worst:7.1f} ms  (31 speeds, target 500 ms)")


if __name__ == "__main__":
    main()
