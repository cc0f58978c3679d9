"""The mutation functions of IsaacGymEnvs' PBT (isaacgymenvs/pbt/mutation.py, Copyright (c) 2018-2023 NVIDIA
Corporation, BSD-3-Clause), with the same definitions and the same draws in the same order. The one difference: the
random source is an argument (`rng`, default the `random` module as there), so a learner's mutations can be seeded.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import Any

Rng = random.Random | ModuleType  # a random.Random, or the `random` module itself


def mutate_float(x: float, change_min: float = 1.1, change_max: float = 1.5, rng: Rng = random) -> float:
    """Multiply or divide (a coin toss) by U(change_min, change_max)."""
    perturb_amount = rng.uniform(change_min, change_max)
    return x / perturb_amount if rng.random() < 0.5 else x * perturb_amount


def mutate_float_min_1(x: float, rng: Rng = random, **kwargs: float) -> float:
    return max(1.0, mutate_float(x, rng=rng, **kwargs))


def mutate_eps_clip(x: float, rng: Rng = random, **kwargs: float) -> float:
    """PPO's clip range: mutate_float, then clamped to [0.01, 0.3]."""
    return min(0.3, max(0.01, mutate_float(x, rng=rng, **kwargs)))


def mutate_mini_epochs(x: int, rng: Rng = random, **kwargs: float) -> int:
    """One more or one fewer (a coin toss), clamped to [1, 8]."""
    new_value = x + 1 if rng.random() < 0.5 else x - 1
    return min(8, max(1, new_value))


def mutate_discount(x: float, rng: Rng = random, **kwargs: float) -> float:
    """For gamma-like values: mutate 1 - x by U(1.1, 1.2) whatever change_min/max are (large changes of gamma change
    the critic's estimates a lot)."""
    return 1.0 - mutate_float(1.0 - x, change_min=1.1, change_max=1.2, rng=rng)


FUNCTIONS: dict[str, Callable[..., Any]] = {  # by name, as `pbt.mutation` entries (config/pbt.py allows these)
    "mutate_float": mutate_float,
    "mutate_float_min_1": mutate_float_min_1,
    "mutate_eps_clip": mutate_eps_clip,
    "mutate_mini_epochs": mutate_mini_epochs,
    "mutate_discount": mutate_discount,
}


def mutate(params: Mapping[str, Any], mutations: Mapping[str, str], mutation_rate: float, change_min: float,
           change_max: float, rng: Rng = random) -> dict[str, Any]:
    """IsaacGymEnvs' `mutate`: each parameter, with probability `mutation_rate`, goes through its function."""
    mutated = dict(params)
    for name, value in params.items():
        if rng.random() > mutation_rate:  # toss a coin whether to perturb this one at all
            continue
        mutated[name] = FUNCTIONS[mutations[name]](value, change_min=change_min, change_max=change_max, rng=rng)
    return mutated
