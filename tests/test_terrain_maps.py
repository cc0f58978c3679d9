"""The height maps of the terrain types (issue #38 item 6): each generator's shape and range, stairs and slopes
against IsaacGymEnvs' formulas, `terrainProportions` -> column types, the mixed map as compiled into MuJoCo, its
config errors and its picture. No simulation: these run in about a second.
"""

from __future__ import annotations

import math
import re

import mujoco
import numpy as np
import pytest
import torch

from isaacgym_envs import terrain
from isaacgym_envs.config import TerrainConfig
from isaacgym_envs.terrain import generators
from isaacgym_envs.utils.errors import ConfigError

VS, HS = 0.005, 0.1  # IsaacGymEnvs' vertical and horizontal scales
SIZE = (8.0, 6.0)  # m, [x, y]: not square, so rows (y) and columns (x) cannot be mixed up
DIFFICULTIES = [0.0, 0.3, 0.9, 1.0]


def _draw(name: str, difficulty: float, seed: int = 0, **extra) -> np.ndarray:
    return generators.MIXED_TYPES[name](np.random.default_rng(seed), difficulty, SIZE, HS, **extra)


def _centre_square(heights: np.ndarray, side: float = 3.0) -> np.ndarray:
    """The flat platform's samples: IsaacGymEnvs' (n - platform) // 2 .. (n + platform) // 2 square."""
    p = int(side / HS)
    rows, cols = heights.shape
    return heights[(rows - p) // 2:(rows + p) // 2, (cols - p) // 2:(cols + p) // 2]


# -- each generator ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("difficulty", DIFFICULTIES)
@pytest.mark.parametrize("name", generators.TYPE_NAMES)
def test_each_generator_gives_a_tile_of_heights_in_its_range(name, difficulty):
    heights = _draw(name, difficulty)
    assert heights.shape == (60, 80) and heights.dtype == np.float64  # rows: y, columns: x
    np.testing.assert_allclose(heights / VS, np.round(heights / VS), atol=1e-9)  # whole height units
    slope_top = math.floor(0.4 * difficulty * (HS / VS) * 30) * VS  # int(slope (hs/vs) (width / 2)) units
    step = int((0.05 + 0.175 * difficulty) / VS) * VS
    obstacle = int((0.025 + 0.15 * difficulty) / VS) * VS
    low, high = {
        "smooth_slope": (0.0, slope_top),
        "rough_slope": (-0.1, slope_top + 0.1),
        "stairs_up": (-9 * step, 0.0),  # at most 9 treads of 0.3 m from an edge to the 3 m platform (60 samples)
        "stairs_down": (0.0, 9 * step),
        "discrete": (-obstacle, obstacle),
        "stepping_stones": (-10.0, 0.0),
    }[name]
    assert low - 1e-9 <= heights.min() and heights.max() <= high + 1e-9, (heights.min(), heights.max())
    if name == "discrete":  # blocks at +-max and +-max // 2 units (terrain_utils' height_range)
        units = int((0.025 + 0.15 * difficulty) / VS)
        assert set(np.round(np.unique(heights) / VS).astype(int)) <= {0, units, -units, units // 2, -units // 2}
    if name == "stepping_stones":
        assert set(np.unique(heights)) <= {-10.0, -VS, 0.0}  # holes, stones (1 unit low: max_height 0) and platform
        assert (heights == -10.0).any() and (heights == -VS).any()
    if name != "rough_slope":
        assert np.all(_centre_square(heights) == _centre_square(heights)[0, 0])  # the flat platform
    if name in ("discrete", "stepping_stones"):
        assert np.all(_centre_square(heights) == 0.0)


@pytest.mark.parametrize("name", ["rough_slope", "discrete", "stepping_stones"])
def test_random_types_draw_from_the_generator(name):
    a, b, c = _draw(name, 0.5, seed=1), _draw(name, 0.5, seed=1), _draw(name, 0.5, seed=2)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_rough_is_todays_bumps():
    heights = generators.rough(np.random.default_rng(0), 0.5, SIZE, HS, max_height=0.2, bump_size=0.4)
    assert heights.shape == (61, 81)  # both edges: neighbouring tiles share them
    assert 0.0 <= heights.min() and heights.max() <= 0.5 * 0.2


# -- against the formulas ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("difficulty", [0.1, 0.5, 0.9])
@pytest.mark.parametrize("name, sign", [("stairs_down", 1), ("stairs_up", -1)])
def test_stairs_have_the_formulas_treads_and_risers(name, sign, difficulty):
    """Along the tile's centre line, from its edge to the platform: treads of int(0.31 / 0.1) = 3 samples, each
    riser int((0.05 + 0.175 d) / 0.005) units high (up toward the centre for stairs down, down for stairs up), as many
    as fit before the 3 m platform."""
    heights = generators.MIXED_TYPES[name](None, difficulty, (8.0, 8.0), HS)
    profile = heights[40, :40]  # row 40: the centre line along x, from x = 0 to the centre
    riser = int((0.05 + 0.175 * difficulty) / VS) * VS
    levels = profile.reshape(-1, 1)[::3, 0][:10]  # one sample per 3-sample tread
    np.testing.assert_allclose(np.diff(levels), sign * riser, atol=1e-12)
    for k in range(9):
        assert np.all(profile[3 * k:3 * k + 3] == profile[3 * k])  # a tread is flat, 0.3 m deep
    # 80 samples, 3 off each side per step while the inner square is wider than 30: 9 steps
    assert profile[-1] == pytest.approx(sign * 9 * riser)
    np.testing.assert_allclose(_centre_square(heights, 2.6), sign * 9 * riser, atol=1e-12)


@pytest.mark.parametrize("difficulty", [0.2, 0.5, 0.9])
@pytest.mark.parametrize("name", ["smooth_slope", "rough_slope"])
def test_slopes_rise_at_the_formulas_angle(name, difficulty):
    """Along the centre line IsaacGymEnvs' pyramid rises at 0.4 x difficulty (rise over run), to a flat top at the
    height of the platform's corner; with `pit` it is the same slope down. The rough slope is that plus noise of at
    most 0.1 m."""
    for pit in (False, True):
        smooth = generators.smooth_slope(None, difficulty, (8.0, 8.0), HS, pit=pit)
        profile = smooth[40, :40]
        top = abs(profile[-1])
        ramp = np.nonzero(np.abs(profile) < top)[0]  # the sloped part, before the flat top
        assert len(ramp) >= 10
        fit = np.polyfit(ramp * HS, profile[ramp], 1)[0]
        expected = 0.4 * difficulty * (-1 if pit else 1)
        assert math.degrees(math.atan(fit)) == pytest.approx(math.degrees(math.atan(expected)), abs=0.3)
        units = int(0.4 * difficulty * (HS / VS) * 40)  # the pyramid's height at its apex, in units
        corner = int(units * (25 / 40) ** 2)  # clipped at the platform's corner, sample (25, 25)
        assert top == pytest.approx(corner * VS)
        if name == "rough_slope":
            rough = generators.rough_slope(np.random.default_rng(0), difficulty, (8.0, 8.0), HS, pit=pit)
            assert np.abs(rough - smooth).max() <= 0.1 + 1e-9 and np.abs(rough - smooth).max() > 0.05


# -- the mixed map ----------------------------------------------------------------------------------------------------
def test_isaacgymenvs_proportions_give_its_columns():
    """IsaacGymEnvs' AnymalTerrain.yaml (20 columns, [0.1, 0.1, 0.35, 0.25, 0.2]): its `j / numTerrains <
    cumulative proportion` test gives 2 smooth slopes, 2 rough slopes, 7 stairs up, 5 stairs down and 4 discrete
    columns, in that order, the first of each slope pair a pit (its `choice < 0.05` / `< 0.15` flips)."""
    types = terrain.column_types(TerrainConfig(type="mixed"))
    assert types == ([("smooth_slope", True), ("smooth_slope", False), ("rough_slope", True), ("rough_slope", False)]
                     + [("stairs_up", False)] * 7 + [("stairs_down", False)] * 5 + [("discrete", False)] * 4)


def test_a_sixth_proportion_gives_stepping_stones():
    cfg = TerrainConfig(type="mixed", numTerrains=8, terrainProportions=[0.125, 0.125, 0.25, 0.25, 0.125, 0.125])
    names = [name for name, _ in terrain.column_types(cfg)]
    assert names == ["smooth_slope", "rough_slope", "stairs_up", "stairs_up", "stairs_down", "stairs_down",
                     "discrete", "stepping_stones"]
    counts = {name: 0 for name in generators.TYPE_NAMES}
    for name, _ in terrain.column_types(TerrainConfig(type="mixed", numTerrains=40)):
        counts[name] += 1
    assert list(counts.values()) == [4, 4, 14, 10, 8, 0]  # 40 x the default shares


SMALL = dict(type="mixed", numLevels=3, numTerrains=8, mapLength=4.0, mapWidth=5.0, borderSize=1.0,
             terrainProportions=[0.125, 0.125, 0.25, 0.25, 0.125, 0.125])  # one or two columns of each type


def test_the_map_lays_out_levels_by_columns_with_difficulty_rising_by_level():
    cfg = TerrainConfig(**SMALL)
    heights = terrain.map_heights(cfg)
    assert heights.shape == (3 * 40 + 2 * 10, 8 * 50 + 2 * 10)  # rows: levels x mapLength / 0.1 + the border
    border = np.ones(heights.shape, bool)
    border[10:-10, 10:-10] = False
    assert np.all(heights[border] == 0.0)
    np.testing.assert_allclose(terrain.level_difficulty(cfg), [0.0, 1 / 3, 2 / 3])
    for column, (name, pit) in enumerate(terrain.column_types(cfg)):
        if name in ("smooth_slope", "stairs_up", "stairs_down"):  # no random draws: exactly the generator's tile
            for level in range(3):
                extra = {"pit": pit} if name == "smooth_slope" else {}
                tile = generators.MIXED_TYPES[name](None, level / 3, (5.0, 4.0), HS, **extra)
                block = heights[10 + 40 * level:10 + 40 * (level + 1), 10 + 50 * column:10 + 50 * (column + 1)]
                np.testing.assert_array_equal(block, tile)
    assert np.array_equal(terrain.map_heights(cfg), heights)  # the same seed, the same map


def test_the_compiled_heightfield_holds_the_maps_heights_below_zero_too():
    """MuJoCo rescales elevation data to [0, 1]: the geom sits at the lowest height and its span is the range, so the
    compiled heightfield (TerrainGrid) is the map, pits and stairs down included; tile centres are IsaacGymEnvs'
    env origins, and each spawns above its platform."""
    cfg = TerrainConfig(**SMALL)
    spec = mujoco.MjSpec.from_string('<mujoco><worldbody><geom name="floor" type="plane" size="0 0 0.1"/>'
                                     '</worldbody></mujoco>')
    terrain.add_to_spec(spec, cfg, "test")
    model = spec.compile()
    grid = terrain.TerrainGrid(cfg, model, torch.device("cpu"))
    heights = terrain.map_heights(cfg)
    assert heights.min() == pytest.approx(-10.0)  # the stepping stones' holes
    np.testing.assert_allclose(grid.heights.numpy(), heights, atol=1e-5)
    torch.testing.assert_close(grid.spacing, torch.tensor([HS, HS]))
    corner = grid.origin + 1.0  # the border
    torch.testing.assert_close(grid.tile_centre[2, 5], corner + torch.tensor([5.5 * 5.0, 2.5 * 4.0]))
    col, row = ((grid.tile_centre - grid.origin) / grid.spacing).round().long().unbind(-1)
    flat = grid.column_type != 1  # the flat platforms (all but the rough slope's): their own height
    torch.testing.assert_close(grid.spawn_height[:, flat], grid.heights[row, col][:, flat])
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert model.geom_pos[floor, 2] < heights.min()  # the drawn plane lies below the deepest pit
    assert grid.column_type.tolist() == [0, 1, 2, 2, 3, 3, 4, 5]


def test_static_friction_sets_the_heightfields_friction():
    spec = mujoco.MjSpec.from_string('<mujoco><worldbody><geom name="floor" type="plane" size="0 0 0.1" '
                                     'friction="0.5 0.01 0.001"/></worldbody></mujoco>')
    terrain.add_to_spec(spec, TerrainConfig(**SMALL, staticFriction=0.8), "test")
    model = spec.compile()
    hfield = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, terrain.HFIELD_NAME)
    np.testing.assert_allclose(model.geom_friction[hfield], [0.8, 0.01, 0.001])


# -- config errors -----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("values, message", [
    ({"terrainProportions": [0.5, 0.5]}, "task.terrain.terrainProportions=[0.5, 0.5] is not allowed: it must be 5 or "
                                         "6 fractions >= 0 summing to 1"),
    ({"terrainProportions": [0.1, 0.1, 0.35, 0.25, 0.3]}, "summing to 1, of [smooth slope, rough slope, stairs up"),
    ({"maxInitMapLevel": 10}, "task.terrain.maxInitMapLevel=10 is not allowed: it must be in 0..9"),
    ({"mapLength": 8.05}, "task.terrain.mapLength=8.05 is not allowed: it must be >= 0 and a multiple of "
                          "horizontalScale=0.1 m"),
    ({"mapWidth": 2.0}, "mapWidth=2.0 must be at least 3.0 m"),
    ({"type": "mixed", "levels": 3}, "task.terrain.levels=3 is not read by type='mixed'; it reads numLevels instead"),
    ({"type": "rough", "numTerrains": 4}, "task.terrain.numTerrains=4 is not read by type='rough'; it reads tiles"),
    ({"type": "hills"}, "task.terrain.type='hills' is not allowed; allowed: flat, rough, mixed"),
])
def test_bad_mixed_values_are_one_line_errors(values, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        TerrainConfig(**values)


# -- the picture -------------------------------------------------------------------------------------------------------
def test_the_picture_script_draws_the_map(tmp_path, capsys):
    from isaacgym_envs.terrain import plot

    out = tmp_path / "map.png"
    plot.main([f"out={out}", "numLevels=3", "numTerrains=6", "borderSize=1.0",
               "terrainProportions=[0.2,0.2,0.2,0.1,0.2,0.1]"])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
    assert f"wrote {out}" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="error: task.terrain.numLevels=0 is not allowed"):
        plot.main([f"out={out}", "numLevels=0"])
