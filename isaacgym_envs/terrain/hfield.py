"""The map as a MuJoCo heightfield (`add_to_spec`), and the compiled heightfield as torch tensors (`TerrainGrid`).

The heightfield replaces the task's floor plane (the plane stays, drawn but without contacts). All worlds share the
one heightfield (MuJoCo Warp worlds share the model's geometry); what differs per world is the tile it starts on.
"""

from __future__ import annotations

import mujoco
import numpy as np
import torch

from isaacgym_envs.config import TerrainConfig
from isaacgym_envs.terrain.maps import column_type_ids, level_difficulty, map_heights, map_layout
from isaacgym_envs.utils.errors import ConfigError

HFIELD_NAME = "terrain"


def add_to_spec(spec: mujoco.MjSpec, cfg: TerrainConfig, task_name: str) -> None:
    """Add the heightfield geom to `spec`'s worldbody with the contact properties of its floor plane (friction[0]
    `staticFriction` when set), whose own contacts are switched off (it stays as the drawn ground around the map),
    and zero the margins of the geoms that touch it (see below)."""
    planes = [g for g in spec.worldbody.geoms if g.type == mujoco.mjtGeom.mjGEOM_PLANE]
    if not planes:
        raise ConfigError(f"task.terrain.type={cfg.type!r} is not allowed for {task_name}: its model has no floor "
                          f"plane in the worldbody to replace; allowed: flat")
    plane = planes[0]
    heights = map_heights(cfg)
    bottom = float(heights.min())
    span = max(float(heights.max()) - bottom, 1e-6)
    half_x, half_y = (extent / 2 for extent in map_layout(cfg).extent)
    # MuJoCo rescales the elevation data to [0, 1] (less its minimum, over its range) and multiplies it by size[2]
    # above the geom's z: (heights - bottom) / span already are that, and the geom sits at z = bottom.
    spec.add_hfield(name=HFIELD_NAME, size=[half_x, half_y, span, 0.1], nrow=heights.shape[0], ncol=heights.shape[1],
                    userdata=((heights - bottom) / span).ravel().tolist())
    geom = spec.worldbody.add_geom(name=HFIELD_NAME, type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname=HFIELD_NAME)
    for attr in ("contype", "conaffinity", "condim", "friction", "solref", "solimp", "priority", "rgba", "material",
                 "group"):
        setattr(geom, attr, getattr(plane, attr))
    if bottom != 0.0:
        geom.pos = [0.0, 0.0, bottom]
    if cfg.staticFriction is not None:
        geom.friction = [cfg.staticFriction, geom.friction[1], geom.friction[2]]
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
    # just below the lowest ground (no z-fighting, and the pits and holes stay visible)
    plane.pos = [plane.pos[0], plane.pos[1], plane.pos[2] + min(bottom, 0.0) - 1e-3]


class TerrainGrid:
    """The compiled heightfield as torch tensors, and the tiles' geometry (all m, world frame).

    heights: (nrow, ncol) ground heights (row: y, column: x); origin: (2,) the map's -x, -y corner; spacing: (2,)
    x, y between samples; extent: (2,) the map's x, y size; tile_centre: (levels, tiles, 2); spawn_height:
    (levels, tiles) the highest ground within `SPAWN_RADIUS` of each tile's centre (a robot spawned that much higher
    starts clear of every bump); difficulty: (levels,); column_type: (tiles,) long, each column's index in
    `generators.TYPE_NAMES` (mixed) or -1 (rough).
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
        self.layout = layout = map_layout(cfg)
        self.heights = torch.tensor(heights, dtype=torch.float32, device=device)
        self.origin = torch.tensor([mj_model.geom_pos[geom, 0] - size[0], mj_model.geom_pos[geom, 1] - size[1]],
                                   dtype=torch.float32, device=device)
        self.spacing = torch.tensor([2 * size[0] / (ncol - 1), 2 * size[1] / (nrow - 1)], dtype=torch.float32,
                                    device=device)
        self.extent = torch.tensor([2 * size[0], 2 * size[1]], dtype=torch.float32, device=device)
        self.tile_size = torch.tensor(layout.tile_size, dtype=torch.float32, device=device)
        levels, tiles = torch.meshgrid(torch.arange(layout.levels, device=device),
                                       torch.arange(layout.tiles, device=device), indexing="ij")
        corner = self.origin + layout.border if layout.border else self.origin  # of the first tile
        self.tile_centre = corner + (torch.stack([tiles, levels], -1).float() + 0.5) * self.tile_size
        self.spawn_height = self._spawn_heights(heights, layout.levels, layout.tiles, device)
        self.difficulty = torch.tensor(level_difficulty(cfg), dtype=torch.float32, device=device)  # (levels,)
        self.column_type = torch.tensor(column_type_ids(cfg), dtype=torch.long, device=device)

    def _spawn_heights(self, heights: np.ndarray, levels: int, tiles: int, device: torch.device) -> torch.Tensor:
        spacing, centres = self.spacing.cpu().numpy(), self.tile_centre.cpu().numpy()
        origin = self.origin.cpu().numpy()
        reach = np.ceil(self.SPAWN_RADIUS / spacing).astype(int) + 1  # samples around a centre that may be near it
        out = np.zeros((levels, tiles))
        for level, tile in np.ndindex(levels, tiles):
            col, row = np.round((centres[level, tile] - origin) / spacing).astype(int)
            r0, c0 = max(row - reach[1], 0), max(col - reach[0], 0)
            rows, cols = np.meshgrid(np.arange(r0, min(row + reach[1] + 1, heights.shape[0])),
                                     np.arange(c0, min(col + reach[0] + 1, heights.shape[1])), indexing="ij")
            xy = np.stack([cols * spacing[0], rows * spacing[1]], -1) + origin
            near = np.linalg.norm(xy - centres[level, tile], axis=-1) <= self.SPAWN_RADIUS
            out[level, tile] = heights[rows[near], cols[near]].max()
        return torch.tensor(out, dtype=torch.float32, device=device)

    def height_at(self, xy: torch.Tensor) -> torch.Tensor:
        """(...,) m, the ground height under the points `xy` (..., 2), exactly as MuJoCo's heightfield has it: each
        grid cell is two triangles split along its (r, c)-(r+1, c+1) diagonal. Points off the map get the nearest
        edge's height."""
        grid = _finite((xy - self.origin) / self.spacing)  # (..., 2) fractional (column, row)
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

    def sample_nodes(self, xy: torch.Tensor, nodes: str = "isaacgymenvs") -> torch.Tensor:
        """(...,) m, the ground under `xy` (..., 2) as IsaacGymEnvs' AnymalTerrain `get_heights` reads its height
        samples: the sample at the truncated grid index (i, j), clipped to the map, and the lower of it and (i+1, j+1)
        (`isaacgymenvs`, 1.5.1) or of it, (i+1, j) and (i, j+1) (`legged_gym`). Both read low near a step's edge."""
        grid = _finite((xy - self.origin) / self.spacing).long()  # IsaacGymEnvs' `.long()`: truncation
        nrow, ncol = self.heights.shape
        c = grid[..., 0].clamp(0, ncol - 2)
        r = grid[..., 1].clamp(0, nrow - 2)
        flat = self.heights.view(-1)
        base = r * ncol + c
        if nodes == "isaacgymenvs":
            return torch.minimum(flat[base], flat[base + ncol + 1])
        return torch.minimum(torch.minimum(flat[base], flat[base + ncol]), flat[base + 1])


def _finite(grid: torch.Tensor) -> torch.Tensor:
    """`grid` with NaN read as 0 and infinities as +-1e6 cells, so that a world whose state went non-finite
    (reset by the health check at the end of the step) indexes the map's edge instead of far outside it: a NaN turned
    into an index is out of bounds, a device-side assert on CUDA that ends the whole run."""
    return torch.nan_to_num(grid, nan=0.0, posinf=1e6, neginf=-1e6)
