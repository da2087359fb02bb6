"""DeepTraffic, re-implemented from its documented rules (thesis 002 sec. 5.1, Figs 5.1-5.2).

DeepTraffic {cite}`fridman2018deeptraffic` is the browser game of MIT 6.S094 in which a car learns to
drive as fast as possible through dense highway traffic; thesis 002 trains FQI and DQN on it. This
module is a clean-room re-implementation of the rules as the Part III spec states them (its sec. 3.2
for engine 2.0, sec. 3.3 for the 1.x deltas); no code of the game is used, and agreement with the
game is checked statistically (the do-nothing and always-decelerate medians) rather than bit for bit.

One implementation of the rules, :class:`TrafficBatch`, advances B independent roads at once with
numpy; the gymnasium environment :class:`DeepTrafficEnv` (id ``thesis_lib/DeepTraffic-v0``) is a
view of a batch of one, so the two cannot drift apart. Randomness is counter-based
(:func:`uniform`): every random number is a hash of (run key, frame, car, stream), so a run is the
same whether it is simulated alone or inside a batch of 500, and the same seed gives the same
trajectory bit for bit.

Units: positions in pixels (a lane is 20 px wide, a patch 10 px long; forward is decreasing y), gas
``a`` in [0, 2], safety factor ``c`` in [0, 2], speed ``20 c a`` mph (80 mph at most).

Run ``python -m thesis_lib.highway.deeptraffic evaluate --help`` to evaluate a fixed policy.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate

# Geometry and population (spec sec. 3.2, EXT: the public DeepTraffic engine).
N_LANES = 7
N_ROWS = 70
LANE_PX = 20.0
PATCH_PX = 10.0
CAR_WIDTH_PX = 15.0
CAR_LENGTH_PX = 34.0
N_CARS = 20
EGO = 0
EGO_START_LANE = 3
EGO_ROW_PX = 525.0
MAX_OTHER_AGENTS = 10  # the game caps otherAgents at 10
CLONE_START_GAS = 1.7
CAMERA_SPEED = 1.5
LATERAL_STEP_PX = 20.0 / 30.0
WRAP_TOP_PX, RESPAWN_BOTTOM_PX = -68.0, 734.0
WRAP_BOTTOM_PX, RESPAWN_TOP_PX = 768.0, -34.0
MPH_PER_PX_FRAME = 20.0
MAX_MPH = 80.0
GAS_STEP = 0.02
_FIRST_ROW, _LAST_ROW = -8, 79  # rows a car can cover between entering and wrapping
_ROW_MARGIN = 7  # empty rows beyond each end of the world: the lateral check looks 6 rows ahead
_PADDED_LANES, _PADDED_ROWS = N_LANES + 2, _LAST_ROW - _FIRST_ROW + 1 + 2 * _ROW_MARGIN
_AHEAD = np.arange(1, 5)  # the forward safety check looks 1..4 patches ahead
_STOP_CAP = 0.5 * (_AHEAD - 1)  # c <= 0, 0.5, 1, 1.5 for a car 1, 2, 3, 4 patches ahead
_STAMP_ROWS = np.arange(4)  # a car covers its front bumper's row and the three behind it
_EMPTY_ID, _OFF_ROAD_ID = N_CARS, N_CARS + 1  # occupant ids of an empty cell and of an off-road one
_N_IDS = N_CARS + 2  # occupant ids: the cars, empty, off-road

ENGINES = ("2.0", "1.x")
OBSERVATIONS = ("grid", "relative", "compact")
REWARDS = ("mph", "deeptraffic")

#: Discrete(5) actions of the game, in its order.
ACTIONS = ("noop", "accelerate", "decelerate", "left", "right")
NOOP, ACCELERATE, DECELERATE, LEFT, RIGHT = range(5)

# Streams of the counter-based generator.
_STREAM_PLACE, _STREAM_LANE_CHANGE, _STREAM_RESPAWN_LANE, _STREAM_RESPAWN_GAS = range(4)
_STREAM_INIT_LANE, _STREAM_INIT_GAS, _STREAM_INIT_ROW = range(4, 7)
_STREAMS_RESPAWN = np.array(
    [[_STREAM_RESPAWN_LANE], [_STREAM_RESPAWN_GAS]]
)  # both draws of a re-entry at once


@dataclass(frozen=True)
class DeepTrafficConfig:
    """Settings of the simulator (spec secs. 3.2-3.4): the game's values (EXT) unless marked otherwise.

    Each field carries its provenance: EXT (the DeepTraffic game, its README and engine, spec sec. 3.2-3.3),
    REC (a reconstruction where the thesis is silent, spec section given) or AMBIG (a reading of an
    ambiguous point, spec sec. 6 item given). Thesis 002 states none of them: its Ch. 5 is lost. The
    ranges of the learning-input cut-out are the game's own limits. Bad values raise ``ValueError``
    naming the field and what it allows.

    "grid" is the game's learning input, map/100 (2.0) or map/7 (1.x), column-major. "relative" is the
    reconstructed relative grid of Fig 5.4 (spec sec. 4.2): each cell holds the speed of the car in it
    minus the ego's (mph), 80 - ego speed if empty, -100 off-road; then ego speed (mph), ego lane, gas
    and a mid-lane-change flag. "compact" is, per lane of the cut-out, the free distance ahead and
    behind the ego's body (patches), the speed (mph) of the car ahead and behind, and whether a car is
    alongside; then the same four ego features (the "compact features" ablation of spec sec. 4.2).
    "mph" rewards the mean ego speed over the decision interval; "deeptraffic" is the game's
    ``(N - 60) / 20`` with N the sum of ``c a`` over the last 30 frames (= 0.075 mph - 3).
    """

    engine: str = setting(
        "2.0",
        "AMBIG §6.2",
        'engine version: "2.0" was live in 2020, when thesis 002 was written; "1.x" is the 2017 engine '
        "(actions persist over the whole decision, other gas and start state, §3.3)",
        choices=ENGINES,
    )
    lanes_side: int = setting(
        2,
        "REC §4.2",
        "lanes of the learning input on each side of the ego (the game allows 0-3; the thesis's value is "
        "lost "
        "with its Ch. 5)",
        integer=True,
        low=0,
        high=3,
    )
    patches_ahead: int = setting(
        20,
        "REC §4.2",
        "patches of the learning input ahead of the ego (the game allows 1-50)",
        integer=True,
        low=1,
        high=50,
    )
    patches_behind: int = setting(
        5,
        "REC §4.2",
        "patches of the learning input behind the ego (the game allows 0-10)",
        integer=True,
        low=0,
        high=10,
    )
    frames_per_decision: int = setting(
        30, "EXT §3.2", "frames between two decisions of the ego", integer=True, low=1, high=10_000
    )
    frames_per_run: int = setting(
        2000,
        "EXT §3.2",
        'frames in one evaluation run ("about 30 seconds")',
        integer=True,
        low=1,
        high=10_000_000,
    )
    observation: str = setting(
        "grid",
        "EXT §3.2 / REC §4.2",
        '"grid": the game\'s learning input (EXT); "relative": the reconstructed relative grid of Fig 5.4; '
        '"compact": per-lane gaps and speeds (REC)',
        choices=OBSERVATIONS,
    )
    reward: str = setting(
        "mph",
        "AMBIG §6.3",
        '"mph": the mean ego speed over the decision interval; "deeptraffic": the game\'s (N - 60) / 20, '
        "affine in it (EXT)",
        choices=REWARDS,
    )
    other_agents: int = setting(
        0,
        "EXT §3.2 / AMBIG §6.15",
        "the game's otherAgents: cars 1..n are clones of the ego driven by its policy through their own "
        "input "
        "(engine 2.0 only, at most 10, game default 0; thesis 002 never uses them); the score is then the "
        "mean speed of the ego and its clones",
        integer=True,
        low=0,
        high=MAX_OTHER_AGENTS,
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.other_agents and self.engine != "2.0":
            raise ValueError(f"other_agents={self.other_agents} needs engine '2.0': engine 1.x has no clones")
        if self.full_decisions < 1:  # a shorter run never asks the policy: it would score a car alone
            raise ValueError(
                f"frames_per_run={self.frames_per_run!r} is shorter than one decision: it must be at least "
                f"frames_per_decision + 1 = {self.frames_per_decision + 1}"
            )

    @property
    def window_lanes(self) -> int:
        return 2 * self.lanes_side + 1

    @property
    def window_rows(self) -> int:
        return self.patches_ahead + self.patches_behind

    @property
    def empty(self) -> float:
        """The map value of an empty cell: 100 in engine 2.0, 7 in 1.x."""
        return 100.0 if self.engine == "2.0" else 7.0

    @property
    def obs_dim(self) -> int:
        if self.observation == "grid":
            return self.window_lanes * self.window_rows
        if self.observation == "relative":
            return self.window_lanes * self.window_rows + 4
        return 5 * self.window_lanes + 4

    @property
    def full_decisions(self) -> int:
        """Decisions whose whole interval fits in a run: an episode's steps (66 for 2000 frames of 30)."""
        return (self.frames_per_run - 1) // self.frames_per_decision


DeepTrafficConfig.__doc__ = parameters_docstring(DeepTrafficConfig)


def _clamp(values: np.ndarray, low: float, high: float) -> np.ndarray:
    """``np.clip(values, low, high)`` for the frame's small arrays, without clip's call overhead."""
    return np.minimum(np.maximum(values, low), high)


# ----------------------------------------------------------------------------------------------
# Counter-based randomness.

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_S27, _S30, _S31 = np.uint64(27), np.uint64(30), np.uint64(31)


def _mix(z: np.ndarray) -> np.ndarray:
    """The SplitMix64 finaliser: a bijective avalanche hash of 64-bit words."""
    z = z ^ (z >> _S30)  # a new array: the rest works in place on it
    z *= _M1
    z ^= z >> _S27
    z *= _M2
    z ^= z >> _S31
    return z


def uniform(
    keys: np.ndarray, frame: int, stream: int | np.ndarray, slots: np.ndarray | int = 0
) -> np.ndarray:
    """Uniform numbers in [0, 1), one per (run key, slot), for a given frame and stream.

    ``keys`` has one 64-bit key per run (shape ``(B,)`` or broadcastable against ``slots``); ``stream``
    may be an array too, broadcast against them (several streams' draws in one call).
    """
    counter = (np.uint64(frame) * np.uint64(1 << 12) + np.asarray(slots, dtype=np.uint64)) * np.uint64(16)
    counter = counter + np.asarray(stream, dtype=np.uint64)
    with np.errstate(over="ignore"):
        z = _mix(keys + _mix(counter * _GOLDEN + np.uint64(1)))
    return (z >> np.uint64(11)).astype(np.float64) * (1.0 / (1 << 53))


def run_keys(seed: int, runs: int) -> np.ndarray:
    """``runs`` independent 64-bit run keys from one integer seed (via ``numpy.random.SeedSequence``)."""
    if runs < 1:
        raise ValueError(f"runs={runs!r} must be at least 1")
    return np.random.SeedSequence(seed).generate_state(runs, dtype=np.uint64)


# ----------------------------------------------------------------------------------------------
# The simulator.


@dataclass
class TrafficBatch:
    """B independent DeepTraffic roads advanced together; the one implementation of the rules.

    Call :meth:`reset`, then :meth:`decide` with one action per road at each decision frame.
    State arrays have shape ``(B, 20)`` (car 0 is the ego): ``x``, ``y`` (px, the front bumper),
    ``lane``, ``gas`` (a), ``safety`` (c). ``grid`` is the stamped map, shape ``(B, 7, 70)``.

    With ``config.other_agents = n > 0``, cars 1..n are clones of the ego: ``clone_policy`` (the
    policy driving the ego, as a rule) chooses their actions from their own learning input.
    """

    config: DeepTrafficConfig
    keys: np.ndarray
    frame: int = 0
    clone_policy: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False)
    x: np.ndarray = field(init=False, repr=False)
    y: np.ndarray = field(init=False, repr=False)
    lane: np.ndarray = field(init=False, repr=False)
    gas: np.ndarray = field(init=False, repr=False)
    safety: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.keys = np.atleast_1d(np.asarray(self.keys, dtype=np.uint64))
        if self.keys.ndim != 1:
            raise ValueError("keys must be a 1-D array of run keys")
        check_clone_policy(self.config, self.clone_policy)
        self._controlled = np.arange(N_CARS) <= self.config.other_agents  # the ego and its clones
        b = self.n_runs
        self._rows = np.arange(b)
        self._occupant = np.full((b, _PADDED_LANES, _PADDED_ROWS), _EMPTY_ID, dtype=np.int8)
        self._occupant[:, 0] = self._occupant[:, -1] = _OFF_ROAD_ID
        self._values = np.zeros((b, _N_IDS))  # the map value of each occupant id
        self._values[:, _EMPTY_ID] = self.config.empty
        self._run_cell = self._flat(self._rows, 0, 0)[:, None]  # lane 0, row 0 of each road
        self._slots = np.arange(N_CARS, dtype=np.uint64)[None, :]
        self._action = np.zeros(b, dtype=np.int64)
        self.reset()

    @property
    def n_runs(self) -> int:
        return len(self.keys)

    # --- reset ---------------------------------------------------------------------------------

    def reset(self) -> np.ndarray:
        """Place the cars (spec sec. 3.2 "initial placement"), run frame 0, return the observation."""
        b = self.n_runs
        self.frame = 0
        self.scroll = np.full(b, CAMERA_SPEED)
        self.safety = np.full((b, N_CARS), 2.0)
        self.speed_sum = np.zeros(b)  # sum of the ego's c a over the run
        self.score_sum = (
            self.speed_sum if not self.config.other_agents else np.zeros(b)
        )  # ... and its clones' mean
        self.interval_sum = np.zeros(b)  # N of the game: sum of c a since the last decision
        self.passed = np.zeros(b, dtype=np.int64)
        self._action = np.zeros(b, dtype=np.int64)
        self.last_lane_change_ok = np.zeros(b, dtype=bool)
        if self.config.engine == "2.0":
            self._place_2_0()
        else:
            self._place_1_x()
        self.x = LANE_PX * self.lane + 4.0
        self._ahead = self.y < self.y[:, :1]
        self._step_frame()
        return self.observe()

    def _place_2_0(self) -> None:
        """Engine 2.0: ego in lane 3 at y = 525 with a = 2; others on free cells, spaced."""
        b = self.n_runs
        free = np.ones((b, N_LANES, N_ROWS), dtype=bool)
        lane = np.empty((b, N_CARS), dtype=np.int64)
        row = np.empty((b, N_CARS), dtype=np.int64)
        lane[:, EGO], row[:, EGO] = EGO_START_LANE, int(EGO_ROW_PX // PATCH_PX)
        cells = np.arange(N_LANES * N_ROWS, dtype=np.uint64)[None, :]
        for car in range(N_CARS):
            if car > EGO:
                u = uniform(self.keys[:, None], car, _STREAM_PLACE, cells)
                u[~free.reshape(b, -1)] = -1.0
                choice = np.argmax(u, axis=1)
                lane[:, car], row[:, car] = np.divmod(choice, N_ROWS)
            band = np.arange(-4, 12)[None, :] + row[:, car : car + 1]
            valid = (band >= 0) & (band < N_ROWS)
            runs = np.broadcast_to(self._rows[:, None], band.shape)
            free[runs[valid], np.broadcast_to(lane[:, car : car + 1], band.shape)[valid], band[valid]] = False
        self.lane = lane
        self.y = row * PATCH_PX
        self.y[:, EGO] = EGO_ROW_PX
        self.gas = self._game_gas(uniform(self.keys[:, None], 0, _STREAM_INIT_GAS, self._slots))
        self.gas[:, 1 : 1 + self.config.other_agents] = CLONE_START_GAS
        self.gas[:, EGO] = 2.0

    def _place_1_x(self) -> None:
        """Engine 1.x: every car, ego included, in a random lane and row, c = 1, no spacing."""
        u_lane = uniform(self.keys[:, None], 0, _STREAM_INIT_LANE, self._slots)
        u_row = uniform(self.keys[:, None], 0, _STREAM_INIT_ROW, self._slots)
        self.lane = np.minimum((u_lane * N_LANES).astype(np.int64), N_LANES - 1)
        self.y = np.floor(u_row * N_ROWS) * PATCH_PX
        self.gas = self._game_gas(uniform(self.keys[:, None], 0, _STREAM_INIT_GAS, self._slots))
        self.safety[:] = 1.0

    def _game_gas(self, u: np.ndarray) -> np.ndarray:
        """Gas of a game car: 1 + 0.35 U in engine 2.0 (40-54 mph), 1 + 0.7 U in 1.x (40-68 mph)."""
        spread = 0.35 if self.config.engine == "2.0" else 0.7
        return 1.0 + spread * u

    # --- one frame -----------------------------------------------------------------------------

    def _step_frame(self) -> None:
        """One frame of the game loop, in the order of spec sec. 3.2 (steps 1-8)."""
        cfg = self.config
        ca = self.safety * self.gas
        # 1. move every car with the camera scroll, ease laterally toward its lane, wrap around.
        self.y -= ca - self.scroll[:, None]
        dx = LANE_PX * self.lane + 4.0 - self.x
        self.x += _clamp(dx, -LATERAL_STEP_PX, LATERAL_STEP_PX)
        self._wrap()
        # 2. the camera keeps the ego near row 52.5.
        self.scroll = CAMERA_SPEED - (self.y[:, EGO] - EGO_ROW_PX)
        self._count_passes()
        # ... and the map is stamped with every car's c a (last car index wins a shared cell).
        front = self._front_rows()
        footprint = self._footprint(front)
        self._stamp(ca, footprint)
        # 3. forward safety system of every car.
        self.safety = self._forward_safety(front)
        # 4. random lane changes of the game cars; 5. the clones whose turn it is decide.
        self._lane_changes(*self._clone_decisions())
        # 6. restamp the ego (10 x its speed in engine 1.x, so that its cut-out shows it).
        ego_ca = self.safety[:, EGO] * self.gas[:, EGO]
        self._stamp_ego(ego_ca if cfg.engine == "2.0" else 10.0 * ego_ca, footprint)
        # 7. accumulate the ego's speed (the run's score: the ego's and its clones' mean speed).
        self.speed_sum += ego_ca
        if cfg.other_agents:
            self.score_sum += (self.safety * self.gas)[:, self._controlled].mean(axis=1)
        self.interval_sum += ego_ca

    def _wrap(self) -> None:
        """Endless traffic: a car leaving the road re-enters at the other end, in a new lane; a game
        car also gets a new gas, a clone keeps the gas its policy set (REC: the rules do not say).

        The lane is drawn uniformly among those whose entry is free (REC: the rules draw it among
        all seven, which can drop a car onto another one just off the screen); when no lane is free,
        or another car of the same road enters at the same end on the same frame, the car waits a
        frame and tries again.
        """
        top = self.y < WRAP_TOP_PX
        bottom = self.y > WRAP_BOTTOM_PX
        top[:, EGO] = bottom[:, EGO] = False
        runs, cars = np.nonzero(top | bottom)
        if len(runs) == 0:
            return
        entry = np.where(top[runs, cars], RESPAWN_BOTTOM_PX, RESPAWN_TOP_PX)
        first = np.zeros(len(runs), dtype=bool)  # one entry per road and end per frame
        first[np.unique(2 * runs + top[runs, cars], return_index=True)[1]] = True
        lane_left = LANE_PX * np.arange(N_LANES) + 4.0
        x_overlap = np.abs(self.x[runs][:, :, None] - lane_left) < CAR_WIDTH_PX
        x_overlap |= self.lane[runs][:, :, None] == np.arange(N_LANES)  # lanes being moved into
        y_overlap = np.abs(self.y[runs] - entry[:, None]) < CAR_LENGTH_PX + PATCH_PX
        y_overlap[np.arange(len(runs)), cars] = False
        free = ~(x_overlap & y_overlap[:, :, None]).any(axis=1)
        n_free = free.sum(axis=1)
        go = first & (n_free > 0)
        runs, cars, entry, free, n_free = runs[go], cars[go], entry[go], free[go], n_free[go]
        slots = cars.astype(np.uint64)
        u_lane, u_gas = uniform(self.keys[runs], self.frame, _STREAMS_RESPAWN, slots)
        pick = np.minimum((u_lane * n_free).astype(np.int64), n_free - 1)
        lane = np.argmax(np.cumsum(free, axis=1) > pick[:, None], axis=1)
        self.y[runs, cars] = entry
        self.lane[runs, cars] = lane
        self.x[runs, cars] = LANE_PX * lane + 4.0
        self.gas[runs, cars] = np.where(self._controlled[cars], self.gas[runs, cars], self._game_gas(u_gas))
        self._ahead[runs, cars] = entry < self.y[runs, EGO]

    def _count_passes(self) -> None:
        """Net number of cars the ego overtook (game cars going from ahead of it to behind it)."""
        ahead = self.y < self.y[:, :1]
        ahead[:, EGO] = False
        # (ahead before, not now) - (not before, ahead now) = (ahead before) - (ahead now), car by car
        self.passed += (self._ahead.view(np.int8) - ahead.view(np.int8)).sum(axis=1)
        self._ahead = ahead

    # The map covers the whole stretch a car can be on before it wraps, rows -8..79 (the screen
    # shows rows 0..69), so cars just off the screen see each other too (REC: the game keeps only
    # the 70 visible rows, and cars off the screen can run into each other). A margin of one
    # off-road lane (value 0) on each side and _ROW_MARGIN empty rows at each end takes every
    # lookup beyond, so that each is a plain gather.
    #
    # The map is held as the id of the car stamped in each cell (``_occupant``, one byte a cell, with
    # ids for empty and off-road) and the value each id stands for (``_values``, per road): the
    # same map as a grid of values, at a fraction of the memory written every frame.

    def _flat(self, runs: np.ndarray, lanes: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Flat index into the padded map; lanes in [-1, 7] and rows within the margins."""
        return (runs * _PADDED_LANES + lanes + 1) * _PADDED_ROWS + (rows + _ROW_MARGIN - _FIRST_ROW)

    def _map_values(self, runs: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """The map values at flat indices ``cells`` of roads ``runs`` (broadcast together)."""
        return self._values.ravel()[runs * _N_IDS + self._occupant.ravel()[cells]]

    def _front_rows(self) -> np.ndarray:
        """Row of each car's front bumper, held inside the world so that offsets up to the margin are safe."""
        return _clamp(np.floor(self.y / PATCH_PX).astype(np.int64), _FIRST_ROW - 1, _LAST_ROW + 1)

    def read(self, runs: np.ndarray, lanes: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Map values at any (run, lane, row): off-road lanes read 0, rows off the world read empty."""
        lanes = _clamp(lanes, -1, N_LANES)
        rows = _clamp(rows, _FIRST_ROW - _ROW_MARGIN, _LAST_ROW + _ROW_MARGIN)
        return self._map_values(runs, self._flat(runs, lanes, rows))

    def _footprint(self, front: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lanes (C, 3, B), car-major, and front rows (B, C) of each car's stamp, which covers the
        rows ``front + _STAMP_ROWS`` of those lanes; ``front`` is :meth:`_front_rows`.

        The game stamps the columns under x and x + 10 px, rows y..y+30 px. A car changing lanes
        is also stamped on its target lane from the moment the change is accepted (REC: in the
        game it shows there only once it is half-way across, so a car behind, or another car
        moving into the same lane, can run into it).
        """
        lanes = np.empty((N_CARS, 3, self.n_runs), dtype=np.int64)
        lanes[:, 0] = np.floor(self.x.T / LANE_PX)
        lanes[:, 1] = np.floor((self.x.T + 10.0) / LANE_PX)
        lanes[:, 2] = self.lane.T
        return lanes, front

    def _stamp(self, ca: np.ndarray, footprint: tuple[np.ndarray, np.ndarray]) -> None:
        """Stamp every car's footprint with its c a, in car order: a shared cell keeps the last car's.

        One assignment per car index (over all roads at once) makes the order explicit, which a
        single scatter with repeated indices would not guarantee.
        """
        lanes, front = footprint
        # _flat(run, lane, front), which is linear in the lane and the row; each car's cells over all roads
        # are one contiguous block, roads innermost: (C, 3 lanes x 4 rows x B)
        corners = lanes * _PADDED_ROWS
        corners += (front + self._run_cell).T[:, None, :]
        cells = (corners[:, :, None, :] + _STAMP_ROWS[:, None]).reshape(N_CARS, -1)
        occupant = self._occupant.ravel()
        self._occupant[:, 1:-1] = _EMPTY_ID
        for car in range(N_CARS):
            occupant[cells[car]] = car
        if front.min() < _FIRST_ROW or front.max() > _LAST_ROW + 1 - len(_STAMP_ROWS):  # a stamp in a margin
            self._occupant[:, 1:-1, :_ROW_MARGIN] = self._occupant[:, 1:-1, -_ROW_MARGIN:] = _EMPTY_ID
        self._values[:, :N_CARS] = ca

    def _stamp_ego(self, value: np.ndarray, footprint: tuple[np.ndarray, np.ndarray]) -> None:
        lanes, front = footprint
        cells = self._flat(self._rows, lanes[EGO], front[:, EGO]) + _STAMP_ROWS[:, None, None]
        self._occupant.ravel()[cells] = EGO
        self._values[:, EGO] = value

    @property
    def grid(self) -> np.ndarray:
        """The stamped map of the 7 lanes x 70 rows, shape (B, 7, 70) (a copy)."""
        first = _ROW_MARGIN - _FIRST_ROW
        return self._values[self._rows[:, None, None], self._occupant[:, 1:-1, first : first + N_ROWS]]

    def _forward_safety(self, front: np.ndarray) -> np.ndarray:
        """Safety factor c of every car: slow down for a car up to 4 patches ahead, never outrun it.

        The game reads the column under the car's centre. A car changing lanes also reads the lanes
        under both edges of its body and its target lane (REC: reading the centre alone, it can run
        into a car in the lane it is leaving or entering, which its centre has not reached).
        ``front`` is :meth:`_front_rows`.
        """
        centre = np.floor((self.x + CAR_WIDTH_PX / 2) / LANE_PX).astype(np.int64)
        cap = self._cap(self._rows[:, None], centre, front, self.gas)
        moving = np.abs(self.x - (LANE_PX * self.lane + 4.0)) >= 0.5
        if moving.any():
            runs, cars = np.nonzero(moving)
            x = self.x[runs, cars]
            lanes = np.empty((3, len(runs)), dtype=np.int64)
            lanes[0], lanes[1], lanes[2] = (
                np.floor(x / LANE_PX),
                np.floor((x + CAR_WIDTH_PX - 1e-9) / LANE_PX),
                self.lane[runs, cars],
            )
            edges = self._cap(runs, lanes, front[runs, cars], self.gas[runs, cars])  # (3, moving)
            cap[runs, cars] = np.minimum(cap[runs, cars], edges.min(axis=0))
        return cap

    def _cap(self, runs: np.ndarray, lanes: np.ndarray, front: np.ndarray, gas: np.ndarray) -> np.ndarray:
        """The forward check on one column per car: c <= 0.5 (k - 1) and c <= lead / a for the first
        occupied cell k = 1..4 patches ahead of the front bumper (all arguments broadcast together)."""
        cells = self._flat(runs, lanes, front)
        ahead = (-1,) + (1,) * cells.ndim  # the patches ahead on a new first axis: the min is over planes
        lead = self._map_values(runs, cells - _AHEAD.reshape(ahead))
        cap = lead / np.where(
            gas != 0, gas, np.nan
        )  # a = 0 gives nan, which fmin drops: no cap from the car ahead
        np.fmin(cap, _STOP_CAP.reshape(ahead), out=cap)
        cap[lead >= self.config.empty] = 2.0  # no car in that cell
        return cap.min(axis=0)

    def lane_change_allowed(self, runs: np.ndarray, cars: np.ndarray, direction: np.ndarray) -> np.ndarray:
        """The lateral safety check (spec sec. 3.2) for the listed (run, car, +-1) lane changes.

        Allowed only when the car is not mid-change and every target-lane cell from about 3 a
        patches ahead of its front bumper to 3 patches behind it is empty (off-road reads 0).
        """
        lane = self.lane[runs, cars]
        x, y, gas = self.x[runs, cars], self.y[runs, cars], self.gas[runs, cars]
        settled = np.abs(x - (LANE_PX * lane + 4.0)) < 0.5
        h = -3.0 * gas[:, None] + np.arange(10)
        rows = np.floor(y[:, None] / PATCH_PX + h).astype(np.int64)
        cells = self.read(runs[:, None], (lane + direction)[:, None], rows)
        clear = ((cells == self.config.empty) | (h >= 4)).all(axis=1)
        return settled & clear

    def _clone_decisions(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Spec sec. 3.2 step 5: clone i decides on frames G = 3 i (mod 30), from its own learning input.

        Its gas changes at once; its lane-change requests, as (runs, cars, direction), are returned
        to be resolved with the game cars' (:meth:`_lane_changes`).
        """
        none = np.zeros(0, dtype=np.int64)
        if not self.config.other_agents:
            return none, none, none
        runs, cars, directions = [none], [none], [none]
        period = self.config.frames_per_decision
        for car in range(1, 1 + self.config.other_agents):
            if self.frame % period != (3 * car) % period:
                continue
            assert self.clone_policy is not None
            action = np.asarray(self.clone_policy(self.observe(car=car)), dtype=np.int64)
            if action.shape != (self.n_runs,) or ((action < 0) | (action >= len(ACTIONS))).any():
                raise ValueError(
                    f"the clone policy must return {self.n_runs} actions in [0, {len(ACTIONS) - 1}]"
                )
            self._apply_gas(action, car)
            moving = np.nonzero((action == LEFT) | (action == RIGHT))[0]
            runs.append(moving)
            cars.append(np.full_like(moving, car))
            directions.append(np.where(action[moving] == LEFT, -1, 1))
        return np.concatenate(runs), np.concatenate(cars), np.concatenate(directions)

    def _lane_changes(
        self, clone_runs: np.ndarray, clone_cars: np.ndarray, clone_direction: np.ndarray
    ) -> None:
        """Each game car tries a lane change with probability 0.01 - 0.004 c per frame; the clones'
        requests join them, and all pass the lateral check on the same map."""
        p = 0.01 - 0.004 * self.safety
        u = uniform(self.keys[:, None], self.frame, _STREAM_LANE_CHANGE, self._slots)
        attempt = (u < p) & ~self._controlled
        if not attempt.any() and not len(clone_runs):
            return
        runs, cars = np.nonzero(attempt)
        direction = np.where(u[runs, cars] < p[runs, cars] / 2, -1, 1)
        if len(clone_runs):
            runs, cars = np.concatenate([clone_runs, runs]), np.concatenate([clone_cars, cars])
            direction = np.concatenate([clone_direction, direction])
            order = np.lexsort((cars, runs))  # by road, then car index: the lowest index claims first
            runs, cars, direction = runs[order], cars[order], direction[order]
        ok = self.lane_change_allowed(runs, cars, direction)
        accepted = np.nonzero(ok)[0]
        keep = _first_claims(
            runs[accepted],
            self.lane[runs, cars][accepted] + direction[accepted],
            self.y[runs, cars][accepted],
        )
        ok[accepted[~keep]] = False
        self.lane[runs[ok], cars[ok]] += direction[ok]

    # --- decisions -----------------------------------------------------------------------------

    def _apply_gas(self, action: np.ndarray, car: int = EGO) -> None:
        up = (action == ACCELERATE) & (self.gas[:, car] < 2.0)
        down = (action == DECELERATE) & (self.gas[:, car] > 0.0)
        self.gas[:, car] = np.clip(self.gas[:, car] + GAS_STEP * (up.astype(float) - down), 0.0, 2.0)

    def _apply_lane_change(self, action: np.ndarray) -> None:
        direction = np.where(action == LEFT, -1, np.where(action == RIGHT, 1, 0))
        runs = np.nonzero(direction)[0]
        ok = self.lane_change_allowed(runs, np.zeros_like(runs), direction[runs])
        self.lane[runs[ok], EGO] += direction[runs][ok]
        self.last_lane_change_ok[:] = False
        self.last_lane_change_ok[runs[ok]] = True

    def decide(
        self, actions: np.ndarray | int, on_frame: Callable[[TrafficBatch], None] | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Apply the ego's action in every road, then run frames up to the next decision frame.

        Returns the observation at that frame and the reward of the interval: the mean ego speed
        in mph (``reward="mph"``) or the game's ``(N - 60) / 20``. In engine 2.0 the action acts
        once; in 1.x accelerate and decelerate act on every frame of the interval. ``on_frame``,
        if given, is called with the batch after every frame (to draw an animation).
        """
        action = np.asarray(actions, dtype=np.int64)
        if action.ndim > 1 or action.size not in (1, self.n_runs):
            raise ValueError(
                f"actions must be one integer, or one per road ({self.n_runs}), not shape {action.shape}"
            )
        action = np.broadcast_to(action, (self.n_runs,))
        if ((action < 0) | (action >= len(ACTIONS))).any():
            raise ValueError(f"actions must be integers in [0, {len(ACTIONS) - 1}] ({', '.join(ACTIONS)})")
        self._action = action.copy()
        self.interval_sum[:] = 0.0
        self._apply_gas(action)
        self._apply_lane_change(action)
        frames = 0
        while True:
            self.frame += 1
            frames += 1
            self._step_frame()
            if on_frame is not None:
                on_frame(self)
            if (
                self.frame % self.config.frames_per_decision == 0
                or self.frame >= self.config.frames_per_run - 1
            ):
                break
            if self.config.engine == "1.x":
                self._apply_gas(action)
        return self.observe(), self._reward(frames)

    def _reward(self, frames: int) -> np.ndarray:
        if self.config.reward == "mph":
            return MPH_PER_PX_FRAME * self.interval_sum / frames
        return (self.interval_sum - 60.0) / 20.0

    @property
    def run_over(self) -> bool:
        """True once the last frame of the run (``frames_per_run - 1``) has been simulated."""
        return self.frame >= self.config.frames_per_run - 1

    @property
    def ego_mph(self) -> np.ndarray:
        return MPH_PER_PX_FRAME * self.safety[:, EGO] * self.gas[:, EGO]

    @property
    def mid_lane_change(self) -> np.ndarray:
        return self._mid_change(EGO)

    def _mid_change(self, car: int) -> np.ndarray:
        return np.abs(self.x[:, car] - (LANE_PX * self.lane[:, car] + 4.0)) >= 0.5

    def run_mph(self, ego_only: bool = False) -> np.ndarray:
        """The game's per-run score so far: mean ego speed over the frames, truncated to 0.01 mph.

        With clones the game scores the mean speed of the ego and its clones; ``ego_only`` gives the
        ego's alone.
        """
        mean = MPH_PER_PX_FRAME * (self.speed_sum if ego_only else self.score_sum) / (self.frame + 1)
        return np.floor(mean * 100.0 + 1e-9) / 100.0

    # --- observations --------------------------------------------------------------------------

    def window(self, car: int = EGO) -> np.ndarray:
        """The learning-input cut-out of the raw map around ``car`` (the ego, or a clone), shape
        (B, patches, lanes); off-road is 0."""
        cfg = self.config
        lanes = self.lane[:, car, None, None] + np.arange(-cfg.lanes_side, cfg.lanes_side + 1)[None, None, :]
        rows = (
            np.floor(self.y[:, car] / PATCH_PX).astype(np.int64)[:, None, None]
            + np.arange(-cfg.patches_ahead, cfg.patches_behind)[None, :, None]
        )
        return self.read(self._rows[:, None, None], lanes, rows)

    def ego_features(self, car: int = EGO) -> np.ndarray:
        """Speed (mph), lane, gas and mid-lane-change flag of the ego (or a clone), shape (B, 4)."""
        mph = MPH_PER_PX_FRAME * self.safety[:, car] * self.gas[:, car]
        mid_change = self._mid_change(car).astype(float)
        return np.stack([mph, self.lane[:, car].astype(float), self.gas[:, car], mid_change], axis=1)

    def observe(self, observation: str | None = None, car: int = EGO) -> np.ndarray:
        """The observation of the ego (or of clone ``car``) in every road, shape (B, obs_dim), float32.

        ``observation`` overrides the config's encoding (e.g. to draw the relative grid of a road
        that the learner sees through another encoding).
        """
        config = self.config if observation is None else replace(self.config, observation=observation)
        window = self.window(car)
        if config.engine == "1.x" and config.observation != "grid":
            window = np.where(self._ego_cells(), window / 10.0, window)  # undo the ego's own 10x stamp
        return encode(window, self.ego_features(car), config).astype(np.float32)

    def _ego_cells(self) -> np.ndarray:
        """Which cells of the cut-out (B, patches, lanes) the ego's own footprint covers."""
        cfg = self.config
        lanes, front = self._footprint(self._front_rows())
        columns = lanes[EGO].T - self.lane[:, EGO, None] + cfg.lanes_side  # (B, 3)
        patches = (
            front[:, EGO, None]
            + _STAMP_ROWS
            - np.floor(self.y[:, EGO, None] / PATCH_PX).astype(np.int64)
            + cfg.patches_ahead
        )
        mask = np.zeros((self.n_runs, cfg.window_rows, cfg.window_lanes), dtype=bool)
        runs = np.broadcast_to(self._rows[:, None, None], (self.n_runs, 4, 3))
        p, g = (
            np.broadcast_to(patches[:, :, None], runs.shape),
            np.broadcast_to(columns[:, None, :], runs.shape),
        )
        inside = (p >= 0) & (p < cfg.window_rows) & (g >= 0) & (g < cfg.window_lanes)
        mask[runs[inside], p[inside], g[inside]] = True
        return mask


def encode(window: np.ndarray, ego: np.ndarray, config: DeepTrafficConfig) -> np.ndarray:
    """Encode raw cut-outs (B, patches, lanes) and ego features (B, 4) as ``config.observation``.

    For the ``relative`` and ``compact`` encodings every car cell must hold that car's ``c a``
    (engine 1.x stamps the ego with ten times its own: :meth:`TrafficBatch.observe` undoes that).

    Kept apart from the simulator so that a batch stored with its raw windows can be re-encoded
    without simulating again (spec sec. 4.3). Off-road lanes are known from the ego's lane, so a
    stopped car (whose cells hold 0, like off-road cells in the game's grid) is still a car here.
    """
    b = window.shape[0]
    empty = config.empty
    if config.observation == "grid":
        return (window / empty).reshape(b, -1)
    ego_mph, ego_lane = ego[:, :1], ego[:, 1:2].astype(np.int64)
    lanes = ego_lane + np.arange(-config.lanes_side, config.lanes_side + 1)[None, :]
    off_road = np.broadcast_to(((lanes < 0) | (lanes >= N_LANES))[:, None, :], window.shape)
    occupied = (window != empty) & ~off_road
    car_mph = MPH_PER_PX_FRAME * window
    if config.observation == "relative":
        cells = np.where(occupied, car_mph - ego_mph[:, :, None], MAX_MPH - ego_mph[:, :, None])
        cells = np.where(off_road, -100.0, cells)
        return np.concatenate([cells.reshape(b, -1), ego], axis=1)
    # compact: per lane, the nearest car ahead and behind the ego's body, and whether one is alongside.
    ahead = config.patches_ahead
    ahead_body = ahead + 4  # the ego's own four rows
    free_ahead, mph_ahead = _nearest(occupied[:, :ahead][:, ::-1], car_mph[:, :ahead][:, ::-1])
    free_behind, mph_behind = _nearest(occupied[:, ahead_body:], car_mph[:, ahead_body:])
    alongside = occupied[:, ahead:ahead_body].any(axis=1).astype(float)
    road = ~off_road[:, 0, :]
    features = [np.where(road, f, 0.0) for f in (free_ahead, mph_ahead, free_behind, mph_behind)]
    return np.concatenate([*features, np.where(road, alongside, 1.0), ego], axis=1)


def _nearest(occupied: np.ndarray, mph: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Free patches before the first occupied row of each lane (all of them if none) and that car's mph.

    Rows are ordered outward from the ego; an empty lane reports the full depth and 80 mph.
    """
    b, depth, lanes = occupied.shape
    if depth == 0:
        return np.zeros((b, lanes)), np.full((b, lanes), MAX_MPH)
    hit = occupied.any(axis=1)
    first = np.argmax(occupied, axis=1)
    distance = np.where(hit, first, depth).astype(float)
    speed = np.where(hit, np.take_along_axis(mph, first[:, None, :], axis=1)[:, 0], MAX_MPH)
    return distance, speed


def _first_claims(runs: np.ndarray, lanes: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Among accepted lane changes of one frame, reject a later one aiming at a cell band already claimed.

    Two cars that pass the lateral check on the same frame read the same map, so both could move
    into the same gap of the lane between them; the first (lowest car index) keeps it.
    """
    keep = np.ones(len(runs), dtype=bool)
    # only changes into the same lane of the same road can clash: check those, in order
    target = runs * (N_LANES + 2) + lanes + 1
    order = np.argsort(target, kind="stable")
    same = target[order[1:]] == target[order[:-1]]
    shared = np.zeros(len(runs), dtype=bool)
    shared[order[1:][same]] = shared[order[:-1][same]] = True
    shared = np.nonzero(shared)[0]
    for k, j in enumerate(shared[1:], start=1):
        i = shared[:k]
        earlier = (target[i] == target[j]) & keep[i]
        keep[j] = not (earlier & (np.abs(y[i] - y[j]) < 7 * PATCH_PX)).any()
    return keep


# ----------------------------------------------------------------------------------------------
# Policies and the evaluation protocol.

#: A policy maps a batch of observations (B, obs_dim) to one action per road, shape (B,).
Policy = Callable[[np.ndarray], np.ndarray]


def fixed_policy(name: str, *, seed: int = 0) -> Policy:
    """One of the baseline policies: an action repeated (``noop``, ``accelerate``, ``decelerate``,
    ``left``, ``right``) or ``random`` (uniform over the five actions, seeded)."""
    if name == "random":
        rng = np.random.default_rng(seed)
        return lambda obs: rng.integers(0, len(ACTIONS), size=len(obs))
    if name not in ACTIONS:
        raise ValueError(f"policy={name!r} is not allowed; choose one of random, {', '.join(ACTIONS)}")
    action = ACTIONS.index(name)
    return lambda obs: np.full(len(obs), action, dtype=np.int64)


def gap_seeking_policy(config: DeepTrafficConfig) -> Policy:
    """A hand-written baseline (REC, spec sec. 4.5): move to an adjacent lane with a longer free gap.

    It reads the ``compact`` observation: when a neighbouring lane has more free patches ahead
    (by more than one) and no car alongside, it steers there, else it does nothing (the ego starts
    at full gas).
    """
    if config.observation != "compact":
        raise ValueError(f"the gap-seeking policy reads observation='compact', not {config.observation!r}")
    lanes, centre = config.window_lanes, config.lanes_side

    def policy(obs: np.ndarray) -> np.ndarray:
        free_ahead, alongside = obs[:, :lanes], obs[:, 4 * lanes : 5 * lanes]
        action = np.full(len(obs), NOOP)
        best = free_ahead[:, centre].copy()
        for offset, move in ((-1, LEFT), (1, RIGHT)):
            if not 0 <= centre + offset < lanes:
                continue
            better = (alongside[:, centre + offset] == 0) & (free_ahead[:, centre + offset] > best + 1)
            action = np.where(better, move, action)
            best = np.where(better, free_ahead[:, centre + offset], best)
        return action

    return policy


@dataclass(frozen=True)
class Evaluation:
    """Per-run scores (mean ego mph over the run's frames, truncated to 0.01 as the game does).

    With clones (``other_agents > 0``) the game's score ``runs_mph`` is the mean speed of the ego and
    its clones, and ``ego_runs_mph`` holds the ego's own; without, the two are the same.
    """

    runs_mph: np.ndarray
    ego_runs_mph: np.ndarray | None = field(default=None, repr=False)

    @property
    def mean(self) -> float:
        return float(np.mean(self.runs_mph))

    @property
    def sd(self) -> float:
        return float(np.std(self.runs_mph, ddof=1)) if len(self.runs_mph) > 1 else 0.0

    @property
    def median(self) -> float:
        """The official DeepTraffic score."""
        return float(np.median(self.runs_mph))

    def summary(self) -> dict[str, float | int]:
        return {"mean": self.mean, "sd": self.sd, "median": self.median, "runs": len(self.runs_mph)}


EVALUATION_SEED = 20_200_606  # REC: one fixed seed set shared by every policy (common random numbers)


def evaluate(
    policy: Policy,
    config: DeepTrafficConfig = DeepTrafficConfig(),
    *,
    runs: int = 500,
    seed: int = EVALUATION_SEED,
    batch_size: int = 500,
    n_jobs: int = 1,
) -> Evaluation:
    """The DeepTraffic evaluation protocol: ``runs`` runs of ``config.frames_per_run`` frames.

    The policy is called once per decision frame on the observations of every road at once (and,
    with ``config.other_agents`` clones, also drives them). A run's score is its mean ego speed in mph
    over all its frames (with clones, the ego's and its clones' mean); the game reports the median
    over 500 runs of 2000 frames, thesis 002 (Fig 5.5) the mean and standard deviation.

    ``n_jobs > 1`` splits the runs among that many processes (the policy must then be picklable).
    Each run's traffic depends on its own key only, so for a policy that is a function of the
    observation the scores are the same for any ``n_jobs`` and ``batch_size``; a policy with its own
    random stream (``random``, epsilon-greedy) draws differently when the runs are grouped differently.
    """
    if n_jobs < 1:
        raise ValueError(f"n_jobs={n_jobs!r} must be at least 1")
    keys = run_keys(seed, runs)
    if n_jobs == 1:
        scores = [
            _run_scores(policy, config, keys[start : start + batch_size])
            for start in range(0, runs, batch_size)
        ]
    else:
        import joblib

        chunks = np.array_split(keys, n_jobs)
        scores = joblib.Parallel(n_jobs=n_jobs)(
            joblib.delayed(_run_scores)(policy, config, chunk) for chunk in chunks
        )
    game, ego = (np.concatenate(parts) for parts in zip(*scores))
    return Evaluation(game, ego)


def _run_scores(policy: Policy, config: DeepTrafficConfig, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The game's score and the ego's own speed for each run (the clones, if any, drive by ``policy``)."""
    batch = TrafficBatch(config, keys, clone_policy=policy)
    obs = batch.observe()
    while not batch.run_over:
        obs, _ = batch.decide(np.asarray(policy(obs)))
    return batch.run_mph(), batch.run_mph(ego_only=True)


def check_clone_policy(config: DeepTrafficConfig, clone_policy: Policy | None) -> None:
    if config.other_agents and clone_policy is None:
        raise ValueError(
            f"other_agents={config.other_agents} needs a clone_policy to drive the clones "
            "(a policy on a batch of observations, as a rule the ego's)"
        )
    if clone_policy is not None and not callable(clone_policy):
        raise ValueError(f"clone_policy must be callable, got {clone_policy!r}")


# ----------------------------------------------------------------------------------------------
# Command line.


#: The command line's flags, by the configuration field each one sets (for error messages).
_FLAGS = {
    "engine": "--engine",
    "lanes_side": "--lanes-side",
    "patches_ahead": "--patches-ahead",
    "patches_behind": "--patches-behind",
    "frames_per_run": "--frames",
    "other_agents": "--other-agents",
}


def _count(text: str) -> int:
    """An argparse type: an integer of at least 0."""
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value}")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m thesis_lib.highway.deeptraffic", description=__doc__.split("\n")[0]
    )
    commands = parser.add_subparsers(dest="command", required=True)
    ev = commands.add_parser("evaluate", help="evaluate a fixed policy with the game's protocol")
    ev.add_argument("--policy", choices=("random", *ACTIONS), default="noop")
    ev.add_argument("--runs", type=int, default=500)
    ev.add_argument("--frames", type=int, default=2000, help="frames per run")
    ev.add_argument("--engine", choices=ENGINES, default="2.0")
    ev.add_argument("--lanes-side", type=int, default=1)
    ev.add_argument("--patches-ahead", type=int, default=10)
    ev.add_argument("--patches-behind", type=int, default=0)
    ev.add_argument(
        "--other-agents", type=int, default=0, help="clones of the ego, driven by the same policy (0-10)"
    )
    ev.add_argument("--seed", type=_count, default=EVALUATION_SEED)
    ev.add_argument("--json", action="store_true", help="print one JSON object")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        config = DeepTrafficConfig(
            engine=args.engine,
            lanes_side=args.lanes_side,
            patches_ahead=args.patches_ahead,
            patches_behind=args.patches_behind,
            frames_per_run=args.frames,
            other_agents=args.other_agents,
        )
        result = evaluate(fixed_policy(args.policy, seed=args.seed), config, runs=args.runs, seed=args.seed)
    except ValueError as error:
        message = str(error)
        for name, flag in _FLAGS.items():  # name the flag the user typed, not the field it sets
            message = re.sub(rf"\b{name}=", f"{flag}=", message)
        print(f"error: {message}", file=sys.stderr)
        return 2
    summary = result.summary()
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"{args.policy}: mean {summary['mean']:.2f} mph, sd {summary['sd']:.2f}, "
            f"median {summary['median']:.2f} over {summary['runs']} runs of {args.frames} frames"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
