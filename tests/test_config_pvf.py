"""The configurations of the Background and of Part I on the core configuration idiom.

Every field of RoomsConfig, GraphConfig, PVFConfig, LSPIConfig, DPConfig and TDConfig is a
:func:`thesis_lib.core.config.setting` with a provenance tag that names its source, the defaults
validate, and a bad value raises a ``ValueError`` that names the field.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from thesis_lib.background.experiments import DPConfig, TDConfig
from thesis_lib.core.config import PROVENANCE, provenance_table, validate
from thesis_lib.pvf import basis, domain, graphs, laplacians
from thesis_lib.pvf.basis import PVFConfig
from thesis_lib.pvf.domain import RoomsConfig
from thesis_lib.pvf.graphs import GraphConfig
from thesis_lib.pvf.lspi import LSPIConfig

CONFIGS = (RoomsConfig, GraphConfig, PVFConfig, LSPIConfig, DPConfig, TDConfig)


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_every_field_is_a_setting_with_a_sourced_provenance_tag(cls):
    fields = dataclasses.fields(cls)
    assert fields
    for spec in fields:
        tag = spec.metadata.get("provenance")
        assert tag is not None, f"{cls.__name__}.{spec.name} has no provenance tag"
        assert tag.split()[0].rstrip(":") in PROVENANCE, f"{cls.__name__}.{spec.name}: {tag!r}"
        # the keyword alone is not enough: a section, an ambiguity id or "the book's choice" follows
        assert len(tag.split()) >= 2, f"{cls.__name__}.{spec.name}: {tag!r} names no source"
        assert spec.metadata.get("doc"), f"{cls.__name__}.{spec.name} has no documentation"


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_the_default_instance_validates_and_its_table_lists_every_field(cls):
    config = cls()
    validate(config)
    rows = provenance_table(config)
    assert [r["name"] for r in rows] == [f.name for f in dataclasses.fields(cls)]
    for row in rows:
        assert row["value"] == row["default"] == getattr(config, row["name"])
    assert "Parameters" in cls.__doc__ and all(f.name in cls.__doc__ for f in dataclasses.fields(cls))


def test_the_tags_record_what_the_thesis_states_and_what_is_reconstructed():
    def tags(cls):
        return {f.name: f.metadata["provenance"] for f in dataclasses.fields(cls)}

    rooms, graph, pvf, lspi = tags(RoomsConfig), tags(GraphConfig), tags(PVFConfig), tags(LSPIConfig)
    for name in ("n_rows", "n_cols", "success", "goal"):
        assert rooms[name].startswith("THESIS"), name
    assert rooms["door_rows"].startswith("REC") and "A2" in rooms["door_rows"]
    assert rooms["p_high"].startswith("REC") and "A15" in rooms["p_high"]
    assert graph["symmetrize"].startswith("AMBIG") and "A7" in graph["symmetrize"]
    assert graph["t"].startswith("REC") and "A6" in graph["t"]
    assert pvf["k"].startswith("THESIS") and lspi["tol"].startswith("THESIS")
    assert lspi["max_iter"].startswith("THESIS") and lspi["ridge"].startswith("REC")
    for cls in (DPConfig, TDConfig):
        assert all("the book's choice" in tag for tag in tags(cls).values()), cls.__name__


BAD_VALUES = [
    (RoomsConfig, "n_rows", "11"),
    (RoomsConfig, "n_rows", 0),
    (RoomsConfig, "n_cols", 30.0),
    (RoomsConfig, "room_width", 2.5),
    (RoomsConfig, "door_rows", 6),
    (RoomsConfig, "door_rows", ("6",)),
    (RoomsConfig, "door_rows", (0,)),
    (RoomsConfig, "goal", (11,)),
    (RoomsConfig, "goal", (11, 31)),
    (RoomsConfig, "goal", ("11", 30)),
    (RoomsConfig, "success", 1.5),
    (RoomsConfig, "success", True),
    (RoomsConfig, "success", math.nan),
    (RoomsConfig, "fail_mode", "bounce"),
    (RoomsConfig, "tilt", "up"),
    (RoomsConfig, "p_low", -0.1),
    (RoomsConfig, "p_high", "0.9"),
    (RoomsConfig, "gamma", 1.0),
    (RoomsConfig, "gamma", -0.5),
    (GraphConfig, "nodes", "pairs"),
    (GraphConfig, "graph", None),
    (GraphConfig, "steps", 1),
    (GraphConfig, "t", 0),
    (GraphConfig, "t", 2.0),
    (GraphConfig, "horizon", -1),
    (GraphConfig, "horizon", True),
    (GraphConfig, "gamma_graph", 1.0),
    (GraphConfig, "gamma_graph", "0.9"),
    (GraphConfig, "epsilon", 0.0),
    (GraphConfig, "epsilon", 1.5),
    (GraphConfig, "symmetrize", "max"),
    (GraphConfig, "goal_in_model", "restart"),
    (GraphConfig, "delta", 0.0),
    (GraphConfig, "delta", math.inf),
    (GraphConfig, "metric", "cosine"),
    (PVFConfig, "graph", "model"),
    (PVFConfig, "graph", None),
    (PVFConfig, "operator", "adjacency"),
    (PVFConfig, "k", 0),
    (PVFConfig, "k", 2.5),
    (PVFConfig, "eta", 0.0),
    (PVFConfig, "eta", 1.5),
    (LSPIConfig, "gamma", 1.0),
    (LSPIConfig, "tol", 0.0),
    (LSPIConfig, "tol", math.inf),
    (LSPIConfig, "max_iter", True),
    (LSPIConfig, "max_iter", 0),
    (LSPIConfig, "ridge", -1e-6),
    (LSPIConfig, "init", "uniform"),
    (LSPIConfig, "tie_break", 3),
    (DPConfig, "n_states", 0),
    (DPConfig, "n_actions", 1.5),
    (DPConfig, "gamma", 1.0),
    (DPConfig, "branching", 0),
    (DPConfig, "branching", 21),
    (DPConfig, "vi_tol", 0.0),
    (DPConfig, "contraction_pairs", 0),
    (TDConfig, "algorithm", "td0"),
    (TDConfig, "episodes", -1),
    (TDConfig, "eval_every", 0),
    (TDConfig, "epsilon_scale", 0.0),
    (TDConfig, "alpha_power", 0.5),
    (TDConfig, "alpha_power", 1.1),
    (TDConfig, "max_steps", 2.0),
    (TDConfig, "layout", ()),
    (TDConfig, "layout", ("...", 3)),
    (TDConfig, "slip", 1.5),
    (TDConfig, "gamma", 1.0),
    (TDConfig, "gamma", None),
]


@pytest.mark.parametrize(
    "cls, name, value", BAD_VALUES, ids=[f"{c.__name__}.{n}={v!r}" for c, n, v in BAD_VALUES]
)
def test_a_bad_value_raises_naming_the_field(cls, name, value):
    with pytest.raises(ValueError, match=rf"\b{re.escape(name)}\b"):
        cls(**{name: value})


@pytest.mark.parametrize(
    "cls, name, allowed",
    [
        (RoomsConfig, "fail_mode", ("'stay'", "'random'")),
        (RoomsConfig, "tilt", ("None", "'towards'", "'against'")),
        (GraphConfig, "steps", ("'one_step'", "'t_step'", "'averaged'", "'discounted'")),
        (PVFConfig, "operator", ("'normalized'", "'random_walk'", "'directed_normalized'")),
        (LSPIConfig, "init", ("'normal'", "'zeros'")),
        (TDConfig, "algorithm", ("'sarsa'", "'q_learning'")),
    ],
)
def test_an_unknown_choice_lists_the_allowed_ones(cls, name, allowed):
    with pytest.raises(ValueError) as error:
        cls(**{name: "no-such-choice"})
    message = str(error.value)
    assert name in message and all(choice in message for choice in allowed), message


def test_the_cross_field_checks_name_both_fields():
    with pytest.raises(ValueError, match="n_cols.*room_width"):
        RoomsConfig(n_cols=25)
    with pytest.raises(ValueError, match="door_rows.*n_rows"):
        RoomsConfig(door_rows=(3, 3))
    with pytest.raises(ValueError, match="fail_mode.*tilt"):
        RoomsConfig(tilt="against", fail_mode="random")
    with pytest.raises(ValueError, match="branching=5.*n_states=4"):
        DPConfig(n_states=4, branching=5)
    with pytest.raises(ValueError, match="nodes must be 'state'"):
        GraphConfig(graph="distance", steps="one_step")
    with pytest.raises(ValueError, match="graph.symmetrize"):
        PVFConfig(GraphConfig(symmetrize="none"), operator="combinatorial")


def test_edge_values_and_numpy_numbers_are_accepted():
    cfg = RoomsConfig(
        n_rows=np.int64(11), door_rows=(), success=np.float64(1.0), gamma=0.0, goal=np.array([8, 27])
    )
    assert cfg.door_rows == () and cfg.goal == (8, 27) and type(cfg.goal[0]) is int
    assert RoomsConfig(door_rows=np.array([5, 7])).door_rows == (5, 7)
    assert all(type(r) is int for r in RoomsConfig(door_rows=(np.int32(4),)).door_rows)
    GraphConfig(epsilon=1.0, gamma_graph=0.0, t=1, horizon=1)
    PVFConfig(k=1, eta=1.0)
    LSPIConfig(ridge=0.0, gamma=0.0)
    DPConfig(n_states=3, branching=3)
    TDConfig(episodes=0, alpha_power=1.0, slip=0.0)


def test_the_local_type_checks_are_gone():
    for module in (domain, graphs, laplacians, basis):
        assert not hasattr(module, "_is_int"), module.__name__
    assert not hasattr(graphs, "_check_choice")
