"""The ladder (issue 19): each rung is the thesis's run with the changes of every rung up to it."""

import dataclasses

import pytest

from thesis_lib.core.profiles import budget
from thesis_lib.navigation import experiments as nav
from thesis_lib.navigation import ladder


def test_each_rung_keeps_every_change_below_it_and_adds_its_own():
    thesis = nav.rung_config("book", nav.RUNGS[0])
    assert thesis == nav.run_config(
        "book", sensor="laser", label="laser"
    )  # the first rung is the thesis's run
    for k, (name, step) in enumerate(nav.LADDER[1:], start=1):
        config = nav.rung_config("book", name)
        assert config.agent.total_steps == budget("navigation", "book")["working_steps"]
        for _, below in nav.LADDER[1 : k + 1]:  # its own change and every one below it
            for part, fields in below.items():
                target = {
                    "env": config.env,
                    "agent": config.agent,
                    "net": config.agent.net,
                    "noise": config.agent.noise,
                }[part]
                for field, value in fields.items():
                    assert getattr(target, field) == value, (name, part, field)


def test_the_working_agent_is_the_top_rung():
    working = nav.rung_config("book", nav.WORKING)
    assert nav.WORKING == nav.RUNGS[-1] == "two updates per step"
    assert working.agent.updates_per_step == 2 and working.agent.td3 and working.env.reward_progress == 10.0
    below = nav.rung_config("book", nav.RUNGS[-2])
    assert dataclasses.replace(below.agent, updates_per_step=2) == working.agent  # one change only
    assert nav.batchable(working)


def test_a_rung_that_is_not_on_the_ladder_is_a_clear_error():
    with pytest.raises(ValueError, match="rung must be one of"):
        nav.rung_config("book", "more seeds")


def test_the_ladder_trains_three_seeds_of_every_rung_but_the_first_at_the_book_profile():
    jobs = ladder.ladder_jobs("book")
    assert {rung for rung, _, _ in jobs} == set(nav.RUNGS)
    for rung in nav.RUNGS[1:]:
        assert len([j for j in jobs if j[0] == rung]) == budget("navigation", "book")["working_seeds"]
