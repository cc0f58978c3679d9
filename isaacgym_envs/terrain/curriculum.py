"""Each world's place on the map (`Terrain`): its level and tile, its start position, the ground under it, the end of
its patch, its height scan, and the curriculum that moves it between levels.

rough: a world's patch is its level's row. It spawns at the centre of one of the row's tiles and may walk on across
the row's other tiles (the same difficulty), and `off_patch` ends its episode (as a time-out, so the value is
bootstrapped) in the step its root comes within `border` m of the row's edge, so it never falls off the map or
strays onto another level. Each reset draws a new tile of its level.

mixed: as in IsaacGymEnvs, a world keeps the column (terrain type) it drew first, spawns at the centre of its level's
tile there and may walk anywhere on the map; `off_patch` ends its episode within `border` m of the map's edge.

Worlds are separate simulations, so any number of them share a tile without touching.

The curriculum (`curriculum: true`), on a reset, for a world whose episode ran:
- without a commanded distance (legged_gym's rule for tasks without commands): up a level when its root got at least
  `promote_distance` m from its spawn point; down one when the episode ended in a fall (a termination, not a
  time-out) short of that;
- with one (`commanded_distance`, the legged tasks: |command_xy| x the episode's length in s): IsaacGymEnvs'
  AnymalTerrain rule (`update_terrain_level`): up when the root got more than half a tile's length (the levels'
  direction: mapLength) away, down when it got less than `demote_fraction` x the commanded distance away. The two
  exclude each other as in legged_gym (IsaacGymEnvs lets both fire, which nets out to no move).
Past the last level a world goes to a random level (legged_gym; IsaacGymEnvs' modulo sends it to level 0).
"""

from __future__ import annotations

from typing import Sequence

import mujoco
import torch

from isaacgym_envs.config import TerrainConfig
from isaacgym_envs.terrain.generators import TYPE_NAMES
from isaacgym_envs.terrain.hfield import TerrainGrid
from isaacgym_envs.terrain.scan import SAMPLINGS, scan_grid, yaw_rotate
from isaacgym_envs.utils.errors import ConfigError


class Terrain:
    """Each world's tile and level, updated on its resets (N = num_envs).

    level, tile: (N,) long; spawn_xy_w: (N, 2) m, the centre of the tile its episode began on;
    start_pos_w: (N, 3) m, the root's start position there (`start_height` above the highest ground near the
    centre), read by `FloatingBase.reset`. `root_xy_w` is the view of the root's x, y in qpos.
    """

    def __init__(self, cfg: TerrainConfig, mj_model: mujoco.MjModel, qpos: torch.Tensor,
                 generator: torch.Generator, task_name: str) -> None:
        free = [j for j in range(mj_model.njnt) if mj_model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if not free:
            raise ConfigError(f"task.terrain.type={cfg.type!r} is not allowed for {task_name}: it has no robot on a "
                              f"free joint to place on the tiles; allowed: flat")
        device = qpos.device
        adr = int(mj_model.jnt_qposadr[free[0]])
        self.cfg, self.generator, self.device = cfg, generator, device
        self.grid = grid = TerrainGrid(cfg, mj_model, device)
        self.layout = layout = grid.layout
        self.root_xy_w = qpos[:, adr:adr + 2]
        n = qpos.shape[0]
        self.level = torch.randint(0, (layout.start_level if cfg.curriculum else layout.levels - 1) + 1, (n,),
                                   device=device, generator=generator)
        self.tile = torch.randint(0, layout.tiles, (n,), device=device, generator=generator)
        self.spawn_xy_w = grid.tile_centre[self.level, self.tile].clone()
        self.start_pos_w = torch.zeros(n, 3, device=device)
        self.start_height = 0.0
        if layout.whole_map_patch:  # (levels, 2) m, the corners of where a root may go: the map less the border
            self._row_low = (grid.origin + cfg.border).expand(layout.levels, 2)
            self._row_high = (grid.origin + grid.extent - cfg.border).expand(layout.levels, 2)
        else:  # its level's row of tiles less the border
            self._row_low = grid.tile_centre[:, 0] - grid.tile_size / 2 + cfg.border
            self._row_high = grid.tile_centre[:, -1] + grid.tile_size / 2 - cfg.border
        self._promote_length = layout.tile_size[1] / 2  # m, IsaacGymEnvs' env_length / 2 (commanded rule)
        self.promotions = torch.zeros(2, dtype=torch.long, device=device)  # [up, down] moves since the last log
        self._scan_grids: dict[tuple, torch.Tensor] = {}
        self._write_start(torch.ones(n, dtype=torch.bool, device=device))

    def set_start_height(self, start_height: float) -> None:
        """The root's start height above the ground (the task's startHeight)."""
        self.start_height = start_height
        self._write_start(torch.ones(self.level.shape[0], dtype=torch.bool, device=self.device))

    def _write_start(self, mask: torch.Tensor) -> None:
        z = self.grid.spawn_height[self.level, self.tile] + self.start_height
        start = torch.cat([self.spawn_xy_w, z.unsqueeze(-1)], -1)
        torch.where(mask.unsqueeze(-1), start, self.start_pos_w, out=self.start_pos_w)

    def ground_height(self) -> torch.Tensor:
        """(N,) m, the ground height under each world's root."""
        return self.grid.height_at(self.root_xy_w)

    def off_patch(self) -> torch.Tensor:
        """(N,) bool: the root is within `border` of the edge of its patch (its episode must end now)."""
        xy = self.root_xy_w
        return ((xy <= self._row_low[self.level]) | (xy >= self._row_high[self.level])).any(-1)

    def height_scan(self, root_pos_w: torch.Tensor, root_quat_w: torch.Tensor,
                    points_x: Sequence[float] | torch.Tensor, points_y: Sequence[float] | torch.Tensor,
                    sampling: str = "isaacgymenvs") -> torch.Tensor:
        """(N, P) m, the base's height above the ground at each scan point: root z minus the ground's z there (>0
        when the ground is below the base). The points are the `points_x` x `points_y` grid (m, in the base's yaw
        frame, x-major: P = len(x) x len(y)) around each base at `root_pos_w` (N, 3) turned by the yaw of
        `root_quat_w` (N, 4, w x y z). `sampling`: "isaacgymenvs" (IsaacGymEnvs 1.5.1's lower of two height
        samples), "legged_gym" (its lower of three) or "exact" (MuJoCo's surface, as a ray cast finds it).
        IsaacGymEnvs' observation is then clip(this - 0.5, -1, 1) x heightMeasurementScale. Lists are turned into a
        tensor on the first call only, so later calls (and CUDA-graph captures) do no host transfer."""
        if sampling not in SAMPLINGS:
            raise ValueError(f"sampling={sampling!r} is not allowed; allowed: {', '.join(SAMPLINGS)}")
        if isinstance(points_x, torch.Tensor) or isinstance(points_y, torch.Tensor):
            grid = scan_grid(points_x, points_y, self.device)
        else:
            key = (tuple(points_x), tuple(points_y))
            if key not in self._scan_grids:
                self._scan_grids[key] = scan_grid(points_x, points_y, self.device)
            grid = self._scan_grids[key]
        xy = yaw_rotate(root_quat_w, grid) + root_pos_w[:, None, :2]  # (N, P, 2)
        ground = self.grid.height_at(xy) if sampling == "exact" else self.grid.sample_nodes(xy, sampling)
        return root_pos_w[:, 2:3] - ground

    def reset(self, mask: torch.Tensor, finished: torch.Tensor, fell: torch.Tensor,
              commanded_distance: torch.Tensor | None = None) -> None:
        """New episodes in the worlds where `mask` (N,) is True, before their state is reset: move the levels of
        those whose episode `finished` (N,) (ran at least one step; `fell`: it ended in a termination), by the
        distance their root got from its spawn point against `promote_distance`, or, given `commanded_distance`
        (N,) m (what the episode's command asked for: |command_xy| x episode length in s), by IsaacGymEnvs' rule;
        then give each its start position on its level (rough: on a random tile of it)."""
        cfg = self.cfg
        n = mask.shape[0]
        levels = self.layout.levels
        if cfg.curriculum:
            distance = torch.linalg.vector_norm(self.root_xy_w - self.spawn_xy_w, dim=-1)
            ended = mask & finished
            if commanded_distance is None:
                up = ended & (distance >= cfg.promote_distance)
                down = ended & fell & ~up & (self.level > 0)  # a fall at level 0 moves nothing: not counted
            else:
                up = ended & (distance > self._promote_length)
                down = ended & (distance < cfg.demote_fraction * commanded_distance) & ~up & (self.level > 0)
            level = self.level + up.long() - down.long()
            passed = level >= levels  # solved the last level: a random one (legged_gym)
            random_level = torch.randint(0, levels, (n,), device=self.device, generator=self.generator)
            level = torch.where(passed, random_level, level).clamp(min=0)
            self.promotions += torch.stack([up.sum(), down.sum()])
        else:
            level = torch.randint(0, levels, (n,), device=self.device, generator=self.generator)
        torch.where(mask, level, self.level, out=self.level)
        if not self.layout.keep_tile:
            tile = torch.randint(0, self.layout.tiles, (n,), device=self.device, generator=self.generator)
            torch.where(mask, tile, self.tile, out=self.tile)
        centre = self.grid.tile_centre[self.level, self.tile]
        torch.where(mask.unsqueeze(-1), centre, self.spawn_xy_w, out=self.spawn_xy_w)
        self._write_start(mask)

    def state(self) -> dict[str, torch.Tensor]:
        """The curriculum's progress, for a checkpoint: each world's level and tile."""
        return {"level": self.level.clone(), "tile": self.tile.clone()}

    def load_state(self, state: dict[str, torch.Tensor]) -> None:
        """Put each world on a checkpoint's level and tile (`state()`); it starts there at its next reset (a
        resumed rl_games run resets every world before its first step). A run of another num_envs draws its worlds'
        (level, tile) pairs from the saved ones; levels and tiles past this map's end are clamped to it."""
        level, tile = (state[key].to(self.device, torch.long) for key in ("level", "tile"))
        n = self.level.shape[0]
        if level.shape[0] != n:
            pick = torch.randint(0, level.shape[0], (n,), device=self.device, generator=self.generator)
            level, tile = level[pick], tile[pick]
        self.level.copy_(level.clamp(0, self.layout.levels - 1))
        self.tile.copy_(tile.clamp(0, self.layout.tiles - 1))

    def difficulty(self) -> torch.Tensor:
        """(N,) the difficulty in [0, 1] of each world's level."""
        return self.grid.difficulty[self.level]

    def terrain_type(self) -> torch.Tensor:
        """(N,) long, each world's terrain type: its index in `generators.TYPE_NAMES` (mixed), -1 (rough)."""
        return self.grid.column_type[self.tile]

    def log_scalars(self) -> dict[str, float]:
        """`terrain/difficulty_mean|min|max`, `terrain/level_mean`, the level moves since the last call, and on the
        mixed map `terrain/level_mean/<type>` for each type that has worlds."""
        difficulty = self.difficulty()
        stats = torch.stack([difficulty.mean(), difficulty.min(), difficulty.max(), self.level.float().mean(),
                             *self.promotions.float()]).tolist()
        self.promotions.zero_()
        names = ("difficulty_mean", "difficulty_min", "difficulty_max", "level_mean", "level_ups", "level_downs")
        scalars = {f"terrain/{name}": value for name, value in zip(names, stats)}
        if self.layout.keep_tile:
            types = self.terrain_type()
            counts = torch.bincount(types, minlength=len(TYPE_NAMES))
            sums = torch.bincount(types, weights=self.level.float(), minlength=len(TYPE_NAMES))
            for name, count, total in zip(TYPE_NAMES, counts.tolist(), sums.tolist()):
                if count:
                    scalars[f"terrain/level_mean/{name}"] = total / count
        return scalars
