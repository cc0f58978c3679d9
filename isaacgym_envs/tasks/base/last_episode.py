"""Per-world outcomes of each world's last finished episode, for success figures that time-out waves cannot bias.

Every world starts together, so time-outs come in waves; between waves only the early successes finish, and a rate
over the episodes that finished in one epoch swings between the two (FrankaCubeStack read >= 0.5 while about 5% of
episodes stacked). Counting each world once, by its last finished episode, gives the rate a policy achieves.
"""

from __future__ import annotations

import torch


class LastEpisode:
    """Named (N,) float values of each world's last finished episode, and which worlds have finished one.

    `values[name]` is updated in place, so it can be handed out once (e.g. as `extras["true_objective"]`).
    """

    def __init__(self, num_envs: int, device: torch.device, names: tuple[str, ...]) -> None:
        self.values = {name: torch.zeros(num_envs, device=device) for name in names}
        self.ended = torch.zeros(num_envs, dtype=torch.bool, device=device)

    def record(self, finished: torch.Tensor, **values: torch.Tensor) -> None:
        """Keep `values` (name -> (N,)) of the worlds whose episode `finished` (N,) bool; the others keep theirs."""
        for name, value in values.items():
            stored = self.values[name]
            stored.copy_(torch.where(finished, value.to(stored.dtype), stored))
        self.ended |= finished

    def means(self) -> dict[str, float]:
        """Each value's mean over the worlds that have finished an episode (one host sync); {} before any has."""
        ended = self.ended.float()
        worlds, *sums = torch.stack([ended.sum(), *((v * ended).sum() for v in self.values.values())]).tolist()
        return {name: total / worlds for name, total in zip(self.values, sums)} if worlds > 0 else {}
