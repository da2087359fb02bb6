"""DeepTraffic as gymnasium environments: :class:`DeepTrafficEnv` (id ``thesis_lib/DeepTraffic-v0``),
a view of a :class:`~thesis_lib.highway.deeptraffic.TrafficBatch` of one road, and
:class:`DeepTrafficVectorEnv`, ``num_envs`` roads stepped together (thesis 002 sec. 5.1).

Both are views of the one implementation of the rules in :mod:`thesis_lib.highway.deeptraffic`, so
they cannot drift apart from the batch that the evaluation protocol runs.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from thesis_lib.highway.deeptraffic import (
    ACTIONS,
    EGO,
    MAX_MPH,
    MPH_PER_PX_FRAME,
    N_LANES,
    DeepTrafficConfig,
    Policy,
    TrafficBatch,
    check_clone_policy,
)
from thesis_lib.highway.render import render_road


class DeepTrafficEnv(gym.Env):
    """DeepTraffic as a gymnasium environment: a view of a :class:`TrafficBatch` of one road.

    One step is one decision: the action acts, then the game runs ``frames_per_decision`` frames.
    The reward is the mean speed (mph) over those frames (or the game's affine version). There are
    no terminal states (the safety system rules out collisions); an episode is truncated when
    another full decision interval would not fit in ``frames_per_run`` frames: 66 steps for 2000.

    ``settings`` are those of :class:`DeepTrafficConfig`; with ``other_agents > 0``, ``clone_policy``
    (a policy on a batch of observations, e.g. a frozen copy of the agent's) drives the clones.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self, render_mode: str | None = None, clone_policy: Policy | None = None, **settings: object
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} is not allowed; choose None or 'rgb_array'")
        self.config = DeepTrafficConfig(**settings)  # type: ignore[arg-type]
        check_clone_policy(self.config, clone_policy)
        self.clone_policy = clone_policy
        self.render_mode = render_mode
        self.action_space, self.observation_space = _spaces(self.config)
        self._batch: TrafficBatch | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        key = self.np_random.integers(0, 2**63, dtype=np.uint64)
        self._batch = TrafficBatch(
            self.config, np.array([key], dtype=np.uint64), clone_policy=self.clone_policy
        )
        return self._batch.observe()[0], self._info()

    def step(self, action):
        if self._batch is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        obs, reward = self._batch.decide(int(action))
        truncated = self._batch.frame >= self.config.full_decisions * self.config.frames_per_decision
        return obs[0], float(reward[0]), False, truncated, self._info()

    def _info(self) -> dict:
        batch = self._batch
        assert batch is not None
        return {
            "mph": float(batch.ego_mph[0]),
            "lane": int(batch.lane[0, EGO]),
            "gas": float(batch.gas[0, EGO]),
            "c": float(batch.safety[0, EGO]),
            "lane_change_ok": bool(batch.last_lane_change_ok[0]),
            "passed": int(batch.passed[0]),
            "frame": int(batch.frame),
        }

    @property
    def batch(self) -> TrafficBatch:
        """The underlying batch of one road (for rendering and inspection)."""
        if self._batch is None:
            raise RuntimeError("call reset() first")
        return self._batch

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return render_road(self.batch, 0)


class DeepTrafficVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` roads stepped together: the :class:`TrafficBatch` as a gymnasium vector env.

    Every road ends its episode on the same step (66 decisions for 2000 frames); the roads then
    start again at once with fresh keys, within that step (same-step autoreset): the returned
    observations are the new roads', the last ones are in ``info["final_obs"]``.
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}

    def __init__(self, num_envs: int, clone_policy: Policy | None = None, **settings: object) -> None:
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs={num_envs!r} must be a positive integer")
        self.config = DeepTrafficConfig(**settings)  # type: ignore[arg-type]
        check_clone_policy(self.config, clone_policy)
        self.clone_policy = clone_policy
        self.num_envs = num_envs
        self.single_action_space, self.single_observation_space = _spaces(self.config)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self._batch: TrafficBatch | None = None

    def _new_roads(self) -> np.ndarray:
        keys = self.np_random.integers(0, 2**63, size=self.num_envs, dtype=np.uint64)
        self._batch = TrafficBatch(self.config, keys, clone_policy=self.clone_policy)
        return self._batch.observe()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(seed)
        return self._new_roads(), {}

    def step(self, actions):
        if self._batch is None:
            raise RuntimeError("call reset() before step()")
        obs, reward = self._batch.decide(np.asarray(actions))
        done = self._batch.frame >= self.config.full_decisions * self.config.frames_per_decision
        truncated = np.full(self.num_envs, done)
        info: dict = {}
        if done:
            info = {"final_obs": obs, "_final_obs": truncated.copy()}
            obs = self._new_roads()
        return obs, reward.astype(np.float64), np.zeros(self.num_envs, dtype=bool), truncated, info


def _spaces(config: DeepTrafficConfig) -> tuple[gym.spaces.Discrete, gym.spaces.Box]:
    """The action space (the game's five actions) and the observation space of one road."""
    low, high = _observation_bounds(config)
    return gym.spaces.Discrete(len(ACTIONS)), gym.spaces.Box(low, high, dtype=np.float32)


def _observation_bounds(config: DeepTrafficConfig) -> tuple[np.ndarray, np.ndarray]:
    n = config.obs_dim
    if config.observation == "grid":
        high = 10.0 * MAX_MPH / MPH_PER_PX_FRAME / config.empty  # the 1.x ego stamp is 10 x c a
        return np.zeros(n, np.float32), np.full(n, max(1.0, high), np.float32)
    ego_low = np.array([0.0, 0.0, 0.0, 0.0], np.float32)
    ego_high = np.array([MAX_MPH, N_LANES - 1, 2.0, 1.0], np.float32)
    if config.observation == "relative":
        cells = config.window_lanes * config.window_rows
        return (
            np.concatenate([np.full(cells, -100.0, np.float32), ego_low]),
            np.concatenate([np.full(cells, MAX_MPH, np.float32), ego_high]),
        )
    lanes = config.window_lanes
    depth = max(config.patches_ahead, config.patches_behind)
    high = np.concatenate([np.tile([depth, MAX_MPH, depth, MAX_MPH], 1).repeat(lanes), np.ones(lanes)])
    return np.concatenate([np.zeros(5 * lanes, np.float32), ego_low]), np.concatenate(
        [high, ego_high]
    ).astype(np.float32)


gym.register(id="thesis_lib/DeepTraffic-v0", entry_point="thesis_lib.highway.env:DeepTrafficEnv")
