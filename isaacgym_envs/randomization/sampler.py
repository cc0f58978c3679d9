"""The draws every randomized quantity shares: one `RandomParamConfig` sampled on the task's seeded generator.

Physics parameters, camera jitter and visual jitter all draw through one `Sampler`, so a seed fixes every draw and
the order of the draws is the order of the calls (the plan, `Randomizer`, fixes it).
"""

from __future__ import annotations

import math

import torch

from isaacgym_envs.config import RandomParamConfig


class Sampler:
    """Draws on `generator` (the task's, seeded) on `device`; `step_count` () counts control steps since
    construction, for schedules (`schedule_steps`) and interval resampling (`resample_interval`)."""

    def __init__(self, generator: torch.Generator, device: torch.device) -> None:
        self.generator = generator
        self.device = device
        self.step_count = torch.zeros((), dtype=torch.long, device=device)

    def range(self, param: RandomParamConfig) -> tuple[float | torch.Tensor, float | torch.Tensor]:
        """The current [low, high]: the full range, or during `schedule_steps` a linear widening from nominal."""
        low, high = param.range
        if param.schedule_steps <= 0:
            return low, high
        identity = {"scaling": 1.0, "additive": 0.0}.get(param.operation, low)
        progress = (self.step_count.float() / param.schedule_steps).clamp(max=1.0)
        return identity + progress * (low - identity), identity + progress * (high - identity)

    def draw(self, param: RandomParamConfig, shape: tuple[int, ...]) -> torch.Tensor:
        """New values of `param`, `shape`, from its distribution over the current range."""
        low, high = self.range(param)
        if param.distribution == "uniform" and isinstance(low, float):  # one kernel (this runs every step)
            return torch.empty(shape, device=self.device).uniform_(low, high, generator=self.generator)
        u = torch.rand(shape, device=self.device, generator=self.generator)
        if param.distribution == "uniform":
            return low + u * (high - low)
        if param.distribution == "loguniform":
            log_low = math.log(low) if isinstance(low, float) else torch.log(low)
            log_high = math.log(high) if isinstance(high, float) else torch.log(high)
            return torch.exp(log_low + u * (log_high - log_low))
        gauss = torch.randn(shape, device=self.device, generator=self.generator)
        return ((low + high) / 2 + gauss * (high - low) / 4).clamp(low, high)


def due_worlds(params: list[RandomParamConfig], step_count: torch.Tensor, like: torch.Tensor) -> torch.Tensor | None:
    """(N,) worlds (N = len(like)) whose interval-resampled `params` are due at `step_count`, or None if none of
    them resample on an interval."""
    intervals = [p.resample_interval for p in params if p.enabled and p.resample_interval > 0]
    if not intervals:
        return None
    due = torch.zeros((), dtype=torch.bool, device=like.device)
    for interval in intervals:
        due = due | (step_count % interval == 0)
    return due.expand(like.shape[0])


def redraw(sampler: Sampler, owner: object, cfg: object, names: tuple[str, ...], mask: torch.Tensor,
           which: str) -> bool:
    """Draw the `which` ("reset" or "interval") entries `names` of `cfg` anew into `owner`'s tensors of the same
    names, (N, ...), in the worlds where `mask` (N,) is True; whether any entry was drawn."""
    changed = False
    for name in names:
        param = getattr(cfg, name)
        if not param.enabled or (param.resample_interval > 0) != (which == "interval"):
            continue
        drawn = getattr(owner, name)
        sample = sampler.draw(param, tuple(drawn.shape))
        torch.where(mask.view(-1, *([1] * (drawn.dim() - 1))), sample, drawn, out=drawn)
        changed = True
    return changed
