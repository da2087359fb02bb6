"""The one configuration idiom (thesis_lib.core.config): fields that carry default, provenance and check."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from thesis_lib.core.config import (
    PROVENANCE,
    check_value,
    is_int,
    is_number,
    parameters_docstring,
    provenance_table,
    setting,
    validate,
)


@dataclasses.dataclass(frozen=True)
class Toy:
    """A configuration for the tests."""

    required: int = setting(
        dataclasses.MISSING, "REC", "a value with no default", integer=True, low=0, high=5
    )
    size: int = setting(3, "THESIS §1.2", "cells per side", integer=True, low=1, high=10)
    rate: float = setting(0.5, "REC: the book's choice", "a rate", low=0.0, high=1.0, low_open=True)
    gamma: float = setting(0.9, "AMBIG A3", "discount", low=0.0, high=1.0, high_open=True)
    kind: str = setting("a", "EXT §2", "a kind", choices=("a", "b"))
    flag: bool = setting(False, "REC", "a switch", boolean=True)
    span: tuple[float, float] = setting(
        (0.0, 1.0), "REC", "a range", pair=True, ordered=True, low=0.0, high=5.0
    )
    limit: float | None = setting(None, "REC", "optional cap", low=0.0, high=9.0, optional=True)
    widths: tuple[int, ...] = setting(
        (4, 2), "THESIS Fig 1", "layer widths", sequence=True, min_length=1, integer=True, low=1, high=100
    )
    name: str = setting("x", "REC", "a label", text=True)

    def __post_init__(self) -> None:
        validate(self)


def toy(**changes) -> Toy:
    return Toy(**{"required": 1, **changes})


def test_the_defaults_validate_and_the_table_lists_every_field():
    rows = provenance_table(toy())
    assert [r["name"] for r in rows] == [f.name for f in dataclasses.fields(Toy)]
    assert {r["provenance"].split()[0].rstrip(":") for r in rows} <= set(PROVENANCE)
    assert rows[0]["default"] == "required" and rows[0]["value"] == 1
    with pytest.raises(TypeError):
        Toy()  # a required field stays required


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"size": 0}, r"size=0 must be an integer in \[1, 10\]"),
        ({"size": 2.0}, "size=2.0 must be an integer"),
        ({"size": True}, "size=True must be an integer"),
        ({"rate": 0.0}, r"rate=0.0 must be a number in \(0.0, 1.0\]"),
        ({"rate": math.nan}, "rate=nan must be a number"),
        ({"gamma": 1.0}, r"gamma=1.0 must be a number in \[0.0, 1.0\)"),
        ({"kind": "c"}, "kind='c' is not allowed; choose one of 'a', 'b'"),
        ({"flag": 1}, "flag=1 must be True or False"),
        ({"span": (2.0, 1.0)}, "span=.* must be a pair of numbers .* with lo <= hi"),
        ({"span": (1.0,)}, "span=.* must be a pair of numbers"),
        ({"limit": -1.0}, "limit=-1.0 must be a number .* or None"),
        ({"widths": ()}, r"widths=\(\) must be a tuple of at least 1 item"),
        ({"widths": (4, 0)}, r"widths\[1\]=0 must be an integer in \[1, 100\]"),
        ({"widths": [4]}, "widths=.* must be a tuple"),
        ({"name": 3}, "name=3 must be a string"),
        ({"required": 9}, "required=9 must be an integer"),
    ],
)
def test_a_bad_value_names_its_field_and_what_is_allowed(changes, message):
    with pytest.raises(ValueError, match=message):
        toy(**changes)


def test_edge_values_and_numpy_numbers_are_accepted():
    toy(size=np.int64(10), rate=1.0, gamma=0.0, span=(5.0, 5.0), limit=9.0, widths=(np.int32(1),))


def test_instance_check():
    with pytest.raises(ValueError, match="must be a Toy"):
        check_value("inner", 3, {"instance": Toy})
    check_value("inner", toy(), {"instance": Toy})


def test_setting_refuses_a_tag_an_unknown_check_and_a_mutable_default():
    with pytest.raises(ValueError, match="provenance 'GUESS' must start with one of THESIS, EXT, REC, AMBIG"):
        setting(1, "GUESS", "x")
    with pytest.raises(ValueError, match="unknown check positive"):
        setting(1, "REC", "x", positive=True)
    with pytest.raises(ValueError, match="mutable"):
        setting([1], "REC", "x")


def test_numbers_and_integers():
    assert is_int(3) and is_int(np.int8(3)) and not is_int(True) and not is_int(3.0)
    assert is_number(2.5) and is_number(np.float32(1)) and not is_number(math.inf) and not is_number("1")
    assert not is_number(False) and is_number(3, integer=True) and not is_number(3.5, integer=True)


def test_the_docstring_lists_each_field_with_its_provenance():
    doc = parameters_docstring(Toy)
    assert "size : int, default 3" in doc and "[THESIS §1.2] cells per side." in doc
    assert "required : int, required" in doc
