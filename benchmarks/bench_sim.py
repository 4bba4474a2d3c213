"""Speed of the xu2017 simulation (both axes, 20 kHz) beside python-control on the same loop.

Prints:
* cold and warm start of the compiled kernel (fresh numba cache vs the cache on disk);
* real-time factor of the numba kernel alone and of ``Simulator.advance`` (kernel + traces +
  power model), in 0.1 s chunks as a caller would use it, pinned to one core;
* real-time factor of ``control.forced_response`` on the linear PID loop of
  ``maglev_core.bearing.reference`` (both axes = two single-axis runs), and the ratio.

Run: ``python benchmarks/bench_sim.py`` (about 30 s).
"""

from __future__ import annotations

import tempfile

import numpy as np
from _timing import pin_to_one_core, start_time, timings

def timings_best(fn, repeat: int = 3) -> float:
    return timings(fn, repeat)[0]


def main() -> None:
    pin_to_one_core()
    with tempfile.TemporaryDirectory() as tmp:
        cold = start_time("bearing", "xu2017", tmp)
        warm_same = start_time("bearing", "xu2017", tmp)
    warm = start_time("bearing", "xu2017")
    print(f"start-up to first step: cold cache {cold:.2f} s, warm cache {min(warm, warm_same):.2f} s")

    import control

    from maglev_core.bearing import Simulator, kernel, reference
    from maglev_core.presets import load_preset

    v = dict(load_preset("xu2017").values)
    fs = v["sample_rate_hz"]
    sim = Simulator(v)
    sim.advance(100)

    sim_s = 20.0
    chunk = int(0.1 * fs)
    n_chunks = int(sim_s / 0.1)
    out = np.empty((int(sim_s * fs), len(kernel.COLUMNS)))
    st, co, buf = sim._st.copy(), sim._co.copy(), sim._buf.copy()
    t_kernel = timings_best(lambda: kernel.run(out.shape[0], co, st.copy(), buf.copy(), out))
    def advance_all():
        for _ in range(n_chunks):
            sim.advance(chunk)  # a caller keeps what it needs (the dashboard: a ring buffer)

    t_sim = timings_best(advance_all)
    rtf_kernel = sim_s / t_kernel
    rtf_sim = sim_s / t_sim
    print(f"xu2017, both axes, {fs / 1000:g} kHz, one core:")
    print(f"  numba kernel alone     : {rtf_kernel:8.0f}x real time  ({1e9 * t_kernel / (sim_s * fs):.0f} ns/sample)")
    print(f"  Simulator.advance 0.1 s: {rtf_sim:8.0f}x real time  ({1e9 * t_sim / (sim_s * fs):.0f} ns/sample)")

    pc_s = 1.0
    n = int(pc_s * fs)
    loop = reference.pid_loop(v)
    u = reference.pid_loop_inputs(v, n)
    t_axis = np.arange(n) / fs
    t_pc = timings_best(lambda: [control.forced_response(loop, T=t_axis, U=u) for _axis in range(2)], repeat=2)
    rtf_pc = pc_s / t_pc
    print(f"  python-control forced_response (linear PID loop, {loop.nstates} states/axis): {rtf_pc:.1f}x real time")
    print(f"  speed-up of Simulator.advance over python-control: {rtf_sim / rtf_pc:.0f}x")
    rotor_whole(sim_s=5.0)
    print(f"targets: >= 500x real time -> {'met' if rtf_sim >= 500 else 'NOT met'}; "
          f">= 100x python-control -> {'met' if rtf_sim / rtf_pc >= 100 else 'NOT met'}")


def rotor_whole(sim_s: float) -> None:
    """xu2017-rotor: 4 DOF, four channels, every block on (C_g, RC, a 2x speed-tracking notch,
    cross-feedback, gimbal rate; the supervisor's lift-off logic and ramps as in the preset)."""
    from maglev_core.presets import load_preset
    from maglev_core.rotor import Simulator as RotorSimulator
    from maglev_core.rotor import kernel as rk

    v = dict(load_preset("xu2017-rotor").values, enable_cross=True, gimbal_rate_deg_s=1.0, enable_at_s=0.0,
             enable_notch=True, notch_track_order=2.0)
    fs = v["sample_rate_hz"]
    sim = RotorSimulator(v)
    sim.advance(100)
    n = int(sim_s * fs)
    out = np.empty((n, len(rk.COLUMNS)))
    st, co, buf, grid = sim._st.copy(), sim._co.copy(), sim._buf.copy(), sim._grid_rows
    t_kernel = timings_best(lambda: rk.run(n, co, st.copy(), buf.copy(), grid, out))
    chunk = int(0.1 * fs)

    def advance_all():
        for _ in range(int(sim_s / 0.1)):
            sim.advance(chunk)

    t_sim = timings_best(advance_all)
    print(f"xu2017-rotor, 4 DOF, four channels, all blocks on, {fs / 1000:g} kHz, one core:")
    print(f"  numba kernel alone     : {sim_s / t_kernel:8.0f}x real time  ({1e9 * t_kernel / n:.0f} ns/sample)")
    print(f"  Simulator.advance 0.1 s: {sim_s / t_sim:8.0f}x real time  ({1e9 * t_sim / n:.0f} ns/sample)"
          f"  target >= 400x -> {'met' if sim_s / t_sim >= 400 else 'NOT met'}")


if __name__ == "__main__":
    main()
