"""Throughput of `maglev sweep` beside a loop of `maglev simulate` processes (xu2017, 0.4 s runs).

Prints, in one run:
* runs/s of a loop of ``maglev simulate xu2017`` processes (what a shell loop costs);
* runs/s of the batch engine on 1 local worker, 2 local workers and a 2-worker Dask
  ``LocalCluster`` on 127.0.0.1 (steady state: workers started and warmed up first);
* the per-point overhead beyond the kernel's own time (target ≤ 2 ms), in one process with one
  BLAS thread, as the workers run;
* the 2-core scaling (target ≥ 1.7×);
* a 41 × 41 (k_g, k_rc) map of 0.4 s runs end to end as a user runs it (``maglev sweep`` in a
  fresh process: start-up, sweep, linear overlay, outputs; target ≤ 15 s);
* the load average before and after (the machine is shared: figures move with it).

Run: ``python benchmarks/bench_sweep.py`` (about 1-2 minutes).
"""

from __future__ import annotations

import os

from maglev_core.sweep.engine import WORKER_ENV

os.environ.update(WORKER_ENV)  # this process measures the per-point cost as a worker has it

import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from maglev_core.presets import load_preset  # noqa: E402
from maglev_core.sweep import engine  # noqa: E402
from maglev_core.sweep.backends import DaskBackend, LocalBackend, start_local_cluster  # noqa: E402
from maglev_core.sweep.runner import execute  # noqa: E402

N_POINTS = 120
N_PROCS = 4
REPEAT = 3


def _load() -> str:
    return " ".join(f"{x:.1f}" for x in os.getloadavg())


def _list(xs) -> str:
    return ", ".join(f"{x:.0f}" for x in xs)


def settings(n: int) -> list[dict]:
    kg = np.linspace(0.0, 900.0, 20)
    krc = np.linspace(0.0, 1.0, max(1, n // 20))
    return [{"kg": float(a), "krc": float(b)} for a in kg for b in krc][:n]


def engine_rate(backend, values) -> float:
    pts = settings(N_POINTS)
    engine.warm_up("bearing", values)
    backend.prepare("bearing", {**values, **pts[0]}, None)
    try:
        execute(engine.run_batch, backend, "bearing", values, pts[:12], None, desc="warm")  # both workers busy once
        out = execute(engine.run_batch, backend, "bearing", values, pts, None, desc="bench")
    finally:
        backend.close()
    assert out.complete
    return len(pts) / out.elapsed_s


def process_loop_rate() -> float:
    t0 = time.perf_counter()
    for _ in range(N_PROCS):
        subprocess.run([sys.executable, "-m", "maglev_core", "simulate", "xu2017", "--json"], check=True,
                       capture_output=True)
    return N_PROCS / (time.perf_counter() - t0)


def overhead_ms(values) -> dict:
    """Per-point cost inside a worker process (one BLAS thread, as the sweeps run), ms, best
    of 3: the whole point, the kernel alone (warm-up + run, same coefficient vectors), and of
    the rest the linear verdict every bearing report carries."""
    backend = LocalBackend(1)
    backend.prepare("bearing", values, None)
    try:
        tries = [backend._pool.submit(_overhead_ms, values).result() for _ in range(3)]
    finally:
        backend.close()
    return min(tries, key=lambda t: t["overhead"])


def _overhead_ms(values) -> dict:
    from maglev_core.bearing import kernel as K
    from maglev_core.bearing import repetitive
    from maglev_core.bearing import scenario as S
    from maglev_core.bearing import simulator as BS

    pts = settings(200)
    engine.run_batch("bearing", values, pts[:5])
    t0 = time.perf_counter()
    engine.run_batch("bearing", values, pts)
    per_point = (time.perf_counter() - t0) / len(pts)
    dt = 1.0 / values["sample_rate_hz"]
    n = int(round((values["warmup_s"] + values["duration_s"]) / dt))
    out = np.empty((n, len(K.COLUMNS)))
    cos = [BS.coefficients({**values, **p}) for p in pts]
    st0 = BS.pid_steady_state(values)
    buf0 = np.zeros((2, repetitive.buffer_length(dt)))
    K.run(n, cos[0], st0.copy(), buf0.copy(), out)
    t0 = time.perf_counter()
    for co in cos:
        K.run(n, co, st0.copy(), buf0.copy(), out)
    kernel = (time.perf_counter() - t0) / len(pts)
    fresh = [{"kg": p["kg"] + 0.5, "krc": p["krc"]} for p in pts[:50]]   # values the verdict's memo has not seen
    t0 = time.perf_counter()
    for p in fresh:
        S.loop_verdict({**values, **p})
    verdict = (time.perf_counter() - t0) / 50
    return {"point": per_point * 1e3, "kernel": kernel * 1e3, "overhead": (per_point - kernel) * 1e3,
            "verdict": verdict * 1e3}


def map_41x41() -> tuple[float, str]:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "map"
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "maglev_core", "sweep", "xu2017", "--grid", "kg=0:1500:41",
                               "--grid", "krc=0:2:41", "--metric", "metrics.after.power_W", "--out", str(out)],
                              check=True, capture_output=True, text=True)
        return time.perf_counter() - t0, proc.stdout.splitlines()[0]


def main() -> None:
    values = dict(load_preset("xu2017").values)
    load0 = os.getloadavg()
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} (2 cores, shared)")
    loop = process_loop_rate()
    print(f"loop of `maglev simulate xu2017` processes : {loop:8.2f} runs/s  [load {_load()}]")
    # 1 and 2 workers interleaved, best of each: the load of a shared machine moves meanwhile
    r1s, r2s = [], []
    for _ in range(REPEAT):
        r1s.append(engine_rate(LocalBackend(1), values))
        r2s.append(engine_rate(LocalBackend(2), values))
    r1, r2 = max(r1s), max(r2s)
    print(f"batch engine, 1 local worker               : {r1:8.1f} runs/s  (each try: {_list(r1s)})")
    print(f"batch engine, 2 local workers              : {r2:8.1f} runs/s  (each try: {_list(r2s)})  [load {_load()}]")
    cluster = start_local_cluster(2)
    try:
        rd = engine_rate(DaskBackend(cluster.scheduler_address), values)
    finally:
        cluster.close()
    print(f"batch engine, 2-worker Dask LocalCluster   : {rd:8.1f} runs/s  [load {_load()}]")
    o = overhead_ms(values)
    print(f"per point (in a worker): {o['point']:.2f} ms, of which kernel {o['kernel']:.2f} ms; "
          f"overhead beyond the kernel {o['overhead']:.2f} ms (target ≤ 2 ms), of which the linear "
          f"verdict in the report {o['verdict']:.2f} ms and everything else {o['overhead'] - o['verdict']:.2f} ms"
          f"  [load {_load()}]")
    print(f"2-core scaling: {r2 / r1:.2f}× (target ≥ 1.7×); batch engine vs process loop: {r1 / loop:.0f}× on 1 core")
    t, line = map_41x41()
    print(f"41 × 41 xu2017 (kg, krc) map of 0.4 s runs, end to end: {t:.1f} s (target ≤ 15 s)  [load {_load()}]"
          f"\n  {line}")
    load1 = os.getloadavg()
    print(f"load average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")


if __name__ == "__main__":
    main()
