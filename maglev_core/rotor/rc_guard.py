"""The repetitive controller (RC) of the whole rotor only where its loop is stable, in every scenario.

With Table 1's k_rc the loop with RC is stable only over part of the speed range (the preset's
velocity cross-feedback c_v = 0.6 makes it 143–383 Hz on the steel rotor); outside it the loop with RC has a
growing pole and the rotor touches down. So RC is switched on only inside its stable band:

* **run-up** (``runup``): the kernel fades RC in and out at the edges of the widest band
  (:func:`widest`) as the speed passes them;
* **steady** (``scenario.run_steady``): RC is held off for the whole run when the loop with RC
  is not stable at the set speed (:func:`held_off`, the text the report and the simulator's
  status carry). The decision is the band's own test at that one speed
  (``analysis.rotor.campbell.rc_loop_stable``, ≈ 10–30 ms), so a run inside the band does not
  pay for the band; the band itself is computed only to say why RC is held off.

The band is ``analysis.rotor.campbell.rc_speed_bands`` (the argument-principle count on a
5 Hz grid over the speed range, edges bisected to 0.25 Hz; ≈ 4 s), memoised per values in this
process (:func:`stable_bands`; every value but the speed and the Params that do not enter the
linear loop's RC test), so a speed sweep computes it once.

The test itself is cheap, but it needs python-control (and with it matplotlib), whose import
costs more than the whole of a plain ``maglev simulate`` otherwise (measured: +2.6 s on
2.6 s at load 11). So each decision is also kept on disk (:func:`cache_dir`, one small JSON
file per decision), keyed by a hash of the values, the speed, the source of ``maglev_core``
and the numpy / scipy / python-control versions: any change of those decides afresh. A
cache that cannot be read or written is simply not used.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any, Callable, Mapping

from ..atomic import OutputError, atomic_write

#: environment variable naming the folder of the on-disk cache ("off": no cache)
CACHE_ENV = "MAGLEV_CACHE_DIR"

#: Params that do not change the loop's stable band (the speed it is a band of, the run's
#: timing and the run-up's profile); every other value is part of the memo's key
NOT_IN_BAND = frozenset({"speed_hz", "duration_s", "enable_at_s", "warmup_s", "scenario", "runup_start_hz",
                         "runup_top_hz", "runup_rate_hz_s", "rc_fade_s"})


#: memo of :func:`stable_bands`: key (the values but :data:`NOT_IN_BAND`) → bands, oldest first
_MEMO: dict[tuple, tuple[tuple[float, float], ...]] = {}
MEMO_SIZE = 32


def stable_bands(v: Mapping[str, Any]) -> tuple[tuple[float, float], ...]:
    """Speed bands (Hz) in which the whole rotor's loop with RC on is stable, the other blocks as
    switched (``campbell.rc_speed_bands``), memoised per values (all but :data:`NOT_IN_BAND`)."""
    key = tuple(sorted((k, x) for k, x in v.items() if k not in NOT_IN_BAND))
    if key not in _MEMO:
        from ..analysis.rotor import campbell

        while len(_MEMO) >= MEMO_SIZE:
            _MEMO.pop(next(iter(_MEMO)))
        _MEMO[key] = tuple((float(lo), float(hi)) for lo, hi in campbell.rc_speed_bands(v))
    return _MEMO[key]


def widest(v: Mapping[str, Any]) -> tuple[float, float]:
    """The run-up's band: the widest of :func:`stable_bands` ((inf, inf): none, or RC off)."""
    if not v["enable_rc"]:
        return (math.inf, math.inf)
    bands = stable_bands(v)
    if not bands:
        return (math.inf, math.inf)
    return max(bands, key=lambda b: b[1] - b[0])


def band_text(bands) -> str:
    """"180.3–400 Hz" (bands joined by ", "), or "no speed" when there is none."""
    return ", ".join(f"{lo:.4g}–{hi:.4g} Hz" for lo, hi in bands) or "no speed"


def cache_dir() -> Path | None:
    """Folder of the on-disk decisions: ``$MAGLEV_CACHE_DIR`` ("off": none), else
    ``$XDG_CACHE_HOME/maglev/rc_guard`` (default ``~/.cache``)."""
    named = os.environ.get(CACHE_ENV)
    if named == "off":
        return None
    if named:
        return Path(named)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "maglev" / "rc_guard"


@lru_cache(maxsize=1)
def _fingerprint() -> str:
    """Hash of every source file of ``maglev_core`` and of the numerical libraries' versions."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parents[1]
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    for dist in ("numpy", "scipy", "control"):
        try:
            h.update(f"{dist} {metadata.version(dist)}".encode())
        except metadata.PackageNotFoundError:
            h.update(f"{dist} -".encode())
    return h.hexdigest()


def kept(v: Mapping[str, Any], decide: Callable[[], str | None], kind: str = "rc") -> str | None:
    """``decide()``, read from / written to :func:`cache_dir` under the values' key (``kind``: which
    guard decides, "rc" here, "cg" for ``cg_guard``)."""
    folder = cache_dir()
    if folder is None:
        return decide()
    items = sorted((k, x) for k, x in v.items() if k not in NOT_IN_BAND)
    named = [_fingerprint(), items, float(v["speed_hz"])] + ([] if kind == "rc" else [kind])
    key = hashlib.sha256(json.dumps(named, default=str).encode()).hexdigest()
    path = folder / f"{key}.json"
    try:
        return json.loads(path.read_text())["held_off"]
    except (OSError, ValueError, KeyError, TypeError):
        pass
    reason = decide()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with atomic_write(path) as fh:
            json.dump({"held_off": reason}, fh)
    except (OSError, OutputError):
        pass
    return reason


def held_off(v: Mapping[str, Any]) -> str | None:
    """Why the steady scenario holds RC off at the set speed, or None when RC runs as switched
    (it is switched off, or the loop with RC is stable at ``speed_hz``); kept on disk (module doc)."""
    if not v["enable_rc"]:
        return None
    speed = float(v["speed_hz"])
    if not v["enable_cg"]:
        return (f"RC held off at {speed:g} Hz: without C_g it integrates the gravity current (the DC ramps), "
                "so it is stable at no speed")

    def decide() -> str | None:
        from ..analysis.rotor import campbell

        if campbell.rc_loop_stable(v, speed):
            return None
        return (f"RC held off at {speed:g} Hz: the loop with RC is unstable there; it is stable only for "
                f"{band_text(stable_bands(v))} at these gains")

    return kept(v, decide)


__all__ = ["CACHE_ENV", "NOT_IN_BAND", "band_text", "cache_dir", "held_off", "kept", "stable_bands", "widest"]
