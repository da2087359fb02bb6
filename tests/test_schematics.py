"""The schematic figures of Part II (thesis Figs 3.1, 4.1-4.4): what they draw and the live forward pass."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch

from thesis_lib.core.runner import is_presentation
from thesis_lib.navigation import plots_schematics as schematics


def _count(fig: Figure, kind: type) -> int:
    return sum(isinstance(p, kind) for ax in fig.axes for p in ax.patches)


def _texts(fig: Figure) -> str:
    return "\n".join(t.get_text() for ax in fig.axes for t in ax.texts)


def _check_untitled(fig: Figure) -> None:
    assert fig._suptitle is None
    assert all(ax.get_title() == "" for ax in fig.axes)


def relu(z):
    return np.maximum(z, 0.0)


@pytest.mark.parametrize(
    "draw, boxes, words",
    [
        (schematics.agent_environment, 2, ["Agent", "Environment", "action", "reward", "state", "$r_{t+1}$"]),
        (
            schematics.actor_critic,
            3,
            ["Actor", "Critic", "Environment", "TD error", "reward", "action", "state"],
        ),
        (
            schematics.ddpg_dataflow,
            8,
            [
                "Environment",
                "Replay buffer",
                "Actor",
                "Critic",
                "Target actor",
                "Target critic",
                "critic loss",
                "target",
                "soft update",
                "noise",
                "policy gradient",
                "minibatch",
            ],
        ),
    ],
)
def test_block_diagrams_draw_their_blocks_and_signals(draw, boxes, words):
    fig = draw()
    try:
        assert isinstance(fig, Figure)
        assert _count(fig, FancyBboxPatch) == boxes
        assert _count(fig, FancyArrowPatch) >= 3
        text = _texts(fig)
        for word in words:
            assert word in text, word
        _check_untitled(fig)
    finally:
        plt.close(fig)


def test_ddpg_has_two_soft_updates_and_the_noise_sum():
    fig = schematics.ddpg_dataflow()
    try:
        assert _texts(fig).count("soft update") == 2
        assert _count(fig, Circle) == 1  # the node where the noise is added to mu(s_t)
    finally:
        plt.close(fig)


@pytest.mark.parametrize("sizes", [(3, 4, 4, 1), (2, 1), (5, 3, 2), (18, 8, 2)])
def test_network_draws_one_circle_per_unit_and_every_connection(sizes):
    fig = schematics.network(sizes)
    try:
        assert isinstance(fig, Figure)
        assert _count(fig, Circle) == sum(sizes)
        (ax,) = fig.axes
        assert len(ax.lines) == sum(a * b for a, b in zip(sizes, sizes[1:]))
        _check_untitled(fig)
    finally:
        plt.close(fig)


def test_forward_pass_numbers_match_a_plain_numpy_computation():
    x = np.array([0.5, -1.0, 0.8])
    fig, numbers = schematics.forward_pass((3, 4, 4, 1), x=x, seed=0)
    try:
        assert isinstance(fig, Figure)
        assert _count(fig, Circle) == 3 + 4 + 4 + 1
        w1, w2, w3 = numbers.weights
        b1, b2, b3 = numbers.biases
        assert [w.shape for w in numbers.weights] == [(4, 3), (4, 4), (1, 4)]
        h1 = relu(w1 @ x + b1)
        h2 = relu(w2 @ h1 + b2)
        y = w3 @ h2 + b3  # linear output
        np.testing.assert_allclose(numbers.activations[0], x)
        np.testing.assert_allclose(numbers.pre_activations[0], w1 @ x + b1)
        np.testing.assert_allclose(numbers.activations[1], h1)
        np.testing.assert_allclose(numbers.pre_activations[1], w2 @ h1 + b2)
        np.testing.assert_allclose(numbers.activations[2], h2)
        np.testing.assert_allclose(numbers.pre_activations[2], y)
        np.testing.assert_allclose(numbers.output, y)
        text = _texts(fig)  # the figure shows these numbers
        assert f"out {y[0]:.2f}".replace("-", "\u2212") in text
        for value in h1:
            assert f"out {value:.2f}" in text
    finally:
        plt.close(fig)


def test_forward_pass_is_seeded_and_its_default_input_fits():
    fig_a, a = schematics.forward_pass(seed=3)
    fig_b, b = schematics.forward_pass(seed=3)
    fig_c, c = schematics.forward_pass(seed=4)
    try:
        for wa, wb in zip(a.weights, b.weights):
            np.testing.assert_array_equal(wa, wb)
        np.testing.assert_array_equal(a.output, b.output)
        assert not np.array_equal(a.weights[0], c.weights[0])
        assert a.activations[0].shape == (3,)
        assert a.layer_sizes == (3, 4, 4, 1)
        np.testing.assert_allclose(a.weights[0], np.round(a.weights[0], 2))  # readable by hand
    finally:
        for fig in (fig_a, fig_b, fig_c):
            plt.close(fig)


def test_forward_pass_table_lists_every_unit_and_weight():
    numbers = schematics.compute_forward_pass((3, 4, 4, 1), x=[0.5, -1.0, 0.8])
    table = numbers.table()
    assert len([row for row in table.splitlines() if row.startswith(("input", "hidden", "output"))]) == 12
    assert f"{numbers.output[0]:.2f}" in table.splitlines()[12]
    assert table.count("weights into layer") == 3


def test_forward_pass_numbers_are_frozen():
    numbers = schematics.compute_forward_pass()
    with pytest.raises(AttributeError):
        numbers.weights = ()


@pytest.mark.parametrize("draw", [schematics.network, lambda sizes: schematics.forward_pass(sizes)])
@pytest.mark.parametrize(
    "sizes, message",
    [
        ((3,), "at least 2 layers"),
        ((), "at least 2 layers"),
        ((3, 0, 1), "positive integer"),
        ((3, -2, 1), "positive integer"),
        ((3, 2.5, 1), "positive integer"),
    ],
)
def test_bad_layer_sizes_are_refused(draw, sizes, message):
    with pytest.raises(ValueError, match=message):
        draw(sizes)


@pytest.mark.parametrize("x", [[1.0, 2.0], [1.0, 2.0, 3.0, 4.0], [[1.0, 2.0, 3.0]], [1.0, np.nan, 0.0]])
def test_forward_pass_refuses_a_bad_input(x):
    with pytest.raises(ValueError, match="x must"):
        schematics.forward_pass((3, 4, 4, 1), x=x)


def test_schematics_cannot_change_a_cached_result():
    assert is_presentation("navigation/plots_schematics.py")
    assert not is_presentation("navigation/ddpg.py")
