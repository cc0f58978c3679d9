"""What config validation needs from tasks and RL libraries, filled in by them: config.py imports neither.

Entries are entry-point strings, "pkg.module:attr" (as gymnasium's `register(id, entry_point=...)`), imported on
first use, so registering costs nothing and a mistake in the top-level or train keys is reported before torch or
the simulator load. `isaacgym_envs.tasks` registers the shipped tasks and `isaacgym_envs.rl` each library's train
config check when they are imported; `isaacgym_envs.api`, the one place configs are composed, imports both.
A task from outside the package needs no entry here: its YAML names its class (`class: "pkg.module:Class"`).
"""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable
from typing import Any

from isaacgym_envs.utils.errors import ConfigError, did_you_mean

TASKS: dict[str, str] = {}  # task name -> "pkg.module:Class" of its VecTask subclass
TRAIN_CONFIG_CHECKS: dict[str, str] = {}  # train.library -> "pkg.module:function"(train, task_name, source)


def register_task(name: str, entry_point: str) -> None:
    TASKS[name] = entry_point


def register_train_config_check(library: str, entry_point: str) -> None:
    TRAIN_CONFIG_CHECKS[library] = entry_point


def task_class(name: str, class_path: str | None = None) -> type:
    """The task class of `name`: its YAML's `class` ("pkg.module:Class") if given, else the registered one.

    Raises a one-line ConfigError for an unknown name or a class that cannot be imported.
    """
    if class_path is None:
        if name not in TASKS:
            hint = did_you_mean(name, TASKS)
            raise ConfigError(f"Unknown task '{name}'.{hint} Available: {', '.join(sorted(TASKS)) or _NOTHING}")
        class_path = TASKS[name]
    cls = load(class_path, f"task.class={class_path!r} (cfg/task/{name}.yaml)")
    if not (isinstance(cls, type) and hasattr(cls, "config_class")):
        raise ConfigError(f"task.class={class_path!r} (cfg/task/{name}.yaml) is not a VecTask subclass")
    return cls


def train_config_check(library: str) -> Callable[[dict, str, str | None], None]:
    """The function that checks a `train.library=<library>` config (one-line ConfigErrors)."""
    if library not in TRAIN_CONFIG_CHECKS:
        allowed = ", ".join(sorted(TRAIN_CONFIG_CHECKS)) or _NOTHING
        raise ConfigError(f"train.library={library!r} is not allowed; allowed: {allowed}")
    return load(TRAIN_CONFIG_CHECKS[library], f"train.library={library}")


_NOTHING = "none registered (import isaacgym_envs.api, which registers the shipped ones)"


def load(entry_point: str, what: str) -> Any:
    """Import "pkg.module:attr" (from an installed package, PYTHONPATH or, as `python -m` does, the current dir)."""
    module_name, _, attr = entry_point.partition(":")
    if not module_name or not attr:
        raise ConfigError(f"{what} is not allowed: it must be 'pkg.module:Name'")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as error:
        if os.getcwd() in sys.path or error.name != module_name.split(".")[0]:
            raise ConfigError(f"{what}: cannot import {module_name} ({error})") from None
        sys.path.append(os.getcwd())
        return load(entry_point, what)
    if not hasattr(module, attr):
        raise ConfigError(f"{what}: {module_name} has no {attr}")
    return getattr(module, attr)
