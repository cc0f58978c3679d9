"""The height scan: the ground on a grid of points around each base, turned with the base's yaw (torch only, so
it runs on either engine's views with no host sync).

IsaacGymEnvs' AnymalTerrain (`init_height_points`, `get_heights`, `quat_apply_yaw`, 1.5.1): the points are the
`measured_points_x` x `measured_points_y` grid (x-major, P = len(x) x len(y)) in the base's frame turned by its yaw
alone (the quaternion with its x and y parts zeroed, renormalized), plus the base's position; each reads the
heightfield's samples (`TerrainGrid.sample_nodes`) or, with `sampling="exact"`, MuJoCo's triangulated surface
(`TerrainGrid.height_at`, what a ray cast finds).
"""

from __future__ import annotations

from typing import Sequence

import torch

# IsaacGymEnvs' AnymalTerrain grid: 1.6 m x 1 m without its centre lines (its measured_points_x / _y), m
MEASURED_POINTS_X = [-0.8, -0.7, -0.6, -0.5, -0.4, -0.3, -0.2, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]
MEASURED_POINTS_Y = [-0.5, -0.4, -0.3, -0.2, -0.1, 0.1, 0.2, 0.3, 0.4, 0.5]
SAMPLINGS = ("isaacgymenvs", "legged_gym", "exact")


def scan_grid(points_x: Sequence[float] | torch.Tensor, points_y: Sequence[float] | torch.Tensor,
              device: torch.device | str) -> torch.Tensor:
    """(P, 2) m, the grid's points in the base's yaw frame, x-major as IsaacGymEnvs' meshgrid(x, y) flattens it."""
    x, y = (p.to(device, torch.float32) if isinstance(p, torch.Tensor) else
            torch.tensor(p, dtype=torch.float32, device=device) for p in (points_x, points_y))
    grid_x, grid_y = torch.meshgrid(x, y, indexing="ij")
    return torch.stack([grid_x.flatten(), grid_y.flatten()], -1)


def yaw_rotate(quat_w: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
    """(N, P, 2): `points` (P, 2) turned by the yaw of each quaternion `quat_w` (N, 4, w x y z): IsaacGymEnvs'
    quat_apply_yaw, the rotation by 2 atan2(z, w) about z."""
    w, z = quat_w[:, 0:1], quat_w[:, 3:4]
    norm2 = (w * w + z * z).clamp_min(1e-18)  # quat_apply_yaw's normalize clamps the norm at 1e-9
    cos, sin = (w * w - z * z) / norm2, 2 * w * z / norm2  # (N, 1)
    px, py = points[:, 0], points[:, 1]
    return torch.stack([cos * px - sin * py, sin * px + cos * py], -1)
