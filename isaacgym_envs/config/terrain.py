"""`task.terrain`: the ground, flat or a tiled rough heightfield (isaacgym_envs/terrain.py builds it)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Literal, get_args

from isaacgym_envs.config.values import require_positive
from isaacgym_envs.utils.errors import ConfigError

TerrainType = Literal["flat", "rough"]  # flat: the task's floor plane; rough: the tiled heightfield
TERRAIN_TYPES: tuple[TerrainType, ...] = get_args(TerrainType)


@dataclass
class TerrainConfig:
    """The ground (isaacgym_envs/terrain.py builds it; docs/terrain.md documents it). rough: one heightfield of
    `levels` x `tiles` tiles replaces the task's floor plane; a level's bumps are `max_height` x its difficulty high.
    Each world spawns at the centre of a tile of its level and may walk across that level's row of tiles; its episode
    ends (as a time-out) when its root comes within `border` of the row's edge, so it never leaves its level or the
    map. Ground slopes are `randomization.terrain.slope_deg`."""

    type: str = "flat"  # flat: the task's floor plane; rough: the tiled heightfield
    levels: int = 10  # rows of tiles (along y), difficulty rising linearly from difficulty[0] to difficulty[1]
    tiles: int = 4  # tiles per level (along x), each with its own random ground
    tile_size: List[float] = field(default_factory=lambda: [8.0, 8.0])  # m, [x, y]
    difficulty: List[float] = field(default_factory=lambda: [0.0, 1.0])  # of the first and the last level, in [0, 1]
    max_height: float = 0.1  # m, the bumps' height at difficulty 1 (heights are U(0, difficulty x max_height))
    bump_size: float = 0.4  # m between the random heights (bilinear in between)
    resolution: float = 0.1  # m per heightfield cell
    border: float = 1.0  # m: an episode ends (time-out) when the root comes this close to its level row's edge
    # true: a world moves up a level after an episode whose root got `promote_distance` from its spawn point, down
    # after one that ended in a fall short of it (legged_gym's terrain curriculum); past the last level it goes to a
    # random one. false: every reset draws a level at random.
    curriculum: bool = True
    start_level: int = 0  # curriculum: each world starts at a level drawn from 0..start_level
    promote_distance: float = 3.0  # m
    seed: int = 0  # the heightfield's random heights (the same ground for every run of one config)

    def __post_init__(self) -> None:
        key = "task.terrain"
        if self.type not in TERRAIN_TYPES:
            raise ConfigError(f"{key}.type={self.type!r} is not allowed; allowed: {', '.join(TERRAIN_TYPES)} (slopes: "
                              f"task.randomization.terrain.slope_deg)")
        require_positive(key, levels=self.levels, tiles=self.tiles, bump_size=self.bump_size,
                         resolution=self.resolution, promote_distance=self.promote_distance)
        if len(self.tile_size) != 2 or min(self.tile_size) <= 2 * self.border:
            raise ConfigError(f"{key}.tile_size={self.tile_size} is not allowed: it must be [x, y] m, each more than "
                              f"2 x border={self.border}")
        low_high = self.difficulty
        if len(low_high) != 2 or not 0.0 <= low_high[0] <= low_high[1] <= 1.0:
            raise ConfigError(f"{key}.difficulty={low_high} is not allowed: it must be [first, last] with "
                              f"0 <= first <= last <= 1")
        if self.max_height < 0 or self.border < 0:
            raise ConfigError(f"{key}: max_height={self.max_height} and border={self.border} must be >= 0 (m)")
        if not 0 <= self.start_level < self.levels:
            raise ConfigError(f"{key}.start_level={self.start_level} is not allowed: it must be in 0..{self.levels - 1}"
                              f" (levels={self.levels})")
        reach = (self.tiles - 0.5) * self.tile_size[0] - self.border  # from the first tile's centre along the row
        if self.promote_distance > reach:
            raise ConfigError(f"{key}.promote_distance={self.promote_distance} is not allowed: it must be at most "
                              f"{reach:g} m (from the centre of a level's first tile to the border at the row's "
                              f"end), or no world could reach it")
