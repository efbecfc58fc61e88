"""Mixed mode I–II criteria (Eqs. 15–22) against brute-force maximisation of the Williams fields."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from mdemfx.errors import InputError
from mdemfx.fracture import (K_IIe, K_Ie, MixedModeResult, cubic_coefficients, evaluate,
                             from_compression_positive, mode_I_growth, mode_II_growth,
                             opening_K_I, sigma_rr, sigma_thetatheta, tau_rtheta, theta_IC,
                             theta_IIC, theta_IIC_roots, to_compression_positive)

PURE_II = np.arccos(1.0 / 3.0)           # 70.5288°
R = 1.0e-3                               # any r > 0: the fields scale as 1/√(2πr)
SQ = np.sqrt(2.0 * np.pi * R)

# (K_I, K_II) in Pa·√m, tension positive, all with K_I ≥ 0: a half circle of mode mixities with
# several magnitudes, plus the limits and near-limits.
_psi = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 37)
_mag = np.geomspace(1.0, 1.0e7, _psi.size)
CASES = [(float(m * np.cos(p)), float(m * np.sin(p))) for m, p in zip(_mag, _psi)]
CASES += [(0.0, 1.0), (0.0, -2.5e6), (1.0, 0.0), (3.0e6, 0.0), (1e-9, 1.0), (1e-9, -1.0),
          (1e-6, 1.0), (1.0, 1e-6), (1.0, -1e-6), (1.0, 0.3), (1.0, -3.0), (0.05, 1.0),
          (0.13449187671123566, -1.0)]
CASES = [(max(a, 0.0), b) for a, b in CASES]
CASES = [c for i, c in enumerate(CASES) if c not in CASES[:i]]   # K_I = ±0.0 duplicates

GRID = np.linspace(-np.pi, np.pi, 100_001)[1:-1]


def _brute(field, K_I, K_II, absolute=False):
    """argmax_θ of field·√(2πr) (or of its magnitude): fine grid, then bounded Brent, then the
    zero of a central-difference derivative (no closed form used)."""
    def f(th):
        v = field(R, th, K_I, K_II) * SQ
        return np.abs(v) if absolute else v

    i = int(np.argmax(f(GRID)))
    h = GRID[1] - GRID[0]
    res = minimize_scalar(lambda th: -f(th), bounds=(GRID[i] - 2 * h, GRID[i] + 2 * h),
                          method="bounded", options={"xatol": 1e-12})
    th = res.x
    d = 1e-5
    df = lambda x: f(x + d) - f(x - d)
    a, b = th - 1e-4, th + 1e-4
    if df(a) > 0 > df(b):
        th = brentq(df, a, b, xtol=1e-15, rtol=1e-15)
    return th, f(th)


def _cartesian(r, th, K_I, K_II):
    """Williams field in the tip frame (Anderson, Fracture Mechanics, Table 2.1/2.2)."""
    c, s = np.cos(th / 2), np.sin(th / 2)
    c3, s3 = np.cos(3 * th / 2), np.sin(3 * th / 2)
    k = 1.0 / np.sqrt(2 * np.pi * r)
    sxx = k * (K_I * c * (1 - s * s3) - K_II * s * (2 + c * c3))
    syy = k * (K_I * c * (1 + s * s3) + K_II * s * c * c3)
    txy = k * (K_I * s * c * c3 + K_II * c * (1 - s * s3))
    return sxx, syy, txy


# ---------------------------------------------------------------------------------------------
# Williams fields
# ---------------------------------------------------------------------------------------------

def test_williams_polar_fields_match_cartesian_field():
    th = np.linspace(-np.pi, np.pi, 721)
    for K_I, K_II in [(1.0, 0.0), (0.0, 1.0), (0.7, -1.3), (-0.4, 0.9)]:
        sxx, syy, txy = _cartesian(R, th, K_I, K_II)
        c, s = np.cos(th), np.sin(th)
        srr = sxx * c * c + syy * s * s + 2 * txy * s * c
        stt = sxx * s * s + syy * c * c - 2 * txy * s * c
        trt = (syy - sxx) * s * c + txy * (c * c - s * s)
        scale = np.abs(np.stack([srr, stt, trt])).max()
        assert np.allclose(sigma_rr(R, th, K_I, K_II), srr, rtol=0, atol=1e-13 * scale)
        assert np.allclose(sigma_thetatheta(R, th, K_I, K_II), stt, rtol=0, atol=1e-13 * scale)
        assert np.allclose(tau_rtheta(R, th, K_I, K_II), trt, rtol=0, atol=1e-13 * scale)


def test_williams_fields_definition_of_K_and_free_crack_faces():
    K_I, K_II, r = 2.0e6, -0.7e6, 0.02
    k = 1.0 / np.sqrt(2 * np.pi * r)
    assert np.isclose(sigma_thetatheta(r, 0.0, K_I, K_II), K_I * k, rtol=1e-14)   # σ_yy
    assert np.isclose(tau_rtheta(r, 0.0, K_I, K_II), K_II * k, rtol=1e-14)         # τ_xy
    for face in (np.pi, -np.pi):
        assert abs(sigma_thetatheta(r, face, K_I, K_II)) < 1e-9 * K_I * k
        assert abs(tau_rtheta(r, face, K_I, K_II)) < 1e-9 * K_I * k


def test_williams_fields_equal_the_bracket_forms_of_eqs_17_and_21():
    th = np.linspace(-3.1, 3.1, 301)
    for K_I, K_II in [(1.0, 0.4), (0.0, -1.0), (2.0, 0.0)]:
        hoop = 0.5 * np.cos(th / 2) * (K_I * (1 + np.cos(th)) - 3 * K_II * np.sin(th))
        shear = 0.5 * np.cos(th / 2) * (K_I * np.sin(th) + K_II * (3 * np.cos(th) - 1))
        assert np.allclose(sigma_thetatheta(R, th, K_I, K_II) * SQ, hoop, atol=1e-14)
        assert np.allclose(K_Ie(K_I, K_II, theta=th), hoop, atol=1e-14)
        assert np.allclose(tau_rtheta(R, th, K_I, K_II) * SQ, shear, atol=1e-14)
        assert np.allclose(K_IIe(K_I, K_II, theta=th), shear, atol=1e-14)


# ---------------------------------------------------------------------------------------------
# Mode I (Eqs. 15–18)
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("K_I,K_II", CASES)
def test_theta_IC_and_K_Ie_are_the_maximum_hoop_stress(K_I, K_II):
    th, val = _brute(sigma_thetatheta, K_I, K_II)
    K = np.hypot(K_I, K_II)
    assert abs(theta_IC(K_I, K_II) - th) < 1e-8
    assert abs(K_Ie(K_I, K_II) - val) <= 1e-12 * K
    assert K_Ie(K_I, K_II) > 0.0
    if K_II != 0.0:   # the sign of θ_IC is opposite to that of K_II
        assert np.sign(theta_IC(K_I, K_II)) == -np.sign(K_II)


def test_theta_IC_printed_eq16_for_open_tips():
    """Eq. 16 as printed (with w = K_II/K_I) is what theta_IC evaluates, for K_I > 0."""
    K_I = np.array([1.0, 1.0, 2.0, 0.3, 5.0])
    K_II = np.array([0.5, -0.5, 7.0, -1.0, 1e-3])
    w = K_II / K_I
    eq16 = 2 * np.arctan((1 - np.sqrt(1 + 8 * w * w)) / (4 * w))
    assert np.allclose(theta_IC(K_I, K_II), eq16, rtol=1e-8, atol=0)  # 1 − √(1 + 8w²) cancels


def test_pure_mode_II_and_pure_mode_I():
    # pure mode II: |θ_IC| = arccos(1/3) = 70.53° (the paper's 70.5°), sign opposite to K_II
    assert abs(np.degrees(theta_IC(0.0, 1.0)) + 70.53) < 0.01
    assert theta_IC(0.0, 1.0) == pytest.approx(-PURE_II, abs=1e-14)
    assert theta_IC(0.0, -3.0) == pytest.approx(PURE_II, abs=1e-14)
    assert K_Ie(0.0, -3.0) == pytest.approx(2 * 3.0 / np.sqrt(3), rel=1e-14)
    assert theta_IIC(0.0, -3.0) == 0.0 and K_IIe(0.0, -3.0) == pytest.approx(-3.0, rel=1e-14)
    # pure mode I
    assert theta_IC(2.0e6, 0.0) == 0.0 and K_Ie(2.0e6, 0.0) == pytest.approx(2.0e6, rel=1e-15)
    # pure mode I shear maxima ±70.53° tie; the positive one (limit K_II → 0⁺) is returned
    assert theta_IIC(2.0e6, 0.0) == pytest.approx(PURE_II, abs=1e-13)
    assert K_IIe(2.0e6, 0.0) == pytest.approx(2 * 2.0e6 / (3 * np.sqrt(3)), rel=1e-13)
    assert theta_IIC(1.0, 1e-9) > 1.2 and theta_IIC(1.0, -1e-9) < -1.2
    # unloaded tip
    r = evaluate(0.0, 0.0, 1.0, 1.0)
    assert (r.theta_IC, r.K_Ie, r.theta_IIC, r.K_IIe, r.ratio) == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert not r.mode_I and not r.mode_II


def test_closed_tip_counts_as_K_I_zero():
    K_II = np.array([1.0, -2.0, 0.5])
    closed = evaluate(-np.array([1.0, 5.0, 1e6]), K_II, 1.0, 2.0)
    zero = evaluate(0.0, K_II, 1.0, 2.0)
    for name in ("theta_IC", "K_Ie", "theta_IIC", "K_IIe", "ratio", "mode_I", "mode_II"):
        assert np.array_equal(getattr(closed, name), getattr(zero, name))
    assert np.all(closed.K_I == 0.0)
    assert np.array_equal(opening_K_I([-1.0, 0.0, 2.0]), [0.0, 0.0, 2.0])


def test_mode_I_criterion_eq18():
    assert mode_I_growth(1.0, 1.0) and not mode_I_growth(0.999, 1.0)
    assert mode_I_growth(-1.5, 1.0)   # |K_Ie|: the paper's compression-positive values too
    assert np.array_equal(mode_I_growth(np.array([0.5, 2.0]), 1.0), [False, True])


# ---------------------------------------------------------------------------------------------
# Mode II (Eqs. 19–22)
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("K_I,K_II", CASES)
def test_theta_IIC_and_K_IIe_are_the_maximum_shear(K_I, K_II):
    th, val = _brute(tau_rtheta, K_I, K_II, absolute=True)
    K = np.hypot(K_I, K_II)
    assert abs(abs(K_IIe(K_I, K_II)) - val) <= 1e-12 * K
    if abs(K_II) > 1e-5 * K_I:   # otherwise the two maxima near ±70.5° tie to round-off
        assert abs(theta_IIC(K_I, K_II) - th) < 1e-8
    else:
        assert abs(abs(theta_IIC(K_I, K_II)) - abs(th)) < 1e-4
        assert np.sign(theta_IIC(K_I, K_II)) == (-1.0 if K_II < 0 else 1.0)
    assert np.isclose(K_IIe(K_I, K_II), tau_rtheta(R, theta_IIC(K_I, K_II), K_I, K_II) * SQ,
                      rtol=1e-13, atol=1e-15 * K)


@pytest.mark.parametrize("K_I,K_II", CASES)
def test_cubic_roots_are_the_three_stationary_points_of_tau(K_I, K_II):
    roots = theta_IIC_roots(K_I, K_II)
    assert roots.shape == (3,) and np.all(np.diff(roots) > 1e-3)
    assert np.all(roots > -np.pi) and np.all(roots <= np.pi + 1e-15)
    # roots of the cubic, written homogeneously: cos³(θ/2)·(a3 t³ + a2 t² + a1 t + a0)
    a3, a2, a1, a0 = cubic_coefficients(K_I, K_II)
    c, s = np.cos(roots / 2), np.sin(roots / 2)
    resid = a3 * s ** 3 + a2 * s * s * c + a1 * s * c * c + a0 * c ** 3
    assert np.all(np.abs(resid) <= 1e-13 * np.hypot(K_I, K_II))
    # and they are dτ_rθ/dθ = 0 (numerical derivative of the Williams field), and all of them:
    f = tau_rtheta(R, GRID, K_I, K_II)
    flips = GRID[1:-1][np.diff(np.sign(np.diff(f))) != 0]
    inner = roots[np.abs(np.abs(roots) - np.pi) > 3 * (GRID[1] - GRID[0])]  # not at the faces
    assert flips.size == inner.size
    assert np.allclose(np.sort(flips), inner, atol=2 * (GRID[1] - GRID[0]))


def test_cubic_roots_against_numpy_and_corrected_eq20():
    """The cubic 2K_II t³ − 2K_I t² − 7K_II t + K_I = 0 vs np.roots, and vs Eq. 20 once its w is
    read as K_I/K_II, the sign of the w³ term in q is reversed and the roots are 2π/3 apart."""
    for K_I, K_II in [(1.0, 0.5), (1.0, 2.0), (0.3, 1.0), (1.0, -1.0), (0.0, 1.0)]:
        ours = theta_IIC_roots(K_I, K_II)
        t = np.roots(np.array(cubic_coefficients(K_I, K_II), dtype=float))
        assert np.allclose(np.sort(2 * np.arctan(t.real)), ours, atol=1e-12)
        w = K_I / K_II
        p = -w ** 2 / 3 - 7 / 2
        q = -2 * w ** 3 / 27 - 2 * w / 3          # printed: +2w³/27 − 2w/3
        g = np.arccos(-0.5 * q / np.sqrt(-(p / 3) ** 3))
        alpha = np.arange(1, 4)
        eq20 = 2 * np.arctan(2 * np.cos(g / 3 + (alpha - 2) * 2 * np.pi / 3) * np.sqrt(-p / 3)
                             + w / 3)               # printed: (α − 2)π/3
        assert np.allclose(np.sort(eq20), ours, atol=1e-12)


def test_mode_II_criterion_eq22():
    # both conditions are needed: |K_IIe/K_Ie| ≥ K_IIC/K_IC and |K_IIe| ≥ K_IIC
    assert mode_II_growth(1.0, 2.0, K_IC=1.0, K_IIC=1.5)
    assert not mode_II_growth(1.0, 1.2, K_IC=1.0, K_IIC=1.5)        # |K_IIe| < K_IIC
    assert not mode_II_growth(10.0, 2.0, K_IC=1.0, K_IIC=1.5)       # ratio 0.2 < 1.5
    assert mode_II_growth(-1.0, -2.0, K_IC=1.0, K_IIC=1.5)          # magnitudes (convention-free)
    assert mode_II_growth(0.0, 2.0, K_IC=1.0, K_IIC=1.5)            # ratio = inf
    r = evaluate(0.0, 3.0e6, K_IC=1.0e6, K_IIC=2.0e6)               # pure mode II
    assert r.ratio == pytest.approx(np.sqrt(3) / 2, rel=1e-14)      # K_IIe/K_Ie = √3/2
    assert r.mode_I and not r.mode_II                              # 0.866 < K_IIC/K_IC = 2
    r = evaluate(0.0, 3.0e6, K_IC=2.0e6, K_IIC=1.5e6)
    assert r.mode_II                                                # 0.866 ≥ 0.75, 3 ≥ 1.5


# ---------------------------------------------------------------------------------------------
# Conventions, the paper's numbers, the API
# ---------------------------------------------------------------------------------------------

def test_compression_positive_round_trip_and_invariance():
    K_I = np.array([1.0e6, -2.0e6, 0.0, 3.5])
    K_II = np.array([-0.5e6, 1.0e6, 2.0, 0.0])
    Kc = to_compression_positive(K_I, K_II)
    assert np.array_equal(Kc[0], -K_I) and np.array_equal(Kc[1], -K_II)
    back = from_compression_positive(*Kc)
    assert np.array_equal(back[0], K_I) and np.array_equal(back[1], K_II)
    # the paper's formulas applied to its own (compression-positive) values with K_I_p < 0 give
    # the same angle and the negated K_Ie, K_IIe
    K1, K2 = 1.0, -0.4
    K1p, K2p = to_compression_positive(K1, K2)
    w = K2p / K1p
    th = 2 * np.arctan((1 - np.sqrt(1 + 8 * w * w)) / (4 * w))      # Eq. 16
    assert th == pytest.approx(theta_IC(K1, K2), abs=1e-14)
    K1e_p = 0.5 * np.cos(th / 2) * (K1p * (1 + np.cos(th)) - 3 * K2p * np.sin(th))   # Eq. 17
    assert K1e_p == pytest.approx(-K_Ie(K1, K2), rel=1e-14)
    t2 = theta_IIC(K1, K2)
    K2e_p = 0.5 * np.cos(t2 / 2) * (K1p * np.sin(t2) + K2p * (3 * np.cos(t2) - 1))   # Eq. 21
    assert K2e_p == pytest.approx(-K_IIe(K1, K2), rel=1e-14)


def test_paper_reservoir_fault_angles():
    """Section 3.3: mode I initiation at 70.5° while the fault tip is closed (K_I set to 0), and
    mode II at −2.2° and −5.8° (counter-clockwise positive) once it opens (ΔP > 30 MPa).

    With K_II > 0 in the paper's convention (Fig. 8: K_II grows with ΔP), i.e. K_II < 0 here,
    both signs come out as printed. Fig. 8's values are not in the text, so the ratios cannot be
    checked; the ones that give the printed angles are K_I/K_II ≈ −0.134 and −0.356 (either
    convention), i.e. an opening K_I of about 13 % and 36 % of |K_II|.
    """
    K2p = 1.0                                     # paper convention, K_II > 0
    K1, K2 = from_compression_positive(0.8, K2p)  # closed tip (K_I_p > 0)
    assert np.degrees(theta_IC(K1, K2)) == pytest.approx(70.53, abs=0.01)
    assert theta_IIC(K1, K2) == 0.0                # "along the fault plane"
    ratios = []
    for deg in (-2.2, -5.8):
        K1p = brentq(lambda k: np.degrees(theta_IIC(*from_compression_positive(k, K2p))) - deg,
                     -1.0, 0.0, xtol=1e-15)
        assert K1p < 0.0                           # open tip in the paper's convention
        ratios.append(K1p / K2p)
    assert ratios == pytest.approx([-0.1345, -0.3562], abs=2e-4)


def test_vectorised_and_scalar_api():
    K_I = np.array([[1.0, 0.0, -1.0], [2.0, 0.3, 1e-9]])
    K_II = np.array([0.5, -1.0, 2.0])
    r = evaluate(K_I, K_II, K_IC=1.0, K_IIC=1.2)
    assert isinstance(r, MixedModeResult)
    for name in ("theta_IC", "K_Ie", "theta_IIC", "K_IIe", "ratio", "mode_I", "mode_II"):
        v = getattr(r, name)
        assert v.shape == (2, 3)
        for i in range(2):
            for j in range(3):
                s = getattr(evaluate(K_I[i, j], K_II[j], 1.0, 1.2), name)
                assert np.ndim(s) == 0 and s == v[i, j]
    assert theta_IIC_roots(K_I, K_II).shape == (2, 3, 3)
    assert np.allclose(r.theta_IC_deg, np.degrees(r.theta_IC))
    assert isinstance(float(theta_IC(1.0, 1.0)), float)


def test_bad_inputs_raise():
    with pytest.raises(InputError, match="K_II"):
        theta_IC(1.0, np.nan)
    with pytest.raises(InputError, match="K_I"):
        evaluate(np.inf, 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="K_IC"):
        evaluate(1.0, 1.0, 0.0, 1.0)
    with pytest.raises(InputError, match="K_IIC"):
        mode_II_growth(1.0, 1.0, 1.0, -2.0)
