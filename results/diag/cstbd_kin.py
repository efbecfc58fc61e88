"""cstbd β = 30°, a/40: the tracked initiation angle with the jump's and the band's flow, and
where the root cluster sits (diag, session 4). Usage: python cstbd_kin.py KIN [TIP_RATIO] [BETA]"""
import math, sys
from dataclasses import dataclass
import numpy as np
sys.path.insert(0, "workflows")
import mdemfx.tracking as T
kin = sys.argv[1]; tr = float(sys.argv[2]) if len(sys.argv) > 2 else 40.0
beta = float(sys.argv[3]) if len(sys.argv) > 3 else 30.0
Orig = T.CrackTracking

@dataclass(frozen=True)
class Kin(Orig):
    kinematics: str = kin

T.CrackTracking = Kin
import cstbd
el = cstbd.elastic_stage(beta, False, tip_ratio=tr)
f = cstbd.failure_stage(beta, False, el, progress=False, tip_ratio=tr)
sim_tips = cstbd._tips(cstbd.build_mesh(beta, False, tr))
h_tip = cstbd.mesh_params(beta, False, tr)["h_tip"]
for t, row in zip(sim_tips, f["tips"]):
    print(kin, "tip", np.round(t.position * 1e3, 3), "theta_tracked", round(row["theta_tracked_deg"], 2),
          "path_first", round(row["theta_path_first_deg"], 2), "chord", round(row["theta_chord_deg"], 2),
          "cracks_near", row.get("cracks_near"), "h_tip mm", h_tip * 1e3)
