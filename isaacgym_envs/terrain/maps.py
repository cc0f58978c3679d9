"""The whole map of a `task.terrain` config: its tiles' layout, each column's type, each level's difficulty, and the
heights of every sample (`map_heights`), which `add_to_spec` turns into the MuJoCo heightfield.

rough: `levels` rows (along y) of `tiles` tiles (along x), `tile_size` m each, sharing their edge samples; level k's
difficulty rises linearly from `difficulty[0]` to `difficulty[1]`.

mixed: IsaacGymEnvs' AnymalTerrain map (isaacgymenvs/tasks/anymal_terrain.py, `Terrain` with `curriculum`, 1.5.1):
`numLevels` rows of `numTerrains` columns of `mapWidth` x `mapLength` m tiles inside a `borderSize` m flat border,
each tile size / horizontalScale samples per side (tiles abut, as there). Level k has difficulty k / numLevels; column
j's type is the first of `terrainProportions`' cumulative sums above j / numTerrains, exactly IsaacGymEnvs' test, so
its default proportions give it the same columns. As there, the first half of each slope type's columns are pits
(negative slope) and the rest hills. Our rows are IsaacGymEnvs' first heightfield axis (its x, our y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from isaacgym_envs.config import TerrainConfig
from isaacgym_envs.terrain import generators
from isaacgym_envs.terrain.generators import MIXED_TYPES, SLOPES, TYPE_NAMES


@dataclass(frozen=True)
class MapLayout:
    """Where the tiles lie in the heightfield, and what a world's patch is (all m; x along columns, y along rows)."""

    levels: int  # rows of tiles (along y), one difficulty each
    tiles: int  # tiles per level (along x)
    tile_size: tuple[float, float]  # [x, y]
    extent: tuple[float, float]  # [x, y], the whole heightfield (tiles and border)
    border: float  # flat ground between the heightfield's edge and the first tile
    start_level: int  # curriculum: the highest level a world may start at
    whole_map_patch: bool  # False (rough): a world stays on its level's row; True (mixed): anywhere on the map
    keep_tile: bool  # True (mixed): a world keeps its column (its terrain type) for good, as in IsaacGymEnvs


def map_layout(cfg: TerrainConfig) -> MapLayout:
    if cfg.type == "mixed":
        hs = cfg.horizontalScale
        border = round(cfg.borderSize / hs)
        ncol = cfg.numTerrains * round(cfg.mapWidth / hs) + 2 * border
        nrow = cfg.numLevels * round(cfg.mapLength / hs) + 2 * border
        return MapLayout(cfg.numLevels, cfg.numTerrains, (cfg.mapWidth, cfg.mapLength), ((ncol - 1) * hs,
                         (nrow - 1) * hs), border * hs, cfg.maxInitMapLevel, whole_map_patch=True, keep_tile=True)
    return MapLayout(cfg.levels, cfg.tiles, (cfg.tile_size[0], cfg.tile_size[1]),
                     (cfg.tiles * cfg.tile_size[0], cfg.levels * cfg.tile_size[1]), 0.0, cfg.start_level,
                     whole_map_patch=False, keep_tile=False)


def level_difficulty(cfg: TerrainConfig) -> np.ndarray:
    """(levels,) the difficulty in [0, 1] of each level."""
    if cfg.type == "mixed":
        return np.arange(cfg.numLevels) / cfg.numLevels
    low, high = cfg.difficulty
    return np.linspace(low, high, cfg.levels) if cfg.levels > 1 else np.array([high])


def column_types(cfg: TerrainConfig) -> list[tuple[str, bool]]:
    """mixed: (type name of TYPE_NAMES, pit) of each column; rough: ("rough", False) for each."""
    if cfg.type != "mixed":
        return [("rough", False)] * cfg.tiles
    shares = cfg.terrainProportions
    bounds = [np.sum(shares[:i + 1]) for i in range(len(shares))]  # IsaacGymEnvs' cumulative `proportions`
    names = []
    for column in range(cfg.numTerrains):
        choice = column / cfg.numTerrains
        if choice < bounds[0]:
            names.append("smooth_slope")
        elif choice < bounds[1]:
            names.append("rough_slope")
        elif choice < bounds[3]:
            names.append("stairs_up" if choice < bounds[2] else "stairs_down")
        elif choice < bounds[4]:
            names.append("discrete")
        else:
            names.append("stepping_stones")
    pits = set()
    for name in SLOPES:  # IsaacGymEnvs flips the slope below the middle of the type's share
        columns = [j for j, other in enumerate(names) if other == name]
        pits.update(columns[:math.ceil(len(columns) / 2)])
    return [(name, j in pits) for j, name in enumerate(names)]


def column_type_ids(cfg: TerrainConfig) -> list[int]:
    """Each column's index in TYPE_NAMES (mixed), or -1 (rough)."""
    return [TYPE_NAMES.index(name) if name in TYPE_NAMES else -1 for name, _ in column_types(cfg)]


def map_heights(cfg: TerrainConfig) -> np.ndarray:
    """(nrow, ncol) m, the ground heights on the heightfield's grid (row r: y, column c: x, from the map's -x, -y
    corner, `resolution` (rough) or `horizontalScale` (mixed) m apart), drawn from `cfg.seed`."""
    rng = np.random.default_rng(cfg.seed)
    return _mixed_heights(cfg, rng) if cfg.type == "mixed" else _rough_heights(cfg, rng)


def _rough_heights(cfg: TerrainConfig, rng: np.random.Generator) -> np.ndarray:
    size_x, size_y = cfg.tile_size
    cells_x, cells_y = round(size_x / cfg.resolution), round(size_y / cfg.resolution)
    heights = np.zeros((cfg.levels * cells_y + 1, cfg.tiles * cells_x + 1))
    for level, difficulty in enumerate(level_difficulty(cfg)):
        for tile in range(cfg.tiles):
            fine = generators.rough(rng, difficulty, (size_x, size_y), cfg.resolution, max_height=cfg.max_height,
                                    bump_size=cfg.bump_size)
            r0, c0 = level * cells_y, tile * cells_x
            heights[r0:r0 + cells_y + 1, c0:c0 + cells_x + 1] = fine
    return heights


def _mixed_heights(cfg: TerrainConfig, rng: np.random.Generator) -> np.ndarray:
    hs = cfg.horizontalScale
    cells_x, cells_y, border = round(cfg.mapWidth / hs), round(cfg.mapLength / hs), round(cfg.borderSize / hs)
    heights = np.zeros((cfg.numLevels * cells_y + 2 * border, cfg.numTerrains * cells_x + 2 * border))
    for column, (name, pit) in enumerate(column_types(cfg)):  # IsaacGymEnvs' order: column by column
        for level in range(cfg.numLevels):
            extra = {"pit": pit} if name in SLOPES else {}
            tile = MIXED_TYPES[name](rng, level / cfg.numLevels, (cfg.mapWidth, cfg.mapLength), hs,
                                     vertical_scale=cfg.verticalScale, **extra)
            r0, c0 = border + level * cells_y, border + column * cells_x
            heights[r0:r0 + cells_y, c0:c0 + cells_x] = tile
    return heights
