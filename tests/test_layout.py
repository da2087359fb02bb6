"""The library's layout: one package per Part over a thin core, with dependencies that run one way.

The import graph is read from the sources (every ``import`` of a ``thesis_lib`` module, at the top of
a module or inside a function; ``if TYPE_CHECKING:`` blocks are for annotations and are left out).
Within a Part, plots and the ledger sit above the experiments, the experiments above the Part's
algorithms and environments; under every Part sit ``rl`` and, lowest, ``core``. A Part may build on
the Background (the chapter every Part's methods start from) but never on another Part.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from thesis_lib.core import sources

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "thesis_lib"
PARTS = ("background", "pvf", "navigation", "highway")
TOP = {"thesis_lib.__main__", "thesis_lib.cli", "thesis_lib.book", "thesis_lib.sphinxext"}
#: Per Part, the modules that run its experiments (one per page that has its own).
EXPERIMENTS = {
    "background": {"experiments"},
    "pvf": {"experiments", "ablation", "scaling"},
    "navigation": {"world", "experiments", "ablation", "discrete", "deployment", "ladder", "agents"},
    "highway": {"experiments", "cross_check", "scale", "clones", "reference"},
}
#: Imports inside a function, each with its reason; any other one fails the test.
DEFERRED = {
    (
        "thesis_lib.navigation.env",
        "thesis_lib.navigation.render",
    ): "env.render() draws with matplotlib, which the env does not import until a frame is drawn",
}


MODULES = sources.modules()
GRAPH = {name: sources.imports(name) for name in MODULES}


def _place(module: str) -> tuple[str, int]:
    """``(package, rank)``: an import may only go to a module of lower or equal rank."""
    if module in TOP:
        return "top", 9
    if module == "thesis_lib":  # the package itself: its version, and nothing else
        return "core", 0
    parts = module.split(".")
    package, leaf = parts[1], parts[-1]
    if package == "core":
        return "core", 0
    if package == "rl":
        return "rl", 1
    assert package in PARTS, f"{module} is in no Part, in neither core nor rl"
    if len(parts) == 2 or leaf == "catalog":
        return package, 2
    if leaf.startswith("plots"):
        return package, 6
    if leaf == "ledger":
        return package, 5
    if leaf in EXPERIMENTS[package]:
        return package, 4
    return package, 3  # the Part's domain: environments, algorithms, renderers, deployment


def test_every_module_has_a_place_in_the_layout():
    for module in MODULES:
        _place(module)
    assert GRAPH["thesis_lib"] == [], "the package's __init__ holds its version only"


def test_dependencies_run_one_way():
    """No import goes up a layer, into another Part (other than the Background), or sideways out of core
    or rl."""
    wrong = []
    for module, imports in GRAPH.items():
        package, rank = _place(module)
        for target, _ in imports:
            target_package, target_rank = _place(target)
            across = (
                package in PARTS and target_package in PARTS and target_package not in (package, "background")
            )
            if (
                target_rank > rank
                or across
                or (package in ("core", "rl") and target_package not in ("core", package))
            ):
                wrong.append(f"{module} -> {target}")
    assert not wrong, "imports against the layout:\n" + "\n".join(wrong)


def test_the_import_graph_has_no_cycle():
    state: dict[str, int] = {}
    stack: list[str] = []

    def walk(module: str) -> list[str] | None:
        state[module] = 1
        stack.append(module)
        for target, _ in GRAPH.get(module, []):
            if state.get(target) == 1:
                return stack[stack.index(target) :] + [target]
            if target not in state and (cycle := walk(target)):
                return cycle
        stack.pop()
        state[module] = 2
        return None

    for module in GRAPH:
        if module not in state:
            cycle = walk(module)
            assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_import_hides_inside_a_function():
    deferred = {(m, t) for m, imports in GRAPH.items() for t, inside in imports if inside}
    assert deferred <= set(DEFERRED), sorted(deferred - set(DEFERRED))


def _modules_loaded_by(code: str) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", code + "\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"],
        capture_output=True,
        text=True,
        check=True,
    )
    return set(json.loads(done.stdout.strip().splitlines()[-1]))


@pytest.mark.parametrize("part", PARTS)
def test_experiments_and_ledgers_import_without_matplotlib(part):
    """Everything below a Part's plots computes; only plots (and the renderer that draws frames) draw."""
    names = [
        m
        for m in MODULES
        if m.startswith(f"thesis_lib.{part}.") and _place(m)[1] < 6 and not m.endswith(".render")
    ]
    loaded = _modules_loaded_by("\n".join(f"import {m}" for m in names))
    assert "matplotlib" not in loaded, f"importing {', '.join(names)} imports matplotlib"


def test_listing_the_figures_imports_no_part():
    """``python -m thesis_lib list`` reads the catalogs only: no torch, pymunk, matplotlib or experiment."""
    loaded = _modules_loaded_by(
        "import sys, contextlib, io, runpy\nsys.argv = ['thesis_lib', 'list']\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n        runpy.run_module('thesis_lib', run_name='__main__')\n"
        "    except SystemExit:\n        pass"
    )
    heavy = {"torch", "pymunk", "matplotlib", "sklearn", "gymnasium", "scipy"} & loaded
    assert not heavy, heavy
    parts = {m for m in loaded if m.startswith("thesis_lib.") and m.split(".")[1] in PARTS}
    assert parts == {f"thesis_lib.{p}" for p in PARTS} | {f"thesis_lib.{p}.catalog" for p in PARTS}, parts


def test_each_part_registers_exactly_the_figures_its_catalog_declares():
    from thesis_lib import book
    from thesis_lib.core import registry

    for part in PARTS:
        declared = {d.id for d in book.CATALOGS[part].FIGURES}
        assert all(i.startswith(f"{part}/") for i in declared)
        before = set(registry.FIGURES)
        __import__(f"thesis_lib.{part}.plots")
        assert set(registry.FIGURES) - before <= declared
        assert {i for i in registry.FIGURES if i.startswith(f"{part}/")} == declared, part


def test_every_notebook_draws_its_figures_through_the_registry():
    """Each declared id is drawn with ``book.draw(id)`` in the notebook its catalog names, and no notebook
    calls a plotting function itself: the book and ``python -m thesis_lib reproduce`` draw alike."""
    from thesis_lib import book

    root = PACKAGE.parents[1]
    for id in book.figure_ids():
        notebook = book.declared(id).notebook
        assert f'book.draw("{id}")' in (root / notebook).read_text(), f"{id} is not drawn in {notebook}"
    direct = [
        f"{p.relative_to(root)}: {line.strip()}"
        for p in sorted((root / "notebooks").rglob("*.md"))
        for line in p.read_text().splitlines()
        if ".plot_" in line and not line.lstrip().startswith("#")
    ]
    assert not direct, "\n".join(direct)
