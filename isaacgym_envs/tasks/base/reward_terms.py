"""Per-epoch means of a task's named reward terms, summed on the device each step and read once per epoch, so that
logging `reward_terms/<name>` costs no host sync in the step (and works inside a captured CUDA graph)."""

from __future__ import annotations

import torch


class RewardTermLog:
    """Device-side sums of each term's batch mean (in `names` order) and the control steps they cover."""

    def __init__(self, device: torch.device) -> None:
        self.device = device
        self.names: list[str] = []
        self.sums = torch.zeros(0, device=device)
        self.steps = torch.zeros((), device=device)

    def add(self, terms: dict[str, torch.Tensor], unstable: torch.Tensor) -> dict[str, torch.Tensor]:
        """Count one step; returns `terms` (name -> (N,)) with the blown-up worlds' (`unstable` (N,)) zeroed, so
        they still sum to the reward, and adds each term's batch mean."""
        if not terms:
            self.steps += 1
            return terms
        names = list(terms)
        stacked = torch.stack(list(terms.values())).float().masked_fill_(unstable, 0.0)  # (T, N)
        if names != self.names:  # allocated during the eager warm-up steps, before any capture
            self.names = names
            self.sums = torch.zeros(len(names), device=self.device)
        self.sums += stacked.mean(-1)
        self.steps += 1
        return dict(zip(names, stacked.unbind(0)))

    def pop(self) -> dict[str, float]:
        """`reward_terms/<name>` -> per-step mean since the last call; zeroed in place (a captured graph writes
        into these)."""
        if not self.names:
            return {}
        values = (self.sums / self.steps.clamp(min=1)).tolist()
        self.sums.zero_()
        self.steps.zero_()
        return {f"reward_terms/{k}": v for k, v in zip(self.names, values)}
