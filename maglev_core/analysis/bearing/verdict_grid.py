"""The verdict-vs-simulation grid of issue 8, as a Markdown table (docs/analysis.md).

    python -m maglev_core.analysis.bearing.verdict_grid     # prints the table (about 1 min)

Rows: k_g × RC on/off; columns: speed × computation delay. Each cell: the verdict's
expectation (``maglev_core.analysis.bearing.verdict``) / what the simulation did
(``maglev_core.bearing.scenario.simulated_outcome``, 1 s from switch-on).
tests/test_verdict_grid.py asserts that they agree in every cell.
"""

from __future__ import annotations

import itertools

KG = (500.0, 950.0, 1200.0, 1500.0, 3000.0)
SPEEDS_HZ = (20.0, 40.0, 150.0, 200.0, 400.0)
DELAYS = (0, 1)
SIM_S = 1.0


def cells(base: dict):
    for kg, rc, speed, delay in itertools.product(KG, (True, False), SPEEDS_HZ, DELAYS):
        yield (kg, rc, speed, delay), dict(base, kg=kg, enable_rc=rc, speed_hz=speed, compute_delay_samples=delay)


def agrees(expect: str, outcome: str) -> bool:
    """Unstable means "grows or touches down"; the simulation may show either."""
    return (expect == "settles") == (outcome == "settles")


def short(expect: str) -> str:
    return {"settles": "S", "grows": "U", "touches down": "T"}[expect]


def run_cell(v: dict) -> tuple[dict, dict]:
    """(verdict, simulated outcome) of one cell."""
    from ...bearing.scenario import simulated_outcome
    from .verdict import verdict

    return verdict(v), simulated_outcome(v, SIM_S)


def main() -> None:
    from ...presets import load_preset

    base = dict(load_preset("xu2017").values)
    rows: dict = {}
    bad = 0
    for (kg, rc, speed, delay), v in cells(base):
        ver, sim = run_cell(v)
        ok = agrees(ver["expect"], sim["outcome"])
        bad += not ok
        lvl = {"stable": "", "marginal": "m", "unstable": ""}[ver["level"]]
        rows.setdefault((kg, rc), []).append(f"{short(ver['expect'])}{lvl}/{short(sim['outcome'])}"
                                             + ("" if ok else " ✗"))
    head = " | ".join(f"{s:g} Hz d{d}" for s in SPEEDS_HZ for d in DELAYS)
    print(f"| k_g | RC | {head} |")
    print("|---|---|" + "---|" * (len(SPEEDS_HZ) * len(DELAYS)))
    for (kg, rc), r in rows.items():
        print(f"| {kg:g} | {'on' if rc else 'off'} | " + " | ".join(r) + " |")
    print(f"\ncells that disagree: {bad} of {len(rows) * len(SPEEDS_HZ) * len(DELAYS)}")


if __name__ == "__main__":
    main()
