"""The notched beam of ``workflows/three_point_bend.py`` with Hillerborg's cohesive crack on the
symmetry line (Petersson's influence-matrix method, :mod:`mdemfx.fem.cohesive`): an independent
reference for the peak load of the crack-band, tracking and phase-field variants.

Beam 276 × 99.9 × 24 mm, span 254 mm, slit notch a0 = 15 mm, E = 10 GPa, ν = 0.25, plane stress,
f_t = 5.1 MPa, linear softening with G_f = h_c f_t²/(2H) = 325.1 J/m² (w_c = 2 G_f/f_t); supports
5 mm segments at x = ±S/2 (u_y = 0), load a 5 mm segment at mid-span with uniform u_y (as the
workflow). Half beam, :file:`meshes/half_beam.geo`, ligament spacing s = (W − a0)/n_lig for
n_lig = 85, 170, 340 (about 1, 0.5, 0.25 mm), the element size s at the symmetry line growing to
5 s over W/2, s at the support (``--fixed-far``: 5 mm and 1 mm there on every mesh).

For each spacing: the full P–CMOD–deflection path (to 30 % of the peak after it), the peak load,
CMOD, deflection and the fictitious crack tip at the peak, the elastic stiffness, the CMOD
compliance, K_I/P at the notch (compliance derivative) and the LEFM peak from it; Richardson's
estimate of the peak from the three spacings (observed order); the brittle limit (f_t × 2, 4, 8
at the same G_f, on the middle spacing: the peak climbs toward the LEFM peak); the full beam's
stiffness from the FEM twin (:func:`mdemfx.fem.solve`) on the workflow's slit mesh (1 mm).

Usage: ``NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1 PYTHONPATH=. python benchmarks/beam_cohesive.py
[--n 85 170 340] [--out results/beam_cohesive] [--no-twin] [--fixed-far]``.
Writes ``summary.json`` and ``p_cmod_<n_lig>.csv`` (load [N], CMOD [m], deflection [m], tip [m],
open_tip [m]) into ``--out``.

Measured (2 shared cores, one thread; the default run 91 s wall, ``--n 85 170 340 680``
12.5 min, 1.6 GB): peaks 3.3248, 3.3195, 3.3172, 3.3162 kN at spacings 1.0, 0.5, 0.25, 0.125 mm
(observed order 1.2), Richardson 3.3153 kN from 1/0.5/0.25 mm and from 0.5/0.25/0.125 mm alike;
at the peak CMOD 0.102 mm, deflection 0.166 mm, the fictitious crack tip 31.2 mm above the notch
(y = 46.2 mm), no traction-free crack yet (CMOD < w_c = 0.127 mm); no snap-back. Elastic
stiffness of the 1 mm half beam 26.29 MN/m and CMOD/P 1.258e-8 m/N against the FEM twin on the
workflow's full slit mesh 26.33 MN/m, 1.260e-8 m/N (−0.14 %, −0.17 %). Brittle limit: 0.78,
0.91, 0.98 × P_LEFM at W/l_ch = 3.2, 12.8, 51.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from mdemfx.fem.cohesive import (half_beam_model, ligament_influence, linear_softening_wc,
                                 petersson)
from mdemfx.fracture import specimens as sp
from mdemfx.io.results import check_output_dir, write_csv, write_summary

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "workflows"))
import three_point_bend as tb  # noqa: E402  (the beam's geometry, material and half mesh)

MM = tb.MM
L, W, S, A0, B = tb.L, tb.W, tb.S, tb.A0, tb.B
E, NU = tb.E, tb.NU
F_T, H_SOFT, H_C = tb.F_T, tb.H_SOFT, tb.H_C
G_F = H_C * F_T ** 2 / (2 * H_SOFT)
ROCK = tb.ROCK
L_SUPPORT, L_LOAD = tb.L_SUPPORT, tb.L_LOAD
half_mesh = tb.half_beam_mesh


def estimates(K_per_P_fem: float) -> dict:
    """Closed-form bounds [N]: LEFM peaks (Guinea 1998 and the FEM K/P), the net-section elastic
    strength ``2 f_t B (W − a0)² / (3S)`` and the rigid-plastic limit ``2 f_t B (W − a0)² / S``
    (the ligament at f_t in tension)."""
    K_IC = float(np.sqrt(E * G_F))
    return {"K_IC": K_IC, "P_lefm_guinea": sp.senb_peak_load(K_IC, S, B, W, A0),
            "P_lefm_fem": K_IC / K_per_P_fem,
            "P_net_elastic": 2 * F_T * B * (W - A0) ** 2 / (3 * S),
            "P_plastic": 2 * F_T * B * (W - A0) ** 2 / S}


def one(n_lig: int, out: Path, fixed_far: bool) -> tuple[dict, object]:
    t0 = time.perf_counter()
    mesh = half_mesh(n_lig, fixed_far)
    inf = ligament_influence(half_beam_model(mesh, ROCK, B))
    t1 = time.perf_counter()
    w_c = linear_softening_wc(F_T, G_F)
    curve = petersson(inf, F_T, w_c, stop_load=0.3)
    t2 = time.perf_counter()
    pk = curve.peak
    P0, c0 = inf.brittle_crack(0)
    K_P = float(np.sqrt(E * inf.energy_release_rate(0)))
    write_csv(out / f"p_cmod_{n_lig}.csv", {"load": curve.load, "cmod": curve.cmod,
                                            "deflection": curve.deflection, "tip": curve.tip,
                                            "open_tip": curve.open_tip})
    row = {"n_lig": n_lig, "spacing_mm": inf.spacing / MM, "half_mesh_nodes": mesh.n_points,
           "peak_kN": pk["load"] / 1e3, "cmod_at_peak_mm": pk["cmod"] / MM,
           "deflection_at_peak_mm": pk["deflection"] / MM, "tip_at_peak_mm": pk["tip"] / MM,
           "fictitious_crack_at_peak_mm": (pk["tip"] - A0) / MM,
           "traction_free_tip_at_peak_mm": pk["open_tip"] / MM,
           "stiffness_N_per_m": P0, "cmod_per_load_m_per_N": c0 / P0, "K_per_load_fem": K_P,
           "max_stress_ahead_over_ft": float(curve.max_ahead.max()),
           "any_unloading": bool(curve.unloading.any()), "states": int(curve.load.size),
           "snap_back": bool(np.any(np.diff(curve.deflection[: pk["index"] + 1]) < 0)
                             or np.any(np.diff(curve.deflection[pk["index"]:]) < 0)),
           "time_influence_s": t1 - t0, "time_path_s": t2 - t1}
    print(f"n_lig {n_lig:4d} s = {row['spacing_mm']:.4f} mm ({mesh.n_points} nodes): peak "
          f"{row['peak_kN']:.4f} kN, CMOD {row['cmod_at_peak_mm']:.4f} mm, deflection "
          f"{row['deflection_at_peak_mm']:.4f} mm, fictitious tip y = {row['tip_at_peak_mm']:.2f}"
          f" mm ({row['fictitious_crack_at_peak_mm']:.2f} mm above the notch), traction-free to "
          f"{row['traction_free_tip_at_peak_mm']:.2f} mm; stiffness {P0 / 1e6:.3f} MN/m, "
          f"K/P {K_P:.2f} /m^1.5; {t1 - t0:.1f} + {t2 - t1:.1f} s", flush=True)
    return row, inf


def richardson(h: list[float], P: list[float]) -> dict:
    """Richardson extrapolation from three spacings (ratio r ≈ 2): observed order p and the
    limit ``P₃ + (P₃ − P₂)/(r^p − 1)``; with a non-monotone sequence, the order-1 estimate."""
    (h1, h2, h3), (P1, P2, P3) = h, P
    r = h2 / h3
    d12, d23 = P1 - P2, P2 - P3
    if d12 * d23 > 0 and abs(d23) > 0:
        p = float(np.log(d12 / d23) / np.log(r))
    else:
        p = 1.0
    return {"order": p, "peak_kN": P3 - d23 / (r ** p - 1), "ratio": r}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[85, 170, 340])
    ap.add_argument("--out", default=str(ROOT / "results" / "beam_cohesive"))
    ap.add_argument("--no-twin", action="store_true", help="skip the full-beam FEM stiffness")
    ap.add_argument("--fixed-far", action="store_true",
                    help="5 mm far away and 1 mm at the support on every mesh")
    a = ap.parse_args(argv)
    out = check_output_dir(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows, infs = [], []
    for n in sorted(a.n):
        r, inf = one(n, out, a.fixed_far)
        rows.append(r)
        infs.append(inf)
    summary = {"geometry": {"L": L, "W": W, "S": S, "a0": A0, "B": B, "l_support": L_SUPPORT,
                            "l_load": L_LOAD},
               "material": {"E": E, "nu": NU, "plane": "stress", "f_t": F_T, "G_f": G_F,
                            "w_c": linear_softening_wc(F_T, G_F), "softening": "linear",
                            "l_ch": E * G_F / F_T ** 2},
               "method": "Petersson (1981) influence matrices, Hillerborg et al. (1976) "
                         "fictitious crack on the symmetry line, tributary nodal forces",
               "fixed_far": a.fixed_far, "spacings": rows}
    summary["estimates"] = estimates(rows[-1]["K_per_load_fem"])
    summary["estimates"]["K_per_load_guinea1998"] = sp.senb_K(1.0, S, B, W, A0)
    if len(rows) >= 3:
        summary["richardson"] = richardson([r["spacing_mm"] for r in rows[-3:]],
                                           [r["peak_kN"] for r in rows[-3:]])
        print(f"Richardson (last three): peak {summary['richardson']['peak_kN']:.4f} kN, "
              f"observed order {summary['richardson']['order']:.2f}")
    # Brittle limit on the middle spacing: f_t × k at the same G_f (l_ch / k²).
    mid = infs[len(infs) // 2]
    brittle = []
    for k in (2, 4, 8):
        c = petersson(mid, k * F_T, linear_softening_wc(k * F_T, G_F), stop_load=0.5)
        brittle.append({"f_t_factor": k, "W_over_lch": W / (E * G_F / (k * F_T) ** 2),
                        "peak_kN": c.peak["load"] / 1e3,
                        "peak_over_P_lefm_fem": c.peak["load"] / summary["estimates"]["P_lefm_fem"]})
        print(f"brittle: f_t x {k}, W/l_ch = {brittle[-1]['W_over_lch']:.1f}: peak "
              f"{brittle[-1]['peak_kN']:.4f} kN = {brittle[-1]['peak_over_P_lefm_fem']:.3f} "
              "P_LEFM(FEM K)")
    summary["brittle_limit"] = {"spacing_mm": mid.spacing / MM, "runs": brittle}
    if not a.no_twin:
        summary["fem_twin_full_beam"] = twin_stiffness()
        tw = summary["fem_twin_full_beam"]
        print(f"FEM twin, full slit mesh (1 mm): stiffness {tw['stiffness_N_per_m'] / 1e6:.3f} "
              f"MN/m, CMOD/P {tw['cmod_per_load_m_per_N']:.4e} m/N")
    e = summary["estimates"]
    print(f"estimates: P_LEFM {e['P_lefm_guinea'] / 1e3:.3f} kN (Guinea), "
          f"{e['P_lefm_fem'] / 1e3:.3f} kN (FEM K/P); net-section elastic "
          f"{e['P_net_elastic'] / 1e3:.3f} kN, plastic {e['P_plastic'] / 1e3:.3f} kN")
    summary["wall_time_s"] = time.perf_counter() - t0
    write_summary(out / "summary.json", summary)
    print(f"wrote {out / 'summary.json'} ({summary['wall_time_s']:.1f} s)")
    return 0


def twin_stiffness() -> dict:
    """The full beam's stiffness and CMOD compliance from :func:`mdemfx.fem.solve` on the
    workflow's slit mesh (1 mm ahead of the notch, unstructured), the workflow's supports."""
    sys.path.insert(0, str(ROOT / "workflows"))
    import three_point_bend as tpb
    from mdemfx import fem
    from mdemfx.model import Displacement, Model

    mesh = tpb.build_mesh(1 * MM, slit=True)
    d = 1e-5
    sol = fem.solve(Model(mesh, ROCK, tpb.supports() + [Displacement("load", "y", -d)],
                          thickness=B))
    P = float(-sol.reaction_of("load")[1])
    return {"mesh": "three_point_bend.geo slit, h_fine 1 mm", "nodes": mesh.n_points,
            "stiffness_N_per_m": P / d, "cmod_per_load_m_per_N": tpb.cmod(mesh, sol.displacement) / P}


if __name__ == "__main__":
    raise SystemExit(main())
