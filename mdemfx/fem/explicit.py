"""Explicit central-difference stepping on the dolfinx-assembled stiffness (PETSc only).

A reference for the cost per step of the MDEM engine: the same lumped masses (``ρ A t / 3`` per
node), the same linear elastic forces (the P1 stiffness, which equals ``Σ Gᵀ K̄ G``, shared/MDEM.md
§2), one sparse matrix–vector product per step, no damping, no failure. Serial.
"""
from __future__ import annotations

import numpy as np

import dolfinx.fem
import dolfinx.fem.petsc
import dolfinx.la
import ufl
from petsc4py import PETSc

from ..model import Model
from .elasticity import _dirichlet, assemble_load, assemble_stiffness_petsc
from .mapping import FemMesh, to_dolfinx

__all__ = ["PetscExplicit", "lumped_mass"]


def lumped_mass(model: Model, fm: FemMesh | None = None) -> PETSc.Vec:
    """Lumped nodal masses ``m_i = Σ ρ A t / 3`` [kg] (row sums of the consistent P1 mass), one
    entry per dof (both components of a node carry the node's mass), dolfinx order.

    Assembled by dolfinx as ``∫ ρ t (v_x + v_y) dx`` with ρ per cell from ``model.cell_density()``.
    """
    fm = to_dolfinx(model.mesh) if fm is None else fm
    v = ufl.TestFunction(fm.V)
    rho = fm.cell_function(model.cell_density(), "density")
    t = dolfinx.fem.Constant(fm.dmesh, PETSc.ScalarType(model.thickness))
    dx = ufl.Measure("dx", domain=fm.dmesh)
    m = dolfinx.la.create_petsc_vector(fm.V.dofmap.index_map, fm.V.dofmap.index_map_bs)
    m.set(0.0)
    dolfinx.fem.petsc.assemble_vector(m, dolfinx.fem.form(t * rho * (v[0] + v[1]) * dx))
    m.assemble()
    return m


class PetscExplicit:
    """Undamped central differences ``v += dt (f − K u) / m; u += dt v`` with PETSc Mat/Vec.

    The stiffness is stored pre-scaled, ``A = M⁻¹ K`` with ``g = M⁻¹ f``, so that a step is one
    ``MatMultAdd`` and two ``VecAXPY``. Constrained dofs (the Model's prescribed displacements)
    start at their full prescribed value and do not move (their rows of ``M⁻¹`` are zero).
    Velocity conditions are not supported (static reference). Loads are the Model's equivalent
    nodal loads at full value (:func:`~mdemfx.fem.elasticity.assemble_load`).

    Attributes:
        fem: the dolfinx mesh and maps.
        K: (2n × 2n) PETSc AIJ stiffness [N/m], dolfinx dof order.
        mass: PETSc Vec of lumped masses [kg] per dof, dolfinx order.
        f: PETSc Vec of external loads [N], dolfinx order.
        u, v: PETSc Vecs of displacement [m] and (half-step) velocity [m/s], dolfinx order.
        n_steps: steps done since construction or :meth:`reset`.
    """

    def __init__(self, model: Model) -> None:
        self.model = model
        self.fem = fm = to_dolfinx(model.mesh)
        self.K = assemble_stiffness_petsc(model, fm)
        self.mass = lumped_mass(model, fm)
        self.f = assemble_load(model, fm)
        _, ddofs, vals = _dirichlet(model, fm)
        self._fixed, self._fixed_values = ddofs, vals
        minv = self.mass.duplicate()
        minv.set(1.0)
        minv.pointwiseDivide(minv, self.mass)
        minv.setValues(ddofs, np.zeros(ddofs.size))
        minv.assemble()
        self._A = self.K.duplicate(copy=True)
        self._A.diagonalScale(L=minv)
        self._neg_g = self.f.duplicate()
        self._neg_g.pointwiseMult(minv, self.f)
        self._neg_g.scale(-1.0)
        minv.destroy()
        self.u = self.f.duplicate()
        self.v = self.f.duplicate()
        self._r = self.f.duplicate()
        self.reset()

    def reset(self) -> None:
        """Back to rest: ``u`` zero except the prescribed values, ``v`` zero."""
        self.u.set(0.0)
        self.u.setValues(self._fixed, self._fixed_values)
        self.u.assemble()
        self.v.set(0.0)
        self.n_steps = 0

    def steps(self, n: int, dt: float) -> None:
        """Do ``n`` explicit steps of size ``dt`` [s] (PETSc operations only).

        Per step: ``r = M⁻¹ (K u − f)`` (one MatMultAdd), ``v −= dt r``, ``u += dt v``.
        """
        A, u, v, r, ng = self._A, self.u, self.v, self._r, self._neg_g
        dt = float(dt)
        for _ in range(int(n)):
            A.multAdd(u, ng, r)
            v.axpy(-dt, r)
            u.axpy(dt, v)
        self.n_steps += int(n)

    @property
    def displacement(self) -> np.ndarray:
        """(n, 2) current displacement [m] in mdemfx order."""
        return self.fem.nodal_from_dolfinx(self.u.array_r.copy())

    @property
    def velocity(self) -> np.ndarray:
        """(n, 2) current (half-step) velocity [m/s] in mdemfx order."""
        return self.fem.nodal_from_dolfinx(self.v.array_r.copy())

    def stable_dt(self, iterations: int = 200) -> float:
        """Central-difference stability limit ``2 / sqrt(λmax(M⁻¹K))`` [s], by power iteration
        on the free dofs (an estimate from below of λmax, so apply a safety factor)."""
        x = self.u.duplicate()
        y = self.u.duplicate()
        x.setRandom()
        x.setValues(self._fixed, np.zeros(self._fixed.size))
        x.assemble()
        lam = 0.0
        for _ in range(int(iterations)):
            x.normalize()
            self._A.mult(x, y)
            lam = y.dot(x)
            x, y = y, x
        x.destroy()
        y.destroy()
        return 2.0 / np.sqrt(lam) if lam > 0 else float("inf")

    @property
    def n_dofs(self) -> int:
        return int(self.u.getSize())
