"""What a sweep or a Monte-Carlo study runs: grid axes, distributions, compared variants, metrics.

Parsed from the command line's ``--grid NAME=START:STOP:N`` (or ``NAME=V1,V2,...``),
``--vary NAME=uniform:A:B|normal:MU:SIGMA`` and ``--compare NAME=V1,V2``; every name and value
is checked against the system's :class:`~maglev_core.params.ParamSpace` before anything runs,
so a bad input is one line and nothing is written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..numbers import NumberError, parse_number
from ..params import Param, ParamError, ParamSpace

#: the most points one sweep or study may have (a guard against a typo like N=10000 on 3 axes)
MAX_POINTS = 2_000_000


def _number(text: str, what: str) -> float:
    """A number inside an option's text, read by the CLI's one parser (maglev_core.numbers)."""
    try:
        return parse_number(text)
    except NumberError as exc:
        raise ParamError(f"{what}: {exc}") from None


def _split_assignment(item: str, flag: str, form: str) -> tuple[str, str]:
    name, sep, rest = item.partition("=")
    if not sep or not name.strip() or not rest.strip():
        raise ParamError(f"{flag} expects {form}, got {item!r}")
    return name.strip(), rest.strip()


@dataclass(frozen=True)
class Axis:
    """One grid axis: a parameter and its values (in sweep order)."""

    name: str
    values: tuple[Any, ...]


def parse_axis(space: ParamSpace, item: str) -> Axis:
    """``NAME=START:STOP:N`` (N evenly spaced values, ends included) or ``NAME=V1,V2,...``."""
    name, rest = _split_assignment(item, "--grid", "NAME=START:STOP:N or NAME=V1,V2,...")
    p = space[name]
    if ":" in rest:
        parts = rest.split(":")
        if len(parts) != 3:
            raise ParamError(f"--grid {name}: expected START:STOP:N, got {rest!r}")
        if p.kind in ("bool", "choice"):
            raise ParamError(f"--grid {name}: a {p.kind} parameter takes a list V1,V2,..., not a range")
        start = p.coerce(_number(parts[0], f"--grid {name} START"))
        stop = p.coerce(_number(parts[1], f"--grid {name} STOP"))
        n = _number(parts[2], f"--grid {name} N")
        if n != int(n) or n < 1:
            raise ParamError(f"--grid {name}: N must be a whole number ≥ 1, got {parts[2]!r}")
        n = int(n)
        if n > MAX_POINTS:
            raise ParamError(f"--grid {name}: N = {n} is more than {MAX_POINTS} points")
        raw = np.linspace(float(start), float(stop), n) if n > 1 else np.array([float(start)])
        values = [p.coerce(float(x)) for x in raw]
        if p.kind == "int" and len(set(values)) < len(values):
            raise ParamError(f"--grid {name}: {n} points between {start} and {stop} repeat whole numbers")
    else:
        values = [p.coerce(x.strip()) for x in rest.split(",") if x.strip()]
        if not values:
            raise ParamError(f"--grid {name}: no values")
    return Axis(name, tuple(values))


def parse_axes(space: ParamSpace, items: Sequence[str], max_axes: int = 3) -> list[Axis]:
    if not items:
        raise ParamError("give at least one --grid NAME=START:STOP:N")
    if len(items) > max_axes:
        raise ParamError(f"at most {max_axes} --grid axes, got {len(items)}")
    axes = [parse_axis(space, item) for item in items]
    names = [a.name for a in axes]
    if len(set(names)) < len(names):
        raise ParamError(f"--grid names a parameter twice ({', '.join(names)})")
    n = math.prod(len(a.values) for a in axes)
    if n > MAX_POINTS:
        raise ParamError(f"the grid has {n} points, more than {MAX_POINTS}")
    return axes


def grid_points(axes: Sequence[Axis]) -> list[dict[str, Any]]:
    """All grid points, the last axis varying fastest (C order, as the N-D result is laid out)."""
    idx = np.indices([len(a.values) for a in axes]).reshape(len(axes), -1).T
    return [{a.name: a.values[j] for a, j in zip(axes, row)} for row in idx]


@dataclass(frozen=True)
class Distribution:
    """A random parameter of a Monte-Carlo study: ``uniform`` on [a, b] or ``normal`` (mu, sigma).

    Draws outside the parameter's allowed range are clipped to it (and counted)."""

    name: str
    kind: str
    a: float
    b: float
    param: Param

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.kind == "uniform":
            x = rng.uniform(self.a, self.b, n)
        else:
            x = rng.normal(self.a, self.b, n)
        return x

    def text(self) -> str:
        return f"{self.name}={self.kind}:{self.a:g}:{self.b:g}"


def parse_distribution(space: ParamSpace, item: str) -> Distribution:
    form = "NAME=uniform:A:B or NAME=normal:MU:SIGMA"
    name, rest = _split_assignment(item, "--vary", form)
    p = space[name]
    if p.kind not in ("float", "int"):
        raise ParamError(f"--vary {name}: only numeric parameters can vary (it is {p.kind})")
    parts = rest.split(":")
    if len(parts) != 3 or parts[0] not in ("uniform", "normal"):
        raise ParamError(f"--vary {name}: expected uniform:A:B or normal:MU:SIGMA, got {rest!r}")
    kind = parts[0]
    a = _number(parts[1], f"--vary {name} {'A' if kind == 'uniform' else 'MU'}")
    b = _number(parts[2], f"--vary {name} {'B' if kind == 'uniform' else 'SIGMA'}")
    if kind == "uniform":
        if a > b:
            raise ParamError(f"--vary {name}: uniform:A:B needs A ≤ B, got {a:g} > {b:g}")
        p.coerce(a), p.coerce(b)  # both ends inside the allowed range
    else:
        if b < 0:
            raise ParamError(f"--vary {name}: normal:MU:SIGMA needs SIGMA ≥ 0, got {b:g}")
        p.coerce(a)
    return Distribution(name, kind, a, b, p)


def draw_values(dists: Sequence[Distribution], runs: int, seed: int) -> tuple[list[dict[str, Any]], dict[str, int]]:
    """``runs`` random settings from ``seed`` (one generator, parameters drawn in the order given).

    Returns the settings and, per parameter, how many draws were clipped to its allowed range."""
    rng = np.random.default_rng(seed)
    columns, clipped = {}, {}
    for d in dists:
        x = d.draw(rng, runs)
        lo, hi = d.param.low, d.param.high
        clipped[d.name] = int(np.count_nonzero((x < lo) | (x > hi)))
        x = np.clip(x, lo, hi)
        if d.param.kind == "int":
            x = np.round(x)
        columns[d.name] = x
    return [{name: d.param.coerce(float(columns[name][k])) for name, d in zip(columns, dists)}
            for k in range(runs)], clipped


def parse_variants(space: ParamSpace, items: Sequence[str]) -> list[dict[str, Any]]:
    """``--compare NAME=V1,V2,...`` (several flags: every combination); the first variant is the baseline."""
    axes = []
    for item in items:
        name, rest = _split_assignment(item, "--compare", "NAME=V1,V2,...")
        values = [space.coerce(name, x.strip()) for x in rest.split(",") if x.strip()]
        if len(values) < 2:
            raise ParamError(f"--compare {name}: give at least two values, got {rest!r}")
        axes.append(Axis(name, tuple(values)))
    if len({a.name for a in axes}) < len(axes):
        raise ParamError("--compare names a parameter twice")
    return grid_points(axes) if axes else [{}]


def check_disjoint(*groups: tuple[str, Sequence[str]]) -> None:
    """A parameter may be set by only one of --set, --grid, --vary, --compare."""
    seen: dict[str, str] = {}
    for flag, names in groups:
        for n in names:
            if n in seen and seen[n] != flag:
                raise ParamError(f"{n} is given by both {seen[n]} and {flag}")
            seen[n] = flag


def parse_runs(runs: int) -> int:
    if runs < 1:
        raise ParamError(f"--runs must be ≥ 1, got {runs}")
    if runs > MAX_POINTS:
        raise ParamError(f"--runs {runs} is more than {MAX_POINTS}")
    return runs
