"""Grid worlds as finite MDPs: the test bed of the Background chapter (thesis 002 sec. 2.1).

A layout is a tuple of equal-length strings: ``.`` a free cell, ``#`` a wall, ``G`` a goal.
The agent moves up, right, down or left; a move into a wall or off the grid leaves it in place.
With probability ``slip`` the chosen move is replaced by a uniformly random one. Every move from a
non-goal cell costs ``step_reward``; goals are absorbing, zero-reward terminal states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from thesis_lib.rl.tabular import FiniteMDP

ACTIONS: tuple[str, ...] = ("up", "right", "down", "left")
MOVES = np.array([(-1, 0), (0, 1), (1, 0), (0, -1)])

BACKGROUND_LAYOUT: tuple[str, ...] = (
    "......",
    ".##.#.",
    "...#..",
    ".#...#",
    ".#.#..",
    "...#.G",
)


@dataclass(frozen=True, eq=False)
class GridWorld:
    """A grid world: its layout, the MDP it induces, and each state's ``(row, col)`` cell."""

    layout: tuple[str, ...]
    mdp: FiniteMDP
    cells: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.layout), len(self.layout[0])


def grid_world(
    layout: tuple[str, ...] = BACKGROUND_LAYOUT,
    *,
    slip: float = 0.0,
    step_reward: float = -1.0,
    gamma: float = 0.95,
) -> GridWorld:
    """Build the :class:`GridWorld` of ``layout`` (see the module docstring)."""
    if not layout or len({len(row) for row in layout}) != 1:
        raise ValueError("layout must be a non-empty tuple of equal-length strings")
    unknown = set("".join(layout)) - set(".#G")
    if unknown:
        raise ValueError(f"unknown layout characters {sorted(unknown)}; allowed: '.', '#', 'G'")
    if not 0.0 <= slip <= 1.0:
        raise ValueError(f"slip must lie in [0, 1], got {slip}")
    cells = np.array([(r, c) for r, row in enumerate(layout) for c, ch in enumerate(row) if ch != "#"])
    if not any("G" in row for row in layout):
        raise ValueError("layout needs at least one goal 'G'")
    index = {tuple(cell): i for i, cell in enumerate(cells)}
    n_states, n_actions = len(cells), len(ACTIONS)
    terminal = np.array([layout[r][c] == "G" for r, c in cells])

    def successor(state: int, action: int) -> int:
        target = tuple(cells[state] + MOVES[action])
        return index.get(target, state)  # walls and borders are not in the index

    P = np.zeros((n_states, n_actions, n_states))
    R = np.zeros((n_states, n_actions))
    for s in range(n_states):
        if terminal[s]:
            P[s, :, s] = 1.0
            continue
        R[s] = step_reward
        for a in range(n_actions):
            P[s, a, successor(s, a)] += 1.0 - slip
            for b in range(n_actions):
                P[s, a, successor(s, b)] += slip / n_actions
    return GridWorld(layout, FiniteMDP(P=P, R=R, gamma=gamma, terminal=terminal), cells)
