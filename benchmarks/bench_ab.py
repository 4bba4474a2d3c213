"""Side-by-side speed of the compiled kernels of two source trees (A/B), in one run.

A change to a kernel is judged against the previous commit: check it out beside this one
(``git worktree add /tmp/prev HEAD~1``) and run ``python benchmarks/bench_ab.py /tmp/prev``.
Each tree gets a worker process (its own ``PYTHONPATH``, pinned to the same core) that builds
the preset's simulator once; the parent then asks the workers in turn, many short rounds, to
time the kernel alone over ``--seconds`` of simulated time. Alternating short rounds makes a
shared, busy machine slow both sides alike; the best of the rounds is compared.

Prints per machine (bearing xu2017 ``kernel.run``; table hu2009 ``kernel.step``; the whole
rotor xu2017-rotor ``kernel.run``, the preset's blocks) the best ns/sample of A (the other
tree) and B (this tree) and B/A − 1.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent

WORKER = r"""
import os, sys, time
import numpy as np
os.sched_setaffinity(0, {int(sys.argv[2])}) if hasattr(os, "sched_setaffinity") else None
from maglev_core.presets import load_preset
machine, seconds = sys.argv[1], float(sys.argv[3])
if machine == "bearing":
    from maglev_core.bearing import Simulator, kernel as K
    sim = Simulator(load_preset("xu2017").values)
    sim.advance(100)
    n = int(seconds * sim._values["sample_rate_hz"])
    out = np.empty((n, len(K.COLUMNS)))
    def once():
        K.run(n, sim._co, sim._st.copy(), sim._buf.copy(), out)
elif machine == "rotor":
    from maglev_core.rotor import Simulator, kernel as K
    sim = Simulator(load_preset("xu2017-rotor").values)   # the preset's blocks (notch off: older trees refuse it)
    sim.advance(100)
    n = int(seconds * sim._values["sample_rate_hz"])
    out = np.empty((n, len(K.COLUMNS)))
    def once():
        K.run(n, sim._co, sim._st.copy(), sim._buf.copy(), sim._grid_rows, out)
else:
    from maglev_core.table import Simulator
    from maglev_core.table import kernel as K
    from maglev_core.table.fuzzy_pid import RULES
    sim = Simulator(load_preset("hu2009").values)
    sim.advance(100)
    n = int(seconds / sim.dt_s)
    out = np.empty((n, K.N_OUT))
    if hasattr(K, "run"):                  # names since issue 9; older trees: step(state, coef, rules, n, out)
        def once():
            K.run(n, sim._co, sim._st.copy(), RULES, out)
    else:
        def once():
            K.step(sim._state.copy(), sim._coef, RULES, n, out)
once()
print(n, flush=True)
for line in sys.stdin:
    t0 = time.perf_counter(); once(); print(time.perf_counter() - t0, flush=True)
"""


def _worker(tree: Path, machine: str, core: int, seconds: float) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(tree))
    return subprocess.Popen([sys.executable, "-c", WORKER, machine, str(core), str(seconds)], cwd=tree, env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)


def compare(tree_a: Path, tree_b: Path, machine: str, rounds: int, seconds: float) -> tuple[float, float]:
    core = sorted(os.sched_getaffinity(0))[0] if hasattr(os, "sched_getaffinity") else 0
    workers = [_worker(t, machine, core, seconds) for t in (tree_a, tree_b)]
    try:
        n = [int(w.stdout.readline()) for w in workers]
        best = [float("inf"), float("inf")]
        for _ in range(rounds):
            for j, w in enumerate(workers):
                w.stdin.write("go\n")
                w.stdin.flush()
                best[j] = min(best[j], float(w.stdout.readline()))
        return best[0] / n[0] * 1e9, best[1] / n[1] * 1e9
    finally:
        for w in workers:
            w.stdin.close()
            w.wait(timeout=60)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other_tree", type=Path, help="source tree to compare against (A), e.g. a worktree of HEAD~1")
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--seconds", type=float, default=0.5, help="simulated seconds per timed call")
    ap.add_argument("--machines", nargs="+", default=("bearing", "table", "rotor"),
                    choices=("bearing", "table", "rotor"))
    args = ap.parse_args()
    for machine in args.machines:
        a, b = compare(args.other_tree.resolve(), HERE, machine, args.rounds, args.seconds)
        print(f"{machine:8s} kernel: A {a:6.1f} ns/sample, B (this tree) {b:6.1f} ns/sample, B/A - 1 = {b / a - 1:+.1%}")


if __name__ == "__main__":
    main()
