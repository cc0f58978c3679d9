"""Checkpoint files: written atomically, and checked before rl_games loads them."""

from __future__ import annotations

import contextlib
import dataclasses
import os
from typing import Any

import torch

from isaacgym_envs.run_dirs import check_checkpoint_path, write_atomic
from isaacgym_envs.utils.errors import ConfigError


def atomic_torch_save(state: Any, path: str) -> None:
    """`torch.save(state, path)`, whole or not at all and on disk before the rename (`run_dirs.write_atomic`)."""

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            torch.save(state, f)

    write_atomic(path, write, fsync=True)


def task_identity(task: Any, **extra: Any) -> dict:
    """What every library's checkpoint records about its task (rl_games' and SAC's `task_info`, skrl's `task_info`
    module, rsl_rl's `infos`): its name, sizes, and the values of the task.env keys that decide its observation
    (`VecTask.obs_config_keys`), all plain values, read back without torch by `run_dirs.read_task_identity`."""
    env = task.cfg.env
    observation = {key: plain_value(getattr(env, key)) for key in task.obs_config_keys if hasattr(env, key)}
    return {"name": task.cfg.name, "num_obs": task.num_obs, "num_actions": task.num_actions,
            **({"observation_config": observation} if observation else {}), **extra}


def plain_value(value: Any) -> Any:
    """A config value as str/int/float/bool/None, or lists and dicts of them (a checkpoint is read with its
    classes stubbed, so nothing else would come back): dataclasses as dicts, anything else as its str."""
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return plain_value(dataclasses.asdict(value))
    if isinstance(value, dict):
        return {str(k): plain_value(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain_value(v) for v in value]
    return str(value)


@contextlib.contextmanager
def weights_fit(path: str):
    """Turns torch's many-line `load_state_dict` error (a checkpoint of another network: other units, another
    model type) into one line naming `path` and the first mismatch."""
    try:
        yield
    except RuntimeError as error:
        text = str(error)
        if "Error(s) in loading state_dict" not in text:
            raise
        detail = next((line.strip() for line in text.splitlines()[1:] if line.strip()), "")
        raise ConfigError(f"checkpoint={path!r} does not fit this policy network (made with another "
                          f"train.params.network?): {detail[:300]}") from None


def read_checkpoint_info(path: str) -> dict | None:
    """The task identity stored in an rl_games checkpoint (None for checkpoints made elsewhere).

    Fails with one line if `path` is missing, truncated or not an rl_games checkpoint.
    """
    check_checkpoint_path(path)  # a directory or a missing file: one line listing the checkpoints there are
    try:
        state = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # truncated or foreign file: torch raises many kinds
        raise ConfigError(f"checkpoint={path!r} is not a readable checkpoint ({type(error).__name__})") from None
    if not isinstance(state, dict) or not ("model" in state or "actor" in state):  # PPO's or SAC's weights
        raise ConfigError(f"checkpoint={path!r} is not an rl_games checkpoint (no 'model' weights)")
    return state.get("task_info")


def check_checkpoint_matches(path: str, info: dict | None, task_name: str, num_obs: int, num_actions: int) -> None:
    """Fail with one line if the checkpoint was made for another task or observation/action size."""
    if info is None:
        return
    if info.get("name") != task_name:
        raise ConfigError(f"checkpoint={path!r} was made for task {info.get('name')}, not {task_name}")
    if (info.get("num_obs"), info.get("num_actions")) != (num_obs, num_actions):
        raise ConfigError(
            f"checkpoint={path!r} expects {info.get('num_obs')} observations and {info.get('num_actions')} actions; "
            f"task {task_name} has {num_obs} and {num_actions}"
        )


def load_to_cpu(filename: str) -> Any:
    """rl_games' `torch_ext.safe_load` with `map_location="cpu"`: a checkpoint trained on a GPU plays back or resumes
    on a machine without one (rl_games 1.6.5 loads tensors onto the device they were saved from). Weights and
    optimizer state are copied onto the model's device by `load_state_dict` afterwards. (rl_games' own allow-list
    of NumPy globals only matters for weights_only=True, which it does not use.)
    """
    return torch.load(filename, map_location="cpu", weights_only=False)


def install_cpu_loading() -> None:
    """Route rl_games' checkpoint loading (players and agents alike) through `load_to_cpu`."""
    from rl_games.algos_torch import torch_ext

    torch_ext.safe_load = load_to_cpu


def expected_num_obs(task_class: type, task_cfg: Any) -> int | None:
    """The observation size a task of `task_class` with config `task_cfg` will have, from the class alone (no
    simulator): its `obs_layout` sizes, or ShadowHand's `observationType`; None where only the built task knows
    (image observations, a task that sets its layout at run time)."""
    env = getattr(task_cfg, "env", None)
    if list(getattr(env, "observations", ["state"])) != ["state"]:
        return None
    observation_type = getattr(env, "observationType", None)
    if observation_type is not None:
        import importlib

        size = getattr(importlib.import_module(task_class.__module__), "observation_size", None)
        return size(observation_type) if callable(size) else None
    return getattr(task_class, "num_obs", None) if "obs_layout" in vars(task_class) else None


def load_checkpoint_state(path: str) -> dict:
    """The dict a checkpoint file holds, on the CPU; one line if it is missing, unreadable or not a dict."""
    if not os.path.isfile(path):
        raise ConfigError(f"checkpoint={path!r} not found")
    try:
        state = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # truncated or foreign file: torch raises many kinds
        raise ConfigError(f"checkpoint={path!r} is not a readable checkpoint ({type(error).__name__})") from None
    if not isinstance(state, dict):
        raise ConfigError(f"checkpoint={path!r} is not a checkpoint of this project (no task identity)")
    return state


def preflight_checkpoint(path: str, task_name: str, num_obs: int | None, num_actions: int | None) -> None:
    """Before the simulator loads: one line if `checkpoint=path` is missing, unreadable, or was made for another task
    or another observation/action size (the task identity every library's checkpoint here records: rl_games'
    and SAC's `task_info`, skrl's `task_info` module, rsl_rl's `infos`). `num_obs` None: not checked here (the
    built task checks it again)."""
    check_checkpoint_path(path)
    state = load_checkpoint_state(path)
    info = state.get("task_info") or state.get("infos")
    if not isinstance(info, dict) or "name" not in info:
        check_weight_shapes(path, state, task_name, num_obs, num_actions)  # an rl_games checkpoint made elsewhere
        return
    check_checkpoint_matches(path, info, task_name, info.get("num_obs") if num_obs is None else num_obs,
                             info.get("num_actions") if num_actions is None else num_actions)


def check_weight_shapes(path: str, state: dict, task_name: str, num_obs: int | None, num_actions: int | None) -> None:
    """For an rl_games PPO checkpoint without our task identity: the observation size from its input normalizer
    (`running_mean_std.running_mean`) and the action count from its mean head (`a2c_network.mu.weight`)."""
    model = state.get("model")
    if not isinstance(model, dict):
        return
    mean, mu = model.get("running_mean_std.running_mean"), model.get("a2c_network.mu.weight")
    saved_obs = int(mean.shape[0]) if isinstance(mean, torch.Tensor) and mean.dim() == 1 else None
    saved_actions = int(mu.shape[0]) if isinstance(mu, torch.Tensor) and mu.dim() == 2 else None
    if (num_obs is not None and saved_obs not in (None, num_obs)) or \
            (num_actions is not None and saved_actions not in (None, num_actions)):
        raise ConfigError(f"checkpoint={path!r} holds a policy for {saved_obs or '?'} observations and "
                          f"{saved_actions or '?'} actions (from its weights); task {task_name} has {num_obs} and "
                          f"{num_actions}")
