"""Part III's reference driver (thesis_lib.highway.reference): the rule on hand-built observations, its
checks of bad input, and in the simulator against the do-nothing policy."""

import numpy as np
import pytest

from thesis_lib.highway import deeptraffic as dt
from thesis_lib.highway import reference as ref

ENV = dt.DeepTrafficConfig(observation="compact")  # lanes_side 2: five lanes, the ego's in the middle
L, C = ENV.window_lanes, ENV.lanes_side


def observation(
    free_ahead,
    mph_ahead,
    *,
    alongside=(0,) * 5,
    free_behind=(1,) * 5,
    mph_behind=(40,) * 5,
    ego_mph=60.0,
    mid_change=0.0,
):
    """One compact observation: per lane of the cut-out (left to right) the free patches and the speed
    of the car ahead and behind, and whether a car is alongside; then the ego's speed, lane, gas and
    mid-change flag."""
    row = [*free_ahead, *mph_ahead, *free_behind, *mph_behind, *alongside, ego_mph, 3.0, 1.0, mid_change]
    assert len(row) == ENV.obs_dim
    return np.array(row, dtype=float)


RULE = ref.ReferenceRule(block_mph=70.0, horizon=10, rear_gap=1)
OPEN, SLOW = (20, 80.0), (2, 40.0)


def lanes(*cells):
    return [c[0] for c in cells], [c[1] for c in cells]


@pytest.mark.parametrize(
    "obs, expected",
    [
        (observation(*lanes(SLOW, OPEN, SLOW, SLOW, SLOW)), dt.LEFT),  # blocked: the open lane on the left
        (observation(*lanes(SLOW, SLOW, SLOW, OPEN, SLOW)), dt.RIGHT),
        (observation(*lanes(SLOW, OPEN, OPEN, SLOW, SLOW)), dt.ACCELERATE),  # not blocked: keep going
        (observation(*lanes(SLOW, OPEN, SLOW, SLOW, SLOW), alongside=(0, 1, 0, 0, 0)), dt.ACCELERATE),
        (observation(*lanes(SLOW, (5, 60.0), SLOW, (5, 65.0), SLOW)), dt.RIGHT),  # the faster of two
        (observation(*lanes(SLOW, (5, 35.0), SLOW, (5, 30.0), SLOW)), dt.ACCELERATE),  # both worse
        (observation(*lanes(SLOW, OPEN, SLOW, SLOW, SLOW), mid_change=1.0), dt.NOOP),
        # the target lane's car behind is faster and close: not safe
        (
            observation(*lanes(SLOW, OPEN, SLOW, SLOW, SLOW), free_behind=(0,) * 5, mph_behind=(75,) * 5),
            dt.ACCELERATE,
        ),
        (observation(*lanes(SLOW, OPEN, (2, 75.0), SLOW, SLOW)), dt.ACCELERATE),  # a fast car ahead: no block
    ],
)
def test_the_rule_changes_lane_only_where_its_own_is_blocked_and_another_is_better_and_safe(obs, expected):
    policy = ref.reference_policy(RULE, ENV)
    assert policy(obs[None, :]).tolist() == [expected]


def test_the_rule_acts_on_every_road_of_a_batch_at_once():
    rows = [
        observation(*lanes(SLOW, OPEN, SLOW, SLOW, SLOW)),
        observation(*lanes(SLOW, OPEN, OPEN, SLOW, SLOW)),
    ]
    assert ref.reference_policy(RULE, ENV)(np.stack(rows)).tolist() == [dt.LEFT, dt.ACCELERATE]


def test_bad_input_is_refused_with_its_reason():
    with pytest.raises(ValueError, match="observation='compact'"):
        ref.reference_policy(RULE, dt.DeepTrafficConfig(observation="grid"))
    with pytest.raises(ValueError, match="lanes_side >= 1"):
        ref.reference_policy(RULE, dt.DeepTrafficConfig(observation="compact", lanes_side=0))
    with pytest.raises(ValueError, match="beyond the observation's patches_ahead"):
        ref.reference_policy(ref.ReferenceRule(horizon=30), ENV)
    with pytest.raises(ValueError, match="block_mph"):
        ref.ReferenceRule(block_mph=0.0)
    with pytest.raises(ValueError, match="horizon"):
        ref.ReferenceRule(horizon=2.5)
    with pytest.raises(ValueError, match="shape"):
        ref.reference_policy(RULE, ENV)(np.zeros((2, 7)))


def test_in_the_simulator_the_rule_drives_faster_than_doing_nothing_and_repeats_itself():
    job = ref.ReferenceJob(RULE, ENV, runs=30)
    rule = ref.reference_run(job, ref.SELECTION_SEED)
    noop = dt.evaluate(dt.fixed_policy("noop"), ENV, runs=30, seed=ref.SELECTION_SEED)
    assert rule.median > noop.median + 5.0  # same runs: the lane changes pay
    np.testing.assert_array_equal(rule.runs_mph, ref.reference_run(job, ref.SELECTION_SEED).runs_mph)


def test_the_thresholds_are_chosen_on_selection_runs_by_their_median(monkeypatch):
    grid = {"block_mph": (50.0, 70.0), "horizon": (3, 10), "rear_gap": (0,)}
    choice = ref.choose(ENV, 10, grid)
    assert len(choice.tried) == 4 and choice.rule == choice.tried[int(np.argmax(choice.selection_medians))]
    again = [
        dt.evaluate(ref.reference_policy(r, ENV), ENV, runs=10, seed=ref.SELECTION_SEED).median
        for r in choice.tried
    ]
    np.testing.assert_array_equal(choice.selection_medians, again)


def test_the_command_line_gives_the_reference_driver_with_its_selection_and_both_scores(capsys):
    import json

    from thesis_lib.cli import main

    assert main(["highway", "reference", "--profile", "smoke", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["selection"]["seed"] == ref.SELECTION_SEED
    assert {result["evaluation"]["seed"], result["heldout"]["seed"]}.isdisjoint({ref.SELECTION_SEED})
    assert result["evaluation"]["runs"] == result["heldout"]["runs"] > 0
