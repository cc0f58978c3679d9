"""Height maps, one function per terrain type: `(rng, difficulty, size, resolution) -> heights`.

`rng` is a numpy Generator, `difficulty` in [0, 1], `size` the tile's [x, y] m, `resolution` m between samples; the
result is a float array of ground heights in m, rows along y and columns along x.

`rough` is this project's bumps. The others are IsaacGymEnvs' AnymalTerrain types, with its curriculum's
parameters for a difficulty (isaacgymenvs/tasks/anymal_terrain.py, `Terrain.curiculum`, IsaacGymEnvs 1.5.1) and the
formulas of isaacgym's `terrain_utils.py` (pyramid_sloped_terrain, random_uniform_terrain, pyramid_stairs_terrain,
discrete_obstacles_terrain, stepping_stones_terrain; the same code ships in legged_gym's setups). As there, each
works on integer heights in units of `vertical_scale` (its int16 heightfield), truncating where it truncates, and
each tile is size / resolution samples per side with a flat `PLATFORM_SIZE` square at its centre, where a robot
spawns. The random draws are ours (a seeded Generator instead of numpy's global state), so the maps are not
IsaacGymEnvs' sample for sample, but every shape and height comes from the same formula.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from isaacgym_envs.config.terrain import PLATFORM_SIZE

VERTICAL_SCALE = 0.005  # m per height unit (IsaacGymEnvs' vertical_scale)
STEP_WIDTH = 0.31  # m, a stair's tread (IsaacGymEnvs)
STONE_DISTANCE = 0.1  # m between stepping stones
STONE_DEPTH = -10.0  # m, the holes between stepping stones (terrain_utils' default depth)


def rough(rng: np.random.Generator, difficulty: float, size: tuple[float, float], resolution: float, *,
          max_height: float, bump_size: float) -> np.ndarray:
    """(cells_y + 1, cells_x + 1) m: random heights U(0, difficulty x `max_height`) on a `bump_size` grid, bilinear
    in between; both edges included (neighbouring tiles share them)."""
    size_x, size_y = size
    cells_x, cells_y = round(size_x / resolution), round(size_y / resolution)
    coarse_x, coarse_y = max(round(size_x / bump_size), 1), max(round(size_y / bump_size), 1)
    coarse = rng.uniform(0.0, 1.0, (coarse_y + 1, coarse_x + 1)) * difficulty * max_height
    u = np.linspace(0.0, coarse_x, cells_x + 1)
    v = np.linspace(0.0, coarse_y, cells_y + 1)
    rows = np.array([np.interp(u, np.arange(coarse_x + 1), line) for line in coarse])  # (coarse_y+1, cells_x+1)
    return np.array([np.interp(v, np.arange(coarse_y + 1), column) for column in rows.T]).T


# -- terrain_utils' formulas, on integer heights (first axis: IsaacGymEnvs' `width`, second: `length`) ---------------
def _tile(size: tuple[float, float], resolution: float) -> np.ndarray:
    return np.zeros((round(size[1] / resolution), round(size[0] / resolution)), dtype=np.int64)


def _pyramid_sloped(raw: np.ndarray, slope: float, platform_size: float, hs: float, vs: float) -> np.ndarray:
    """Heights max x u x v, u and v rising linearly from 0 at the edges to 1 at the centre lines (so the ground
    along a centre line rises at `slope`, rise over run), clipped to the height at the platform's corner: a flat top
    (slope > 0, a hill) or bottom (slope < 0, a pit) of `platform_size`."""
    width, length = raw.shape
    center_x, center_y = int(width / 2), int(length / 2)
    xx = ((center_x - np.abs(center_x - np.arange(width))) / center_x).reshape(width, 1)
    yy = ((center_y - np.abs(center_y - np.arange(length))) / center_y).reshape(1, length)
    max_height = int(slope * (hs / vs) * (width / 2))
    raw = raw + (max_height * xx * yy).astype(raw.dtype)
    half = int(platform_size / hs / 2)
    corner = raw[width // 2 - half, length // 2 - half]
    return np.clip(raw, min(corner, 0), max(corner, 0))


def _random_uniform(rng: np.random.Generator, raw: np.ndarray, min_height: float, max_height: float, step: float,
                    downsampled_scale: float, hs: float, vs: float) -> np.ndarray:
    """Adds noise: heights drawn from min..max in `step`s on a `downsampled_scale` grid, bilinear in between (what
    scipy's interp2d(kind='linear') gave there), rounded to units."""
    low, high, step_units = int(min_height / vs), int(max_height / vs), int(step / vs)
    choices = np.arange(low, high + step_units, step_units)
    width, length = raw.shape
    coarse = rng.choice(choices, (int(width * hs / downsampled_scale), int(length * hs / downsampled_scale)))
    x = np.linspace(0, width * hs, coarse.shape[0])
    y = np.linspace(0, length * hs, coarse.shape[1])
    along_y = np.array([np.interp(np.linspace(0, length * hs, length), y, line) for line in coarse])
    fine = np.array([np.interp(np.linspace(0, width * hs, width), x, column) for column in along_y.T]).T
    return raw + np.rint(fine).astype(raw.dtype)


def _pyramid_stairs(raw: np.ndarray, step_width: float, step_height: float, platform_size: float, hs: float,
                    vs: float) -> np.ndarray:
    """Concentric square steps `step_width` wide, each `step_height` above the last (below, when negative), up to a
    platform of at most `platform_size`."""
    width_units, height_units = max(int(step_width / hs), 1), int(step_height / vs)
    platform = int(platform_size / hs)
    raw = raw.copy()
    height, start_x, stop_x, start_y, stop_y = 0, 0, raw.shape[0], 0, raw.shape[1]
    while (stop_x - start_x) > platform and (stop_y - start_y) > platform:
        start_x, stop_x = start_x + width_units, stop_x - width_units
        start_y, stop_y = start_y + width_units, stop_y - width_units
        height += height_units
        raw[start_x:stop_x, start_y:stop_y] = height
    return raw


def _flat_platform(raw: np.ndarray, platform_size: float, hs: float) -> np.ndarray:
    platform = int(platform_size / hs)
    width, length = raw.shape
    raw[(width - platform) // 2:(width + platform) // 2, (length - platform) // 2:(length + platform) // 2] = 0
    return raw


def _discrete_obstacles(rng: np.random.Generator, raw: np.ndarray, max_height: float, min_size: float,
                        max_size: float, num_rects: int, platform_size: float, hs: float, vs: float) -> np.ndarray:
    """`num_rects` rectangles of sides min..max (in steps of 4 samples) at ±max and ±max/2 height, at random places
    on a 4-sample grid, then the flat platform."""
    height_units = int(max_height / vs)
    heights = [-height_units, -height_units // 2, height_units // 2, height_units]
    sides = range(int(min_size / hs), int(max_size / hs), 4)
    raw = raw.copy()
    width, length = raw.shape
    for _ in range(num_rects):
        side_x, side_y = rng.choice(sides), rng.choice(sides)
        start_x, start_y = rng.choice(range(0, width - side_x, 4)), rng.choice(range(0, length - side_y, 4))
        raw[start_x:start_x + side_x, start_y:start_y + side_y] = rng.choice(heights)
    return _flat_platform(raw, platform_size, hs)


def _stepping_stones(rng: np.random.Generator, raw: np.ndarray, stone_size: float, stone_distance: float,
                     max_height: float, platform_size: float, depth: float, hs: float, vs: float) -> np.ndarray:
    """Square stones `stone_size` wide, `stone_distance` apart, each row shifted at random, over holes `depth` deep;
    stone heights drawn from -max-1..max-1 units (terrain_utils' range: max_height 0 puts them 1 unit low)."""
    size, gap = max(int(stone_size / hs), 1), int(stone_distance / hs)
    height_units = int(max_height / vs)
    heights = np.arange(-height_units - 1, height_units, step=1)
    raw = np.full_like(raw, int(depth / vs))
    width, length = raw.shape
    across = raw if length >= width else raw.T  # rows of stones along the longer side, as there
    outer, inner = across.shape[1], across.shape[0]
    start_outer = 0
    while start_outer < outer:
        stop_outer = min(outer, start_outer + size)
        start_inner = int(rng.integers(0, size))
        across[0:max(0, start_inner - gap), start_outer:stop_outer] = rng.choice(heights)  # the first hole, filled
        while start_inner < inner:
            across[start_inner:min(inner, start_inner + size), start_outer:stop_outer] = rng.choice(heights)
            start_inner += size + gap
        start_outer += size + gap
    return _flat_platform(raw, platform_size, hs)


# -- IsaacGymEnvs' AnymalTerrain types ----------------------------------------------------------------------------
def smooth_slope(rng: np.random.Generator, difficulty: float, size: tuple[float, float], resolution: float, *,
                 vertical_scale: float = VERTICAL_SCALE, pit: bool = False) -> np.ndarray:
    """A pyramid of slope 0.4 x difficulty (rise over run) around the flat platform: a hill, or with `pit` a pit."""
    slope = difficulty * 0.4 * (-1 if pit else 1)
    return _pyramid_sloped(_tile(size, resolution), slope, PLATFORM_SIZE, resolution, vertical_scale) * vertical_scale


def rough_slope(rng: np.random.Generator, difficulty: float, size: tuple[float, float], resolution: float, *,
                vertical_scale: float = VERTICAL_SCALE, pit: bool = False) -> np.ndarray:
    """`smooth_slope` plus uniform noise of ±0.1 m in 0.025 m steps on a 0.2 m grid (the platform too)."""
    slope = difficulty * 0.4 * (-1 if pit else 1)
    raw = _pyramid_sloped(_tile(size, resolution), slope, PLATFORM_SIZE, resolution, vertical_scale)
    return _random_uniform(rng, raw, -0.1, 0.1, 0.025, 0.2, resolution, vertical_scale) * vertical_scale


def _step_height(difficulty: float) -> float:
    return 0.05 + 0.175 * difficulty  # m


def stairs_up(rng: np.random.Generator, difficulty: float, size: tuple[float, float], resolution: float, *,
              vertical_scale: float = VERTICAL_SCALE) -> np.ndarray:
    """Pyramid stairs down into the tile, 0.31 m treads and 0.05 + 0.175 x difficulty m risers: a robot at the
    centre climbs them on its way out (IsaacGymEnvs' negative step height)."""
    raw = _pyramid_stairs(_tile(size, resolution), STEP_WIDTH, -_step_height(difficulty), PLATFORM_SIZE, resolution,
                          vertical_scale)
    return raw * vertical_scale


def stairs_down(rng: np.random.Generator, difficulty: float, size: tuple[float, float], resolution: float, *,
                vertical_scale: float = VERTICAL_SCALE) -> np.ndarray:
    """Pyramid stairs up to the centre: a robot there walks down them on its way out."""
    raw = _pyramid_stairs(_tile(size, resolution), STEP_WIDTH, _step_height(difficulty), PLATFORM_SIZE, resolution,
                          vertical_scale)
    return raw * vertical_scale


def discrete(rng: np.random.Generator, difficulty: float, size: tuple[float, float], resolution: float, *,
             vertical_scale: float = VERTICAL_SCALE) -> np.ndarray:
    """40 rectangular blocks 1-2 m wide, ±(0.025 + 0.15 x difficulty) m and half that high or deep."""
    height = 0.025 + difficulty * 0.15
    raw = _discrete_obstacles(rng, _tile(size, resolution), height, 1.0, 2.0, 40, PLATFORM_SIZE, resolution,
                              vertical_scale)
    return raw * vertical_scale


def stepping_stones(rng: np.random.Generator, difficulty: float, size: tuple[float, float], resolution: float, *,
                    vertical_scale: float = VERTICAL_SCALE) -> np.ndarray:
    """Stones 2 - 1.8 x difficulty m wide, 0.1 m apart, over 10 m deep holes."""
    stone_size = 2 - 1.8 * difficulty
    raw = _stepping_stones(rng, _tile(size, resolution), stone_size, STONE_DISTANCE, 0.0, PLATFORM_SIZE, STONE_DEPTH,
                           resolution, vertical_scale)
    return raw * vertical_scale


# IsaacGymEnvs' types in its terrainProportions order (the 6th, stepping stones, optional)
MIXED_TYPES: dict[str, Callable[..., np.ndarray]] = {
    "smooth_slope": smooth_slope,
    "rough_slope": rough_slope,
    "stairs_up": stairs_up,
    "stairs_down": stairs_down,
    "discrete": discrete,
    "stepping_stones": stepping_stones,
}
TYPE_NAMES = tuple(MIXED_TYPES)
SLOPES = ("smooth_slope", "rough_slope")  # the types with a hill / pit sign
