"""Fluid in cracks: the fluid's force on the crack faces, apertures, lubrication flow.

Pure ``@numba.njit`` functions over flat arrays (:mod:`mdemfx.fluid` wires them).

Sign convention (tension positive, shared/MDEM.md §1 and §12): a failed contact (joint) across a
crack carries the *effective* normal force ``f_n'`` of its smooth-joint law (compression
negative, zero when open; its Coulomb limit is ``μ|f_n'|``). The fluid pressure ``p`` acts on
both faces of the stretch of crack the joint stands for (face length ``L``, thickness ``t``), so
the *total* normal force that the joint transmits between its particles is

    f_n = f_n' − p L t        (MDEM.md §12: f_n' = f_n + p A_face),

i.e. the fluid pushes the faces apart. The joint force on particle a is ``f_n n + f_s t`` (the
joint convention of :func:`mdemfx.kernels.forces.joint_pass`), so the fluid adds ``−p L t n`` on
a and ``+p L t n`` on b.

Units of the flow (everything per unit height of the plate, as in MDEM.md §12): aperture w [m],
face length L [m], fluid volume per unit height [m²], flux q and injection rate Q [m²/s],
pressure [Pa], viscosity μ [Pa s], compressibility c_f [1/Pa], Carter coefficient C_L [m/√s].
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(parallel=True, cache=True, error_model="numpy")
def fluid_joint_rows(jn: np.ndarray, jfp: np.ndarray, fc: np.ndarray, row0: int) -> None:
    """Add the fluid's push on the faces to the joint rows of ``fc`` (after the joint pass).

    Args:
        jn: (nj, 2) joint normals (from a's side to b's side).
        jfp: (nj,) fluid normal force ``p L t`` [N] per joint (0: no fluid on it; skipped, so
            those rows keep their bits).
        fc: the cluster/joint force rows; joint k's rows are ``row0 + 2k`` (on a) and
            ``row0 + 2k + 1`` (on b). Updated in place: ``−jfp n`` on a, ``+jfp n`` on b.
        row0: first joint row (3 nc).
    """
    nj = jn.shape[0]
    for k in nb.prange(nj):
        q = jfp[k]
        if q != 0.0:
            r = row0 + 2 * k
            fx = q * jn[k, 0]
            fy = q * jn[k, 1]
            fc[r, 0] -= fx
            fc[r, 1] -= fy
            fc[r + 1, 0] += fx
            fc[r + 1, 1] += fy


@nb.njit(cache=True, error_model="numpy")
def joint_openings(pos: np.ndarray, X0: np.ndarray, ja: np.ndarray, jb: np.ndarray,
                   jn: np.ndarray, joint: np.ndarray, out: np.ndarray) -> None:
    """Normal opening ``u_n = ((x_b − x_a) − (X_b − X_a))·n`` [m] of the joints ``joint``.

    The expression of :func:`mdemfx.kernels.forces._joint_kinematics` (positive opens).

    Args:
        pos, X0: (n, 2) current and reference positions [m].
        ja, jb, jn: the joints' particles and normals (:class:`mdemfx.discontinuities.Joints`).
        joint: (m,) int32 the joints asked for.
        out: (m,) the openings, written.
    """
    for i in range(joint.shape[0]):
        k = joint[i]
        a = ja[k]
        b = jb[k]
        ux = (pos[b, 0] - pos[a, 0]) - (X0[b, 0] - X0[a, 0])
        uy = (pos[b, 1] - pos[a, 1]) - (X0[b, 1] - X0[a, 1])
        out[i] = ux * jn[k, 0] + uy * jn[k, 1]


@nb.njit(cache=True, error_model="numpy")
def segment_conductance(w: np.ndarray, seg_a: np.ndarray, seg_b: np.ndarray,
                        seg_len: np.ndarray, mu: float, out: np.ndarray) -> None:
    """Cubic-law conductance of each segment between two fluid nodes [m²/(Pa s)].

    ``C = w_s³ / (12 μ d)`` with ``w_s = (w_a + w_b)/2`` the segment's aperture and ``d`` its
    length: the flux per unit height from a to b is ``q = C (p_a − p_b)`` (Poiseuille flow
    between parallel plates, MDEM.md §12, ``q = −(w³/μ') ∂p/∂s``, ``μ' = 12 μ``).
    """
    for s in range(seg_a.shape[0]):
        ws = 0.5 * (w[seg_a[s]] + w[seg_b[s]])
        out[s] = ws * ws * ws / (12.0 * mu * seg_len[s])


@nb.njit(cache=True, error_model="numpy")
def injection_rate(t: float, times: np.ndarray, rates: np.ndarray) -> float:
    """Injection rate Q(t) [m²/s] of a piecewise-linear history (held beyond its ends)."""
    n = times.shape[0]
    if t <= times[0]:
        return rates[0]
    if t >= times[n - 1]:
        return rates[n - 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if times[mid] <= t:
            lo = mid
        else:
            hi = mid
    r = (t - times[lo]) / (times[hi] - times[lo])
    return rates[lo] + r * (rates[hi] - rates[lo])


@nb.njit(cache=True, error_model="numpy")
def pressure_from_volume(Vb: np.ndarray, dV: np.ndarray, w: np.ndarray, length: np.ndarray,
                         p0: float, cf: float, p: np.ndarray) -> None:
    """Pressure from the fluid held in each node's stretch of crack (linear equation of state).

    The fluid volume at the reference pressure ``p0`` (its mass over the reference density)
    held by node i is ``V_i = w_i L_i (1 + c_f (p_i − p0))``, kept as a base ``Vb_i`` (fixed)
    plus an excess ``dV_i`` (what flows), so that a small compression is not lost in the
    round-off of the whole volume: ``p_i = p0 + ((Vb_i − w_i L_i) + dV_i) / (c_f w_i L_i)``.
    """
    for i in range(dV.shape[0]):
        wl = w[i] * length[i]
        p[i] = p0 + ((Vb[i] - wl) + dV[i]) / (cf * wl)


@nb.njit(cache=True, error_model="numpy")
def flow_steps(nsteps: int, dt: float, t0: float, Vb: np.ndarray, dV: np.ndarray,
               p: np.ndarray, w: np.ndarray,
               length: np.ndarray, seg_a: np.ndarray, seg_b: np.ndarray, seg_len: np.ndarray,
               mu: float, cf: float, p0: float, inj_node: np.ndarray, inj_share: np.ndarray,
               inj_times: np.ndarray, inj_rates: np.ndarray, leak_coeff: float,
               t_open: np.ndarray, cond: np.ndarray, flux: np.ndarray,
               totals: np.ndarray) -> None:
    """Explicit lubrication flow along a crack network at fixed apertures, ``nsteps`` steps.

    Finite volumes on the fluid nodes (one per crack joint; node i stands for the face length
    ``L_i``), segments between neighbouring nodes. Per step, from the pressures of its start:

    * flux along each segment (cubic law, :func:`segment_conductance`):
      ``q_s = C_s (p_a − p_b)`` [m²/s], ``dV_a −= q_s dt``, ``dV_b += q_s dt``;
    * injection: ``Q(t + dt/2)`` [m²/s] (:func:`injection_rate`), shared among ``inj_node``
      by ``inj_share`` (summing to 1), times dt;
    * Carter leak-off (``leak_coeff`` = C_L > 0): each of the two faces of node i loses
      ``2 C_L L_i (√(t + dt − t_open,i) − √(t − t_open,i))`` (the exact increment of the
      Carter volume ``2 C_L √(t − t_open)`` per unit face area), from ``t_open,i`` on;
    * the pressures from the volumes (:func:`pressure_from_volume`).

    The fluxes are exchanged between nodes, so the fluid held, injected and leaked balance
    to round-off every step (``totals``). Stable (and free of overshoot) for
    ``dt ≤ min_i c_f w_i L_i / Σ_{s∋i} C_s`` (:func:`stable_dt`).

    Args:
        nsteps, dt, t0: steps, step [s], time at the start [s].
        Vb, dV: (m,) fluid volume at the reference pressure per unit height [m²], a fixed
            base and the excess over it (updated): :func:`pressure_from_volume`.
        p: (m,) pressure [Pa], updated (must match the volumes on entry).
        w, length: (m,) apertures and face lengths of the nodes [m] (fixed over the steps).
        seg_a, seg_b, seg_len: (ns,) segment end nodes and lengths [m].
        mu, cf, p0: viscosity [Pa s], compressibility [1/Pa], reference pressure [Pa].
        inj_node, inj_share: (k,) injection nodes and their shares of Q.
        inj_times, inj_rates: (r,) the piecewise-linear history Q(t) [s], [m²/s].
        leak_coeff: Carter coefficient C_L [m/√s] (0: no leak-off).
        t_open: (m,) time from which each node leaks [s].
        cond: (ns,) out: segment conductances [m²/(Pa s)].
        flux: (ns,) out: the last step's flux from seg_a to seg_b [m²/s].
        totals: (2,) cumulative injected and leaked volume [m²], updated.
    """
    segment_conductance(w, seg_a, seg_b, seg_len, mu, cond)
    m = dV.shape[0]
    for step in range(nsteps):
        t = t0 + step * dt
        for s in range(seg_a.shape[0]):
            a = seg_a[s]
            b = seg_b[s]
            q = cond[s] * (p[a] - p[b])
            flux[s] = q
            dV[a] -= q * dt
            dV[b] += q * dt
        Q = injection_rate(t + 0.5 * dt, inj_times, inj_rates) * dt
        for k in range(inj_node.shape[0]):
            dV[inj_node[k]] += Q * inj_share[k]
        totals[0] += Q
        if leak_coeff > 0.0:
            for i in range(m):
                t1 = t + dt - t_open[i]
                if t1 > 0.0:
                    t00 = t - t_open[i]
                    r0 = math.sqrt(t00) if t00 > 0.0 else 0.0
                    dv = 4.0 * leak_coeff * length[i] * (math.sqrt(t1) - r0)
                    dV[i] -= dv
                    totals[1] += dv
        pressure_from_volume(Vb, dV, w, length, p0, cf, p)


@nb.njit(cache=True, error_model="numpy")
def stable_dt(w: np.ndarray, length: np.ndarray, seg_a: np.ndarray, seg_b: np.ndarray,
              seg_len: np.ndarray, mu: float, cf: float) -> float:
    """The explicit flow's stable step [s]: ``min_i S_i / Σ_{s∋i} C_s``, ``S_i = c_f w_i L_i``.

    Why: at fixed apertures the step of :func:`flow_steps` is forward Euler on
    ``S dp/dt = −A p`` (A the weighted graph Laplacian of the conductances, S the nodes'
    storage). Gershgorin bounds the eigenvalues of ``S⁻¹A`` by ``2 max_i Σ C_s / S_i``, and
    forward Euler is stable for ``dt λ_max ≤ 2``; at this step every new pressure is also a
    convex combination of the old ones (no overshoot, a discrete maximum principle).
    Returns inf for a node-less or segment-less network.
    """
    m = w.shape[0]
    csum = np.zeros(m)
    for s in range(seg_a.shape[0]):
        ws = 0.5 * (w[seg_a[s]] + w[seg_b[s]])
        c = ws * ws * ws / (12.0 * mu * seg_len[s])
        csum[seg_a[s]] += c
        csum[seg_b[s]] += c
    best = np.inf
    for i in range(m):
        if csum[i] > 0.0:
            d = cf * w[i] * length[i] / csum[i]
            if d < best:
                best = d
    return best
