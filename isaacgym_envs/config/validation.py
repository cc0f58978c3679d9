"""Start-up validation: each part of the composed config merged into its schema, one line for the first problem.

Hydra composes plain YAML; `validate_config` then merges each part into its dataclass schema, so a misspelled key,
a wrong type or an out-of-range value stops the run before any work with one line naming the value and what is
allowed (Hydra's own messages for schema errors span several lines and end in a stack-trace hint).
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any, Dict, List

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigKeyError, OmegaConfBaseException, ValidationError

from isaacgym_envs import ige_compat, registry  # registers IsaacGymEnvs' resolvers (eq, contains, if, resolve_default)
from isaacgym_envs.config.pbt import PbtConfig
from isaacgym_envs.config.randomization import default_physics
from isaacgym_envs.config.task import TaskConfig
from isaacgym_envs.config.top_level import TopLevelConfig
from isaacgym_envs.utils.errors import ConfigError


def _strip_dotted(key: str) -> str:
    return key.lstrip(".")


def _schema_error(error: Exception, prefix: str, source: str) -> ConfigError:
    """Turn an OmegaConf merge error into one line naming the key and what is allowed."""
    key = _strip_dotted(f"{prefix}.{error.full_key}" if getattr(error, "full_key", None) else prefix)
    if isinstance(error, ConfigKeyError):
        allowed = _allowed_keys(error)
        hint = difflib.get_close_matches(str(error.key), allowed, n=1)
        suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
        return ConfigError(
            f"Unknown config key '{key}' ({source}).{suggestion} Allowed here: {', '.join(sorted(allowed))}"
        )
    message = str(error).splitlines()[0]
    return ConfigError(f"Bad value for '{key}' ({source}): {message}")


def _allowed_keys(error: ConfigKeyError) -> list[str]:
    obj_type = getattr(error, "object_type", None)
    if obj_type is not None and is_dataclass(obj_type):
        return [f.name for f in fields(obj_type)]
    return []


def merge_into_schema(schema: type, values: DictConfig | dict, prefix: str, source: str) -> Any:
    """Merge `values` into dataclass `schema` and instantiate it (running its range checks)."""
    try:
        merged = OmegaConf.merge(OmegaConf.structured(schema), values)
        return OmegaConf.to_object(merged)
    except (ConfigKeyError, ValidationError) as error:
        raise _schema_error(error, prefix, source) from None
    except ConfigError as error:  # a range check of the schema: say which file the task's values came from
        if prefix != "task" or source in str(error):
            raise
        raise ConfigError(f"{error} ({source})") from None
    except (ValueError, TypeError, AssertionError) as error:  # a schema's own check that raised a plain exception
        where = f"{prefix} ({source})" if source else prefix
        raise ConfigError(f"{where}: {error or type(error).__name__}") from None


def check_train_config(train: dict, task_name: str, source: str | None = None) -> None:
    """Reject misspelled keys and mistyped values in the resolved train config (the libraries ignore unknown keys
    and convert values late), with the check its `train.library` (default rl_games) registered. `source`: the file
    `train=` chose (default: the task's shipped one)."""
    registry.train_config_check(str(train.get("library", "rl_games")))(train, task_name, source)


def map_seq_len(config: dict) -> None:
    """IsaacGymEnvs' YAMLs say `seq_len`; rl_games 1.6.5 reads `seq_length` (and only warns about `seq_len`).
    A given `seq_len` becomes `seq_length` (the RNN's BPTT length; unused by the MLP policies shipped here)."""
    if "seq_len" in config:
        config["seq_length"] = config.pop("seq_len")


@dataclass
class ValidatedConfig:
    """The run's config after validation: typed top level, typed task, raw (but key-checked) train dict, the task's
    class, and the whole config resolved to plain values (what a run writes to its config.yaml)."""

    top: TopLevelConfig
    task: TaskConfig
    train: dict
    task_class: type
    resolved: dict
    files: Dict[str, str] = field(default_factory=dict)  # config group -> the file it came from (config_files.py)
    notes: List[str] = field(default_factory=list)  # IsaacGymEnvs keys that do nothing here, printed at start-up
    pbt: PbtConfig = field(default_factory=PbtConfig)  # population-based training (`pbt` group; off by default)


def _resolved(node: DictConfig, group: str, source: str) -> Any:
    """`node` resolved to plain values; a failing interpolation (an unknown resolver, a missing key) is one line
    naming the key and the file it is in."""
    try:
        return OmegaConf.to_container(node, resolve=True)
    except OmegaConfBaseException as error:
        key = getattr(error, "full_key", None) or group
        key = key if not group or key.startswith(group) else f"{group}.{key}"
        message = str(error).strip().splitlines()[0]
        raise ConfigError(f"Bad value for '{key}' ({source}): {message}") from None


def validate_config(cfg: DictConfig, files: Dict[str, str] | None = None) -> ValidatedConfig:
    """Validate the composed config; raises ConfigError with a one-line message on the first problem.

    The top level and the train keys are checked first: they need no task module, so their mistakes are reported
    before the task's (and with it torch's and the simulator's) import. `files` maps each config group to the file
    Hydra took it from (`config_files.chosen_files`), so messages name that file; without it, the shipped names.
    """
    if cfg.get("task") is None or cfg.task.get("name") is None:
        raise ConfigError("No task selected: pass task=<name>")
    files = dict(files or {})
    task_name = str(cfg.task.name)
    task_source = files.get("task", f"cfg/task/{task_name}.yaml")
    train_source = files.get("train")
    top_values = {k: v for k, v in cfg.items() if k not in ("task", "train", "pbt")}
    top_source = "command line or " + files.get("", "cfg/config.yaml")
    top = merge_into_schema(TopLevelConfig, top_values, "", top_source)
    pbt = merge_into_schema(PbtConfig, cfg.get("pbt") or {}, "pbt", files.get("pbt", "cfg/pbt or the command line"))
    train = _resolved(cfg.train, "train", train_source or f"cfg/train/{task_name}PPO.yaml")
    check_train_config(train, task_name, train_source)
    train_source = train_source or f"cfg/train/{task_name}PPO.yaml"
    for group in cfg:
        if group not in ("task", "train") and isinstance(cfg[group], DictConfig):  # pbt, ...: a group's own file
            _resolved(cfg[group], str(group), files.get(str(group), top_source))
    library = train.get("library", "rl_games")
    algo = (train.get("params") or {}).get("algo", {}).get("name") if library == "rl_games" else library
    if pbt.enabled and algo != "a2c_continuous":
        raise ConfigError(f"pbt=pbt_default trains rl_games' PPO (train=<Task>PPO), not {algo}; or pass pbt=no_pbt")
    task_values = _resolved(cfg.task, "task", task_source)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    notes = ige_compat.train_notes(train, top.checkpoint, train_source, top.test)
    if "params" in train:  # rl_games; the other libraries' configs hold their own `runner:` section
        map_seq_len(train["params"]["config"])
        map_seq_len(resolved["train"]["params"]["config"])
    class_path = task_values.pop("class", None)
    if class_path is None and task_name not in registry.TASKS:
        raise ConfigError(f"{task_source} names no task class: add class: 'pkg.module:Class' (the "
                          f"registered tasks are {', '.join(sorted(registry.TASKS))})")
    cls = registry.task_class(task_name, class_path)
    schema = cls.config_class
    env_keys = set(OmegaConf.structured(schema).env.keys())
    task_values, task_notes = ige_compat.translate_task(task_values, task_source, env_keys, set(default_physics()),
                                                        schema.isaacgymenvs)
    if top.num_envs is not None:
        task_values.setdefault("env", {})["numEnvs"] = top.num_envs
    if top.randomize is not None:
        task_values["randomize"] = top.randomize
    for key in ("physics", "physics_threads", "mujoco_engine"):
        if getattr(top, key) is not None:
            task_values.setdefault("sim", {})[key] = getattr(top, key)
    task = merge_into_schema(schema, task_values, "task", task_source)
    return ValidatedConfig(top=top, task=task, train=train, task_class=cls, resolved=resolved, files=files,
                           notes=[*task_notes, *notes], pbt=pbt)


def inert_randomization_overrides(task: Any, randomize: bool, overrides: Sequence[str]) -> list[str]:
    """One note per `task.randomization.*` override that changes nothing, with what turns it on: randomization is
    off (`randomize`), or the entry it sets is switched off (an `enabled: false` on the way to the key)."""
    notes = []
    for override in overrides:
        key = override.split("=", 1)[0].lstrip("+~")
        if not key.startswith("task.randomization."):
            continue
        if not randomize:
            notes.append(f"note: {key} has no effect while domain randomization is off: add randomize=True to "
                         f"apply it")
            continue
        node, path = task.randomization, "task.randomization"
        for part in key.split(".")[2:-1]:
            node = node.get(part) if isinstance(node, dict) else getattr(node, part, None)
            path = f"{path}.{part}"
            if node is None:
                break
            if getattr(node, "enabled", True) is False and key != f"{path}.enabled":
                notes.append(f"note: {key} has no effect while {path}.enabled=false: add {path}.enabled=true to "
                             f"apply it")
                break
    return notes
