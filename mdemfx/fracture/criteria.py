"""Mixed mode I–II crack-tip criteria of the paper's Section 2.2 (Eqs. 15–22, Rao et al. 2003).

Conventions (shared/MDEM.md §1, §7, §8)
---------------------------------------
* **Tension is positive** in every function here unless its docstring says otherwise: ``K_I > 0``
  opens the crack. The paper's reservoir figures use compression positive (opening ``K_I < 0``);
  :func:`to_compression_positive` / :func:`from_compression_positive` convert. Going from one
  convention to the other reverses every stress component, so **both** ``K_I`` and ``K_II`` (and the
  derived ``K_Ie`` and ``K_IIe``) change sign, while every angle stays the same (same frame).
* Crack-tip frame: ``x`` ahead of the tip along the crack plane, ``y`` normal to it, right-handed.
  The polar angle ``θ`` is measured from the crack plane ahead of the tip (``θ = 0``),
  counter-clockwise positive, ``θ ∈ (−π, π]``; the crack faces are at ``θ = ±π``. On ``θ = 0``,
  ``σ_θθ = σ_yy = K_I/√(2πr)`` and ``τ_rθ = τ_xy = K_II/√(2πr)`` (the definition of §7).
* A closed tip (``K_I ≤ 0``) enters the criteria with ``K_I = 0`` (the paper: "K^I in Eqs. (17) and
  (21) is only meaningful if it is negative [compression positive]. Otherwise it should be set to
  zero"); see :func:`opening_K_I`. The Williams fields themselves are never clamped.
* Units: stress intensity factors in Pa·√m, stresses in Pa, lengths in m, angles in radians.

All functions broadcast over numpy arrays; scalar inputs give numpy scalars.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError

__all__ = ["MixedModeResult", "evaluate", "theta_IC", "K_Ie", "mode_I_growth", "theta_IIC",
           "theta_IIC_roots", "cubic_coefficients", "K_IIe", "mode_II_growth", "opening_K_I",
           "sigma_rr", "sigma_thetatheta", "tau_rtheta", "to_compression_positive",
           "from_compression_positive"]

#: What the public functions return: a numpy scalar for scalar input, else an array.
FloatOrArray = np.floating | np.ndarray
BoolOrArray = np.bool_ | np.ndarray

# Relative tolerance under which two candidate maxima of |τ_rθ| count as a tie (see theta_IIC).
_TIE_RTOL = 1e-12


def _out(x: np.ndarray) -> FloatOrArray:
    """0-d arrays become numpy scalars; other arrays pass through."""
    return x[()] if isinstance(x, np.ndarray) and x.ndim == 0 else x


def _finite(name: str, value: ArrayLike) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite, got {value!r}")
    return a


def _toughness(name: str, value: ArrayLike) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a <= 0.0):
        raise InputError(f"fracture toughness {name} must be positive and finite [Pa·√m], "
                         f"got {value!r}")
    return a


# ---------------------------------------------------------------------------------------------
# Conventions
# ---------------------------------------------------------------------------------------------

def to_compression_positive(K_I: ArrayLike, K_II: ArrayLike
                            ) -> tuple[FloatOrArray, FloatOrArray]:
    """Tension-positive ``(K_I, K_II)`` → the paper's compression-positive convention.

    Reversing the sign of the whole stress tensor reverses both ``K_I`` (from ``σ_yy``) and
    ``K_II`` (from ``τ_xy``), so this is a negation of both. The same negation applies to ``K_Ie``
    (Eq. 17) and ``K_IIe`` (Eq. 21): both are linear in ``(K_I, K_II)`` while ``θ_IC`` and
    ``θ_IIC`` depend only on the ratio and do not change.

    Args:
        K_I: mode I stress intensity factor [Pa·√m], tension positive (``> 0`` opens).
        K_II: mode II stress intensity factor [Pa·√m], tension-positive convention.

    Returns:
        ``(K_I, K_II)`` [Pa·√m] in the compression-positive convention (``K_I < 0`` opens).
    """
    return _out(-np.asarray(K_I, dtype=float)), _out(-np.asarray(K_II, dtype=float))


def from_compression_positive(K_I: ArrayLike, K_II: ArrayLike
                              ) -> tuple[FloatOrArray, FloatOrArray]:
    """The paper's compression-positive ``(K_I, K_II)`` → tension positive (used everywhere here).

    The inverse of :func:`to_compression_positive` (also a negation of both).

    Args:
        K_I: mode I stress intensity factor [Pa·√m], compression positive (``< 0`` opens).
        K_II: mode II stress intensity factor [Pa·√m], compression-positive convention.

    Returns:
        ``(K_I, K_II)`` [Pa·√m], tension positive (``K_I > 0`` opens).
    """
    return _out(-np.asarray(K_I, dtype=float)), _out(-np.asarray(K_II, dtype=float))


def opening_K_I(K_I: ArrayLike) -> FloatOrArray:
    """``K_I`` as it enters Eqs. 16, 17, 20 and 21: ``max(K_I, 0)`` (tension positive).

    A closed tip (``K_I ≤ 0``) contributes nothing to the criteria (shared/MDEM.md §8; the paper
    below Eq. 22, in its compression-positive wording).

    Args:
        K_I: mode I stress intensity factor [Pa·√m], tension positive.

    Returns:
        ``max(K_I, 0)`` [Pa·√m].
    """
    return _out(np.maximum(_finite("K_I", K_I), 0.0))


# ---------------------------------------------------------------------------------------------
# Williams near-tip fields (tension positive, not clamped)
# ---------------------------------------------------------------------------------------------

def sigma_thetatheta(r: ArrayLike, theta: ArrayLike, K_I: ArrayLike,
                     K_II: ArrayLike) -> FloatOrArray:
    """Williams singular hoop stress ``σ_θθ(r, θ)`` [Pa], tension positive.

    ``σ_θθ = [K_I (3 cos(θ/2) + cos(3θ/2)) − 3 K_II (sin(θ/2) + sin(3θ/2))] / (4 √(2πr))``, which
    equals ``cos(θ/2) [K_I (1 + cos θ) − 3 K_II sin θ] / (2 √(2πr))``, the bracket of Eq. 17.
    ``K_I`` is used as given (no clamping).

    Args:
        r: distance from the tip [m], > 0.
        theta: polar angle [rad] from the crack plane ahead of the tip, counter-clockwise positive.
        K_I: mode I stress intensity factor [Pa·√m], tension positive.
        K_II: mode II stress intensity factor [Pa·√m].

    Returns:
        ``σ_θθ`` [Pa].
    """
    r, th = np.asarray(r, dtype=float), np.asarray(theta, dtype=float)
    K_I, K_II = np.asarray(K_I, dtype=float), np.asarray(K_II, dtype=float)
    h, h3 = 0.5 * th, 1.5 * th
    s = (K_I * (3.0 * np.cos(h) + np.cos(h3)) - 3.0 * K_II * (np.sin(h) + np.sin(h3)))
    return _out(s / (4.0 * np.sqrt(2.0 * np.pi * r)))


def tau_rtheta(r: ArrayLike, theta: ArrayLike, K_I: ArrayLike,
               K_II: ArrayLike) -> FloatOrArray:
    """Williams singular shear stress ``τ_rθ(r, θ)`` [Pa] (tension-positive stress convention).

    ``τ_rθ = [K_I (sin(θ/2) + sin(3θ/2)) + K_II (cos(θ/2) + 3 cos(3θ/2))] / (4 √(2πr))``, which
    equals ``cos(θ/2) [K_I sin θ + K_II (3 cos θ − 1)] / (2 √(2πr))``, the bracket of Eq. 21.
    On ``θ = 0`` it is ``τ_xy = K_II/√(2πr)``. ``K_I`` is used as given (no clamping).

    Args:
        r: distance from the tip [m], > 0.
        theta: polar angle [rad] from the crack plane ahead of the tip, counter-clockwise positive.
        K_I: mode I stress intensity factor [Pa·√m], tension positive.
        K_II: mode II stress intensity factor [Pa·√m].

    Returns:
        ``τ_rθ`` [Pa].
    """
    r, th = np.asarray(r, dtype=float), np.asarray(theta, dtype=float)
    K_I, K_II = np.asarray(K_I, dtype=float), np.asarray(K_II, dtype=float)
    h, h3 = 0.5 * th, 1.5 * th
    s = K_I * (np.sin(h) + np.sin(h3)) + K_II * (np.cos(h) + 3.0 * np.cos(h3))
    return _out(s / (4.0 * np.sqrt(2.0 * np.pi * r)))


def sigma_rr(r: ArrayLike, theta: ArrayLike, K_I: ArrayLike, K_II: ArrayLike) -> FloatOrArray:
    """Williams singular radial stress ``σ_rr(r, θ)`` [Pa], tension positive (for completeness).

    ``σ_rr = [K_I (5 cos(θ/2) − cos(3θ/2)) + K_II (−5 sin(θ/2) + 3 sin(3θ/2))] / (4 √(2πr))``.

    Args:
        r: distance from the tip [m], > 0.
        theta: polar angle [rad] from the crack plane ahead of the tip, counter-clockwise positive.
        K_I: mode I stress intensity factor [Pa·√m], tension positive.
        K_II: mode II stress intensity factor [Pa·√m].

    Returns:
        ``σ_rr`` [Pa].
    """
    r, th = np.asarray(r, dtype=float), np.asarray(theta, dtype=float)
    K_I, K_II = np.asarray(K_I, dtype=float), np.asarray(K_II, dtype=float)
    h, h3 = 0.5 * th, 1.5 * th
    s = K_I * (5.0 * np.cos(h) - np.cos(h3)) + K_II * (-5.0 * np.sin(h) + 3.0 * np.sin(h3))
    return _out(s / (4.0 * np.sqrt(2.0 * np.pi * r)))


def _hoop(theta: np.ndarray, K_I: np.ndarray, K_II: np.ndarray) -> np.ndarray:
    """``σ_θθ √(2πr)`` in the factored form of Eq. 17."""
    return 0.5 * np.cos(0.5 * theta) * (K_I * (1.0 + np.cos(theta)) - 3.0 * K_II * np.sin(theta))


def _shear(theta: np.ndarray, K_I: np.ndarray, K_II: np.ndarray) -> np.ndarray:
    """``τ_rθ √(2πr)`` in the factored form of Eq. 21."""
    return 0.5 * np.cos(0.5 * theta) * (K_I * np.sin(theta) + K_II * (3.0 * np.cos(theta) - 1.0))


# ---------------------------------------------------------------------------------------------
# Mode I: maximum tangential stress (Erdogan–Sih), Eqs. 15–18
# ---------------------------------------------------------------------------------------------

def theta_IC(K_I: ArrayLike, K_II: ArrayLike) -> FloatOrArray:
    """Direction of the maximum tangential (hoop) tension at the tip, Eqs. 15–16 [rad].

    Eq. 16: ``θ_IC = 2 atan[(1 − √(1 + 8w²)) / (4w)]``, ``w = K_II/K_I``, evaluated in the
    rationalised form ``tan(θ_IC/2) = −2 K_II / (K_I + √(K_I² + 8 K_II²))``, equal to Eq. 16 for
    ``K_I > 0`` and free of any division by zero: ``K_II = 0`` gives ``θ_IC = 0``; ``K_I = 0``
    (pure mode II) gives ``θ_IC = −sign(K_II) arccos(1/3) = ∓70.53°``; ``K_I = K_II = 0`` gives 0.
    It is the root of ``∂σ_θθ/∂θ = 0`` (i.e. ``τ_rθ = 0``) where ``σ_θθ`` is largest, i.e. the
    paper's minimum of ``σ_θθ`` in its compression-positive wording (Eq. 15). The sign of
    ``θ_IC`` is opposite to that of ``K_II``.

    Args:
        K_I: mode I stress intensity factor [Pa·√m], **tension positive**; ``K_I ≤ 0`` (closed)
            is treated as 0 (:func:`opening_K_I`).
        K_II: mode II stress intensity factor [Pa·√m] (tension-positive convention).

    Returns:
        ``θ_IC`` [rad] in ``[−arccos(1/3), arccos(1/3)]``, counter-clockwise positive from the
        crack plane ahead of the tip.
    """
    K_I = np.maximum(_finite("K_I", K_I), 0.0)
    K_II = _finite("K_II", K_II)
    den = K_I + np.hypot(K_I, np.sqrt(8.0) * K_II)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(den > 0.0, -2.0 * K_II / np.where(den > 0.0, den, 1.0), 0.0)
    return _out(2.0 * np.arctan(t) + 0.0)  # + 0.0: no −0.0


def K_Ie(K_I: ArrayLike, K_II: ArrayLike, theta: ArrayLike | None = None) -> FloatOrArray:
    """Equivalent mode I stress intensity factor, Eq. 17 [Pa·√m].

    ``K_Ie = ½ cos(θ_IC/2) [K_I (1 + cos θ_IC) − 3 K_II sin θ_IC]`` = ``max_θ σ_θθ √(2πr)``.
    In the tension-positive convention with ``K_I`` clamped at 0 this is ``≥ 0``, and it is ``> 0``
    unless ``K_I = K_II = 0`` (``K_Ie = K_I`` in pure mode I, ``2|K_II|/√3`` in pure mode II).
    In the paper's convention it is the negative of this (see :func:`to_compression_positive`).

    Args:
        K_I: mode I stress intensity factor [Pa·√m], **tension positive**; ``K_I ≤ 0`` is treated
            as 0.
        K_II: mode II stress intensity factor [Pa·√m].
        theta: direction [rad] at which to evaluate; default ``θ_IC`` (:func:`theta_IC`).

    Returns:
        ``K_Ie`` [Pa·√m], tension positive.
    """
    K_I = np.maximum(_finite("K_I", K_I), 0.0)
    K_II = _finite("K_II", K_II)
    th = np.asarray(theta_IC(K_I, K_II) if theta is None else theta, dtype=float)
    return _out(_hoop(th, K_I, K_II))


def mode_I_growth(K_Ie_value: ArrayLike, K_IC: ArrayLike) -> BoolOrArray:
    """Mode I (tensile) growth criterion of Rao et al. (2003), Eq. 18: ``|K_Ie| ≥ K_IC``.

    Convention-free (absolute value): takes ``K_Ie`` in either sign convention.

    Args:
        K_Ie_value: equivalent mode I stress intensity factor [Pa·√m] (Eq. 17).
        K_IC: mode I fracture toughness [Pa·√m], > 0.

    Returns:
        ``True`` where the tip grows in mode I.
    """
    return _out(np.abs(_finite("K_Ie", K_Ie_value)) >= _toughness("K_IC", K_IC))


# ---------------------------------------------------------------------------------------------
# Mode II: maximum |τ_rθ|, Eqs. 19–22
# ---------------------------------------------------------------------------------------------

def cubic_coefficients(K_I: ArrayLike, K_II: ArrayLike) -> tuple[FloatOrArray, ...]:
    """Coefficients of the cubic of Eq. 20 in ``t = tan(θ/2)`` (highest power first).

    With ``cos(θ/2) = (1 + t²)^(−1/2)``, ``sin θ = 2t/(1 + t²)``, ``cos θ = (1 − t²)/(1 + t²)``,
    ``τ_rθ √(2πr) = (1 + t²)^(−3/2) [K_I t + K_II (1 − 2t²)]`` and ``dτ_rθ/dθ = 0`` (Eq. 19) is

        ``2 K_II t³ − 2 K_I t² − 7 K_II t + K_I = 0``,

    i.e. with ``m = K_I/K_II``: ``t³ − m t² − (7/2) t + m/2 = 0``, depressed by ``t = y + m/3`` to
    ``y³ + p y + q = 0`` with ``p = −m²/3 − 7/2``, ``q = −2m³/27 − 2m/3``. This is the paper's
    Eq. 20 once its ``w`` is read as ``K_I/K_II`` (the inverse of Eq. 16's ``w``), with the sign of
    the ``w³`` term of ``q`` reversed and the roots spaced by ``2π/3`` (the printed ``(α − 2)π/3``
    gives the negatives of two of the depressed roots). The discriminant
    ``(q/2)² − (−p/3)³ = −(108u² + 1998u + 9261)/5832 < 0`` (``u = m²``): always three distinct real
    roots, hence three stationary directions of ``τ_rθ`` in ``(−π, π]``.

    Args:
        K_I: mode I stress intensity factor [Pa·√m], **tension positive**; ``K_I ≤ 0`` is treated
            as 0.
        K_II: mode II stress intensity factor [Pa·√m].

    Returns:
        ``(a3, a2, a1, a0) = (2 K_II, −2 K_I, −7 K_II, K_I)`` [Pa·√m], broadcast arrays.
    """
    K_I = np.maximum(_finite("K_I", K_I), 0.0)
    K_II = _finite("K_II", K_II)
    K_I, K_II = np.broadcast_arrays(K_I, K_II)
    return _out(2.0 * K_II), _out(-2.0 * K_I), _out(-7.0 * K_II), _out(K_I.copy())


def _trig_cubic_roots(a: np.ndarray, form: int) -> np.ndarray:
    """The three real roots (Viète) of one of the two monic forms of the Eq. 20 cubic.

    ``form = 0``: ``t³ − a t² − 3.5 t + a/2`` in ``t = tan(θ/2)``, ``a = K_I/K_II``;
    ``form = 1``: ``s³ − 7a s² − 2 s + 2a`` in ``s = cot(θ/2)``, ``a = K_II/K_I``.
    Both have three distinct real roots for every real ``a``. Returns shape ``a.shape + (3,)``.
    """
    if form == 0:
        shift = a / 3.0
        p = -a * a / 3.0 - 3.5
        q = -2.0 * a ** 3 / 27.0 - 2.0 * a / 3.0
    else:
        shift = 7.0 * a / 3.0
        p = -2.0 - 49.0 * a * a / 3.0
        q = -686.0 * a ** 3 / 27.0 - 8.0 * a / 3.0
    rho = np.sqrt(-p / 3.0)
    g = np.arccos(np.clip(-0.5 * q / rho ** 3, -1.0, 1.0))
    k = np.arange(3)
    y = 2.0 * rho[..., None] * np.cos(g[..., None] / 3.0 - 2.0 * np.pi * k / 3.0)
    return y + shift[..., None]


def theta_IIC_roots(K_I: ArrayLike, K_II: ArrayLike) -> np.ndarray:
    """All three stationary directions of ``τ_rθ`` (roots of the cubic of Eq. 20) [rad].

    Solved by the trigonometric (Viète) formula in a well-conditioned form: the cubic in
    ``t = tan(θ/2)`` (:func:`cubic_coefficients`) where ``|K_II| ≥ |K_I|``, and the same cubic in
    ``s = cot(θ/2)``, ``K_I s³ − 7 K_II s² − 2 K_I s + 2 K_II = 0``, where ``|K_I| > |K_II|`` (so
    the root at ``θ = π`` of pure mode I, where the ``t``-cubic loses its leading term, is found);
    then polished by Newton steps on ``cos³(θ/2)`` times the cubic. For ``K_I = K_II = 0`` (every
    direction stationary) the pure mode II roots ``0, ±2 atan √(7/2)`` are returned.

    Args:
        K_I: mode I stress intensity factor [Pa·√m], **tension positive**; ``K_I ≤ 0`` is treated
            as 0.
        K_II: mode II stress intensity factor [Pa·√m].

    Returns:
        Array of shape ``broadcast(K_I, K_II).shape + (3,)`` of angles [rad] in ``(−π, π]``,
        ascending, counter-clockwise positive from the crack plane ahead of the tip.
    """
    K_I = np.maximum(_finite("K_I", K_I), 0.0)
    K_II = _finite("K_II", K_II)
    K_I, K_II = np.broadcast_arrays(K_I, K_II)
    shape = K_I.shape
    K_I, K_II = np.atleast_1d(K_I).astype(float), np.atleast_1d(K_II).astype(float)
    tform = np.abs(K_II) >= np.abs(K_I)
    with np.errstate(invalid="ignore", divide="ignore"):
        m = np.where(tform & (K_II != 0.0), K_I / np.where(K_II != 0.0, K_II, 1.0), 0.0)
        w = np.where(~tform, K_II / np.where(K_I != 0.0, K_I, 1.0), 0.0)
    t = _trig_cubic_roots(m, 0)
    s = _trig_cubic_roots(w, 1)
    phi_t = np.arctan(t)
    phi_s = np.arctan2(1.0, s)                      # (0, π), tan φ = 1/s
    phi_s = np.where(phi_s > 0.5 * np.pi, phi_s - np.pi, phi_s)
    phi = np.where(tform[..., None], phi_t, phi_s)  # half angles in (−π/2, π/2]
    # Newton polish on h(φ) = K_I c³ − 7 K_II c² s − 2 K_I c s² + 2 K_II s³ (c, s = cos φ, sin φ).
    a, b = K_I[..., None], K_II[..., None]
    for _ in range(2):
        c, sn = np.cos(phi), np.sin(phi)
        h = a * c ** 3 - 7.0 * b * c * c * sn - 2.0 * a * c * sn * sn + 2.0 * b * sn ** 3
        dh = -7.0 * a * c * c * sn + 2.0 * a * sn ** 3 - 7.0 * b * c ** 3 + 20.0 * b * c * sn * sn
        ok = dh != 0.0
        phi = phi - np.where(ok, h / np.where(ok, dh, 1.0), 0.0)
    th = 2.0 * phi
    th = np.where(th > np.pi, th - 2.0 * np.pi, th)
    th = np.where(th <= -np.pi, th + 2.0 * np.pi, th)
    return np.sort(th, axis=-1).reshape(shape + (3,))


def theta_IIC(K_I: ArrayLike, K_II: ArrayLike) -> FloatOrArray:
    """Direction of the maximum ``|τ_rθ|`` at the tip, Eqs. 19–20 [rad].

    The root of the cubic of Eq. 20 (:func:`theta_IIC_roots`) that maximises ``|τ_rθ|`` over
    ``(−π, π)`` (the ends, the crack faces, carry no stress). Pure mode II: ``θ_IIC = 0``. Pure
    mode I: the two maxima ``±arccos(1/3)`` tie exactly; ties (within a relative 1e-12) are broken
    towards ``sign(θ) = sign(K_II)``, with ``K_II = 0`` counted positive, which is the limit
    ``K_II → 0⁺`` (for ``0 < K_II ≪ K_I`` the maximum is at ``θ ≈ +70.5°``). ``K_I = K_II = 0``
    gives 0.

    Args:
        K_I: mode I stress intensity factor [Pa·√m], **tension positive**; ``K_I ≤ 0`` is treated
            as 0.
        K_II: mode II stress intensity factor [Pa·√m].

    Returns:
        ``θ_IIC`` [rad], counter-clockwise positive from the crack plane ahead of the tip.
    """
    K_I = np.maximum(_finite("K_I", K_I), 0.0)
    K_II = _finite("K_II", K_II)
    K_I, K_II = np.broadcast_arrays(K_I, K_II)
    roots = theta_IIC_roots(K_I, K_II)
    a, b = K_I[..., None], K_II[..., None]
    val = np.abs(_shear(roots, a, b))
    vmax = val.max(axis=-1, keepdims=True)
    cand = val >= vmax * (1.0 - _TIE_RTOL)
    sgn = np.where(b >= 0.0, 1.0, -1.0)
    idx = np.argmax(np.where(cand, sgn * roots, -np.inf), axis=-1)
    th = np.take_along_axis(roots, idx[..., None], axis=-1)[..., 0]
    th = np.where((K_I == 0.0) & (K_II == 0.0), 0.0, th)
    return _out(np.asarray(th))


def K_IIe(K_I: ArrayLike, K_II: ArrayLike, theta: ArrayLike | None = None) -> FloatOrArray:
    """Equivalent mode II stress intensity factor, Eq. 21 [Pa·√m] (signed).

    ``K_IIe = ½ cos(θ_IIC/2) [K_I sin θ_IIC + K_II (3 cos θ_IIC − 1)]`` = ``τ_rθ √(2πr)`` at
    ``θ_IIC``, so ``|K_IIe| = max_θ |τ_rθ| √(2πr)``. Its sign is that of ``τ_rθ`` there, which
    is the sign of ``K_II`` (positive for ``K_II = 0``); it flips with the convention, so the
    criteria use ``|K_IIe|``. Pure mode II: ``K_IIe = K_II``; pure mode I: ``2 K_I/(3√3)``.

    Args:
        K_I: mode I stress intensity factor [Pa·√m], **tension positive**; ``K_I ≤ 0`` is treated
            as 0.
        K_II: mode II stress intensity factor [Pa·√m].
        theta: direction [rad] at which to evaluate; default ``θ_IIC`` (:func:`theta_IIC`).

    Returns:
        ``K_IIe`` [Pa·√m], tension-positive convention.
    """
    K_I = np.maximum(_finite("K_I", K_I), 0.0)
    K_II = _finite("K_II", K_II)
    th = np.asarray(theta_IIC(K_I, K_II) if theta is None else theta, dtype=float)
    return _out(_shear(th, K_I, K_II))


def _ratio(K_Ie_value: np.ndarray, K_IIe_value: np.ndarray) -> np.ndarray:
    """``|K_IIe/K_Ie|``; 0 where both vanish (unloaded tip), ``inf`` where only ``K_Ie`` does."""
    num, den = np.abs(K_IIe_value), np.abs(K_Ie_value)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), np.inf)
    return np.where((den == 0.0) & (num == 0.0), 0.0, r)


def mode_II_growth(K_Ie_value: ArrayLike, K_IIe_value: ArrayLike, K_IC: ArrayLike,
                   K_IIC: ArrayLike) -> BoolOrArray:
    """Mode II (shear) growth criterion of Rao et al. (2003), Eq. 22.

    Both conditions of Eq. 22 must hold: ``|K_IIe/K_Ie| ≥ K_IIC/K_IC`` **and**
    ``|K_IIe| ≥ K_IIC``. The paper prints ``K_IIe ≥ K_IIC`` without the bars; since the sign of
    ``K_IIe`` only records the sense of the shear (and flips with the sign convention), the
    magnitude is used. ``|K_IIe/K_Ie|`` is taken as 0 when both vanish and ``inf`` when only
    ``K_Ie`` does. Convention-free: takes values in either convention.

    Args:
        K_Ie_value: equivalent mode I stress intensity factor [Pa·√m] (Eq. 17).
        K_IIe_value: equivalent mode II stress intensity factor [Pa·√m] (Eq. 21).
        K_IC: mode I fracture toughness [Pa·√m], > 0.
        K_IIC: mode II fracture toughness [Pa·√m], > 0.

    Returns:
        ``True`` where the tip grows in mode II.
    """
    K1e, K2e = _finite("K_Ie", K_Ie_value), _finite("K_IIe", K_IIe_value)
    K_IC, K_IIC = _toughness("K_IC", K_IC), _toughness("K_IIC", K_IIC)
    return _out((_ratio(K1e, K2e) >= K_IIC / K_IC) & (np.abs(K2e) >= K_IIC))


# ---------------------------------------------------------------------------------------------
# Everything at once
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class MixedModeResult:
    """The mixed mode I–II state of a crack tip (tension positive; see :func:`evaluate`).

    Attributes:
        K_I: the ``K_I`` used [Pa·√m], i.e. ``max(K_I, 0)``.
        K_II: ``K_II`` [Pa·√m].
        theta_IC: direction of maximum hoop tension [rad] (Eq. 16).
        K_Ie: equivalent mode I SIF [Pa·√m] (Eq. 17), ``≥ 0``.
        theta_IIC: direction of maximum ``|τ_rθ|`` [rad] (Eq. 20).
        K_IIe: equivalent mode II SIF [Pa·√m] (Eq. 21), signed.
        ratio: ``|K_IIe/K_Ie|`` (Eq. 22).
        mode_I: mode I growth flag, ``|K_Ie| ≥ K_IC`` (Eq. 18).
        mode_II: mode II growth flag, ``ratio ≥ K_IIC/K_IC`` and ``|K_IIe| ≥ K_IIC`` (Eq. 22).
    """
    K_I: float | np.ndarray
    K_II: float | np.ndarray
    theta_IC: float | np.ndarray
    K_Ie: float | np.ndarray
    theta_IIC: float | np.ndarray
    K_IIe: float | np.ndarray
    ratio: float | np.ndarray
    mode_I: bool | np.ndarray
    mode_II: bool | np.ndarray

    @property
    def theta_IC_deg(self) -> FloatOrArray:
        """``θ_IC`` in degrees."""
        return np.degrees(self.theta_IC)

    @property
    def theta_IIC_deg(self) -> FloatOrArray:
        """``θ_IIC`` in degrees."""
        return np.degrees(self.theta_IIC)


def evaluate(K_I: ArrayLike, K_II: ArrayLike, K_IC: ArrayLike,
             K_IIC: ArrayLike) -> MixedModeResult:
    """Evaluate Eqs. 16–22 for a tip (or arrays of tips), tension positive.

    The two growth flags are reported independently, as the paper plots them (Fig. 9); which one
    governs a tip that meets both is left to the caller (Rao et al. 2003 decide between shear and
    tensile fracture by comparing ``|K_IIe/K_Ie|`` with ``K_IIC/K_IC``).

    Args:
        K_I: mode I stress intensity factor [Pa·√m], **tension positive**; ``K_I ≤ 0`` (closed) is
            treated as 0. Convert the paper's values with :func:`from_compression_positive`.
        K_II: mode II stress intensity factor [Pa·√m].
        K_IC: mode I fracture toughness [Pa·√m], > 0.
        K_IIC: mode II fracture toughness [Pa·√m], > 0.

    Returns:
        A :class:`MixedModeResult`.
    """
    K_I = np.maximum(_finite("K_I", K_I), 0.0)
    K_II = _finite("K_II", K_II)
    K_I, K_II = (np.asarray(x, dtype=float) for x in np.broadcast_arrays(K_I, K_II))
    t1 = np.asarray(theta_IC(K_I, K_II))
    k1 = np.asarray(_hoop(t1, K_I, K_II))
    t2 = np.asarray(theta_IIC(K_I, K_II))
    k2 = np.asarray(_shear(t2, K_I, K_II))
    return MixedModeResult(K_I=_out(K_I), K_II=_out(K_II), theta_IC=_out(t1), K_Ie=_out(k1),
                           theta_IIC=_out(t2), K_IIe=_out(k2), ratio=_out(_ratio(k1, k2)),
                           mode_I=mode_I_growth(k1, K_IC),
                           mode_II=mode_II_growth(k1, k2, K_IC, K_IIC))
