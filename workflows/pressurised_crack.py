"""Sneddon's pressurised crack: fluid pressure on the faces through the joints, aperture and K_I.

# Pressurised crack (Sneddon 1946; MDEM.md §12)

A straight crack of length ``2a = 1 m`` at the centre of a square plate of side ``100 a``, taken
as infinite; the bottom edge is on rollers (u_y = 0) and its left corner is pinned in x, and
nothing else loads the plate: a fluid at uniform pressure ``p`` fills the crack. The pressure
enters through the new fluid path (:mod:`mdemfx.fluid`), not as a traction condition: each
failed contact (joint) across the crack carries its effective normal force from the
smooth-joint law, and the total force it transmits is ``f_n = f_n' − p L t`` (tension
positive; ``L`` the stretch of face the joint stands for), so the fluid pushes the faces apart
(an open crack: ``f_n' = 0``). Plane strain, ``E' = E/(1 − ν²)``; the closed forms are

    w(x) = 4 (1 − ν²) p √(a² − x²) / E,    K_I = p √(πa),    V = 2π p a² / E'.

Per mesh (``meshes/crack_plate.geo``, slit: the mesh split along the crack, twin particles
joined by smooth joints). The meshes are graded at the tips: size ``h_tip`` within
``r_tip = 2 h_tip`` of a tip, then growing by ``grow`` (0.05) per metre of distance. The
aperture next to a tip goes as √r, which P1 triangles of one size cannot follow: with the
uniform tip patch of ``central_crack`` (``h_tip`` within a/2) the largest aperture error, at
the node next to a tip, falls only as √h_tip (4.7 % at a/20), while a mesh graded as h ∝ r
keeps the relative error of every node's aperture about the same and small. The workflow
also runs a few uniform-patch meshes to show this (``uniform`` in the summary).

* the static state by :meth:`Simulation.solve_linear` (the joints' active set; the fluid's
  push is part of the right-hand side);
* the aperture of each face node ``w = max(u_n, 0) + w_res`` (``w_res = 0`` here), its largest
  error against Sneddon over the crack, as a fraction of the largest aperture ``4p a/E'``
  (key ``aperture_max_rel_err``);
* K_I at both tips from the contact forces ahead of them (:func:`sif_from_forces`, the default
  fit ``0.4a – 1.0a`` through ``K*|K*|``; the faces' total traction, −p, read from the joints
  and its uniform field taken off, which makes ``K*`` that of Griffith's crack), its error as
  a fraction of ``p√(πa)`` (key ``KI_rel_err``, the larger of the two tips);
* the crack's volume ``Σ w L`` against ``2π p a²/E'``.

A mesh study shows how both errors fall with ``h_tip``; the headline keys are those of the
mesh ``h_tip`` (a/800 full, a/200 quick with ``grow`` 0.15). The explicit engine is checked on a
coarse mesh (the uniform patch at a/5): a
:meth:`Simulation.relax` with the fluid from rest gives the apertures of the direct solve
(key ``relax_vs_direct_aperture``). The band representation (the paper's failed-cluster band)
is run on the headline mesh too, for comparison.

Run: ``mdemfx run pressurised_crack [--quick] [--out DIR] [--set h_tip=0.00625]``.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from mdemfx import fluid as fl
from mdemfx.discontinuities import Crack
from mdemfx.engine import Simulation
from mdemfx.fracture.contact_sif import crack_tips, sif_from_forces
from mdemfx.io.progress import line as log
from mdemfx.material import Material
from mdemfx.mesh import mesh_from_geo
from mdemfx.model import Fixed, Model
from mdemfx.parameters import (Parameter, ParameterSet, material_parameters, module_constants,
                               parse_args)

ROOT = Path(__file__).resolve().parent.parent
GEO = ROOT / "meshes" / "crack_plate.geo"
A = 0.5            # half length [m]
P = 1e6            # fluid pressure [Pa]
PLATE = 100 * A    # plate side [m]
E_ROCK = 10e9      # Young's modulus [Pa]
NU_ROCK = 0.25     # Poisson's ratio (plane strain)
ROCK = Material.isotropic(E_ROCK, NU_ROCK, 2500.0, name="rock")

#: What ``mdemfx show pressurised_crack`` lists and ``--set``/``--case`` change (SI units).
PARAMETERS = ParameterSet("pressurised_crack", [
    Parameter("a", A, "m", "crack half length", lo=0.0, lo_open=True),
    Parameter("p", P, "Pa", "fluid pressure in the crack", lo=0.0, lo_open=True),
    Parameter("plate", 100.0, "-", "plate side over a (taken as infinite)", lo=10.0),
    *material_parameters(10e9, 0.25, plane="plane strain"),
    Parameter("h_tip", None, "m", "cluster size at the tips of the headline mesh (auto: "
              "a/200 quick, a/800 full)", lo=0.0, lo_open=True),
    Parameter("grow", None, "-", "growth of the cluster size per metre beyond r_tip = 2 h_tip "
              "(auto: 0.15 quick, 0.05 full)", lo=0.0, lo_open=True),
    Parameter("study", None, "m", "tip sizes of the graded mesh study (auto: a/50, a/100, "
              "a/200 quick; a/50 ... a/1600 full)", many=True, lo=0.0, lo_open=True),
    Parameter("uniform", None, "m", "tip sizes of the uniform-patch meshes (h_tip within a/2, "
              "as central_crack; auto: a/10, a/20 quick; a/10 ... a/80 full)", many=True,
              lo=0.0, lo_open=True),
    Parameter("h_relax", None, "m", "tip size of the explicit (relax) check on a uniform "
              "patch (auto: a/5)", lo=0.0, lo_open=True),
    Parameter("band", True, "-", "also run the band representation on the headline mesh",
              type=bool),
    Parameter("tol", 1e-8, "-", "static tolerance (unbalanced-force ratio)", lo=0.0, hi=1e-2,
              lo_open=True),
    Parameter("relax_tol", 1e-7, "-", "tolerance of the explicit relax check", lo=0.0,
              hi=1e-2, lo_open=True),
])

#: Filled by :func:`run`.
summary: dict = {}


def e_prime() -> float:
    """Plane-strain modulus E' = E/(1 − ν²) [Pa]."""
    return E_ROCK / (1.0 - NU_ROCK ** 2)


def mesh_params(h_tip: float, slit: bool, grow: float | None = None) -> dict:
    """Graded at the tips (``grow``: size h_tip within 2 h_tip, then + grow per metre), or,
    with ``grow=None``, the uniform tip patch of central_crack (h_tip within a/2, then 0.1)."""
    if grow is None:
        r_tip, grow = 0.5 * A, 0.1
    else:
        r_tip = 2.0 * h_tip
    return {"W": PLATE, "H": PLATE, "a": A, "beta": 0.0, "h": 2.5, "h_tip": h_tip,
            "r_tip": r_tip, "grow": grow, "slit": 1 if slit else 0}


def build(h_tip: float, representation: str = "slit", grow: float | None = None):
    """(model, crack, faces) of the pressurised plate: no loads, only the supports."""
    mesh = mesh_from_geo(GEO, mesh_params(h_tip, representation == "slit", grow))
    if representation == "slit":
        crack = Crack("crack_plus", representation="slit", other_face="crack_minus")
        faces = ("crack_plus", "crack_minus")
    else:
        crack = Crack("crack")
        faces = ("crack",)
    model = Model(mesh, ROCK, [Fixed("bottom", "y"), Fixed("corner", "x")],
                  discontinuities=[crack])
    return model, crack, faces


def pressurise(h_tip: float, representation: str, tol: float, static: str = "direct",
               grow: float | None = None) -> dict:
    """Solve the pressurised plate; aperture and K_I against Sneddon (``grow``: see
    :func:`mesh_params`)."""
    model, crack, faces = build(h_tip, representation, grow)
    sim = Simulation(model, small_strain=True)
    fluid = fl.crack_fluid(sim, pressure=P)
    fl.attach(sim, fluid)
    if static == "direct":
        stage = sim.solve_linear(tol)
    else:
        stage = sim.relax(tol, max_steps=2_000_000, check_every=200)
    if not stage.converged:
        raise RuntimeError(f"pressurised_crack: h_tip = {h_tip:g}, {representation}, {static}: "
                           f"the static stage left an unbalanced ratio {stage.ratio:.2e}")
    x = fluid.position[:, 0] - 0.5 * PLATE
    w = fluid.aperture(sim)
    w_ex = fl.sneddon_aperture(x, A, P, E_ROCK, NU_ROCK)
    w_max = 4.0 * P * A / e_prime()
    K0 = fl.sneddon_K_I(A, P)
    tips = []
    for tip in crack_tips(model.mesh, crack.group, faces):
        k = sif_from_forces(model.mesh, sim, tip)
        tips.append({"position": tip.position.tolist(), "K_I": k.K_I, "K_II": k.K_II,
                     "err": (k.K_I - K0) / K0, "face_traction": k.face_traction.tolist(),
                     "x_c": k.x_c, "KI_star": k.KI_star, "n_fit": k.n_fit})
    vol = fluid.volume(sim)
    vol_ex = 2.0 * np.pi * P * A ** 2 / e_prime()
    order = np.argsort(x)
    return {"h_tip": h_tip, "grow": grow, "representation": representation, "static": static,
            "n_clusters": model.mesh.n_cells, "n_nodes": fluid.n, "steps": stage.steps,
            "wall_s": stage.wall_s, "x": x[order], "w": w[order], "w_exact": w_ex[order],
            "aperture_max_rel_err": float(np.max(np.abs(w - w_ex)) / w_max),
            "aperture_centre_rel_err": float((np.interp(0.0, x[order], w[order]) - w_max)
                                             / w_max),
            "KI_rel_err": float(max(abs(t["err"]) for t in tips)), "tips": tips,
            "volume": vol, "volume_exact": vol_ex, "volume_rel_err": (vol - vol_ex) / vol_ex,
            "open_joints": int(np.count_nonzero(sim.joints.state == 2)),
            "n_joints": sim.joints.n, "sim": sim, "model": model}


def run(out: str | Path = "results/pressurised_crack", quick: bool = False,
        progress: bool = True, params: dict | None = None) -> dict:
    """The study; ``params``: values of :data:`PARAMETERS`."""
    from mdemfx import io

    p = PARAMETERS.resolve(params)
    constants = {"A": p["a"], "P": p["p"], "PLATE": p["plate"] * p["a"], "E_ROCK": p["E"],
                 "NU_ROCK": p["nu"],
                 "ROCK": Material.isotropic(p["E"], p["nu"], 2500.0, name="rock")}
    with io.provenance.recording("pressurised_crack", {"quick": quick, "out": str(out), **p}), \
            module_constants(globals(), constants):
        return _run(out, quick, progress, p)


def _brief(r: dict) -> dict:
    return {k: r[k] for k in ("h_tip", "grow", "representation", "static", "n_clusters",
                              "n_nodes",
                              "aperture_max_rel_err", "aperture_centre_rel_err", "KI_rel_err",
                              "volume_rel_err", "open_joints", "n_joints", "steps", "wall_s")}


def _run(out, quick: bool, progress: bool, p: dict) -> dict:
    from mdemfx import io

    t0 = time.perf_counter()
    res_dir = io.ResultsDir(out)
    h_tip = p["h_tip"] or (A / 200 if quick else A / 800)
    grow = p["grow"] or (0.15 if quick else 0.05)
    sizes = list(p["study"] or ([A / 50, A / 100, A / 200] if quick
                                else [A / 50, A / 100, A / 200, A / 400, A / 800, A / 1600]))
    uniform_sizes = list(p["uniform"] or ([A / 10, A / 20] if quick
                                          else [A / 10, A / 20, A / 40, A / 80]))
    h_relax = p["h_relax"] or A / 5
    tol = p["tol"]

    def say(r: dict) -> None:
        if progress:
            mesh = "uniform patch" if r["grow"] is None else f"graded {r['grow']:g}"
            log(f"[pressurised_crack] {r['representation']} h_tip = a/{A / r['h_tip']:.0f} "
                f"{mesh} ({r['static']}): {r['n_clusters']} clusters, aperture error "
                f"{r['aperture_max_rel_err']:.4f} (centre {r['aperture_centre_rel_err']:+.4f}),"
                f" K_I error {r['KI_rel_err']:.4f}, volume {r['volume_rel_err']:+.4f}, "
                f"{r['wall_s']:.1f} s")

    study = []
    head = None
    for h in sorted(set(sizes) | {h_tip}, reverse=True):
        r = pressurise(h, "slit", tol, grow=grow)
        say(r)
        if h in sizes:
            study.append(_brief(r))
        if h == h_tip:
            head = r
        else:
            r.clear()                     # keep only the headline mesh's simulation
    uniform = []
    for h in sorted(uniform_sizes, reverse=True):
        r = pressurise(h, "slit", tol)
        say(r)
        uniform.append(_brief(r))
    band = None
    if p["band"]:
        band = pressurise(h_tip, "band", tol, grow=grow)
        say(band)
    # The explicit engine with the fluid: relax from rest on a coarse mesh, against the direct
    # solve of the same mesh.
    direct = pressurise(h_relax, "slit", tol)
    explicit = pressurise(h_relax, "slit", p["relax_tol"], static="relax")
    say(explicit)
    w_scale = float(np.max(direct["w"]))
    relax_diff = float(np.max(np.abs(explicit["w"] - direct["w"])) / w_scale)
    relax_dK = float(max(abs(a["K_I"] - b["K_I"]) for a, b in zip(explicit["tips"],
                                                                   direct["tips"]))
                     / fl.sneddon_K_I(A, P))
    if progress:
        log(f"[pressurised_crack] relax vs solve_linear (a/{A / h_relax:.0f}): aperture "
            f"{relax_diff:.2e} of the largest, K_I {relax_dK:.2e} of p√(πa), "
            f"{explicit['steps']} steps")

    # Outputs.
    w_max = 4.0 * P * A / e_prime()
    xs = np.linspace(-A, A, 401)
    markers = {f"MDEM slit a/{A / head['h_tip']:.0f}": (head["x"] / A, head["w"] / w_max)}
    if band is not None:
        markers[f"MDEM band a/{A / h_tip:.0f}"] = (band["x"] / A, band["w"] / w_max)
    io.plot_history(res_dir / "aperture.png", xs / A,
                    {"Sneddon": fl.sneddon_aperture(xs, A, P, E_ROCK, NU_ROCK) / w_max},
                    "x / a", "w / (4 p a / E')",
                    title="Pressurised crack: aperture (plane strain)", markers=markers)
    io.write_csv(res_dir / "aperture.csv", {"x": head["x"], "w": head["w"],
                                            "w_sneddon": head["w_exact"],
                                            "err_rel_max": (head["w"] - head["w_exact"]) / w_max})
    rows = study + uniform
    io.write_csv(res_dir / "mesh_study.csv",
                 {**{k: [s[k] for s in rows] for k in rows[0]
                     if k not in ("representation", "static", "grow")},
                  "grow": [np.nan if s["grow"] is None else s["grow"] for s in rows],
                  "mesh": ["graded" if s["grow"] is not None else "uniform patch"
                           for s in rows]})
    io.plot_history(res_dir / "mesh_study.png", [s["h_tip"] / A for s in study],
                    {"aperture |error| / w_max (graded)": [s["aperture_max_rel_err"]
                                                           for s in study],
                     "K_I |error| / p√(πa) (graded)": [s["KI_rel_err"] for s in study]},
                    "h_tip / a", "largest error", logy=True,
                    title="Pressurised crack: mesh study (slit)",
                    markers={"aperture, uniform tip patch":
                             ([s["h_tip"] / A for s in uniform],
                              [s["aperture_max_rel_err"] for s in uniform]),
                             "K_I, uniform tip patch":
                             ([s["h_tip"] / A for s in uniform],
                              [s["KI_rel_err"] for s in uniform])})
    K0 = fl.sneddon_K_I(A, P)
    t = head["tips"][-1]
    io.plot_history(res_dir / "kstar.png", t["x_c"] / A, {"K*_I": t["KI_star"] / K0},
                    "x_c / a", "K* / p√(πa)",
                    title="K*(x_c) ahead of a tip, fluid pressure (fit range shaded)",
                    span=(0.4, 1.0), references={"p√(πa)": np.ones(len(t["x_c"]))})
    sim, model = head["sim"], head["model"]
    fluid = sim.fluid
    # Aperture and pressure on the face nodes of both faces (zero elsewhere), for ParaView.
    w_nodes = np.zeros(model.mesh.n_points)
    p_nodes = np.zeros(model.mesh.n_points)
    w_f = fluid.aperture(sim)
    for end in (sim.joints.a, sim.joints.b):
        w_nodes[end[fluid.joint]] = w_f[fluid.node]
        p_nodes[end[fluid.joint]] = fluid.p[fluid.node]
    io.write_xdmf_static(res_dir / "pressurised_slit.xdmf", model.mesh.points,
                         model.mesh.triangles,
                         {"displacement": sim.displacement(),
                          "internal_force": sim.internal_forces(),
                          "crack_aperture": w_nodes, "fluid_pressure": p_nodes},
                         {"stress": sim.cluster_stress()})

    summary.clear()
    summary.update({
        "a": A, "p": P, "E": E_ROCK, "nu": NU_ROCK, "plane": "plane strain",
        "E_prime": e_prime(), "w_max_exact": w_max, "K_I_exact": K0,
        "plate": f"{PLATE / A:g}a x {PLATE / A:g}a, taken as infinite",
        "pressure_path": "fluid (mdemfx.fluid: joints' total force = effective - p L t)",
        "h_tip": h_tip, "grow": grow, "r_tip": 2.0 * h_tip, "quick": quick, "tol": tol,
        "aperture_max_rel_err": head["aperture_max_rel_err"],
        "aperture_centre_rel_err": head["aperture_centre_rel_err"],
        "KI_rel_err": head["KI_rel_err"],
        "KI": [tp["K_I"] for tp in head["tips"]],
        "KII": [tp["K_II"] for tp in head["tips"]],
        "face_traction": [tp["face_traction"] for tp in head["tips"]],
        "volume_rel_err": head["volume_rel_err"],
        "n_clusters": head["n_clusters"], "open_joints": head["open_joints"],
        "n_joints": head["n_joints"],
        "mesh_study": study, "uniform": uniform,
        "band": None if band is None else _brief(band),
        "relax_check": {"h_tip": h_relax, "steps": explicit["steps"],
                        "relax_tol": p["relax_tol"], "aperture_diff": relax_diff,
                        "KI_diff": relax_dK},
        "relax_vs_direct_aperture": relax_diff,
        "note": "aperture errors are fractions of 4 p a / E' (the largest aperture), K errors "
                "fractions of p sqrt(pi a); the headline keys are the slit on the h_tip mesh",
        "wall_s": time.perf_counter() - t0,
    })
    io.write_view(res_dir, title="pressurised_crack", required=False)
    io.write_summary(res_dir / "summary.json", summary)
    return summary


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="mdemfx run pressurised_crack",
                                description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--out", default="results/pressurised_crack")
    a, values = parse_args(p, argv, PARAMETERS)
    s = run(a.out, quick=a.quick, params=values)
    print(f"pressurised crack (h_tip = a/{s['a'] / s['h_tip']:.0f}): aperture error "
          f"{s['aperture_max_rel_err']:.4f} of 4pa/E', K_I error {s['KI_rel_err']:.4f} of "
          f"p√(πa); relax vs direct {s['relax_vs_direct_aperture']:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
