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
  wall-clock time (and an optional ``note`` on how it was run), and ``code``: a hash of every module
  the computation uses (the module that registers it and everything it imports, read from the
  sources by :mod:`thesis_lib.core.sources`; presentation modules and this one left out).

:func:`load` refuses a record, with :class:`StaleReference`, when

- the configuration it stores is not the one the library would run now (a changed protocol), or
- one of the modules it was computed with has changed since (changed code, same protocol), unless the
  record was re-validated against that code: ``python -m thesis_lib store NAME --revalidate`` repeats
  the record's stated ``check``, a cheap piece of the computation, and accepts the new code only if
  the piece comes out exactly as stored. Otherwise the record must be re-made (``store NAME``).

The tests load every stored run, so neither kind of staleness can reach a figure unnoticed. A stored
run is labelled as such wherever the book shows it: the build reads it, it does not repeat it.
"""

from __future__ import annotations

import datetime
import json
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from thesis_lib.core import registry, sources
from thesis_lib.core.provenance import commit, machine
from thesis_lib.core.runner import environment_fingerprint, is_presentation, library_fingerprint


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
        again = p.get("revalidated")
        checked = (
            f"; re-validated for the code at commit {again['commit']} on {again['date']}: {again['what']}"
            if again
            else ""
        )
        return (
            f"stored run `{self.name}`: computed by `{p['command']}` at commit {p['commit']} (library "
            f"{p['library']}) on {p['date']}, {minutes:.0f} min on {p['machine']}{note}{checked}; this build "
            "read it, it did not repeat it"
        )


@dataclass(frozen=True)
class StoredSpec:
    """A registered stored run: ``compute()`` returns its data; ``config()`` the configuration it runs."""

    name: str
    notebook: str
    compute: Callable[[], dict[str, Any]]
    config: Callable[[], Any]
    directory: Path
    check: Callable[[], dict[str, Any]] | None = None
    check_doc: str = ""
    module: str | None = None
    read_by: tuple[str, ...] = ("book",)
    unchecked: tuple[str, ...] = ()
    unchecked_why: str = ""

    def code(self) -> dict[str, str]:
        """``{module file: hash}`` of the code the computation uses (see the module docstring): the
        closure of ``module``, by default the module that defines ``compute``."""
        used = [
            m
            for m in sources.closure(self.module or self.compute.__module__)
            if m not in BOOKKEEPING and not is_presentation(_relative(m))
        ]
        return sources.fingerprints(used)


def _relative(module: str) -> str:
    return sources.modules()[module].relative_to(sources.PACKAGE).as_posix()


#: Modules a stored run imports that only record it (this one, and the provenance it writes): they
#: cannot change its data, so they are not part of the code it stands for.
BOOKKEEPING = frozenset({__name__, "thesis_lib.core.provenance"})

STORED: dict[str, StoredSpec] = {}


def register_stored(
    name: str,
    *,
    notebook: str,
    config: Callable[[], Any],
    directory: Path,
    check: Callable[[], dict[str, Any]] | None = None,
    read_by: tuple[str, ...] = ("book",),
    unchecked: tuple[str, ...] = (),
    unchecked_why: str = "",
):
    """Decorator registering ``compute() -> data`` as the stored run ``name`` of configuration ``config()``,
    kept in ``directory`` (its Part's ``stored/`` folder), which the profiles ``read_by`` read instead of
    computing it (the results overview lists it under them).

    ``check() -> piece``, if given, re-computes cheaply a piece of the data: ``piece`` maps some keys of
    ``data``, or paths into it (``"batch_r.mean[0]"``), to the values they must hold (its docstring
    says what it repeats). It lets :func:`revalidate` accept a change of code that leaves the piece as
    it was, except in the modules ``unchecked`` (paths inside the package, ``"navigation/ddpg.py"``):
    code the check does not run, for the reason ``unchecked_why``.
    """
    if unchecked and not unchecked_why:
        raise ValueError(f"stored run {name!r}: say why its check cannot run {unchecked}")

    def decorator(compute: Callable[[], dict[str, Any]]) -> Callable[[], dict[str, Any]]:
        if name in STORED:
            raise ValueError(f"stored run {name!r} is registered twice")
        doc = (check.__doc__ or "").strip().split("\n\n")[0] if check is not None else ""
        STORED[name] = StoredSpec(
            name,
            notebook,
            compute,
            config,
            directory,
            check,
            " ".join(doc.split()),
            read_by=tuple(read_by),
            unchecked=tuple(unchecked),
            unchecked_why=unchecked_why,
        )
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


def store(name: str, *, directory: Path | None = None) -> Path:
    """Compute the stored run ``name`` with the library as it is and write its JSON file; return the path."""
    stored = spec(name)
    # the commit and library the run starts from: the checkout may move on while it runs
    provenance = {
        "command": f"python -m thesis_lib store {name}",
        "commit": commit(),
        "library": library_fingerprint(),
        "environment": environment_fingerprint(),
        "code": stored.code(),
    }
    start = time.perf_counter()
    data = stored.compute()
    provenance |= {
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"),
        "machine": machine(),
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


def _read(name: str, directory: Path | None) -> dict[str, Any]:
    """The record of ``name``, its configuration checked against the one the library would run now."""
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
    return record


def load(name: str, *, directory: Path | None = None) -> StoredRun:
    """The stored run ``name``, checked against the configuration and the code the library has now.

    Raises :class:`StaleReference` if the file is missing, if its configuration differs (naming the
    differing fields), or if a module it was computed with has changed since it was made or last
    re-validated (naming the modules); the message gives the command that mends it.
    """
    stored = spec(name)
    record = _read(name, directory)
    provenance = record["provenance"]
    code = stored.code()
    accepted = [provenance.get("code"), provenance.get("revalidated", {}).get("code")]
    if code not in accepted:
        known = accepted[1] or accepted[0] or {}
        changed = sorted(f for f in set(code) | set(known) if code.get(f) != known.get(f))
        mend = f"re-make it with `python -m thesis_lib store {name}`"
        if stored.check is not None:
            what = stored.check_doc.rstrip(".")
            mend = f"`python -m thesis_lib store {name} --revalidate` ({what}), or {mend}"
        raise StaleReference(
            f"stored run {name!r} was computed with other code: {', '.join(changed) or 'no code record'} "
            f"changed since; {mend}"
        )
    return StoredRun(name, record["config"], record["data"], provenance)


def revalidate(name: str, *, directory: Path | None = None) -> Path:
    """Repeat the stored run's ``check`` and, if its piece comes out exactly as stored, record that the
    code the library has now gives it (``provenance["revalidated"]``); return the file's path.

    Raises :class:`StaleReference` if the run has no check, if its configuration differs, if a module
    its check cannot run (``unchecked``) differs from the code the record was computed with, or if the
    piece differs (naming the keys): then only re-making the record mends it.
    """
    stored = spec(name)
    if stored.check is None:
        raise StaleReference(f"stored run {name!r} has no cheap check; re-make it with `store {name}`")
    record = _read(name, directory)
    made_with, now = record["provenance"].get("code", {}), stored.code()
    moved = [m for m in stored.unchecked if now.get(m) != made_with.get(m)]
    if moved:
        raise StaleReference(
            f"stored run {name!r}: {', '.join(moved)} changed since the record was made, and its check "
            f"cannot run that code ({stored.unchecked_why}); re-make it with "
            f"`python -m thesis_lib store {name}`"
        )
    piece = registry.to_jsonable(stored.check())
    differing = sorted(k for k, v in piece.items() if _at(record["data"], k) != v)
    if differing:
        raise StaleReference(
            f"stored run {name!r}: the re-computed {', '.join(differing)} differ from the stored ones; "
            f"re-make it with `python -m thesis_lib store {name}`"
        )
    record["provenance"]["revalidated"] = {
        "commit": commit(),
        "library": library_fingerprint(),
        "environment": environment_fingerprint(),
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"),
        "code": stored.code(),
        "piece": sorted(piece),
        "what": stored.check_doc,
    }
    target = path(name, directory)
    target.write_text(json.dumps(record, indent=1) + "\n")
    return target


def _at(data: dict[str, Any], key: str) -> Any:
    """``data[key]``, or the value at a path into it: ``"a.b[2]"`` is ``data["a"]["b"][2]`` (None where
    the path leads nowhere)."""
    value: Any = data
    for part in re.findall(r"[^.\[\]]+|\[\d+\]", key):
        if part.startswith("["):
            index = int(part[1:-1])
            if not (isinstance(value, list) and index < len(value)):
                return None
            value = value[index]
        elif isinstance(value, dict) and part in value:
            value = value[part]
        else:
            return None
    return value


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
