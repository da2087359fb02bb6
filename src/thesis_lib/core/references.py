"""Stored reference runs: results too expensive for the book's build, computed once by the library and
shipped beside it as small JSON files.

A profile's budgets are sized so that the book builds on a 2-core machine. Where a chapter's budget
falls below the protocol it reproduces, the chapter has to show what the reduction changes, measured
against a larger run. A larger run can take an hour, so it is computed once, by the command
``python -m thesis_lib store NAME``, and stored in its Part's folder, ``thesis_lib/<part>/stored/NAME.json``,
with

- ``config``: the configuration it ran, in JSON form (:func:`thesis_lib.core.registry.to_jsonable`);
- ``data``: the numbers the chapter plots;
- ``provenance``: the commit and library fingerprint that computed it, the date, the machine and the
  wall-clock time (and an optional ``note`` on how it was run).

:func:`load` compares the stored configuration with the one the library would run now and raises
:class:`StaleReference` when they differ, so a changed protocol is never set beside an old result
unnoticed; the tests do the same for every stored run. A stored run is labelled as such wherever the
book shows it: the build reads it, it does not repeat it.
"""

from __future__ import annotations

import datetime
import json
import os
import platform
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from thesis_lib.core import registry
from thesis_lib.core.runner import library_fingerprint


class StaleReference(ValueError):
    """A stored run whose configuration is not the one the library would run now (or that is missing)."""


@dataclass(frozen=True)
class StoredRun:
    """A stored reference run, as :func:`load` returns it."""

    name: str
    config: Any
    data: dict[str, Any]
    provenance: dict[str, Any]

    def array(self, *keys: str) -> np.ndarray:
        """``data[keys[0]][keys[1]]...`` as a float array (``None`` read back as NaN)."""
        value: Any = self.data
        for key in keys:
            value = value[key]
        return np.array(value, dtype=float)

    def describe(self) -> str:
        """One line on where the run comes from, for the page that shows it."""
        p = self.provenance
        minutes = p["wall_time_s"] / 60
        note = f" ({p['note']})" if p.get("note") else ""
        return (
            f"stored run `{self.name}`: computed by `{p['command']}` at commit {p['commit']} (library "
            f"{p['library']}) on {p['date']}, {minutes:.0f} min on {p['machine']}{note}; this build read it, "
            "it did not repeat it"
        )


@dataclass(frozen=True)
class StoredSpec:
    """A registered stored run: ``compute()`` returns its data; ``config()`` the configuration it runs."""

    name: str
    notebook: str
    compute: Callable[[], dict[str, Any]]
    config: Callable[[], Any]
    directory: Path


STORED: dict[str, StoredSpec] = {}


def register_stored(name: str, *, notebook: str, config: Callable[[], Any], directory: Path):
    """Decorator registering ``compute() -> data`` as the stored run ``name`` of configuration ``config()``,
    kept in ``directory`` (its Part's ``stored/`` folder)."""

    def decorator(compute: Callable[[], dict[str, Any]]) -> Callable[[], dict[str, Any]]:
        if name in STORED:
            raise ValueError(f"stored run {name!r} is registered twice")
        STORED[name] = StoredSpec(name, notebook, compute, config, directory)
        return compute

    return decorator


def spec(name: str) -> StoredSpec:
    """The registered stored run ``name`` (its module imported); a ``ValueError`` lists the
    registered names."""
    if name not in STORED:
        raise ValueError(f"unknown stored run {name!r}; stored runs: {', '.join(sorted(STORED)) or 'none'}")
    return STORED[name]


def path(name: str, directory: Path | None = None) -> Path:
    """The JSON file of stored run ``name``: in ``directory`` if given, else where it was registered."""
    return (directory or spec(name).directory) / f"{name}.json"


def _commit() -> str:
    root = Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "src"],
            cwd=root,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return f"{head} with uncommitted changes to src/" if dirty else head


def store(name: str, *, directory: Path | None = None) -> Path:
    """Compute the stored run ``name`` with the library as it is and write its JSON file; return the path."""
    stored = spec(name)
    # the commit and library the run starts from: the checkout may move on while it runs
    provenance = {
        "command": f"python -m thesis_lib store {name}",
        "commit": _commit(),
        "library": library_fingerprint(),
    }
    start = time.perf_counter()
    data = stored.compute()
    provenance |= {
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"),
        "machine": f"{os.cpu_count()} CPUs, {platform.machine()}, Python {platform.python_version()}",
        "wall_time_s": round(time.perf_counter() - start, 1),
    }
    target = path(name, directory)
    target.parent.mkdir(parents=True, exist_ok=True)
    record = {
        "name": name,
        "config": registry.to_jsonable(stored.config()),
        "provenance": provenance,
        "data": registry.to_jsonable(data),
    }
    target.write_text(json.dumps(record, indent=1) + "\n")
    return target


def load(name: str, *, directory: Path | None = None) -> StoredRun:
    """The stored run ``name``, checked against the configuration the library would run now.

    Raises :class:`StaleReference` if the file is missing or its configuration differs (naming the
    differing fields and the command that recomputes it).
    """
    stored = spec(name)
    source = path(name, directory)
    command = f"python -m thesis_lib store {name}"
    if not source.is_file():
        raise StaleReference(f"stored run {name!r} is missing ({source}); compute it with `{command}`")
    record = json.loads(source.read_text())
    expected = registry.to_jsonable(stored.config())
    if record["config"] != expected:
        fields = _differences(record["config"], expected)
        raise StaleReference(
            f"stored run {name!r} was computed with another configuration (differs at "
            f"{', '.join(fields[:6])}); recompute it with `{command}`"
        )
    return StoredRun(name, record["config"], record["data"], record["provenance"])


def _differences(stored: Any, expected: Any, prefix: str = "") -> list[str]:
    """The paths (``a.b[2]``) at which two JSON values differ."""
    if isinstance(stored, dict) and isinstance(expected, dict):
        keys = sorted(set(stored) | set(expected))
        return [
            d
            for k in keys
            for d in _differences(stored.get(k), expected.get(k), f"{prefix}.{k}" if prefix else k)
        ]
    if isinstance(stored, list) and isinstance(expected, list) and len(stored) == len(expected):
        return [
            d for i, (s, e) in enumerate(zip(stored, expected)) for d in _differences(s, e, f"{prefix}[{i}]")
        ]
    return [] if stored == expected else [prefix or "(the whole configuration)"]
