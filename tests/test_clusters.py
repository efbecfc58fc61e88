"""Exactness of the cluster mapping (Eqs. 1-6) and input validation."""
from __future__ import annotations

import numpy as np
import pytest

from mdemfx import clusters
from mdemfx.material import InputError, Material, elasticity_matrix


def _random_triangles(rng, n=200):
    """Distorted triangles (equilateral ± 30 % jitter, any rotation, sizes 1e-2..1e1)."""
    eq = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]])
    p = eq[None] + rng.uniform(-0.3, 0.3, size=(n, 3, 2))
    a = rng.uniform(0, 2 * np.pi, n)
    R = np.stack([np.stack([np.cos(a), -np.sin(a)], 1), np.stack([np.sin(a), np.cos(a)], 1)], 1)
    p = np.einsum("cij,ckj->cki", R, p) * rng.uniform(0.01, 10, size=(n, 1, 1))
    p += rng.uniform(-100, 100, size=(n, 1, 2))
    return p.reshape(-1, 2), np.arange(n * 3).reshape(-1, 3)


def _B(points, tri):
    """Independent P1 strain-displacement matrices (nc, 3, 6)."""
    p = points[tri]
    x, y = p[..., 0], p[..., 1]
    A2 = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    b = np.stack([y[:, 1] - y[:, 2], y[:, 2] - y[:, 0], y[:, 0] - y[:, 1]], 1) / A2[:, None]
    c = np.stack([x[:, 2] - x[:, 1], x[:, 0] - x[:, 2], x[:, 1] - x[:, 0]], 1) / A2[:, None]
    B = np.zeros((tri.shape[0], 3, 6))
    B[:, 0, 0::2] = b
    B[:, 1, 1::2] = c
    B[:, 2, 0::2] = c
    B[:, 2, 1::2] = b
    return B, A2 / 2


@pytest.mark.parametrize("C", [
    elasticity_matrix(10e9, 0.25, "strain"),
    elasticity_matrix(10e9, 0.45, "stress"),
    elasticity_matrix(30e9, -0.6, "strain"),
    Material.orthotropic(40e9, 5e9, 0.3, 3e9, 37.0).C,
])
def test_eq6_identity_and_p1_stiffness(rng, C):
    pts, tri = _random_triangles(rng)
    t = 0.7
    g = clusters.geometry(pts, tri)
    K = clusters.kbar(g, C, thickness=t)
    # Eq. 6: C = Mᵀ K̄ M / (A t), to round-off.
    back = np.einsum("cei,cef,cfj->cij", g.M, K, g.M) / (t * g.area[:, None, None])
    assert np.abs(back - C).max() <= 1e-12 * np.abs(C).max()
    # K̄ symmetric; Gᵀ K̄ G equals the P1 stiffness t A Bᵀ C B.
    assert np.allclose(K, np.transpose(K, (0, 2, 1)), rtol=0, atol=1e-14 * np.abs(K).max())
    B, A = _B(pts, tri)
    Ke_fem = t * A[:, None, None] * np.einsum("cki,kl,clj->cij", B, C, B)
    Ke = clusters.element_stiffness(g, K)
    scale = np.abs(Ke_fem).max(axis=(1, 2), keepdims=True)
    assert (np.abs(Ke - Ke_fem) / scale).max() < 1e-11
    # u_n = M ε (Eq. 4) and G = M B.
    G = clusters.contact_matrix(g)
    assert np.abs(G - np.einsum("cij,cjk->cik", g.M, B)).max() < 1e-11 * np.abs(G).max()


def test_stress_force_roundtrip_and_eq2(rng):
    pts, tri = _random_triangles(rng, 50)
    g = clusters.geometry(pts, tri)
    sig = rng.normal(size=(g.area.size, 3)) * 1e6
    f = clusters.forces_from_stress(g, sig, 2.0)
    assert np.allclose(clusters.stress_from_forces(g, f, 2.0), sig, rtol=1e-10, atol=1e-4)


def test_max_eigenvalue_matches_dense(rng):
    pts, tri = _random_triangles(rng, 40)
    g = clusters.geometry(pts, tri)
    K = clusters.kbar(g, elasticity_matrix(5e9, 0.3))
    lam = clusters.max_eigenvalue(g, K)
    dense = np.linalg.eigvalsh(clusters.element_stiffness(g, K))[:, -1]
    assert np.allclose(lam, dense, rtol=1e-10)


def test_rigid_modes_in_null_space(rng):
    pts, tri = _random_triangles(rng, 30)
    g = clusters.geometry(pts, tri)
    Ke = clusters.element_stiffness(g, clusters.kbar(g, elasticity_matrix(1e9, 0.2)))
    p = pts[tri]
    for mode in (np.tile([1.0, 0.0], 3), np.tile([0.0, 1.0], 3)):
        r = np.einsum("cij,j->ci", Ke, mode)
        assert np.abs(r).max() < 1e-9 * np.abs(Ke).max()
    rot = np.stack([-p[..., 1], p[..., 0]], axis=2).reshape(-1, 6)
    r = np.einsum("cij,cj->ci", Ke, rot)
    assert np.abs(r).max() < 1e-9 * np.abs(Ke).max() * np.abs(p).max()


def test_degenerate_and_inverted_triangles_are_named():
    pts = np.array([[0, 0], [1, 0], [0, 1], [2, 0], [3, 0], [4, 0.0]])
    with pytest.raises(InputError, match=r"triangle 1 is degenerate: vertices \[3, 4, 5\]"):
        clusters.geometry(pts, np.array([[0, 1, 2], [3, 4, 5]]))
    with pytest.raises(InputError, match=r"triangle 0 is inverted"):
        clusters.geometry(pts, np.array([[0, 2, 1]]))


@pytest.mark.parametrize("kwargs, match", [
    (dict(E=0.0, nu=0.2), "Young's modulus"),
    (dict(E=-1e9, nu=0.2), "Young's modulus"),
    (dict(E=1e9, nu=0.5), r"Poisson's ratio nu must lie in \(-1, 0.5\)"),
    (dict(E=1e9, nu=-1.0), "Poisson's ratio"),
    (dict(E=1e9, nu=0.2, density=0.0), "density"),
    (dict(E=1e9, nu=0.2, plane="axisym"), "plane must be"),
])
def test_bad_material_inputs(kwargs, match):
    with pytest.raises(InputError, match=match):
        Material.isotropic(**kwargs)


def test_non_spd_C_rejected():
    with pytest.raises(InputError, match="positive definite"):
        Material(np.diag([1e9, -1e9, 1e9]))
    with pytest.raises(InputError, match="symmetric"):
        Material(np.array([[1e9, 2e8, 0], [0, 1e9, 0], [0, 0, 1e8]]))


def test_orthotropic_rotation():
    m0 = Material.orthotropic(40e9, 5e9, 0.3, 3e9, 0.0).C
    m90 = Material.orthotropic(40e9, 5e9, 0.3, 3e9, 90.0).C
    assert np.isclose(m90[0, 0], m0[1, 1]) and np.isclose(m90[1, 1], m0[0, 0])
    assert np.isclose(m90[2, 2], m0[2, 2])
