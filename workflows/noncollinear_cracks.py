"""Two interacting symmetric cracks under tension: K at all four tips vs exact (θ = 0) and FEM.

# Non-collinear cracks (paper §3.2, Fig. 6)

Two cracks of length 2a (a = 0.5 m) with centres at (±1.1a, 0) relative to the centre of a
40a × 40a plate, inclined θ and −θ (a symmetric V), under a uniform traction σ on the top edge
(bottom on rollers, a corner pinned), θ = 0, 10, …, 60°. Both are slits in one mesh
(``meshes/crack_plate.geo`` with its second crack).

* θ = 0: two equal collinear cracks occupying ``b < |x| < c`` with b = 0.1a, c = 2.1a. With
  ``k' = √(1 − b²/c²)`` and ``λ² = c² E(k')/K(k')`` (complete elliptic integrals, Tada's
  handbook, from the potential ``Z = σ (z² − λ²)/√((z² − b²)(z² − c²))``):
  ``K_outer = σ√(πc) (1 − λ²/c²)/k'`` and ``K_inner = σ √(π/b) (λ² − b²)/√(c² − b²)``.
* every θ: the dolfinx interaction integral on the same mesh (domain radius below half the gap
  between the inner tips, so that it holds one tip only).

MDEM: K from the contact forces ahead of each tip (Eqs. 11–14), static state by direct solves.
The ligament between the inner tips is short (0.2a at θ = 0), so the fit there uses
[0.02a, 0.12a], and the tips are meshed at a/200 in the full run (a/50 quick). Measured at
θ = 0 with the inner fit [0.02a, 0.08a]: +7 % at a/100, +3 % at a/200; with [0.02a, 0.12a] at
a/200 +1.4 % (square fit; a quadratic fit is worse, +4–5 %): the inner-tip error is the
discretisation error of K* near the tip, which decays as h/x_c, so the fit must start many
clusters away from the tip.

Run: ``mdemfx run noncollinear_cracks [--quick] [--out DIR]``.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.special import ellipe, ellipk

from mdemfx.discontinuities import Crack
from mdemfx.engine import Simulation
from mdemfx.fracture.contact_sif import crack_tips, sif_from_forces
from mdemfx.material import Material
from mdemfx.mesh import mesh_from_geo
from mdemfx.model import Fixed, Model, Traction
from mdemfx.io.progress import line as log
from mdemfx.parameters import (Parameter, ParameterSet, material_parameters, module_constants,
                               parse_args)

ROOT = Path(__file__).resolve().parent.parent
GEO = ROOT / "meshes" / "crack_plate.geo"
A = 0.5
SIGMA = 1e6
W = 40 * A
ROCK = Material.isotropic(10e9, 0.25, 2500.0, name="rock")

#: What ``mdemfx show noncollinear_cracks`` lists and ``--set``/``--case`` change (SI units).
PARAMETERS = ParameterSet("noncollinear_cracks", [
    Parameter("a", A, "m", "half length of each crack (centres 1.1 a from the middle)", lo=0.0,
              lo_open=True),
    Parameter("sigma", SIGMA, "Pa", "remote tension", lo=0.0, lo_open=True),
    Parameter("plate", 40.0, "-", "plate side over a", lo=10.0),
    *material_parameters(10e9, 0.25, plane="plane strain"),
    Parameter("thetas", None, "deg", "crack inclinations ±θ (auto: 0/20/40 quick, 0..60 by 10 "
              "full)", many=True, lo=0.0, hi=80.0),
    Parameter("h_tip", None, "m", "cluster size at the tips (auto: a/50 quick, a/200 full)",
              lo=0.0, lo_open=True),
    Parameter("tol", 1e-8, "-", "static tolerance (unbalanced-force ratio)", lo=0.0, hi=1e-2,
              lo_open=True),
])

summary: dict = {}


def collinear_exact(a: float = A, d: float = 1.1 * A) -> tuple[float, float]:
    """(K_inner, K_outer) [Pa√m] of two equal collinear cracks, centres ±d, half length a."""
    b, c = d - a, d + a
    kp2 = 1.0 - (b / c) ** 2                      # k'², the parameter m of scipy
    lam2 = c ** 2 * ellipe(kp2) / ellipk(kp2)
    K_out = SIGMA * np.sqrt(np.pi * c) * (1.0 - lam2 / c ** 2) / np.sqrt(kp2)
    K_in = SIGMA * np.sqrt(np.pi / b) * (lam2 - b ** 2) / np.sqrt(c ** 2 - b ** 2)
    return float(K_in), float(K_out)


def build(theta: float, h_tip: float) -> tuple[Model, list]:
    params = {"W": W, "H": W, "a": A, "beta": theta, "xc": W / 2 - 1.1 * A, "yc": W / 2,
              "a2": A, "beta2": -theta, "xc2": W / 2 + 1.1 * A, "yc2": W / 2,
              "h": 1.0, "h_tip": h_tip, "r_tip": 0.15 * A, "grow": 0.1, "slit": 1}
    mesh = mesh_from_geo(GEO, params)
    cracks = [Crack("crack_plus", representation="slit", other_face="crack_minus"),
              Crack("crack2_plus", representation="slit", other_face="crack2_minus")]
    conds = [Fixed("bottom", "y"), Fixed("corner", "x"), Traction("top", (0.0, SIGMA))]
    return Model(mesh, ROCK, conds, discontinuities=cracks), cracks


def run(out: str | Path = "results/noncollinear_cracks", quick: bool = False,
        progress: bool = True, params: dict | None = None) -> dict:
    """The study; ``params``: values of :data:`PARAMETERS`."""
    from mdemfx import io

    p = PARAMETERS.resolve(params)
    constants = {"A": p["a"], "SIGMA": p["sigma"], "W": p["plate"] * p["a"],
                 "ROCK": Material.isotropic(p["E"], p["nu"], 2500.0, name="rock")}
    with io.provenance.recording("noncollinear_cracks", {"quick": quick, "out": str(out), **p}), \
            module_constants(globals(), constants):
        return _run(out, quick, progress, p)


def _run(out, quick: bool, progress: bool, p: dict) -> dict:
    from mdemfx import fem, io

    t0 = time.perf_counter()
    res_dir = io.ResultsDir(out)
    thetas = [0.0, 20.0, 40.0] if quick else [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]
    h_tip = A / 50 if quick else A / 200
    thetas = thetas if p["thetas"] is None else list(p["thetas"])
    h_tip = h_tip if p["h_tip"] is None else p["h_tip"]
    tol = p["tol"]
    k0 = SIGMA * np.sqrt(np.pi * A)
    K_in_x, K_out_x = collinear_exact(A, 1.1 * A)
    rows = []
    for theta in thetas:
        model, cracks = build(theta, h_tip)
        mesh = model.mesh
        sim = Simulation(model, small_strain=True)
        stage = sim.solve_linear(tol)   # the static MDEM equations, solved directly
        if not stage.converged:
            raise RuntimeError(f"noncollinear_cracks: θ = {theta}: unbalanced ratio "
                               f"{stage.ratio:.2e} left by the static solve")
        sol = fem.solve(Model(mesh, ROCK, model.conditions))
        if theta == 20.0:   # the paper's Fig. 6 case: MDEM and FEM fields for ParaView
            io.write_xdmf_static(res_dir / "theta20.xdmf", mesh.points, mesh.triangles,
                                 {"displacement_mdem": sim.displacement(),
                                  "displacement_fem": sol.displacement},
                                 {"stress_mdem": sim.cluster_stress(), "stress_fem": sol.stress})
        tips = []
        for crack in cracks:
            faces = (crack.group, crack.other_face)
            tips += crack_tips(mesh, crack.group, faces)
        inner_gap = min(np.linalg.norm(p.position - q.position) for p in tips for q in tips
                        if p is not q)
        for tip in tips:
            inner = abs(tip.position[0] - W / 2) < 1.1 * A
            fit = (0.02 * A, 0.12 * A) if inner else (0.2 * A, 0.8 * A)
            km = sif_from_forces(mesh, sim.fc, tip, fit, model.thickness)
            r_outer = min(0.4 * A, 0.45 * inner_gap) if inner else 0.4 * A
            kf = fem.interaction_integral(model, sol, tip.position, tip.direction, r_outer)
            row = {"theta": theta, "tip_x": tip.position[0] - W / 2, "tip_y": tip.position[1] - W / 2,
                   "inner": inner, "K_I": km.K_I, "K_II": km.K_II, "K_I_fem": kf.K_I,
                   "K_II_fem": kf.K_II, "r2_I": km.r2_I, "fit_min": fit[0], "fit_max": fit[1],
                   "r_outer_fem": r_outer, "n_clusters": mesh.n_cells, "steps": stage.steps}
            if theta == 0.0:
                row["K_I_exact"] = K_in_x if inner else K_out_x
            rows.append(row)
            if progress:
                log(f"[noncollinear] θ {theta:4.0f} {'inner' if inner else 'outer'} tip: "
                    f"MDEM K_I/K0 {km.K_I / k0:.4f} K_II/K0 {km.K_II / k0:+.4f} | FEM "
                    f"{kf.K_I / k0:.4f} {kf.K_II / k0:+.4f}"
                    + (f" | exact {row['K_I_exact'] / k0:.4f}" if theta == 0 else ""))
    def err(r, key, ref):  # noqa: E306
        return abs(r[key] - r[ref]) / k0
    rel_fem = [max(err(r, "K_I", "K_I_fem"), err(r, "K_II", "K_II_fem")) for r in rows]
    zero = [r for r in rows if r["theta"] == 0.0]
    cols = {k: np.array([r.get(k, np.nan) for r in rows], dtype=float) for k in rows[0]}
    cols["K_I_exact"] = np.array([r.get("K_I_exact", np.nan) for r in rows])
    io.write_csv(res_dir / "sif.csv", cols)
    th = np.array(thetas)
    marks = {}
    for inner in (True, False):
        sel = [r for r in rows if r["inner"] == inner and r["tip_x"] > 0]
        lab = "inner" if inner else "outer"
        marks[f"MDEM K_I {lab}"] = ([r["theta"] for r in sel], [r["K_I"] / k0 for r in sel])
        marks[f"FEM K_I {lab}"] = ([r["theta"] for r in sel], [r["K_I_fem"] / k0 for r in sel])
        marks[f"MDEM K_II {lab}"] = ([r["theta"] for r in sel], [r["K_II"] / k0 for r in sel])
        marks[f"FEM K_II {lab}"] = ([r["theta"] for r in sel], [r["K_II_fem"] / k0 for r in sel])
    for inner in (True, False):    # the exact K_I of two collinear cracks (θ = 0)
        ex = [r for r in zero if r["inner"] == inner and r["tip_x"] > 0 and "K_I_exact" in r]
        if ex:
            marks[f"exact K_I {'inner' if inner else 'outer'} (θ = 0)"] = (
                [0.0] * len(ex), [r["K_I_exact"] / k0 for r in ex])
    thf = np.linspace(th.min(), th.max(), 91)      # the reference as a smooth curve
    io.plot_history(res_dir / "sif_vs_theta.png", thf,
                    {"single crack K_I (exact)": np.cos(np.radians(thf)) ** 2},
                    "θ [deg]", "K / σ√(πa)", title="Two symmetric cracks (right crack's tips)",
                    markers=marks)
    summary.clear()
    summary.update({
        "a": A, "sigma": SIGMA, "plate": f"{W / A:g}a x {W / A:g}a", "h_tip": h_tip, "quick": quick,
        "K_inner_exact_theta0": K_in_x, "K_outer_exact_theta0": K_out_x, "rows": rows,
        "theta0_max_err_vs_exact": float(max(abs(r["K_I"] - r["K_I_exact"]) / k0 for r in zero)),
        "theta0_fem_max_err_vs_exact": float(max(abs(r["K_I_fem"] - r["K_I_exact"]) / k0
                                                 for r in zero)),
        "max_diff_vs_fem": float(max(rel_fem)),
        "note": "errors are fractions of sigma sqrt(pi a); K_II sign per tip frame (x ahead, "
                "y = z x x)",
        "wall_s": time.perf_counter() - t0,
    })
    io.write_view(res_dir, title="noncollinear_cracks", required=False)   # view.py for ParaView
    io.write_summary(res_dir / "summary.json", summary)
    return summary


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="mdemfx run noncollinear_cracks",
                                description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--out", default="results/noncollinear_cracks")
    a, values = parse_args(p, argv, PARAMETERS)
    s = run(a.out, quick=a.quick, params=values)
    print(f"noncollinear cracks: θ = 0 MDEM vs exact {s['theta0_max_err_vs_exact']:.4f}, FEM vs "
          f"exact {s['theta0_fem_max_err_vs_exact']:.4f}; MDEM vs FEM over θ "
          f"{s['max_diff_vs_fem']:.4f} [fractions of σ√(πa)]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
