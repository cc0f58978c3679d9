"""Ground slopes (`task.randomization.terrain.slope_deg`): each world's gravity tilted, drawn on its reset.

The ground stays the plane z = 0; a tilt of gravity by the slope angle toward a downhill direction is the exact
physics of an infinite inclined plane, and needs only the batched `gravity` (see `physics.batch_sizes`).
"""

from __future__ import annotations

import math

import torch

from isaacgym_envs.config import RandomizationConfig, TerrainRandomizationConfig
from isaacgym_envs.randomization.sampler import Sampler


def slope_gravity(gravity: torch.Tensor, slope: torch.Tensor, azimuth: torch.Tensor) -> torch.Tensor:
    """(N, 3) gravity of worlds on a slope of `slope` (N,) rad falling toward `azimuth` (N,) rad in the ground plane:
    the nominal `gravity` (3,) magnitude, tilted from -z by the slope angle toward the downhill direction."""
    magnitude = torch.linalg.vector_norm(gravity)
    sin = torch.sin(slope) * magnitude
    return torch.stack([sin * torch.cos(azimuth), sin * torch.sin(azimuth), -torch.cos(slope) * magnitude], -1)


def has_slopes(cfg: RandomizationConfig) -> bool:
    return cfg.terrain.slope_deg[1] > 0.0


class Slopes:
    """Per-world slope (N,) rad and downhill azimuth (N,) rad, written into the batched `gravity` (N, 3) m/s^2.

    With gravity randomized too (`physics.gravity`), pass its drawn offsets (N, 3): they add to each world's tilted
    gravity, which `nominal` (N, 3) then holds and the gravity parameter takes as its nominal value."""

    def __init__(self, cfg: TerrainRandomizationConfig, gravity: torch.Tensor, num_envs: int, sampler: Sampler,
                 offsets: torch.Tensor | None = None) -> None:
        self.cfg = cfg
        self.sampler = sampler
        self.num_envs = num_envs
        dev = sampler.device
        self._gravity = gravity  # (N, 3) view, batched by `batch_sizes`
        self._gravity_nominal = gravity[0].clone()
        self.slope = torch.zeros(num_envs, device=dev)
        self.azimuth = torch.zeros(num_envs, device=dev)  # the downhill direction in the ground plane
        self._offsets = offsets
        self.nominal = self._gravity_nominal.expand(num_envs, 3).clone() if offsets is not None else None

    def reset(self, mask: torch.Tensor) -> None:
        """New slopes for the worlds where `mask` (N,) is True: gravity tilted by U(slope_deg) toward U(0, 2 pi)."""
        low, high = (math.radians(v) for v in self.cfg.slope_deg)
        n, dev, generator = self.num_envs, self.sampler.device, self.sampler.generator
        slope = torch.empty(n, device=dev).uniform_(low, high, generator=generator)
        azimuth = torch.empty(n, device=dev).uniform_(0.0, 2 * math.pi, generator=generator)
        torch.where(mask, slope, self.slope, out=self.slope)
        torch.where(mask, azimuth, self.azimuth, out=self.azimuth)
        tilted = slope_gravity(self._gravity_nominal, self.slope, self.azimuth)
        world = mask.unsqueeze(-1)
        if self._offsets is None:
            torch.where(world, tilted, self._gravity, out=self._gravity)
            return
        self.nominal.copy_(torch.where(world, tilted, self.nominal))
        # Interval-drawn offsets keep theirs; on-reset ones are redrawn next by the physics randomization.
        torch.where(world, self.nominal + self._offsets, self._gravity, out=self._gravity)

    def log_stats(self) -> list[tuple[str, torch.Tensor]]:
        slope_deg = torch.rad2deg(self.slope)
        return [("slope_deg", torch.stack([slope_deg.mean(), slope_deg.min(), slope_deg.max()]))]
