"""Pictures of a DeepTraffic road as RGB arrays (thesis 002 Figs 5.1, 5.2 and 5.4).

:func:`render_road` draws one road of a :class:`~thesis_lib.highway.deeptraffic.TrafficBatch` top-down,
as the game shows it (Fig 5.1): seven lanes, forward is up, game cars coloured by speed, the ego
in red, its clones (if any) in magenta. Overlays show what the ego's rules and learner see:
``"safety"`` the cells its safety system checks (Fig 5.2a: four patches ahead, and the lateral
bands of a lane change; red where they block), ``"perception"`` the learning-input cut-out
(Fig 5.2b). :func:`render_relative_grid` draws the
reconstructed relative grid of the FQI input (Fig 5.4). Everything is numpy rasterising, so that an
animation of hundreds of frames costs little.
"""

from __future__ import annotations

import numpy as np

from thesis_lib.highway.deeptraffic import (
    CAR_LENGTH_PX,
    CAR_WIDTH_PX,
    EGO,
    LANE_PX,
    MAX_MPH,
    MPH_PER_PX_FRAME,
    N_LANES,
    N_ROWS,
    PATCH_PX,
    TrafficBatch,
)

ROAD = np.array([60, 60, 66], np.uint8)
MARKING = np.array([200, 200, 200], np.uint8)
EGO_COLOUR = np.array([220, 30, 40], np.uint8)
CLONE_COLOUR = np.array([200, 60, 200], np.uint8)  # the ego's clones (otherAgents), if any
CLEAR = np.array([60, 200, 90], np.float64)
BLOCKED = np.array([240, 60, 50], np.float64)
WINDOW = np.array([90, 160, 255], np.float64)
OVERLAYS = (None, "safety", "perception")


def speed_colour(mph: np.ndarray) -> np.ndarray:
    """A blue (stopped) to yellow (80 mph) ramp, uint8 RGB, for cars coloured by speed."""
    t = np.clip(np.asarray(mph, dtype=float) / MAX_MPH, 0.0, 1.0)[..., None]
    slow, fast = np.array([40.0, 90.0, 220.0]), np.array([250.0, 220.0, 60.0])
    return ((1 - t) * slow + t * fast).astype(np.uint8)


def _tint(
    image: np.ndarray, top: int, bottom: int, left: int, right: int, colour: np.ndarray, alpha: float
) -> None:
    h, w = image.shape[:2]
    top, bottom, left, right = max(top, 0), min(bottom, h), max(left, 0), min(right, w)
    if top < bottom and left < right:
        patch = image[top:bottom, left:right].astype(np.float64)
        image[top:bottom, left:right] = ((1 - alpha) * patch + alpha * colour).astype(np.uint8)


def _cell_box(lane: int, row: int, scale: int) -> tuple[int, int, int, int]:
    return (
        int(row * PATCH_PX * scale),
        int((row + 1) * PATCH_PX * scale),
        int(lane * LANE_PX * scale),
        int((lane + 1) * LANE_PX * scale),
    )


def render_road(
    batch: TrafficBatch, run: int = 0, *, overlay: str | None = None, scale: int = 2
) -> np.ndarray:
    """Draw road ``run`` of ``batch`` as a (700 s, 140 s, 3) uint8 image, s = ``scale``.

    ``overlay`` is None, ``"safety"`` (Fig 5.2a) or ``"perception"`` (Fig 5.2b).
    """
    if overlay not in OVERLAYS:
        raise ValueError(f"overlay={overlay!r} is not allowed; choose one of {OVERLAYS}")
    if not 0 <= run < batch.n_runs:
        raise ValueError(f"run={run!r} must be in [0, {batch.n_runs - 1}]")
    if scale < 1:
        raise ValueError(f"scale={scale!r} must be at least 1")
    height, width = int(N_ROWS * PATCH_PX * scale), int(N_LANES * LANE_PX * scale)
    image = np.empty((height, width, 3), np.uint8)
    image[:] = ROAD
    for lane in range(1, N_LANES):  # dashed lane markings
        column = int(lane * LANE_PX * scale)
        for start in range(0, height, 8 * scale):
            image[start : start + 4 * scale, max(column - 1, 0) : column + 1] = MARKING
    mph = MPH_PER_PX_FRAME * batch.safety[run] * batch.gas[run]
    colours = speed_colour(mph)
    colours[1 : 1 + batch.config.other_agents] = CLONE_COLOUR
    colours[EGO] = EGO_COLOUR
    for car in range(batch.x.shape[1]):
        top, left = int(batch.y[run, car] * scale), int(batch.x[run, car] * scale)
        bottom, right = int(top + CAR_LENGTH_PX * scale), int(left + CAR_WIDTH_PX * scale)
        top_c, bottom_c, left_c, right_c = max(top, 0), min(bottom, height), max(left, 0), min(right, width)
        if top_c < bottom_c and left_c < right_c:
            image[top_c:bottom_c, left_c:right_c] = colours[car]
    if overlay == "safety":
        _draw_safety(image, batch, run, scale)
    elif overlay == "perception":
        _draw_perception(image, batch, run, scale)
    return image


def _draw_safety(image: np.ndarray, batch: TrafficBatch, run: int, scale: int) -> None:
    """Fig 5.2a: the ego's forward cells (1-4 patches ahead) and the cells of a lane change."""
    grid, empty = batch.grid[run], batch.config.empty
    x, y, gas = batch.x[run, EGO], batch.y[run, EGO], batch.gas[run, EGO]
    centre = int(np.floor((x + CAR_WIDTH_PX / 2) / LANE_PX))
    front = int(np.floor(y / PATCH_PX))
    for k in range(1, 5):
        row = front - k
        if 0 <= row < N_ROWS:
            colour = BLOCKED if grid[centre, row] < empty else CLEAR
            _tint(image, *_cell_box(centre, row, scale), colour, 0.45)
    lane = int(batch.lane[run, EGO])
    h = -3.0 * gas + np.arange(10)
    rows = np.floor(y / PATCH_PX + h[h < 4]).astype(int)
    for target in (lane - 1, lane + 1):
        if not 0 <= target < N_LANES:
            continue
        on_map = rows[(rows >= 0) & (rows < N_ROWS)]
        blocked = bool((grid[target, on_map] != empty).any())
        for row in on_map:
            _tint(image, *_cell_box(target, int(row), scale), BLOCKED if blocked else CLEAR, 0.35)


def _draw_perception(image: np.ndarray, batch: TrafficBatch, run: int, scale: int) -> None:
    """Fig 5.2b: the learning-input cut-out, each cell shaded by what the learner reads."""
    cfg = batch.config
    lane = int(batch.lane[run, EGO])
    front = int(np.floor(batch.y[run, EGO] / PATCH_PX))
    window = batch.window()[run]
    for p, row in enumerate(range(front - cfg.patches_ahead, front + cfg.patches_behind)):
        for g, target in enumerate(range(lane - cfg.lanes_side, lane + cfg.lanes_side + 1)):
            if 0 <= target < N_LANES and 0 <= row < N_ROWS:
                occupied = window[p, g] != cfg.empty
                _tint(image, *_cell_box(target, row, scale), BLOCKED if occupied else WINDOW, 0.4)


def render_relative_grid(batch: TrafficBatch, run: int = 0, *, cell_px: int = 12) -> np.ndarray:
    """Fig 5.4 (reconstructed): the relative grid, speed of each cell's car minus the ego's.

    Cells are coloured on a diverging ramp from -80 mph (blue, much slower than the ego) through
    0 (white) to +80 mph (red); empty cells show the potential 80 - v_ego, off-road cells black.
    """
    from dataclasses import replace

    cfg = replace(batch.config, observation="relative")
    obs = batch.observe("relative")[run]
    cells = obs[: cfg.window_lanes * cfg.window_rows].reshape(cfg.window_rows, cfg.window_lanes)
    t = np.clip(cells / MAX_MPH, -1.0, 1.0)[..., None]
    white, red, blue = (
        np.array([250.0, 250.0, 250.0]),
        np.array([200.0, 40.0, 40.0]),
        np.array([40.0, 70.0, 200.0]),
    )
    rgb = np.where(t >= 0, (1 - t) * white + t * red, (1 + t) * white - t * blue)
    rgb[cells <= -100.0] = 0.0
    image = np.repeat(np.repeat(rgb.astype(np.uint8), cell_px, axis=0), cell_px, axis=1)
    image[::cell_px] = image[:, ::cell_px] = 128  # cell borders
    return image
