"""The quick beam's unloading branch: a sudden velocity reversal against a ramped one.

Runs the quick three-point bend with failure (3 mm lattice, hybrid start, no run from zero)
once per ``reverse_periods`` value (the workflow's parameter: the load-point velocity turns
from +v to −v over that many flexural periods T1; 0 at once) and measures, on the rows after
the reversal (``three_point_bend.unloading_ringing``):

* ``osc_max_over_peak``, ``osc_rms_over_peak``: the largest and the RMS distance of the load
  from its centred moving average over one flexural period, / the peak load (the ringing);
* ``rise_over_peak``: the sum of the load's rises between records (200 steps) after the
  reversal, / the peak (0 on a monotonic, quasi-static unloading branch: the ringing's
  upswings);
* the peak load [N] and its row (the branch before the reversal, which must not change).

Usage: ``python benchmarks/beam_unloading.py [0 3]``; the result folders go under
``results/beam_unloading/rp<value>/`` (with ``force_cmod.png``), the numbers to stdout and
``results/beam_unloading/summary.json``.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "workflows"))

import three_point_bend as tpb  # noqa: E402


def main(values: list[float]) -> dict:
    base = ROOT / "results" / "beam_unloading"
    out = {}
    for rp in values:
        t0 = time.perf_counter()
        folder = base / f"rp{rp:g}"
        s = tpb.run(folder, quick=True, failure=True, progress=False, sizes=[3e-3],
                    compare=False, params={"reverse_periods": rp})
        h = np.genfromtxt(folder / "history_h3mm.csv", delimiter=",", names=True)
        m = tpb.unloading_ringing({k: h[k] for k in h.dtype.names})
        m.update(reverse_periods=rp, peak_force=s["peak_force"],
                 energy_closure_max=s["energy_closure_max"],
                 wall_s=time.perf_counter() - t0)
        out[f"{rp:g}"] = m
        print(json.dumps(m), flush=True)
    from mdemfx.io import write_summary

    write_summary(base / "summary.json", out)
    return out


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [0.0, 3.0])
