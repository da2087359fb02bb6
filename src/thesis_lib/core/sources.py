"""The library's own sources, read as text: which modules import which, and a hash of each file.

A result computed once and stored (:mod:`thesis_lib.core.references`) depends on the code that computed
it. That code is the module that computes it and every ``thesis_lib`` module it imports, directly or not;
this module finds that set from the sources (every ``import`` statement, at the top of a module or
inside a function; ``if TYPE_CHECKING:`` blocks are for annotations and are left out), without
importing anything, and hashes the files. The layout test reads the same import graph.
"""

from __future__ import annotations

import ast
import hashlib
from functools import cache
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]


def _module_name(path: Path) -> str:
    parts = ("thesis_lib", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@cache
def modules() -> dict[str, Path]:
    """Every module of the package, ``{"thesis_lib.core.sources": path}``, sorted by name."""
    return dict(sorted((_module_name(p), p) for p in PACKAGE.rglob("*.py")))


def _is_type_checking(node: ast.If) -> bool:
    return isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"


def _ours(module: str | None) -> bool:
    return (module or "").startswith("thesis_lib")


def imports(name: str) -> list[tuple[str, bool]]:
    """``(imported thesis_lib module, inside a function?)`` for every import in module ``name``.

    ``from thesis_lib.a import b`` names ``thesis_lib.a.b`` where that is a module, else ``thesis_lib.a``.
    """
    known = modules()
    if name not in known:
        raise ValueError(f"{name!r} is not a module of thesis_lib")
    found: list[tuple[str, bool]] = []

    def visit(node: ast.AST, in_function: bool) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            return
        if isinstance(node, ast.Import):
            found.extend((a.name, in_function) for a in node.names if a.name.startswith("thesis_lib"))
        elif (
            isinstance(node, ast.ImportFrom)
            and node.level == 0
            and (node.module or "").startswith("thesis_lib")
        ):
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.append((sub if sub in known else node.module, in_function))
        inner = in_function or isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)
        for child in ast.iter_child_nodes(node):
            visit(child, inner)

    visit(ast.parse(known[name].read_text()), False)
    return found


def closure(name: str) -> list[str]:
    """Module ``name`` and every ``thesis_lib`` module it imports, directly or through others, sorted."""
    seen, todo = set(), [name]
    while todo:
        module = todo.pop()
        if module in seen:
            continue
        seen.add(module)
        todo.extend(imported for imported, _ in imports(module) if imported in modules())
    return sorted(seen)


def fingerprints(names: list[str]) -> dict[str, str]:
    """``{path inside the package: first 12 hex digits of the file's SHA-256}`` for modules ``names``."""
    known = modules()
    return {
        known[n].relative_to(PACKAGE).as_posix(): hashlib.sha256(known[n].read_bytes()).hexdigest()[:12]
        for n in sorted(names)
    }
