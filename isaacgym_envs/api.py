"""One path from config to task: `compose(overrides)` -> validated config, `make(task=...)` -> VecTask.

Everything that composes `cfg/` or builds a task goes through this module: train.py, `isaacgym_envs.check`,
`isaacgym_envs.export`, the benchmarks and the tests. Hydra, torch and the simulator are imported inside the
functions, so `import isaacgym_envs` stays light and a mistake on the command line is reported before they load.
docs/api.md documents it, and how `make` differs from IsaacGymEnvs' `isaacgymenvs.make`.
"""

from __future__ import annotations

import difflib
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import isaacgym_envs.rl  # noqa: F401  (registers the shipped RL libraries' train-config checks)
import isaacgym_envs.tasks  # noqa: F401  (registers the shipped tasks)
from isaacgym_envs import ige_compat
from isaacgym_envs.checkpoints import LIBRARY_WEIGHTS, Checkpoint
from isaacgym_envs.config import TopLevelConfig, ValidatedConfig, pick_seed, validate_config
from isaacgym_envs.config_files import chosen_files
from isaacgym_envs.utils.errors import ConfigError, did_you_mean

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

    given = list(overrides)
    overrides = [*overrides, *search_path_override(config_dirs)]
    try:
        with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
            cfg = hydra_compose(config_name="config", overrides=overrides, return_hydra_config=return_hydra_config)
    except MissingConfigException as error:
        raise _missing_config_error(error) from None
    except HydraException as error:
        missing = re.match(r"Could not override '([^']+)'", str(error))
        if missing:
            raise _unknown_key_error(missing.group(1), overrides) from None
        raise ConfigError(str(error).strip().splitlines()[0]) from None
    check_task_override_types(cfg, given, config_dirs)
    return cfg


def check_task_override_types(cfg: DictConfig, overrides: Sequence[str], config_dirs: Sequence[str | Path]) -> None:
    """A `task.KEY=VALUE` override whose value is not of the kind the task's YAML gives there (a number, true/false,
    a list, a mapping) fails here with one line, before the task module (torch, the simulator) is imported; the
    task's schema checks the exact type and range afterwards."""
    from isaacgym_envs.config import task_value_problem

    keys = [o.split("=", 1)[0].lstrip("+") for o in overrides
            if "=" in o and o.startswith(("task.", "++task.")) and not o.startswith("~")]
    if not keys:
        return
    try:
        defaults = compose_config([o for o in overrides if o.split("=", 1)[0].lstrip("+") not in keys], config_dirs)
    except ConfigError:  # the overrides need each other: the task's schema checks them
        return
    for key in keys:
        task_value_problem(key, plain_select(cfg, key), plain_select(defaults, key),
                           f"cfg/task/{cfg.task.name}.yaml")


def plain_select(cfg: Any, key: str, resolve: bool = False) -> Any:
    """`key` of a composed config as plain Python (lists and dicts, not OmegaConf containers); None where unset,
    or where it (or, with `resolve`, a value inside it) does not resolve: later checks say why."""
    from omegaconf import DictConfig, ListConfig, OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    value = OmegaConf.select(cfg, key, default=None, throw_on_resolution_failure=False)
    if not isinstance(value, DictConfig | ListConfig):
        return value
    try:
        return OmegaConf.to_container(value, resolve=resolve)
    except OmegaConfBaseException:
        return None


def _missing_config_error(error: Exception) -> ConfigError:
    found = re.search(r"Could not find '([^'/]+)/([^']+)'", str(error))
    options = sorted(getattr(error, "options", None) or [])
    if found and found.group(1) == "task":
        hint = did_you_mean(found.group(2), options)
        return ConfigError(f"Unknown task '{found.group(2)}'.{hint} Available: {', '.join(options)}")
    if found:
        hint = did_you_mean(found.group(2), options)
        return ConfigError(f"Unknown {found.group(1)} config '{found.group(2)}'.{hint} Available: {', '.join(options)}")
    return ConfigError(str(error).strip().splitlines()[0])


def _unknown_key_error(key: str, overrides: list[str]) -> ConfigError:
    """`key=value` for a key that is not in the composed config: the validator's one line, with a "did you mean"
    from the keys allowed beside it (Hydra's own message suggests `+key=value`, which would add the typo)."""
    from dataclasses import fields

    from omegaconf import DictConfig, OmegaConf

    from isaacgym_envs.rl.rlgames_config import RL_GAMES_CONFIG_KEYS, RL_GAMES_PARAMS_KEYS

    parent_path, _, leaf = key.rpartition(".")
    try:
        cfg, files = _compose_with_files([o for o in overrides if o.split("=", 1)[0] != key])
    except ConfigError:
        cfg, files = None, {}
    task_name = str(cfg.task.name) if cfg is not None else "?"
    if not parent_path:  # the same line as the schema's for `+key=value`
        allowed, source = [f.name for f in fields(TopLevelConfig)], "command line or cfg/config.yaml"
    elif parent_path in ("train.params", "train.params.config"):  # as check_train_config words it
        keys = RL_GAMES_PARAMS_KEYS if parent_path == "train.params" else RL_GAMES_CONFIG_KEYS
        source = files.get("train", f"cfg/train/{task_name}PPO.yaml")
        if leaf in keys:
            return ConfigError(f"'{key}' is not in {source}: to add this rl_games key, use +{key}=VALUE")
        hint = difflib.get_close_matches(leaf, keys, n=1)
        suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
        return ConfigError(f"Unknown config key '{key}' ({source}).{suggestion}")
    elif parent_path.startswith("hydra."):  # Hydra's own settings (hydra.sweeper.n_trials, ...), or a plugin's
        parent = _hydra_node(parent_path, [o for o in overrides if o.split("=", 1)[0] != key])
        allowed = [str(k) for k in parent.keys()] if isinstance(parent, DictConfig) else []
        group = "/".join(parent_path.split(".")[:2])  # hydra/sweeper: the file of hydra/sweeper=optuna_ppo
        source = files.get(group, "Hydra's config")
    else:  # task.* (or train.* outside params): the keys the composed YAML has there
        parent = OmegaConf.select(cfg, parent_path) if cfg is not None else None
        allowed = [str(k) for k in parent.keys()] if isinstance(parent, DictConfig) else []
        group = parent_path.split(".", 1)[0]
        guess = {"task": f"cfg/task/{task_name}.yaml", "pbt": "cfg/pbt"}.get(group, f"cfg/train/{task_name}PPO.yaml")
        source = files.get(group, guess)
    hint = difflib.get_close_matches(leaf, allowed, n=1)
    suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
    other = _group_option_with_key(parent_path, leaf) if not hint else None
    if other:  # viewer.port with the default viewer=gl: the key is another option's of the same config group
        suggestion = (f" '{leaf}' is a key of {parent_path}={other} (cfg/{parent_path}/{other}.yaml): add "
                      f"{parent_path}={other}.")
    where = f" Allowed here: {', '.join(sorted(allowed))}" if allowed else " (to add a key, use +KEY=VALUE)"
    return ConfigError(f"Unknown config key '{key}' ({source}).{suggestion}{where}")


def _group_option_with_key(group: str, leaf: str) -> str | None:
    """The first option of config group `group` (cfg/<group>/<option>.yaml) whose top level has `leaf`."""
    folder = CONFIG_DIR / group
    if "." in group or not folder.is_dir():
        return None
    from omegaconf import DictConfig, OmegaConf

    for path in sorted(folder.glob("*.yaml")):
        node = OmegaConf.load(path)
        if isinstance(node, DictConfig) and leaf in node:
            return path.stem
    return None


def _hydra_node(path: str, overrides: list[str]) -> Any:
    """The node at `path` (hydra.sweeper, ...) of the config composed with its hydra node; None if it fails."""
    from omegaconf import OmegaConf

    try:
        return OmegaConf.select(compose_config(overrides, return_hydra_config=True), path)
    except ConfigError:
        return None


def compose(overrides: Sequence[str] = (), config_dirs: Sequence[str | Path] = ()) -> ValidatedConfig:
    """Compose `cfg/` (and `config_dirs`) with `overrides` as on train.py's command line, and validate it.

    >>> config = compose(["task=Ant", "num_envs=64"])
    >>> config.task.env.numEnvs
    64
    """
    return compose_with_run_dir(overrides, config_dirs)[0]


def _compose_with_files(overrides: Sequence[str] = (), config_dirs: Sequence[str | Path] = (),
                        hydra_out: dict | None = None) -> tuple[DictConfig, dict[str, str]]:
    """`compose_config` without its `hydra` node, and the file each group came from (for error messages)."""
    from omegaconf import open_dict

    cfg = compose_config(overrides, config_dirs, return_hydra_config=True)
    files = chosen_files(cfg.hydra)
    if hydra_out is not None:
        hydra_out["run_dir"] = str(cfg.hydra.run.dir)
    with open_dict(cfg):
        del cfg["hydra"]
    return cfg, files


def compose_with_run_dir(overrides: Sequence[str] = (), config_dirs: Sequence[str | Path] = (),
                         notes: list[str] | None = None) -> tuple[ValidatedConfig, str]:
    """`compose`, and the run dir that Hydra would give this command line (`hydra.run.dir`, its time taken now).

    A `task.randomization.*` override that changes nothing gets a note saying what turns it on: printed to stderr,
    or appended to `notes` (a sweep prints each note once for all its points).
    """
    from omegaconf import OmegaConf

    from isaacgym_envs.config import camera_tensor_bytes
    from isaacgym_envs.config.validation import inert_randomization_overrides
    from isaacgym_envs.memory import check_cpu_worlds_fit

    hydra: dict = {}
    cfg, files = _compose_with_files(overrides, config_dirs, hydra)
    checkpoint = cfg.get("checkpoint")
    if isinstance(checkpoint, str) and checkpoint not in ("", "auto"):  # one line before the task module (torch) loads
        read = Checkpoint.read(checkpoint)
        read.check_task(str(cfg.task.name), num_actions=OmegaConf.select(cfg, "task.env.numActions"),
                        env_value=lambda key: plain_select(cfg, f"task.env.{key}", resolve=True))
        check_checkpoint_library(read, plain_select(cfg, "train", resolve=True))
    num_envs = cfg.get("num_envs") or OmegaConf.select(cfg, "task.env.numEnvs")
    if isinstance(num_envs, int) and isinstance(cfg.get("sim_device"), str):
        check_cpu_worlds_fit(str(cfg.task.name), num_envs, cfg.sim_device, cfg.get("physics"),  # for the RAM
                             camera_tensor_bytes(plain_select(cfg, "task.env.cameras", resolve=True)))
    config = validate_config(cfg, files)
    inert = inert_randomization_overrides(config.task, config.task.randomize, overrides)
    if notes is None:
        for note in inert:
            print(note, file=sys.stderr)
    else:
        notes.extend(inert)
    return config, hydra["run_dir"]


def check_checkpoint_library(checkpoint: Checkpoint, train: Any) -> None:
    """Before torch: one line if the checkpoint holds another library's weights than `train.library` (or the other
    rl_games agent's), saying which `train=` loads it. Only where the file was read without torch (its keys)."""
    if not checkpoint.keys or not isinstance(train, dict):
        return
    library = train.get("library", "rl_games")
    if library in LIBRARY_WEIGHTS:
        checkpoint.check_library(library)
    algo = ((train.get("params") or {}).get("algo") or {}).get("name")
    if library == "rl_games" and isinstance(algo, str):
        checkpoint.check_algo(algo)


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
    seed: int = 42,
    task: str = "Ant",
    num_envs: int | None = None,
    sim_device: str = "auto",
    rl_device: str = "auto",
    graphics_device_id: int = -1,
    headless: bool = False,
    multi_gpu: bool = False,
    virtual_screen_capture: bool = False,
    force_render: bool = True,
    cfg: DictConfig | ValidatedConfig | None = None,
    *,
    overrides: Sequence[str] = (),
    config_dirs: Sequence[str | Path] = (),
) -> VecTask:
    """A ready task: `cfg/task/<task>.yaml` with `overrides`, validated, built. IsaacGymEnvs' `isaacgymenvs.make`
    signature (same positional order, keywords and defaults), so its calls run unchanged.

    num_envs: None keeps the YAML's `numEnvs`. seed: -1 picks one (printed). cfg: a composed config (a DictConfig
    with task and train, from `compose_config`, or `compose`'s ValidatedConfig) used instead of composing `task`;
    num_envs, if given, still sets its numEnvs. headless is recorded only (the viewer belongs to train.py);
    graphics_device_id, multi_gpu, virtual_screen_capture and force_render are noted and ignored when given another
    value than their default (ige_compat.MAKE_IGNORED). Returns the VecTask: `reset()` -> obs dict, `step(actions)`
    -> (obs dict, rewards, dones, extras), torch tensors on `rl_device`. Call `close()` when done.
    """
    from omegaconf import DictConfig

    args = [f"sim_device={sim_device}", f"rl_device={rl_device}", f"seed={seed}", f"headless={headless}"]
    if num_envs is not None:
        args.append(f"num_envs={num_envs}")
    if cfg is None:
        config = compose([f"task={task}", *args, *overrides], config_dirs)
    else:
        if isinstance(cfg, DictConfig):
            files = {}
            if "hydra" in cfg:  # composed with its hydra node (return_hydra_config=True, or a Hydra job's cfg)
                from omegaconf import open_dict

                files, cfg = chosen_files(cfg.hydra), cfg.copy()
                with open_dict(cfg):
                    del cfg["hydra"]
            cfg = validate_config(cfg, files)
        if not isinstance(cfg, ValidatedConfig):
            raise ConfigError(f"make(cfg=...) takes a composed config (a DictConfig or compose()'s result), not "
                              f"{type(cfg).__name__}")
        config = cfg
        config = _with_make_arguments(config, seed, num_envs, sim_device, rl_device)
    notes = ige_compat.make_notes(graphics_device_id=graphics_device_id, multi_gpu=multi_gpu,
                                  virtual_screen_capture=virtual_screen_capture, force_render=force_render)
    for note in [*config.top.notes(), *config.notes, *notes]:
        print(note)
    sim, rl = resolve_devices(config.top)
    return build_task(config, sim, rl, pick_seed(config.top.seed))


def _with_make_arguments(config: ValidatedConfig, seed: int, num_envs: int | None, sim_device: str,
                         rl_device: str) -> ValidatedConfig:
    """A given config with make()'s own seed, devices and (if given) num_envs, checked as the schema checks them."""
    from dataclasses import replace

    top = TopLevelConfig(**{**{f: getattr(config.top, f) for f in config.top.__dataclass_fields__},
                            "seed": seed, "sim_device": sim_device, "rl_device": rl_device})
    task = config.task
    if num_envs is not None:
        if num_envs <= 0:
            raise ConfigError(f"num_envs={num_envs} is not allowed: it must be > 0")
        task = replace(task, env=replace(task.env, numEnvs=num_envs))
    return replace(config, top=top, task=task)
