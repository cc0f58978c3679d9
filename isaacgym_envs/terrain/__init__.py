"""The ground beyond a flat floor (`task.terrain`, docs/terrain.md): one MuJoCo heightfield of tiles by level and
column, and where each world stands on it.

- `generators`: one height-map function per terrain type, `(rng, difficulty, size, resolution) -> heights`: this
  project's `rough` bumps and IsaacGymEnvs' AnymalTerrain types (smooth and rough slopes, stairs up and down,
  discrete obstacles, stepping stones).
- `maps`: a config's whole map: the layout of its tiles, each column's type, each level's difficulty, the heights.
- `hfield`: `add_to_spec` (the map as a heightfield in place of the floor plane) and `TerrainGrid` (the compiled
  heightfield as torch tensors: the ground under any point).
- `scan`: the height scan's grid and yaw rotation (IsaacGymEnvs' measured points, quat_apply_yaw).
- `curriculum`: `Terrain`, each world's level and tile, start position, off-patch time-out, height scan and the
  curriculum.
- `plot`: `python -m isaacgym_envs.terrain.plot`, a top-view picture of a map.
"""

from isaacgym_envs.terrain.curriculum import Terrain
from isaacgym_envs.terrain.generators import TYPE_NAMES
from isaacgym_envs.terrain.hfield import HFIELD_NAME, TerrainGrid, add_to_spec
from isaacgym_envs.terrain.maps import MapLayout, column_types, level_difficulty, map_heights, map_layout
from isaacgym_envs.terrain.scan import MEASURED_POINTS_X, MEASURED_POINTS_Y

__all__ = ["HFIELD_NAME", "MEASURED_POINTS_X", "MEASURED_POINTS_Y", "TYPE_NAMES", "MapLayout", "Terrain",
           "TerrainGrid", "add_to_spec", "column_types", "level_difficulty", "map_heights", "map_layout"]
