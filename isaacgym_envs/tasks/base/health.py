"""The health guard: worlds that blow up (non-finite or diverging state, non-finite reward or observation) or overflow
their contact or constraint buffers end their episode as a truncation, and a run where too many do stops with one line
naming the knob.

A few bad worlds are the simulator's fault, not the policy's; many mean a config problem (too large a timestep, too
small a buffer), which training on silently would hide. Counts stay on the device until the once-per-epoch `pop`.
"""

from __future__ import annotations

import torch

from isaacgym_envs.sim import BufferSizes
from isaacgym_envs.utils.errors import ConfigError


class SimulationUnstable(ConfigError):
    """Too many worlds blew up or overflowed: the message names the task, the failure and the config knob."""


class HealthGuard:
    """Per-step masks of unstable worlds and their device-side counts since the last `pop`.

    Attributes:
        totals: [non-finite, overflowed] worlds reset over the task's life (host ints, updated by `pop`).
    """

    def __init__(self, task_name: str, num_envs: int, max_unstable_fraction: float, max_qvel: float,
                 device: torch.device) -> None:
        self.task_name = task_name
        self.max_qvel = max_qvel
        self.num_envs = num_envs
        self.max_unstable_fraction = max_unstable_fraction
        self._counts = torch.zeros(2, dtype=torch.long, device=device)  # [non-finite, overflowed] since the last pop
        self._step = (torch.zeros(num_envs, dtype=torch.bool, device=device),) * 2  # this step's masks, until counted
        self.totals = [0, 0]

    def check(self, qpos: torch.Tensor, qvel: torch.Tensor, reward: torch.Tensor,
              overflowed: torch.Tensor, diverged: torch.Tensor) -> torch.Tensor:
        """(N,) bool, worlds to end this step: non-finite state or reward, a dof faster than `max_qvel` or
        `diverged` (N,) (the engine's bad-acceleration flag): finite but meaningless state; or `overflowed` (N,)."""
        # A sum is non-finite exactly when some element is (or, harmlessly, when finite values overflow float32).
        nonfinite = ~torch.isfinite(qpos.sum(-1) + qvel.sum(-1) + reward) | diverged
        nonfinite |= qvel.abs().amax(-1) > self.max_qvel
        self._step = (nonfinite, overflowed)
        return nonfinite | overflowed

    def count(self, obs: torch.Tensor) -> None:
        """Add this step's unstable worlds, with those whose observations `obs` (N, D) are non-finite, and zero the
        non-finite observations in place (a policy must never see them)."""
        obs_bad = ~torch.isfinite(obs.sum(-1))
        torch.nan_to_num_(obs, nan=0.0, posinf=0.0, neginf=0.0)
        nonfinite, overflowed = self._step
        self._counts += torch.stack([nonfinite | obs_bad, overflowed]).sum(-1)

    def pop(self, steps: float, buffer_sizes: BufferSizes) -> dict[str, float]:
        """The `health/*` counts over the last `steps` control steps (one host read, once per epoch).

        Raises SimulationUnstable when more than `max_unstable_fraction` of world-steps blew up or overflowed.
        """
        nonfinite, overflowed = self._counts.tolist()
        self._counts.zero_()
        self.totals = [self.totals[0] + nonfinite, self.totals[1] + overflowed]
        world_steps = max(steps, 1.0) * self.num_envs
        for count, kind, knob in (
            (overflowed, "contact/constraint buffer overflow",
             f"raise task.sim.nconmax / task.sim.njmax (now {buffer_sizes.nconmax} / {buffer_sizes.njmax} per world)"),
            (nonfinite, "non-finite state, reward or observation, or diverging state "
                        "(|qacc| > 1e10 or |qvel| > task.sim.max_qvel)",
             "lower task.sim.dt or raise task.sim.substeps, or check the task's action scaling"),
        ):
            if count:
                print(f"warning: {self.task_name}: reset {count} worlds for {kind} since the last epoch")
            if count / world_steps > self.max_unstable_fraction:
                raise SimulationUnstable(
                    f"{self.task_name}: {kind} in {count / world_steps:.2%} of world-steps over the last epoch "
                    f"(limit task.sim.max_unstable_fraction={self.max_unstable_fraction}); {knob}"
                )
        return {"health/nonfinite_worlds": float(nonfinite), "health/overflow_worlds": float(overflowed)}
