"""Central-difference time stepping of the particles, damping and kinematic conditions.

Particles with neither an external load nor a kinematic condition carry ``aux[i] = -1`` and take
the short path; the others index the small ``aux`` arrays:

* ``fext`` (k, 2) external force at full load [N] (scaled by the load factor λ);
* ``bc_mode`` (k, 2) int8: 0 free, 1 prescribed displacement, 2 prescribed velocity,
  3 roller (both components): the velocity normal to the support is removed;
* ``bc_value`` (k, 2): displacement [m] or velocity [m/s] at full ramp, or a roller's unit
  normal; ``bc_ramp`` (k, 2) [s];
* ``fres`` (k, 2) out: the resultant ``F_int + λ F_ext`` of the step (reactions, unbalance).

Cycle of one step (velocities at half steps, MDEM.md §3): the particle pass turns the cluster
forces ``fc`` of ``xⁿ`` into ``vⁿ⁺½`` and ``xⁿ⁺¹``; the cluster pass then updates the contact forces
with ``du = Δv·n dt`` and writes the ``fc`` of ``xⁿ⁺¹``, and the joint pass (failed contacts) its
own rows after them. After every step ``fc`` matches the state.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from .fluid import fluid_joint_rows
from .forces import cluster_pass, gather_one, joint_pass, joint_pass_from
from .laws import central_difference_velocity, local_damping_force, ramp


@nb.njit(inline="always", cache=True, error_model="numpy")
def roller_update(i: int, k: int, fx: float, fy: float, pos: np.ndarray, vel: np.ndarray,
                  im: float, fext: np.ndarray, bc_value: np.ndarray, lam: float, alpha: float,
                  c_visc: float, dt: float, track: bool, work: np.ndarray) -> None:
    """One step of a particle on a roller of unit normal ``bc_value[k]``.

    The support takes the normal force; the tangential force moves the particle (with the
    stage's damping), and the velocity left is projected on the tangent, so a node on a
    straight support stays on its line: ``n·(x − X0) = 0`` to round-off. The reaction is
    normal to the motion and does no work.
    """
    nx = bc_value[k, 0]
    ny = bc_value[k, 1]
    fn = fx * nx + fy * ny
    ftx = fx - fn * nx
    fty = fy - fn * ny
    vx0 = vel[i, 0]
    vy0 = vel[i, 1]
    fdx = local_damping_force(ftx, vx0, alpha) if alpha > 0.0 else 0.0
    fdy = local_damping_force(fty, vy0, alpha) if alpha > 0.0 else 0.0
    vx = central_difference_velocity(vx0, ftx + fdx, im, c_visc, dt)
    vy = central_difference_velocity(vy0, fty + fdy, im, c_visc, dt)
    vn = vx * nx + vy * ny
    vx -= vn * nx
    vy -= vn * ny
    if track:
        mx = 0.5 * (vx0 + vx)
        my = 0.5 * (vy0 + vy)
        work[i, 1] -= ((fdx - c_visc * mx / im) * mx + (fdy - c_visc * my / im) * my) * dt
        work[i, 0] += lam * (fext[k, 0] * mx + fext[k, 1] * my) * dt
    vel[i, 0] = vx
    vel[i, 1] = vy
    pos[i, 0] += dt * vx
    pos[i, 1] += dt * vy


@nb.njit(parallel=True, cache=True, error_model="numpy")
def particle_pass(pos: np.ndarray, vel: np.ndarray, X0: np.ndarray, inv_mass: np.ndarray,
                  ptr: np.ndarray, idx: np.ndarray, fc: np.ndarray, aux: np.ndarray,
                  fext: np.ndarray, bc_mode: np.ndarray, bc_value: np.ndarray,
                  bc_ramp: np.ndarray, fres: np.ndarray, lam: float, t_next: float,
                  alpha: float, c_visc: float, dt: float, track: bool, work: np.ndarray,
                  kin: float) -> None:
    """Advance all particles one step (Newton's second law, central differences).

    Args:
        pos, vel: (n, 2) positions [m] and half-step velocities [m/s], updated in place.
        X0: (n, 2) reference positions [m] (prescribed displacements are measured from them).
        inv_mass: (n,) inverse lumped masses [1/kg].
        ptr, idx, fc: the cluster forces and the CSR map (see :mod:`.forces`).
        aux, fext, bc_mode, bc_value, bc_ramp, fres: see the module docstring.
        lam: load factor of the external forces.
        t_next: time at the end of the step [s] (for kinematic ramps).
        alpha: local non-viscous damping coefficient (Cundall), 0 for none.
        c_visc: mass-proportional viscous damping [1/s], 0 for none.
        dt: time step [s].
        track: accumulate energy terms into ``work``.
        work: (n, 2) per particle: [:, 0] work of external forces and reactions [J],
            [:, 1] energy dissipated by damping [J] (only when ``track``).
        kin: factor on the kinematic values (the load step of a static stage; 1 otherwise).
    """
    n = pos.shape[0]
    for i in nb.prange(n):
        fx, fy = gather_one(fc, ptr, idx, i)
        k = aux[i]
        if k >= 0:
            fx += lam * fext[k, 0]
            fy += lam * fext[k, 1]
            fres[k, 0] = fx
            fres[k, 1] = fy
        im = inv_mass[i]
        if k >= 0 and bc_mode[k, 0] == 3:
            roller_update(i, k, fx, fy, pos, vel, im, fext, bc_value, lam, alpha, c_visc, dt,
                          track, work)
            continue
        for d in range(2):
            F = fx if d == 0 else fy
            v_old = vel[i, d]
            mode = 0
            if k >= 0:
                mode = bc_mode[k, d]
            if mode == 0:
                fd = local_damping_force(F, v_old, alpha) if alpha > 0.0 else 0.0
                v_new = central_difference_velocity(v_old, F + fd, im, c_visc, dt)
                if track:
                    vm = 0.5 * (v_old + v_new)
                    # Dissipated = minus the power of the damping forces.
                    work[i, 1] -= (fd - c_visc * vm / im) * vm * dt
                    if k >= 0:
                        work[i, 0] += lam * fext[k, d] * vm * dt
            else:
                r = kin * ramp(t_next, bc_ramp[k, d])
                if mode == 1:
                    v_new = (X0[i, d] + bc_value[k, d] * r - pos[i, d]) / dt
                else:
                    v_new = bc_value[k, d] * r
                if track:
                    vm = 0.5 * (v_old + v_new)
                    # Reaction R = m a − F_int − λF_ext; the body receives λF_ext + R.
                    reac = (v_new - v_old) / (dt * im) - F
                    work[i, 0] += (lam * fext[k, d] + reac) * vm * dt
            vel[i, d] = v_new
            pos[i, d] += dt * v_new


@nb.njit(inline="always", cache=True, error_model="numpy")
def step_factors(t: float, t_next: float, static: bool, static_factor: float,
                 load_ramp: float) -> tuple[float, float, float]:
    """(λ of the loads, factor on the kinematic values, time the kinematic ramps are read at)
    for a step from ``t`` to ``t_next`` [s]: a static stage has its load step at once and the
    ramps done; a dynamic one ramps the loads over ``load_ramp`` [s]."""
    if static:
        return static_factor, static_factor, np.inf
    return ramp(t, load_ramp), 1.0, t_next


@nb.njit(cache=True, error_model="numpy")
def run_steps(nsteps: int, step0: int, t0: float, dt: float, pos: np.ndarray, vel: np.ndarray,
              X0: np.ndarray, dirpos_is_ref: bool, inv_mass: np.ndarray, tri: np.ndarray,
              K6: np.ndarray, f: np.ndarray, fc: np.ndarray, ptr: np.ndarray, idx: np.ndarray,
              aux: np.ndarray, fext: np.ndarray, bc_mode: np.ndarray, bc_value: np.ndarray,
              bc_ramp: np.ndarray, fres: np.ndarray, load_ramp: float, static: bool,
              static_factor: float, alpha: float, c_visc: float, track: bool, work: np.ndarray, bad: np.ndarray,
              flag: np.ndarray, ja: np.ndarray, jb: np.ndarray, jn: np.ndarray,
              jkn: np.ndarray, jks: np.ndarray, jmu: np.ndarray, jfn0: np.ndarray,
              jfn: np.ndarray, jfs: np.ndarray, jslip: np.ndarray, jstate: np.ndarray,
              jfrom: bool, jus0: np.ndarray, jfs0: np.ndarray, jslip0: np.ndarray,
              jfp: np.ndarray) -> int:
    """Run ``nsteps`` steps of the cycle (particle pass, then cluster pass).

    Args:
        step0, t0: step number and time [s] at the start.
        dirpos_is_ref: small-strain option: contact directions from ``X0`` instead of ``pos``.
        load_ramp: ramp time [s] of the external forces.
        static: loads and kinematic values at ``static_factor`` of their full values at once
            (ramps done), as a static stage needs.
        static_factor: the load step of a static stage (1: full loads).
        ja..jstate: the failed (joint) contacts, see :func:`.forces.joint_pass`.
        jfrom: a static load step: the joints' shear law from the step's start state
            ``jus0``, ``jfs0``, ``jslip0`` (:func:`.forces.joint_pass_from`); else incremental.
        jfp: (nj,) the fluid's normal force on each joint's faces [N]
            (:func:`.fluid.fluid_joint_rows`, after the joint pass: the rows carry the total
            force, effective − p L t); empty: no fluid, the pass is not run.
        Others: see :func:`particle_pass` and :func:`.forces.cluster_pass`.

    Returns:
        The number of steps run: fewer than ``nsteps`` if a cluster went non-finite.
    """
    for s in range(nsteps):
        t_next = t0 + (s + 1) * dt
        lam, kin, t_eval = step_factors(t0 + s * dt, t_next, static, static_factor, load_ramp)
        particle_pass(pos, vel, X0, inv_mass, ptr, idx, fc, aux, fext, bc_mode, bc_value,
                      bc_ramp, fres, lam, t_eval, alpha, c_visc, dt, track, work, kin)
        dirpos = X0 if dirpos_is_ref else pos
        cluster_pass(dirpos, vel, tri, K6, f, dt, fc, bad, step0 + s + 1, flag,
                     not dirpos_is_ref)
        if ja.shape[0] > 0:
            if jfrom:
                joint_pass_from(pos, X0, ja, jb, jn, jkn, jks, jmu, jfn0, jus0, jfs0, jslip0,
                                jfn, jfs, jslip, jstate, fc, 3 * tri.shape[0])
            else:
                joint_pass(pos, vel, X0, ja, jb, jn, jkn, jks, jmu, jfn0, jfn, jfs, jslip,
                           jstate, dt, fc, 3 * tri.shape[0])
            if jfp.shape[0] > 0:
                fluid_joint_rows(jn, jfp, fc, 3 * tri.shape[0])
        if flag[0] != 0:
            return s + 1
    return nsteps
