"""Checkpoint files with torch: written atomically, loaded onto the CPU, and judged by their weights.

What a checkpoint records and whether it fits a task is `isaacgym_envs.checkpoints` (free of torch); this module
loads the file (one line for a truncated or foreign one) and looks at the tensors themselves.
"""

from __future__ import annotations

import contextlib
import os
from typing import Any

import torch

from isaacgym_envs.checkpoints import Checkpoint, check_checkpoint_path
from isaacgym_envs.run_dirs import write_atomic
from isaacgym_envs.utils.errors import ConfigError


def atomic_torch_save(state: Any, path: str) -> None:
    """`torch.save(state, path)`, whole or not at all and on disk before the rename (`run_dirs.write_atomic`)."""

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            torch.save(state, f)

    write_atomic(path, write, fsync=True)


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


def _readable(path: str) -> Any:
    """What the file at `path` holds, on the CPU; one line if torch cannot read it."""
    try:
        return torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # truncated or foreign file: torch raises many kinds
        raise ConfigError(f"checkpoint={path!r} is not a readable checkpoint ({type(error).__name__})") from None


def load_checkpoint_state(path: str) -> dict:
    """The dict a checkpoint file holds, on the CPU; one line if it is missing, unreadable or not a dict."""
    if not os.path.isfile(path):
        raise ConfigError(f"checkpoint={path!r} not found")
    state = _readable(path)
    if not isinstance(state, dict):
        raise ConfigError(f"checkpoint={path!r} is not a checkpoint of this project (no task identity)")
    return state


def load_checkpoint(path: str, library: str = "rl_games") -> Checkpoint:
    """The checkpoint at `path` loaded with torch: one line if it is missing, unreadable, or holds no weights of
    `library` (`Checkpoint.check_library`). Its `state` is the saved dict."""
    if library == "rl_games":  # a missing path lists the checkpoints there are; a non-dict is not rl_games'
        check_checkpoint_path(path)
        checkpoint = Checkpoint.from_state(path, _readable(path))
    else:
        checkpoint = Checkpoint.from_state(path, load_checkpoint_state(path))
    checkpoint.check_library(library)
    return checkpoint


def preflight_checkpoint(path: str, task_name: str, num_obs: int | None, num_actions: int | None) -> None:
    """Before the simulator loads: one line if `checkpoint=path` is missing, unreadable, or was made for another task
    or another observation/action size (the task identity every library's checkpoint here records: rl_games'
    and SAC's `task_info`, skrl's `task_info` module, rsl_rl's `infos`). A size None: not checked here (the
    built task checks it again)."""
    check_checkpoint_path(path)
    checkpoint = Checkpoint.from_state(path, load_checkpoint_state(path))
    info = checkpoint.identity
    if info is None:  # an rl_games checkpoint made elsewhere
        check_weight_shapes(path, checkpoint.state, task_name, num_obs, num_actions)
        return
    checkpoint.check_task(task_name, info.get("num_obs") if num_obs is None else num_obs,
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
