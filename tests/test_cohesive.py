"""The cohesive crack on the symmetry line (mdemfx.fem.cohesive, Petersson's influence matrices):
exactness (reciprocity, energy), cross-implementation (the FEM twin's solve), analytical bounds
(LEFM, strength), mesh convergence, bad input. The beam of workflows/three_point_bend.py, coarse
ligament spacings (2 and 1 mm)."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from mdemfx import fem  # noqa: E402
from mdemfx.errors import InputError  # noqa: E402
from mdemfx.fem.cohesive import (half_beam_model, ligament_influence, linear_softening_wc,  # noqa: E402
                                 petersson)
from mdemfx.fracture import specimens as sp  # noqa: E402
from mdemfx.material import Material  # noqa: E402
from mdemfx.model import Displacement, Fixed, Model  # noqa: E402

MM = 1e-3
W, S, A0, B = 99.9 * MM, 254 * MM, 15 * MM, 24 * MM
E = 10e9
F_T = 5.1e6
G_F = 1 * MM * F_T ** 2 / (2 * 40e6)
ROCK = Material.isotropic(E, 0.25, 2500.0, plane="stress")


@pytest.fixture(scope="module")
def beams(make_mesh):
    """n_lig -> (mesh, influence, curve) for ligament spacings of about 2 and 1 mm (5 mm far away,
    1 mm at the support: the benchmark's --fixed-far family)."""
    out = {}
    for n in (42, 85):
        mesh = make_mesh("half_beam.geo", n_lig=n, h=5 * MM)
        inf = ligament_influence(half_beam_model(mesh, ROCK, B))
        out[n] = (mesh, inf, petersson(inf, F_T, linear_softening_wc(F_T, G_F), stop_load=0.3))
    return out


def test_reciprocity(beams):
    """Maxwell–Betti: G symmetric; the load per unit closing force equals the opening per unit
    deflection (p = a, both from the same unit solutions but different dofs)."""
    _, inf, _ = beams[42]
    assert np.allclose(inf.G, inf.G.T, rtol=0, atol=1e-10 * np.abs(inf.G).max())
    assert np.allclose(inf.p, inf.a, rtol=0, atol=1e-10 * np.abs(inf.a).max())
    assert np.all(np.diag(inf.G) < 0)      # a closing force closes


def test_elastic_limit_matches_fem_twin(beams):
    """The closed ligament (all w = 0) is the symmetry condition: the same stiffness and CMOD as
    fem.solve on the half beam with u_x = 0 on the ligament, to round-off; the path's first
    state lies on that line."""
    mesh, inf, curve = beams[42]
    d = 1e-5
    sol = fem.solve(Model(mesh, ROCK, [Fixed("support", "y"), Displacement("load", "y", -d),
                                       Fixed("ligament", "x")], thickness=B))
    P = -2 * float(sol.reaction_of("load")[1])
    cm = 2 * float(sol.displacement[mesh.nodes_of("notch_mouth")[0], 0])
    P0, c0 = inf.brittle_crack(0)
    assert P0 == pytest.approx(P / d, rel=1e-9)
    assert c0 / P0 == pytest.approx(cm / P, rel=1e-9)
    assert curve.stiffness == pytest.approx(P0, rel=1e-9)


def test_energy_balance_to_peak(beams):
    """Before any node passes w_c the problem has a quadratic potential: the work ∫P dδ along the
    path equals the strain energy plus the cohesive dissipation (to round-off)."""
    _, _, c = beams[85]
    i = c.peak["index"]
    assert c.open_tip[i] == pytest.approx(A0)            # nothing traction-free yet
    W_ext = c.work()[: i + 1]
    assert np.allclose(W_ext, c.strain_energy()[: i + 1] + c.dissipated()[: i + 1],
                       rtol=1e-9, atol=1e-12 * W_ext[-1])
    assert not c.unloading.any()
    assert c.max_ahead.max() < 1.0                        # below the strength ahead of the tip


def test_lefm_K_from_compliance(beams):
    """K_I/P from the compliance derivative against Guinea et al. (1998) at a/W = 0.3: within
    6 % (the FEM interaction integral on the workflow's slit is 4.3 % below the formula: the
    5 mm rigid punch, not a point load; the compliance derivative on 1 mm nodes, ~1 %)."""
    _, inf, _ = beams[85]
    k = int(np.argmin(np.abs(inf.y - 0.3 * W)))
    K = np.sqrt(E * inf.energy_release_rate(k))
    ref = sp.senb_K(1.0, S, B, W, inf.y[k])
    assert 0.94 * ref < K < ref


def test_peak_between_bounds_and_brittle_limit(beams):
    """The peak lies above the net-section elastic strength and below both the LEFM peak (from
    the model's own K/P at the notch) and the rigid-plastic limit; at the same G_f with f_t × 8
    (W/l_ch = 51) it reaches 95–100 % of the LEFM peak (from below)."""
    _, inf, c = beams[85]
    K_IC = np.sqrt(E * G_F)
    P_lefm = K_IC / np.sqrt(E * inf.energy_release_rate(0))
    P_net = 2 * F_T * B * (W - A0) ** 2 / (3 * S)
    P_plastic = 3 * P_net
    assert P_net < c.peak["load"] < min(P_lefm, P_plastic)
    brittle = petersson(inf, 8 * F_T, linear_softening_wc(8 * F_T, G_F), stop_load=0.5)
    assert 0.95 * P_lefm < brittle.peak["load"] < P_lefm


def test_peak_converges(beams):
    """Ligament spacing 2 mm vs 1 mm: peaks within 0.5 % (measured 0.03 %; with the far field
    refined too, 1 → 0.5 → 0.25 mm changes the peak by 0.16 % and 0.07 %, first order:
    benchmarks/beam_cohesive.py), the fictitious tip at the peak within 2 spacings."""
    p42, p85 = beams[42][2].peak, beams[85][2].peak
    assert p85["load"] == pytest.approx(p42["load"], rel=5e-3)
    assert abs(p85["tip"] - p42["tip"]) < 2 * beams[42][1].spacing
    assert 3.2e3 < p85["load"] < 3.45e3


def test_bad_input(beams, rect_mesh):
    _, inf, _ = beams[42]
    with pytest.raises(InputError, match="f_t"):
        petersson(inf, 0.0, 1e-4)
    with pytest.raises(InputError, match="G_f"):
        linear_softening_wc(F_T, -1.0)
    with pytest.raises(InputError, match="ligament"):
        half_beam_model(rect_mesh, ROCK, B)
    with pytest.raises(InputError, match="k="):
        inf.brittle_crack(inf.a.size)
