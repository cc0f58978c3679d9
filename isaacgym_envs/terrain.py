"""Rough ground (`task.terrain.type=rough`): one heightfield of tiles, a difficulty per level, a curriculum.

The map is `levels` rows (along y) of `tiles` tiles (along x), centred on the origin, like legged_gym's terrain: the
tiles of level k have bumps U(0, d_k x max_height) m high on a `bump_size` grid (bilinear in between), d_k rising
linearly from `difficulty[0]` (level 0) to `difficulty[1]` (the last level). The heightfield replaces the task's
floor plane (the plane stays, drawn but without contacts). All worlds share the one heightfield (MuJoCo Warp worlds
share the model's geometry); what differs per world is the tile it starts on, chosen on each reset.

A world's patch is its level's row: it spawns at the centre of one of the row's tiles and may walk on across the
row's other tiles (the same difficulty), and `off_patch` ends its episode (as a time-out, so the value is
bootstrapped) in the step its root comes within `border` m of the row's edge, so it never falls off the map or
strays onto another level. Worlds are separate simulations, so any number of them share a tile without touching.

The curriculum (`curriculum: true`) is legged_gym's: on a reset, a world whose episode took its root at least
`promote_distance` m from its spawn point moves up a level; one whose episode ended in a fall (a termination, not a
time-out) short of that moves down one; a world that passes the last level goes to a random level.
"""

from __future__ import annotations

import mujoco
import numpy as np
import torch

from isaacgym_envs.config import TerrainConfig
from isaacgym_envs.utils.errors import ConfigError

HFIELD_NAME = "terrain"


def level_difficulty(cfg: TerrainConfig) -> np.ndarray:
    """(levels,) the difficulty in [0, 1] of each level."""
    low, high = cfg.difficulty
    return np.linspace(low, high, cfg.levels) if cfg.levels > 1 else np.array([high])


def map_heights(cfg: TerrainConfig) -> np.ndarray:
    """(nrow, ncol) m, the ground heights on the heightfield's grid (row r: y, column c: x, from the map's -x, -y
    corner, `resolution` m apart); each tile's bumps are drawn from `cfg.seed` and scaled by its level's difficulty."""
    rng = np.random.default_rng(cfg.seed)
    size_x, size_y = cfg.tile_size
    cells_x, cells_y = round(size_x / cfg.resolution), round(size_y / cfg.resolution)
    coarse_x, coarse_y = max(round(size_x / cfg.bump_size), 1), max(round(size_y / cfg.bump_size), 1)
    heights = np.zeros((cfg.levels * cells_y + 1, cfg.tiles * cells_x + 1))
    for level, difficulty in enumerate(level_difficulty(cfg)):
        for tile in range(cfg.tiles):
            coarse = rng.uniform(0.0, 1.0, (coarse_y + 1, coarse_x + 1)) * difficulty * cfg.max_height
            u = np.linspace(0.0, coarse_x, cells_x + 1)
            v = np.linspace(0.0, coarse_y, cells_y + 1)
            rows = np.array([np.interp(u, np.arange(coarse_x + 1), line) for line in coarse])  # (coarse_y+1, cx+1)
            fine = np.array([np.interp(v, np.arange(coarse_y + 1), column) for column in rows.T]).T
            r0, c0 = level * cells_y, tile * cells_x
            heights[r0:r0 + cells_y + 1, c0:c0 + cells_x + 1] = fine
    return heights


def add_to_spec(spec: mujoco.MjSpec, cfg: TerrainConfig, task_name: str) -> None:
    """Add the heightfield geom to `spec`'s worldbody with the contact properties of its floor plane, whose own
    contacts are switched off (it stays as the drawn ground around the map), and zero the margins of the geoms
    that touch it (see below)."""
    planes = [g for g in spec.worldbody.geoms if g.type == mujoco.mjtGeom.mjGEOM_PLANE]
    if not planes:
        raise ConfigError(f"task.terrain.type={cfg.type!r} is not allowed for {task_name}: its model has no floor "
                          f"plane in the worldbody to replace; allowed: flat")
    plane = planes[0]
    heights = map_heights(cfg)
    top = max(float(heights.max()), 1e-6)
    half_x, half_y = cfg.tiles * cfg.tile_size[0] / 2, cfg.levels * cfg.tile_size[1] / 2
    # MuJoCo rescales the elevation data to [0, 1] and multiplies it by size[2]: heights / top are already that.
    spec.add_hfield(name=HFIELD_NAME, size=[half_x, half_y, top, 0.1], nrow=heights.shape[0], ncol=heights.shape[1],
                    userdata=(heights / top).ravel().tolist())
    geom = spec.worldbody.add_geom(name=HFIELD_NAME, type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname=HFIELD_NAME)
    for attr in ("contype", "conaffinity", "condim", "friction", "solref", "solimp", "priority", "rgba", "material",
                 "group"):
        setattr(geom, attr, getattr(plane, attr))
    plane.contype = 0
    plane.conaffinity = 0
    # With a margin the engines rest a body at different heights on a heightfield and MuJoCo Warp jitters: 4.1.0 added
    # it twice (a ball with margin 0.01 m: 11 mm above the ground on MuJoCo C, 16 mm on Warp); 4.2.0 agrees within
    # 0.6 mm but still jitters by 0.7 mm (benchmarks/checks/hfield_margin.py). Without one they find the same
    # contacts at rest. So every geom that touches the heightfield gets margin and gap 0, as does the heightfield
    # (the two margins of a pair add up).
    geom.margin = geom.gap = 0.0
    for other in spec.geoms:
        if other.parent == spec.worldbody:
            continue
        if (other.contype & geom.conaffinity) or (other.conaffinity & geom.contype):
            other.margin = 0.0
            other.gap = 0.0
    plane.pos = [plane.pos[0], plane.pos[1], plane.pos[2] - 1e-3]  # just below the lowest ground: no z-fighting


class TerrainGrid:
    """The compiled heightfield as torch tensors, and the tiles' geometry (all m, world frame).

    heights: (nrow, ncol) ground heights (row: y, column: x); origin: (2,) the map's -x, -y corner; spacing: (2,)
    x, y between samples; tile_centre: (levels, tiles, 2); spawn_height: (levels, tiles) the highest ground within
    `SPAWN_RADIUS` of each tile's centre (a robot spawned that much higher starts clear of every bump).
    """

    SPAWN_RADIUS = 0.8  # m, about the footprint of Ant's legs and Humanoid's feet

    def __init__(self, cfg: TerrainConfig, mj_model: mujoco.MjModel, device: torch.device) -> None:
        hfield = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_HFIELD, HFIELD_NAME)
        geom = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_GEOM, HFIELD_NAME)
        nrow, ncol = int(mj_model.hfield_nrow[hfield]), int(mj_model.hfield_ncol[hfield])
        adr = int(mj_model.hfield_adr[hfield])
        size = mj_model.hfield_size[hfield]
        heights = mj_model.hfield_data[adr:adr + nrow * ncol].reshape(nrow, ncol) * size[2] + mj_model.geom_pos[geom, 2]
        self.cfg = cfg
        self.heights = torch.tensor(heights, dtype=torch.float32, device=device)
        self.origin = torch.tensor([mj_model.geom_pos[geom, 0] - size[0], mj_model.geom_pos[geom, 1] - size[1]],
                                   dtype=torch.float32, device=device)
        self.spacing = torch.tensor([2 * size[0] / (ncol - 1), 2 * size[1] / (nrow - 1)], dtype=torch.float32,
                                    device=device)
        self.tile_size = torch.tensor(cfg.tile_size, dtype=torch.float32, device=device)
        levels, tiles = torch.meshgrid(torch.arange(cfg.levels, device=device), torch.arange(cfg.tiles, device=device),
                                       indexing="ij")
        self.tile_centre = self.origin + (torch.stack([tiles, levels], -1).float() + 0.5) * self.tile_size
        self.spawn_height = self._spawn_heights(heights, cfg, device)
        self.difficulty = torch.tensor(level_difficulty(cfg), dtype=torch.float32, device=device)  # (levels,)

    def _spawn_heights(self, heights: np.ndarray, cfg: TerrainConfig, device: torch.device) -> torch.Tensor:
        spacing, centres = self.spacing.cpu().numpy(), self.tile_centre.cpu().numpy()
        rows, cols = np.meshgrid(np.arange(heights.shape[0]), np.arange(heights.shape[1]), indexing="ij")
        xy = np.stack([cols * spacing[0], rows * spacing[1]], -1) + self.origin.cpu().numpy()
        out = np.zeros((cfg.levels, cfg.tiles))
        for level, tile in np.ndindex(cfg.levels, cfg.tiles):
            near = np.linalg.norm(xy - centres[level, tile], axis=-1) <= self.SPAWN_RADIUS
            out[level, tile] = heights[near].max()
        return torch.tensor(out, dtype=torch.float32, device=device)

    def height_at(self, xy: torch.Tensor) -> torch.Tensor:
        """(...,) m, the ground height under the points `xy` (..., 2), exactly as MuJoCo's heightfield has it: each
        grid cell is two triangles split along its (r, c)-(r+1, c+1) diagonal. Points off the map get the nearest
        edge's height."""
        grid = (xy - self.origin) / self.spacing  # (..., 2) fractional (column, row)
        nrow, ncol = self.heights.shape
        col = grid[..., 0].clamp(0.0, ncol - 1.0)
        row = grid[..., 1].clamp(0.0, nrow - 1.0)
        c = col.floor().clamp(max=ncol - 2).long()
        r = row.floor().clamp(max=nrow - 2).long()
        fu, fv = col - c, row - r
        flat = self.heights.view(-1)
        base = r * ncol + c
        h00, h01, h10, h11 = flat[base], flat[base + 1], flat[base + ncol], flat[base + ncol + 1]
        lower = h00 + fu * (h01 - h00) + fv * (h11 - h01)  # the triangle (r,c), (r,c+1), (r+1,c+1): fu >= fv
        upper = h00 + fv * (h10 - h00) + fu * (h11 - h10)  # the triangle (r,c), (r+1,c), (r+1,c+1)
        return torch.where(fu >= fv, lower, upper)


class Terrain:
    """Each world's tile and level on the rough ground, updated on its resets (N = num_envs).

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
        self.grid = TerrainGrid(cfg, mj_model, device)
        self.root_xy_w = qpos[:, adr:adr + 2]
        n = qpos.shape[0]
        self.level = torch.randint(0, (cfg.start_level if cfg.curriculum else cfg.levels - 1) + 1, (n,),
                                   device=device, generator=generator)
        self.tile = torch.randint(0, cfg.tiles, (n,), device=device, generator=generator)
        self.spawn_xy_w = self.grid.tile_centre[self.level, self.tile].clone()
        self.start_pos_w = torch.zeros(n, 3, device=device)
        self.start_height = 0.0
        # (levels, 2) m, the corners of each level's row of tiles less the border: where a root may go
        self._row_low = self.grid.tile_centre[:, 0] - self.grid.tile_size / 2 + cfg.border
        self._row_high = self.grid.tile_centre[:, -1] + self.grid.tile_size / 2 - cfg.border
        self.promotions = torch.zeros(2, dtype=torch.long, device=device)  # [up, down] moves since the last log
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
        """(N,) bool: the root is within `border` of the edge of its level's row of tiles (its episode must end
        now)."""
        xy = self.root_xy_w
        return ((xy <= self._row_low[self.level]) | (xy >= self._row_high[self.level])).any(-1)

    def reset(self, mask: torch.Tensor, finished: torch.Tensor, fell: torch.Tensor) -> None:
        """New episodes in the worlds where `mask` (N,) is True, before their state is reset: move the levels of
        those whose episode `finished` (N,) (ran at least one step; `fell`: it ended in a termination), then give
        each a random tile of its level and its start position."""
        cfg = self.cfg
        n = mask.shape[0]
        if cfg.curriculum:
            distance = torch.linalg.vector_norm(self.root_xy_w - self.spawn_xy_w, dim=-1)
            ended = mask & finished
            up = ended & (distance >= cfg.promote_distance)
            down = ended & fell & ~up & (self.level > 0)  # a fall at level 0 moves nothing: not counted
            level = self.level + up.long() - down.long()
            passed = level >= cfg.levels  # solved the last level: a random one (legged_gym)
            random_level = torch.randint(0, cfg.levels, (n,), device=self.device, generator=self.generator)
            level = torch.where(passed, random_level, level).clamp(min=0)
            self.promotions += torch.stack([up.sum(), down.sum()])
        else:
            level = torch.randint(0, cfg.levels, (n,), device=self.device, generator=self.generator)
        torch.where(mask, level, self.level, out=self.level)
        tile = torch.randint(0, cfg.tiles, (n,), device=self.device, generator=self.generator)
        torch.where(mask, tile, self.tile, out=self.tile)
        centre = self.grid.tile_centre[self.level, self.tile]
        torch.where(mask.unsqueeze(-1), centre, self.spawn_xy_w, out=self.spawn_xy_w)
        self._write_start(mask)

    def difficulty(self) -> torch.Tensor:
        """(N,) the difficulty in [0, 1] of each world's level."""
        return self.grid.difficulty[self.level]

    def log_scalars(self) -> dict[str, float]:
        """`terrain/difficulty_mean|min|max`, `terrain/level_mean` and the level moves since the last call."""
        difficulty = self.difficulty()
        stats = torch.stack([difficulty.mean(), difficulty.min(), difficulty.max(), self.level.float().mean(),
                             *self.promotions.float()]).tolist()
        self.promotions.zero_()
        names = ("difficulty_mean", "difficulty_min", "difficulty_max", "level_mean", "level_ups", "level_downs")
        return {f"terrain/{name}": value for name, value in zip(names, stats)}
