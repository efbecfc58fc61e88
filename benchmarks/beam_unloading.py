"""The quick beam's unloading branch: a sudden velocity reversal against a ramped one.

Runs the quick three-point bend with failure (3 mm lattice, hybrid start, no run from zero)
once per ``reverse_periods`` value (the workflow's parameter: the load-point velocity turns
from +v to −v over that many flexural periods T1; 0 at once) and measures, on the rows after
the reversal:

* ``osc_max_over_peak``, ``osc_rms_over_peak``: the largest and the RMS distance of the load
  from its centred moving average over one flexural period, / the peak load (the ringing);
* ``drop_over_peak``: the largest fall of the load between two records (200 steps) after the
  reversal, / the peak (the jump);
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


def unloading_metrics(hist: dict, T1: float) -> dict:
    """The ringing and the jump of the load after the reversal (see the module docstring).

    Args:
        hist: the history columns (``time`` [s], ``load`` [N], ``phase``).
        T1: the first flexural period [s] (the moving-average window).
    """
    t, P = np.asarray(hist["time"]), np.asarray(hist["load"])
    peak = float(P.max())
    iu = int(np.flatnonzero(np.asarray(hist["phase"]) > 0)[0])      # first unloading row
    w = max(3, int(round(T1 / np.median(np.diff(t)))) | 1)           # odd window, rows
    smooth = np.convolve(P, np.ones(w) / w, mode="same")
    rows = np.arange(iu + w // 2 + 1, len(P) - w // 2)
    resid = np.abs(P[rows] - smooth[rows])
    return {"peak_N": peak, "peak_row": int(np.argmax(P)), "unload_row": iu,
            "window_rows": w, "osc_max_over_peak": float(resid.max() / peak),
            "osc_rms_over_peak": float(np.sqrt(np.mean(resid ** 2)) / peak),
            "drop_over_peak": float(max(0.0, -np.diff(P[iu - 1:]).min()) / peak)}


def main(values: list[float]) -> dict:
    base = ROOT / "results" / "beam_unloading"
    out = {}
    for rp in values:
        t0 = time.perf_counter()
        folder = base / f"rp{rp:g}"
        s = tpb.run(folder, quick=True, failure=True, progress=False, sizes=[3e-3],
                    compare=False, params={"reverse_periods": rp})
        h = np.genfromtxt(folder / "history_h3mm.csv", delimiter=",", names=True)
        m = unloading_metrics({k: h[k] for k in h.dtype.names}, tpb.flexural_period())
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
