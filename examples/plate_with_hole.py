"""A plate with a hole under tension: your own geometry, material and loading in 40 lines.

# Plate with a hole, MDEM and FEniCSx side by side

We mesh ``meshes/notched_plate.geo`` (any gmsh ``.geo`` with named physical groups works),
pull its right edge, pressurise its hole, relax the MDEM particles to equilibrium, and compare
with the dolfinx solution on the same ``.msh``. Run it with ``python examples/plate_with_hole.py``;
results go to ``results/examples/plate_with_hole``.
"""
from pathlib import Path

import numpy as np

import mdemfx
from mdemfx import io

ROOT = Path(__file__).resolve().parent.parent
OUT = io.ResultsDir(ROOT / "results" / "examples" / "plate_with_hole")

# %% The mesh: parameters of the .geo file are set like `gmsh -setnumber h 0.05`.
mesh = mdemfx.mesh_from_geo(ROOT / "meshes" / "notched_plate.geo", {"h": 0.06, "h_tip": 0.01})

# %% Materials per physical surface (SI units, tension positive), plane strain by default.
sandstone = mdemfx.Material.isotropic(E=15e9, nu=0.2, density=2400.0, name="sandstone")
shale = mdemfx.Material.orthotropic(E1=12e9, E2=6e9, nu12=0.25, G12=3e9, angle_deg=20.0)

# %% Boundary conditions by group name.
model = mdemfx.Model(mesh, {"rock": sandstone, "inclusion": shale}, [
    mdemfx.Fixed("left", "x"),
    mdemfx.Fixed("corner", "y"),
    mdemfx.Displacement("right", "x", 2e-4),      # 0.2 mm pull
    mdemfx.Pressure("hole", 5e6),                 # 5 MPa in the hole
])

# %% MDEM: relax to a tight unbalanced-force ratio (small-strain option = linear kinematics).
sim = mdemfx.Simulation(model, small_strain=True)
stage = sim.relax(tol=1e-8)
print(f"MDEM: {stage.steps} steps, unbalanced ratio {stage.ratio:.1e}, "
      f"reaction on the right edge {sim.reaction('right')[0] / 1e3:.2f} kN")

# %% The FEniCSx twin on the same mesh file.
from mdemfx import fem  # noqa: E402  (dolfinx is only needed from here on)

sol = fem.solve(model)
diff = np.linalg.norm(sim.displacement() - sol.displacement) / np.linalg.norm(sol.displacement)
print(f"FEM: reaction {sol.reaction_of('right')[0] / 1e3:.2f} kN; "
      f"MDEM vs FEM displacement difference {diff:.1e}")

# %% Files for ParaView and a picture.
io.write_xdmf_static(OUT / "plate.xdmf", mesh.points, mesh.triangles,
                     {"u_mdem": sim.displacement(), "u_fem": sol.displacement},
                     {"stress_mdem": sim.cluster_stress(), "stress_fem": sol.stress})
io.write_view(OUT, title="plate with a hole")   # view.py: `mdemfx view` or pvbatch renders it
io.plot_mesh_field(OUT / "sxx.png", mesh.points, mesh.triangles, sim.cluster_stress()[:, 0] / 1e6,
                   title="MDEM σ'_xx [MPa]", label="MPa", cmap="coolwarm")
print(f"wrote {OUT}")
