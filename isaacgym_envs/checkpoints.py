"""Checkpoints found and judged before any of them loads: `checkpoint=` resolved once into a `Checkpoint` that checks
itself against the task. Free of torch, so train.py's early errors come before torch and the simulator load.

- Path: a directory or a missing file is one line naming the checkpoints there are instead (`check_checkpoint_path`).
- Latest: `checkpoint=auto` is the newest .pth of the experiment's earlier runs (`latest_checkpoint`).
- Identity: every library's checkpoint here records its task (`task_identity`: name, sizes, the task.env values that
  decide the observation); `read_task_identity` reads it back from the torch zip in ~ms, with tensors stubbed.
- Algorithm and library: which RL library's weights the file holds (the keys of its saved dict), and for rl_games
  which agent (PPO or SAC) made it.
`isaacgym_envs.rl.checkpoints` loads the file with torch (unreadable files, weight shapes) and saves atomically.
"""

from __future__ import annotations

import dataclasses
import glob
import io
import numbers
import os
import pickle
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from isaacgym_envs.utils.errors import ConfigError

PPO = "a2c_continuous"  # rl_games' algo name of its PPO agent; a checkpoint that records no `algo` is PPO's
SAC = "sac"  # rl_games' SAC agent (isaacgym_envs/rl/sac.py)

# The keys a library's checkpoint holds its weights under (any one), and what a file without them is called.
LIBRARY_WEIGHTS = {
    "rl_games": (("model", "actor"), "is not an rl_games checkpoint (no 'model' weights)"),  # PPO's or SAC's
    "rsl_rl": (("actor_state_dict",), "is not an rsl_rl checkpoint (no 'actor_state_dict')"),
    "skrl": (("policy",), "is not an skrl agent checkpoint (no 'policy' module)"),
}
# The train config that loads each library's checkpoints (rl_games' by its agent: `Checkpoint.train_config`).
LIBRARY_TRAIN = {"rsl_rl": "<Task>RslRl", "skrl": "<Task>Skrl"}


class TrainingFinished(ConfigError):
    """Resuming a checkpoint that is at or past the run's last epoch: nothing to train. train.py prints the line
    and exits 0 without making a run dir (rl_games would train one epoch more, into a new run dir)."""


@dataclass(frozen=True)
class Checkpoint:
    """One checkpoint file and what it records: the task it was made for and the library (and agent) that made it.

    `identity`: `task_identity`'s dict (None for a checkpoint made elsewhere); `keys`: the top-level keys of the
    saved dict (empty where the file is not a dict or was not readable without torch); `epoch`: the rl_games
    epoch it was saved at (its top-level `epoch`), None where it records none; `state`: the saved dict as torch
    loaded it (`rl.checkpoints.load_checkpoint`), None when read without torch.
    """

    path: str
    identity: dict | None = None
    keys: frozenset = frozenset()
    state: dict | None = dataclasses.field(default=None, repr=False, compare=False)
    epoch: int | None = None

    @classmethod
    def resolve(cls, requested: str, *, run_dir: str, experiment: str, test: bool,
                quiet: bool = False) -> Checkpoint | None:
        """`checkpoint=` of a job in `run_dir`: None for "" (start fresh); "auto": the newest checkpoint of the
        experiment's other runs beside `run_dir` (None and a fresh start if there is none, an error for a
        playback), with a line saying which unless `quiet`; any other value a file that must exist (`read`)."""
        if requested != "auto":
            return cls.read(requested) if requested else None
        run_dir = os.path.abspath(run_dir)
        found = latest_checkpoint(os.path.dirname(run_dir), experiment, run_dir)
        if found is None and test:
            raise ConfigError(f"checkpoint=auto found no checkpoint of experiment '{experiment}' under runs/")
        if not quiet:
            doing = "no earlier checkpoint, starting fresh"
            if found:
                doing = f"{'playing back' if test else 'resuming'} {found}"
            print(f"checkpoint=auto: {doing}")
        return cls.read(found) if found else None

    @classmethod
    def read(cls, path: str) -> Checkpoint:
        """The checkpoint at `path`, without torch: one line if it is a directory or missing."""
        check_checkpoint_path(path)
        state = _read_outline(path)
        if not isinstance(state, dict):
            return cls(path)
        return cls(path, _identity_of(state), frozenset(state), epoch=_epoch_of(state))

    @classmethod
    def from_state(cls, path: str, state: Any) -> Checkpoint:
        """The checkpoint whose saved object torch loaded as `state`."""
        if not isinstance(state, dict):
            return cls(path)
        return cls(path, _identity_of(state), frozenset(state), state, _epoch_of(state))

    @property
    def library(self) -> str | None:
        """The RL library whose weights the file holds (`LIBRARY_WEIGHTS`), None where none of ours."""
        return next((name for name, (keys, _) in LIBRARY_WEIGHTS.items() if self.keys.intersection(keys)), None)

    @property
    def algo(self) -> str:
        """The rl_games agent that made it: `sac`, or PPO's `a2c_continuous` (checkpoints without an `algo`)."""
        return (self.identity or {}).get("algo", PPO)

    @property
    def train_config(self) -> str | None:
        """The `train=` that loads this checkpoint (`<Task>PPO`, `<Task>SAC`, `<Task>RslRl`, `<Task>Skrl`)."""
        if self.library == "rl_games":
            return "<Task>SAC" if self.algo == SAC else "<Task>PPO"
        return LIBRARY_TRAIN.get(self.library)

    def check_library(self, library: str) -> None:
        """One line if the file holds no weights of `library` (another library's checkpoint, or a foreign file),
        saying which `train=` loads it where the file is another library's."""
        keys, what = LIBRARY_WEIGHTS[library]
        if not self.keys.intersection(keys):
            other = f"; {self.library} made it: pass train={self.train_config}" if self.library else ""
            raise ConfigError(f"checkpoint={self.path!r} {what}{other}")

    def check_algo(self, algo: str) -> None:
        """One line if the checkpoint was made by the other rl_games agent (PPO <-> SAC)."""
        if self.algo != algo:
            raise ConfigError(f"checkpoint={self.path!r} was made by rl_games' {self.algo} agent, not {algo}: "
                              f"pass train={self.train_config}")

    def check_unfinished(self, limit: tuple[int, str] | None) -> None:
        """Resuming: `TrainingFinished` if the checkpoint is at or past the run's last epoch. `limit`: that epoch
        and the setting it comes from (`epoch_limit`); None: not bounded by epochs."""
        if limit is None or self.epoch is None or self.epoch < limit[0]:
            return
        epochs, key = limit
        raise TrainingFinished(f"training is finished: {self.path} is at epoch {self.epoch} of {key}={epochs}; "
                               f"nothing to do (raise max_iterations to train on)")  # it overrides max_epochs

    def check_task(self, task_name: str, num_obs: int | None = None, num_actions: Any = None,
                   env_value: Callable[[str], Any] | None = None) -> None:
        """One line if the checkpoint was made for another task, observation size or action count, or with other
        values of the task.env keys that decide the observation; nothing to check without an identity.

        `num_obs` None: the sizes come from the config before the task is built, so only the action count
        (task.env.numActions, checked where it is an int) is compared. `env_value(key)`: this run's value of
        task.env.`key`, None where the config does not set it (the recorded `observation_config` is compared).
        """
        info = self.identity
        if info is None:
            return
        path = self.path
        if info["name"] != task_name:
            raise ConfigError(f"checkpoint={path!r} was made for task {info['name']}, not {task_name}")
        if num_obs is None:
            if isinstance(num_actions, int) and info.get("num_actions") not in (None, num_actions):
                raise ConfigError(f"checkpoint={path!r} expects {info['num_actions']} actions; task {task_name} has "
                                  f"{num_actions} (task.env.numActions)")
        elif (info.get("num_obs"), info.get("num_actions")) != (num_obs, num_actions):
            raise ConfigError(f"checkpoint={path!r} expects {info.get('num_obs')} observations and "
                              f"{info.get('num_actions')} actions; task {task_name} has {num_obs} and {num_actions}")
        recorded = info.get("observation_config")
        if not isinstance(recorded, dict) or env_value is None:
            return
        state_only = recorded.get("observations", ["state"]) == ["state"]  # num_obs is the policy's input size
        size = f" ({info['num_obs']} observations)" if state_only and isinstance(info.get("num_obs"), int) else ""
        for key, saved in recorded.items():
            current = env_value(key)
            if current is not None and current != saved:
                raise ConfigError(
                    f"checkpoint={path!r} was trained with task.env.{key}={override_value(saved)}{size}; this run "
                    f"has task.env.{key}={override_value(current)}: add task.env.{key}={override_value(saved)} to "
                    f"load it")


# -- identity: what a checkpoint records about its task, written by every library's save and read without torch

def task_identity(task: Any, **extra: Any) -> dict:
    """What every library's checkpoint records about its task (rl_games' and SAC's `task_info`, skrl's `task_info`
    module, rsl_rl's `infos`): its name, sizes, and the values of the task.env keys that decide its observation
    (`VecTask.obs_config_keys`), all plain values, read back without torch by `read_task_identity`."""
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


class _Stub:
    """Stands in for any class of a checkpoint's pickle other than plain containers (tensors, NumPy scalars)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def __setstate__(self, state: Any) -> None:
        pass

    def __call__(self, *args: Any, **kwargs: Any) -> _Stub:
        return _Stub()


class _IdentityUnpickler(pickle.Unpickler):
    """Unpickles a torch zip checkpoint's data.pkl with every tensor and foreign object stubbed: the plain dicts,
    lists, strings and numbers (the task identity) come back as they are, and nothing is imported."""

    def find_class(self, module: str, name: str) -> Any:
        if module in ("collections", "builtins") and name in ("OrderedDict", "set", "frozenset", "slice"):
            return super().find_class(module, name)
        return _Stub()

    def persistent_load(self, pid: Any) -> Any:
        return None


def _read_outline(path: str) -> Any:
    """The object a torch zip checkpoint holds, its tensors stubbed (~ms); None when the file is not a torch zip
    checkpoint (torch.load judges it later)."""
    try:
        with zipfile.ZipFile(path) as archive:
            name = next((n for n in archive.namelist() if n.endswith("/data.pkl") or n == "data.pkl"), None)
            if name is None:
                return None
            return _IdentityUnpickler(io.BytesIO(archive.read(name))).load()
    except Exception:  # not a zip, a damaged pickle: left to torch.load's own message
        return None


def _identity_of(state: Any) -> dict | None:
    """The task identity in a saved dict: `task_info` (rl_games, SAC, skrl) or rsl_rl's `infos`, with a name."""
    info = (state.get("task_info") or state.get("infos")) if isinstance(state, dict) else None
    return info if isinstance(info, dict) and isinstance(info.get("name"), str) else None


def _epoch_of(state: dict) -> int | None:
    """The rl_games epoch a saved dict records (an int, or NumPy's when torch loaded it); None otherwise."""
    epoch = state.get("epoch")
    return int(epoch) if isinstance(epoch, numbers.Integral) and not isinstance(epoch, bool) else None


def epoch_limit(max_iterations: int | None, train: dict) -> tuple[int, str] | None:
    """The epoch an rl_games run ends at and the setting that says so (`max_iterations`, else the train config's
    `max_epochs`); None for another library's run, or one bounded by frames alone (max_epochs -1)."""
    if train.get("library", "rl_games") != "rl_games":
        return None
    if max_iterations is not None:
        return (max_iterations, "max_iterations") if max_iterations > 0 else None
    epochs = ((train.get("params") or {}).get("config") or {}).get("max_epochs")
    return (epochs, "train.params.config.max_epochs") if isinstance(epochs, int) and epochs > 0 else None


def read_task_identity(path: str) -> dict | None:
    """The task identity a checkpoint of this project records (name, num_obs, num_actions, ...), read without torch;
    None when there is none or the file is not a torch zip checkpoint."""
    return _identity_of(_read_outline(path))


def override_value(value: Any) -> str:
    """A plain value as a Hydra command-line override writes it: [a,b] for lists, true/false, null."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(override_value(v) for v in value) + "]"
    return str(value)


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


# -- path and latest: where `checkpoint=` points, and what there is instead when it points at nothing

def latest_checkpoint(runs_dir: str, experiment: str, exclude: str) -> str | None:
    """The newest .pth under <runs_dir>/<experiment>_*/nn/ (runs other than `exclude`), for `checkpoint=auto`."""
    pattern = os.path.join(runs_dir, glob.escape(experiment) + "_*", "nn", "*.pth")
    found = [p for p in glob.glob(pattern) if os.path.abspath(os.path.dirname(os.path.dirname(p))) != exclude]
    return max(found, key=os.path.getmtime) if found else None


def _pth_files(folder: str) -> list[str]:
    """The .pth files in `folder` (or in its nn/, for a run dir), newest first."""
    found = glob.glob(os.path.join(glob.escape(folder), "*.pth"))
    found += glob.glob(os.path.join(glob.escape(folder), "nn", "*.pth"))
    return sorted(found, key=os.path.getmtime, reverse=True)


def _listing(paths: list[str], limit: int = 6) -> str:
    names = ", ".join(paths[:limit])
    return names + (f" and {len(paths) - limit} more" if len(paths) > limit else "")


def check_checkpoint_path(path: str) -> None:
    """One line if `checkpoint=path` is a directory or missing, saying which checkpoints there are instead."""
    if os.path.isdir(path):
        found = _pth_files(path)
        inside = f"the checkpoints in it: {_listing(found)}" if found else "it holds no .pth file"
        raise ConfigError(f"checkpoint={path!r} is a directory, not a checkpoint file; {inside}")
    if os.path.isfile(path):
        return
    no_best = _no_best_checkpoint_yet(path)
    if no_best:
        raise ConfigError(f"checkpoint={path!r} not found: {no_best}")
    hint = _newest_run_hint(path)
    raise ConfigError(f"checkpoint={path!r} not found" + (f"; {hint}" if hint else ""))


def _no_best_checkpoint_yet(path: str) -> str:
    """For `<run>/nn/<name>.pth` (the best checkpoint) in a run dir that holds other checkpoints but not that one:
    why (rl_games writes it only once the mean reward improves at or after epoch `save_best_after`) and what it has.
    Never an older run's file: `runs/<experiment>` names the newest run, and the user asked for that one."""
    folder = os.path.dirname(path) or "."
    if os.path.basename(os.path.normpath(folder)) != "nn" or os.path.basename(path).startswith("last_"):
        return ""
    found = _pth_files(folder)
    if not found:
        return ""
    run_dir = os.path.dirname(os.path.normpath(folder))
    real = os.path.basename(os.path.realpath(run_dir))
    which = f"run {real}" + (f" (the newest of experiment '{os.path.basename(run_dir)}', {run_dir} links to it)"
                             if os.path.islink(run_dir) else "")
    after = _saved_value(os.path.join(run_dir, "config.yaml"), "train.params.config.save_best_after")
    when = (f"from epoch save_best_after={after} on (train.params.config.save_best_after)" if after is not None
            else "after train.params.config.save_best_after epochs")
    return (f"{which} has no best checkpoint yet: rl_games writes {os.path.basename(path)} when the mean episode "
            f"reward improves, {when}; its checkpoints: {_listing(found)}")


def _saved_value(config_yaml: str, key: str) -> Any:
    """`key` of a run's saved config.yaml, or None (no file, or no such key)."""
    if not os.path.isfile(config_yaml):
        return None
    from omegaconf import OmegaConf

    try:
        return OmegaConf.select(OmegaConf.load(config_yaml), key, default=None)
    except Exception:  # a damaged config.yaml only loses the hint
        return None


def _newest_run_hint(path: str) -> str:
    """For `runs/<experiment>/nn/<file>` (no link yet, e.g. runs made before there was one): the newest
    `runs/<experiment>_*/nn/<file>` there is."""
    parts = os.path.normpath(path).split(os.sep)
    if len(parts) < 3 or parts[-2] != "nn":
        return ""
    runs, experiment, name = os.sep.join(parts[:-3]) or ".", parts[-3], parts[-1]
    candidates = glob.glob(os.path.join(glob.escape(runs), glob.escape(experiment) + "_*", "nn", glob.escape(name)))
    if not candidates:
        return ""
    newest = max(candidates, key=os.path.getmtime)
    return f"the newest run of experiment '{experiment}' has {newest}"
