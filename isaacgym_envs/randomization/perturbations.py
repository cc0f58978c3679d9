"""What the policy feels rather than what the world is: pushes (`push`), observation noise (`observation_noise`),
action latency and action noise (`action_latency`, `action_noise_std`). Each sees only the tensors it perturbs."""

from __future__ import annotations

import math
from collections.abc import Mapping

import torch

from isaacgym_envs.config import ObservationNoiseConfig, PushConfig
from isaacgym_envs.randomization.sampler import Sampler
from isaacgym_envs.utils.errors import ConfigError


class Pushes:
    """Random horizontal pushes of body `body` through `xfrc_applied` (N, nbody, 6): a world-frame force at its
    centre of mass. State (N = num_envs): force (N, 3) N, left / since (N,) control steps of the push in progress
    and since the last one ended, count () pushes started since the last log."""

    def __init__(self, cfg: PushConfig, xfrc_applied: torch.Tensor, body: int, num_envs: int,
                 sampler: Sampler) -> None:
        self.cfg = cfg
        self.sampler = sampler
        self.num_envs = num_envs
        dev = sampler.device
        self._force_w = xfrc_applied[:, body, :3]  # (N, 3) view, N, world frame
        self.force = torch.zeros(num_envs, 3, device=dev)
        self.left = torch.zeros(num_envs, dtype=torch.long, device=dev)
        self.since = torch.zeros(num_envs, dtype=torch.long, device=dev)
        self.count = torch.zeros((), dtype=torch.long, device=dev)

    def reset(self, mask: torch.Tensor) -> None:
        """No push in progress in the worlds where `mask` (N,) is True; their interval starts anew."""
        self.left.masked_fill_(mask, 0)
        self.since.masked_fill_(mask, 0)

    def start(self, mask: torch.Tensor) -> None:
        """Start a push of random horizontal direction and magnitude in the worlds where `mask` (N,) is True."""
        low, high = self.cfg.force_range
        n, dev, generator = self.num_envs, self.sampler.device, self.sampler.generator
        magnitude = torch.empty(n, device=dev).uniform_(low, high, generator=generator)
        angle = torch.empty(n, device=dev).uniform_(0.0, 2 * math.pi, generator=generator)
        force = torch.stack([magnitude * torch.cos(angle), magnitude * torch.sin(angle), torch.zeros_like(angle)], -1)
        torch.where(mask.unsqueeze(-1), force, self.force, out=self.force)
        self.left.masked_fill_(mask, self.cfg.duration)
        self.since.masked_fill_(mask, 0)
        self.count += mask.sum()

    def step(self) -> None:
        """Start the pushes that are due and apply those in progress for this control step."""
        due = (self.left == 0) & (self.since >= self.cfg.interval)
        self.start(due)
        active = self.left > 0
        self._force_w.copy_(torch.where(active.unsqueeze(-1), self.force, 0.0))
        self.left -= active.long()
        self.since += (~active).long()

    def pop_count(self) -> float:
        """Pushes started since the last call (a host sync: once per epoch)."""
        count = float(self.count)
        self.count.zero_()
        return count


def observation_std(cfg: ObservationNoiseConfig, obs_slices: Mapping[str, slice], num_obs: int,
                    device: torch.device) -> torch.Tensor | None:
    """(num_obs,) std of the noise on each observation column (`std`, plus `terms` on the named columns
    `obs_slices`, plus `ranges`), or None when there is none; one-line ConfigErrors for unknown terms and ranges."""
    std = torch.full((num_obs,), float(cfg.std), device=device)
    for term, value in cfg.terms.items():
        if term not in obs_slices:
            allowed = ", ".join(obs_slices) if obs_slices else "none (this task has no named observation terms: use "
            allowed += "" if obs_slices else "observation_noise.std or observation_noise.ranges)"
            raise ConfigError(f"task.randomization.observation_noise.terms.{term}: unknown observation term; "
                              f"allowed: {allowed}")
        std[obs_slices[term]] += value
    for start, stop, value in cfg.ranges:
        if stop > num_obs:
            raise ConfigError(f"task.randomization.observation_noise.ranges entry {[start, stop, value]}: stop "
                              f"must be <= {num_obs} (the observation size)")
        std[int(start):int(stop)] += value
    return std if bool((std > 0).any()) else None


class ObservationNoise:
    """Additive N(0, std) noise per column on the returned observations (never on the simulator state)."""

    def __init__(self, cfg: ObservationNoiseConfig, obs_slices: Mapping[str, slice], num_obs: int,
                 sampler: Sampler) -> None:
        self.sampler = sampler
        self.std = observation_std(cfg, obs_slices, num_obs, sampler.device)  # (num_obs,) or None: no noise

    def apply(self, obs: torch.Tensor) -> None:
        """Add the noise to `obs` (N, num_obs) in place."""
        if self.std is not None:
            noise = torch.randn(obs.shape, device=self.sampler.device, generator=self.sampler.generator)
            obs.addcmul_(noise, self.std)


class ActionPerturbation:
    """The actions applied instead of the policy's: those of `latency` control steps ago, plus N(0, noise_std)
    noise, clipped again to `clip_actions`. history (latency + 1, N, num_actions): the newest first."""

    def __init__(self, latency: int, noise_std: float, num_envs: int, num_actions: int, clip_actions: float,
                 sampler: Sampler) -> None:
        self.latency = latency
        self.noise_std = noise_std
        self.clip_actions = clip_actions
        self.sampler = sampler
        self.history = torch.zeros(latency + 1, num_envs, num_actions, device=sampler.device)

    def reset(self, mask: torch.Tensor) -> None:
        """Empty history in the worlds where `mask` (N,) is True: their first `latency` applied actions are zero."""
        self.history.masked_fill_(mask.view(1, -1, 1), 0.0)

    def apply(self, actions: torch.Tensor) -> torch.Tensor:
        """The actions (N, num_actions) to apply this control step for the policy's `actions`."""
        if self.latency > 0:
            self.history.copy_(torch.roll(self.history, 1, dims=0))
            self.history[0].copy_(actions)
            actions = self.history[-1]
        if self.noise_std > 0:
            noise = torch.randn(actions.shape, device=self.sampler.device, generator=self.sampler.generator)
            clip = self.clip_actions
            actions = torch.clamp(actions + self.noise_std * noise, -clip, clip)
        return actions
