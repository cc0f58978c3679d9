"""Task registry: name -> task class, imported on first use so a reward import stays light."""

from __future__ import annotations

import importlib

from isaacgym_envs.utils.errors import ConfigError

TASKS: dict[str, str] = {
    "Ant": "isaacgym_envs.tasks.ant:Ant",
    "Cartpole": "isaacgym_envs.tasks.cartpole:Cartpole",
    "CartpoleCamera": "isaacgym_envs.tasks.cartpole_camera:CartpoleCamera",
    "Humanoid": "isaacgym_envs.tasks.humanoid:Humanoid",
    "ShadowHand": "isaacgym_envs.tasks.shadow_hand:ShadowHand",
}


def task_class(name: str) -> type:
    """The VecTask subclass registered as `name`; a one-line ConfigError for unknown names."""
    if name not in TASKS:
        raise ConfigError(f"Unknown task '{name}'. Available: {', '.join(sorted(TASKS))}")
    module_name, class_name = TASKS[name].split(":")
    return getattr(importlib.import_module(module_name), class_name)
