"""One path from config to task: `compose(overrides)` -> validated config, `make(task=...)` -> VecTask.

Everything that composes `cfg/` or builds a task goes through this module: train.py, `isaacgym_envs.check`,
`isaacgym_envs.export`, the benchmarks and the tests. Hydra, torch and the simulator are imported inside the
functions, so `import isaacgym_envs` stays light and a mistake on the command line is reported before they load.
docs/api.md documents it, and how `make` differs from IsaacGymEnvs' `isaacgymenvs.make`.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from isaacgym_envs.config import TopLevelConfig, ValidatedConfig, pick_seed, validate_config
from isaacgym_envs.utils.errors import ConfigError

if TYPE_CHECKING:
    from omegaconf import DictConfig

    from isaacgym_envs.tasks.base.vec_task import VecTask

CONFIG_DIR = Path(__file__).resolve().parent.parent / "cfg"


def search_path_override(config_dirs: Sequence[str | Path]) -> list[str]:
    """`hydra.searchpath` for extra config folders (each with its own task/ and train/ groups), as `-cd` adds one."""
    if not config_dirs:
        return []
    paths = ",".join(f"file://{Path(d).resolve()}" for d in config_dirs)
    return [f"hydra.searchpath=[{paths}]"]


def compose_config(overrides: Sequence[str] = (), config_dirs: Sequence[str | Path] = (),
                   return_hydra_config: bool = False) -> DictConfig:
    """Hydra-compose `cfg/config.yaml` with command-line style overrides (no run dir, no job); Hydra's errors
    become one-line ConfigErrors (an unknown task lists the available ones, a key missing from the config says
    what it could have meant)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.errors import HydraException, MissingConfigException

    overrides = [*overrides, *search_path_override(config_dirs)]
    try:
        with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
            return hydra_compose(config_name="config", overrides=overrides, return_hydra_config=return_hydra_config)
    except MissingConfigException as error:
        raise _missing_config_error(error) from None
    except HydraException as error:
        missing = re.match(r"Could not override '([^']+)'", str(error))
        if missing:
            raise _unknown_key_error(missing.group(1), overrides) from None
        raise ConfigError(str(error).strip().splitlines()[0]) from None


def _missing_config_error(error: Exception) -> ConfigError:
    found = re.search(r"Could not find '([^'/]+)/([^']+)'", str(error))
    options = sorted(getattr(error, "options", None) or [])
    if found and found.group(1) == "task":
        return ConfigError(f"Unknown task '{found.group(2)}'. Available: {', '.join(options)}")
    if found:
        return ConfigError(f"Unknown {found.group(1)} config '{found.group(2)}'. Available: {', '.join(options)}")
    return ConfigError(str(error).strip().splitlines()[0])


def _unknown_key_error(key: str, overrides: list[str]) -> ConfigError:
    """`key=value` for a key that is not in the composed config: the validator's one line, with a "did you mean"
    from the keys allowed beside it (Hydra's own message suggests `+key=value`, which would add the typo)."""
    from dataclasses import fields

    from omegaconf import DictConfig, OmegaConf

    from isaacgym_envs.config import RL_GAMES_CONFIG_KEYS, RL_GAMES_PARAMS_KEYS

    parent_path, _, leaf = key.rpartition(".")
    try:
        cfg = compose_config([o for o in overrides if o.split("=", 1)[0] != key])
    except ConfigError:
        cfg = None
    task_name = str(cfg.task.name) if cfg is not None else "?"
    if not parent_path:  # the same line as the schema's for `+key=value`
        allowed, source = [f.name for f in fields(TopLevelConfig)], "command line or cfg/config.yaml"
    elif parent_path in ("train.params", "train.params.config"):  # as check_train_config words it
        keys = RL_GAMES_PARAMS_KEYS if parent_path == "train.params" else RL_GAMES_CONFIG_KEYS
        source = f"cfg/train/{task_name}PPO.yaml"
        if leaf in keys:
            return ConfigError(f"'{key}' is not in {source}: to add this rl_games key, use +{key}=VALUE")
        hint = difflib.get_close_matches(leaf, keys, n=1)
        suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
        return ConfigError(f"Unknown config key '{key}' ({source}).{suggestion}")
    else:  # task.* (or train.* outside params): the keys the composed YAML has there
        parent = OmegaConf.select(cfg, parent_path) if cfg is not None else None
        allowed = [str(k) for k in parent.keys()] if isinstance(parent, DictConfig) else []
        group = parent_path.split(".", 1)[0]
        source = f"cfg/task/{task_name}.yaml" if group == "task" else f"cfg/train/{task_name}PPO.yaml"
    hint = difflib.get_close_matches(leaf, allowed, n=1)
    suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
    where = f" Allowed here: {', '.join(sorted(allowed))}" if allowed else " (to add a key, use +KEY=VALUE)"
    return ConfigError(f"Unknown config key '{key}' ({source}).{suggestion}{where}")


def compose(overrides: Sequence[str] = (), config_dirs: Sequence[str | Path] = ()) -> ValidatedConfig:
    """Compose `cfg/` (and `config_dirs`) with `overrides` as on train.py's command line, and validate it.

    >>> config = compose(["task=Ant", "num_envs=64"])
    >>> config.task.env.numEnvs
    64
    """
    return validate_config(compose_config(overrides, config_dirs))


def compose_with_run_dir(overrides: Sequence[str] = (),
                         config_dirs: Sequence[str | Path] = ()) -> tuple[ValidatedConfig, str]:
    """`compose`, and the run dir that Hydra would give this command line (`hydra.run.dir`, its time taken now)."""
    from omegaconf import open_dict

    cfg = compose_config(overrides, config_dirs, return_hydra_config=True)
    run_dir = str(cfg.hydra.run.dir)
    with open_dict(cfg):
        del cfg["hydra"]
    return validate_config(cfg), run_dir


def resolve_device(requested: str, what: str) -> str:
    """'auto' -> cuda:0 when CUDA is available, else cpu (with a one-line notice)."""
    import torch

    if requested != "auto":
        if requested.startswith("cuda") and not torch.cuda.is_available():
            raise ConfigError(f"{what}={requested} but CUDA is not available here; allowed: cpu, auto")
        return requested
    if torch.cuda.is_available():
        return "cuda:0"
    print(f"note: {what}=auto found no CUDA device; using the CPU")
    return "cpu"


def resolve_devices(top: TopLevelConfig) -> tuple[str, str]:
    """(sim_device, rl_device) of a config: rl_device=auto follows the simulation's device."""
    sim_device = resolve_device(top.sim_device, "sim_device")
    rl_device = sim_device if top.rl_device == "auto" else resolve_device(top.rl_device, "rl_device")
    return sim_device, rl_device


def build_task(config: ValidatedConfig, sim_device: str, rl_device: str, seed: int) -> VecTask:
    """The one place a task is constructed: the validated task config on resolved devices, seeded."""
    return config.task_class(config.task, sim_device, rl_device, seed=seed)


def make(
    task: str = "Ant",
    num_envs: int | None = None,
    sim_device: str = "auto",
    rl_device: str = "auto",
    seed: int = 42,
    headless: bool = True,
    overrides: Sequence[str] = (),
    config_dirs: Sequence[str | Path] = (),
) -> VecTask:
    """A ready task (IsaacGymEnvs' `isaacgymenvs.make`): `cfg/task/<task>.yaml` with `overrides`, validated, built.

    num_envs: None keeps the YAML's `numEnvs`. seed: -1 picks one (printed). headless is recorded only: the viewer
    belongs to train.py. Returns the VecTask: `reset()` -> obs dict, `step(actions)` -> (obs dict, rewards, dones,
    extras), torch tensors on `rl_device`. Call `close()` when done to free the simulation.
    """
    args = [f"task={task}", f"sim_device={sim_device}", f"rl_device={rl_device}", f"seed={seed}",
            f"headless={headless}"]
    if num_envs is not None:
        args.append(f"num_envs={num_envs}")
    config = compose([*args, *overrides], config_dirs)
    for note in config.top.notes():
        print(note)
    sim, rl = resolve_devices(config.top)
    return build_task(config, sim, rl, pick_seed(config.top.seed))
