"""One configuration idiom for every Part: a dataclass field that carries its default, its provenance
and its check.

A configuration of this library is a frozen dataclass whose fields are made by :func:`setting`::

    @dataclass(frozen=True)
    class RoomsConfig:
        rows: int = setting(11, "THESIS §6.1", "rows of the grid", integer=True, low=3, high=10_000)

        def __post_init__(self) -> None:
            validate(self)

The provenance tag starts with one of :data:`PROVENANCE`:

- ``THESIS``: the thesis states the value (the section follows);
- ``EXT``: an external source states it (a simulator's documentation, a cited paper);
- ``REC``: a reconstruction where the thesis is silent (the spec section or choice follows);
- ``AMBIG``: a reading of a passage that allows several (the spec's ambiguity id follows).

:func:`validate` checks every field against its rule and raises a ``ValueError`` that names the
field, the value and what is allowed; :func:`provenance_table` gives each chapter its table of
settings with their provenance.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

PROVENANCE: tuple[str, ...] = ("THESIS", "EXT", "REC", "AMBIG")

#: The rule keywords :func:`setting` accepts.
CHECKS = frozenset(
    {
        "choices",
        "boolean",
        "optional",
        "integer",
        "low",
        "high",
        "low_open",
        "high_open",
        "pair",
        "ordered",
        "text",
        "instance",
        "sequence",
        "min_length",
    }
)


def setting(default: Any, provenance: str, doc: str, **check: Any) -> Any:
    """A dataclass field with its default, its provenance tag, its documentation and its check.

    ``check`` takes the keywords of :data:`CHECKS`: ``choices=(...)``; ``boolean=True``;
    ``integer=True`` and/or ``low=``, ``high=`` (closed bounds; ``low_open=True`` / ``high_open=True``
    open them);
    ``pair=True`` (a 2-tuple of such numbers, ``ordered=True`` for lo <= hi); ``optional=True`` (None
    allowed); ``text=True`` (any string); ``instance=cls`` (an instance of ``cls``, e.g. a nested
    configuration); ``sequence=True`` (a tuple, at least ``min_length`` long, whose every item passes
    the other rules). ``dataclasses.MISSING`` as the default makes the field required. A default that is
    a list, dict or set is refused: the configurations are frozen and hashable.
    """
    if provenance.split()[0].rstrip(":") not in PROVENANCE:
        raise ValueError(f"provenance {provenance!r} must start with one of {', '.join(PROVENANCE)}")
    unknown = sorted(set(check) - CHECKS)
    if unknown:
        raise ValueError(f"unknown check {', '.join(unknown)}; checks: {', '.join(sorted(CHECKS))}")
    if isinstance(default, list | dict | set):
        raise ValueError(f"default {default!r} is mutable; use a tuple")
    return dataclasses.field(default=default, metadata={"provenance": provenance, "doc": doc, **check})


def is_int(value: Any) -> bool:
    """An integer that is not a bool (numpy integers included)."""
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def is_number(value: Any, *, integer: bool = False) -> bool:
    """A finite real number that is not a bool (an integer if ``integer``)."""
    if integer:
        return is_int(value)
    return (
        isinstance(value, int | float | np.integer | np.floating)
        and not isinstance(value, bool | np.bool_)
        and math.isfinite(value)
    )


def check_value(name: str, value: Any, rule: Any) -> None:
    """Raise a ``ValueError`` naming ``name`` unless ``value`` satisfies ``rule`` (a field's metadata)."""
    if value is None and rule.get("optional"):
        return
    none = " or None" if rule.get("optional") else ""
    if rule.get("sequence"):
        least = rule.get("min_length", 0)
        if not isinstance(value, tuple) or len(value) < least:
            raise ValueError(f"{name}={value!r} must be a tuple of at least {least} item(s){none}")
        item_rule = {k: v for k, v in rule.items() if k not in ("sequence", "min_length", "optional")}
        for i, item in enumerate(value):
            check_value(f"{name}[{i}]", item, item_rule)
        return
    if "instance" in rule:
        if not isinstance(value, rule["instance"]):
            raise ValueError(f"{name}={value!r} must be a {rule['instance'].__name__}{none}")
        return
    if "choices" in rule:
        if isinstance(value, list | dict | set) or value not in rule["choices"]:
            raise ValueError(
                f"{name}={value!r} is not allowed; choose one of "
                f"{', '.join(map(repr, rule['choices']))}{none}"
            )
        return
    if rule.get("boolean"):
        if not isinstance(value, bool | np.bool_):
            raise ValueError(f"{name}={value!r} must be True or False{none}")
        return
    if rule.get("text"):
        if not isinstance(value, str):
            raise ValueError(f"{name}={value!r} must be a string{none}")
        return
    low, high, integer = rule.get("low", -math.inf), rule.get("high", math.inf), rule.get("integer", False)
    kind = "an integer" if integer else "a number"
    low_open, high_open = rule.get("low_open", False), rule.get("high_open", False)
    bounds = f" in {'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
    bounds = "" if (low, high) == (-math.inf, math.inf) else bounds

    def inside(v: Any) -> bool:
        return (
            is_number(v, integer=integer)
            and (low < v if low_open else low <= v)
            and (v < high if high_open else v <= high)
        )

    if rule.get("pair"):
        ordered = rule.get("ordered", False)
        ok = isinstance(value, tuple) and len(value) == 2 and all(inside(v) for v in value)
        if not ok or (ordered and value[0] > value[1]):
            raise ValueError(
                f"{name}={value!r} must be a pair of {'integers' if integer else 'numbers'}{bounds}"
                f"{' with lo <= hi' if ordered else ''}{none}"
            )
        return
    if not inside(value):
        raise ValueError(f"{name}={value!r} must be {kind}{bounds}{none}")


def validate(config: Any) -> None:
    """Check every :func:`setting` field of the dataclass instance ``config``."""
    for spec in dataclasses.fields(config):
        if "provenance" in spec.metadata:
            check_value(spec.name, getattr(config, spec.name), spec.metadata)


def provenance_table(config: Any) -> list[dict[str, Any]]:
    """One row per :func:`setting` field of ``config`` (an instance): name, value, default,
    provenance, doc."""
    return [
        {
            "name": spec.name,
            "value": getattr(config, spec.name),
            "default": _default(spec),
            "provenance": spec.metadata["provenance"],
            "doc": spec.metadata["doc"],
        }
        for spec in dataclasses.fields(config)
        if "provenance" in spec.metadata
    ]


def _default(spec: dataclasses.Field) -> Any:
    """A field's default, or the string ``"required"`` for a field without one."""
    return "required" if spec.default is dataclasses.MISSING else spec.default


def parameters_docstring(cls: type) -> str:
    """``cls.__doc__`` with a numpydoc *Parameters* section listing every field, its default and
    provenance."""
    lines = ["", "    Parameters", "    ----------"]
    for spec in dataclasses.fields(cls):
        if "provenance" not in spec.metadata:
            continue
        default = "required" if spec.default is dataclasses.MISSING else f"default {spec.default!r}"
        lines.append(f"    {spec.name} : {spec.type}, {default}")
        lines.append(f"        [{spec.metadata['provenance']}] {spec.metadata['doc']}.")
    return (cls.__doc__ or "") + "\n".join(lines) + "\n"
