"""Stress intensity factors from the FEM solution on a slit mesh (mdemfx.fem.sif) against Tada's
closed forms, and the slit crack geometry (meshes/crack_plate.geo).

The reference problem (MDEM.md §9, §10 "central crack"): a central crack 2a = 1 m inclined at β in
a W = H = 80a plate (the finite-width correction √sec(πa/W) is 1.0004, neglected), uniaxial
tension σ on the top edge, bottom fixed in y, the lower-left corner fixed in x:
K_I = σ√(πa) cos²β, K_II = σ√(πa) sinβ cosβ at both tips, each in its right-handed tip frame
(x ahead of the tip, y = ẑ × x). Mesh: h_tip = a/50 within 0.3a of the tips, then growing by
0.1 per metre up to h = W/20 (about 18,000 triangles). Measured on that mesh: the interaction
integral 0.13-0.21 % low (relative) for β = 0, 30, 45, 60° at both tips, domain spread < 0.06 %
over r = 0.05…0.25 m; the displacement extrapolation within 0.8 % of K0 = σ√(πa). Tolerances:
0.5 % for the interaction integral, 3 % for the extrapolation.
"""
from __future__ import annotations

import numpy as np
import pytest

from mdemfx.errors import InputError
from mdemfx.material import Material, elasticity_matrix
from mdemfx.model import BodyForce, Fixed, InitialStress, Model, PorePressure, Traction

fem = pytest.importorskip("mdemfx.fem")
from mdemfx.fem import sif  # noqa: E402

A = 0.5                   # crack half length [m]
L = 80 * A                # plate size [m]
SIG = 10e6                # remote tension [Pa]
K0 = SIG * np.sqrt(np.pi * A)
E, NU = 10e9, 0.25
MESH = dict(W=L, H=L, a=A, h=L / 20, h_tip=A / 50, r_tip=0.3 * A, grow=0.1)
RADII = [0.1 * A, 0.2 * A, 0.3 * A, 0.5 * A]     # outer domain radii (r_inner = r / 2)


@pytest.fixture(scope="module")
def crack_mesh(make_mesh):
    def _m(**kw):
        return make_mesh("crack_plate.geo", **{**MESH, **kw})
    return _m


def _uniaxial(mesh, plane="strain", extra=(), top=SIG):
    return Model(mesh, Material.isotropic(E, NU, plane=plane),
                 [Fixed("bottom", "y"), Fixed("corner", "x"), Traction("top", (0.0, top)),
                  *extra])


def _tips(mesh):
    return {t: sif.tip_frame(mesh, t, "crack") for t in ("tip_a", "tip_b")}


# -- the geometry ---------------------------------------------------------------------------------
def test_slit_mesh_groups_and_faces(crack_mesh):
    beta = 30.0
    m = crack_mesh(beta=beta, slit=1)
    for g in ("domain", "bottom", "top", "left", "right", "crack", "crack_plus", "crack_minus",
              "tip_a", "tip_b", "corner", "corner_br"):
        m.group(g)
    e = np.array([np.cos(np.radians(beta)), np.sin(np.radians(beta))])
    nrm = np.array([-e[1], e[0]])
    c = np.array([L / 2, L / 2])
    ta, tb = m.points[m.nodes_of("tip_a")[0]], m.points[m.nodes_of("tip_b")[0]]
    assert np.allclose(ta, c - A * e, atol=1e-12) and np.allclose(tb, c + A * e, atol=1e-12)
    plus, minus = m.nodes_of("crack_plus"), m.nodes_of("crack_minus")
    # The faces share only the two tips; every other face node has a twin at the same place.
    shared = np.intersect1d(plus, minus)
    assert sorted(m.points[shared].round(9).tolist()) == sorted([ta.round(9).tolist(),
                                                                 tb.round(9).tolist()])
    assert plus.size == minus.size and np.array_equal(np.union1d(plus, minus),
                                                      m.nodes_of("crack"))
    inner_p, inner_m = np.setdiff1d(plus, shared), np.setdiff1d(minus, shared)
    op, om = np.lexsort(m.points[inner_p].T), np.lexsort(m.points[inner_m].T)
    assert np.abs(m.points[inner_p][op] - m.points[inner_m][om]).max() < 1e-12
    # No triangle has nodes of both faces except the tips; + face triangles lie on the +n side.
    tri = m.triangles
    hp, hm = np.isin(tri, inner_p).any(axis=1), np.isin(tri, inner_m).any(axis=1)
    assert not (hp & hm).any()
    side = (m.points[tri].mean(axis=1) - c) @ nrm
    assert (side[hp] > 0).all() and (side[hm] < 0).all()
    # Every crack edge is a boundary edge (one triangle), on both faces.
    key = np.sort(tri[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
    uniq, cnt = np.unique(key, axis=0, return_counts=True)
    bnd = {tuple(r) for r in uniq[cnt == 1]}
    for g in ("crack_plus", "crack_minus"):
        assert all(tuple(sorted(ed)) in bnd for ed in m.edges[g].tolist())
    # dolfinx sees the slit: its exterior facets are the plate edges and both crack faces.
    import dolfinx.mesh

    fm = fem.to_dolfinx(m)
    fm.dmesh.topology.create_connectivity(1, 2)
    n_ext = dolfinx.mesh.exterior_facet_indices(fm.dmesh.topology).size
    n_plate = sum(m.edges[g].shape[0] for g in ("bottom", "top", "left", "right"))
    assert n_ext == n_plate + m.edges["crack"].shape[0]


def test_embedded_crack_without_slit_and_second_crack(crack_mesh):
    m0 = crack_mesh(beta=30.0, slit=0, h=4.0, h_tip=A / 10)
    assert "crack_plus" not in m0.groups
    assert np.unique(m0.points.round(12), axis=0).shape[0] == m0.n_points   # nothing duplicated
    model = _uniaxial(m0)
    sol = fem.solve(model)
    x, d = sif.tip_frame(m0, "tip_b", "crack")
    with pytest.raises(InputError, match="not split"):
        sif.interaction_integral(model, sol, x, d, 0.2 * A)
    m2 = crack_mesh(beta=0.0, a2=A, beta2=-20.0, slit=1, h=4.0, h_tip=A / 10)
    for g in ("crack2", "crack2_plus", "crack2_minus", "tip2_a", "tip2_b"):
        m2.group(g)
    assert np.intersect1d(m2.nodes_of("crack2_plus"), m2.nodes_of("crack2_minus")).size == 2
    assert np.intersect1d(m2.nodes_of("crack"), m2.nodes_of("crack2")).size == 0


# -- auxiliary fields and material constants ----------------------------------------------------
@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_isotropic_constants(plane):
    mu, kappa, Ep = sif.isotropic_constants(elasticity_matrix(E, NU, plane))
    assert mu == pytest.approx(E / (2 * (1 + NU)), rel=1e-12)
    if plane == "strain":
        assert kappa == pytest.approx(3 - 4 * NU) and Ep == pytest.approx(E / (1 - NU ** 2))
    else:
        assert kappa == pytest.approx((3 - NU) / (1 + NU)) and Ep == pytest.approx(E)


def test_anisotropic_material_is_rejected():
    C = Material.orthotropic(E1=30e9, E2=8e9, nu12=0.3, G12=4e9, angle_deg=0.0).C
    with pytest.raises(InputError, match="anisotropic"):
        sif.isotropic_constants(C)


@pytest.mark.parametrize("mode", ["I", "II"])
def test_williams_fields_are_consistent(mode):
    """∂u/∂x against finite differences; σ = C ε(u); traction-free faces; √(2πr) σ ahead."""
    mu, kappa = E / (2 * (1 + NU)), 3 - 4 * NU
    C = elasticity_matrix(E, NU, "strain")
    rng = np.random.default_rng(1)
    r = rng.uniform(0.01, 1.0, 50)
    th = rng.uniform(-3.1, 3.1, 50)
    x, y = r * np.cos(th), r * np.sin(th)
    h = 1e-6
    f = sif.williams_fields(x, y, mu, kappa)[mode]
    fxp, fxm = (sif.williams_fields(x + s, y, mu, kappa)[mode] for s in (h, -h))
    fyp, fym = (sif.williams_fields(x, y + s, mu, kappa)[mode] for s in (h, -h))
    dux, duy = (fxp[3] - fxm[3]) / (2 * h), (fxp[4] - fxm[4]) / (2 * h)
    dvx, dvy = (fyp[3] - fym[3]) / (2 * h), (fyp[4] - fym[4]) / (2 * h)
    scale = np.abs(f[5:]).max()
    assert np.abs(f[5] - dux).max() < 1e-6 * scale and np.abs(f[6] - duy).max() < 1e-6 * scale
    s = C @ np.stack([dux, dvy, dvx + duy])
    assert np.abs(s - np.stack(f[:3])).max() < 1e-6 * np.abs(np.stack(f[:3])).max()
    for t in (np.pi, -np.pi + 1e-12):                     # faces: σ_yy = σ_xy = 0
        g = sif.williams_fields(np.array([0.3 * np.cos(t)]), np.array([0.3 * np.sin(t)]),
                                mu, kappa)[mode]
        assert abs(g[1][0]) < 1e-9 and abs(g[2][0]) < 1e-9
    g = sif.williams_fields(np.array([0.2]), np.array([0.0]), mu, kappa)[mode]
    assert np.sqrt(2 * np.pi * 0.2) * (g[1][0] if mode == "I" else g[2][0]) == pytest.approx(1.0)


# -- Tada: central inclined crack under uniaxial tension -----------------------------------------
@pytest.mark.parametrize("beta", [0.0, 30.0, 45.0, 60.0])
def test_inclined_central_crack(crack_mesh, beta):
    m = crack_mesh(beta=beta, slit=1)
    model = _uniaxial(m)
    sol = fem.solve(model)
    b = np.radians(beta)
    KI, KII = K0 * np.cos(b) ** 2, K0 * np.sin(b) * np.cos(b)
    for name, (x, d) in _tips(m).items():
        st = sif.domain_study(model, sol, x, d, RADII)
        assert st.spread < 5e-3, (name, st.spread)                 # domain independence
        for s in st.results:
            assert abs(s.K_I - KI) < 5e-3 * K0, (name, s)
            assert abs(s.K_II - KII) < 5e-3 * K0, (name, s)
            if beta:
                assert s.K_I / KI == pytest.approx(1, abs=5e-3)
                assert s.K_II / KII == pytest.approx(1, abs=5e-3)
            assert s.J / s.J_from_K == pytest.approx(1, abs=0.02)   # J of the FE fields alone
        smooth = sif.interaction_integral(model, sol, x, d, 0.3 * A, profile="smooth")
        assert abs(smooth.K_I - KI) < 5e-3 * K0 and abs(smooth.K_II - KII) < 5e-3 * K0
        cod = sif.displacement_extrapolation(model, sol, x, d, 0.4 * A)
        assert abs(cod.K_I - KI) < 0.03 * K0 and abs(cod.K_II - KII) < 0.03 * K0, (name, cod)


def test_plane_stress_gives_the_same_K(crack_mesh):
    """A traction-loaded plate: K does not depend on the elastic constants."""
    m = crack_mesh(beta=45.0, slit=1)
    x, d = sif.tip_frame(m, "tip_b", "crack")
    res = {}
    for plane in ("strain", "stress"):
        model = _uniaxial(m, plane)
        res[plane] = sif.interaction_integral(model, fem.solve(model), x, d, 0.3 * A)
    assert res["stress"].E_prime == pytest.approx(E)
    assert res["stress"].K_I == pytest.approx(res["strain"].K_I, rel=2e-3)
    assert res["stress"].K_II == pytest.approx(res["strain"].K_II, rel=2e-3)
    assert abs(res["stress"].K_II - 0.5 * K0) < 5e-3 * K0


def test_uniform_eigenstress_in_the_domain(crack_mesh):
    """Remote biaxial stress with shear, carried as tractions or as initial stress + pore pressure
    (total stress S = σ₀ − α Δp I): the same total stress field, hence the same K (to round-off),
    and K_I = S_nn √(πa), K_II = S_nt √(πa) (crack normal n, tangent t)."""
    beta = 30.0
    m = crack_mesh(beta=beta, slit=1)
    S = np.array([[4e6, 3e6], [3e6, 9e6]])                  # remote total stress
    dp, biot = -2e6, 0.8
    s0 = np.array([S[0, 0], S[1, 1], S[0, 1]]) + biot * dp * np.array([1, 1, 0])
    tr = [Traction(g, tuple(S @ np.array(nv, float)))
          for g, nv in (("top", (0, 1)), ("left", (-1, 0)), ("right", (1, 0)), ("bottom", (0, -1)))]
    sup = [Fixed("bottom", "y"), Fixed("corner", "x")]
    mat = Material.isotropic(E, NU, biot=biot)
    a_model = Model(m, mat, sup + tr)
    b_model = Model(m, mat, sup + tr + [InitialStress(tuple(s0)), PorePressure("domain", dp)])
    a_sol, b_sol = fem.solve(a_model), fem.solve(b_model)
    assert np.abs(b_sol.displacement).max() < 0.5 * np.abs(a_sol.displacement).max()
    t = np.array([np.cos(np.radians(beta)), np.sin(np.radians(beta))])
    n = np.array([-t[1], t[0]])
    KI, KII = n @ S @ n * np.sqrt(np.pi * A), t @ S @ n * np.sqrt(np.pi * A)
    Kref = np.hypot(KI, KII)
    for name, (x, d) in _tips(m).items():
        ka = sif.interaction_integral(a_model, a_sol, x, d, 0.3 * A)
        kb = sif.interaction_integral(b_model, b_sol, x, d, 0.3 * A)
        assert kb.K_I == pytest.approx(ka.K_I, rel=1e-7) and kb.K_II == pytest.approx(ka.K_II,
                                                                                     rel=1e-7)
        assert kb.J == pytest.approx(ka.J, rel=1e-7)
        assert abs(ka.K_I - KI) < 5e-3 * Kref and abs(ka.K_II - KII) < 5e-3 * Kref, (name, ka)
    # An eigenstress that is not uniform over the domain is refused (here: faked on the solution).
    from dataclasses import replace

    x, d = sif.tip_frame(m, "tip_b", "crack")
    ahead = ((m.points[m.triangles].mean(axis=1) - x) @ d > 0).astype(float)
    bad = replace(a_sol, total_stress=a_sol.total_stress + 1e6 * ahead[:, None] * [1, 1, 0])
    with pytest.raises(InputError, match="not uniform"):
        sif.interaction_integral(a_model, bad, x, d, 0.3 * A)


def test_body_force_gradient(crack_mesh):
    """Gravity: the uncracked stress σ_yy = σ_top − γ (H − y), σ_xx = σ_xy = 0 varies along the
    crack, and K(±a) = √(πa) (p₀ ± p₁ a/2) for crack loads linear in s (Tada). That field's own
    tractions are applied on the top and the bottom, and only rigid motions are fixed (a bottom
    roller would not fit it: ε_xx varies with y when ν ≠ 0). The body-force term of the
    interaction integral keeps the result domain independent: without it K_II drifts by 2.5 %
    over these radii."""
    beta, gam = 30.0, 2e6                                    # γ = ρg [N/m³], exaggerated
    sc = 5e6                                                 # σ_yy at the crack centre
    top = sc + gam * L / 2
    m = crack_mesh(beta=beta, slit=1)
    model = Model(m, Material.isotropic(E, NU),
                  [Fixed("corner"), Fixed("corner_br", "y"), Traction("top", (0.0, top)),
                   Traction("bottom", (0.0, -(top - gam * L))), BodyForce((0.0, -gam))])
    sol = fem.solve(model)
    b = np.radians(beta)
    grad = gam * np.sin(b)                                   # dσ_yy/ds along the crack
    rt = np.sqrt(np.pi * A)
    load = {"tip_b": sc + grad * A / 2, "tip_a": sc - grad * A / 2}
    for name, (x, d) in _tips(m).items():
        st = sif.domain_study(model, sol, x, d, RADII)
        KI, KII = rt * load[name] * np.cos(b) ** 2, rt * load[name] * np.sin(b) * np.cos(b)
        Kref = rt * sc
        assert st.spread < 5e-3, (name, st.spread)
        assert abs(st.K_I - KI) < 5e-3 * Kref and abs(st.K_II - KII) < 5e-3 * Kref, (name, st)


# -- misuse -------------------------------------------------------------------------------------
def test_domain_reaching_the_other_tip_is_rejected(crack_mesh):
    m = crack_mesh(beta=0.0, slit=1)
    model = _uniaxial(m)
    sol = fem.solve(model)
    x, d = sif.tip_frame(m, "tip_b", "crack")
    with pytest.raises(InputError, match="other end"):
        sif.interaction_integral(model, sol, x, d, 2.5 * A)           # holds tip_a
    with pytest.raises(InputError, match="reaches a boundary"):
        sif.interaction_integral(model, sol, x, d, L / 2)             # reaches the plate edges
    with pytest.raises(InputError, match="not split|reaches a boundary"):
        sif.interaction_integral(model, sol, x, -d, 0.2 * A)       # direction into the crack
    with pytest.raises(InputError, match="r_inner"):
        sif.interaction_integral(model, sol, x, d, 0.2 * A, r_inner=0.3 * A)
