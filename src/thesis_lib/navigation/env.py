"""The 2-D world of thesis 001 (Cordella 2018, sec. 5.2.3) as a gymnasium environment on pymunk.

A tracked ground robot (a 2 x 1 m box) must reach a target in a 20 x 20 m arena strewn with
2 x 1 m boxes, seeing only 16 range beams and the target's polar coordinates (thesis sec. 5.2.1).
The thesis describes the world in one paragraph; everything it leaves open is a field of
:class:`NavConfig`, whose documentation records, field by field, whether the value is the
thesis's (THESIS), one reading of an ambiguous passage (AMBIG, with the spec's ambiguity id) or a
reconstruction (REC). The spec of Part II (``navigation.md``, secs. 3.2-3.6, 4 and 8.1) is the
reference for every rule here.

- Observation (sec. 3.2): 16 ranges / max range in [0, 1], the target distance fed as 1/d
  (clipped at 10), and the heading error / pi in [-1, 1]: a flat float32 18-vector that the networks
  split as [0:16], [16:17], [17:18].
- Action (sec. 3.3): ``[v, omega]`` in ``[0, 1] x [-1, 1]``, clipped to the box, scaled by
  ``v_max`` (m/s) and ``omega_max`` (rad/s), held for one 0.2 s control period (4 physics substeps).
- Reward and termination (secs. 3.5-3.6): +100 when the target is closer than 1 m, -100 when the
  smallest range is below 1 m (collision wins when both hold), otherwise the shaping term of
  eq. 5.3, by default ``-d / D / n**2``; 500 control steps truncate without a terminal reward.
- Reset (sec. 3.6): in ``"thesis"`` mode a goal moves only the target and the robot goes on from
  where it stands; a collision or a time-out re-draws everything.
- Physics (sec. 4.2): static walls and obstacles; the robot is a kinematic unicycle (training,
  E0) or a dynamic body dragged by a kinematic control body through velocity-limited joints
  (the "3-D dynamics" stand-in E1), so that contacts physically block it.
- Evaluation suites E0-E4 (sec. 8.1, :func:`suite`): dynamics, sensor noise, pose noise, latency,
  control jitter, unseen obstacle shapes, larger arenas. All realism fields are off by default.

The environment is registered on import as ``thesis_lib/MaplessNav-v0``; keyword arguments of
``gymnasium.make`` are :class:`NavConfig` fields (or ``config=``). Rendering lives in
:mod:`thesis_lib.navigation.render`.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
import pymunk

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.config import provenance_table as config_provenance_table

__all__ = [
    "NavConfig",
    "MaplessNavEnv",
    "LayoutError",
    "SUITES",
    "suite",
    "beam_angles",
    "nav_reward",
    "provenance_table",
    "OUTCOMES",
    "DiscreteActions",
    "discrete_action_grid",
]

SENSORS = ("laser", "depth")
BEAM_SCHEMES = ("centred", "left_closed", "linspace")
REWARD_FORMS = ("ratio", "product")
REWARD_DIST_NORMS = ("diagonal", "initial_distance", "none")
REWARD_N_UNITS = ("m", "normalized")
SHAPINGS = ("thesis", "none")
DISTANCE_FEATURES = ("reciprocal", "raw")
OBSERVATION_SCALES = ("normalized", "raw")
COLLISION_RULES = ("sensor", "contact", "either")
LAYOUTS = ("random", "fixed")
RESET_MODES = ("thesis", "full")
DYNAMICS = ("kinematic", "dynamic")
OBSTACLE_SHAPES = ("boxes", "mixed")
OUTCOMES = ("goal", "collision", "timeout", "none")

GRAVITY = 9.81
_WALL_THICKNESS = 1.0  # the walls are boxes outside the arena, so their inner faces are exactly 0 and L
_CIRCLE_SIDES = 32  # circles exposed as polygons (obstacle_polygons, rendering)

# Collision categories: walls and obstacles are seen by rays and collide with the robot; the target
# is a marker that nothing sees or touches (spec A12); rays and clearance queries have their own bit.
_CAT_WALL, _CAT_OBSTACLE, _CAT_ROBOT, _CAT_TARGET, _CAT_QUERY = 1, 2, 4, 8, 16
_SOLID = _CAT_WALL | _CAT_OBSTACLE
_RAY_FILTER = pymunk.ShapeFilter(categories=_CAT_QUERY, mask=_SOLID)
_OBSTACLE_QUERY_FILTER = pymunk.ShapeFilter(categories=_CAT_QUERY, mask=_CAT_OBSTACLE)
_SOLID_FILTER = pymunk.ShapeFilter(categories=_CAT_WALL, mask=pymunk.ShapeFilter.ALL_MASKS())
_ROBOT_FILTER = pymunk.ShapeFilter(categories=_CAT_ROBOT, mask=_SOLID)
_TARGET_FILTER = pymunk.ShapeFilter(categories=_CAT_TARGET, mask=0)


# ----------------------------------------------------------------------------------------------
# Configuration.


@dataclass(frozen=True)
class NavConfig:
    """Every setting of the 2-D navigation world (thesis 001 sec. 5.2, spec secs. 3-4 and 8.1).

    Each field names its provenance: THESIS (the thesis text, section given), AMBIG (a reading of
    an ambiguous passage, spec sec. 6 id given) or REC (a reconstruction where the thesis is
    silent; spec section given). The defaults are the training environment E0; every
    evaluation-realism field (sec. 8.1) defaults to off. Bad values raise ``ValueError`` naming
    the field and what it allows. The full list, with provenance, is below and in
    :func:`provenance_table`.
    """

    # --- arena and layout (thesis sec. 5.2.3, spec sec. 4.2) ---
    arena_size: float = setting(
        20.0, "THESIS §5.2.3", 'side of the square arena [m] ("20x20 m2")', low=2.0, high=1000.0
    )
    n_obstacles: int = setting(
        10,
        "REC §4.2 (A6)",
        'obstacles per layout ("multiple obstacles"; ablations 5, 15)',
        integer=True,
        low=0,
        high=10_000,
    )
    obstacle_size: tuple[float, float] = setting(
        (2.0, 1.0), "THESIS §5.2.3", "box obstacle length x width [m]", pair=True, low=0.05, high=100.0
    )
    obstacle_margin: float = setting(
        0.5,
        "REC §4.2",
        "obstacles closer than this to another obstacle are rejected [m]",
        low=0.0,
        high=100.0,
    )
    obstacle_centre_margin: float = setting(
        1.5, "REC §4.2", "obstacle centres are uniform in [m, L - m]^2 [m]", low=0.0, high=500.0
    )
    obstacle_shapes: str = setting(
        "boxes",
        "REC §8.1 (E3)",
        '"boxes": 2x1 boxes at 0 or 90 deg (THESIS); "mixed": each obstacle is a box, a circle or an L-wall '
        "with equal probability (unseen shapes)",
        choices=OBSTACLE_SHAPES,
    )
    circle_radius_range: tuple[float, float] = setting(
        (0.3, 1.0),
        "REC §8.1 (E3)",
        'radius range of circle obstacles in "mixed" [m]',
        pair=True,
        ordered=True,
        low=0.05,
        high=100.0,
    )
    lwall_arm_range: tuple[float, float] = setting(
        (1.5, 2.5),
        "REC §8.1 (E3)",
        'arm-length range of L-walls in "mixed" [m]',
        pair=True,
        ordered=True,
        low=0.1,
        high=100.0,
    )
    lwall_thickness: float = setting(
        0.3, "REC §8.1 (E3)", "thickness of the L-wall arms [m]", low=0.05, high=10.0
    )
    layout: str = setting(
        "random",
        "THESIS §5.2.3 / REC C13",
        '"random": a new layout at every full reset (THESIS); "fixed": one layout, drawn once from '
        "layout_seed, re-used at every reset (C13 ablation; start and target stay random)",
        choices=LAYOUTS,
    )
    layout_seed: int = setting(0, "REC C13", "seed of the fixed layout", integer=True, low=0, high=2**63 - 1)
    target_size: float = setting(
        1.0,
        "THESIS §5.2.3",
        "side of the (invisible, non-physical) target square [m]; drawing only",
        low=0.0,
        high=100.0,
    )
    target_clearance: float = setting(
        2.0, "REC §4.2", "target centre at least this far from any wall or obstacle [m]", low=0.0, high=100.0
    )
    start_clearance: float = setting(
        1.5,
        "REC §4.2",
        "start position (and the depth sensor origin) at least this far from any wall or obstacle [m]",
        low=0.0,
        high=100.0,
    )
    min_start_target_distance: float = setting(
        3.0, "REC §4.2", "smallest start-to-target distance [m]", low=0.0, high=10_000.0
    )
    max_start_target_distance: float | None = setting(
        None,
        "REC §8.1 (E4)",
        "largest start-to-target distance [m]; None: no limit (E4: 50 m)",
        low=0.0,
        high=10_000.0,
        optional=True,
    )
    max_sampling_attempts: int = setting(
        2000,
        "REC §4.2 (the book's choice)",
        "rejection-sampling tries per obstacle, target or start before the layout is re-drawn",
        integer=True,
        low=1,
        high=10_000_000,
    )
    max_layout_attempts: int = setting(
        20,
        "REC §4.2 (the book's choice)",
        "layouts tried before LayoutError is raised",
        integer=True,
        low=1,
        high=100_000,
    )
    robot_size: tuple[float, float] = setting(
        (2.0, 1.0), "THESIS §5.2.3", "robot box length x width [m]", pair=True, low=0.05, high=100.0
    )
    # --- sensor (thesis sec. 5.2.1, spec sec. 3.2) ---
    sensor: str = setting(
        "laser",
        "THESIS §5.2.1",
        '"laser": 180 deg FOV from the body centre; "depth": 90 deg FOV from the front',
        choices=SENSORS,
    )
    beam_scheme: str = setting(
        "centred",
        "AMBIG A1",
        'beam angles: "centred" sectors -84.375..84.375 deg; "left_closed" -90..78.75; "linspace" '
        "-90..90 (12 deg)",
        choices=BEAM_SCHEMES,
    )
    n_beams: int = setting(
        16, "THESIS §5.2.1", 'range beams ("16-dimensional vector")', integer=True, low=1, high=100_000
    )
    laser_fov_deg: float = setting(
        180.0, "THESIS §5.2.1", 'laser field of view [deg] ("between -90 and 90")', low=1.0, high=360.0
    )
    depth_fov_deg: float = setting(
        90.0, "THESIS §5.2.1", 'depth field of view [deg] ("from 180 to 90")', low=1.0, high=360.0
    )
    max_range: float = setting(
        5.0,
        "THESIS §5.2.1",
        "range that normalises the observation and that a beam with no return reads [m]",
        low=0.1,
        high=1000.0,
    )
    depth_max_range: float | None = setting(
        None,
        "AMBIG A15 / REC §8.1 (E2)",
        "physical limit of the depth camera [m]; None: max_range; a beam with no return within it reads "
        "max_range (E2: 4 m)",
        low=0.1,
        high=1000.0,
        optional=True,
    )
    depth_offset: float = setting(
        1.0,
        "AMBIG A15",
        'depth origin ahead of the body centre [m] ("forward position": the front edge)',
        low=0.0,
        high=100.0,
    )
    # --- task (thesis sec. 5.2.3, spec sec. 3.6) ---
    collision_range: float = setting(
        1.0,
        "THESIS §5.2.3",
        "collision when the smallest range is below this [m]; 0 disables the sensor rule",
        low=0.0,
        high=1000.0,
    )
    goal_radius: float = setting(
        1.0, "THESIS §5.2.3", "goal when the target distance is below this [m]", low=0.0, high=1000.0
    )
    max_steps: int = setting(
        500,
        "REC §3.6 (A5)",
        "control steps before truncation (MAX STEP)",
        integer=True,
        low=1,
        high=100_000_000,
    )
    collision_rule: str = setting(
        "sensor",
        "THESIS §5.2.3 / REC C9",
        '"sensor": smallest range < collision_range (THESIS); "contact": robot polygon overlaps a wall or '
        'obstacle (C9 ablation); "either": both count (E1, E3: contacts are "hardware damage")',
        choices=COLLISION_RULES,
    )
    # --- time and control (spec secs. 3.3, 4.2) ---
    physics_dt: float = setting(0.05, "REC §4.2 (A8)", "physics step [s]", low=1e-4, high=10.0, low_open=True)
    control_dt: float = setting(
        0.2,
        "REC §4.2 (A8)",
        "control period [s]; a multiple of physics_dt",
        low=1e-4,
        high=100.0,
        low_open=True,
    )
    v_max: float = setting(1.0, "REC §3.3 (A7)", "linear speed at action 1 [m/s]", low=0.0, high=100.0)
    omega_max: float = setting(
        1.0, "REC §3.3 (A7)", "angular speed at action +-1 [rad/s]", low=0.0, high=100.0
    )
    dynamics: str = setting(
        "kinematic",
        "REC §4.2 / §8.1 (E1)",
        '"kinematic": exact unicycle, contacts do not block; "dynamic": dynamic tracked body (tank joints), '
        "contacts block",
        choices=DYNAMICS,
    )
    # --- reward (thesis eq. 5.3, spec sec. 3.5) ---
    reward_goal: float = setting(
        100.0, "THESIS eq. 5.3", "reward when the target is reached", low=-1e9, high=1e9
    )
    reward_collision: float = setting(-100.0, "THESIS eq. 5.3", "reward on collision", low=-1e9, high=1e9)
    reward_form: str = setting(
        "ratio",
        "AMBIG A3",
        '"ratio": -d/n^2 (default); "product": -d*n^2 (the literal extraction, C8)',
        choices=REWARD_FORMS,
    )
    reward_dist_norm: str = setting(
        "diagonal",
        "AMBIG A3",
        "d normalised by the arena diagonal, by the episode's initial distance, or not at all",
        choices=REWARD_DIST_NORMS,
    )
    reward_n_units: str = setting(
        "m", "AMBIG A3", "n in metres, or normalised by max_range", choices=REWARD_N_UNITS
    )
    reward_n_min: float = setting(
        1.0, "REC §3.5", "n is clipped to [reward_n_min, max_range] metres", low=1e-3, high=1000.0
    )
    shaping: str = setting(
        "thesis",
        "THESIS eq. 5.3 / REC C7",
        '"thesis": the eq. 5.3 step term; "none": only the terminal rewards and -step_cost (C7 baseline)',
        choices=SHAPINGS,
    )
    step_cost: float = setting(0.01, "REC C7", 'per-step cost of shaping="none"', low=0.0, high=1e6)
    reward_progress: float = setting(
        0.0,
        "REC (Tai et al. 2017; issue 19)",
        "c of the progress term c (d_{t-1} - d_t) added to every non-terminal step's reward [1/m]; "
        "0: the thesis's reward",
        low=0.0,
        high=1e6,
    )
    # --- observation (thesis sec. 5.2.1, spec sec. 3.2) ---
    distance_feature: str = setting(
        "reciprocal",
        "THESIS §5.2.1 / REC C6",
        '"reciprocal": 1/max(d, distance_floor) (THESIS); "raw": d / raw_distance_scale (C6 baseline)',
        choices=DISTANCE_FEATURES,
    )
    distance_floor: float = setting(
        0.1,
        "REC §3.2",
        "floor of d in the reciprocal; the feature is clipped to 1/distance_floor",
        low=1e-3,
        high=100.0,
    )
    raw_distance_scale: float = setting(
        20.0 * math.sqrt(2.0),
        "REC §8.1 (E4)",
        "normaliser of the raw distance feature (the training arena's diagonal) [m]",
        low=1e-3,
        high=1e6,
    )
    observation_scale: str = setting(
        "normalized",
        "AMBIG A2",
        '"normalized": ranges / max_range and heading / pi; "raw": metres and radians',
        choices=OBSERVATION_SCALES,
    )
    include_prev_action: bool = setting(
        False,
        "THESIS §5.2.1 / REC §3.2",
        "append the previous (clipped) action: 20 dims (not in the thesis state)",
        boolean=True,
    )
    # --- reset (thesis sec. 5.2.3, spec sec. 3.6) ---
    reset_mode: str = setting(
        "thesis",
        "THESIS §5.2.3 / REC A13",
        '"thesis": after a goal only the target moves; "full": every reset re-draws everything (evaluation)',
        choices=RESET_MODES,
    )
    # --- dynamic body (spec sec. 8.1, E1); used only when dynamics="dynamic" ---
    robot_mass: float = setting(150.0, "REC §8.1 (A16)", "nominal robot mass [kg]", low=1e-3, high=1e6)
    robot_mass_rand: float = setting(
        0.0, "REC §8.1 (E1)", "mass drawn per episode in mass * [1 - r, 1 + r] (E1: 0.3)", low=0.0, high=0.99
    )
    friction_range: tuple[float, float] = setting(
        (0.7, 0.7),
        "REC §8.1 (E1)",
        "ground friction mu drawn per episode; the joints' force limit is mu m g (E1: 0.4-1.0)",
        pair=True,
        ordered=True,
        low=1e-3,
        high=10.0,
    )
    actuator_lag_range: tuple[float, float] = setting(
        (0.0, 0.0),
        "REC §8.1 (E1)",
        "first-order track-speed time constant drawn per episode [s] (E1: 0.1-0.3)",
        pair=True,
        ordered=True,
        low=0.0,
        high=100.0,
    )
    track_speed_max: float | None = setting(
        None,
        "REC §8.1 (E1)",
        "track speed saturation [m/s]; None: none (E1: 1.2)",
        low=1e-3,
        high=100.0,
        optional=True,
    )
    track_gauge: float = setting(0.8, "REC §4.2", "distance between the tracks [m]", low=1e-3, high=100.0)
    contact_friction: float = setting(
        0.3,
        "REC §8.1 (E1; the book's choice)",
        "friction of the robot against walls and obstacles (dynamic body)",
        low=0.0,
        high=10.0,
    )
    # --- sensor realism (spec sec. 8.1, E2) ---
    range_noise_const: float = setting(
        0.0,
        "REC §8.1 (E2)",
        "range noise sigma = const + prop r + quad r^2 [m] (E2 laser: 0.01)",
        low=0.0,
        high=100.0,
    )
    range_noise_prop: float = setting(
        0.0,
        "REC §8.1 (E2)",
        "proportional part of the range noise sigma (E2 laser: 0.01)",
        low=0.0,
        high=100.0,
    )
    range_noise_quad: float = setting(
        0.0,
        "REC §8.1 (E2)",
        "quadratic part of the range noise sigma [1/m] (E2 depth: 0.005)",
        low=0.0,
        high=100.0,
    )
    range_dropout: float = setting(
        0.0, "REC §8.1 (E2)", "probability that a beam reads max_range (E2: 0.02)", low=0.0, high=1.0
    )
    beam_jitter_deg: float = setting(
        0.0, "REC §8.1 (E2)", "sigma of the per-beam angular jitter [deg] (E2: 0.5)", low=0.0, high=90.0
    )
    range_quantum: float = setting(
        0.0, "REC §8.1 (E2)", "range quantisation step [m]; 0: none (E2: 0.01)", low=0.0, high=10.0
    )
    # --- pose-estimate realism for the target input (spec sec. 8.1, E3) ---
    gps_noise: float = setting(
        0.0, "REC §8.1 (E3)", "sigma of the white GPS position noise [m] (E3: 0.5)", low=0.0, high=1000.0
    )
    gps_bias_walk: float = setting(
        0.0,
        "REC §8.1 (E3)",
        "sigma of the GPS bias random-walk increment per control step [m] (E3: 0.02)",
        low=0.0,
        high=1000.0,
    )
    imu_yaw_noise_deg: float = setting(
        0.0, "REC §8.1 (E3)", "sigma of the white IMU yaw noise [deg] (E3: 2)", low=0.0, high=180.0
    )
    imu_yaw_bias_deg: float = setting(
        0.0, "REC §8.1 (E3)", "IMU yaw bias drawn per episode in [-b, b] [deg] (E3: 5)", low=0.0, high=180.0
    )
    obs_latency: tuple[int, int] = setting(
        (0, 0),
        "REC §8.1 (E3)",
        "observation latency drawn per episode in [lo, hi] control steps (E3: 1-2)",
        pair=True,
        ordered=True,
        integer=True,
        low=0,
        high=1000,
    )
    control_jitter: float = setting(
        0.0,
        "REC §8.1 (E3)",
        "control period drawn per step in control_dt * [1 - j, 1 + j] (E3: 0.2)",
        low=0.0,
        high=0.99,
    )

    def __post_init__(self) -> None:
        validate(self)
        ratio = self.control_dt / self.physics_dt
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ValueError(
                f"control_dt={self.control_dt!r} must be a whole multiple of physics_dt={self.physics_dt!r}"
            )
        if self.depth_max_range is not None and self.depth_max_range > self.max_range:
            raise ValueError(
                f"depth_max_range={self.depth_max_range!r} must be at most max_range={self.max_range!r}"
            )
        if self.collision_range >= self.max_range:
            raise ValueError(
                f"collision_range={self.collision_range!r} must be below max_range={self.max_range!r}"
            )
        if 2.0 * self.obstacle_centre_margin >= self.arena_size:
            raise ValueError(
                f"obstacle_centre_margin={self.obstacle_centre_margin!r} must be below arena_size / 2 = "
                f"{self.arena_size / 2!r}"
            )
        for name in ("target_clearance", "start_clearance"):
            if 2.0 * getattr(self, name) >= self.arena_size:
                raise ValueError(
                    f"{name}={getattr(self, name)!r} must be below arena_size / 2 = {self.arena_size / 2!r}"
                )
        if (
            self.max_start_target_distance is not None
            and self.max_start_target_distance < self.min_start_target_distance
        ):
            raise ValueError(
                f"max_start_target_distance={self.max_start_target_distance!r} must be at least "
                f"min_start_target_distance={self.min_start_target_distance!r}"
            )

    # Derived quantities.
    @property
    def substeps(self) -> int:
        """Physics substeps per control period (4 by default)."""
        return int(round(self.control_dt / self.physics_dt))

    @property
    def sensor_limit(self) -> float:
        """The physical reach of the active sensor [m]: max_range, or depth_max_range for depth."""
        if self.sensor == "depth" and self.depth_max_range is not None:
            return self.depth_max_range
        return self.max_range

    @property
    def fov(self) -> float:
        """The active sensor's field of view [rad]."""
        return math.radians(self.laser_fov_deg if self.sensor == "laser" else self.depth_fov_deg)

    @property
    def obs_dim(self) -> int:
        """18, or 20 with the previous action."""
        return self.n_beams + 2 + (2 if self.include_prev_action else 0)

    @property
    def diagonal(self) -> float:
        return self.arena_size * math.sqrt(2.0)


NavConfig.__doc__ = parameters_docstring(NavConfig)


def provenance_table(config: NavConfig | None = None) -> list[dict[str, Any]]:
    """One row per :class:`NavConfig` field: name, value, default, provenance tag and description.

    The book's hyper-parameter appendix renders this table (spec sec. 7, "with provenance column").
    """
    return config_provenance_table(config or NavConfig())


# ----------------------------------------------------------------------------------------------
# Evaluation suites (spec sec. 8.1).

SUITES: tuple[str, ...] = ("E0", "E1", "E2", "E3", "E4-40", "E4-60")

_E1 = dict(
    dynamics="dynamic",
    robot_mass_rand=0.3,
    friction_range=(0.4, 1.0),
    actuator_lag_range=(0.1, 0.3),
    track_speed_max=1.2,
    collision_rule="either",
)
_E2_COMMON = dict(range_dropout=0.02, beam_jitter_deg=0.5, range_quantum=0.01)
_E2_LASER = dict(range_noise_const=0.01, range_noise_prop=0.01)
_E2_DEPTH = dict(range_noise_quad=0.005, depth_max_range=4.0)
_E3_POSE = dict(
    gps_noise=0.5,
    gps_bias_walk=0.02,
    imu_yaw_noise_deg=2.0,
    imu_yaw_bias_deg=5.0,
    obs_latency=(1, 2),
    control_jitter=0.2,
    obstacle_shapes="mixed",
)


def suite(name: str, sensor: str = "laser", **overrides: Any) -> NavConfig:
    """The configuration of evaluation suite ``name`` (spec sec. 8.1), for ``sensor``.

    - ``"E0"``: nominal, the training distribution (kinematic robot).
    - ``"E1"``: "3-D dynamics" stand-in: dynamic tracked body, mass 150 kg +-30 %, friction
      0.4-1.0, actuator lag 0.1-0.3 s, track saturation 1.2 m/s, contacts count as collisions.
    - ``"E2"``: sensor realism: laser range noise N(0, (0.01 + 0.01 r)^2), depth N(0, (0.005 r^2)^2)
      with a 4 m limit; both with dropout 0.02, angular jitter 0.5 deg, 1 cm quantisation.
    - ``"E3"``: the "real" stand-in: E1 + E2 + GPS noise 0.5 m with a random-walk bias, IMU yaw
      noise 2 deg with a bias of up to 5 deg, 1-2 steps of observation latency, +-20 % control
      jitter, unseen obstacle shapes (circles, L-walls).
    - ``"E4-40"``, ``"E4-60"``: 40 x 40 and 60 x 60 m arenas with the E0 obstacle density
      (10 per 400 m^2) and start-to-target distances up to 50 m (the 1/d claim, C6).

    Every suite resets fully (``reset_mode="full"``). ``overrides`` are further NavConfig fields.
    """
    if name not in SUITES:
        raise ValueError(f"name={name!r} is not allowed; choose one of {', '.join(map(repr, SUITES))}")
    if sensor not in SENSORS:
        raise ValueError(f"sensor={sensor!r} is not allowed; choose one of {', '.join(map(repr, SENSORS))}")
    settings: dict[str, Any] = {"sensor": sensor, "reset_mode": "full"}
    e2 = {**_E2_COMMON, **(_E2_LASER if sensor == "laser" else _E2_DEPTH)}
    if name == "E1":
        settings.update(_E1)
    elif name == "E2":
        settings.update(e2)
    elif name == "E3":
        settings.update({**_E1, **e2, **_E3_POSE})
    elif name.startswith("E4"):
        side = float(name.split("-")[1])
        base = NavConfig()
        settings.update(
            arena_size=side,
            n_obstacles=int(round(base.n_obstacles * (side / base.arena_size) ** 2)),
            max_start_target_distance=50.0,
        )
    settings.update(overrides)
    return NavConfig(**settings)


# ----------------------------------------------------------------------------------------------
# Geometry helpers.


def beam_angles(
    scheme: str = "centred", n_beams: int = 16, sensor: str = "laser", *, fov_deg: float | None = None
) -> np.ndarray:
    """Robot-frame beam angles [rad], counter-clockwise positive, index 0 the rightmost (spec A1).

    The field of view is 180 deg for the laser and 90 deg for the depth camera (thesis sec. 5.2.1)
    unless ``fov_deg`` is given. With ``step = fov / n_beams`` and ``half = fov / 2``:
    ``"centred"`` gives ``-half + step (i + 1/2)`` (the default: -84.375 .. 84.375 deg for the
    laser), ``"left_closed"`` gives ``-half + step i`` (-90 .. 78.75 deg) and ``"linspace"`` spreads
    ``n_beams`` angles over the closed interval (12 deg apart for 16 laser beams).
    """
    if scheme not in BEAM_SCHEMES:
        raise ValueError(
            f"scheme={scheme!r} is not allowed; choose one of {', '.join(map(repr, BEAM_SCHEMES))}"
        )
    if sensor not in SENSORS:
        raise ValueError(f"sensor={sensor!r} is not allowed; choose one of {', '.join(map(repr, SENSORS))}")
    if not isinstance(n_beams, (int, np.integer)) or isinstance(n_beams, bool) or n_beams < 1:
        raise ValueError(f"n_beams={n_beams!r} must be a positive integer")
    fov = math.radians(fov_deg if fov_deg is not None else (180.0 if sensor == "laser" else 90.0))
    half, step, i = fov / 2.0, fov / n_beams, np.arange(n_beams, dtype=np.float64)
    if scheme == "centred":
        return -half + step * (i + 0.5)
    if scheme == "left_closed":
        return -half + step * i
    return np.linspace(-half, half, n_beams) if n_beams > 1 else np.zeros(1)


def _wrap(angle: float) -> float:
    """``angle`` wrapped into (-pi, pi]."""
    wrapped = math.atan2(math.sin(angle), math.cos(angle))
    return math.pi if wrapped <= -math.pi else wrapped


def nav_reward(
    config: NavConfig,
    d: float,
    min_range: float,
    *,
    goal: bool = False,
    collision: bool = False,
    initial_distance: float | None = None,
    previous_distance: float | None = None,
) -> float:
    """The reward of eq. 5.3 (thesis sec. 5.2.2) at a post-step state, under ``config``'s reading.

    Collision wins over goal (spec sec. 3.5). Otherwise, with ``shaping="thesis"``, the step term is
    ``-d_hat / n**2`` (``"ratio"``) or ``-d_hat * n**2`` (``"product"``), where ``d_hat`` is ``d``
    divided by the arena diagonal, by ``initial_distance`` or by nothing, and ``n`` is
    ``min_range`` clipped to ``[reward_n_min, max_range]`` metres (divided by ``max_range`` when
    ``reward_n_units="normalized"``); with ``shaping="none"`` it is ``-step_cost``. With
    ``reward_progress = c > 0`` the step term also gains ``c (previous_distance - d)``, the progress
    toward the target over the step (Tai et al. 2017; not in the thesis).
    """
    if collision:
        return float(config.reward_collision)
    if goal:
        return float(config.reward_goal)
    progress = 0.0
    if config.reward_progress > 0.0:
        if previous_distance is None:
            raise ValueError("reward_progress > 0 needs previous_distance")
        progress = config.reward_progress * (float(previous_distance) - float(d))
    if config.shaping == "none":
        return progress - float(config.step_cost)
    if config.reward_dist_norm == "diagonal":
        d_hat = d / config.diagonal
    elif config.reward_dist_norm == "initial_distance":
        if initial_distance is None:
            raise ValueError("reward_dist_norm='initial_distance' needs initial_distance")
        d_hat = d / max(initial_distance, 1e-6)
    else:
        d_hat = d
    n = min(max(min_range, config.reward_n_min), config.max_range)
    if config.reward_n_units == "normalized":
        n /= config.max_range
    return progress + float(-d_hat / (n * n) if config.reward_form == "ratio" else -d_hat * n * n)


class LayoutError(RuntimeError):
    """A layout (obstacles, target, start) could not be drawn within the sampling budget."""


class _Obstacle(NamedTuple):
    """One obstacle: its kind, its convex polygon pieces (world frame) and, for a circle, (x, y, r)."""

    kind: str
    polygons: tuple[np.ndarray, ...]
    circle: tuple[float, float, float] | None = None

    def outline(self) -> list[np.ndarray]:
        if self.circle is None:
            return [p.copy() for p in self.polygons]
        cx, cy, r = self.circle
        t = np.linspace(0.0, 2.0 * math.pi, _CIRCLE_SIDES, endpoint=False)
        return [np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])]


_QUARTER_TURNS = (
    np.array([[1, 0], [0, 1]]),
    np.array([[0, -1], [1, 0]]),
    np.array([[-1, 0], [0, -1]]),
    np.array([[0, 1], [-1, 0]]),
)


def _box(cx: float, cy: float, hx: float, hy: float) -> np.ndarray:
    return np.array(
        [[cx - hx, cy - hy], [cx + hx, cy - hy], [cx + hx, cy + hy], [cx - hx, cy + hy]], dtype=np.float64
    )


# ----------------------------------------------------------------------------------------------
# The environment.


class MaplessNavEnv(gym.Env):
    """Map-less navigation of a tracked robot from 16 ranges (thesis 001 sec. 5.2), on pymunk.

    Parameters
    ----------
    config : NavConfig, optional
        The world's settings (default ``NavConfig()``, the training environment E0).
    render_mode : {None, "rgb_array"}
        ``"rgb_array"`` makes :meth:`render` return a top-down RGB frame.
    **overrides
        :class:`NavConfig` fields that replace those of ``config``.

    Notes
    -----
    One :meth:`step` is one control period: the clipped action ``[v, omega]`` is held for
    ``config.substeps`` physics steps, then the sensor is read and the reward and termination of
    spec secs. 3.5-3.6 are computed from that post-step state. ``reset(seed=..., options=...)``
    accepts ``options["mode"]`` (``"thesis"`` or ``"full"``, default ``config.reset_mode``) and,
    to place a scenario by hand (figures, tests), ``options["obstacles"]`` (a list of convex
    ``(k, 2)`` world-frame polygons), ``options["pose"]`` (``(x, y, yaw)``) and
    ``options["target"]`` (``(x, y)``); anything not given is sampled with the rules of spec
    sec. 4.2. A reset with an explicit seed, or with a scenario, is always a full reset.

    The termination rule (sensor range or contact) and the reward use the current measured ranges
    (noisy under E2) and the true target distance; the observation handed to the agent carries the
    pose-estimate noise and the latency of E3. ``info`` carries ``outcome``, ``d``, ``min_range``,
    ``pose``, ``unsensed_contact``, ``physical_contact``, ``path_length``, ``steps`` and a few
    more diagnostics (``heading``, ``sensor_collision``, ``goal_and_collision``, ``life_goals``,
    ``track_speeds``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(
        self, config: NavConfig | None = None, *, render_mode: str | None = None, **overrides: Any
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} is not allowed; choose None or 'rgb_array'")
        if config is not None and not isinstance(config, NavConfig):
            raise ValueError(f"config={config!r} must be a NavConfig or None")
        base = config if config is not None else NavConfig()
        if overrides:
            known = {spec.name for spec in fields(NavConfig)}
            unknown = sorted(set(overrides) - known)
            if unknown:
                raise ValueError(f"unknown NavConfig field(s) {', '.join(map(repr, unknown))}")
            base = replace(base, **overrides)
        self._config = base
        self.render_mode = render_mode
        cfg = base
        self._beams = beam_angles(cfg.beam_scheme, cfg.n_beams, cfg.sensor, fov_deg=math.degrees(cfg.fov))
        self.action_space = gym.spaces.Box(
            np.array([0.0, -1.0], np.float32), np.array([1.0, 1.0], np.float32), dtype=np.float32
        )
        self.observation_space = gym.spaces.Box(*self._observation_bounds(), dtype=np.float32)
        self._space: pymunk.Space | None = None
        self._obstacles: list[_Obstacle] = []
        self._fixed_obstacles: list[_Obstacle] | None = None
        self._target = np.zeros(2)
        self._last_outcome: str | None = None
        self._noise_rng: np.random.Generator | None = None
        self._physics_rng: np.random.Generator | None = None
        self._layout_version = 0  # bumped whenever obstacles or target change (render cache key)
        self._trajectory: list[tuple[float, float]] = []
        self._ranges = np.full(cfg.n_beams, cfg.max_range)
        self._steps = 0
        self._path_length = 0.0
        self._d0 = self._d_prev = 0.0
        self._life_goals = 0

    # ---- public read-only views ----
    @property
    def config(self) -> NavConfig:
        """The environment's :class:`NavConfig`."""
        return self._config

    @property
    def pose(self) -> np.ndarray:
        """The robot's true pose ``[x, y, yaw]`` (metres, radians in (-pi, pi])."""
        body = self._require_body()
        x, y = body.position
        return np.array([x, y, _wrap(body.angle)])

    @property
    def target(self) -> np.ndarray:
        """The target centre ``[x, y]`` [m]."""
        return self._target.copy()

    @property
    def obstacle_polygons(self) -> list[np.ndarray]:
        """Every obstacle as convex ``(k, 2)`` world-frame polygons (an L-wall gives two, a circle a 32-gon).

        The arena walls are not included: they are the boundary of ``[0, arena_size]^2``.
        """
        return [poly for obstacle in self._obstacles for poly in obstacle.outline()]

    @property
    def trajectory(self) -> np.ndarray:
        """The robot centre at the episode start and after each control step, shape ``(steps + 1, 2)``."""
        return np.array(self._trajectory, dtype=np.float64).reshape(-1, 2)

    @property
    def last_ranges(self) -> np.ndarray:
        """The sensor ranges (metres, as measured, noise included) of the latest reset or step."""
        return self._ranges.copy()

    @property
    def beam_angles(self) -> np.ndarray:
        """The active sensor's robot-frame beam angles [rad], index 0 the rightmost."""
        return self._beams.copy()

    def sensor_origin(self) -> np.ndarray:
        """World position of the sensor: the body centre (laser) or ``depth_offset`` ahead (depth)."""
        x, y, yaw = self.pose
        if self._config.sensor == "depth":
            off = self._config.depth_offset
            return np.array([x + off * math.cos(yaw), y + off * math.sin(yaw)])
        return np.array([x, y])

    def robot_polygon(self) -> np.ndarray:
        """The robot box's four corners in the world frame, shape ``(4, 2)``."""
        x, y, yaw = self.pose
        hl, hw = self._config.robot_size[0] / 2.0, self._config.robot_size[1] / 2.0
        local = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
        c, s = math.cos(yaw), math.sin(yaw)
        return local @ np.array([[c, s], [-s, c]]) + np.array([x, y])

    # ---- sensing ----
    def scan(self, angles: Sequence[float] | np.ndarray) -> np.ndarray:
        """Noise-free ranges [m] along robot-frame ``angles`` (rad, CCW, 0 = forward) from the sensor origin.

        Rays see walls and obstacles only (not the robot, not the target); a ray with no return
        within ``max_range`` reads ``max_range``.
        """
        self._require_body()
        a = np.asarray(angles, dtype=np.float64).reshape(-1)
        x, y, yaw = self.pose
        ox, oy = self.sensor_origin()
        return self._raycast(ox, oy, yaw + a, self._config.max_range, self._config.max_range)

    def _raycast(
        self, ox: float, oy: float, world_angles: np.ndarray, length: float, miss: float
    ) -> np.ndarray:
        assert self._space is not None
        query = self._space.segment_query_first
        out = np.empty(world_angles.shape[0], dtype=np.float64)
        start = (ox, oy)
        for i, (c, s) in enumerate(zip(np.cos(world_angles).tolist(), np.sin(world_angles).tolist())):
            hit = query(start, (ox + length * c, oy + length * s), 0.0, _RAY_FILTER)
            out[i] = miss if hit is None else hit.alpha * length
        return out

    def _measure(self) -> np.ndarray:
        """The active sensor's ranges [m], with the E2 noise model when it is on."""
        cfg, rng = self._config, self._noise_rng
        body = self._require_body()
        x, y = body.position
        yaw = body.angle
        if cfg.sensor == "depth":
            x, y = x + cfg.depth_offset * math.cos(yaw), y + cfg.depth_offset * math.sin(yaw)
        angles = yaw + self._beams
        if cfg.beam_jitter_deg > 0.0:
            angles = angles + rng.normal(0.0, math.radians(cfg.beam_jitter_deg), cfg.n_beams)
        limit = cfg.sensor_limit
        ranges = self._raycast(x, y, angles, limit, math.inf)
        hits = np.isfinite(ranges)
        if cfg.range_noise_const > 0.0 or cfg.range_noise_prop > 0.0 or cfg.range_noise_quad > 0.0:
            r = np.where(hits, ranges, 0.0)
            sigma = cfg.range_noise_const + cfg.range_noise_prop * r + cfg.range_noise_quad * r * r
            ranges = np.where(
                hits, np.clip(ranges + sigma * rng.standard_normal(cfg.n_beams), 0.0, limit), ranges
            )
        if cfg.range_quantum > 0.0:
            ranges = np.where(hits, np.round(ranges / cfg.range_quantum) * cfg.range_quantum, ranges)
        if cfg.range_dropout > 0.0:
            ranges = np.where(rng.random(cfg.n_beams) < cfg.range_dropout, math.inf, ranges)
        return np.minimum(ranges, cfg.max_range)

    def _in_contact(self) -> bool:
        assert self._space is not None
        return bool(self._space.shape_query(self._robot_shape))

    # ---- observation ----
    def _observation_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        cfg = self._config
        r_high = 1.0 if cfg.observation_scale == "normalized" else cfg.max_range
        h_high = 1.0 if cfg.observation_scale == "normalized" else math.pi
        f_high = 1.0 / cfg.distance_floor
        low = [0.0] * cfg.n_beams + [0.0, -h_high]
        high = [r_high] * cfg.n_beams + [f_high, h_high]
        if cfg.include_prev_action:
            low += [0.0, -1.0]
            high += [1.0, 1.0]
        return np.array(low, np.float32), np.array(high, np.float32)

    def observation_from(
        self,
        ranges_m: Sequence[float] | np.ndarray,
        d: float,
        heading: float,
        prev_action: Sequence[float] | np.ndarray | None = None,
    ) -> np.ndarray:
        """The observation vector from raw quantities (so a deployed node builds the same features).

        Parameters
        ----------
        ranges_m : array of ``n_beams`` ranges [m]; NaN and +-inf (no return) read ``max_range``.
        d : target distance from the robot centre [m].
        heading : target bearing in the robot frame [rad] (wrapped into (-pi, pi]).
        prev_action : the previous ``[v, omega]`` action, used only with ``include_prev_action``.

        Returns
        -------
        float32 array: ranges / max_range clipped to [0, 1], the distance feature (1/max(d, 0.1)
        clipped to 10, or d / 28.28), heading / pi; metres and radians with
        ``observation_scale="raw"``; then the previous action when enabled.
        """
        cfg = self._config
        r = np.asarray(ranges_m, dtype=np.float64).reshape(-1)
        if r.shape[0] != cfg.n_beams:
            raise ValueError(f"ranges_m has {r.shape[0]} values; this env has n_beams={cfg.n_beams}")
        r = np.clip(np.where(np.isfinite(r), r, cfg.max_range), 0.0, cfg.max_range)
        d = float(d)
        f_max = 1.0 / cfg.distance_floor
        if not math.isfinite(d):
            feature = 0.0 if cfg.distance_feature == "reciprocal" else f_max
        elif cfg.distance_feature == "reciprocal":
            feature = min(1.0 / max(d, cfg.distance_floor), f_max)
        else:
            feature = min(max(d, 0.0) / cfg.raw_distance_scale, f_max)
        h = _wrap(float(heading))
        out = np.empty(cfg.obs_dim, dtype=np.float32)
        if cfg.observation_scale == "normalized":
            out[: cfg.n_beams] = r / cfg.max_range
            h /= math.pi
        else:
            out[: cfg.n_beams] = r
        out[cfg.n_beams] = feature
        out[cfg.n_beams + 1] = h
        if cfg.include_prev_action:
            a = np.zeros(2) if prev_action is None else np.asarray(prev_action, dtype=np.float64).reshape(2)
            out[cfg.n_beams + 2 :] = np.clip(a, [0.0, -1.0], [1.0, 1.0])
        return out

    def _target_polar(self, x: float, y: float, yaw: float) -> tuple[float, float]:
        dx, dy = self._target[0] - x, self._target[1] - y
        return math.hypot(dx, dy), _wrap(math.atan2(dy, dx) - yaw)

    def _estimated_polar(self) -> tuple[float, float]:
        """The target's (d, h) from the GPS/IMU pose estimate (E3), or the true ones when noise is off."""
        cfg, rng = self._config, self._noise_rng
        body = self._require_body()
        x, y = body.position
        yaw = body.angle
        if cfg.gps_bias_walk > 0.0:
            self._gps_bias = self._gps_bias + rng.normal(0.0, cfg.gps_bias_walk, 2)
        if cfg.gps_bias_walk > 0.0 or cfg.gps_noise > 0.0:
            noise = rng.normal(0.0, cfg.gps_noise, 2) if cfg.gps_noise > 0.0 else np.zeros(2)
            x, y = x + self._gps_bias[0] + noise[0], y + self._gps_bias[1] + noise[1]
        yaw = yaw + self._imu_bias
        if cfg.imu_yaw_noise_deg > 0.0:
            yaw = yaw + rng.normal(0.0, math.radians(cfg.imu_yaw_noise_deg))
        return self._target_polar(x, y, yaw)

    # ---- reset ----
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        cfg = self._config
        options = dict(options or {})
        mode = options.pop("mode", cfg.reset_mode)
        if mode not in RESET_MODES:
            raise ValueError(
                f"options['mode']={mode!r} is not allowed; choose one of {', '.join(map(repr, RESET_MODES))}"
            )
        scenario = {key: options.pop(key) for key in ("obstacles", "pose", "target") if key in options}
        if options:
            raise ValueError(
                f"unknown reset option(s) {', '.join(map(repr, sorted(options)))}; allowed: 'mode', "
                f"'obstacles', 'pose', 'target'"
            )
        if seed is not None or self._noise_rng is None:
            # Separate streams for the sensor/pose noise and the body randomisation, drawn from the
            # episode stream at seeding time only: layouts are the same whatever realism is on.
            self._noise_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
            self._physics_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
        target_only = (
            mode == "thesis"
            and self._last_outcome == "goal"
            and seed is None
            and not scenario
            and self._space is not None
        )
        if target_only:
            target_only = self._redraw_target()
        if not target_only:
            self._full_reset(scenario)
        return self._begin_episode(new_life=not target_only)

    def _full_reset(self, scenario: dict) -> None:
        cfg, rng = self._config, self.np_random
        given_obstacles = None
        if "obstacles" in scenario:
            given_obstacles = [self._obstacle_from_polygon(p) for p in scenario["obstacles"]]
        elif cfg.layout == "fixed":
            if self._fixed_obstacles is None:
                self._fixed_obstacles = self._sample_layout_obstacles(np.random.default_rng(cfg.layout_seed))
            given_obstacles = self._fixed_obstacles
        tries = cfg.max_layout_attempts
        for _ in range(tries):
            space = self._new_space()
            obstacles = (
                given_obstacles if given_obstacles is not None else self._try_sample_obstacles(space, rng)
            )
            if obstacles is None:
                continue
            if given_obstacles is not None:
                for obstacle in obstacles:
                    self._add_obstacle(space, obstacle)
            self._space = space
            pose = None
            if "pose" in scenario:
                pose = tuple(float(v) for v in np.asarray(scenario["pose"], dtype=np.float64).reshape(3))
            if "target" in scenario:
                target = np.asarray(scenario["target"], dtype=np.float64).reshape(2)
            else:
                target = self._sample_target(rng, None if pose is None else np.array(pose[:2]))
                if target is None:
                    continue
            if pose is None:
                pose = self._sample_start(rng, target)
                if pose is None:
                    continue
            break
        else:
            self._space = None
            raise LayoutError(
                f"could not draw a layout with n_obstacles={cfg.n_obstacles} in arena_size={cfg.arena_size} "
                f"(obstacle_margin={cfg.obstacle_margin}, target_clearance={cfg.target_clearance}, "
                f"start_clearance={cfg.start_clearance}) in {tries} layout attempt(s) of "
                f"max_sampling_attempts={cfg.max_sampling_attempts}; reduce n_obstacles or the clearances"
            )
        self._obstacles = list(obstacles)
        self._add_robot(space, pose)
        self._set_target(target)

    def _new_space(self) -> pymunk.Space:
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.collision_slop = 0.005
        L, t = self._config.arena_size, _WALL_THICKNESS
        for x0, y0, x1, y1 in (
            (-t, -t, 0.0, L + t),
            (L, -t, L + t, L + t),
            (0.0, -t, L, 0.0),
            (0.0, L, L, L + t),
        ):
            wall = pymunk.Poly(space.static_body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
            wall.filter, wall.friction, wall.elasticity = _SOLID_FILTER, 1.0, 0.0
            space.add(wall)
        self._target_body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        half = self._config.target_size / 2.0 if self._config.target_size > 0 else 0.05
        marker = pymunk.Poly.create_box(self._target_body, (2 * half, 2 * half))
        marker.sensor, marker.filter = True, _TARGET_FILTER
        space.add(self._target_body, marker)
        return space

    def _add_obstacle(self, space: pymunk.Space, obstacle: _Obstacle) -> None:
        shapes: list[pymunk.Shape] = []
        if obstacle.circle is not None:
            cx, cy, r = obstacle.circle
            shapes.append(pymunk.Circle(space.static_body, r, (cx, cy)))
        for poly in obstacle.polygons:
            shapes.append(pymunk.Poly(space.static_body, [tuple(v) for v in poly.tolist()]))
        for shape in shapes:
            shape.filter = pymunk.ShapeFilter(categories=_CAT_OBSTACLE, mask=pymunk.ShapeFilter.ALL_MASKS())
            shape.friction, shape.elasticity = 1.0, 0.0
            space.add(shape)

    @staticmethod
    def _obstacle_from_polygon(polygon: Any) -> _Obstacle:
        poly = np.asarray(polygon, dtype=np.float64)
        if poly.ndim != 2 or poly.shape[1] != 2 or poly.shape[0] < 3 or not np.all(np.isfinite(poly)):
            raise ValueError(
                f"options['obstacles'] entries must be (k, 2) finite vertex arrays with k >= 3, got shape "
                f"{poly.shape}"
            )
        return _Obstacle("polygon", (poly,))

    def _draw_obstacle(self, rng: np.random.Generator) -> _Obstacle:
        cfg = self._config
        kind = "box" if cfg.obstacle_shapes == "boxes" else ("box", "circle", "lwall")[int(rng.integers(3))]
        m, L = cfg.obstacle_centre_margin, cfg.arena_size
        cx, cy = (float(v) for v in rng.uniform(m, L - m, 2))
        if kind == "box":
            a, b = cfg.obstacle_size[0] / 2.0, cfg.obstacle_size[1] / 2.0
            hx, hy = (a, b) if rng.random() < 0.5 else (b, a)  # "two possible orientations"
            return _Obstacle("box", (_box(cx, cy, hx, hy),))
        if kind == "circle":
            return _Obstacle("circle", (), (cx, cy, float(rng.uniform(*cfg.circle_radius_range))))
        a, b = (float(v) for v in rng.uniform(*cfg.lwall_arm_range, 2))
        t = min(cfg.lwall_thickness, a, b)
        arms = (
            np.array([[0.0, 0.0], [a, 0.0], [a, t], [0.0, t]]),
            np.array([[0.0, t], [t, t], [t, b], [0.0, b]]),
        )
        turn = _QUARTER_TURNS[int(rng.integers(4))]
        centre = np.array([a / 2.0, b / 2.0])
        return _Obstacle("lwall", tuple((arm - centre) @ turn.T + np.array([cx, cy]) for arm in arms))

    def _overlaps(self, space: pymunk.Space, obstacle: _Obstacle) -> bool:
        """Whether ``obstacle`` inflated by ``obstacle_margin`` touches an obstacle already in ``space``."""
        margin = self._config.obstacle_margin
        queries: list[pymunk.Shape] = [
            pymunk.Poly(space.static_body, [tuple(v) for v in p.tolist()], radius=margin)
            for p in obstacle.polygons
        ]
        if obstacle.circle is not None:
            cx, cy, r = obstacle.circle
            queries.append(pymunk.Circle(space.static_body, r + margin, (cx, cy)))
        for query in queries:
            query.filter = _OBSTACLE_QUERY_FILTER
            if space.shape_query(query):
                return True
        return False

    def _try_sample_obstacles(self, space: pymunk.Space, rng: np.random.Generator) -> list[_Obstacle] | None:
        placed: list[_Obstacle] = []
        for _ in range(self._config.n_obstacles):
            for _ in range(self._config.max_sampling_attempts):
                candidate = self._draw_obstacle(rng)
                if not self._overlaps(space, candidate):
                    self._add_obstacle(space, candidate)
                    placed.append(candidate)
                    break
            else:
                return None
        return placed

    def _sample_layout_obstacles(self, rng: np.random.Generator) -> list[_Obstacle]:
        for _ in range(self._config.max_layout_attempts):
            obstacles = self._try_sample_obstacles(self._new_space(), rng)
            if obstacles is not None:
                return obstacles
        raise LayoutError(
            f"could not place n_obstacles={self._config.n_obstacles} in arena_size={self._config.arena_size} "
            f"with obstacle_margin={self._config.obstacle_margin}; reduce n_obstacles"
        )

    def _clear(self, x: float, y: float, clearance: float) -> bool:
        assert self._space is not None
        return clearance <= 0.0 or self._space.point_query_nearest((x, y), clearance, _RAY_FILTER) is None

    def _distance_ok(self, p: np.ndarray, q: np.ndarray) -> bool:
        cfg = self._config
        dist = math.hypot(p[0] - q[0], p[1] - q[1])
        return dist >= cfg.min_start_target_distance and (
            cfg.max_start_target_distance is None or dist <= cfg.max_start_target_distance
        )

    def _sample_target(self, rng: np.random.Generator, robot_xy: np.ndarray | None) -> np.ndarray | None:
        cfg = self._config
        c, L = cfg.target_clearance, cfg.arena_size
        for _ in range(cfg.max_sampling_attempts):
            p = rng.uniform(c, L - c, 2)
            if (robot_xy is None or self._distance_ok(p, robot_xy)) and self._clear(p[0], p[1], c):
                return p
        return None

    def _sample_start(
        self, rng: np.random.Generator, target: np.ndarray
    ) -> tuple[float, float, float] | None:
        cfg = self._config
        c, L = cfg.start_clearance, cfg.arena_size
        for _ in range(cfg.max_sampling_attempts):
            x, y = (float(v) for v in rng.uniform(c, L - c, 2))
            yaw = float(rng.uniform(-math.pi, math.pi))
            if not self._distance_ok(np.array([x, y]), target) or not self._clear(x, y, c):
                continue
            if cfg.sensor == "depth":  # the depth origin must not start inside the collision range
                ox, oy = x + cfg.depth_offset * math.cos(yaw), y + cfg.depth_offset * math.sin(yaw)
                if not (c <= ox <= L - c and c <= oy <= L - c and self._clear(ox, oy, c)):
                    continue
            return x, y, yaw
        return None

    def _redraw_target(self) -> bool:
        """Thesis reset after a goal: a new target, collision-free, at least 3 m from the robot."""
        target = self._sample_target(self.np_random, self.pose[:2])
        if target is None:
            return False
        self._set_target(target)
        return True

    def _set_target(self, target: np.ndarray) -> None:
        self._target = np.array(target, dtype=np.float64)
        self._target_body.position = (float(self._target[0]), float(self._target[1]))
        assert self._space is not None
        self._space.reindex_shapes_for_body(self._target_body)
        self._layout_version += 1

    def _add_robot(self, space: pymunk.Space, pose: tuple[float, float, float]) -> None:
        cfg = self._config
        x, y, yaw = pose
        size = (cfg.robot_size[0], cfg.robot_size[1])
        if cfg.dynamics == "kinematic":
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            self._control = None
        else:
            prng = self._physics_rng
            assert prng is not None
            mass = cfg.robot_mass * (
                1.0
                + (
                    prng.uniform(-cfg.robot_mass_rand, cfg.robot_mass_rand)
                    if cfg.robot_mass_rand > 0
                    else 0.0
                )
            )
            lo, hi = cfg.friction_range
            mu = float(prng.uniform(lo, hi)) if hi > lo else lo
            lo, hi = cfg.actuator_lag_range
            self._lag = float(prng.uniform(lo, hi)) if hi > lo else lo
            self._body_params = {"mass": float(mass), "friction": mu, "actuator_lag": self._lag}
            body = pymunk.Body(mass, pymunk.moment_for_box(mass, size))
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = (x, y)
            # The top-down "tank" pattern: velocity-only joints (max_bias 0) whose force is the
            # ground friction; a contact, being a hard constraint, wins over them and blocks the body.
            pivot = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
            pivot.max_bias, pivot.max_force = 0.0, mu * mass * GRAVITY
            gear = pymunk.GearJoint(control, body, 0.0, 1.0)
            gear.max_bias, gear.max_force = 0.0, mu * mass * GRAVITY * size[0] / 4.0
            space.add(control, pivot, gear)
            self._control = control
        body.position, body.angle = (x, y), yaw
        shape = pymunk.Poly.create_box(body, size)
        shape.filter, shape.friction, shape.elasticity = _ROBOT_FILTER, cfg.contact_friction, 0.0
        space.add(body, shape)
        space.reindex_shapes_for_body(body)
        self._robot, self._robot_shape = body, shape
        self._tracks = [0.0, 0.0]

    def _begin_episode(self, *, new_life: bool):
        cfg = self._config
        rng = self._noise_rng
        assert rng is not None
        if new_life:
            self._life_goals = 0
            self._prev_action = np.zeros(2)
            self._gps_bias = np.zeros(2)
            b = math.radians(cfg.imu_yaw_bias_deg)
            self._imu_bias = float(rng.uniform(-b, b)) if b > 0.0 else 0.0
            lo, hi = cfg.obs_latency
            self._latency = int(rng.integers(lo, hi + 1)) if hi > lo else lo
        x, y, yaw = self.pose
        self._steps, self._path_length = 0, 0.0
        self._trajectory = [(x, y)]
        self._d0, heading = self._target_polar(x, y, yaw)
        self._d_prev = self._d0
        self._ranges = self._measure()
        d_est, h_est = self._estimated_polar()
        obs = self.observation_from(self._ranges, d_est, h_est, self._prev_action)
        self._obs_buffer: deque[np.ndarray] = deque([obs] * (self._latency + 1), maxlen=self._latency + 1)
        self._last_outcome = None
        self._layout_version += 1
        contact = self._in_contact()
        min_range = float(self._ranges.min())
        sensor_collision = min_range < cfg.collision_range
        info = self._info(
            "none", self._d0, heading, min_range, contact, sensor_collision=sensor_collision, both=False
        )
        return obs.copy(), info

    # ---- step ----
    def step(self, action):
        if self._space is None:
            raise RuntimeError("call reset() before step()")
        if self._last_outcome is not None:
            raise RuntimeError(f"the episode ended ({self._last_outcome}); call reset() before step()")
        cfg = self._config
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape[0] != 2 or not np.all(np.isfinite(a)):
            raise ValueError(f"action {action!r} must be two finite numbers [v, omega]")
        a = np.clip(a, (0.0, -1.0), (1.0, 1.0))
        v, w = float(a[0]) * cfg.v_max, float(a[1]) * cfg.omega_max
        period = cfg.control_dt
        if cfg.control_jitter > 0.0:
            period *= 1.0 + float(self._noise_rng.uniform(-cfg.control_jitter, cfg.control_jitter))
        dt = period / cfg.substeps
        body, space = self._robot, self._space
        contact = False
        px, py = body.position
        for _ in range(cfg.substeps):
            if self._control is None:
                self._drive_kinematic(v, w, dt)
            else:
                self._drive_dynamic(v, w, dt)
            space.step(dt)
            x, y = body.position
            self._path_length += math.hypot(x - px, y - py)
            px, py = x, y
            contact = contact or self._in_contact()
        self._steps += 1
        self._prev_action = a
        self._trajectory.append((px, py))
        yaw = body.angle
        d, heading = self._target_polar(px, py, yaw)
        self._ranges = self._measure()
        min_range = float(self._ranges.min())
        sensor_collision = min_range < cfg.collision_range
        if cfg.collision_rule == "sensor":
            collision = sensor_collision
        elif cfg.collision_rule == "contact":
            collision = contact
        else:
            collision = sensor_collision or contact
        goal = d < cfg.goal_radius
        terminated = collision or goal
        truncated = not terminated and self._steps >= cfg.max_steps
        outcome = "collision" if collision else "goal" if goal else "timeout" if truncated else "none"
        reward = nav_reward(
            cfg,
            d,
            min_range,
            goal=goal,
            collision=collision,
            initial_distance=self._d0,
            previous_distance=self._d_prev,
        )
        self._d_prev = d
        if outcome == "goal":
            self._life_goals += 1
        d_est, h_est = self._estimated_polar()
        self._obs_buffer.append(self.observation_from(self._ranges, d_est, h_est, a))
        obs = self._obs_buffer[0].copy()
        self._last_outcome = None if outcome == "none" else outcome
        info = self._info(
            outcome,
            d,
            heading,
            min_range,
            contact,
            sensor_collision=sensor_collision,
            both=collision and goal,
        )
        return obs, reward, terminated, truncated, info

    def _drive_kinematic(self, v: float, w: float, dt: float) -> None:
        """Exact unicycle over one substep: the chord of the arc, at the mid-arc heading."""
        body = self._robot
        half = 0.5 * w * dt
        chord = v * (math.sin(half) / half if abs(half) > 1e-12 else 1.0)
        psi = body.angle + half
        body.velocity = (chord * math.cos(psi), chord * math.sin(psi))
        body.angular_velocity = w

    def _drive_dynamic(self, v: float, w: float, dt: float) -> None:
        """Track speeds with saturation and first-order lag, fed to the kinematic control body."""
        cfg = self._config
        half_gauge = 0.5 * cfg.track_gauge
        left, right = v - w * half_gauge, v + w * half_gauge
        if cfg.track_speed_max is not None:
            cap = cfg.track_speed_max
            left, right = min(max(left, -cap), cap), min(max(right, -cap), cap)
        k = 1.0 - math.exp(-dt / self._lag) if self._lag > 0.0 else 1.0
        tl, tr = self._tracks
        tl, tr = tl + k * (left - tl), tr + k * (right - tr)
        self._tracks = [tl, tr]
        speed, turn = 0.5 * (tl + tr), (tr - tl) / cfg.track_gauge
        c, s = self._robot.rotation_vector
        assert self._control is not None
        self._control.velocity = (speed * c, speed * s)
        self._control.angular_velocity = turn

    def _info(
        self,
        outcome: str,
        d: float,
        heading: float,
        min_range: float,
        contact: bool,
        *,
        sensor_collision: bool,
        both: bool,
    ) -> dict:
        cfg = self._config
        if self._control is None:
            v, w = self._prev_action[0] * cfg.v_max, self._prev_action[1] * cfg.omega_max
            tracks = (v - 0.5 * w * cfg.track_gauge, v + 0.5 * w * cfg.track_gauge)
        else:
            tracks = (self._tracks[0], self._tracks[1])
        return {
            "outcome": outcome,
            "d": d,
            "heading": heading,
            "min_range": min_range,
            "pose": self.pose,
            "physical_contact": contact,
            "unsensed_contact": contact and not sensor_collision,
            "sensor_collision": sensor_collision,
            "goal_and_collision": both,
            "path_length": self._path_length,
            "steps": self._steps,
            "life_goals": self._life_goals,
            "track_speeds": tracks,
        }

    # ---- misc ----
    def _require_body(self) -> pymunk.Body:
        if self._space is None:
            raise RuntimeError("call reset() first")
        return self._robot

    @property
    def body_params(self) -> dict[str, float]:
        """The episode's dynamic-body parameters (mass, friction, actuator lag); empty when kinematic."""
        return (
            dict(self._body_params) if self._config.dynamics == "dynamic" and self._space is not None else {}
        )

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        # imported here, not at the top, so that the env imports without matplotlib; render.py does not
        # import this module at run time, so there is no cycle
        from thesis_lib.navigation.render import render_frame

        return render_frame(self, path=self.trajectory)


#: The 5 x 3 action grid of claim C14 (spec sec. 9, REC levels): angular velocities (units of omega_max)
#: and linear velocities (units of v_max); action ``i`` is ``(LINEAR[i // 5], ANGULAR[i % 5])``.
DISCRETE_ANGULAR: tuple[float, ...] = (-1.0, -0.5, 0.0, 0.5, 1.0)
DISCRETE_LINEAR: tuple[float, ...] = (0.2, 0.6, 1.0)


def discrete_action_grid(
    linear: Sequence[float] = DISCRETE_LINEAR, angular: Sequence[float] = DISCRETE_ANGULAR
) -> np.ndarray:
    """``(len(linear) * len(angular), 2)`` float32 actions ``[v, omega]``, linear-major, each in the
    action box."""
    linear, angular = np.asarray(linear, dtype=np.float32), np.asarray(angular, dtype=np.float32)
    if (
        linear.size == 0
        or angular.size == 0
        or linear.min() < 0
        or linear.max() > 1
        or np.abs(angular).max() > 1
    ):
        raise ValueError(
            f"linear levels must lie in [0, 1] and angular ones in [-1, 1], got {linear}, {angular}"
        )
    return np.stack(np.meshgrid(linear, angular, indexing="ij"), axis=-1).reshape(-1, 2)


class DiscreteActions(gym.ActionWrapper):
    """The world with a ``Discrete`` action space: action ``i`` executes row ``i`` of ``grid``
    (:func:`discrete_action_grid`), for value-based agents such as DQN (claim C14)."""

    def __init__(self, env: gym.Env, grid: np.ndarray | None = None) -> None:
        super().__init__(env)
        self.grid = discrete_action_grid() if grid is None else np.asarray(grid, dtype=np.float32)
        self.action_space = gym.spaces.Discrete(len(self.grid))

    def action(self, action: int) -> np.ndarray:
        if not self.action_space.contains(int(action)):
            raise ValueError(f"action must be an integer in [0, {len(self.grid)}), got {action!r}")
        return self.grid[int(action)]


gym.register(id="thesis_lib/MaplessNav-v0", entry_point="thesis_lib.navigation.env:MaplessNavEnv")
