"""L panel elastic stiffness: how the load is put in changes F/d (diag, session 4)."""
import sys; sys.path.insert(0, "workflows")
import numpy as np
import l_panel as lp
from mdemfx import fem
from mdemfx.model import Model, Displacement, Traction
from mdemfx.reference_data import l_panel as ref
for h, hf in ((10e-3, 25e-3), (5e-3, 25e-3), (2.5e-3, 12.5e-3)):
    mesh = lp.build_mesh(h, hf)
    d = 1e-5
    s = fem.solve(Model(mesh, lp.CONCRETE, lp.supports() + [Displacement("load", "y", d)], thickness=ref.THICKNESS))
    k_patch = s.reaction_of("load")[1] / d
    # uniform traction on the patch: mean u_y of the patch nodes and of the centre node
    q = 1e6
    s2 = fem.solve(Model(mesh, lp.CONCRETE, lp.supports() + [Traction("load", (0.0, q))], thickness=ref.THICKNESS))
    F = q * lp.L_LOAD * ref.THICKNESS
    u = np.asarray(s2.displacement)
    x = mesh.points
    on = np.where((np.abs(x[:, 1] - 0.25) < 1e-9) & (np.abs(x[:, 0] - 0.47) <= 0.01 + 1e-9))[0]
    c = np.argmin(np.hypot(x[:, 0] - 0.47, x[:, 1] - 0.25))
    print(f"h={h*1e3:g} mm: n_tri={len(mesh.triangles)} rigid patch k={k_patch/1e6:.2f} kN/mm; "
          f"uniform traction: F/mean(u_y patch)={F/u[on,1].mean()/1e6:.2f}, F/u_y(centre)={F/u[c,1]/1e6:.2f} kN/mm")
