"""Shared fixtures: meshes made from the geometry sources in meshes/ (cached per session)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mdemfx.mesh import generate, read_msh, reorder

ROOT = Path(__file__).resolve().parent.parent
MESHES = ROOT / "meshes"


@pytest.fixture(scope="session")
def mesh_cache(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("meshes")


@pytest.fixture(scope="session")
def make_mesh(mesh_cache):
    """make_mesh(geo_name, locality=True, **params) -> Mesh, meshed once per parameter set."""
    def _make(geo: str, locality: bool = True, **params):
        path = generate(MESHES / geo, params=params, cache_dir=mesh_cache)
        m = read_msh(path)
        return reorder(m) if locality else m
    return _make


@pytest.fixture(scope="session")
def rect_mesh(make_mesh):
    return make_mesh("rectangle.geo", W=2.0, H=1.0, h=0.1)


@pytest.fixture(scope="session")
def plate_mesh(make_mesh):
    """The notched plate with a hole and an inclusion, coarse (about 8,000 clusters)."""
    return make_mesh("notched_plate.geo", h=0.06, h_tip=0.006)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
