"""Speed of the analysis the dashboard recomputes on every slider change (target: < 200 ms).

Prints the median and worst time of the dashboard's badge (the one verdict, ``verdict(v, live=True)``)
and ``kg_root_locus`` for xu2017, and of the RC speed sweep (cached by the dashboard), the one
verdict per call as every bearing scenario runs it (issue 8; target ≤ 2 ms for the sweep engine), and the whole rotor's Campbell diagram
(31 speeds × all modes, xu2017-rotor; target for the dashboard ≤ 0.5 s): in-process, then as the
dashboard gets it — values submitted to the analysis worker, the Campbell panel's result back from
its child process (a gain change recomputes and redraws; a speed change moves the marker).
Run: ``python benchmarks/bench_analysis.py`` (``--campbell``: the rotor's Campbell lines only).
"""

from __future__ import annotations

import statistics
import time

from maglev_core.analysis import kg_root_locus
from maglev_core.analysis.bearing.speed_sweep import sweep
from maglev_core.analysis.bearing.verdict import verdict
from maglev_core.presets import load_preset


def measure(fn, values, repeat):
    fn(values)  # first call: imports and caches
    times = []
    for k in range(repeat):
        t0 = time.perf_counter()
        fn({**values, "kp": values["kp"] * (1 + 0.01 * k)})  # a new value each time, as a slider gives
        times.append(time.perf_counter() - t0)
    return statistics.median(times), max(times)


def verdict_per_call(v, repeat: int = 40) -> None:
    """The one verdict as ``run_scenario`` calls it (``verdict(v, forecast=False)``, pure numpy),
    per call: a new k_p each time (nothing of the loop cached but what k_p does not touch), and
    the same values again (the remembered linear verdict + the clearance), at four speeds."""
    for speed in (20.0, 40.0, 200.0, 400.0):
        vv = {**v, "speed_hz": speed}
        verdict(vv, forecast=False)
        new, cpu, same = [], [], []
        for k in range(repeat):
            x = {**vv, "kp": vv["kp"] * (1 + 1e-4 * (k + 1))}
            t0, c0 = time.perf_counter(), time.process_time()
            verdict(x, forecast=False)
            t1, c1 = time.perf_counter(), time.process_time()
            verdict(x, forecast=False)
            new.append(t1 - t0)
            cpu.append(c1 - c0)
            same.append(time.perf_counter() - t1)
        print(f"verdict {speed:5.0f} Hz   new k_p: median {1e3 * statistics.median(new):5.2f} ms "
              f"(CPU {1e3 * statistics.median(cpu):5.2f} ms), worst {1e3 * max(new):6.2f} ms   "
              f"same values again: median {1e3 * statistics.median(same):5.2f} ms")


def main() -> None:
    import sys

    if "--campbell" not in sys.argv[1:]:
        bearing()
    rotor = load_preset("xu2017-rotor").values
    from maglev_core.analysis.rotor.campbell import campbell

    for label, vals in (("rotor campbell", rotor), ("  (RC off)", {**rotor, "enable_rc": False})):
        med, worst = measure(campbell, vals, 5)
        print(f"{label:<18} median {1e3 * med:7.1f} ms   worst {1e3 * worst:7.1f} ms  (31 speeds, "
              f"{'RC as switched' if vals['enable_rc'] else 'no RC'}; target 500 ms)")
    campbell_live(rotor)


def bearing() -> None:
    v = load_preset("xu2017").values
    for name, fn, repeat in (("verdict (badge)", lambda x: verdict(x, live=True), 20), ("kg_root_locus", kg_root_locus, 10),
                             ("speed_sweep.sweep", sweep, 3)):
        med, worst = measure(fn, v, repeat)
        print(f"{name:<18} median {1e3 * med:7.1f} ms   worst {1e3 * worst:7.1f} ms")
    verdict_per_call(v)


def campbell_live(values, repeat: int = 6) -> None:
    """Submit → the Campbell panel's result, through the dashboard's analysis worker (child process)."""
    import os
    import sys

    sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
    from app.analysis_worker import AnalysisWorker
    from app.stability import cache_key

    worker = AnalysisWorker()
    worker.start()
    try:
        if not worker.ready.wait(300):
            raise RuntimeError("the analysis child did not start")

        def one(v) -> float:
            t0 = time.perf_counter()
            worker.submit("rotor", v)
            key = cache_key("campbell", v)
            while True:
                r = worker.snapshot("rotor")[0].get("campbell")
                if r is not None and r.values_key == key:
                    if r.error:
                        raise RuntimeError(r.error)
                    return time.perf_counter() - t0
                time.sleep(0.002)

        one(dict(values))     # first job: the child's first campbell (numba/scipy warm-up)
        for label, change in (("gain change", lambda k: {"kp": values["kp"] * (1 + 0.013 * (k + 1))}),
                              ("speed change", lambda k: {"speed_hz": 200.0 + 7.0 * (k + 1)})):
            times = [one({**values, **change(k)}) for k in range(repeat)]
            print(f"{'campbell panel':<18} median {1e3 * statistics.median(times):7.1f} ms   worst "
                  f"{1e3 * max(times):7.1f} ms  ({label}: submit → picture back from the analysis process)")
    finally:
        worker.stop()


if __name__ == "__main__":
    main()
