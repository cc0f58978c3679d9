"""`pbt`: population-based training (isaacgym_envs/pbt/ runs it; docs/pbt.md documents it)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict

from isaacgym_envs.config.values import require_positive
from isaacgym_envs.pbt.mutation import FUNCTIONS
from isaacgym_envs.utils.errors import ConfigError

# The functions a `pbt.mutation` entry may name: those isaacgym_envs/pbt/mutation.py defines (IsaacGymEnvs' set).
MUTATION_FUNCTIONS: tuple[str, ...] = tuple(FUNCTIONS)


@dataclass
class PbtConfig:
    """IsaacGymEnvs' `pbt` group (cfg/pbt/pbt_default.yaml explains each key); `enabled: false` turns PBT off."""

    enabled: bool = False
    policy_idx: int = 0  # this learner's index, 0..num_policies-1
    num_policies: int = 8
    workspace: str = "pbt_workspace"  # relative: inside the run dir's parent; absolute: as given
    dbg_mode: bool = False
    interval_steps: int = 10_000_000  # env steps between PBT iterations
    start_after: int = 10_000_000  # env steps after a (re)start before a replacement
    initial_delay: int = 20_000_000  # env steps from the very start before a replacement
    replace_fraction_worst: float = 0.125
    replace_fraction_best: float = 0.3
    replace_threshold_frac_std: float = 0.5
    replace_threshold_frac_absolute: float = 0.05
    mutation_rate: float = 0.15
    change_min: float = 1.1
    change_max: float = 1.5
    mutation: Dict[str, str] = field(default_factory=dict)  # config path -> one of MUTATION_FUNCTIONS

    def __post_init__(self) -> None:
        require_positive("pbt", num_policies=self.num_policies, interval_steps=self.interval_steps)
        if not 0 <= self.policy_idx < self.num_policies:
            raise ConfigError(f"pbt.policy_idx={self.policy_idx} is not allowed: it must be in "
                              f"0..{self.num_policies - 1} (pbt.num_policies={self.num_policies})")
        for name in ("start_after", "initial_delay", "replace_threshold_frac_std", "replace_threshold_frac_absolute"):
            if getattr(self, name) < 0:
                raise ConfigError(f"pbt.{name}={getattr(self, name)} is not allowed: it must be >= 0")
        for name in ("replace_fraction_worst", "replace_fraction_best"):
            if not 0 < getattr(self, name) <= 1:
                raise ConfigError(f"pbt.{name}={getattr(self, name)} is not allowed: it must be in (0, 1]")
        if not 0 <= self.mutation_rate <= 1:
            raise ConfigError(f"pbt.mutation_rate={self.mutation_rate} is not allowed: it must be in [0, 1]")
        if not 1 <= self.change_min <= self.change_max:
            raise ConfigError(f"pbt.change_min={self.change_min}, pbt.change_max={self.change_max} are not allowed: "
                              f"they must satisfy 1 <= change_min <= change_max")
        if not self.workspace:
            raise ConfigError("pbt.workspace is empty: name the folder the learners share")
        for key, name in self.mutation.items():
            if name not in MUTATION_FUNCTIONS:
                raise ConfigError(f"pbt.mutation: {key}: {name!r} is not a mutation function; allowed: "
                                  f"{', '.join(MUTATION_FUNCTIONS)}")
            if not key.startswith(("task.", "train.")):
                raise ConfigError(f"pbt.mutation: {key!r} is not allowed: PBT mutates task.* and train.* values")
