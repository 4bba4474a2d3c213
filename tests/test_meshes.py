"""app/meshes.py: a mesh from the cache is trimesh's, bit for bit; a start with the cache filled
does not import trimesh."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from app import meshes

ROOT = Path(__file__).resolve().parents[1]

RECIPES = [
    lambda: meshes.ring(0.02, 0.05, 0.01, 0.1),
    lambda: meshes.disc(0.01, 0.3, 0.0, sections=48),
    lambda: meshes.radial_box(math.pi / 3, 0.02, 0.04, 0.01, 0.02, -0.1),
    lambda: meshes.radial_rod(0.5, 0.012, 0.03, 0.002, 0.05),
    lambda: meshes.box((0.0, 0.1, 0.2), (0.3, 0.02, 0.01)),
    lambda: meshes.arrow(0.05, 0.002).apply_translation((0.01, -0.02, 0.005)),
    lambda: meshes.merge([meshes.ring(0.01, 0.02, 0.01, 0.0), meshes.box((0, 0, 0), (0.01, 0.01, 0.01))]),
]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    return tmp_path / "maglev_meshes"


@pytest.mark.parametrize("make", RECIPES)
def test_built_then_cached_arrays_are_trimeshs(cache, make):
    want = make().build()
    first = make()                      # not in the cache: built, then written
    assert np.array_equal(first.vertices, want.vertices) and np.array_equal(first.faces, want.faces)
    assert len(list(cache.glob("*.npz"))) == 1
    again = make()                      # read back from the file
    assert again.vertices.dtype == np.asarray(want.vertices).dtype and again.faces.dtype == np.asarray(want.faces).dtype
    assert np.array_equal(again.vertices, want.vertices) and np.array_equal(again.faces, want.faces)


def test_other_sizes_are_another_entry_and_a_damaged_file_is_rebuilt(cache):
    a, b = meshes.ring(0.02, 0.05, 0.01, 0.1), meshes.ring(0.02, 0.05, 0.01, 0.1000001)
    assert not np.array_equal(a.vertices, b.vertices)
    files = sorted(cache.glob("*.npz"))
    assert len(files) == 2
    for f in files:
        f.write_bytes(b"not a numpy file")
    c = meshes.ring(0.02, 0.05, 0.01, 0.1)
    assert np.array_equal(c.vertices, a.vertices)


def test_a_warm_start_does_not_import_trimesh(tmp_path):
    """The three scenes built twice in fresh processes sharing a cache: the second one reads
    every mesh from it (the dashboard's start builds the same scenes)."""
    code = ("import sys, viser\n"
            "from maglev_core.presets import load_preset\n"
            "from app.scene_bearing import BearingScene\n"
            "from app.scene_table import TableScene\n"
            "from app.scene_rotor import RotorScene\n"
            "server = viser.ViserServer(host='127.0.0.1', port=0, verbose=False)\n"
            "for scene, preset in ((BearingScene, 'xu2017'), (TableScene, 'hu2009'), (RotorScene, 'xu2017-rotor')):\n"
            "    scene(server, dict(load_preset(preset).values))\n"
            "imported = 'trimesh' in sys.modules\n"
            "server.stop()\n"
            "print('trimesh imported:', imported)\n")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=ROOT, env=env)
            for _ in range(2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    assert [r.stdout.strip().splitlines()[-1] for r in runs] == ["trimesh imported: True", "trimesh imported: False"]
