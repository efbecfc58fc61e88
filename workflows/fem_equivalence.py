"""MDEM equals P1 FEM before failure: stiffness, static solution, handover and patch test.

# FEM equivalence of MDEM clusters

Before any cluster fails, an MDEM cluster with ``K̄ = t A M⁻ᵀ C M⁻¹`` (Eq. 6) *is* a P1 triangle:
``Gᵀ K̄ G = t A Bᵀ C B`` (shared/MDEM.md §2). This workflow measures that on a non-trivial
problem, the same ``.msh`` file for both codes:

* geometry ``meshes/notched_plate.geo``: a 2 m × 1 m plate with an edge notch (0.5 m), a hole
  (r = 0.18 m) and an orthotropic inclusion; graded unstructured mesh (≥ 20,000 clusters in the
  full run);
* mixed conditions, every kind at once: bottom on rollers (u_y = 0), the corner pinned in x, the
  right edge pulled (u_x = 0.1 mm), a shear + normal traction on the top, a pressure in the hole,
  gravity, a pore-pressure rise in the inclusion and an initial stress everywhere; plane strain.

It reports:

1. the MDEM global stiffness ``Σ Gᵀ K̄ G`` against dolfinx's assembled P1 matrix (relative
   Frobenius difference);
2. MDEM explicit relaxation (small-strain option: reference contact directions) against the
   dolfinx direct solve: nodal displacement and cluster stress (relative L2);
3. the same with the co-rotational update (geometrically nonlinear, differs at the order of the
   strain, here ~1e-4);
4. the handover (MDEM.md §4): particles at the FEM displacement, contacts at
   ``f_n = t A M⁻ᵀ σ_FEM``: unbalanced-force ratio, and the drift over 1,000 further steps;
5. a patch test: a uniform strain imposed on the whole boundary of the same graded mesh (a
   single orthotropic material): both codes reproduce the linear field and the uniform stress.

Run: ``mdemfx run fem_equivalence [--quick] [--out DIR]``. Results: ``summary.json``, CSV
histories, PNG figures and XDMF files in the results folder: ``mdem.xdmf`` (the small-strain MDEM
equilibrium), ``mdem_relax.xdmf`` (the co-rotational relaxation as a time series, pseudo-time =
step) and ``fem.xdmf`` (the dolfinx fields on the same mesh).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from mdemfx.engine import Damping, Simulation
from mdemfx.material import Material
from mdemfx.mesh import mesh_from_geo
from mdemfx.model import (BodyForce, Displacement, Fixed, InitialStress, Model, PorePressure,
                          Pressure, Traction)
from mdemfx.io.progress import line as log
from mdemfx.parameters import Parameter, ParameterSet, parse_args

ROOT = Path(__file__).resolve().parent.parent
GEO = ROOT / "meshes" / "notched_plate.geo"

# %% [markdown]
# ## Sizes
# The full run meets the ≥ 20,000-cluster requirement; the quick one is for the tests.
SIZES = {"full": {"h": 0.03, "h_tip": 0.003}, "quick": {"h": 0.08, "h_tip": 0.01}}

#: What ``mdemfx show fem_equivalence`` lists and ``--set``/``--case`` change.
PARAMETERS = ParameterSet("fem_equivalence", [
    Parameter("plane", "strain", "-", "plane strain or plane stress", str,
              choices=("strain", "stress")),
    Parameter("tol", 1e-10, "-", "relaxation tolerance (unbalanced-force ratio)",
              lo=0.0, hi=1e-2, lo_open=True),
    Parameter("h", None, "m", "cluster size away from the notch (auto: 0.08 quick, 0.03 full)",
              lo=0.005, hi=0.5),
    Parameter("h_tip", None, "m", "cluster size at the notch tip (auto: 0.01 quick, 0.003 "
              "full)", lo=5e-4, hi=0.1),
])

#: Filled by :func:`run`: the key figures (also written to summary.json).
summary: dict = {}


# %% [markdown]
# ## The model
def build_model(mesh, plane: str = "strain") -> Model:
    """The notched plate with every kind of condition (tension positive, SI units)."""
    rock = Material.isotropic(10e9, 0.25, 2500.0, plane=plane, name="rock")
    if plane == "strain":
        # Orthotropic in plane strain: take the plane-stress C of the lamina and stiffen it
        # isotropically; any SPD C is allowed (Eq. 6 needs nothing else).
        inc_C = Material.orthotropic(20e9, 8e9, 0.2, 4e9, 30.0).C * 1.1
        inclusion = Material(inc_C, density=2600.0, biot=0.8, name="inclusion")
    else:
        inclusion = Material.orthotropic(20e9, 8e9, 0.2, 4e9, 30.0, density=2600.0, biot=0.8,
                                         name="inclusion")
    conditions = [
        Fixed("bottom", "y"),
        Fixed("corner", "x"),
        Displacement("right", "x", 1e-4),
        Traction("top", (1e6, -2e6)),
        Pressure("hole", 3e6),
        BodyForce((0.0, -2500.0 * 9.81)),
        PorePressure("inclusion", 5e6),
        InitialStress((-1e6, -2e6, 0.3e6)),
    ]
    return Model(mesh, {"rock": rock, "inclusion": inclusion}, conditions, thickness=1.0)


def patch_model(mesh, eps: np.ndarray) -> tuple[Model, np.ndarray]:
    """Uniform strain ``eps`` (xx, yy, γxy) imposed on every boundary node, one material."""
    grad = np.array([[eps[0], eps[2] / 2], [eps[2] / 2, eps[1]]])
    mat = Material.orthotropic(20e9, 8e9, 0.2, 4e9, 30.0, name="patch")
    field = lambda p: p @ grad.T  # noqa: E731
    curves = [g.name for g in mesh.groups.values() if g.dim == 1]
    model = Model(mesh, mat, [Displacement(c, "xy", field) for c in curves])
    return model, field(mesh.points)


def rel(a: np.ndarray, b: np.ndarray) -> float:
    """Relative L2 difference ‖a − b‖ / ‖b‖."""
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def _log(msg: str) -> None:
    log(f"[fem_equivalence] {msg}")


# %% [markdown]
# ## The study
def run(out: str | Path = "results/fem_equivalence", quick: bool = False,
        plane: str | None = None, tol: float | None = None, progress: bool = True,
        params: dict | None = None) -> dict:
    """Run the study; returns the summary (also set as module-level ``summary``).

    ``params``: values of :data:`PARAMETERS` (``plane``, ``tol`` given here win)."""
    from mdemfx import io

    p = PARAMETERS.resolve(params, given={"plane": plane, "tol": tol})
    with io.provenance.recording("fem_equivalence", {"quick": quick, "out": str(out), **p}):
        return _run(out, quick, p, progress)


def _run(out, quick: bool, p: dict, progress: bool) -> dict:
    from mdemfx import fem, io

    plane, tol = p["plane"], p["tol"]
    t_start = time.perf_counter()
    res_dir = io.ResultsDir(out)
    size = dict(SIZES["quick" if quick else "full"])
    size.update({k: p[k] for k in ("h", "h_tip") if p[k] is not None})
    mesh = mesh_from_geo(GEO, size)
    model = build_model(mesh, plane)
    _log(f"{mesh.n_cells} clusters, {mesh.n_points} particles ({plane}-{'quick' if quick else 'full'})")

    # 1. Stiffness matrices.
    sim = Simulation(model, small_strain=True)
    K_mdem = sim.stiffness()
    K_fem = fem.assemble_stiffness(model)
    stiff = float(np.sqrt(((K_mdem - K_fem).multiply(K_mdem - K_fem)).sum())
                  / np.sqrt(K_fem.multiply(K_fem).sum()))
    _log(f"stiffness relative Frobenius difference {stiff:.3e}")

    # 2. FEM solve and MDEM small-strain relaxation.
    t = time.perf_counter()
    sol = fem.solve(model)
    t_fem = time.perf_counter() - t
    u_fem, s_fem = sol.displacement, sol.stress
    small = sim.relax(tol=tol, progress=progress, name="relax-small-strain")
    u_small, s_small = sim.displacement(), sim.cluster_stress()
    d_small, ds_small = rel(u_small, u_fem), rel(s_small, s_fem)
    _log(f"small strain: {small.steps} steps, displacement {d_small:.3e}, stress {ds_small:.3e}")

    # 3. Co-rotational relaxation, written as an XDMF time series (pseudo-time = step).
    sim_co = Simulation(model)
    state = np.zeros(mesh.n_cells, dtype=np.int32)   # 0 = elastic for every cluster

    def frame(s: Simulation, xs) -> None:
        xs.write(float(s.step), {
            "displacement": s.displacement(), "velocity": s.vel,
            "internal_force": s.internal_forces(), "reaction": s.reactions()},
            {"stress": s.cluster_stress(), "strain": s.cluster_strain(), "state": state,
             "material": model.cell_material})

    with io.XdmfSeries(res_dir / "mdem_relax.xdmf", mesh.points, mesh.triangles) as xs:
        frame(sim_co, xs)
        corot = sim_co.relax(tol=tol, progress=progress, name="relax-corotational",
                             record_every=1000,
                             on_record=lambda s: frame(s, xs))
    d_co, ds_co = rel(sim_co.displacement(), u_fem), rel(sim_co.cluster_stress(), s_fem)
    strain_scale = float(np.abs(sol.strain).max())
    _log(f"co-rotational: {corot.steps} steps, displacement {d_co:.3e}, stress {ds_co:.3e} "
         f"(max strain {strain_scale:.2e})")

    # 4. Handover: start from the FEM field, then 1,000 undamped explicit steps.
    hand = Simulation(model, small_strain=True)
    hand.set_state(u_fem, s_fem)
    ratio0 = hand.unbalanced_ratio()
    handover_run = hand.run(steps=1000, record_every=50, name="after-handover")
    drift = float(np.abs(hand.displacement() - u_fem).max() / np.abs(u_fem).max())
    hand_co = Simulation(model)
    hand_co.set_state(u_fem, s_fem)
    ratio0_co = hand_co.unbalanced_ratio()
    _log(f"handover ratio {ratio0:.3e} (co-rotational {ratio0_co:.3e}), drift {drift:.3e}")

    # 5. Patch test on the same mesh.
    eps = np.array([2e-4, -1e-4, 3e-4])
    pmodel, u_exact = patch_model(mesh, eps)
    psim = Simulation(pmodel, small_strain=True)
    prelax = psim.relax(tol=min(tol, 1e-11), progress=progress, name="patch")
    psol = fem.solve(pmodel)
    s_exact = pmodel.material_list[0].C @ eps
    patch = {
        "mdem_displacement_max_rel_err": float(np.abs(psim.displacement() - u_exact).max()
                                               / np.abs(u_exact).max()),
        "fem_displacement_max_rel_err": float(np.abs(psol.displacement - u_exact).max()
                                              / np.abs(u_exact).max()),
        "mdem_stress_max_rel_err": float(np.abs(psim.cluster_stress() - s_exact).max()
                                         / np.abs(s_exact).max()),
        "fem_stress_max_rel_err": float(np.abs(psol.stress - s_exact).max() / np.abs(s_exact).max()),
        "mdem_steps": prelax.steps,
    }
    _log(f"patch test: {patch}")

    # Outputs.
    for stage in (small, corot, handover_run, prelax):
        io.write_csv(res_dir / f"history_{stage.name}.csv", stage.history)
    io.plot_history(res_dir / "convergence.png", small.history["step"],
                    {"small strain": small.history["unbalanced_ratio"]},
                    "step", "unbalanced-force ratio", logy=True,
                    title="Static relaxation (adaptive dynamic relaxation)")
    io.plot_history(res_dir / "convergence_corotational.png", corot.history["step"],
                    {"co-rotational": corot.history["unbalanced_ratio"]},
                    "step", "unbalanced-force ratio", logy=True)
    io.plot_history(res_dir / "handover_drift.png", handover_run.history["time"],
                    {"kinetic energy": handover_run.history["kinetic_energy"] + 1e-300},
                    "time [s]", "kinetic energy [J]", logy=True,
                    title="1,000 undamped steps after the handover")
    du = np.linalg.norm(u_small - u_fem, axis=1)
    io.plot_mesh_field(res_dir / "displacement_difference.png", mesh.points, mesh.triangles, du,
                       title="|u_MDEM − u_FEM| [m]", label="m", cmap="magma")
    io.plot_mesh_field(res_dir / "stress_yy_mdem.png", mesh.points, mesh.triangles,
                       s_small[:, 1] / 1e6, title="MDEM σ'_yy [MPa] (tension +)",
                       label="MPa", cmap="coolwarm")
    try:
        io.render_pyvista(res_dir / "stress_yy_pyvista.png", mesh.points, mesh.triangles,
                          s_small[:, 1] / 1e6, "sigma_yy [MPa]", displacement=u_small,
                          scale=200.0, title="MDEM sigma'_yy, displacement x200")
    except RuntimeError as exc:  # no OpenGL here: the matplotlib picture stands
        _log(f"pyvista picture skipped: {exc}")
    io.write_xdmf_static(res_dir / "mdem.xdmf", mesh.points, mesh.triangles,
                         {"displacement": u_small, "velocity": sim.vel,
                          "internal_force": sim.internal_forces(), "reaction": sim.reactions()},
                         {"stress": s_small, "strain": sim.cluster_strain(), "state": state,
                          "material": model.cell_material})
    io.write_xdmf_static(res_dir / "fem.xdmf", mesh.points, mesh.triangles,
                         {"displacement": u_fem, "reaction": sol.reaction},
                         {"stress": s_fem, "strain": sol.strain, "total_stress": sol.total_stress})

    summary.clear()
    summary.update({
        "geometry": GEO.name, "mesh_parameters": size, "plane": plane, "quick": quick,
        "n_clusters": mesh.n_cells, "n_particles": mesh.n_points,
        "stiffness_rel_diff": stiff,
        "relax_tolerance": tol,
        "displacement_rel_diff": d_small, "stress_rel_diff": ds_small,
        "relax_steps": small.steps, "relax_wall_s": small.wall_s,
        "corotational_displacement_rel_diff": d_co, "corotational_stress_rel_diff": ds_co,
        "corotational_relax_steps": corot.steps, "max_strain": strain_scale,
        "handover_unbalanced_ratio": ratio0,
        "handover_unbalanced_ratio_corotational": ratio0_co,
        "handover_drift_1000_steps": drift,
        "handover_kinetic_energy_end": float(handover_run.history["kinetic_energy"][-1]),
        "patch_test": patch,
        "fem_solver": sol.solver, "fem_residual": sol.residual, "fem_solve_s": t_fem,
        "dt": sim.dt, "dt_critical": sim.dt_crit,
        "note": ("small-strain option (reference contact directions) for the exact "
                 "comparison; co-rotational figures are the geometric nonlinearity"),
        "wall_s": time.perf_counter() - t_start,
    })
    # view.py for ParaView; the relaxation series' clock is the step
    io.write_view(res_dir, title="fem_equivalence", required=False,
                  clocks={"mdem_relax.xdmf": ("step", 1.0, "")})
    io.write_summary(res_dir / "summary.json", summary)
    _log(f"done in {summary['wall_s']:.1f} s -> {res_dir}")
    return summary


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="mdemfx run fem_equivalence",
                                description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small mesh (tests)")
    p.add_argument("--out", default="results/fem_equivalence")
    p.add_argument("--plane", choices=("strain", "stress"), default=None,
                   help="the parameter plane (default strain)")
    p.add_argument("--tol", type=float, default=None, help="the parameter tol (1e-10)")
    a, values = parse_args(p, argv, PARAMETERS, flags={"plane": "plane", "tol": "tol"})
    s = run(a.out, quick=a.quick, params=values)
    ok = (s["stiffness_rel_diff"] <= 1e-10 and s["displacement_rel_diff"] <= 1e-6
          and s["stress_rel_diff"] <= 1e-5 and s["handover_unbalanced_ratio"] <= 1e-9
          and s["handover_drift_1000_steps"] <= 1e-9)
    print(f"n_clusters {s['n_clusters']}  stiffness {s['stiffness_rel_diff']:.2e}  "
          f"displacement {s['displacement_rel_diff']:.2e}  stress {s['stress_rel_diff']:.2e}  "
          f"handover {s['handover_unbalanced_ratio']:.2e}  drift {s['handover_drift_1000_steps']:.2e}"
          f"  -> {'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
