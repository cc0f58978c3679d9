"""Task registry: name -> task class, imported on first use so a reward import stays light.

The shipped tasks are listed in `TASKS`. Any other task names its class in its own YAML, `class: "pkg.module:Class"`
(docs/writing-your-own-task.md), so a task from outside the package needs no edit here.
"""

from __future__ import annotations

import importlib
import os
import sys

from isaacgym_envs.utils.errors import ConfigError, did_you_mean

TASKS: dict[str, str] = {
    "Ant": "isaacgym_envs.tasks.ant:Ant",
    "Cartpole": "isaacgym_envs.tasks.cartpole:Cartpole",
    "CartpoleCamera": "isaacgym_envs.tasks.cartpole_camera:CartpoleCamera",
    "Humanoid": "isaacgym_envs.tasks.humanoid:Humanoid",
    "ShadowHand": "isaacgym_envs.tasks.shadow_hand:ShadowHand",
}


def task_class(name: str, class_path: str | None = None) -> type:
    """The VecTask subclass of task `name`: its YAML's `class` ("pkg.module:Class") if given, else the shipped one.

    Raises a one-line ConfigError for an unknown name or a class that cannot be imported.
    """
    if class_path is None:
        if name not in TASKS:
            hint = did_you_mean(name, TASKS)
            raise ConfigError(f"Unknown task '{name}'.{hint} Available: {', '.join(sorted(TASKS))}")
        class_path = TASKS[name]
    return load_class(class_path, f"task.class={class_path!r} (cfg/task/{name}.yaml)")


def load_class(class_path: str, what: str) -> type:
    """Import "pkg.module:Class" (from an installed package, PYTHONPATH or, as `python -m` does, the current dir)."""
    from isaacgym_envs.tasks.base.vec_task import VecTask

    module_name, _, class_name = class_path.partition(":")
    if not module_name or not class_name:
        raise ConfigError(f"{what} is not allowed: it must be 'pkg.module:Class'")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as error:
        if os.getcwd() in sys.path or error.name != module_name.split(".")[0]:
            raise ConfigError(f"{what}: cannot import {module_name} ({error})") from None
        sys.path.append(os.getcwd())
        return load_class(class_path, what)
    cls = getattr(module, class_name, None)
    if not (isinstance(cls, type) and issubclass(cls, VecTask)):
        raise ConfigError(f"{what}: {module_name} has no VecTask subclass named {class_name}")
    return cls
