"""Part II's configurations on the core idiom (:mod:`thesis_lib.core.config`): every field carries a
provenance tag that names its source, every default validates, and a bad value (wrong type, out of
range, unknown choice) raises a ``ValueError`` that names the field."""

import dataclasses
import math
import re

import pytest

from thesis_lib.core.config import PROVENANCE, check_value, provenance_table, setting, validate
from thesis_lib.navigation import ablation, ddpg, deployment, discrete, experiments
from thesis_lib.navigation.env import NavConfig

#: The spec's ambiguities (navigation.md sec. 6): A1 ... A18.
AMBIGUITIES = {f"A{i}" for i in range(1, 19)}
#: What a THESIS tag must point at in the thesis.
THESIS_SOURCE = re.compile(r"§\d|Table \d|eq\. \d|Algorithm \d|Fig\.? \d")


def _instances() -> dict[type, object]:
    """A valid instance of every Part II configuration (the required fields from the smoke profile)."""
    return {
        NavConfig: NavConfig(),
        ddpg.NetConfig: ddpg.NetConfig(),
        ddpg.NoiseConfig: ddpg.NoiseConfig(),
        ddpg.DDPGConfig: ddpg.DDPGConfig(),
        experiments.RunConfig: experiments.run_config("smoke"),
        experiments.SB3Config: experiments.sb3_config("smoke"),
        ablation.EarlyConfig: ablation.early_jobs("smoke")[0][0],
        discrete.DiscreteRunConfig: discrete.run_config("smoke"),
        deployment.DeployConfig: deployment.deploy_config("smoke"),
    }


CONFIGS = list(_instances())


def check_tags(cls: type) -> None:
    """Every field is a setting whose tag starts with THESIS, EXT, REC or AMBIG and names its source."""
    for spec in dataclasses.fields(cls):
        meta = spec.metadata
        assert "provenance" in meta, f"{cls.__name__}.{spec.name} is not a setting"
        tag = meta["provenance"]
        kind = tag.split()[0]
        assert kind in PROVENANCE, f"{cls.__name__}.{spec.name}: tag {tag!r}"
        assert len(tag.split()) >= 2, f"{cls.__name__}.{spec.name}: tag {tag!r} names no source"
        assert meta["doc"].strip(), f"{cls.__name__}.{spec.name} has no description"
        if kind == "THESIS":
            assert THESIS_SOURCE.search(tag), f"{cls.__name__}.{spec.name}: {tag!r} gives no section"
        if kind == "AMBIG":
            ids = set(re.findall(r"\bA\d+\b", tag))
            assert ids and ids <= AMBIGUITIES, f"{cls.__name__}.{spec.name}: {tag!r} gives no ambiguity id"


def check_defaults(cls: type, instance: object) -> None:
    """Each default passes its own rule, the instance validates, and the provenance table has every field."""
    for spec in dataclasses.fields(cls):
        if spec.default is not dataclasses.MISSING:
            check_value(spec.name, spec.default, spec.metadata)
    validate(instance)
    assert [r["name"] for r in provenance_table(instance)] == [f.name for f in dataclasses.fields(cls)]


def bad_values(rule) -> list[object]:
    """Values that ``rule`` (a setting's metadata) must refuse: of the wrong type, out of range, unknown."""
    if rule.get("sequence"):
        low, high = rule.get("low", -math.inf), rule.get("high", math.inf)
        out = [[0.5], "not a tuple", ("x",), (math.nan,)]
        out += [(low - 1,)] if math.isfinite(low) else []
        out += [(high + 1,)] if math.isfinite(high) else []
        return out + ([()] if rule.get("min_length", 0) >= 1 else [])
    if "instance" in rule:
        return [object(), None] if not rule.get("optional") else [object()]
    if "choices" in rule:
        return ["no-such-choice", 3]
    if rule.get("boolean"):
        return [1, "yes"]
    if rule.get("text"):
        return [3, None] if not rule.get("optional") else [3]
    one = [] if rule.get("optional") else [None]
    out = ["x", True, math.nan] + one
    low, high = rule.get("low", -math.inf), rule.get("high", math.inf)
    if rule.get("integer"):
        out.append(1.5)
    if math.isfinite(low):
        out.append(low if rule.get("low_open") else low - 1)
    if math.isfinite(high):
        out.append(high if rule.get("high_open") else high + 1)
    if rule.get("pair"):
        out = [(v, v) for v in out if v is not None] + [(1.0,), (1.0, 2.0, 3.0)] + one
        if rule.get("ordered"):
            out.append((high if math.isfinite(high) else 2.0, low if math.isfinite(low) else 1.0))
    return out


def check_bad_values(cls: type, instance: object) -> None:
    """Every field refuses each of its bad values with a ``ValueError`` naming it (and the choices)."""
    for spec in dataclasses.fields(cls):
        for bad in bad_values(spec.metadata):
            with pytest.raises(ValueError, match=rf"\b{spec.name}\b") as caught:
                dataclasses.replace(instance, **{spec.name: bad})
            if "choices" in spec.metadata:
                assert all(repr(c) in str(caught.value) for c in spec.metadata["choices"]), caught.value


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_every_field_carries_a_provenance_tag_with_its_source(cls):
    check_tags(cls)


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_the_defaults_validate(cls):
    check_defaults(cls, _instances()[cls])


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_bad_values_raise_naming_the_field(cls):
    check_bad_values(cls, _instances()[cls])


def test_the_checks_fail_on_a_config_that_breaks_the_idiom():
    """The three checks above, on configurations that break them, do fail."""

    @dataclasses.dataclass(frozen=True)
    class Untagged:
        size: int = 3

    @dataclasses.dataclass(frozen=True)
    class Unsourced:
        size: int = setting(3, "THESIS", "a size", integer=True, low=1)

    @dataclasses.dataclass(frozen=True)
    class Unchecked:  # no __post_init__: nothing refuses a bad value
        size: int = setting(3, "REC §1", "a size", integer=True, low=1)

    with pytest.raises(AssertionError, match="not a setting"):
        check_tags(Untagged)
    with pytest.raises(AssertionError, match="names no source"):
        check_tags(Unsourced)
    with pytest.raises(ValueError, match="size"):
        check_defaults(Unchecked, Unchecked(size=0))
    with pytest.raises(pytest.fail.Exception):
        check_bad_values(Unchecked, Unchecked())


def test_the_thesis_values_are_tagged_thesis():
    tags = {
        f"{cls.__name__}.{r['name']}": r["provenance"]
        for cls, instance in _instances().items()
        for r in provenance_table(instance)
    }
    for name in ("NoiseConfig.theta", "NoiseConfig.sigma", "NoiseConfig.mu"):
        assert tags[name] == "THESIS Table 5.1"
    for name in (
        "NetConfig.width",
        "NetConfig.branch_width",
        "NetConfig.laser_blocks",
        "NoiseConfig.eps_decay",
        "DDPGConfig.updates_per_step",
    ):
        assert tags[name].startswith("THESIS")
    for name in ("DDPGConfig.actor_lr", "DDPGConfig.critic_lr", "DDPGConfig.gamma", "DDPGConfig.tau"):
        assert tags[name].startswith("EXT") and "A10" in tags[name]  # the missing table of sec. 5.2.5
    assert (
        tags["NoiseConfig.mode"].startswith("AMBIG A4")
        and tags["DDPGConfig.actor_bn_frozen_stats"] == "AMBIG A14"
    )


def test_cross_field_checks_name_both_fields():
    with pytest.raises(ValueError, match=r"warmup=11 must be at most buffer_size=10"):
        ddpg.DDPGConfig(buffer_size=10, warmup=11)
    config = deployment.deploy_config("smoke")
    with pytest.raises(ValueError, match=r"faults\[1\]: fault kind"):
        dataclasses.replace(config, faults=(("nan_fix", 1.0, 2.0), ("unplug", 3.0, 4.0)))
    with pytest.raises(ValueError, match=r"faults\[0\]: fault window"):
        dataclasses.replace(config, faults=(("nan_fix", 2.0, 2.0),))
    with pytest.raises(ValueError, match=r"faults\[0\]=.*must be a \(kind, t_start, t_end\)"):
        dataclasses.replace(config, faults=(("nan_fix", 2.0),))


def test_required_fields_have_no_default():
    """The configurations that a builder makes from a profile keep their required fields."""
    with pytest.raises(TypeError):
        experiments.RunConfig()
    with pytest.raises(TypeError):
        deployment.DeployConfig()
    assert deployment.DeployConfig(profile="smoke").parity_states == 10_000
