"""Time of the standards report (``maglev report``, issue 27; target ≤ 5 s for xu2017).

Prints, for each preset given (default xu2017):

* ``cli``: ``maglev report PRESET --format html -o FILE`` in a fresh process (imports included,
  numba's cache warm), wall time, median of ``--repeat``;
* ``in-process``: :func:`maglev_core.report.report_dict` + :func:`~maglev_core.report.render`
  (html) after one warm-up — what the dashboard's analysis child spends (it has imported
  python-control already), with the time of each stage;
* ``dashboard``: the *report* path of the dashboard, :meth:`app.analysis_worker.AnalysisWorker.report`
  on a started worker (its slow lane's child), from the request to the HTML back.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_report.py [PRESET ...] [--repeat N]``.
The load average is printed with the figures (the machine's 2 cores are shared).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def cli_time(preset: str, repeat: int) -> list[float]:
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "maglev_core.cli", "report", preset, "--format", "html",
                            "-o", str(Path(tmp) / "r.html")], check=True, cwd=ROOT, capture_output=True)
            out.append(time.perf_counter() - t0)
    return out


def in_process(preset: str, repeat: int) -> tuple[list[float], list[tuple[str, float]], int]:
    from maglev_core import report
    from maglev_core.presets import load_preset

    p = load_preset(preset)
    times, stages, size = [], [], 0
    for k in range(repeat + 1):
        t0 = time.perf_counter()
        marks = []
        rep = report.report_dict(p.name, p.system, p.values, progress=lambda s: marks.append((s, time.perf_counter() - t0)))
        html = report.render(rep, "html", progress=lambda s: marks.append((s, time.perf_counter() - t0)))
        if k:                     # the first call is the warm-up
            times.append(time.perf_counter() - t0)
            stages, size = marks, len(html)
    return times, stages, size


def dashboard(preset: str, repeat: int) -> list[float]:
    from app.analysis_worker import AnalysisWorker
    from maglev_core.presets import load_preset

    p = load_preset(preset)
    w = AnalysisWorker()
    w.start()
    try:
        w.lanes[1].ready.wait(600)
        out = []
        for k in range(repeat + 1):
            t0 = time.perf_counter()
            html, why = w.report(p.system, dict(p.values), p.name, {})
            assert html is not None, why
            if k:
                out.append(time.perf_counter() - t0)
        return out
    finally:
        w.stop()


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("presets", nargs="*", default=["xu2017"])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    for preset in a.presets:
        load = os.getloadavg()
        cli = cli_time(preset, a.repeat)
        inp, stages, size = in_process(preset, a.repeat)
        dash = dashboard(preset, a.repeat)
        load2 = os.getloadavg()
        print(f"{preset}: maglev report --format html (fresh process) median {statistics.median(cli):.2f} s "
              f"(min {min(cli):.2f}, max {max(cli):.2f}); in-process median {statistics.median(inp):.2f} s "
              f"(min {min(inp):.2f}); dashboard button → HTML back from the analysis child median "
              f"{statistics.median(dash):.2f} s (min {min(dash):.2f}, max {max(dash):.2f}); "
              f"HTML {size / 1e3:.0f} kB; target ≤ 5 s; load {load[0]:.1f} → {load2[0]:.1f}")
        print("  stages (in-process, last run): " + "; ".join(f"{s} @ {t:.2f} s" for s, t in stages))
    return 0


if __name__ == "__main__":
    sys.exit(main())
