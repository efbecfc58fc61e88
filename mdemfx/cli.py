"""``mdemfx list | show <workflow> | run <workflow> [--quick] [--out DIR] [--case F] [--set N=V] | view DIR``.

A thin dispatcher to workflows/*.py. A workflow is a literate script in ``workflows/`` with a
module docstring (its first line is the listing), ``PARAMETERS`` (a
:class:`mdemfx.parameters.ParameterSet`: what ``show`` lists) and ``main(argv) -> int``. The
folder is the repository's ``workflows/`` next to the package, or ``$MDEMFX_WORKFLOWS``.
Bad input (:class:`mdemfx.errors.InputError`: parameters, case files, ``--out``) is one line on
stderr and exit code 2. ``view DIR`` renders the folder's ParaView views (``view.py``, written by
every workflow next to its XDMF files: :mod:`mdemfx.io.paraview_view`) to PNG files in it.
"""
from __future__ import annotations

import argparse
import ast
import importlib.util
import os
import sys
from pathlib import Path

from .errors import InputError


def workflows_dir() -> Path:
    env = os.environ.get("MDEMFX_WORKFLOWS")
    return Path(env) if env else Path(__file__).resolve().parent.parent / "workflows"


def available() -> dict[str, str]:
    """Workflow name -> first line of its docstring."""
    out = {}
    d = workflows_dir()
    for p in sorted(d.glob("*.py")) if d.is_dir() else []:
        if p.name.startswith("_"):
            continue
        doc = ast.get_docstring(ast.parse(p.read_text())) or ""
        out[p.stem] = doc.strip().splitlines()[0] if doc.strip() else ""
    return out


def load(name: str):
    """Import workflow ``name`` as a module."""
    path = workflows_dir() / f"{name}.py"
    if not path.is_file():
        raise SystemExit(f"mdemfx: no workflow named {name!r}; available: {sorted(available())}")
    spec = importlib.util.spec_from_file_location(f"mdemfx_workflow_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="mdemfx", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="list the workflows")
    s = sub.add_parser("show", help="list a workflow's parameters (name, default, unit, meaning)")
    s.add_argument("workflow")
    r = sub.add_parser("run", help="run a workflow")
    r.add_argument("workflow")
    r.add_argument("args", nargs=argparse.REMAINDER,
                   help="passed to the workflow, e.g. --quick --out DIR --case F.toml "
                        "--set NAME=VALUE")
    v = sub.add_parser("view", help="render a result folder's ParaView views (view.py) to PNG "
                                     "with xvfb-run pvbatch")
    v.add_argument("folder", help="the result folder (a workflow's --out)")
    v.add_argument("--time", default="last", help="last (default), all, or a time [s]")
    v.add_argument("--out", help="folder for the PNGs (default: the result folder)")
    a = p.parse_args(argv)
    if a.cmd == "view":
        return _view(a)
    if a.cmd == "list":
        for name, line in available().items():
            print(f"{name:24s} {line}")
        return 0
    mod = load(a.workflow)
    if a.cmd == "show":
        print(f"{a.workflow}: {available().get(a.workflow, '')}")
        print(mod.PARAMETERS.table())
        return 0
    from .io import provenance

    provenance.set_command_line(["mdemfx", "run", a.workflow, *a.args])
    try:
        return int(mod.main(a.args) or 0)
    except InputError as e:
        msg = " ".join(str(e).split())     # one line, whatever the message
        print(f"mdemfx run {a.workflow}: error: {msg}", file=sys.stderr)
        return 2
    finally:
        provenance.set_command_line(None)


def _view(a) -> int:
    """``mdemfx view FOLDER``: the PNGs of its view.py, or a one-line error (exit code 2)."""
    from .io.paraview_view import render_view

    extra = ["--time", a.time] + (["--out", str(Path(a.out).resolve())] if a.out else [])
    try:
        if a.time not in ("last", "all"):
            try:
                float(a.time)
            except ValueError:
                raise InputError(f"--time must be last, all or a time [s], not {a.time!r}"
                                 ) from None
        written = render_view(a.folder, *extra)
    except InputError as e:
        print(f"mdemfx view: error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
