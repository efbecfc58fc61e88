"""The crack opening measured from the displacement beside a crack line
(mdemfx.fracture.opening): point location, exactness on linear fields, the traction-free
extent, bad inputs."""
from __future__ import annotations

import numpy as np
import pytest

from mdemfx.errors import InputError
from mdemfx.fracture.opening import (crack_opening, locate, sample_displacement,
                                     traction_free_extent)


def test_locate_finds_the_holding_triangle_and_flags_points_outside(make_grid, rng):
    m = make_grid(7, 5, lx=2.0, ly=1.0)
    q = np.column_stack([rng.uniform(0, 2, 200), rng.uniform(0, 1, 200)])
    cell, lam = locate(m.points, m.triangles, np.vstack([q, [[2.5, 0.5], [-0.1, 0.2]]]))
    assert np.all(cell[:200] >= 0) and np.all(cell[200:] == -1)
    assert np.all(lam[:200] >= -1e-12)
    back = np.einsum("mi,mij->mj", lam[:200], m.points[m.triangles[cell[:200]]])
    assert np.allclose(back, q, atol=1e-13)


def test_linear_fields_are_sampled_exactly(make_grid, rng):
    """P1 holds a linear field exactly: u = A x + b sampled anywhere equals it, and the jump
    across a vertical line at ±d is 2 d (A n) in opening and slip."""
    m = make_grid(9, 9)
    A = np.array([[2e-4, -1e-4], [3e-4, 5e-5]])
    b = np.array([1e-3, -2e-3])
    u = m.points @ A.T + b
    q = rng.uniform(0.05, 0.95, (50, 2))
    assert np.allclose(sample_displacement(m.points, m.triangles, u, q), q @ A.T + b,
                       rtol=0, atol=1e-15)
    d = 0.1
    pr = crack_opening(m.points, m.triangles, u, np.array([[0.5, 0.2], [0.5, 0.8]]),
                       offset=d, spacing=0.05)
    assert pr["s"][0] == 0.0 and np.isclose(pr["s"][-1], 0.6)
    n, t = np.array([-1.0, 0.0]), np.array([0.0, 1.0])
    jump = A @ (2 * d * n)
    assert np.allclose(pr["opening"], jump @ n, rtol=1e-12, atol=1e-18)
    assert np.allclose(pr["slip"], jump @ t, rtol=1e-12, atol=1e-18)
    # A rigid translation opens nothing.
    z = crack_opening(m.points, m.triangles, np.tile(b, (m.n_points, 1)),
                      np.array([[0.5, 0.2], [0.5, 0.8]]), offset=d, spacing=0.05)
    assert np.allclose(z["opening"], 0.0, atol=1e-18)


def test_traction_free_extent_interpolates_the_crossing():
    s = np.linspace(0.0, 2.0, 9)
    w_c = 1e-4
    assert np.isclose(traction_free_extent(s, w_c * (2.0 - s), w_c), 1.0)
    assert traction_free_extent(s, np.full(9, 0.5 * w_c), w_c) == 0.0
    assert traction_free_extent(s, np.full(9, 2 * w_c), w_c) == 2.0
    w = w_c * (2.0 - s)
    w[2] = np.nan                                       # outside the mesh: below w_c
    assert np.isclose(traction_free_extent(s, w, w_c), 0.25)


def test_bad_inputs_are_one_line_errors(make_grid):
    m = make_grid(3)
    u = np.zeros((m.n_points, 2))
    with pytest.raises(InputError, match="path"):
        crack_opening(m.points, m.triangles, u, np.array([[0.5, 0.5]]), 0.1, 0.1)
    with pytest.raises(InputError, match="no length"):
        crack_opening(m.points, m.triangles, u, np.array([[0.5, 0.5], [0.5, 0.5]]), 0.1, 0.1)
    with pytest.raises(InputError, match="offset and spacing"):
        crack_opening(m.points, m.triangles, u, np.array([[0.5, 0.1], [0.5, 0.9]]), 0.0, 0.1)
    with pytest.raises(InputError, match="w_c"):
        traction_free_extent(np.array([0.0, 1.0]), np.array([1.0, 0.0]), 0.0)
    with pytest.raises(InputError, match="equal 1-D"):
        traction_free_extent(np.array([0.0, 1.0]), np.array([1.0]), 1.0)
    with pytest.raises(InputError, match="finite"):
        locate(m.points, m.triangles, np.array([[np.nan, 0.0]]))


def test_beam_opening_free_length_of_a_hinge(mesh_cache):
    """three_point_bend.opening_free_length on the quick unstructured beam, its two halves
    turned rigidly by ±θ about the top of mid-span (a hinge): the opening at height y is
    2θ(W − y) exactly (the sample points 2h off the line lie in rigid clusters), so the
    traction-free length is W − w_c/(2θ) − a0."""
    import sys
    from types import SimpleNamespace

    from conftest import ROOT
    sys.path.insert(0, str(ROOT / "workflows"))
    import three_point_bend as tpb

    m = tpb.build_mesh(3e-3, slit=True, quick=True, lattice=False)
    x, y = m.points[:, 0], m.points[:, 1]
    w_c = tpb.H_C * tpb.F_T / tpb.H_SOFT
    theta = w_c / (2 * 0.6 * tpb.W)            # w = w_c at y = 0.4 W
    side = np.where(x > 0, 1.0, -1.0)
    # The nodes on the line itself (notch faces apart) move with their own side's half.
    u = np.column_stack([side * theta * (tpb.W - y), side * theta * x])
    got = tpb.opening_free_length(m, SimpleNamespace(displacement=u))
    assert got["w_c"] == w_c
    assert np.isclose(got["length"], 0.4 * tpb.W - tpb.A0, rtol=0, atol=1e-9)
    assert np.isclose(got["mouth_opening"], 2 * theta * (tpb.W - tpb.A0), rtol=1e-12)
