"""Parameter definitions: the one place where a parameter's name, unit, range and help live.

Every tunable quantity of a system is declared once as a :class:`Param`. The CLI
(``--set NAME=VALUE``), the preset loader, the dashboard sliders and the generated
documentation (``maglev params PRESET``) are all derived from these declarations.
Values themselves live in the preset files under ``assets/presets/``; a system's
reference preset (the paper's values) gives every parameter a value.

Units are part of the name (``speed_hz``, ``unbalance_um``) or stated in ``unit``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Iterable, Iterator, Mapping

from .numbers import NumberError, parse_number


#: significant digits of a program-picked value of a parameter spanning decades (Param.rounded)
SIGNIFICANT = 4
#: whole positions of a slider track (a keyboard arrow moves one)
TRACK_STEPS = 1000
#: decades a log track spans when its range starts at 0 (k_D 0 … 0.01: 1e-5 … 0.01)
LOG_DECADES = 3
#: a positive range spanning this ratio or more has a log track without declaring it
LOG_RATIO = 100.0
#: significant digits of a value on a log track (one position is at most 0.7 % at 3 decades:
#: 4 digits keep every position distinct and reading back to itself)
TRACK_DIGITS = 4


class ParamError(ValueError):
    """A parameter name or value is not acceptable. The message is one line, for users."""


@dataclass(frozen=True)
class Param:
    """Declaration of one parameter.

    Parameters
    ----------
    name : str
        Identifier used everywhere (CLI, presets, GUI), with the unit as suffix when it has one.
    unit : str
        Unit as shown to users (``"A"``, ``"V/(V·s)"``); ``""`` for dimensionless.
    low, high : float
        Allowed closed range (ignored for ``bool`` and ``choice``).
    help : str
        One sentence: what it is, and where it comes from (paper equation or table).
    kind : {"float", "int", "bool", "choice"}
        Value type.
    choices : tuple of str
        Allowed values for ``kind="choice"``.
    group : str
        Heading under which the dashboard and the docs show it.
    live : bool
        True when a running simulation can take a new value at the next step without reset.
    step : float or None
        Suggested slider step; ``None`` lets the GUI choose (range / 1000).
    log : bool
        True when the natural slider scale is logarithmic (gains spanning decades). A range
        with ``low > 0`` spanning :data:`LOG_RATIO` or more is logarithmic without saying so
        (:attr:`logarithmic`); see :meth:`track_value` for a log track that starts at 0.
    symbol : str
        The paper's symbol (``"k_g"``, ``"ω_L"``); ``""`` when it has none.
    words : str
        A few plain words for people (``"current-integral feedback gain"``). The dashboard's
        label is ``symbol · words [unit]`` (:attr:`label`). Each system fills both for every
        parameter in one table beside its declarations (:meth:`ParamSpace.labelled`).
    """

    name: str
    unit: str
    low: float = -math.inf
    high: float = math.inf
    help: str = ""
    kind: str = "float"
    choices: tuple[str, ...] = ()
    group: str = "general"
    live: bool = True
    step: float | None = None
    log: bool = False
    symbol: str = ""
    words: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("float", "int", "bool", "choice"):
            raise ValueError(f"{self.name}: unknown kind {self.kind!r}")
        if self.kind == "choice" and not self.choices:
            raise ValueError(f"{self.name}: a choice parameter needs choices")

    @property
    def label(self) -> str:
        """For people: symbol, words and the unit once, ``k_g · current-integral feedback gain
        [V/(A·s)]``. Without declared words the name is spelled out (unit suffix dropped,
        ``_`` → space), so a raw identifier never reaches the page."""
        words = self.words or _spell(self.name, self.unit)
        text = f"{self.symbol} · {words}" if self.symbol else words
        return f"{text} [{self.unit}]" if self.unit else text

    @property
    def resolution(self) -> float:
        """The step a value of this numeric parameter is written with where the program picks it
        (the live map's grid, "go to the best point"): its ``step`` when declared, 1 for ``int``,
        else the power of ten at or below a thousandth of its range (k_g 0…5000 → 1, k_rc 0…5 →
        0.001). Log-scaled parameters and ranges spanning decades use :data:`SIGNIFICANT` digits
        instead (:meth:`rounded`); this is then 0."""
        if self.kind == "int":
            return 1.0
        if self.step:
            return float(self.step)
        if self._relative:
            return 0.0
        span = self.high - self.low
        return 10.0 ** math.floor(math.log10(span / 1000.0)) if math.isfinite(span) and span > 0 else 0.0

    @property
    def _relative(self) -> bool:
        return self.log or (self.low > 0 and self.high / self.low >= 1000.0)

    def rounded(self, value: float) -> float:
        """``value`` rounded to :attr:`resolution` (or to :data:`SIGNIFICANT` significant digits),
        kept inside the range: ``604.1666666666666`` → 604, ``1.2000000000000002`` → 1.2."""
        value = float(value)
        r = self.resolution
        if r > 0:
            decimals = max(0, -math.floor(math.log10(r) + 1e-9))
            out = round(round(value / r) * r, decimals)
        elif value != 0 and math.isfinite(value):
            out = round(value, SIGNIFICANT - 1 - math.floor(math.log10(abs(value))))
        else:
            out = value
        return min(max(out, self.low), self.high)

    def range_text(self) -> str:
        if self.kind == "bool":
            return "true|false"
        if self.kind == "choice":
            return "|".join(self.choices)
        return f"{_fmt(self.low)} … {_fmt(self.high)}"

    # -- the slider track: a position 0 … TRACK_STEPS mapped by the scale, declared here once --
    @property
    def on_track(self) -> bool:
        """True when this parameter has a slider track (a float with a finite, non-empty range)."""
        return (self.kind == "float" and math.isfinite(self.low) and math.isfinite(self.high)
                and self.high > self.low)

    @property
    def logarithmic(self) -> bool:
        """The track's scale is logarithmic: declared (``log=True``), or derived from a positive
        range that spans :data:`LOG_RATIO` or more (``omega_L_rad_s`` 100 … 100000)."""
        return self.on_track and (self.log or (self.low > 0 and self.high / self.low >= LOG_RATIO))

    @property
    def log_floor(self) -> float:
        """The smallest non-zero value of a log track: ``low`` when it is positive, else
        ``high`` / 10^:data:`LOG_DECADES` (position 0 is then ``low`` itself, the next one this)."""
        return self.low if self.low > 0 else self.high / 10.0 ** LOG_DECADES

    def track_value(self, position: float) -> float:
        """The value at a (fractional) track position 0 … :data:`TRACK_STEPS`, unrounded: linear
        from ``low`` to ``high``, or geometric from :attr:`log_floor` to ``high`` (a log track
        whose range starts at or below 0 has ``low`` at position 0 and the geometric part on
        positions 1 … TRACK_STEPS)."""
        x = min(max(float(position), 0.0), float(TRACK_STEPS))
        if not self.logarithmic:
            return self.low + (self.high - self.low) * x / TRACK_STEPS
        lo, hi = self.log_floor, self.high
        if self.low > 0:
            return lo * (hi / lo) ** (x / TRACK_STEPS)
        if x <= 1.0:     # 0 … 1: from low straight to the floor
            return self.low + (lo - self.low) * x
        return lo * (hi / lo) ** ((x - 1.0) / (TRACK_STEPS - 1))

    def track_position(self, value: float) -> float:
        """The (fractional) track position of ``value`` (the inverse of :meth:`track_value`)."""
        v = min(max(float(value), self.low), self.high)
        if not self.logarithmic:
            return TRACK_STEPS * (v - self.low) / (self.high - self.low)
        lo, hi = self.log_floor, self.high
        if self.low > 0:
            return TRACK_STEPS * math.log(v / lo) / math.log(hi / lo)
        if v <= lo:
            return (v - self.low) / (lo - self.low)
        return 1.0 + (TRACK_STEPS - 1) * math.log(v / lo) / math.log(hi / lo)

    def at_position(self, position: int) -> float:
        """The value a slider at whole position ``position`` stands for, rounded so that it reads
        well (:data:`TRACK_DIGITS` significant digits on a log track, the linear track's step)
        and stays inside the range. Releasing the thumb sets exactly this value."""
        x = self.track_value(position)
        if self.logarithmic:
            x = float(f"{x:.{TRACK_DIGITS}g}")
        else:
            x = round(x, -math.floor(math.log10((self.high - self.low) / TRACK_STEPS)))
        return min(max(x, self.low), self.high)

    def nearest_position(self, value: float) -> int:
        """The whole track position nearest to ``value`` (where a typed value puts the thumb)."""
        return int(round(self.track_position(value)))

    def coerce(self, value: Any) -> Any:
        """Return ``value`` converted to this parameter's type, or raise :class:`ParamError`.

        Accepts strings (from the CLI and text fields) as well as Python values.
        """
        if self.kind == "bool":
            if isinstance(value, bool):
                return value
            if isinstance(value, (int, float)) and value in (0, 1):
                return bool(value)
            text = str(value).strip().lower()
            if text in ("true", "on", "yes", "1"):
                return True
            if text in ("false", "off", "no", "0"):
                return False
            raise ParamError(f"{self.name}: expected true or false, got {value!r}")
        if self.kind == "choice":
            text = str(value).strip()
            if text not in self.choices:
                raise ParamError(f"{self.name}: expected one of {'|'.join(self.choices)}, got {value!r}")
            return text
        if isinstance(value, bool):
            raise ParamError(f"{self.name}: expected a number, got {value!r}")
        if isinstance(value, str):   # typed text: ASCII decimal only (maglev_core.numbers)
            try:
                number = parse_number(value)
            except NumberError as exc:
                raise ParamError(f"{self.name}: {exc}") from None
        elif isinstance(value, (int, float)) or hasattr(value, "__float__") and not hasattr(value, "__len__"):
            try:
                number = float(value)
            except (TypeError, ValueError, OverflowError):
                raise ParamError(f"{self.name}: expected a number, got {type(value).__name__}") from None
        else:
            raise ParamError(f"{self.name}: expected a number, got {type(value).__name__}")
        if not math.isfinite(number):
            raise ParamError(f"{self.name}: expected a finite number, got {value!r}")
        if self.kind == "int":
            if number != round(number):
                raise ParamError(f"{self.name}: expected a whole number, got {value!r}")
            number = int(round(number))
        if not (self.low <= number <= self.high):
            unit = f" {self.unit}" if self.unit else ""
            raise ParamError(
                f"{self.name}: {_fmt(number)} is outside the allowed range "
                f"{_fmt(self.low)} … {_fmt(self.high)}{unit}"
            )
        return number


_UNIT_SUFFIXES = ("_N_per_m", "_N_s_per_m", "_V_per_m", "_A_per_V", "_V_per_mm", "_rad_s", "_hz", "_kg_m2",
                  "_kg", "_um", "_mm", "_deg", "_s", "_A", "_V", "_W", "_ohm", "_pct", "_cm2", "_V_per_ms",
                  "_samples")


def _spell(name: str, unit: str) -> str:
    """``contact_stiffness_N_per_m`` → ``contact stiffness`` (the fallback label)."""
    for suffix in sorted(_UNIT_SUFFIXES, key=len, reverse=True):
        if name.endswith(suffix) and len(name) > len(suffix):
            name = name[: -len(suffix)]
            break
    return name.replace("_", " ")


def _fmt(x: float) -> str:
    if isinstance(x, float) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:g}"


@dataclass(frozen=True)
class ParamSpace:
    """An ordered, named collection of :class:`Param` for one system."""

    system: str
    params: tuple[Param, ...]
    #: the reference preset that gives every parameter a value (named in error hints)
    reference: str = ""
    _index: dict[str, Param] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        index = {}
        for p in self.params:
            if p.name in index:
                raise ValueError(f"{self.system}: parameter {p.name} declared twice")
            index[p.name] = p
        object.__setattr__(self, "_index", index)

    def __iter__(self) -> Iterator[Param]:
        return iter(self.params)

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __getitem__(self, name: str) -> Param:
        try:
            return self._index[name]
        except KeyError:
            hint = f"maglev params {self.reference}" if self.reference else "maglev presets"
            raise ParamError(f"unknown parameter {name!r} for {self.system} (see: {hint})") from None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._index)

    def groups(self) -> dict[str, list[Param]]:
        out: dict[str, list[Param]] = {}
        for p in self.params:
            out.setdefault(p.group, []).append(p)
        return out

    def coerce(self, name: str, value: Any) -> Any:
        return self[name].coerce(value)

    def labelled(self, labels: Mapping[str, tuple[str, str]]) -> "ParamSpace":
        """The same space with ``(symbol, words)`` filled in from ``labels``; a name that is
        not a parameter is an error (a stale table must not pass silently)."""
        unknown = [n for n in labels if n not in self._index]
        if unknown:
            raise ValueError(f"{self.system}: labels for unknown parameters {', '.join(unknown)}")
        return ParamSpace(self.system, tuple(
            replace(p, symbol=labels[p.name][0], words=labels[p.name][1]) if p.name in labels else p
            for p in self.params), reference=self.reference)

    def coerce_all(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Validate a mapping of values; unknown names and bad values raise :class:`ParamError`."""
        return {name: self.coerce(name, v) for name, v in values.items()}

    def check_complete(self, values: Mapping[str, Any], where: str) -> None:
        missing = [n for n in self.names if n not in values]
        if missing:
            raise ParamError(f"{where}: no value for {', '.join(missing)}")


def parse_assignments(space: ParamSpace, items: Iterable[str]) -> dict[str, Any]:
    """Parse ``NAME=VALUE`` strings (the CLI's ``--set``) into validated values."""
    out: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ParamError(f"--set expects NAME=VALUE, got {item!r}")
        name = name.strip()
        out[name] = space.coerce(name, text)
    return out
