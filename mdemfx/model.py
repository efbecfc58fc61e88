"""Model: mesh + materials + boundary conditions and loads, as plain data.

Both solvers read the same :class:`Model`: the MDEM engine (:mod:`mdemfx.engine`) and the
FEniCSx side (:mod:`mdemfx.fem`). Conditions refer to gmsh physical groups by name.

Sign conventions (shared/MDEM.md §1): tension positive; a positive :class:`Pressure` pushes on
the boundary (traction ``−p n`` with ``n`` the outward normal); a :class:`PorePressure` change
``Δp`` acts on the effective stress ``σ = σ' − α Δp I``. Forces are for the full thickness ``t``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence, Union

import numpy as np

from .errors import InputError
from .material import Material, _positive
from .mesh import Mesh

__all__ = ["Model", "Fixed", "Displacement", "Velocity", "Traction", "Pressure", "BodyForce",
           "InitialStress", "PorePressure", "Constraints", "COMPONENTS"]

Value = Union[float, Sequence[float], Callable[[np.ndarray], np.ndarray]]
COMPONENTS = {"x": (0,), "y": (1,), "xy": (0, 1)}


def _components(component: str, where: str) -> tuple[int, ...]:
    if component not in COMPONENTS:
        raise InputError(f"{where}: component must be one of {sorted(COMPONENTS)}, got "
                         f"{component!r}")
    return COMPONENTS[component]


@dataclass(frozen=True)
class Displacement:
    """Prescribed displacement [m] of the nodes of a group, per component, with a linear ramp.

    ``value``: a number (each named component), a pair (x, y) for ``component="xy"``, or a
    callable ``value(points (k, 2)) -> (k,) or (k, 2)`` (e.g. a linear field for a patch test).
    ``ramp`` [s]: time to reach the full value in a dynamic stage (static stages apply it at once).
    """
    group: str
    component: str = "xy"
    value: Value = 0.0
    ramp: float = 0.0


def Fixed(group: str, component: str = "xy") -> Displacement:
    """Zero displacement of a group's nodes in the given components."""
    return Displacement(group, component, 0.0)


@dataclass(frozen=True)
class Velocity:
    """Prescribed velocity [m/s] of a group's nodes (dynamic stages), with a linear ramp [s]."""
    group: str
    component: str = "xy"
    value: Value = 0.0
    ramp: float = 0.0


@dataclass(frozen=True)
class Traction:
    """Uniform traction (tx, ty) [Pa] on a boundary curve group."""
    group: str
    value: tuple[float, float]


@dataclass(frozen=True)
class Pressure:
    """Pressure p [Pa] on a boundary curve group: traction ``−p n`` (n outward)."""
    group: str
    value: float


@dataclass(frozen=True)
class BodyForce:
    """Body force density (bx, by) [N/m³] in a surface group (None: everywhere), e.g. (0, −ρg)."""
    value: tuple[float, float]
    region: str | None = None


@dataclass(frozen=True)
class InitialStress:
    """Initial (in-situ) stress (σxx, σyy, σxy) [Pa], tension positive, in a region or everywhere.

    It is carried by the contacts from the start: ``σ = C ε + σ₀``.
    """
    value: tuple[float, float, float]
    region: str | None = None


@dataclass(frozen=True)
class PorePressure:
    """Pore-pressure change Δp [Pa] in a surface group: ``σ = σ' − α Δp I`` there."""
    region: str
    value: float


Condition = Union[Displacement, Velocity, Traction, Pressure, BodyForce, InitialStress,
                  PorePressure]


@dataclass
class Constraints:
    """Kinematic conditions resolved per node.

    Attributes:
        nodes: (k,) int32 constrained nodes.
        mode: (k, 2) int8: 0 free, 1 displacement, 2 velocity (per component).
        value: (k, 2) prescribed displacement [m] or velocity [m/s] at full ramp.
        ramp: (k, 2) ramp times [s].
    """
    nodes: np.ndarray
    mode: np.ndarray
    value: np.ndarray
    ramp: np.ndarray

    def dofs(self, mode: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """(node, component) pairs with the given mode."""
        r, c = np.nonzero(self.mode == mode)
        return self.nodes[r], c


@dataclass
class Model:
    """A 2D problem on a gmsh mesh.

    Attributes:
        mesh: the mesh (named groups are what conditions refer to).
        materials: one Material for the whole mesh, or surface-group name -> Material covering
            every triangle.
        conditions: boundary conditions and loads (classes of this module).
        thickness: out-of-plane thickness t [m].
        discontinuities: pre-existing cracks, joints and faults
            (:class:`mdemfx.discontinuities.Crack`).
    """
    mesh: Mesh
    materials: Material | dict[str, Material]
    conditions: list = field(default_factory=list)
    thickness: float = 1.0
    discontinuities: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self.thickness = _positive("thickness", self.thickness)
        kinds = (Displacement, Velocity, Traction, Pressure, BodyForce, InitialStress, PorePressure)
        for k, c in enumerate(self.conditions):
            if not isinstance(c, kinds):
                raise InputError(f"condition {k} is a {type(c).__name__}; allowed: "
                                 f"{[t.__name__ for t in kinds]}")
            self._check_condition(c)
        self._cell_material = self._assign_materials()
        from .discontinuities import Crack

        for k, d in enumerate(self.discontinuities):
            if not isinstance(d, Crack):
                raise InputError(f"discontinuity {k} is a {type(d).__name__}, not a Crack")
            self.mesh.group(d.group, dims=(1,))
            if d.other_face is not None:
                self.mesh.group(d.other_face, dims=(1,))

    # -- validation ---------------------------------------------------------------------------
    def _check_condition(self, c: Condition) -> None:
        m = self.mesh
        name = type(c).__name__
        if isinstance(c, (Displacement, Velocity)):
            _components(c.component, f"{name}({c.group!r})")
            m.group(c.group)
            if float(c.ramp) < 0:
                raise InputError(f"{name}({c.group!r}): ramp must be >= 0 s, got {c.ramp}")
        elif isinstance(c, (Traction, Pressure)):
            m.group(c.group, dims=(1,))
            val = np.atleast_1d(np.asarray(c.value, float))
            if val.size != (2 if isinstance(c, Traction) else 1) or not np.all(np.isfinite(val)):
                raise InputError(f"{name}({c.group!r}): value must be finite "
                                 f"{'(tx, ty)' if isinstance(c, Traction) else 'p'}, got {c.value}")
            self.boundary_normals(c.group)  # rejects interior curves
        elif isinstance(c, (BodyForce, InitialStress, PorePressure)):
            if c.region is not None:
                m.group(c.region, dims=(2,))
            want = {BodyForce: 2, InitialStress: 3, PorePressure: 1}[type(c)]
            val = np.atleast_1d(np.asarray(c.value, float))
            if val.size != want or not np.all(np.isfinite(val)):
                raise InputError(f"{name}: value must be {want} finite number(s), got {c.value}")

    def _assign_materials(self) -> np.ndarray:
        mats = self.materials
        nc = self.mesh.n_cells
        if isinstance(mats, Material):
            self._material_list = [mats]
            return np.zeros(nc, dtype=np.int32)
        if not isinstance(mats, dict) or not mats:
            raise InputError("materials must be a Material or a non-empty dict "
                             "{surface group name: Material}")
        out = np.full(nc, -1, dtype=np.int32)
        self._material_list = []
        for k, (region, mat) in enumerate(mats.items()):
            if not isinstance(mat, Material):
                raise InputError(f"materials[{region!r}] is a {type(mat).__name__}, not a Material")
            out[self.mesh.cells_in(region)] = k
            self._material_list.append(mat)
        if (out < 0).any():
            c = int(np.flatnonzero(out < 0)[0])
            raise InputError(f"{int((out < 0).sum())} triangles (e.g. {c}, tag "
                             f"{int(self.mesh.cell_tag[c])}) have no material; regions given: "
                             f"{list(mats)}")
        return out

    # -- per cell -----------------------------------------------------------------------------
    @property
    def material_list(self) -> list[Material]:
        return self._material_list

    @property
    def cell_material(self) -> np.ndarray:
        """(nc,) index into :attr:`material_list`."""
        return self._cell_material

    def cell_C(self) -> np.ndarray:
        """(nc, 3, 3) elasticity matrices [Pa]."""
        Cs = np.stack([m.C for m in self._material_list])
        return Cs[self._cell_material]

    def cell_density(self) -> np.ndarray:
        return np.array([m.density for m in self._material_list])[self._cell_material]

    def cell_biot(self) -> np.ndarray:
        return np.array([m.biot for m in self._material_list])[self._cell_material]

    def initial_stress(self) -> np.ndarray:
        """(nc, 3) initial stress [Pa] (sum of all :class:`InitialStress`)."""
        s = np.zeros((self.mesh.n_cells, 3))
        for c in self.of_type(InitialStress):
            s[self.mesh.cells_in(c.region)] += np.asarray(c.value, float)
        return s

    def pore_pressure(self) -> np.ndarray:
        """(nc,) pore-pressure change Δp [Pa] per cell."""
        p = np.zeros(self.mesh.n_cells)
        for c in self.of_type(PorePressure):
            p[self.mesh.cells_in(c.region)] += float(c.value)
        return p

    def of_type(self, *types: type) -> list:
        return [c for c in self.conditions if isinstance(c, types)]

    # -- boundary geometry --------------------------------------------------------------------
    def boundary_normals(self, group: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Edges of a boundary curve group with outward unit normals and lengths.

        Returns:
            edges (ne, 2) int32, normals (ne, 2), lengths (ne,) [m].

        Raises:
            InputError: an edge of the group is not on the mesh boundary.
        """
        m = self.mesh
        e = m.edges[m.group(group, dims=(1,)).name]
        tri = m.triangles
        n = m.n_points
        loc = np.array([[0, 1], [1, 2], [2, 0]])
        te = tri[:, loc]                                    # (nc, 3, 2)
        key_t = (np.minimum(te[..., 0], te[..., 1]).astype(np.int64) * n
                 + np.maximum(te[..., 0], te[..., 1])).ravel()
        key_e = np.minimum(e[:, 0], e[:, 1]).astype(np.int64) * n + np.maximum(e[:, 0], e[:, 1])
        order = np.argsort(key_t, kind="stable")
        ks = key_t[order]
        lo = np.searchsorted(ks, key_e, "left")
        hi = np.searchsorted(ks, key_e, "right")
        count = hi - lo
        if (count != 1).any():
            k = int(np.flatnonzero(count != 1)[0])
            raise InputError(f"curve group {group!r}: edge {e[k].tolist()} is "
                             f"{'not an edge of the mesh' if count[k] == 0 else 'inside the domain'}"
                             "; tractions and pressures act on boundary curves only")
        cell = order[lo] // 3
        p = m.points
        d = p[e[:, 1]] - p[e[:, 0]]
        length = np.linalg.norm(d, axis=1)
        nrm = np.stack([d[:, 1], -d[:, 0]], axis=1) / length[:, None]
        third = p[tri[cell]].mean(axis=1) - 0.5 * (p[e[:, 0]] + p[e[:, 1]])
        flip = np.einsum("ij,ij->i", nrm, third) > 0
        nrm[flip] *= -1
        return e, nrm, length

    # -- resolved loads (engine side) ---------------------------------------------------------
    def constraints(self) -> Constraints:
        """Kinematic conditions per node; a later condition overrides an earlier one."""
        m = self.mesh
        n = m.n_points
        mode = np.zeros((n, 2), np.int8)
        value = np.zeros((n, 2))
        ramp = np.zeros((n, 2))
        for c in self.of_type(Displacement, Velocity):
            nodes = m.nodes_of(c.group)
            comps = COMPONENTS[c.component]
            vals = _evaluate(c.value, m.points[nodes], len(comps), type(c).__name__, c.group)
            for j, comp in enumerate(comps):
                mode[nodes, comp] = 1 if isinstance(c, Displacement) else 2
                value[nodes, comp] = vals[:, j]
                ramp[nodes, comp] = float(c.ramp)
        nodes = np.flatnonzero(mode.any(axis=1)).astype(np.int32)
        return Constraints(nodes, mode[nodes], value[nodes], ramp[nodes])

    def nodal_forces(self, geom=None) -> np.ndarray:
        """(n, 2) consistent nodal forces [N] of tractions, pressures, body forces and pore
        pressure at full load (P1: exact for uniform loads)."""
        from . import clusters  # numpy-only helper

        m = self.mesh
        t = self.thickness
        F = np.zeros((m.n_points, 2))
        for c in self.of_type(Traction, Pressure):
            e, nrm, length = self.boundary_normals(c.group)
            if isinstance(c, Traction):
                tr = np.broadcast_to(np.asarray(c.value, float), nrm.shape)
            else:
                tr = -float(c.value) * nrm
            w = 0.5 * t * length[:, None] * tr
            np.add.at(F, e[:, 0], w)
            np.add.at(F, e[:, 1], w)
        body = self.of_type(BodyForce)
        dp = self.pore_pressure()
        if body or np.any(dp != 0):
            g = geom if geom is not None else clusters.geometry(m.points, m.triangles)
            for c in body:
                cells = m.cells_in(c.region)
                w = (t * g.area[cells] / 3.0)[:, None] * np.asarray(c.value, float)
                for j in range(3):
                    np.add.at(F, m.triangles[cells, j], w)
            cells = np.flatnonzero(dp != 0)
            if cells.size:
                # f_i = α Δp t A ∇N_i: the nodal forces of the stress −αΔp I (MDEM.md §3).
                p = m.points[m.triangles[cells]]
                A = g.area[cells]
                s = (self.cell_biot()[cells] * dp[cells] * t)[:, None]
                for j in range(3):
                    a, b = p[:, (j + 1) % 3], p[:, (j + 2) % 3]
                    grad = np.stack([a[:, 1] - b[:, 1], b[:, 0] - a[:, 0]], axis=1) / (2 * A[:, None])
                    np.add.at(F, m.triangles[cells, j], s * A[:, None] * grad)
        return F


def _evaluate(value: Value, pts: np.ndarray, ncomp: int, kind: str, group: str) -> np.ndarray:
    """A condition value at points: (k, ncomp)."""
    k = pts.shape[0]
    v = value(pts) if callable(value) else value
    v = np.asarray(v, float)
    if v.ndim == 0 or (v.ndim == 1 and v.size == ncomp and not callable(value)):
        v = np.broadcast_to(v.reshape(-1)[:ncomp] if v.ndim else v, (k, ncomp))
    elif v.ndim == 1 and v.size == k and ncomp == 1:
        v = v[:, None]
    if v.shape != (k, ncomp) or not np.all(np.isfinite(v)):
        raise InputError(f"{kind}({group!r}): value must give {ncomp} finite number(s) per node, "
                         f"got shape {np.shape(v)}")
    return np.array(v)
