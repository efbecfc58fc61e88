"""The Brazilian disc in YADE (JCFpm bonded spheres), for ``benchmarks/peer_yade.py``.

Run by YADE's own interpreter, not by mdemfx: ``yade -n -x -j1 benchmarks/yade_disc.py --out
FILE.json [options]``. A single layer of equal spheres on a hexagonal lattice fills the disc
R (the spheres' centres within R − r), every touching pair bonded (JCFpm: normal bond strength
``tensileStrength × π r²``, shear ``cohesion × π r²``, Mohr–Coulomb friction after breakage),
out-of-plane motion blocked (``blockedDOFs = 'zXY'``: a plane model, the layer 2r thick). Two
rigid flat platens close on it at ``v`` (each at v/2), YADE's usual quasi-static set-up: a slow
platen and Cundall's local non-viscous damping (``NewtonIntegrator(damping=0.4)``), the time
step 0.5 × the P-wave critical step. The load is the top platen's force; the run stops when,
after the peak, the load has fallen to ``drop`` × the peak (or at ``max_closure``).

Writes a JSON file: spheres, bonds, steps, wall and CPU time (the stepping loop only; the set-up
apart),
the peak load and σ_t = 2 P/(π D t) with t = 2r, the closure at the peak, broken bonds, and the
load curve every ``record`` steps.
"""
import argparse
import json
import math
import sys
import time

from yade import O, utils
from yade.wrapper import (Bo1_Sphere_Aabb, Bo1_Wall_Aabb, ForceResetter, FrictMat,
                          Ig2_Sphere_Sphere_ScGeom, Ig2_Wall_Sphere_ScGeom, InsertionSortCollider,
                          InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                          Ip2_JCFpmMat_JCFpmMat_JCFpmPhys, JCFpmMat,
                          Law2_ScGeom_FrictPhys_CundallStrack,
                          Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM, NewtonIntegrator)

ap = argparse.ArgumentParser(prog="yade_disc.py")
ap.add_argument("--R", type=float, default=0.052, help="disc radius [m]")
ap.add_argument("--r", type=float, default=0.95e-3, help="sphere radius [m]")
ap.add_argument("--E", type=float, default=10e9, help="JCFpm young [Pa]")
ap.add_argument("--nu", type=float, default=0.25, help="JCFpm poisson (ks/kn)")
ap.add_argument("--rho", type=float, default=2500.0, help="density [kg/m^3]")
ap.add_argument("--bond", type=float, default=7e6, help="JCFpm tensileStrength [Pa]")
ap.add_argument("--cohesion", type=float, default=None, help="JCFpm cohesion [Pa] (2 x bond)")
ap.add_argument("--friction", type=float, default=30.0, help="friction angle [deg]")
ap.add_argument("--v", type=float, default=0.05, help="platen closure rate [m/s]")
ap.add_argument("--damping", type=float, default=0.4, help="Newton local damping")
ap.add_argument("--drop", type=float, default=0.5, help="stop at this fraction of the peak")
ap.add_argument("--max-closure", type=float, default=2e-3, help="stop at this closure [m]")
ap.add_argument("--record", type=int, default=100, help="steps between load records")
ap.add_argument("--out", required=True, help="JSON file to write")
args = ap.parse_args(sys.argv[1:])

t_setup = time.perf_counter()
R, r = args.R, args.r
cohesion = 2.0 * args.bond if args.cohesion is None else args.cohesion
rock = O.materials.append(JCFpmMat(type=1, density=args.rho, young=args.E, poisson=args.nu,
                                   tensileStrength=args.bond, cohesion=cohesion,
                                   frictionAngle=math.radians(args.friction), label="rock"))
steel = O.materials.append(FrictMat(density=7800.0, young=20 * args.E, poisson=0.3,
                                    frictionAngle=0.0, label="platen"))
# The hexagonal layer: rows 2r apart along x, r√3 apart along y, every other row shifted by r.
ids = []
ny = int(R / (r * math.sqrt(3.0))) + 1
nx = int(R / (2 * r)) + 2
for j in range(-ny, ny + 1):
    y = j * r * math.sqrt(3.0)
    for i in range(-nx, nx + 1):
        x = 2 * r * i + (r if j % 2 else 0.0)
        if math.hypot(x, y) <= R - r:
            b = utils.sphere((x, y, 0.0), r, material=rock)
            b.state.blockedDOFs = "zXY"
            ids.append(O.bodies.append(b))
ytop = max(O.bodies[i].state.pos[1] for i in ids) + r
ybot = min(O.bodies[i].state.pos[1] for i in ids) - r
top = O.bodies.append(utils.wall((0, ytop, 0), axis=1, sense=-1, material=steel))
bot = O.bodies.append(utils.wall((0, ybot, 0), axis=1, sense=1, material=steel))
D = ytop - ybot
factor = 1.05          # bond every pair within 5 % of touching, then detect contacts only
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=factor, label="bo1s"),
                           Bo1_Wall_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=factor, label="ig2ss"),
         Ig2_Wall_Sphere_ScGeom()],
        [Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=1),
         Ip2_FrictMat_FrictMat_FrictPhys()],
        [Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(smoothJoint=False, label="jcf"),
         Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=args.damping, gravity=(0, 0, 0)),
]
O.dt = 0.5 * utils.PWaveTimeStep()
O.step()                                   # bonds made
bo1s.aabbEnlargeFactor = 1.0               # noqa: F821  (labels are YADE globals)
ig2ss.interactionDetectionFactor = 1.0     # noqa: F821
bonds = sum(1 for i in O.interactions if i.isReal and getattr(i.phys, "isCohesive", False))
O.bodies[top].state.vel = (0, -0.5 * args.v, 0)
O.bodies[bot].state.vel = (0, 0.5 * args.v, 0)
t_setup = time.perf_counter() - t_setup


def load() -> float:
    # The spheres push the top platen up (+y) and the bottom one down: the mean of the two.
    return 0.5 * (O.forces.f(top)[1] - O.forces.f(bot)[1])


closure0 = O.bodies[top].state.pos[1] - O.bodies[bot].state.pos[1]
rows = []
peak, i_peak, c_peak = -1.0, 0, 0.0
t0 = time.perf_counter()
cpu0 = time.process_time()
steps0 = O.iter
stopped = "max_closure"
while True:
    O.run(args.record, True)
    P = load()
    c = closure0 - (O.bodies[top].state.pos[1] - O.bodies[bot].state.pos[1])
    rows.append((O.iter - steps0, O.time, c, P))
    if P > peak:
        peak, i_peak, c_peak = P, len(rows) - 1, c
    elif peak > 0 and P <= args.drop * peak:
        stopped = "drop"
        break
    if c >= args.max_closure:
        break
wall = time.perf_counter() - t0
cpu = time.process_time() - cpu0
broken = bonds - sum(1 for i in O.interactions if i.isReal and getattr(i.phys, "isCohesive", False))
thickness = 2 * r
out = {"code": "yade", "version": str(getattr(__import__("yade.config").config, "version", "")),
       "spheres": len(ids), "bonds": bonds, "broken_bonds": broken, "radius": r,
       "D": D, "thickness": thickness, "dt": O.dt, "steps": O.iter - steps0, "wall_s": wall,
       "cpu_s": cpu,
       "setup_s": t_setup, "stopped": stopped, "peak_N": peak,
       "sigma_t_Pa": 2 * peak / (math.pi * D * thickness), "closure_at_peak": c_peak,
       "steps_to_peak": rows[i_peak][0], "bond_Pa": args.bond, "cohesion_Pa": cohesion,
       "damping": args.damping, "v": args.v,
       "curve": {"step": [q[0] for q in rows], "time": [q[1] for q in rows],
                 "closure": [q[2] for q in rows], "load": [q[3] for q in rows]}}
with open(args.out + ".tmp", "w") as f:
    json.dump(out, f)
import os  # noqa: E402

os.replace(args.out + ".tmp", args.out)
