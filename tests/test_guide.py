"""The user guide (docs/guide/*.md) runs: every ```python block, in order, page by page.

Each page runs in a fresh namespace in its own temporary folder, where ``meshes``,
``examples`` and ``workflows`` of the repository are linked (the guide's paths are those of a
user in the repository root); the mesh cache is a temporary one. Fences:

* ```` ```python ````: run.
* ```` ```python skip ````: shown, not run (a sketch with ``...``, a long study).
* ```` ```output ````: what the python block just before it prints: compared line by line with
  the captured output (the troubleshooting messages are produced by the real code this way).
* anything else (```` ```bash ````, ```` ```toml ````, ```` ```text ````): not run.
"""
from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
GUIDE = ROOT / "docs" / "guide"
PAGES = sorted(GUIDE.glob("[0-9][0-9]_*.md"))
FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```\s*$", re.S | re.M)


def blocks(page: Path) -> list[tuple[str, str, int]]:
    """(info string, code, line number) of every fenced block of a page."""
    text = page.read_text(encoding="utf-8")
    return [(m.group(1).strip(), m.group(2), text.count("\n", 0, m.start()) + 2)
            for m in FENCE.finditer(text)]


def test_the_guide_has_pages_and_an_index():
    assert len(PAGES) >= 10
    index = (GUIDE / "README.md").read_text(encoding="utf-8")
    for p in PAGES:
        assert f"({p.name})" in index, f"{p.name} is not linked from docs/guide/README.md"
    for p in PAGES:
        for info, code, line in blocks(p):
            assert info in ("python", "python skip", "output", "bash", "toml", "text"), \
                (p.name, info, line)
            if info.startswith("python"):    # a block not run still compiles
                compile(code, f"{p.name}:{line}", "exec")


def test_every_error_class_is_in_troubleshooting():
    """Each error class mdemfx raises on purpose has a message shown (an output block)."""
    import mdemfx
    from mdemfx.fem import FemError
    from mdemfx.parameters import ParameterError

    page = next(p for p in PAGES if "troubleshooting" in p.name)
    bl = blocks(page)
    text = page.read_text(encoding="utf-8")
    for cls in (mdemfx.InputError, mdemfx.MeshError, mdemfx.EngineError, ParameterError,
                FemError):
        assert f"`{cls.__name__}`" in text, cls
        shown = [k for k, (info, code, _) in enumerate(bl)
                 if info == "python" and f"except {cls.__name__}" in code]
        assert shown and any(k + 1 < len(bl) and bl[k + 1][0] == "output" for k in shown), cls


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    for name in ("meshes", "examples", "workflows"):
        (tmp_path / name).symlink_to(ROOT / name)
    monkeypatch.setenv("MDEMFX_CACHE", str(tmp_path / ".mdemfx_cache"))
    monkeypatch.setenv("MDEMFX_QUIET", "1")
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_page_runs(page, workdir):
    ns: dict = {"__name__": f"guide_{page.stem}"}
    bl = blocks(page)
    for k, (info, code, line) in enumerate(bl):
        if info != "python":
            continue
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, f"{page.relative_to(ROOT)}:{line}", "exec"), ns)
        if k + 1 < len(bl) and bl[k + 1][0] == "output":
            want = [s.rstrip() for s in bl[k + 1][1].strip("\n").splitlines()]
            got = [s.rstrip() for s in out.getvalue().strip("\n").splitlines()]
            assert got == want, f"{page.name}:{line}: the block prints\n" + out.getvalue()
