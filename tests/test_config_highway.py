"""Part III's configurations on the library's one idiom (:mod:`thesis_lib.core.config`): every field
carries a provenance tag and a check, the defaults validate, and bad values are errors naming the field."""

import dataclasses
import math
import re

import pytest

from thesis_lib.core.config import PROVENANCE, provenance_table, validate
from thesis_lib.highway import clones as highway_clones
from thesis_lib.highway import cross_check
from thesis_lib.highway import deeptraffic as dt
from thesis_lib.highway import experiments as highway
from thesis_lib.rl import dqn

CONFIGS = (
    dt.DeepTrafficConfig,
    highway.ProtocolConfig,
    highway.DQNRunConfig,
    highway.SB3Config,
    highway.TreeFamilyConfig,
    highway_clones.ClonesConfig,
    cross_check.HighwayEnvConfig,
    dqn.DQNConfig,
)
FIELDS = [(cls, spec) for cls in CONFIGS for spec in dataclasses.fields(cls)]
FIELD_IDS = [f"{cls.__name__}.{spec.name}" for cls, spec in FIELDS]


def _kind(tag: str) -> str:
    """THESIS, EXT, REC or AMBIG: the tag's first word (``"REC: the book's choice"`` is REC)."""
    return tag.split()[0].rstrip(":")


@pytest.mark.parametrize("cls, spec", FIELDS, ids=FIELD_IDS)
def test_every_field_carries_a_provenance_tag_and_a_description(cls, spec):
    meta = spec.metadata
    assert "provenance" in meta, f"{cls.__name__}.{spec.name} is not a setting()"
    tag = meta["provenance"]
    assert _kind(tag) in PROVENANCE, tag
    if _kind(tag) in ("THESIS", "AMBIG"):  # the thesis's section, or the spec's ambiguity
        assert len(tag.split()) > 1, f"{cls.__name__}.{spec.name}: {tag!r} names no section"
    assert meta["doc"].strip(), f"{cls.__name__}.{spec.name} has no description"
    assert spec.default is not dataclasses.MISSING


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_the_default_validates_and_has_a_full_provenance_table(cls):
    config = cls()
    validate(config)
    rows = provenance_table(config)
    assert [r["name"] for r in rows] == [f.name for f in dataclasses.fields(cls)]
    assert all(r["value"] == r["default"] for r in rows)
    for row in rows:  # each field's docstring entry names its provenance
        assert f"[{row['provenance']}]" in cls.__doc__


def test_the_provenance_says_what_the_thesis_and_the_game_state():
    tags = {(cls.__name__, spec.name): _kind(spec.metadata["provenance"]) for cls, spec in FIELDS}
    # the captions of Fig 5.5: FQI with extra-trees, the average speed over 500 runs
    assert tags["ProtocolConfig", "regressor"] == tags["ProtocolConfig", "eval_runs"] == "THESIS"
    # the Ch. 5 numbers are lost: the protocol's sizes, gamma and epsilon are reconstructions
    for name in ("gamma", "epsilon", "batch_transitions", "fqi_iterations", "n_trees", "min_samples_split"):
        assert tags["ProtocolConfig", name] == "REC", name
    assert (
        tags["DeepTrafficConfig", "frames_per_run"]
        == tags["DeepTrafficConfig", "frames_per_decision"]
        == "EXT"
    )
    assert tags["DeepTrafficConfig", "lanes_side"] == "REC" and tags["DeepTrafficConfig", "engine"] == "AMBIG"
    assert tags["DQNConfig", "replay"] == "THESIS" and tags["DQNConfig", "batch_size"] == "EXT"
    assert tags["DQNConfig", "hidden"] == "REC"
    assert all(tags["DQNRunConfig", f.name] == "REC" for f in dataclasses.fields(highway.DQNRunConfig))


def _bad_values(meta):
    """Values that the field's rule refuses: of the wrong type, out of its range, an unknown choice."""
    if "choices" in meta:
        return [("unknown choice", "no-such-choice"), ("a list", ["x"])]
    if meta.get("boolean"):
        return [("a string", "yes"), ("a number", 1)]
    if meta.get("text"):
        return [("a number", 3)]
    if "instance" in meta:
        return [("a string", "a config"), ("a dict", {})]
    item = {k: v for k, v in meta.items() if k not in ("sequence", "min_length", "provenance", "doc")}
    if meta.get("sequence"):
        inner = _bad_values(item)
        return [("not a tuple", 7), *((f"an item {label}", (value,)) for label, value in inner)]
    low, high = meta.get("low", -math.inf), meta.get("high", math.inf)
    values = [("a string", "1"), ("a bool", True), ("not finite", math.nan)]
    if math.isfinite(low):
        values.append(("below the range", low if meta.get("low_open") else low - 1))
    if math.isfinite(high):
        values.append(("above the range", high if meta.get("high_open") else high + 1))
    if meta.get("integer"):
        values.append(("not an integer", (low if math.isfinite(low) else 0) + 1.5))
    return values


BAD = [(cls, spec.name, label, value) for cls, spec in FIELDS for label, value in _bad_values(spec.metadata)]


@pytest.mark.parametrize(
    "cls, name, label, value", BAD, ids=[f"{c.__name__}.{n}: {label}" for c, n, label, _ in BAD]
)
def test_a_bad_value_is_an_error_that_names_the_field(cls, name, label, value):
    with pytest.raises(ValueError, match=rf"^{re.escape(name)}\b"):
        cls(**{name: value})


@pytest.mark.parametrize(
    "cls, changes, message",
    [
        # checks stated by hand, apart from the fields' own metadata
        (
            dt.DeepTrafficConfig,
            dict(engine="3.0"),
            r"^engine='3.0' is not allowed; choose one of '2.0', '1.x'$",
        ),
        (dt.DeepTrafficConfig, dict(lanes_side=4), r"^lanes_side=4 must be an integer in \[0, 3\]$"),
        (dt.DeepTrafficConfig, dict(patches_ahead=51), r"^patches_ahead=51"),
        (
            dt.DeepTrafficConfig,
            dict(observation="pixels"),
            r"^observation='pixels' .*'grid', 'relative', 'compact'",
        ),
        (dt.DeepTrafficConfig, dict(other_agents=11), r"^other_agents=11 must be an integer in \[0, 10\]"),
        (dt.DeepTrafficConfig, dict(other_agents=2, engine="1.x"), r"^other_agents=2 needs engine '2.0'"),
        (highway.ProtocolConfig, dict(epsilon=1.5), r"^epsilon=1.5"),
        (highway.ProtocolConfig, dict(gamma=1.0), r"^gamma=1.0 must be a number in \[0.0, 1.0\)"),
        (highway.ProtocolConfig, dict(regressor="random-forest"), r"^regressor=.*'extra-trees'"),
        (highway.ProtocolConfig, dict(batch_transitions=100), r"^batch_transitions must be a multiple of 66"),
        (dt.DeepTrafficConfig, dict(frames_per_run=30), r"^frames_per_run=30 is shorter than one decision"),
        (highway.ProtocolConfig, dict(min_samples_split=1), r"^min_samples_split=1"),
        (highway.DQNRunConfig, dict(dqn="DT-DQN"), r"^dqn='DT-DQN' must be a DQNConfig"),
        (highway.DQNRunConfig, dict(n_envs=0), r"^n_envs=0"),
        (highway.SB3Config, dict(gradient_steps=2.5), r"^gradient_steps=2.5 must be an integer"),
        (highway.TreeFamilyConfig, dict(family="forest"), r"^family='forest' .*'kd-tree'"),
        (highway_clones.ClonesConfig, dict(counts=(2, 11)), r"^counts\[1\]=11"),
        (highway_clones.ClonesConfig, dict(counts=()), r"^counts=\(\) must be a tuple of at least 1"),
        (cross_check.HighwayEnvConfig, dict(gamma=1.0), r"^gamma=1.0 must be a number in \[0.0, 1.0\)"),
        (cross_check.HighwayEnvConfig, dict(env_id=None), r"^env_id=None must be a string"),
        (dqn.DQNConfig, dict(momentum=1.0), r"^momentum=1.0 must be a number in \[0.0, 1.0\)"),
        (dqn.DQNConfig, dict(burnin=200_000), r"^burnin=200000 must be below total_steps=200000"),
        (
            dqn.DQNConfig,
            dict(start_learn_threshold=200_000),
            r"^start_learn_threshold=200000 must be at most",
        ),
        (dqn.DQNConfig, dict(hidden=(100, 0)), r"^hidden\[1\]=0"),
        (dqn.DQNConfig, dict(learning_rate=0.0), r"^learning_rate=0.0"),
    ],
)
def test_bad_settings_are_refused_with_what_is_allowed(cls, changes, message):
    with pytest.raises(ValueError, match=message):
        cls(**changes)


def test_good_values_of_other_types_pass_as_before():
    import numpy as np

    assert dt.DeepTrafficConfig(lanes_side=np.int64(1)).lanes_side == 1  # numpy integers are integers
    assert dqn.DQNConfig(hidden=[32]).hidden == (32,)  # a list of widths becomes a tuple
    assert dqn.DQNConfig(hidden=()).hidden == ()  # no hidden layer: a linear Q-function
    assert dqn.DQNConfig(gamma=1, target_network="soft").gamma == 1
    assert highway.ProtocolConfig(regressor="kd-tree", batch_transitions=66).regressor == "kd-tree"
