"""Declared blocks of a machine and the flat-array layout a numba kernel runs on (issue 9).

A machine declares its sampled loop once, as an ordered tuple of :class:`Block`\\ s (its
``chain.py``). Each block names its parameters, its state (per channel — one per bearing
axis — or global), its coefficients, how it computes them from parameter values and the
sample period, its transfer functions (sampled and continuous) and what it does when it is
switched off or on and at touchdown. :class:`Layout` turns the chain into every index the
kernel uses: no slot is numbered by hand.

Slot names may carry a size, ``"ad[9]"``: the slot is then that many consecutive floats.
A block with a ``switch`` (the name of a boolean Param, e.g. ``enable_cg``) gets a
coefficient ``on`` (the switch, 0/1) and a global state ``active`` (whether it ran at the
last sample) without declaring them: the kernel's switch-on/off hooks compare the two.

The kernel stays one hand-written compiled loop (numba cannot iterate efficiently over
heterogeneous blocks); it reads its index constants from the layout at import, which numba
folds into the compiled code exactly as the former literal constants. Because numba's cache
does not notice a change in those constants, :meth:`Layout.key` is compiled into the kernel,
which returns it, and the machine's simulator recompiles a stale cached kernel
(:func:`ensure_current`).
"""

from __future__ import annotations

import collections.abc
import hashlib
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

_SIZED = re.compile(r"^([a-z_][a-z0-9_]*)(?:\[(\d+)\])?$")

#: declared behaviours of a block when its switch goes off / on and at touchdown; the kernel
#: implements them in the block's hook section (see docs/ARCHITECTURE.md)
RESET, HOLD, RUN, BUMPLESS = "reset", "hold", "run", "bumpless"


@dataclass(frozen=True)
class Block:
    """One block of a machine's sampled loop.

    ``coefficients(values, dt)`` returns the block's coefficient values in the order of
    ``coefs`` (a sized slot takes that many consecutive values). ``sampled_tf(values, dt)``
    and ``continuous_tf(values)`` give its linear input→output law as python-control
    systems (None for blocks that are not a controller element, e.g. the plant, whose
    model the analysis builds itself). Controller blocks also say how they are wired:
    ``signal = (input, output)`` and ``combine`` — ``"add"`` adds the block's output to the
    signal ``output``, ``"series"`` makes ``output`` the block applied to ``input``.
    """

    name: str
    params: tuple[str, ...] = ()
    state: tuple[str, ...] = ()            # per channel
    global_state: tuple[str, ...] = ()
    coefs: tuple[str, ...] = ()
    coefficients: Callable[[Mapping[str, Any], float], Sequence[float]] | None = None
    sampled_tf: Callable[..., Any] | None = None
    continuous_tf: Callable[..., Any] | None = None
    #: ``sampled_poly(values, dt) -> (num, den)``: the law of ``sampled_tf`` as numpy
    #: coefficient arrays in z (highest power first), for the python-control-free verdict
    sampled_poly: Callable[..., Any] | None = None
    switch: str | None = None              # boolean Param that turns the block on/off
    signal: tuple[str, str] | None = None  # controller blocks: (input, output) signal names
    combine: str | None = None             # "add" to the output signal, or "series" (replace it)
    on_switch_off: str = RUN
    on_switch_on: str = RUN
    on_touchdown: str = RUN
    label: str = ""                        # short name in reports ("C_g", "RC")
    doc: str = ""

    def all_coefs(self) -> tuple[str, ...]:
        return self.coefs + (("on",) if self.switch else ())

    def all_global_state(self) -> tuple[str, ...]:
        return self.global_state + (("active",) if self.switch else ())


def _slots(names: Sequence[str]) -> list[tuple[str, int]]:
    out = []
    for n in names:
        m = _SIZED.match(n)
        if not m:
            raise ValueError(f"bad slot name {n!r}")
        out.append((m.group(1), int(m.group(2) or 1)))
    return out


@dataclass
class Layout:
    """Flat float64 layout of a chain: coefficient vector, state vector, output columns.

    State: ``channels`` blocks of ``stride`` per-channel slots (channel c at ``c*stride``),
    then the global slots. ``coef(block, name)``, ``state(block, name)`` (offset inside a
    channel) and ``glob(block, name)`` give indices; ``n_coef`` and ``n_state`` the sizes.
    """

    blocks: tuple[Block, ...]
    channels: int = 1
    _coef: dict[str, tuple[int, int]] = field(default_factory=dict)
    _state: dict[str, tuple[int, int]] = field(default_factory=dict)
    _glob: dict[str, tuple[int, int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        names = [b.name for b in self.blocks]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate block names in {names}")
        o = 0
        for b in self.blocks:
            for n, k in _slots(b.all_coefs()):
                self._coef[f"{b.name}.{n}"] = (o, k)
                o += k
        self.n_coef = o
        o = 0
        for b in self.blocks:
            for n, k in _slots(b.state):
                self._state[f"{b.name}.{n}"] = (o, k)
                o += k
        self.stride = o
        o = self.channels * self.stride
        for b in self.blocks:
            for n, k in _slots(b.all_global_state()):
                self._glob[f"{b.name}.{n}"] = (o, k)
                o += k
        self.n_state = o
        #: per block: (block, first coefficient slot, number of slots, memo of its coefficients)
        self._fill = [(b, self._coef[f"{b.name}.{_slots(b.coefs)[0][0]}"][0] if b.coefs else 0,
                       sum(k for _, k in _slots(b.coefs)), _BlockMemo(b.coefficients)) for b in self.blocks]

    # ---- indices
    def block(self, name: str) -> Block:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(f"no block {name!r} (blocks: {', '.join(b.name for b in self.blocks)})")

    def coef(self, block: str, name: str) -> int:
        return self._coef[f"{block}.{name}"][0]

    def state(self, block: str, name: str) -> int:
        return self._state[f"{block}.{name}"][0]

    def glob(self, block: str, name: str) -> int:
        return self._glob[f"{block}.{name}"][0]

    def size(self, block: str, name: str) -> int:
        """Number of floats of a (sized) coefficient slot, e.g. 9 for ``"ad[9]"``."""
        return self._coef[f"{block}.{name}"][1]

    def key(self) -> int:
        """A fingerprint of every index (compiled into the kernel to detect a stale cache)."""
        text = repr((sorted(self._coef.items()), sorted(self._state.items()), sorted(self._glob.items()),
                     self.channels))
        return int(hashlib.sha1(text.encode()).hexdigest()[:12], 16)

    # ---- arrays
    def new_state(self) -> np.ndarray:
        return np.zeros(self.n_state)

    def new_coefficients(self) -> np.ndarray:
        return np.zeros(self.n_coef)

    def coefficients(self, values: Mapping[str, Any], dt: float) -> np.ndarray:
        """The coefficient vector: every block's ``coefficients(values, dt)`` in its slots,
        and each switch's ``on`` from its Param.

        Each block's result is remembered per distinct value set of the parameters it read
        (:class:`_BlockMemo`), so a sweep over k_g and k_rc discretises the plant and the
        repetitive filters once, not at every point (scipy's ``cont2discrete`` costs ~0.1–1 ms
        a call). The values are the same floats as a fresh computation's."""
        co = np.zeros(self.n_coef)
        for b, o, size, memo in self._fill:
            if b.coefficients is not None:
                vals = memo.get(values, dt)
                if vals is None:
                    vals = memo.compute(values, dt)
                    if vals.size != size:
                        raise ValueError(f"block {b.name}: {vals.size} coefficients for {size} slots")
                co[o:o + size] = vals
            if b.switch:
                co[self.coef(b.name, "on")] = float(values[b.switch])
        return co

    def params(self) -> tuple[str, ...]:
        """Every Param name the chain reads (each once, in chain order)."""
        seen: dict[str, None] = {}
        for b in self.blocks:
            for p in b.params + ((b.switch,) if b.switch else ()):
                seen[p] = None
        return tuple(seen)


#: distinct parameter sets remembered per block by :meth:`Layout.coefficients`
MEMO_SIZE = 4096

_ABSENT = object()


def _key(x: Any) -> Any:
    """A memo key that tells apart what ``==`` does not: 0.0 and −0.0, 1 and 1.0 and True."""
    return x.hex() if isinstance(x, float) else (type(x), x)


class _Reading(collections.abc.Mapping):
    """``values`` that records which names are read (every Mapping method goes through
    ``__getitem__``, so ``**v``, ``dict(v)`` and ``.get`` record too)."""

    def __init__(self, values: Mapping[str, Any]):
        self._values = values
        self.read: set[str] = set()

    def __getitem__(self, name: str) -> Any:
        self.read.add(name)
        return self._values[name]

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)


class _BlockMemo:
    """A block's coefficients by the values of the parameters its function *read* (recorded
    on every computation, not taken from its declaration) and the sample period.

    Sound for a pure function of (values, dt): a stored entry's key covers every name read
    when it was computed (the name set only grows; the memo is emptied when it does), so
    equal keys mean equal inputs to everything the computation looked at."""

    def __init__(self, fn: Callable[[Mapping[str, Any], float], Sequence[float]] | None):
        self._fn = fn
        self._names: tuple[str, ...] | None = None
        self._memo: dict[tuple, np.ndarray] = {}

    def _key(self, values: Mapping[str, Any], dt: float):
        get = values.get
        try:
            key = (_key(dt), *(_key(get(n, _ABSENT)) for n in self._names))
            hash(key)
        except TypeError:  # an unhashable value: no memo
            return None
        return key

    def get(self, values: Mapping[str, Any], dt: float) -> np.ndarray | None:
        if self._names is None:
            return None
        key = self._key(values, dt)
        return None if key is None else self._memo.get(key)

    def compute(self, values: Mapping[str, Any], dt: float) -> np.ndarray:
        rec = _Reading(values)
        vals = np.asarray(self._fn(rec, dt), dtype=float).ravel()
        vals.flags.writeable = False
        if self._names is None or not rec.read <= set(self._names):
            self._names = tuple(sorted(rec.read | set(self._names or ())))
            self._memo.clear()
        key = self._key(values, dt)
        if key is not None:
            if len(self._memo) >= MEMO_SIZE:
                self._memo.clear()
            self._memo[key] = vals
        return vals

    def clear(self) -> None:
        self._memo.clear()


def ensure_current(dispatcher, key: int, *probe_args) -> None:
    """Recompile ``dispatcher`` if its (possibly cached) compiled code was built for another
    layout: the kernel returns the layout key it was compiled with when called on
    ``probe_args`` (a zero-step call)."""
    if int(dispatcher(*probe_args)) != key:
        dispatcher.recompile()
        if int(dispatcher(*probe_args)) != key:  # pragma: no cover - would be a numba bug
            raise RuntimeError("kernel layout key mismatch after recompiling")


class Ready:
    """A kernel module's ``ready()``: :func:`ensure_current` on the first call in a process.
    ``probe_args()`` builds the zero-step call's arguments."""

    def __init__(self, dispatcher, key: int, probe_args: Callable[[], tuple]):
        self._dispatcher, self._key, self._probe_args, self._done = dispatcher, key, probe_args, False

    def __call__(self) -> None:
        if not self._done:
            ensure_current(self._dispatcher, self._key, *self._probe_args())
            self._done = True
