"""The three-rooms grid world of thesis 000 (Ferrante 2007, sec. 6.1, Fig. 6.1), Part I's domain.

:class:`RoomsConfig` and :func:`three_rooms` build it as a finite MDP; the module also holds the
goal-transfer settings (sec. 6.2), the tilted domains (sec. 6.3.1), the chain graph of Fig. 3.1,
vectorised random-walk sample collection (:func:`random_walk`) and the gymnasium environment
``thesis_lib/ThreeRooms-v0``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar

import gymnasium as gym
import numpy as np

from thesis_lib.core.config import is_int, parameters_docstring, setting, validate
from thesis_lib.core.seeding import SeedLike, make_rng
from thesis_lib.rl.tabular import FiniteMDP

# Conventions (spec sec. 1, A1): cells are 1-indexed ``(row, col)``; row 1 is north (top), row ``n_rows``
# south, col 1 west, col ``n_cols`` east, so the base goal (11, 30) is the south-east
# corner. The linear state index is ``s = (row - 1) * n_cols + (col - 1)``. Walls are *thin*: they
# lie on the edges between two cells, never on cells, so every one of the 11 x 30 cells is a state.

THREE_ROOMS_ACTIONS: tuple[str, ...] = ("north", "south", "west", "east")
"""The actions of thesis 000 (sec. 6.1), in the order whose lowest index wins LSPI's ties (spec sec. 2.2)."""

THREE_ROOMS_MOVES = np.array([(-1, 0), (1, 0), (0, -1), (0, 1)])
"""``(d_row, d_col)`` of each of :data:`THREE_ROOMS_ACTIONS` (north is row - 1, east is col + 1)."""

NORTH, SOUTH, WEST, EAST = range(4)

FAIL_MODES: tuple[str, ...] = ("stay", "random")
TILTS: tuple[str | None, ...] = (None, "towards", "against")

_TILT_FAVOURED = {"towards": (SOUTH, EAST), "against": (NORTH, WEST)}
_TILT_FAIL_MOVE = {"towards": EAST, "against": WEST}

GOAL_TRANSFER_SETTINGS: dict[int, tuple[tuple[int, int], tuple[tuple[int, int], ...]]] = {
    1: ((11, 30), ((11, 1),)),
    2: ((11, 30), ((6, 30),)),
    3: ((11, 21), ((11, 20),)),
    4: ((11, 30), ((8, 27),)),
    5: ((8, 27), tuple((r, c) for r in (7, 8, 9) for c in (26, 27, 28))),
}
"""Goal-transfer settings of thesis 000 sec. 6.2 (Figs 6.18-6.20): ``setting -> (source goal, target goals)``.

Setting 3 ("behind a wall" -> "the other side") has no coordinates in the thesis: (11, 21) -> (11, 20)
is a reconstructed guess ([R guess], spec sec. 3.2, A14). Setting 5 (1-n) includes the source itself.
"""


def _as_tuple(config: object, name: str) -> None:
    """Turn a list (or any other non-string iterable) given for the tuple field ``name`` into a tuple.

    ``RoomsConfig(door_rows=[5, 7], goal=[8, 27])`` has always been accepted; :func:`validate` then
    checks the tuple. A value that is not iterable is left for :func:`validate` to refuse.
    """
    value = getattr(config, name)
    if not isinstance(value, tuple | str):
        try:
            object.__setattr__(config, name, tuple(value))
        except TypeError:
            pass


@dataclass(frozen=True)
class RoomsConfig:
    """Configuration of the three-rooms gridworld (thesis 000 sec. 6.1; spec sec. 3.1-3.3).

    The thesis states the grid (three rooms of 10 x 11 cells, 330 states), the four actions, the
    success probability 0.9 with "remains in the same state" on failure, the reward 1 at the goal
    (11, 30) and gamma = 0.9. Everything else is reconstructed (REC, spec sec. 3.1, 3.3, A2, A15, A23).

    A thin wall runs between columns ``k * room_width`` and ``k * room_width + 1`` for every
    ``k = 1 .. n_cols / room_width - 1`` (walls 10|11 and 20|21), with a one-cell gap at every row of
    ``door_rows``. A tilted domain (sec. 6.3.1, Fig. 6.36): ``"towards"`` -- south and east succeed
    with ``p_high``, north and west with ``p_low``, and a failed action moves the agent one cell east;
    ``"against"`` -- north and west succeed with ``p_high``, south and east with ``p_low``, failure
    moves west. A blocked move (success or failure) leaves the agent in place. The directions are
    compass directions, named after the base goal (11, 30); they do not follow a moved goal. A tilt
    fixes the failure direction, so it cannot be combined with ``fail_mode="random"``.

    Bad values raise ``ValueError`` naming the field and what it allows. Each field's provenance is
    listed below and in :func:`thesis_lib.core.config.provenance_table`.
    """

    n_rows: int = setting(
        11, "THESIS §6.1", "rows of the grid (the goal (11, 30); 330 states)", integer=True, low=1
    )
    n_cols: int = setting(
        30,
        "THESIS §6.1",
        "columns of the grid, a multiple of room_width (three rooms side by side)",
        integer=True,
        low=1,
    )
    room_width: int = setting(
        10,
        "THESIS §6.1",
        "columns per room (rooms of 10 x 11 cells; the walls between them are thin, spec §3.1)",
        integer=True,
        low=1,
    )
    door_rows: tuple[int, ...] = setting(
        (6,),
        "REC A2",
        "1-indexed rows, distinct and in [1, n_rows], where every wall has a one-cell door "
        "(Fig. 6.1 is missing; row 6 is mirror-symmetric and fits the reported optima)",
        sequence=True,
        integer=True,
        low=1,
    )
    goal: tuple[int, int] = setting(
        (11, 30),
        "THESIS §6.1.1",
        '1-indexed (row, col) of the goal inside the grid ("angle in (11, 30)")',
        pair=True,
        integer=True,
        low=1,
    )
    success: float = setting(
        0.9, "THESIS §6.1", "probability that the intended move happens (flat domain only)", low=0.0, high=1.0
    )
    fail_mode: str = setting(
        "stay",
        "THESIS §6.1 / AMBIG A23",
        'on failure "stay" ("remains in the same state") or '
        '"random": a move in a uniformly random direction, possibly the intended one (a switch)',
        choices=FAIL_MODES,
    )
    tilt: str | None = setting(
        None,
        "THESIS §6.3.1 / REC A15",
        'None: the flat domain; "towards" or "against" the goal: the '
        "tilted sources of Fig. 6.36 (favoured actions succeed with p_high, failure moves east or west)",
        choices=TILTS,
    )
    p_high: float = setting(
        0.9, "REC A15", "success probability of the favoured actions of a tilted domain", low=0.0, high=1.0
    )
    p_low: float = setting(
        0.7, "REC A15", "success probability of the unfavoured actions of a tilted domain", low=0.0, high=1.0
    )
    gamma: float = setting(
        0.9,
        "THESIS §6.1.1 / REC §3.1",
        "discount factor in [0, 1) of the learning MDP: value iteration (THESIS) and LSPI (REC)",
        low=0.0,
        high=1.0,
        high_open=True,
    )

    def __post_init__(self) -> None:
        _as_tuple(self, "door_rows")
        _as_tuple(self, "goal")
        validate(self)
        if self.n_cols % self.room_width:
            raise ValueError(
                f"n_cols must be a multiple of room_width; got n_cols={self.n_cols}, "
                f"room_width={self.room_width}"
            )
        if any(r > self.n_rows for r in self.door_rows) or len(set(self.door_rows)) != len(self.door_rows):
            raise ValueError(
                f"door_rows must hold distinct rows in [1, n_rows={self.n_rows}], got {self.door_rows!r}"
            )
        object.__setattr__(self, "door_rows", tuple(int(r) for r in self.door_rows))
        row, col = self.goal
        if row > self.n_rows or col > self.n_cols:
            raise ValueError(
                f"goal must be a 1-indexed (row, col) inside the {self.n_rows} x {self.n_cols} grid "
                f"(n_rows x n_cols), got {self.goal!r}"
            )
        object.__setattr__(self, "goal", (int(row), int(col)))
        if self.tilt is not None and self.fail_mode != "stay":
            raise ValueError(
                f"fail_mode must be 'stay' when tilt={self.tilt!r}: a tilted domain fails in its own "
                f"direction"
            )

    @property
    def n_states(self) -> int:
        return self.n_rows * self.n_cols

    @property
    def n_rooms(self) -> int:
        return self.n_cols // self.room_width


RoomsConfig.__doc__ = parameters_docstring(RoomsConfig)


def state_index(config: RoomsConfig, cell: tuple[int, int]) -> int:
    """The linear index ``(row - 1) * n_cols + (col - 1)`` of the 1-indexed ``cell = (row, col)``."""
    row, col = cell
    if not (1 <= row <= config.n_rows and 1 <= col <= config.n_cols):
        raise ValueError(f"cell {cell!r} is outside the {config.n_rows} x {config.n_cols} grid")
    return int((row - 1) * config.n_cols + (col - 1))


def cell_of(config: RoomsConfig, s: int) -> tuple[int, int]:
    """The 1-indexed ``(row, col)`` of the linear state index ``s`` (inverse of :func:`state_index`)."""
    if not 0 <= s < config.n_states:
        raise ValueError(f"state {s!r} is outside [0, {config.n_states})")
    row, col = divmod(int(s), config.n_cols)
    return row + 1, col + 1


def _blocked_moves(config: RoomsConfig, cells: np.ndarray) -> np.ndarray:
    """``(S, 4)``: the move of each action hits the outer border or a thin wall (doors excepted)."""
    rows, cols = cells[:, 0], cells[:, 1]
    in_door = np.isin(rows, config.door_rows)
    w = config.room_width
    blocked = np.zeros((len(cells), 4), dtype=bool)
    blocked[:, NORTH] = rows == 1
    blocked[:, SOUTH] = rows == config.n_rows
    blocked[:, EAST] = (cols == config.n_cols) | ((cols % w == 0) & ~in_door)
    blocked[:, WEST] = (cols == 1) | (((cols - 1) % w == 0) & ~in_door)
    return blocked


def _rooms_dynamics(config: RoomsConfig, blocked: np.ndarray) -> np.ndarray:
    """``P[s, a, s']`` with the goal an ordinary cell (spec sec. 3.1 "Dynamics", sec. 3.3)."""
    S, A = config.n_states, len(THREE_ROOMS_ACTIONS)
    shift = THREE_ROOMS_MOVES[:, 0] * config.n_cols + THREE_ROOMS_MOVES[:, 1]
    states = np.arange(S)
    successor = np.where(blocked, states[:, None], states[:, None] + shift[None, :])  # (S, A)
    P = np.zeros((S, A, S))
    if config.tilt is None:
        success = np.full(A, config.success)
    else:
        success = np.array(
            [config.p_high if a in _TILT_FAVOURED[config.tilt] else config.p_low for a in range(A)]
        )
    for a in range(A):
        P[states, a, successor[:, a]] += success[a]
        failure = 1.0 - success[a]
        if config.tilt is not None:
            P[states, a, successor[:, _TILT_FAIL_MOVE[config.tilt]]] += failure
        elif config.fail_mode == "random":
            for b in range(A):
                P[states, a, successor[:, b]] += failure / A
        else:
            P[states, a, states] += failure
    return P


@dataclass(frozen=True, eq=False)
class ThreeRooms:
    """The three-rooms gridworld of thesis 000 (sec. 6.1, Fig. 6.1), built by :func:`three_rooms`.

    Attributes
    ----------
    config
        The :class:`RoomsConfig` it was built from.
    cells
        ``(S, 2)`` int array, the 1-indexed ``(row, col)`` of each state.
    blocked
        ``(S, 4)`` bool, ``blocked[s, a]``: the move of action ``a`` from ``s`` hits the outer border
        or a thin wall.
    dynamics
        ``(S, A, S)`` transition model with the goal an **ordinary** cell (the agent can walk out of it).
        Random-walk sample collection uses it, so that the estimated model and the domain PVFs do not
        depend on the goal ([R], spec A11).
    goal_state
        Linear index of the goal.
    mdp
        The :class:`~thesis_lib.rl.tabular.FiniteMDP` for learning and evaluation: the same
        dynamics with the goal absorbing and terminal, ``R[s, a]`` = the probability of *entering* the
        goal from ``s`` with ``a`` (reward +1 on the entering transition, [R] spec sec. 3.1, A3),
        ``R = 0`` at the goal, ``gamma`` from the config, ``mu`` uniform over the non-goal states.
    """

    config: RoomsConfig
    cells: np.ndarray
    blocked: np.ndarray
    dynamics: np.ndarray
    goal_state: int
    mdp: FiniteMDP

    @property
    def n_states(self) -> int:
        return self.config.n_states

    @property
    def n_actions(self) -> int:
        return len(THREE_ROOMS_ACTIONS)

    @property
    def shape(self) -> tuple[int, int]:
        return self.config.n_rows, self.config.n_cols

    @property
    def non_goal_states(self) -> np.ndarray:
        """The states other than the goal: the start states of collection and evaluation ([R], A16)."""
        return np.flatnonzero(np.arange(self.n_states) != self.goal_state)

    def state_index(self, cell: tuple[int, int]) -> int:
        """See :func:`state_index`."""
        return state_index(self.config, cell)

    def cell_of(self, s: int) -> tuple[int, int]:
        """See :func:`cell_of`."""
        return cell_of(self.config, s)

    def to_grid(self, values: np.ndarray) -> np.ndarray:
        """An ``(S,)`` array as an ``(n_rows, n_cols)`` grid, row 1 first (``grid[row - 1, col - 1]``)."""
        values = np.asarray(values)
        if values.shape[0] != self.n_states:
            raise ValueError(f"values must have {self.n_states} entries along axis 0, got {values.shape}")
        return values.reshape(self.shape + values.shape[1:])

    def wall_segments(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """The interior thin walls, doors excluded, as line segments ``((x0, y0), (x1, y1))``.

        Coordinates are cell edges: ``x`` in ``0 .. n_cols`` (cell column ``col`` spans
        ``[col - 1, col]``), ``y`` in ``0 .. n_rows`` (row ``row`` spans ``[row - 1, row]``). Drawn with
        ``origin='lower'`` (y up), row 11 is at the top, as in the thesis's figures (spec A1); with
        ``origin='upper'`` row 1 is at the top. Contiguous wall cells are merged into one segment.
        """
        cfg = self.config
        segments: list[tuple[tuple[float, float], tuple[float, float]]] = []
        for k in range(1, cfg.n_rooms):
            x = float(k * cfg.room_width)
            start = None
            for row in range(1, cfg.n_rows + 2):
                wall_here = row <= cfg.n_rows and row not in cfg.door_rows
                if wall_here and start is None:
                    start = row
                elif not wall_here and start is not None:
                    segments.append(((x, float(start - 1)), (x, float(row - 1))))
                    start = None
        return segments


def three_rooms(config: RoomsConfig = RoomsConfig(), **fields: object) -> ThreeRooms:
    """Build the three-rooms gridworld of thesis 000 (sec. 6.1, Fig. 6.1; spec sec. 3.1-3.3).

    Parameters
    ----------
    config
        The :class:`RoomsConfig`; default the base task (goal (11, 30), doors at row 6 [R]).
    **fields
        Overrides of ``config``'s fields, e.g. ``three_rooms(goal=(8, 27))`` or
        ``three_rooms(tilt="against")`` (applied with :func:`dataclasses.replace`).

    Returns
    -------
    ThreeRooms
        The domain: cells, blocked moves, the goal-ordinary ``dynamics`` used for sample collection
        and the goal-terminal learning ``mdp`` (+1 on entering the goal; [R], spec A3, A11).
    """
    if fields:
        config = replace(config, **fields)
    cells = np.array([(r, c) for r in range(1, config.n_rows + 1) for c in range(1, config.n_cols + 1)])
    blocked = _blocked_moves(config, cells)
    dynamics = _rooms_dynamics(config, blocked)
    goal = state_index(config, config.goal)
    P = dynamics.copy()
    P[goal] = 0.0
    P[goal, :, goal] = 1.0
    R = dynamics[:, :, goal].copy()
    R[goal] = 0.0
    terminal = np.zeros(config.n_states, dtype=bool)
    terminal[goal] = True
    mdp = FiniteMDP(P=P, R=R, gamma=config.gamma, terminal=terminal)
    for array in (cells, blocked, dynamics):
        array.setflags(write=False)
    return ThreeRooms(config, cells, blocked, dynamics, goal, mdp)


def chain_adjacency(n: int = 50, *, sparse: bool = False) -> np.ndarray:
    """The adjacency matrix of the ``n``-vertex path graph (thesis 000 Fig. 3.1, sec. 3.2.2; spec sec. 3.4).

    Vertex ``i`` is joined to ``i + 1`` with weight 1; the matrix is symmetric with a zero diagonal.
    Its combinatorial-Laplacian eigenvectors are discrete cosine modes. ``n = 50`` is [R].
    Returns a dense array, or a ``scipy.sparse`` CSR array when ``sparse=True``.
    """
    if not is_int(n) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    off = np.ones(n - 1)
    if sparse:
        import scipy.sparse

        return scipy.sparse.diags_array([off, off], offsets=[-1, 1], shape=(n, n), format="csr")
    return np.diag(off, 1) + np.diag(off, -1)


# --- sample collection ------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Samples:
    """Transitions ``(s, a, r, s')`` with ``terminal = (s' is the goal)``, all of one length.

    From :func:`random_walk`, episode-major: episode ``e``'s steps are entries ``e*steps .. (e+1)*steps-1``,
    and ``goal_state`` is the goal of the domain they were collected in (``None`` when unknown).
    """

    s: np.ndarray
    a: np.ndarray
    r: np.ndarray
    s_next: np.ndarray
    terminal: np.ndarray
    goal_state: int | None = None

    def __post_init__(self) -> None:
        n = len(self.s)
        for name in ("a", "r", "s_next", "terminal"):
            if len(getattr(self, name)) != n:
                raise ValueError(
                    f"every field of Samples must have length {n}; {name} has {len(getattr(self, name))}"
                )

    def __len__(self) -> int:
        return len(self.s)

    def subset(self, mask: np.ndarray) -> Samples:
        """The samples where ``mask`` (a bool array or index array) selects."""
        return Samples(
            self.s[mask], self.a[mask], self.r[mask], self.s_next[mask], self.terminal[mask], self.goal_state
        )

    def for_lspi(self, goal_state: int | None = None) -> Samples:
        """The LSPI sample set: transitions that *start* at the goal are dropped ([R], spec A3, A11).

        Transitions entering the goal stay, with ``terminal`` True (LSTD-Q zeroes their next-state
        term). ``goal_state`` defaults to the samples' own ``goal_state``, else to the states that some
        sample enters as ``terminal``.
        """
        if goal_state is None:
            goal_state = self.goal_state
        goals = np.unique(self.s_next[self.terminal]) if goal_state is None else np.array([goal_state])
        return self.subset(~np.isin(self.s, goals))


def _compact_cumulative(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each ``(s, a)``: its successors (padded) and their cumulative probabilities (padded with 1)."""
    S, A, _ = P.shape
    support = P > 0
    width = max(int(support.sum(axis=2).max()), 1)
    successors = np.zeros((S, A, width), dtype=np.int64)
    cumulative = np.ones((S, A, width))
    for s in range(S):
        for a in range(A):
            nz = np.flatnonzero(support[s, a])
            successors[s, a, : len(nz)] = nz
            successors[s, a, len(nz) :] = nz[-1]
            cumulative[s, a, : len(nz)] = np.cumsum(P[s, a, nz])
    cumulative[:, :, -1] = 1.0  # guard against rounding: the last successor takes the remainder
    return successors, cumulative


def _draw(cumulative: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Per row, the first index whose cumulative probability exceeds ``u`` (inverse-CDF sampling)."""
    return np.minimum((u[:, None] >= cumulative).sum(axis=1), cumulative.shape[1] - 1)


def random_walk(
    domain: ThreeRooms,
    episodes: int,
    steps: int,
    seed: SeedLike,
    *,
    policy: np.ndarray | None = None,
) -> Samples:
    """CollectRandomWalk(E, N) of thesis 000 (Ch. 5, Algs 7-13 step 1; spec sec. 2.8), vectorised.

    Each of ``episodes`` episodes starts in a uniformly random non-goal state ([R], A16) and takes
    ``steps`` actions, uniformly random or drawn from ``policy``; the next state follows
    ``domain.dynamics``, in which the goal is an ordinary cell: the walk passes through the goal and
    never stops early ([R], A11, A28), so there are exactly ``episodes * steps`` samples.
    ``r = 1`` on a transition that enters the goal from another state, else 0; ``terminal`` marks
    ``s' == goal``. Use :meth:`Samples.for_lspi` to drop the transitions that leave the goal.

    Parameters
    ----------
    domain
        The :class:`ThreeRooms` domain.
    episodes, steps
        E and N (1000 x 150 in sec. 6.1-6.2; 10000 x 15 and 150000 x 1 in sec. 6.3).
    seed
        Seed or Generator; the same seed gives identical arrays.
    policy
        Optional behaviour policy: ``(S, A)`` row-stochastic, or ``(S,)`` deterministic actions.

    Returns
    -------
    Samples
        Episode-major arrays of length ``episodes * steps``.
    """
    if not is_int(episodes) or not is_int(steps) or episodes < 0 or steps < 0:
        raise ValueError(f"episodes and steps must be non-negative integers, got {episodes!r}, {steps!r}")
    S, A = domain.n_states, domain.n_actions
    rng = make_rng(seed)
    action_cumulative = None
    if policy is not None:
        policy = np.asarray(policy)
        if policy.shape == (S,) and np.issubdtype(policy.dtype, np.integer):
            if policy.min() < 0 or policy.max() >= A:
                raise ValueError(f"a deterministic policy must hold actions in [0, {A})")
            policy = np.eye(A)[policy]
        if policy.shape != (S, A) or np.any(policy < 0) or not np.allclose(policy.sum(axis=1), 1.0):
            raise ValueError(f"policy must be an ({S}, {A}) row-stochastic array or ({S},) actions")
        action_cumulative = np.cumsum(policy, axis=1)
        action_cumulative[:, -1] = 1.0
    successors, cumulative = _compact_cumulative(domain.dynamics)
    s_all = np.empty((steps, episodes), dtype=np.int64)
    a_all = np.empty((steps, episodes), dtype=np.int64)
    s_next_all = np.empty((steps, episodes), dtype=np.int64)
    s = rng.choice(domain.non_goal_states, size=episodes)
    for t in range(steps):
        if action_cumulative is None:
            a = rng.integers(A, size=episodes)
        else:
            a = _draw(action_cumulative[s], rng.random(episodes))
        k = _draw(cumulative[s, a], rng.random(episodes))
        s_next = successors[s, a, k]
        s_all[t], a_all[t], s_next_all[t] = s, a, s_next
        s = s_next
    s_flat, a_flat, s_next_flat = (x.T.ravel() for x in (s_all, a_all, s_next_all))
    terminal = s_next_flat == domain.goal_state
    r = (terminal & (s_flat != domain.goal_state)).astype(float)
    return Samples(s_flat, a_flat, r, s_next_flat, terminal, int(domain.goal_state))


# --- gymnasium environment --------------------------------------------------------------------------

THREE_ROOMS_ENV_ID = "thesis_lib/ThreeRooms-v0"


class ThreeRoomsEnv(gym.Env):
    """The three-rooms gridworld (thesis 000 sec. 6.1) as a gymnasium environment.

    Observations are the linear state index (``Discrete(S)``), actions :data:`THREE_ROOMS_ACTIONS`
    (``Discrete(4)``). Episodes start uniformly over the non-goal cells ([R], A16); a step follows the
    learning MDP (``ThreeRooms.mdp``): entering the goal gives reward 1 and ends the episode
    (``terminated``, [R] A3); after ``max_episode_steps`` steps it is ``truncated``.
    ``render_mode="rgb_array"`` draws the grid with north (row 1) at the top: white cells, black
    thin walls, a green goal and a red agent.

    Parameters
    ----------
    max_episode_steps
        Truncation length (default 1000, the evaluation cap H_eval of spec sec. 3.5). Note that
        ``gym.make(..., max_episode_steps=n)`` does not reach this argument: gymnasium consumes it
        and adds its own ``TimeLimit(n)`` wrapper, which truncates the same way.
    render_mode
        ``None`` or ``"rgb_array"``.
    **config
        Fields of :class:`RoomsConfig` (e.g. ``goal=(8, 27)``, ``tilt="towards"``).
    """

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 4}
    CELL_PIXELS = 8

    def __init__(
        self, *, max_episode_steps: int = 1000, render_mode: str | None = None, **config: object
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} is not allowed; choose None or 'rgb_array'")
        if not is_int(max_episode_steps) or max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be a positive integer, got {max_episode_steps!r}")
        self.domain = three_rooms(RoomsConfig(**config))  # type: ignore[arg-type]
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.observation_space = gym.spaces.Discrete(self.domain.n_states)
        self.action_space = gym.spaces.Discrete(self.domain.n_actions)
        self._state: int | None = None
        self._elapsed = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._state = int(self.np_random.choice(self.domain.non_goal_states))
        self._elapsed = 0
        return self._state, {"cell": self.domain.cell_of(self._state)}

    def step(self, action):
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        mdp = self.domain.mdp
        s = self._state
        s_next = mdp.sample_next_state(s, int(action), self.np_random)
        terminated = s_next == self.domain.goal_state
        reward = 1.0 if terminated and s != self.domain.goal_state else 0.0
        self._state = s_next
        self._elapsed += 1
        truncated = self._elapsed >= self.max_episode_steps and not terminated
        return s_next, reward, bool(terminated), bool(truncated), {"cell": self.domain.cell_of(s_next)}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        n_rows, n_cols = self.domain.shape
        px = self.CELL_PIXELS
        image = np.full((n_rows * px, n_cols * px, 3), 255, dtype=np.uint8)
        image[::px, :] = image[:, ::px] = 210  # light grid lines

        def fill(cell: tuple[int, int], colour: tuple[int, int, int]) -> None:
            row, col = cell
            image[(row - 1) * px + 1 : row * px, (col - 1) * px + 1 : col * px] = colour

        fill(self.domain.config.goal, (40, 170, 60))
        if self._state is not None:
            fill(self.domain.cell_of(self._state), (210, 40, 40))
        for (x0, y0), (_, y1) in self.domain.wall_segments():
            x = int(x0) * px
            image[int(y0) * px : int(y1) * px, max(x - 1, 0) : x + 1] = 0
        image[[0, -1], :] = 0
        image[:, [0, -1]] = 0
        return image


if THREE_ROOMS_ENV_ID not in gym.registry:
    gym.register(id=THREE_ROOMS_ENV_ID, entry_point="thesis_lib.pvf.domain:ThreeRoomsEnv")
