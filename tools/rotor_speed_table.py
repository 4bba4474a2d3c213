"""docs/rotor.md's table "speed → stable / RC on/off": the steady scenario of ``xu2017-rotor``
(``maglev simulate xu2017-rotor --set speed_hz=…``, the preset's duration) every 30 Hz from 10 to
400 Hz, 3 Hz either side of each edge of the repetitive controller's stable band
(``rotor.rc_guard.stable_bands``) and 1 Hz either side of each edge of the speeds where C_g is held
off (``rotor.cg_guard.held_bands``), printed as a Markdown table.

``python tools/rotor_speed_table.py [--set NAME=VALUE …]`` (``--set`` as ``maglev simulate``).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from maglev_core.cli import resolve
from maglev_core.rotor import cg_guard, rc_guard, scenario

EDGE_OFFSET_HZ = 3.0
#: the C_g guard's bands are on a 1 Hz grid: their edges and the grid speed outside each
CG_EDGE_OFFSET_HZ = 1.0


def speeds(v: dict) -> list[float]:
    """Every 30 Hz from 10 to 400 Hz, :data:`EDGE_OFFSET_HZ` either side of each RC band edge and
    the first/last held speed of each C_g hold band with the speed outside it, inside 10–400 Hz."""
    grid = set(np.arange(10.0, 400.0 + 1e-9, 30.0).round(6).tolist())
    for edge in (e for band in rc_guard.stable_bands(v) for e in band):
        grid.update(s for s in (edge - EDGE_OFFSET_HZ, edge + EDGE_OFFSET_HZ) if 10.0 <= s <= 400.0)
    for lo, hi in cg_guard.held_bands(v):
        grid.update(s for s in (lo - CG_EDGE_OFFSET_HZ, lo, hi, hi + CG_EDGE_OFFSET_HZ) if 10.0 <= s <= 400.0)
    return sorted(grid)


def rows(v: dict) -> list[dict]:
    out = []
    for s in speeds(v):
        _, rep = scenario.run_scenario(dict(v, speed_hz=s))
        out.append({"speed_hz": s, "stable": rep["stable"], "touchdown": rep["touchdown"], "rc": rep["rc"],
                    "cg": rep["cg"],
                    "growth_per_s": rep["trend"]["envelope_growth_per_s"], "fastest": rep["trend"]["fastest"],
                    "pp_after_A": rep["metrics"]["after"]["pp_current_A"]})
    return out


def _growth(r: dict) -> str:
    if r["fastest"] is None:
        return "– (under three windows of one revolution in the judged half)"
    return f"{r['growth_per_s']:+.2f} /s ({r['fastest']})"


def table(v: dict) -> str:
    lines = [f"RC stable band(s) at these values: {rc_guard.band_text(rc_guard.stable_bands(v))}; "
             f"C_g held off at: {rc_guard.band_text(cg_guard.held_bands(v))} (1 Hz grid)", "",
             "| speed | stable | touchdown | C_g | RC | fastest envelope growth | p-p current A-x after |",
             "|---|---|---|---|---|---|---|"]
    for r in rows(v):
        rc = "held off" if r["rc"]["held_off"] else ("on" if r["rc"]["switched_on"] else "off")
        cg = "held off" if r["cg"]["held_off"] else ("on" if r["cg"]["switched_on"] else "off")
        lines.append(f"| {r['speed_hz']:g} Hz | {'yes' if r['stable'] else '**no**'} | "
                     f"{'**yes**' if r['touchdown'] else 'no'} | {cg} | {rc} | {_growth(r)} | "
                     f"{r['pp_after_A']:.3f} A |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    args = ap.parse_args(argv)
    _, _, v = resolve("xu2017-rotor", args.set)
    t0 = time.perf_counter()
    print(table(v))
    print(f"\n({time.perf_counter() - t0:.1f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
