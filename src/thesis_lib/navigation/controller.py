"""A hand-written reference controller for the navigation task: what the observation allows without learning.

Thesis 001 compares DDPG with nothing; the book sets a classical reactive controller beside it, so that a
reader can tell a hard task from a failed learner. It reads only the agent's observation (the ranges,
the distance feature and the heading, thesis sec. 5.2.1), keeps no memory, and steers by a potential
field in the spirit of Khatib (1986), written as a steering angle:

- the target pulls the steering angle toward the observed heading ``h``;
- each return whose clearance ``rho_i = r_i - collision_range`` is below ``rho_0`` turns the robot away
  from its side by ``k_rep (1/rho_i - 1/rho_0)`` radians; a return straight ahead turns it toward the
  side whose beams see more room. Turning away, rather than being pushed back, is what keeps the field
  out of its local minimum in front of an obstacle: the robot slides along it, at the clearance where
  the target's pull and the obstacle's push balance (a memoryless form of wall following).

The angular action is ``k_turn`` times the steering angle; the linear action falls with the cosine of
that angle and with the clearance ahead, to zero at ``stop_clearance``. The gains were set by hand on
100 E0 episodes (seed 777) that are none of the evaluation suites' (the spec names no controller: REC,
the book's choice).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.navigation.env import NavConfig, beam_angles

__all__ = ["ControllerConfig", "ReactiveController"]


@dataclass(frozen=True)
class ControllerConfig:
    """The reactive controller's gains and distances (REC: the book's choice, set by hand)."""

    influence: float = setting(
        2.0,
        "REC (the book's choice)",
        "clearance rho_0 below which a return repels [m]",
        low=0.0,
        low_open=True,
    )
    k_repulse: float = setting(
        0.3, "REC (the book's choice)", "gain of the repulsive term", low=0.0, high=1e6
    )
    ahead_deg: float = setting(
        5.0,
        "REC (the book's choice)",
        "a return within this bearing is straight ahead: it turns the robot toward the freer side [deg]",
        low=0.0,
        high=90.0,
    )
    k_turn: float = setting(
        1.5, "REC (the book's choice)", "angular action per radian of steering angle", low=0.0, high=1e6
    )
    stop_clearance: float = setting(
        0.15,
        "REC (the book's choice)",
        "clearance ahead (range minus collision_range) at which the linear action reaches 0 [m]",
        low=0.0,
        high=100.0,
    )
    slow_clearance: float = setting(
        1.2,
        "REC (the book's choice)",
        "clearance ahead from which the robot drives at full speed [m]",
        low=0.0,
        low_open=True,
        high=100.0,
    )
    front_half_angle_deg: float = setting(
        30.0,
        "REC (the book's choice)",
        "half-width of the sector that counts as ahead [deg]",
        low=0.0,
        high=180.0,
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.slow_clearance <= self.stop_clearance:
            raise ValueError(
                f"slow_clearance={self.slow_clearance!r} must be above stop_clearance={self.stop_clearance!r}"
            )


ControllerConfig.__doc__ = parameters_docstring(ControllerConfig)


class ReactiveController:
    """The potential-field controller as a batch policy: ``(B, obs_dim)`` -> ``(B, 2)`` actions ``[v, w]``.

    Parameters
    ----------
    env
        The settings of the world the observations come from: the beam angles, the range scale, the
        sensor's origin (the laser's at the body centre, the depth camera's ``depth_offset`` ahead) and
        the collision range (a clearance is a range minus ``collision_range``).
    config
        The gains (:class:`ControllerConfig`).
    """

    def __init__(self, env: NavConfig | None = None, config: ControllerConfig | None = None) -> None:
        env = NavConfig() if env is None else env
        config = ControllerConfig() if config is None else config
        if not isinstance(env, NavConfig):
            raise ValueError(f"env must be a NavConfig, got {type(env).__name__}")
        if not isinstance(config, ControllerConfig):
            raise ValueError(f"config must be a ControllerConfig, got {type(config).__name__}")
        if env.observation_scale != "normalized" or env.distance_feature != "reciprocal":
            raise ValueError(
                "the controller reads the thesis's observation: observation_scale='normalized' and "
                f"distance_feature='reciprocal', got {env.observation_scale!r} and {env.distance_feature!r}"
            )
        self.env, self.config = env, config
        angles = beam_angles(env.beam_scheme, env.n_beams, env.sensor, fov_deg=math.degrees(env.fov))
        origin = env.depth_offset if env.sensor == "depth" else 0.0
        self._n = env.n_beams
        self._cos, self._sin = np.cos(angles), np.sin(angles)
        self._origin = origin
        self._front = np.abs(angles) <= math.radians(config.front_half_angle_deg)
        if not self._front.any():
            self._front = np.abs(angles) == np.abs(angles).min()

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float64)
        if obs.ndim != 2 or obs.shape[1] != self.env.obs_dim:
            raise ValueError(f"obs must have shape (B, {self.env.obs_dim}), got {obs.shape}")
        cfg, env = self.config, self.env
        ranges = obs[:, : self._n] * env.max_range
        heading = obs[:, self._n + 1] * math.pi
        # each return within the influence clearance turns the robot away from its side; a return
        # straight ahead turns it toward the side with more free space
        bearing = np.arctan2(ranges * self._sin, self._origin + ranges * self._cos)
        clearance = np.maximum(ranges - env.collision_range, 1e-3)
        seen = ranges < env.sensor_limit - 1e-6  # a beam at its limit saw nothing
        push = np.where(
            seen & (clearance < cfg.influence), cfg.k_repulse * (1.0 / clearance - 1.0 / cfg.influence), 0.0
        )
        free_side = np.where(
            (ranges * self._sin).sum(axis=1, keepdims=True) >= 0.0, 1.0, -1.0
        )  # +1: more room on the left
        away = np.where(np.abs(bearing) < math.radians(cfg.ahead_deg), free_side, np.sign(bearing))
        steer = heading - (push * away).sum(axis=1)
        omega = np.clip(cfg.k_turn * steer, -1.0, 1.0)
        ahead = np.where(self._front, clearance, np.inf).min(axis=1)
        brake = np.clip((ahead - cfg.stop_clearance) / (cfg.slow_clearance - cfg.stop_clearance), 0.0, 1.0)
        v = brake * np.clip(np.cos(steer), 0.0, 1.0)
        return np.stack([v, omega], axis=1).astype(np.float32)
