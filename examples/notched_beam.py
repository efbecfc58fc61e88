"""Break a notched beam: cluster failure, a lab-like velocity test, the crack and its energy.

# Notched beam to failure in 50 lines

A coarse version of the paper's three-point bend (``workflows/three_point_bend.py`` is the full
study): 6 mm equilateral clusters ahead of a 15 mm slit at mid-span, f_t = 5.1 MPa, H = 40 MPa
given at a 1 mm band. The test starts from the FEniCSx field just below the first cluster's
strength, loads at a constant velocity, unloads at half the peak, and reports the peak, the
crack above the notch and the energy balance. Run it with ``python examples/notched_beam.py``
(about 10 s); results go to ``results/examples/notched_beam``.
"""
from pathlib import Path

import numpy as np

import mdemfx
from mdemfx import fem, io
from mdemfx.engine import Damping
from mdemfx.failure import FractureSimulation, Strength, energy_closure
from mdemfx.loading import Gauge, LabTest, hybrid_start

ROOT = Path(__file__).resolve().parent.parent
OUT = io.ResultsDir(ROOT / "results" / "examples" / "notched_beam")

# %% The beam of meshes/three_point_bend.geo, the notch as a slit (gmsh's Crack plugin), and
# as in the paper equilateral clusters ahead of it (lattice = 1): the crack runs up one column.
mesh = mdemfx.mesh_from_geo(ROOT / "meshes" / "three_point_bend.geo",
                            {"notch_width": 0.0, "h": 0.01, "h_fine": 6e-3, "h_contact": 6e-3,
                             "lattice": 1})
rock = mdemfx.Material.isotropic(E=10e9, nu=0.25, density=2500.0, plane="stress")
B = 0.024                                           # thickness [m]
supports = [mdemfx.Fixed("support_left_point", "x"), mdemfx.Fixed("support_left", "y"),
            mdemfx.Fixed("support_right", "y")]
T1 = 7.1e-4                                         # first flexural period [s]

# %% The elastic field for a 10 µm push (FEniCSx), the start of the hybrid run.
push = mdemfx.Displacement("load", "y", -1e-5)
sol = fem.solve(mdemfx.Model(mesh, rock, supports + [push], thickness=B))

# %% The test: the loading segment moves down at v; strength per cluster (Eq. 8 regularised).
v = 0.03                                            # m/s: 0.5 mm in about 23 flexural periods
T = 6 * 12 * T1                                     # longest test time [s]
model = mdemfx.Model(mesh, rock, supports + [mdemfx.Velocity("load", "y", -v, ramp=0.02 * T)],
                     thickness=B)
sim = FractureSimulation(model, Strength(f_t=5.1e6, H=40e6, h_c=1e-3))
start = hybrid_start(sim, sol.displacement, sol.stress, rate=v / 1e-5, ramp=0.02 * T)
test = LabTest(sim, load_groups=["load"], load_direction=(0, -1), unload_at=0.5,
               gauges=[Gauge("deflection", "load_point", (0, -1))],
               damping=Damping(viscous=0.2 * 2 * np.pi / T1))   # 10 % of critical, mode 1
res = test.run(T - sim.time)

# %% What came out: peak, crack (discrete clusters above the notch), energy balance.
c = mesh.points[mesh.triangles].mean(axis=1)
crack = (sim.state == 2) & (np.abs(c[:, 0]) < 0.025) & (c[:, 1] > 0.015)
closure = energy_closure(res.history)
print(f"hybrid start at {start['load_factor'] * 1e-5 * 1e3:.3f} mm push; peak "
      f"{res.peak_load / 1e3:.2f} kN at {res.gauges_at_peak['deflection'] * 1e3:.3f} mm "
      f"deflection; "
      f"{res.stopped}; crack {1e3 * (c[crack, 1].max() - 0.015) if crack.any() else 0:.0f} mm "
      f"above the notch; dissipated {sim.dissipated_energy():.3f} J, energy closure "
      f"{closure['max_abs_error']:.1e}")
io.write_csv(OUT / "history.csv", res.history)
