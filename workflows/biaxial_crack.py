"""Closed inclined crack under biaxial compression with friction: K_II, then K_Ie, K_IIe vs β.

# Closed crack under compression (paper §3.1, Fig. 5)

The crack of ``central_crack`` (2a = 1 m; plate 40a × 40a in the full run, tips a/100; 20a × 20a
and a/20 in the quick one) under compression: a pressure σ on the top edge (bottom on rollers, a
corner pinned) and λσ on the left and right edges, λ = 0 and 0.3, face friction μ = 0 and 0.6.
The plate is taken as infinite (40a: the finite-width effect on K is about 0.15 %). The crack closes; its faces carry the normal stress and, up to
the friction limit, the shear. Tension positive: remote ``σ_yy = −σ``, ``σ_xx = −λσ``. On the crack
(MDEM.md §9) ``σ_n = σ(cos²β + λ sin²β)``, ``τ = σ(1 − λ) sinβ cosβ``, and

    K_I = 0,   |K_II| = √(πa) max(0, |τ| − μ σ_n).

MDEM: the slit representation (twin particles joined by frictional smooth joints). K from the
contact forces ahead of each tip (Eqs. 11–14) after taking off the traction the closed faces carry
(measured from the joints behind the tip; by superposition only the rest drives the tip). Then the
mixed-mode criteria (Eqs. 15–22, :mod:`mdemfx.fracture.criteria`): K_Ie, K_IIe, |K_IIe/K_Ie| and the
initiation angles, from the MDEM K and from the analytical K.

Static solution: :meth:`~mdemfx.engine.Simulation.solve_linear` (sparse direct solves with an
active set of stuck, sliding and open joints: two solves here, every joint sliding or every joint
stuck), then :meth:`~mdemfx.engine.Simulation.relax` as the check that the explicit engine finds
the state in equilibrium (one convergence check). Under proportional loading a crack with
uniform resolved stress slides (or sticks) everywhere from the first increment on, so the
one-step active-set state is the quasi-static one; the load-step path (``--path loadsteps``, the
former default: relax in 5 proportional increments with local damping) converges to it as the
increments shrink (measured, quick β = 45°, λ = 0, μ = 0.6, with the former linear K fit:
K_II/σ√(πa) 0.2324 with 5 steps, 0.2271 with 20, 0.2254 active set; exact 0.2000), and it takes about 10× (quick) to 15× (full)
the time.

Measured on this machine (2 cores, shared), errors in units of σ√(πa), max over β and tips:
full run (7 β × 4 (λ, μ), 70,000 clusters each) 4 min 12 s, K_II 0.0064 / 0.0039 / 0.0048 /
0.0038 and |K_I| 0.0035 / 0.0013 / 0.0024 / 0.0001 for (λ, μ) = (0, 0) / (0, 0.6) / (0.3, 0) /
(0.3, 0.6), crack closed wherever σ_n > 0, at most two solves a case. Quick run 31 s: K_II 0.037
(μ = 0), 0.020 (μ = 0.6), |K_I| 0.014. The load-step path took 38–109 s a quick case against
0.5–3 s, and 53 s against 4.6 s for β = 45°, λ = 0, μ = 0.6 at a/50.

Run: ``mdemfx run biaxial_crack [--quick] [--path direct|loadsteps] [--out DIR]``.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from mdemfx.discontinuities import Crack
from mdemfx.engine import Simulation
from mdemfx.fracture import criteria
from mdemfx.fracture.contact_sif import crack_tips, face_traction, sif_from_forces
from mdemfx.material import Material
from mdemfx.mesh import mesh_from_geo
from mdemfx.model import Fixed, Model, Pressure
from mdemfx.io.progress import line as log
from mdemfx.parameters import (Parameter, ParameterSet, material_parameters, module_constants,
                               parse_args)

ROOT = Path(__file__).resolve().parent.parent
GEO = ROOT / "meshes" / "crack_plate.geo"
A = 0.5
SIGMA = 1e6
ROCK = Material.isotropic(10e9, 0.25, 2500.0, name="rock")
K_IC = 1e6          # toughness for the growth flags [Pa√m]; the flags only
K_IIC = 2e6         # illustrate Eqs. 18 and 22 (the paper's Fig. 5 plots the K's)
LAMBDAS = (0.0, 0.3)    # lateral over vertical remote compression
MUS = (0.0, 0.6)        # friction coefficients of the crack faces

#: What ``mdemfx show biaxial_crack`` lists and ``--set``/``--case`` change (SI units).
PARAMETERS = ParameterSet("biaxial_crack", [
    Parameter("a", A, "m", "crack half length", lo=0.0, lo_open=True),
    Parameter("sigma", SIGMA, "Pa", "remote vertical compression (applied as a pressure)",
              lo=0.0, lo_open=True),
    *material_parameters(10e9, 0.25, plane="plane strain"),
    Parameter("lambdas", LAMBDAS, "-", "lateral/vertical compression ratios", many=True,
              lo=0.0, hi=1.0),
    Parameter("mus", MUS, "-", "friction coefficients of the crack faces", many=True, lo=0.0),
    Parameter("betas", None, "deg", "crack inclinations (auto: 15/45/75 quick, 0..90 by 15 "
              "full)", many=True, lo=0.0, hi=90.0),
    Parameter("h_tip", None, "m", "cluster size at the tips (auto: a/20 quick, a/100 full)",
              lo=0.0, lo_open=True),
    Parameter("plate", None, "-", "plate side over a (auto: 20 quick, 40 full)", lo=4.0),
    Parameter("tol", 1e-6, "-", "static tolerance (unbalanced-force ratio)", lo=0.0, hi=1e-2,
              lo_open=True),
    Parameter("path", "direct", "-", "static solution: direct solves with the joints' active "
              "set, or relax in proportional load steps (slow; for comparison)", str,
              choices=("direct", "loadsteps")),
    Parameter("K_IC", K_IC, "Pa m^0.5", "mode I toughness for the growth flags", lo=0.0,
              lo_open=True),
    Parameter("K_IIC", K_IIC, "Pa m^0.5", "mode II toughness for the growth flags", lo=0.0,
              lo_open=True),
])

summary: dict = {}


def exact(beta: float, lam: float, mu: float) -> tuple[float, float]:
    """(K_I, |K_II|) [Pa√m] of the closed crack (MDEM.md §9)."""
    b = np.radians(beta)
    sn = SIGMA * (np.cos(b) ** 2 + lam * np.sin(b) ** 2)
    tau = SIGMA * (1 - lam) * np.sin(b) * np.cos(b)
    return 0.0, float(np.sqrt(np.pi * A) * max(0.0, abs(tau) - mu * sn))


def solve(beta: float, lam: float, mu: float, h_tip: float, fit, tol: float, plate: float = 20.0,
          path: str = "direct") -> dict:
    """One case: mesh, model, static state, K at both tips.

    Args:
        beta: crack inclination [deg]; lam: λ; mu: face friction μ.
        h_tip: element size at the tips [m]; fit: K* fit range [m]; tol: unbalanced ratio.
        plate: plate side over a (the far element size is plate·a/40).
        path: ``"direct"`` (solve_linear with the joints' active set, then a relax check) or
            ``"loadsteps"`` (relax in 5 proportional increments, 1 without friction).
    """
    t0 = time.perf_counter()
    mesh = mesh_from_geo(GEO, {"W": plate * A, "H": plate * A, "a": A, "beta": beta,
                               "h": plate * A / 40, "h_tip": h_tip, "r_tip": 0.5 * A,
                               "grow": 0.1, "slit": 1})
    conds = [Fixed("bottom", "y"), Fixed("corner", "x"), Pressure("top", SIGMA)]
    if lam > 0:
        conds += [Pressure("left", lam * SIGMA), Pressure("right", lam * SIGMA)]
    crack = Crack("crack_plus", mu, "slit", other_face="crack_minus")
    model = Model(mesh, ROCK, conds, discontinuities=[crack])
    sim = Simulation(model, small_strain=True)
    direct = None
    if path == "direct":
        direct = sim.solve_linear(tol)
        stage = sim.relax(tol=tol, max_steps=600_000)   # the explicit engine's check
    elif path == "loadsteps":
        # Friction is path dependent: proportional loading in increments, as in a test.
        stage = sim.relax(tol=tol, max_steps=600_000, load_steps=5 if mu > 0 else 1)
    else:
        raise ValueError(f"path must be 'direct' or 'loadsteps', got {path!r}")
    if not stage.converged:
        raise RuntimeError(f"biaxial_crack: β = {beta}, λ = {lam}, μ = {mu}: the static stage did "
                           f"not converge (ratio {stage.ratio:.2e} after {stage.steps} steps)")
    J = sim.joints
    tips = []
    for tip in crack_tips(mesh, crack.group, ("crack_plus", "crack_minus")):
        t_face = face_traction(mesh, J, tip, fit[1])
        k = sif_from_forces(mesh, sim.fc, tip, fit, model.thickness, face_traction=t_face)
        tips.append({"K_I": k.K_I, "K_II": k.K_II, "face_traction": t_face, "r2_II": k.r2_II})
    return {"tips": tips, "n_clusters": mesh.n_cells, "steps": stage.steps, "sim": sim,
            "converged": stage.converged, "open": int(np.count_nonzero(J.state == 2)),
            "sliding_or_slipped": int(np.count_nonzero(J.slip > 0)), "n_joints": J.n,
            "direct_solves": int(direct.history["iteration"][-1]) if direct else 0,
            "direct_ratio": float(direct.ratio) if direct else float("nan"),
            "ratio": float(stage.ratio), "wall_s": time.perf_counter() - t0}


def run(out: str | Path = "results/biaxial_crack", quick: bool = False, progress: bool = True,
        path: str | None = None, params: dict | None = None) -> dict:
    """The study; ``params``: values of :data:`PARAMETERS` (``path`` given here wins)."""
    from mdemfx import io

    p = PARAMETERS.resolve(params, given={"path": path})
    constants = {"A": p["a"], "SIGMA": p["sigma"], "K_IC": p["K_IC"], "K_IIC": p["K_IIC"],
                 "LAMBDAS": p["lambdas"], "MUS": p["mus"],
                 "ROCK": Material.isotropic(p["E"], p["nu"], 2500.0, name="rock")}
    with io.provenance.recording("biaxial_crack", {"quick": quick, "out": str(out), **p}), \
            module_constants(globals(), constants):
        return _run(out, quick, progress, p)


def _run(out, quick: bool, progress: bool, p: dict) -> dict:
    from mdemfx import io

    path = p["path"]
    t0 = time.perf_counter()
    res_dir = io.ResultsDir(out)
    betas = [15.0, 45.0, 75.0] if quick else [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0]
    h_tip = A / 20 if quick else A / 100
    plate = 20.0 if quick else 40.0
    betas = betas if p["betas"] is None else list(p["betas"])
    h_tip = h_tip if p["h_tip"] is None else p["h_tip"]
    plate = plate if p["plate"] is None else p["plate"]
    fit = (0.2 * A, 0.8 * A)
    tol = p["tol"]
    k0 = SIGMA * np.sqrt(np.pi * A)
    rows = []
    for lam in LAMBDAS:
        for mu in MUS:
            for beta in betas:
                r = solve(beta, lam, mu, h_tip, fit, tol, plate, path)
                sim = r.pop("sim")
                if (lam, mu, beta) == (0.3, 0.6, 45.0):   # one case for ParaView
                    m = sim.model.mesh
                    slip = np.zeros(m.n_points)
                    np.maximum.at(slip, sim.joints.a, sim.joints.slip)
                    np.maximum.at(slip, sim.joints.b, sim.joints.slip)
                    io.write_xdmf_static(res_dir / "lambda0.3_mu0.6_beta45.xdmf", m.points,
                                         m.triangles, {"displacement": sim.displacement(),
                                                       "joint_slip": slip},
                                         {"stress": sim.cluster_stress()})
                KIx, KIIx = exact(beta, lam, mu)
                # Normal stress on the crack [Pa], compression positive (MDEM.md §9).
                sn = SIGMA * (np.cos(np.radians(beta)) ** 2 + lam * np.sin(np.radians(beta)) ** 2)
                KI = float(np.mean([t["K_I"] for t in r["tips"]]))
                KII = float(np.mean([abs(t["K_II"]) for t in r["tips"]]))
                mm = criteria.evaluate(max(KI, 0.0), KII, K_IC, K_IIC)
                mx = criteria.evaluate(KIx, KIIx, K_IC, K_IIC)
                rows.append({
                    "lambda": lam, "mu": mu, "beta": beta, "K_I": KI, "K_II": KII,
                    "K_I_exact": KIx, "K_II_exact": KIIx, "sigma_n_compressive": sn,
                    "err_KI": max(abs(t["K_I"] - KIx) for t in r["tips"]) / k0,
                    "err_KII": max(abs(abs(t["K_II"]) - KIIx) for t in r["tips"]) / k0,
                    "K_Ie": float(mm.K_Ie), "K_IIe": float(mm.K_IIe), "ratio": float(mm.ratio),
                    "theta_IC_deg": float(mm.theta_IC_deg), "theta_IIC_deg": float(mm.theta_IIC_deg),
                    "K_Ie_exact": float(mx.K_Ie), "K_IIe_exact": float(mx.K_IIe),
                    "ratio_exact": float(mx.ratio), "mode_I": bool(mm.mode_I),
                    "mode_II": bool(mm.mode_II), "open_joints": r["open"],
                    "slipped_joints": r["sliding_or_slipped"], "n_joints": r["n_joints"],
                    "n_clusters": r["n_clusters"], "steps": r["steps"],
                    "direct_solves": r["direct_solves"], "direct_ratio": r["direct_ratio"],
                    "ratio": r["ratio"], "wall_s": r["wall_s"]})
                if progress:
                    log(f"[biaxial_crack] λ {lam} μ {mu} β {beta:4.0f}: K_II/K0 {KII / k0:.4f} "
                        f"(exact {KIIx / k0:.4f}), K_I/K0 {KI / k0:+.4f}, open joints "
                        f"{r['open']}/{r['n_joints']}, {r['wall_s']:.1f} s")
    cols = {k: np.array([r[k] for r in rows], dtype=float) for k in rows[0]}
    io.write_csv(res_dir / "sif.csv", cols)
    bb = np.linspace(0, 90, 91)
    for name, key, label in (("K_II", "K_II", "K_II / σ√(πa)"), ("K_Ie", "K_Ie", "K_Ie / σ√(πa)"),
                             ("K_IIe", "K_IIe", "K_IIe / σ√(πa)"), ("ratio", "ratio", "|K_IIe/K_Ie|")):
        curves, marks = {}, {}
        for lam in LAMBDAS:
            for mu in MUS:
                ex = [exact(b, lam, mu) for b in bb]
                ev = criteria.evaluate(np.array([e[0] for e in ex]), np.array([e[1] for e in ex]),
                                       K_IC, K_IIC)
                exact_curve = {"K_II": np.array([e[1] for e in ex]) / k0,
                               "K_Ie": np.asarray(ev.K_Ie) / k0,
                               "K_IIe": np.abs(np.asarray(ev.K_IIe)) / k0,
                               "ratio": np.asarray(ev.ratio)}[key]
                sel = [r for r in rows if r["lambda"] == lam and r["mu"] == mu]
                vals = [abs(r[key]) / (1.0 if key == "ratio" else k0) for r in sel]
                curves[f"λ={lam}, μ={mu}"] = np.where(np.isfinite(exact_curve), exact_curve, np.nan)
                marks[f"MDEM λ={lam}, μ={mu}"] = ([r["beta"] for r in sel], vals)
        io.plot_history(res_dir / f"{name}_vs_beta.png", bb, curves, "β [deg]", label,
                        title=f"Closed crack, biaxial compression: {name} (lines: analytical)",
                        markers=marks)
    combos = {}
    for lam in LAMBDAS:
        for mu in MUS:
            sel = [r for r in rows if r["lambda"] == lam and r["mu"] == mu]
            combos[f"lambda={lam}, mu={mu}"] = {
                "max_err_KII": float(max(r["err_KII"] for r in sel)),
                "max_err_KI": float(max(r["err_KI"] for r in sel)),
                "wall_s": float(sum(r["wall_s"] for r in sel))}
    summary.clear()
    summary.update({
        "a": A, "sigma": SIGMA, "h_tip": h_tip, "plate": plate * A, "fit_range": fit,
        "quick": quick, "path": path, "tol": tol, "per_combination": combos,
        "convention": "tension positive; K_II magnitudes; remote sigma_yy = -sigma",
        "K_IC": K_IC, "K_IIC": K_IIC, "rows": rows,
        "max_err_KII": float(max(r["err_KII"] for r in rows)),
        "max_err_KI": float(max(r["err_KI"] for r in rows)),
        # Closed wherever the crack is compressed; at β = 90°, λ = 0 nothing presses the faces
        # (σ_n = 0) and the joints count as open at zero force.
        "all_closed": bool(all(r["open_joints"] == 0 for r in rows
                               if r["sigma_n_compressive"] > 1e-9 * SIGMA)),
        "unloaded_cases": [{"lambda": r["lambda"], "mu": r["mu"], "beta": r["beta"],
                            "open_joints": r["open_joints"]} for r in rows
                           if r["sigma_n_compressive"] <= 1e-9 * SIGMA],
        "wall_s": time.perf_counter() - t0,
    })
    io.write_view(res_dir, title="biaxial_crack", required=False)   # view.py for ParaView
    io.write_summary(res_dir / "summary.json", summary)
    return summary


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="mdemfx run biaxial_crack", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--path", choices=("direct", "loadsteps"), default=None,
                   help="static solution: direct solves with the joints' active set (default) "
                        "or relax in proportional load steps (slow; for comparison)")
    p.add_argument("--out", default="results/biaxial_crack")
    a, values = parse_args(p, argv, PARAMETERS, flags={"path": "path"})
    s = run(a.out, quick=a.quick, params=values)
    print(f"biaxial crack: max |K_II| error {s['max_err_KII']:.4f}, max |K_I| {s['max_err_KI']:.4f}"
          f" [fractions of σ√(πa)]; crack closed everywhere: {s['all_closed']}; "
          f"{s['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
