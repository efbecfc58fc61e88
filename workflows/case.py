"""A lab test on your own geometry from a TOML case file: mesh, materials, cracks, conditions.

# Your own geometry: ``mdemfx run case --case my_test.toml``

The case file (``docs/case_files.md``: every section and key, units, defaults) gives a gmsh
``.geo`` or ``.msh`` (path relative to the case file), materials and strengths per region
(physical surface group), pre-existing cracks (slits from gmsh's Crack plugin, or bands),
conditions by group (fixed, roller, displacement, velocity: the machine, traction, pressure,
body force, initial stress), the test (load cell, unloading fraction, duration), gauges,
damping, the hybrid start and the outputs. This workflow only translates: the file is read and
checked by :func:`mdemfx.load_case` (:mod:`mdemfx.case`), and :meth:`mdemfx.Case.run` builds the
public objects (Mesh, Model, Crack, Simulation or FractureSimulation, LabTest, Gauge, Damping,
hybrid_start) and runs them; Python users call the same.

Results (``--out``, default ``results/case/<case file name>``): ``<name>_history.csv`` (load,
gauges, energies, failure counts per record), ``<name>.xdmf`` + ``.h5`` (displacement, cluster
stress and state, for ParaView), ``summary.json`` (peak load, gauges at the peak, unloading,
quasi-static check, hybrid start, energy closure, the checked case, provenance).

``--quick`` applies the file's ``[quick]`` table (smaller mesh, shorter test; the tests use
it). ``--set PATH=VALUE`` changes one value after that, PATH dotted: ``--set test.duration=0.01``,
``--set mesh.parameters.h=0.004``, ``--set conditions.top.value=-0.02``; ``mdemfx show case``
lists the keys of the fixed sections. Examples: ``examples/brazilian.toml`` (the ``brazilian``
workflow at H = 40 MPa) and ``examples/notched_beam.toml`` (``examples/notched_beam.py``).
"""
from __future__ import annotations

import argparse
from pathlib import Path

from mdemfx.errors import InputError
from mdemfx.parameters import Parameter, ParameterSet, add_arguments

#: The keys of the case file's fixed sections, by dotted name (``--set test.duration=0.01``).
#: All "auto": the case file's value (or the schema's default, in the meaning) unless set.
#: Named tables (``conditions.NAME.value``, ``mesh.parameters.NAME``, ...) take ``--set`` too.
def _parameters() -> ParameterSet:
    from mdemfx.case import SCHEMA

    out = []
    for sec, keys in SCHEMA.items():
        for p in keys:
            if p.default is None:
                meaning = p.meaning
            else:
                d = p.default
                shown = (("true" if d else "false") if isinstance(d, bool) else f"{d:g}"
                    if isinstance(d, float) else repr(d) if isinstance(d, str) else str(d))
                meaning = f"{p.meaning}; default {shown}"
            out.append(Parameter(f"{sec}.{p.name}", None, p.unit, meaning, p.type, lo=p.lo,
                                 hi=p.hi, choices=p.choices, many=p.many, lo_open=p.lo_open,
                                 hi_open=p.hi_open))
    return _CaseParameters("case", out)


class _CaseParameters(ParameterSet):
    """The listing says what --set takes here (dotted paths) and what "auto" means."""

    def table(self, values=None) -> str:
        lines = super().table(values).splitlines()
        lines[-1] = ("change with --set PATH=VALUE (any dotted path into the case file, also "
                     "conditions.NAME.value or mesh.parameters.NAME); auto: the case file's "
                     "value, else the default given in the meaning (docs/case_files.md)")
        return "\n".join(lines)


PARAMETERS = _parameters()


def run(out: str | Path | None = None, quick: bool = False, params: dict | None = None, *,
        case: str | Path | None = None, sets: list[str] = (), progress: bool = True) -> dict:
    """Run the case file ``case``; returns its summary.

    Args:
        out: result folder (default ``results/case/<case file stem>``).
        quick: apply the file's ``[quick]`` overrides.
        params: dotted key -> value for the fixed sections (:data:`PARAMETERS`; None: the
            file's).
        sets: further ``PATH=VALUE`` items (any dotted path, e.g. ``conditions.top.value``).
        progress: progress bar and lines.

    Raises:
        InputError: a bad case (nothing is written then).
    """
    from mdemfx import io
    from mdemfx.case import load_case, parse_override

    if case is None:
        raise InputError("mdemfx run case needs a case file: --case FILE.toml "
                         "(docs/case_files.md; examples/brazilian.toml)")
    overrides, origin = {}, {}
    for name, v in (params or {}).items():
        if v is not None:
            path = tuple(name.split("."))
            overrides[path] = list(v) if isinstance(v, tuple) else v
            origin[path] = f"--set {name}={v}"
    for item in sets:
        path, v = parse_override(item)
        overrides[path] = v
        origin[path] = f"--set {item}"
    c = load_case(case, quick=quick, overrides=overrides, origin=origin)
    out = Path(out) if out is not None else Path("results") / "case" / Path(case).stem
    io.check_output_dir(out)
    # Case.run meshes and checks the group names (and the hybrid start) before it writes.
    with io.provenance.recording("case", {"case_file": str(case), "quick": quick,
                                          "out": str(out), "overrides": sets,
                                          **{k: v for k, v in (params or {}).items()
                                             if v is not None}}):
        res = c.run(out, progress=progress)
    return res.summary


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="mdemfx run case", description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="apply the case file's [quick] table")
    p.add_argument("--out", default=None, help="result folder (default results/case/<stem>)")
    add_arguments(p)
    a = p.parse_args(argv)
    from mdemfx.io import progress
    from mdemfx.io.results import check_output_dir

    mine = [s for s in a.set if s.partition("=")[0].strip() in PARAMETERS]
    rest = [s for s in a.set if s not in mine]
    params = PARAMETERS.resolve(sets=mine)
    if a.out is not None:
        check_output_dir(a.out)
    progress.set_quiet(a.quiet)
    s = run(a.out, quick=a.quick, params=params, case=a.case, sets=rest,
            progress=True)
    g = ", ".join(f"{k} {v:.4g}" for k, v in s["gauges_at_peak"].items())
    print(f"case {s['title'] or a.case}: peak load {s['peak_load'] / 1e3:.4g} kN"
          + (f" ({g})" if g else "") + f", {s['stopped']}, {s['steps']} steps, "
          f"{s['wall_s']:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
