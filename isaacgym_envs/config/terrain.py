"""`task.terrain`: the ground, flat, a tiled rough heightfield or IsaacGymEnvs' mixed map (isaacgym_envs/terrain/
builds them)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import List, Literal, Optional, get_args

from isaacgym_envs.config.values import require_positive
from isaacgym_envs.utils.errors import ConfigError

# flat: the task's floor plane; rough: the tiled bumps; mixed: IsaacGymEnvs' AnymalTerrain map of slopes, stairs,
# obstacles and stepping stones
TerrainType = Literal["flat", "rough", "mixed"]
TERRAIN_TYPES: tuple[TerrainType, ...] = get_args(TerrainType)
# IsaacGymEnvs' terrainProportions, in its order; the 6th is optional (its `else` branch)
PROPORTION_NAMES = ("smooth slope", "rough slope", "stairs up", "stairs down", "discrete", "stepping stones")
PLATFORM_SIZE = 3.0  # m, the flat square at the centre of every mixed tile (IsaacGymEnvs' platform_size)
# Keys only one of the two maps reads -> what the other map reads instead (a changed value there is an error, not a
# silent no-op).
ROUGH_ONLY = {"levels": "numLevels", "tiles": "numTerrains", "tile_size": "mapWidth and mapLength",
              "difficulty": "the level: difficulty = level / numLevels", "max_height": "terrainProportions",
              "bump_size": "terrainProportions", "resolution": "horizontalScale", "start_level": "maxInitMapLevel"}
MIXED_ONLY = {"numLevels": "levels", "numTerrains": "tiles", "mapLength": "tile_size", "mapWidth": "tile_size",
              "terrainProportions": "max_height and bump_size", "maxInitMapLevel": "start_level",
              "horizontalScale": "resolution", "verticalScale": "nothing: its heights are not quantized",
              "borderSize": "nothing: its map has no flat border"}


@dataclass
class TerrainConfig:
    """The ground (isaacgym_envs/terrain/ builds it; docs/terrain.md documents it). rough: one heightfield of
    `levels` x `tiles` tiles replaces the task's floor plane; a level's bumps are `max_height` x its difficulty high.
    Each world spawns at the centre of a tile of its level and may walk across that level's row of tiles; its episode
    ends (as a time-out) when its root comes within `border` of the row's edge, so it never leaves its level or the
    map. mixed: IsaacGymEnvs' AnymalTerrain map under its own key names (camelCase below): `numLevels` rows of
    `numTerrains` tiles, the type of each column from `terrainProportions`; a world keeps its column and walks
    anywhere on the map. Ground slopes are `randomization.terrain.slope_deg`."""

    type: str = "flat"  # flat: the task's floor plane; rough: the tiled bumps; mixed: IsaacGymEnvs' map
    levels: int = 10  # rough: rows of tiles (along y), difficulty rising linearly from difficulty[0] to difficulty[1]
    tiles: int = 4  # rough: tiles per level (along x), each with its own random ground
    tile_size: List[float] = field(default_factory=lambda: [8.0, 8.0])  # rough: m, [x, y]
    difficulty: List[float] = field(default_factory=lambda: [0.0, 1.0])  # rough: of the first and the last level
    max_height: float = 0.1  # rough: m, the bumps' height at difficulty 1 (heights are U(0, difficulty x max_height))
    bump_size: float = 0.4  # rough: m between the random heights (bilinear in between)
    resolution: float = 0.1  # rough: m per heightfield cell
    border: float = 1.0  # m: an episode ends (time-out) when the root comes this close to its patch's edge
    # true: a world moves up a level after an episode whose root got `promote_distance` from its spawn point, down
    # after one that ended in a fall short of it (legged_gym's terrain curriculum); past the last level it goes to a
    # random one. With a commanded distance (legged tasks) the rule is IsaacGymEnvs': up past half a tile's length,
    # down short of `demote_fraction` x the commanded distance. false: every reset draws a level at random.
    curriculum: bool = True
    start_level: int = 0  # rough, curriculum: each world starts at a level drawn from 0..start_level
    promote_distance: float = 3.0  # m, the curriculum's bar for tasks without a commanded distance
    # With a commanded distance: down a level when the episode's root ended closer to its spawn point than this
    # fraction of it (IsaacGymEnvs 1.5.1: 0.25; legged_gym: 0.5)
    demote_fraction: float = 0.25
    seed: int = 0  # the heightfield's random heights (the same ground for every run of one config)
    # The heightfield's sliding friction; null: the floor plane's (IsaacGymEnvs' staticFriction)
    staticFriction: Optional[float] = None
    # -- mixed: IsaacGymEnvs' AnymalTerrain keys (its task.env.terrain block is translated to these) -------------
    numLevels: int = 10  # rows of tiles (along y); level k has difficulty k / numLevels
    numTerrains: int = 20  # columns of tiles (along x), each of one type
    mapLength: float = 8.0  # m, a tile along y (the levels' direction: the curriculum's half-length bar)
    mapWidth: float = 8.0  # m, a tile along x
    # Fractions of the columns: [smooth slope, rough slope, stairs up, stairs down, discrete(, stepping stones)]
    terrainProportions: List[float] = field(default_factory=lambda: [0.1, 0.1, 0.35, 0.25, 0.2])
    maxInitMapLevel: int = 0  # curriculum: each world starts at a level drawn from 0..maxInitMapLevel
    horizontalScale: float = 0.1  # m between heightfield samples
    verticalScale: float = 0.005  # m, the heights' quantum (IsaacGymEnvs' int16 heightfield units)
    borderSize: float = 20.0  # m of flat ground around the tiles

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
        if self.type != "mixed" and self.promote_distance > reach:
            raise ConfigError(f"{key}.promote_distance={self.promote_distance} is not allowed: it must be at most "
                              f"{reach:g} m (from the centre of a level's first tile to the border at the row's "
                              f"end), or no world could reach it")
        if self.demote_fraction < 0 or (self.staticFriction is not None and self.staticFriction < 0):
            raise ConfigError(f"{key}: demote_fraction={self.demote_fraction} and staticFriction="
                              f"{self.staticFriction} must be >= 0")
        self._check_mixed(key)
        self._check_keys_of_the_other_map(key)

    def _check_mixed(self, key: str) -> None:
        require_positive(key, numLevels=self.numLevels, numTerrains=self.numTerrains, mapLength=self.mapLength,
                         mapWidth=self.mapWidth, horizontalScale=self.horizontalScale,
                         verticalScale=self.verticalScale)
        shares = self.terrainProportions
        if len(shares) not in (5, 6) or min(shares) < 0 or abs(sum(shares) - 1.0) > 1e-6:
            raise ConfigError(f"{key}.terrainProportions={shares} is not allowed: it must be 5 or 6 fractions >= 0 "
                              f"summing to 1, of [{', '.join(PROPORTION_NAMES)}]")
        if not 0 <= self.maxInitMapLevel < self.numLevels:
            raise ConfigError(f"{key}.maxInitMapLevel={self.maxInitMapLevel} is not allowed: it must be in "
                              f"0..{self.numLevels - 1} (numLevels={self.numLevels})")
        for name in ("mapLength", "mapWidth", "borderSize"):
            cells = getattr(self, name) / self.horizontalScale
            if abs(cells - round(cells)) > 1e-6 or getattr(self, name) < 0:
                raise ConfigError(f"{key}.{name}={getattr(self, name)} is not allowed: it must be >= 0 and a "
                                  f"multiple of horizontalScale={self.horizontalScale} m")
        if min(self.mapLength, self.mapWidth) < PLATFORM_SIZE or self.horizontalScale > 0.31:
            raise ConfigError(f"{key}: mapLength={self.mapLength} and mapWidth={self.mapWidth} must be at least "
                              f"{PLATFORM_SIZE} m (each tile's flat centre) and horizontalScale={self.horizontalScale}"
                              f" at most 0.31 m (a stair's width)")

    def _check_keys_of_the_other_map(self, key: str) -> None:
        """A key of the map not chosen, changed from its default, is a mistake: it would change nothing."""
        others = {"rough": MIXED_ONLY, "mixed": ROUGH_ONLY}.get(self.type, {})
        defaults = {f.name: (f.default_factory() if callable(f.default_factory) else f.default)
                    for f in fields(self) if f.name in others}
        for name, instead in others.items():
            if getattr(self, name) != defaults[name]:
                raise ConfigError(f"{key}.{name}={getattr(self, name)} is not read by type={self.type!r}; "
                                  f"it reads {instead} instead")
