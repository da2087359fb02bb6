"""Every notebook of the book's table of contents executes without error under the smoke profile."""

import jupytext
import pytest
import yaml
from conftest import ROOT
from nbclient import NotebookClient


def toc_files(node) -> list[str]:
    found = []
    if isinstance(node, dict):
        if "file" in node:
            found.append(node["file"])
        for value in node.values():
            found += toc_files(value)
    elif isinstance(node, list):
        for value in node:
            found += toc_files(value)
    return found


TOC = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
NOTEBOOKS = [f for f in [TOC["root"], *toc_files(TOC)] if f.startswith("notebooks/")]


def test_toc_entries_exist_and_every_notebook_is_listed():
    for entry in [TOC["root"], *toc_files(TOC)]:
        assert (ROOT / f"{entry}.md").is_file(), entry
    on_disk = {str(p.relative_to(ROOT).with_suffix("")) for p in (ROOT / "notebooks").rglob("*.md")}
    assert on_disk == set(NOTEBOOKS), "every notebook must be in the book's TOC"


@pytest.mark.slow
@pytest.mark.parametrize("entry", NOTEBOOKS)
def test_notebook_executes(entry):
    path = ROOT / f"{entry}.md"
    notebook = jupytext.read(path)
    client = NotebookClient(
        notebook, timeout=900, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    client.execute()  # raises CellExecutionError on the first failing cell
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert any("image/png" in o.get("data", {}) for o in outputs), "a notebook should draw a figure"
    stderr = [o["text"] for o in outputs if o.get("output_type") == "stream" and o.get("name") == "stderr"]
    assert not stderr, f"{entry} prints to stderr, which the page would show: {stderr}"
