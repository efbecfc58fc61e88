"""The quick beam's unloading branch: with the velocity reversal ramped over three flexural
periods (three_point_bend ``reverse_periods``) the branch is quasi-static; before the
reversal nothing changes."""
from __future__ import annotations

import copy
import sys

import numpy as np

from conftest import ROOT

sys.path.insert(0, str(ROOT / "workflows"))
import three_point_bend as tpb  # noqa: E402


def _run(tmp_path, rp):
    s = tpb.run(tmp_path / f"rp{rp:g}", quick=True, failure=True, progress=False,
                sizes=[3e-3], compare=False, params={"reverse_periods": rp})
    h = np.genfromtxt(tmp_path / f"rp{rp:g}" / "history_h3mm.csv", delimiter=",", names=True)
    # (the workflow's summary is a module dict, refilled by the next run)
    return copy.deepcopy(s), {k: h[k] for k in h.dtype.names}


def test_ramped_reversal_unloads_quasi_statically(tmp_path):
    """Sudden (0) against 3 periods (the default): the same rows, bit for bit, up to the
    reversal (the peak unchanged); after it the load's ringing about its one-period moving
    average and its upswings fall by more than 3 × (measured 6.4 % → 1.7 % and 19.7 % →
    3.4 % of the peak)."""
    s0, h0 = _run(tmp_path, 0.0)
    s3, h3 = _run(tmp_path, 3.0)
    assert tpb.PARAMETERS.defaults()["reverse_periods"] == 3.0     # the default is the ramp
    assert s3["peak_force"] == s0["peak_force"]
    iu = int(np.flatnonzero(h0["phase"] > 0)[0])
    assert iu == int(np.flatnonzero(h3["phase"] > 0)[0])
    for k in ("load", "cmod", "deflection", "dissipated_energy"):
        assert np.array_equal(h0[k][:iu], h3[k][:iu]), k
    r0, r3 = (s["runs"]["h3mm"]["unloading_ringing"] for s in (s0, s3))
    assert r0 == tpb.unloading_ringing(h0)
    assert r3["osc_max_over_peak"] < r0["osc_max_over_peak"] / 3
    assert r3["rise_over_peak"] < r0["rise_over_peak"] / 3
    assert s3["runs"]["h3mm"]["stopped"] == "unloaded"
    assert s3["energy_closure_max"] < 5e-3
