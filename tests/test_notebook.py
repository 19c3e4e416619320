"""The example notebook runs headless and its last cell shows a playback inline.

The code cells run in order in one namespace, as a kernel would run them; the value of a
cell's last expression is what Jupyter would display (its ``_repr_html_``).
"""

from __future__ import annotations

import ast
import json
from pathlib import Path

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "gait_in_a_notebook.ipynb"


def _run_cell(source: str, namespace: dict) -> object:
    """Run a cell; return the value of its last expression (None if it ends otherwise)."""
    tree = ast.parse(source)
    last = tree.body[-1] if tree.body and isinstance(tree.body[-1], ast.Expr) else None
    if last is not None:
        tree.body = tree.body[:-1]
    exec(compile(tree, NOTEBOOK.name, "exec"), namespace)
    if last is None:
        return None
    return eval(compile(ast.Expression(last.value), NOTEBOOK.name, "eval"), namespace)


def test_example_notebook_shows_a_playback_inline(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cells = json.loads(NOTEBOOK.read_text())["cells"]
    namespace: dict = {"__name__": "notebook"}
    shown = [_run_cell("".join(c["source"]), namespace) for c in cells if c["cell_type"] == "code"]
    assert "verified" in repr(shown[0]), repr(shown[0])  # the result's one line
    inline = shown[-1]._repr_html_()
    assert inline.startswith("<iframe srcdoc=") and "MeshCat.Viewer" in inline
    assert "<script>" not in inline  # the page is escaped inside srcdoc, not in the notebook
    page = (tmp_path / "walk.html").read_text()
    assert "hzdwalk-caption" in page and shown[-1].meta["steps"] == 3
