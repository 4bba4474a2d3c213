"""Small trimesh helpers: primitives placed with an axis, a radius and an angle.

Conventions shared by both scenes: metres, viser's +Z up. The bearing's rotor axis is
world +X; its radial axes X and Y lie in the world y-z plane at 45 deg to the vertical
(gravity loads both, as in Xu 2017). An angle ``theta`` in that plane is measured from
the bearing's X axis towards its Y axis.

Each helper returns a :class:`Mesh`: the recipe (which primitive, its sizes and placement),
built by trimesh when its ``vertices`` / ``faces`` are first read. Those arrays are kept on
disk (:func:`cache_dir`), keyed by the recipe, this file's source and trimesh's version, so
a start with the cache filled does not import trimesh at all: it costs ~0.4 s of CPU (it pulls
in scipy.spatial, scipy.ndimage, networkx) and the scenes need only its arrays. A new recipe,
a change to this file or another trimesh builds them again; the cached arrays are trimesh's
own (float64 vertices, int64 faces), so a scene is the same from the cache as built.
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

if TYPE_CHECKING:
    import trimesh

S2 = math.sqrt(0.5)
BEARING_X = np.array([0.0, S2, S2])    # world direction of the bearing's X axis
BEARING_Y = np.array([0.0, -S2, S2])   # world direction of the bearing's Y axis
_X = [1.0, 0.0, 0.0]
_Y = [0.0, 1.0, 0.0]


def radial_dir(theta: float) -> np.ndarray:
    """World unit vector at angle ``theta`` (rad) in the bearing plane."""
    return math.cos(theta) * BEARING_X + math.sin(theta) * BEARING_Y


class Mesh:
    """A mesh as a recipe: ``op`` (a builder below) and its arguments (numbers, or meshes
    for ``merge``). :attr:`vertices` and :attr:`faces` come from the cache or from
    :meth:`build` (trimesh)."""

    def __init__(self, op: str, args: tuple):
        self.op, self.args = op, args
        self._arrays: tuple[np.ndarray, np.ndarray] | None = None

    def recipe(self) -> str:
        """The exact recipe (``repr`` of every float is exact), the cache's key."""
        args = ", ".join(a.recipe() if isinstance(a, Mesh) else repr(a) for a in self.args)
        return f"{self.op}({args})"

    def build(self) -> trimesh.Trimesh:
        """The trimesh mesh (imports trimesh)."""
        return _BUILDERS[self.op](*(a.build() if isinstance(a, Mesh) else a for a in self.args))

    def apply_translation(self, offset) -> Mesh:
        """Moved by ``offset`` (in place, as trimesh's method of the same name)."""
        self.op, self.args = "translate", (Mesh(self.op, self.args), tuple(float(c) for c in offset))
        self._arrays = None
        return self

    @property
    def vertices(self) -> np.ndarray:
        return self._cached()[0]

    @property
    def faces(self) -> np.ndarray:
        return self._cached()[1]

    def _cached(self) -> tuple[np.ndarray, np.ndarray]:
        if self._arrays is None:
            self._arrays = _load_or_build(self)
        return self._arrays


def ring(r_in: float, r_out: float, width: float, x: float) -> Mesh:
    """Annulus around the shaft axis, centred at axial position ``x``."""
    return Mesh("ring", (r_in, r_out, width, x))


def disc(radius: float, width: float, x: float, sections: int = 64) -> Mesh:
    """Solid cylinder on the shaft axis, centred at axial position ``x``."""
    return Mesh("disc", (radius, width, x, sections))


def radial_box(theta: float, r0: float, r1: float, tangential: float, axial: float, x: float) -> Mesh:
    """Box spanning radii ``r0..r1`` in direction ``theta``, centred at axial ``x``."""
    return Mesh("radial_box", (theta, r0, r1, tangential, axial, x))


def radial_rod(theta: float, r0: float, r1: float, radius: float, x: float) -> Mesh:
    """Cylinder along direction ``theta`` from radius ``r0`` to ``r1`` (a probe)."""
    return Mesh("radial_rod", (theta, r0, r1, radius, x))


def box(center: tuple[float, float, float], extents: tuple[float, float, float]) -> Mesh:
    return Mesh("box", (tuple(center), tuple(extents)))


def arrow(length: float, radius: float) -> Mesh:
    """Arrow pointing down (-Z) with its tip at the origin."""
    return Mesh("arrow", (length, radius))


def merge(meshes: list[Mesh]) -> Mesh:
    return Mesh("merge", tuple(meshes))


# -- the builders (trimesh) -------------------------------------------------------------------
def _trimesh():
    import trimesh   # noqa: PLC0415 - only when a mesh is not in the cache (module docstring)
    from trimesh.transformations import rotation_matrix, translation_matrix   # noqa: PLC0415

    return trimesh, rotation_matrix, translation_matrix


def _about_shaft(theta: float) -> np.ndarray:
    # rotation about world x taking local +z to radial_dir(theta): phi = theta - 45 deg
    return _trimesh()[1](theta - math.pi / 4, _X)


def _ring(r_in, r_out, width, x):
    tm, rot, move = _trimesh()
    m = tm.creation.annulus(r_min=r_in, r_max=r_out, height=width, sections=64)
    m.apply_transform(move([x, 0, 0]) @ rot(math.pi / 2, _Y))
    return m


def _disc(radius, width, x, sections):
    tm, rot, move = _trimesh()
    m = tm.creation.cylinder(radius=radius, height=width, sections=sections)
    m.apply_transform(move([x, 0, 0]) @ rot(math.pi / 2, _Y))
    return m


def _radial_box(theta, r0, r1, tangential, axial, x):
    tm, _, move = _trimesh()
    m = tm.creation.box(extents=[axial, tangential, r1 - r0])
    m.apply_transform(move([x, 0, 0]) @ _about_shaft(theta) @ move([0, 0, 0.5 * (r0 + r1)]))
    return m


def _radial_rod(theta, r0, r1, radius, x):
    tm, _, move = _trimesh()
    m = tm.creation.cylinder(radius=radius, height=r1 - r0, sections=24)
    m.apply_transform(move([x, 0, 0]) @ _about_shaft(theta) @ move([0, 0, 0.5 * (r0 + r1)]))
    return m


def _box(center, extents):
    m = _trimesh()[0].creation.box(extents=list(extents))
    m.apply_translation(center)
    return m


def _arrow(length, radius):
    tm, rot, move = _trimesh()
    shaft = tm.creation.cylinder(radius=radius, height=0.7 * length, sections=16)
    shaft.apply_translation([0, 0, 0.3 * length + 0.35 * length])
    head = tm.creation.cone(radius=2.5 * radius, height=0.3 * length, sections=16)
    head.apply_transform(move([0, 0, 0.3 * length]) @ rot(math.pi, _X))
    return tm.util.concatenate([shaft, head])


def _merge(*built):
    return _trimesh()[0].util.concatenate(list(built))


def _translate(built, offset):
    built.apply_translation(offset)
    return built


_BUILDERS: dict[str, Callable[..., Any]] = {
    "ring": _ring, "disc": _disc, "radial_box": _radial_box, "radial_rod": _radial_rod, "box": _box,
    "arrow": _arrow, "merge": _merge, "translate": _translate,
}


# -- the cache ---------------------------------------------------------------------------------
def cache_dir() -> Path:
    """Beside numba's cache: ``$NUMBA_CACHE_DIR/maglev_meshes`` when that is set (so a
    benchmark's cold start is cold for both), else this package's ``__pycache__/maglev_meshes``
    (where numba and Python keep theirs)."""
    base = os.environ.get("NUMBA_CACHE_DIR")
    return (Path(base) if base else Path(__file__).resolve().parent / "__pycache__") / "maglev_meshes"


@functools.lru_cache(maxsize=1)
def _versions() -> str:
    """This file's source and trimesh's version: a change to either builds every mesh again."""
    from importlib.metadata import PackageNotFoundError, version   # noqa: PLC0415

    try:
        trimesh_version = version("trimesh")
    except PackageNotFoundError:   # pragma: no cover - trimesh is a dependency
        trimesh_version = "?"
    return hashlib.sha256(Path(__file__).read_bytes()).hexdigest() + trimesh_version


def _load_or_build(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    key = hashlib.sha256((_versions() + mesh.recipe()).encode()).hexdigest()[:32]
    path = cache_dir() / f"{key}.npz"
    try:
        with np.load(path, allow_pickle=False) as z:
            return z["vertices"], z["faces"]
    except (OSError, KeyError, ValueError):   # not built yet (or unreadable): build it
        pass
    built = mesh.build()
    arrays = (np.asarray(built.vertices), np.asarray(built.faces))
    tmp = path.with_name(f".{key}.{os.getpid()}.part")
    try:   # whole or not at all (another process may read it meanwhile)
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(tmp, "wb") as fh:
            np.savez(fh, vertices=arrays[0], faces=arrays[1])
        os.replace(tmp, path)
    except OSError:   # a read-only place: no cache, the mesh is built on every start
        tmp.unlink(missing_ok=True)
    return arrays
