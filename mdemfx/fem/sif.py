"""Stress intensity factors from the P1 FEM solution on a slit mesh: the independent reference for
the MDEM contact-force method (shared/MDEM.md §7).

Two estimates at a crack tip, both in the **tip frame**: x along the crack direction ``d`` at the
tip, pointing ahead of it (away from the crack), y = ẑ × d (right-handed, ``d`` turned +90°):

* :func:`interaction_integral` (the reference): the domain form of the interaction integral
  (Yau, Wang & Corten 1980; Shih & Asaro 1988) with the Williams leading-term fields for
  ``K_I = 1`` and ``K_II = 1`` as auxiliary fields,

      I = ∫_A (σ_ij u^a_i,1 + σ^a_ij u_i,1 − σ_ik ε^a_ik δ_1j) q,j dA  −  ∫_A b_i u^a_i,1 q dA,
      K_I = E' I(mode I) / 2,   K_II = E' I(mode II) / 2,

  with the FE fields ``σ``, ``∇u`` (constant per P1 cell), ``q`` the P1 interpolant of a radial
  weight (1 up to ``r_inner``, 0 from ``r_outer``), the auxiliary fields evaluated at a degree-5
  Gauss rule in each cell, and ``b`` the body force of the Model. ``J`` comes from the same domain
  form with the FE fields alone, ``J = ∫_A (σ_ij u_i,1 − W δ_1j) q,j dA − ∫_A b_i u_i,1 q dA``.
  The crack faces are traction free for the FE fields and for the auxiliary fields, and straight
  (``n_1 = 0``) in the domain, so no face term is needed: the domain must see only the straight
  faces behind this tip (checked: every mesh boundary edge within ``r_outer`` must lie on the ray
  behind the tip, they must run without a gap from the tip to beyond ``r_outer``, and there must
  be some, i.e. the mesh must be slit, ``slit = 1`` in ``meshes/crack_plate.geo``). The slit is
  linear: faces may overlap under compression (``K_I < 0`` then); no contact or friction
  (MDEM.md §9's closed cracks are not covered).
* :func:`displacement_extrapolation` (a second estimate): the crack-face displacement jumps of the
  node pairs of the slit behind the tip, ``K*(r) = (E'/8) √(2π/r) Δu`` (``Δu_y`` for K_I, ``Δu_x``
  for K_II, ``Δu = u(+ face, y > 0) − u(− face)``), fitted in ``r`` (a line, plus a ``1/r`` term
  for the P1 deficit near the tip by default) and taken at ``r = 0``.

Material: isotropic in the domain (one ``C`` for all its cells, else an error). The 2D ``C`` alone
fixes both constants (it is the plane-strain or the plane-stress matrix): with ``λ = C₀₁`` and
``μ = C₂₂``, ``κ = (λ + 3μ)/(λ + μ)`` (``3 − 4ν`` in plane strain, ``(3 − ν)/(1 + ν)`` in plane
stress) and ``E' = 8μ/(κ + 1)`` (``E/(1 − ν²)`` and ``E``). ``J = (K_I² + K_II²)/E'``.

Stress: the **total** stress ``σ = C ε + σ₀ − α Δp I`` (tension positive), the one that is free of
traction on the crack faces. An initial stress or a pore-pressure change is allowed when it is
uniform over the domain: ``∇u`` is then completed by the uniform strain ``C⁻¹(σ₀ − α Δp I)``, which
makes ``σ = C ε*`` (exact). A non-uniform one in the domain is rejected. Body forces enter through
the ``b`` terms above.

Sign convention (shared/MDEM.md §9, Tada): ``K_I > 0`` opens the crack; ``K_II > 0`` when the
+y face slides forward (+x) relative to the −y face. For a central crack inclined at β under remote
tension σ_yy = σ, ``K_I = σ√(πa) cos²β`` and ``K_II = σ√(πa) sinβ cosβ`` at **both** tips (each
in its own right-handed tip frame; the problem is symmetric under a half turn).

Units: SI (Pa√m for K, J/m² = N/m for J per unit thickness). Serial, numpy only on the
:class:`~mdemfx.fem.elasticity.FemSolution` arrays (mdemfx order).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..mesh import Mesh
from ..model import BodyForce, Model

__all__ = ["SIF", "DomainStudy", "CODEstimate", "interaction_integral", "domain_study",
           "displacement_extrapolation", "tip_frame", "isotropic_constants", "williams_fields"]


# -- material -----------------------------------------------------------------------------------
def isotropic_constants(C: np.ndarray, rtol: float = 1e-8) -> tuple[float, float, float]:
    """``(μ, κ, E')`` of an isotropic 2D elasticity matrix (plane strain or plane stress).

    Raises:
        InputError: ``C`` is not isotropic (coupling terms, ``C₀₀ ≠ C₁₁`` or
            ``C₂₂ ≠ (C₀₀ − C₀₁)/2``, relative to ``rtol · max|C|``).
    """
    C = np.asarray(C, float)
    s = np.abs(C).max()
    lam, mu = C[0, 1], C[2, 2]
    dev = max(abs(C[0, 2]), abs(C[1, 2]), abs(C[2, 0]), abs(C[2, 1]), abs(C[0, 0] - C[1, 1]),
              abs(C[0, 0] - lam - 2 * mu), abs(C[1, 0] - lam))
    if dev > rtol * s:
        raise InputError("stress intensity factors: the interaction integral uses isotropic "
                         "Williams fields, but C is anisotropic (deviation "
                         f"{dev / s:.2e} of max|C|): C = {C.tolist()}")
    kappa = (lam + 3 * mu) / (lam + mu)
    return float(mu), float(kappa), float(8 * mu / (kappa + 1))


# -- auxiliary fields ---------------------------------------------------------------------------
def williams_fields(x: np.ndarray, y: np.ndarray, mu: float, kappa: float
                    ) -> dict[str, tuple[np.ndarray, ...]]:
    """Williams leading-term fields for ``K_I = 1`` and ``K_II = 1`` at points of the tip frame.

    Args:
        x, y: coordinates in the tip frame [m] (tip at the origin, the crack along ``x < 0``;
            ``θ = atan2(y, x)`` in (−π, π], the faces at θ = ±π).
        mu, kappa: shear modulus [Pa] and Kolosov constant.

    Returns:
        ``{"I": fields, "II": fields}``, each ``(sxx, syy, sxy, ux, uy, dux_dx, duy_dx)``: stress
        [Pa], displacement [m] and its derivative along x, for a unit K [Pa√m].
    """
    r = np.hypot(x, y)
    th = np.arctan2(y, x)
    s, c = np.sin(th / 2), np.cos(th / 2)
    s3, c3 = np.sin(1.5 * th), np.cos(1.5 * th)
    ct, st = np.cos(th), np.sin(th)
    k = kappa
    a = 1.0 / np.sqrt(2 * np.pi * r)                     # K / √(2πr)
    b = np.sqrt(r / (2 * np.pi)) / (2 * mu)              # K √(r/2π) / (2μ)
    d = a / (2 * mu)                                     # factor of ∂u/∂x = d (cosθ f/2 − sinθ f')
    out = {}
    # Mode I
    f1 = c * (k - 1 + 2 * s * s)
    f1p = -0.5 * s * (k - 1 + 2 * s * s) + 2 * s * c * c
    f2 = s * (k + 1 - 2 * c * c)
    f2p = 0.5 * c * (k + 1 - 2 * c * c) + 2 * s * s * c
    out["I"] = (a * c * (1 - s * s3), a * c * (1 + s * s3), a * s * c * c3,
                b * f1, b * f2, d * (0.5 * ct * f1 - st * f1p), d * (0.5 * ct * f2 - st * f2p))
    # Mode II
    g1 = s * (k + 1 + 2 * c * c)
    g1p = 0.5 * c * (k + 1 + 2 * c * c) - 2 * s * s * c
    g2 = -c * (k - 1 - 2 * s * s)
    g2p = 0.5 * s * (k - 1 - 2 * s * s) + 2 * s * c * c
    out["II"] = (-a * s * (2 + c * c3), a * s * c * c3, a * c * (1 - s * s3),
                 b * g1, b * g2, d * (0.5 * ct * g1 - st * g1p), d * (0.5 * ct * g2 - st * g2p))
    return out


# Degree-5 Gauss rule on the reference triangle (Dunavant 1985, 7 points): barycentric, weights
# summing to 1.
_A1, _B1 = 0.059715871789770, 0.470142064105115
_A2, _B2 = 0.797426985353087, 0.101286507323456
_W0, _W1, _W2 = 0.225, 0.132394152788506, 0.125939180544827
_QP = np.array([[1 / 3, 1 / 3, 1 / 3],
                [_A1, _B1, _B1], [_B1, _A1, _B1], [_B1, _B1, _A1],
                [_A2, _B2, _B2], [_B2, _A2, _B2], [_B2, _B2, _A2]])
_QW = np.array([_W0, _W1, _W1, _W1, _W2, _W2, _W2])


# -- results ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SIF:
    """Stress intensity factors at one tip from one integration domain.

    Attributes:
        K_I, K_II: [Pa√m], tip frame, MDEM.md §9 signs.
        J: the J integral [N/m] of the FE fields on the same domain.
        r_inner, r_outer: the q-function radii [m] (q = 1 up to r_inner, 0 from r_outer).
        tip: (2,) tip position [m]; direction: (2,) unit vector ahead of the tip.
        E_prime: E' [Pa]; kappa: Kolosov constant; mu: shear modulus [Pa].
        n_cells: cells where ∇q ≠ 0 (the ring that carries the integral).
    """
    K_I: float
    K_II: float
    J: float
    r_inner: float
    r_outer: float
    tip: np.ndarray = field(repr=False)
    direction: np.ndarray = field(repr=False)
    E_prime: float = field(repr=False, default=0.0)
    kappa: float = field(repr=False, default=0.0)
    mu: float = field(repr=False, default=0.0)
    n_cells: int = 0

    @property
    def J_from_K(self) -> float:
        """``(K_I² + K_II²)/E'`` [N/m]: equals :attr:`J` up to discretisation error."""
        return (self.K_I ** 2 + self.K_II ** 2) / self.E_prime


@dataclass(frozen=True)
class DomainStudy:
    """:class:`SIF` of one tip over several domain sizes (:func:`domain_study`).

    Attributes:
        results: one SIF per domain, in the order of the radii.
        K_I, K_II: the mean over the domains [Pa√m].
        spread: largest deviation of K_I or K_II from its mean over the domains, relative to
            ``√(K_I² + K_II²)`` (the measure of domain independence).
    """
    results: list
    K_I: float
    K_II: float
    spread: float


@dataclass(frozen=True)
class CODEstimate:
    """Stress intensity factors by displacement extrapolation (:func:`displacement_extrapolation`).

    Attributes:
        K_I, K_II: the line fits of ``K*(r)`` extrapolated to ``r = 0`` [Pa√m].
        r: (k,) distances of the face node pairs used [m]; KI_star, KII_star: (k,) ``K*(r)``.
    """
    K_I: float
    K_II: float
    r: np.ndarray = field(repr=False)
    KI_star: np.ndarray = field(repr=False)
    KII_star: np.ndarray = field(repr=False)


# -- helpers ------------------------------------------------------------------------------------
def tip_frame(mesh: Mesh, tip: str, crack: str) -> tuple[np.ndarray, np.ndarray]:
    """Position of a tip and the crack direction there, from the mesh's named groups.

    Args:
        mesh: the Mesh (e.g. from ``meshes/crack_plate.geo``).
        tip: Physical Point of the tip (e.g. ``"tip_b"``).
        crack: Physical Curve of the crack (e.g. ``"crack"``).

    Returns:
        ``(tip (2,), direction (2,))``: the direction is that of the crack edge ending at the tip,
        pointing ahead of the tip (from the other node of that edge to the tip).
    """
    nodes = mesh.nodes_of(tip)
    if mesh.group(tip).dim != 0 or nodes.size != 1:
        raise InputError(f"tip group {tip!r} must be a Physical Point with one node, has "
                         f"{nodes.size}")
    n = int(nodes[0])
    e = mesh.edges[mesh.group(crack, dims=(1,)).name]
    at = e[(e == n).any(axis=1)]
    if at.shape[0] == 0:
        raise InputError(f"tip {tip!r} (node {n}) is not an end of the crack curve {crack!r}")
    other = np.where(at[:, 0] == n, at[:, 1], at[:, 0])
    p = mesh.points
    d = (p[n] - p[other]).mean(axis=0)
    return p[n].copy(), d / np.linalg.norm(d)


def _frame(tip, direction) -> tuple[np.ndarray, np.ndarray]:
    tip = np.asarray(tip, float).reshape(2)
    d = np.asarray(direction, float).reshape(2)
    nd = np.linalg.norm(d)
    if not np.isfinite(nd) or nd == 0:
        raise InputError(f"crack direction must be a non-zero vector, got {direction!r}")
    d = d / nd
    R = np.array([[d[0], d[1]], [-d[1], d[0]]])         # rows: x' = d, y' = ẑ × d
    return tip, R


def _q_profile(r: np.ndarray, r1: float, r2: float, profile: str) -> np.ndarray:
    t = np.clip((r2 - r) / (r2 - r1), 0.0, 1.0)
    if profile == "linear":
        return t
    if profile == "smooth":
        return t * t * (3 - 2 * t)
    raise InputError(f"q profile must be 'linear' or 'smooth', got {profile!r}")


def _cell_body_force(model: Model) -> np.ndarray:
    m = model.mesh
    b = np.zeros((m.n_cells, 2))
    for c in model.of_type(BodyForce):
        b[m.cells_in(c.region)] += np.asarray(c.value, float)
    return b


def _boundary_edges(mesh: Mesh) -> np.ndarray:
    tri = mesh.triangles.astype(np.int64)
    e = np.sort(tri[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
    u, cnt = np.unique(e, axis=0, return_counts=True)
    return u[cnt == 1]


# -- interaction integral -----------------------------------------------------------------------
def interaction_integral(model: Model, solution, tip, direction, r_outer: float, *,
                         r_inner: float | None = None, profile: str = "linear") -> SIF:
    """K_I, K_II and J at a crack tip by the domain interaction integral.

    Args:
        model: the Model that was solved (materials, body forces).
        solution: its :class:`~mdemfx.fem.elasticity.FemSolution` on a slit mesh.
        tip: (2,) tip position [m] (a mesh node; see :func:`tip_frame`).
        direction: (2,) crack direction at the tip, pointing ahead of the tip (normalised here).
        r_outer: radius [m] where q reaches 0; the domain must contain no boundary but the
            straight faces of this crack behind the tip (so less than the crack length, the
            distance to the plate edges and to other cracks).
        r_inner: radius [m] up to which q = 1 (default ``r_outer / 2``; 0 gives the pyramid q).
            A few elements at least, so that the ring stays clear of the tip elements.
        profile: ``"linear"`` (q linear in r between the radii) or ``"smooth"`` (cubic
            smoothstep); q is its P1 interpolant.

    Returns:
        The :class:`SIF`.

    Raises:
        InputError: bad radii; anisotropic or non-uniform material in the domain; a non-uniform
            initial stress or pore-pressure change in the domain; a boundary other than the crack
            faces behind the tip in the domain, or no crack faces (mesh not slit).
    """
    mesh = model.mesh
    if solution.displacement.shape != (mesh.n_points, 2):
        raise InputError("the solution does not belong to this model's mesh")
    tip, R = _frame(tip, direction)
    r2 = float(r_outer)
    r1 = 0.5 * r2 if r_inner is None else float(r_inner)
    if not (np.isfinite(r2) and r2 > 0 and 0 <= r1 < r2):
        raise InputError(f"domain radii must satisfy 0 <= r_inner < r_outer, got r_inner = {r1}, "
                         f"r_outer = {r2}")
    p = mesh.points
    tri = mesh.triangles.astype(np.int64)
    xl = (p - tip) @ R.T                                    # node coordinates in the tip frame
    rn = np.hypot(xl[:, 0], xl[:, 1])
    size = float(np.linalg.norm(np.ptp(p, axis=0)))
    _check_domain(mesh, xl, r2, size)

    qn = _q_profile(rn, r1, r2, profile)
    qc = qn[tri]                                            # (nc, 3)
    dom = np.flatnonzero(qc.max(axis=1) > 0)                # cells with q > 0 somewhere
    if dom.size == 0:
        raise InputError(f"the domain r < {r2:g} m around the tip contains no cell")

    # Material and eigenstress in the domain.
    C = model.cell_C()[dom]
    if np.abs(C - C[0]).max() > 1e-12 * np.abs(C[0]).max():
        raise InputError("stress intensity factors: the material is not uniform in the "
                         f"integration domain (r < {r2:g} m); use a smaller domain")
    mu, kappa, Ep = isotropic_constants(C[0])
    strain = solution.strain[dom]
    sig = solution.total_stress[dom]
    s0 = sig - strain @ C[0].T                              # σ₀ − α Δp I per cell
    scale = max(np.abs(sig).max(), 1e-300)
    if np.abs(s0 - s0.mean(axis=0)).max() > 1e-9 * scale:
        raise InputError("stress intensity factors: the initial stress / pore-pressure change is "
                         f"not uniform in the integration domain (r < {r2:g} m); only a uniform "
                         "one is supported")
    e0 = np.linalg.solve(C[0], s0.mean(axis=0))             # its compatible uniform strain

    # FE fields per cell in the tip frame: ∇u* = ∇u + ε₀ (tensor), σ (total).
    P = xl[tri[dom]]                                        # (k, 3, 2) local coordinates
    d1 = P[:, 1] - P[:, 0]
    d2 = P[:, 2] - P[:, 0]
    det = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    area = 0.5 * np.abs(det)
    # Shape-function gradients (k, 3, 2).
    gN = np.empty((dom.size, 3, 2))
    gN[:, 1, 0], gN[:, 1, 1] = d2[:, 1] / det, -d2[:, 0] / det
    gN[:, 2, 0], gN[:, 2, 1] = -d1[:, 1] / det, d1[:, 0] / det
    gN[:, 0] = -gN[:, 1] - gN[:, 2]
    ul = solution.displacement[tri[dom]] @ R.T              # (k, 3, 2) local displacements
    G = np.einsum("kai,kaj->kij", ul, gN)                   # G[i, j] = ∂u_i/∂x_j (local)
    E0 = np.array([[e0[0], 0.5 * e0[2]], [0.5 * e0[2], e0[1]]])
    G = G + R @ E0 @ R.T
    S = np.empty((dom.size, 2, 2))
    S[:, 0, 0], S[:, 1, 1] = sig[:, 0], sig[:, 1]
    S[:, 0, 1] = S[:, 1, 0] = sig[:, 2]
    S = np.einsum("ij,kjl,ml->kim", R, S, R)
    gq = np.einsum("ka,kaj->kj", qc[dom], gN)               # ∇q (local), constant per cell
    bl = _cell_body_force(model)[dom] @ R.T                 # body force (local)

    # J from the FE fields: (σ_ij u_i,1 − W δ_1j) q,j − b_i u_i,1 q.
    eps = 0.5 * (G + np.transpose(G, (0, 2, 1)))
    W = 0.5 * np.einsum("kij,kij->k", S, eps)
    qm = qc[dom].mean(axis=1)                               # ∫ q dA / A for a P1 q
    Jc = (np.einsum("kij,ki,kj->k", S, G[:, :, 0], gq) - W * gq[:, 0]
          - qm * np.einsum("ki,ki->k", bl, G[:, :, 0]))
    J = float(np.sum(area * Jc))

    # Interaction integrals at the quadrature points.
    X = np.einsum("qa,kai->kqi", _QP, P)                    # (k, nq, 2)
    qq = np.einsum("qa,ka->kq", _QP, qc[dom])
    aux = williams_fields(X[..., 0], X[..., 1], mu, kappa)
    Cinv = np.linalg.inv(C[0])
    I = {}
    for mode, (sxx, syy, sxy, ux, uy, dux, duy) in aux.items():
        ea = np.einsum("ij,jkq->ikq", Cinv, np.stack([sxx, syy, sxy]))   # (3, k, nq) aux strain
        w_int = S[:, 0, 0, None] * ea[0] + S[:, 1, 1, None] * ea[1] + S[:, 0, 1, None] * ea[2]
        # σ_ij u^a_i,1 q,j
        t1 = ((S[:, 0, 0, None] * dux + S[:, 1, 0, None] * duy) * gq[:, 0, None]
              + (S[:, 0, 1, None] * dux + S[:, 1, 1, None] * duy) * gq[:, 1, None])
        # σ^a_ij u_i,1 q,j
        t2 = ((sxx * G[:, 0, 0, None] + sxy * G[:, 1, 0, None]) * gq[:, 0, None]
              + (sxy * G[:, 0, 0, None] + syy * G[:, 1, 0, None]) * gq[:, 1, None])
        t3 = -w_int * gq[:, 0, None]
        t4 = -qq * (bl[:, 0, None] * dux + bl[:, 1, None] * duy)
        I[mode] = float(np.sum(area[:, None] * _QW[None, :] * (t1 + t2 + t3 + t4)))
    return SIF(K_I=0.5 * Ep * I["I"], K_II=0.5 * Ep * I["II"], J=J, r_inner=r1, r_outer=r2,
               tip=tip, direction=R[0].copy(), E_prime=Ep, kappa=kappa, mu=mu,
               n_cells=int(np.count_nonzero(np.abs(gq).sum(axis=1) > 0)))


def _check_domain(mesh: Mesh, xl: np.ndarray, r2: float, size: float) -> None:
    """Every boundary edge with a node within r2 of the tip must lie on the ray behind the tip."""
    be = _boundary_edges(mesh)
    r = np.hypot(xl[:, 0], xl[:, 1])
    near = be[(r[be] < r2).any(axis=1)]
    tol = 1e-9 * size
    on_ray = (np.abs(xl[near, 1]) <= tol).all(axis=1) & (xl[near, 0] <= tol).all(axis=1)
    if not on_ray.all():
        k = near[~on_ray][0]
        q = mesh.points[k[0]]
        raise InputError(f"the integration domain (r < {r2:g} m of the tip) reaches a boundary "
                         f"that is not the straight crack behind the tip (edge at ({q[0]:.6g}, "
                         f"{q[1]:.6g})): another crack, a plate edge, or a crack that is not "
                         "straight in the domain; use a smaller radius")
    if near.shape[0] == 0:
        raise InputError("no crack faces in the integration domain: the mesh is not split along "
                         "the crack (use slit = 1 in crack_plate.geo), or the tip/direction is "
                         "wrong (the direction must point ahead of the tip, away from the crack)")
    # The faces must run without a gap from the tip to beyond r2 (else the domain holds the
    # other end of the crack, or a second crack on the same line).
    iv = np.sort(xl[near, 0], axis=1)                      # [x_min, x_max] of each edge, <= 0
    iv = iv[np.argsort(-iv[:, 1])]
    reach = 0.0
    for lo, hi in iv:
        if hi < reach - tol:
            break
        reach = min(reach, lo)
    if -reach < r2 * (1 - 1e-9):
        raise InputError(f"the integration domain (r < {r2:g} m of the tip) reaches the other end "
                         f"of the crack faces, {-reach:.6g} m behind the tip; use a smaller radius")


def domain_study(model: Model, solution, tip, direction, radii, *, inner_ratio: float = 0.5,
                 profile: str = "linear") -> DomainStudy:
    """:func:`interaction_integral` for several outer radii (``r_inner = inner_ratio · r``), to show
    domain independence.

    Returns:
        The :class:`DomainStudy` (results, mean K_I and K_II, relative spread).
    """
    res = [interaction_integral(model, solution, tip, direction, float(r),
                                r_inner=inner_ratio * float(r), profile=profile) for r in radii]
    if not res:
        raise InputError("domain_study needs at least one radius")
    KI = np.array([s.K_I for s in res])
    KII = np.array([s.K_II for s in res])
    ref = max(float(np.hypot(KI.mean(), KII.mean())), 1e-300)
    spread = float(max(np.abs(KI - KI.mean()).max(), np.abs(KII - KII.mean()).max()) / ref)
    return DomainStudy(results=res, K_I=float(KI.mean()), K_II=float(KII.mean()), spread=spread)


# -- displacement extrapolation -----------------------------------------------------------------
def displacement_extrapolation(model: Model, solution, tip, direction, r_max: float, *,
                               r_min: float | None = None, fit: str = "p1") -> CODEstimate:
    """K_I and K_II from the crack-face displacement jumps behind the tip (slit mesh).

    The node pairs of the slit (two nodes at the same place, on opposite faces) with
    ``r_min <= r <= r_max`` behind the tip give ``K*(r) = (E'/8) √(2π/r) Δu`` in the tip frame
    (``Δu = u(+y face) − u(−y face)``; which node of a pair is on the +y face is decided by the
    centroids of its triangles), fitted by least squares and taken at ``r = 0``:

    * ``fit="linear"``: ``K*(r) = K + B r``, the classic extrapolation (exact for a Griffith crack,
      whose ``K*(r) = K √(1 − r/2a)``, to first order); with P1 elements it comes out a few per
      cent low, because the P1 crack opening falls short near the tip.
    * ``fit="p1"`` (default): ``K*(r) = K + B r + C/r``. The ``C/r`` term takes up that P1 deficit,
      which behaves like ``−0.16 K h/r`` (``h`` the element size at the tip, observed for the
      central crack on ``crack_plate.geo`` meshes); about 0.5 % error there instead of 2-4 %.

    Args:
        r_max: largest distance [m] behind the tip (well below the crack length).
        r_min: smallest distance [m]; default: 1.5 times that of the pair nearest the tip (that
            pair, the poorest, is left out).

    Returns:
        The :class:`CODEstimate`.

    Raises:
        InputError: too few node pairs in the range (mesh not slit, or r_max too small).
    """
    mesh = model.mesh
    tip, R = _frame(tip, direction)
    if fit not in ("linear", "p1"):
        raise InputError(f"fit must be 'linear' or 'p1', got {fit!r}")
    p = mesh.points
    xl = (p - tip) @ R.T
    size = float(np.linalg.norm(np.ptp(p, axis=0)))
    tol = 1e-9 * size
    r = np.hypot(xl[:, 0], xl[:, 1])
    cand = np.flatnonzero((np.abs(xl[:, 1]) <= tol) & (xl[:, 0] < 0) & (r <= r_max))
    dom = np.flatnonzero((r[mesh.triangles] <= r_max).any(axis=1))
    C = model.cell_C()[dom]
    if np.abs(C - C[0]).max() > 1e-12 * np.abs(C[0]).max():
        raise InputError("displacement extrapolation: the material is not uniform within "
                         f"r_max = {r_max:g} m of the tip")
    mu, kappa, Ep = isotropic_constants(C[0])
    # Pairs: same coordinates.
    key = np.round(xl[cand] / tol).astype(np.int64)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inv = inv.reshape(-1)
    pairs = np.array([cand[inv == g] for g in np.flatnonzero(cnt == 2)]).reshape(-1, 2)
    if pairs.shape[0]:
        rp = r[pairs[:, 0]]
        lo = 1.5 * rp.min() if r_min is None else float(r_min)
        pairs = pairs[rp >= lo]
    need = 3 if fit == "p1" else 2
    if pairs.shape[0] < need:
        raise InputError(f"displacement extrapolation: {pairs.shape[0]} crack-face node pair(s) "
                         f"within r <= {r_max:g} m behind the tip (need {need}); is the mesh "
                         "slit (slit = 1), and r_max larger than a few elements?")
    # The + node has its triangles on the y' > 0 side.
    cent = ((p[mesh.triangles].mean(axis=1) - tip) @ R.T)[:, 1]
    ysum = np.zeros(mesh.n_points)
    np.add.at(ysum, mesh.triangles.ravel(), np.repeat(cent, 3))
    swap = ysum[pairs[:, 0]] < ysum[pairs[:, 1]]
    pairs[swap] = pairs[swap][:, ::-1]
    du = (solution.displacement[pairs[:, 0]] - solution.displacement[pairs[:, 1]]) @ R.T
    rr = r[pairs[:, 0]]
    order = np.argsort(rr)
    rr, du = rr[order], du[order]
    f = 0.125 * Ep * np.sqrt(2 * np.pi / rr)
    KI_s, KII_s = f * du[:, 1], f * du[:, 0]
    cols = [np.ones_like(rr), rr] + ([rr.min() / rr] if fit == "p1" else [])
    A = np.stack(cols, axis=1)
    cI = np.linalg.lstsq(A, KI_s, rcond=None)[0]
    cII = np.linalg.lstsq(A, KII_s, rcond=None)[0]
    return CODEstimate(K_I=float(cI[0]), K_II=float(cII[0]), r=rr, KI_star=KI_s, KII_star=KII_s)
