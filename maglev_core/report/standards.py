"""The standards' acceptance limits the report (``maglev report``) checks against, each with the
clause it comes from, written once.

* **ISO 14839-3:2006** (Mechanical vibration — rotating machinery with active magnetic
  bearings — Part 3: evaluation of stability margin): zones A–D of the peak of the sensitivity
  function |S| = |1/(1 + L)|, measured where the loop is broken at the controller output. The
  zone limits are :data:`maglev_core.analysis.common.ZONES` (A/B 9.5 dB = 3.0, B/C 12 dB = 4.0,
  C/D 14 dB = 5.0); this module only names their source.
* **API 617** (Axial and centrifugal compressors and expander-compressors, 8th ed., 2014,
  Part 1, the rotordynamics section 4.8 "Dynamics"): the allowable shaft vibration
  A_vl = 25.4·√(12000/N) µm peak-to-peak, N the maximum continuous speed in rpm, at most
  25.4 µm; the unbalance response at the close clearances below 75 % of the minimum diametral
  running clearance; and the separation margin SM = 17·(1 − 1/(AF − 1.5)) % a mode with
  amplification factor AF ≥ 2.5 must keep from the operating speeds (none is required below
  AF 2.5). AF of a mode of damping ratio ζ is taken as 1/(2ζ), the half-power estimate of API
  TR 684-1.

The clause numbers are quoted as the standards' editions named above number them; the
standards' texts are not part of this project (they are sold by ISO and API), so the numbers
were not checked against the text here — the formulas are the ones the issue states and the
literature quotes.
"""

from __future__ import annotations

import math

from ..analysis.common import ZONES

ISO_14839_3 = {
    "standard": "ISO 14839-3:2006",
    "clause": "ISO 14839-3:2006, clause 6 (evaluation of stability margin by the peak of the sensitivity "
              "function) and its table of zone limits",
    "quantity": "peak of |S(jω)| = |1/(1 + L(jω))|, the loop broken at the controller output (amplifier input)",
    "zones": [{"zone": name, "below_db": limit, "below_ratio": round(10 ** (limit / 20.0), 2)}
              for name, limit in ZONES] + [{"zone": "D", "below_db": None, "below_ratio": None}],
    "meaning": {"A": "newly commissioned machines, unrestricted long-term operation",
                "B": "unrestricted long-term operation",
                "C": "restricted long-term operation (not satisfactory)",
                "D": "damage may occur (not acceptable)"},
}

API_617 = {
    "standard": "API 617, 8th edition (2014), Part 1",
    "allowable_vibration": {
        "clause": "API 617 8th ed. Part 1, 4.8.2 (lateral analysis: unbalance response verification) and the "
                  "shop-test vibration limit of 4.8.8",
        "text": "A_vl = 25.4·√(12000/N) µm peak-to-peak, N the maximum continuous speed (rpm), "
                "but not more than 25.4 µm",
    },
    "clearance": {
        "clause": "API 617 8th ed. Part 1, 4.8.2 (unbalance response: amplitudes at close clearances)",
        "text": "the peak-to-peak response at any close clearance shall be less than 75 % of the minimum "
                "diametral running clearance",
        "fraction": 0.75,
    },
    "separation_margin": {
        "clause": "API 617 8th ed. Part 1, 4.8.2 (separation margin from the operating speed range; "
                  "AF from API TR 684-1's half-power method)",
        "text": "AF < 2.5: no margin required; AF ≥ 2.5: SM = 17·(1 − 1/(AF − 1.5)) % from the operating speed",
    },
    "note": "clause numbers as the 8th edition numbers them, not checked against the standard's text "
            "(not available here); the formulas are those the literature quotes",
}


def allowable_vibration_um(speed_hz: float) -> float:
    """API 617's A_vl (µm p-p) at a maximum continuous speed of ``speed_hz`` (N = 60·speed_hz rpm)."""
    n_rpm = 60.0 * float(speed_hz)
    if not n_rpm > 0:
        return 25.4
    return min(25.4 * math.sqrt(12000.0 / n_rpm), 25.4)


def clearance_limit_um(radial_clearance_um: float) -> float:
    """75 % of the diametral running clearance (2 × the radial clearance of the backup bearing), µm p-p."""
    return API_617["clearance"]["fraction"] * 2.0 * float(radial_clearance_um)


def amplification_factor(zeta: float) -> float:
    """AF = 1/(2ζ) (half-power estimate); inf for ζ ≤ 0 (an undamped or growing mode)."""
    return math.inf if zeta <= 0 else 1.0 / (2.0 * zeta)


def required_separation_pct(af: float) -> float:
    """API 617's required separation margin (%) of a mode with amplification factor ``af``:
    0 below AF 2.5, else 17·(1 − 1/(AF − 1.5)) (→ 17 % for a very lightly damped mode)."""
    if af < 2.5:
        return 0.0
    if math.isinf(af):
        return 17.0
    return 17.0 * (1.0 - 1.0 / (af - 1.5))


def separation_pct(mode_hz: float, excitation_hz: float) -> float:
    """|f_mode − f_exc| / f_exc in %: how far a mode sits from one excitation (h × the running speed)."""
    return 100.0 * abs(mode_hz - excitation_hz) / excitation_hz
