"""Config schemas and start-up validation.

Hydra composes plain YAML; `validate_config` then merges each part into its dataclass schema, so a misspelled key,
a wrong type or an out-of-range value stops the run before any work with one line naming the value and what is
allowed (Hydra's own messages for schema errors span several lines and end in a stack-trace hint).
Each task's schema lives beside the task, in `isaacgym_envs/tasks/<task>.py`.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any, Dict, List, Optional

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigKeyError, ValidationError

from isaacgym_envs.utils.errors import ConfigError


def _positive(owner: str, **values: float) -> None:
    for name, value in values.items():
        if value is None or value <= 0:
            key = f"{owner}.{name}" if owner else name
            raise ConfigError(f"{key}={value} is not allowed: it must be > 0")


@dataclass
class SimConfig:
    dt: float = 1.0 / 60.0  # seconds simulated per `sim.step()`; the MuJoCo timestep is dt / substeps
    substeps: int = 2  # physics steps per `sim.step()`, replayed as one graph
    use_graph: bool = True  # capture the substeps in a Warp graph (CUDA and CPU)
    capture_step: bool = True  # on CUDA, capture the torch work around the physics graph in CUDA graphs
    whole_step_graph: bool = False  # experimental: try one CUDA graph for the whole step (not yet checked on a GPU)
    deterministic: bool = False  # MuJoCo Warp's bit-reproducible GPU mode (m.opt.deterministic): sorted contacts,
    #                              canonical constraint rows, ordered atomics; costs speed (README "Reproducibility")
    compile_step: bool = False  # torch.compile the torch work before/after the physics (fused kernels; compiles once)
    nconmax: Optional[int] = None  # contacts per world; None: derived from a rollout of the model
    njmax: Optional[int] = None  # constraint rows per world (strict); None: derived from a rollout
    max_unstable_fraction: float = 0.01  # stop when more world-steps than this blow up (NaN) or overflow per epoch

    def __post_init__(self) -> None:
        _positive("task.sim", dt=self.dt, substeps=self.substeps)
        for name in ("nconmax", "njmax"):
            value = getattr(self, name)
            if value is not None and value <= 0:
                raise ConfigError(f"task.sim.{name}={value} is not allowed: it must be > 0 or null (derived)")


@dataclass
class EnvConfig:
    numEnvs: int = 4096  # parallel worlds; the top-level `num_envs` overrides it
    numActions: int = 1  # must equal the model's actuator count
    episodeLength: int = 1000  # control steps before a time-out
    controlFrequencyInv: int = 1  # `sim.step()` calls per control step
    clipObservations: float = 5.0
    clipActions: float = 1.0

    def __post_init__(self) -> None:
        _positive("task.env", numEnvs=self.numEnvs, numActions=self.numActions, episodeLength=self.episodeLength,
                  controlFrequencyInv=self.controlFrequencyInv, clipObservations=self.clipObservations,
                  clipActions=self.clipActions)


# -- domain randomization (isaacgym_envs/randomization.py applies it; README "Domain randomization" documents it)
DISTRIBUTIONS = ("uniform", "loguniform", "gaussian")
OPERATIONS = ("scaling", "additive")


@dataclass
class RandomParamConfig:
    """One randomized quantity: its range, how it is drawn, how it combines with the nominal value, and when."""

    enabled: bool = True  # false: not randomized and not batched (entries merge into the defaults, so switch off)
    range: List[float] = field(default_factory=lambda: [1.0, 1.0])  # [low, high] of the factor or the offset
    # uniform: U(low, high); loguniform: exp U(log low, log high) (low > 0); gaussian: mean (low + high) / 2,
    # std (high - low) / 4, clipped to [low, high]
    distribution: str = "uniform"
    operation: str = "scaling"  # scaling: nominal x sample; additive: nominal + sample
    resample_interval: int = 0  # 0: draw on that world's reset; N > 0: redraw every world every N control steps
    schedule_steps: int = 0  # > 0: widen linearly from the nominal value (zero width) to `range` over N steps


@dataclass
class PushConfig:
    """Random horizontal pushes through `xfrc_applied` (a world-frame force at the body's centre of mass)."""

    enabled: bool = True
    body: str = ""  # the pushed body; empty: the first body below the world (the torso / root)
    force_range: List[float] = field(default_factory=lambda: [0.0, 50.0])  # N, magnitude ~ U(low, high)
    interval: int = 200  # control steps between the end of one push and the next (per world, from its reset)
    duration: int = 5  # control steps each push lasts


@dataclass
class ObservationNoiseConfig:
    """Additive gaussian noise on the returned observations (never on the simulator state or the critic's states)."""

    std: float = 0.0  # on every observation column
    terms: Dict[str, float] = field(default_factory=dict)  # named term -> std, added to `std` (task's obs slices)
    ranges: List[Any] = field(default_factory=list)  # [[start, stop, std], ...] column ranges, added too


def _default_physics() -> dict[str, RandomParamConfig]:
    """The issue's defaults: friction x U(0.5, 1.5), mass x U(0.8, 1.2), and moderate ranges for the rest."""
    return {
        "friction": RandomParamConfig(range=[0.5, 1.5]),
        "mass": RandomParamConfig(range=[0.8, 1.2]),
        "com": RandomParamConfig(range=[-0.01, 0.01], operation="additive"),
        "damping": RandomParamConfig(range=[0.8, 1.2], distribution="loguniform"),
        "armature": RandomParamConfig(range=[0.8, 1.2]),
        "actuator_gain": RandomParamConfig(range=[0.9, 1.1], distribution="gaussian"),
        "gravity": RandomParamConfig(range=[-0.3, 0.3], operation="additive", resample_interval=500),
    }


@dataclass
class RandomizationConfig:
    """Active only when the task's `randomize` is true. Only the physics fields named here are batched per world."""

    # Name -> parameter. Named parameters: friction (geom sliding friction), mass (body mass, inertia scaled with
    # it), com (body centre-of-mass offset, m), damping / armature (hinge and slide dofs), actuator_gain (gain and
    # the matching position-servo bias), gravity (m/s^2, per axis, per world). Any other batchable MuJoCo Warp
    # Model field (spec starting with '*') may be named directly, randomized element-wise. YAML entries merge into
    # these defaults: switch one off with `task.randomization.physics.<name>.enabled=false`.
    physics: Dict[str, RandomParamConfig] = field(default_factory=_default_physics)
    push: PushConfig = field(default_factory=PushConfig)
    observation_noise: ObservationNoiseConfig = field(default_factory=ObservationNoiseConfig)
    action_noise_std: float = 0.01  # additive gaussian on the applied actions (after latency), then re-clipped
    action_latency: int = 1  # control steps between the policy's action and its application (0: none)

    def __post_init__(self) -> None:
        key = "task.randomization"
        for name, param in self.physics.items():
            where = f"{key}.physics.{name}"
            if len(param.range) != 2:
                raise ConfigError(f"{where}.range={param.range} is not allowed: it must be [low, high]")
            low, high = param.range
            if low > high:
                raise ConfigError(f"{where}.range={param.range} is not allowed: low must be <= high")
            if param.distribution not in DISTRIBUTIONS:
                raise ConfigError(f"{where}.distribution={param.distribution!r} is not allowed; allowed: "
                                  f"{', '.join(DISTRIBUTIONS)}")
            if param.operation not in OPERATIONS:
                raise ConfigError(f"{where}.operation={param.operation!r} is not allowed; allowed: "
                                  f"{', '.join(OPERATIONS)}")
            if name in ("friction", "mass") and param.operation == "scaling" and low <= 0:
                raise ConfigError(f"{where}.range={param.range} is not allowed: a scaling range for {name} must "
                                  f"have low > 0 ({name} must stay positive)")
            if param.distribution == "loguniform" and low <= 0:
                raise ConfigError(f"{where}.range={param.range} is not allowed with distribution loguniform: "
                                  f"low must be > 0")
            if param.resample_interval < 0 or param.schedule_steps < 0:
                raise ConfigError(f"{where}: resample_interval={param.resample_interval} and schedule_steps="
                                  f"{param.schedule_steps} must be >= 0")
        push = self.push
        if len(push.force_range) != 2 or not 0 <= push.force_range[0] <= push.force_range[1]:
            raise ConfigError(f"{key}.push.force_range={push.force_range} is not allowed: it must be [low, high] "
                              f"with 0 <= low <= high (N)")
        _positive(f"{key}.push", interval=push.interval, duration=push.duration)
        noise = self.observation_noise
        if noise.std < 0 or any(std < 0 for std in noise.terms.values()):
            raise ConfigError(f"{key}.observation_noise: std values must be >= 0, got std={noise.std}, "
                              f"terms={dict(noise.terms)}")
        for entry in noise.ranges:
            numbers = isinstance(entry, (list, tuple)) and all(isinstance(v, (int, float)) for v in entry)
            if not numbers or len(entry) != 3 or entry[0] < 0 or entry[1] <= entry[0] or entry[2] < 0:
                raise ConfigError(f"{key}.observation_noise.ranges entry {entry} is not allowed: it must be "
                                  f"[start, stop, std] with 0 <= start < stop and std >= 0")
        if self.action_noise_std < 0 or self.action_latency < 0:
            raise ConfigError(f"{key}: action_noise_std={self.action_noise_std} and action_latency="
                              f"{self.action_latency} must be >= 0")


@dataclass
class TaskConfig:
    name: str = ""
    env: EnvConfig = field(default_factory=EnvConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    randomize: bool = False  # domain randomization on/off; what it varies is `randomization`
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)


@dataclass
class TopLevelConfig:
    """The IsaacGymEnvs top-level names users already type."""

    task_name: str = ""
    experiment: str = ""  # run name; empty: the task name
    num_envs: Optional[int] = None  # overrides task.env.numEnvs
    seed: int = 42
    torch_deterministic: bool = False
    max_iterations: Optional[int] = None  # overrides train.params.config.max_epochs
    sim_device: str = "auto"  # auto: cuda:0 when CUDA is available, else cpu
    rl_device: str = "auto"
    headless: bool = False
    test: bool = False  # play `checkpoint` back instead of training
    checkpoint: str = ""  # with test: the policy to play; without: resume training from it
    test_steps: int = 1000  # control steps of a `test=True` playback
    wandb_activate: bool = False
    wandb_project: str = "isaacgym_envs"
    wandb_entity: str = ""
    wandb_group: str = ""
    wandb_name: str = ""
    capture_video: bool = False
    capture_video_freq: int = 1464
    capture_video_len: int = 100
    multi_gpu: bool = False
    randomize: Optional[bool] = None  # alias of task.randomize (null: keep the task YAML's value)
    verbose: bool = False  # also print rl_games' own output (fps lines, checkpoint saves, start-up details)
    task: Any = None
    train: Any = None

    def __post_init__(self) -> None:
        if self.num_envs is not None:
            _positive("", num_envs=self.num_envs)
        if self.max_iterations is not None:
            _positive("", max_iterations=self.max_iterations)
        _positive("", test_steps=self.test_steps, capture_video_freq=self.capture_video_freq,
                  capture_video_len=self.capture_video_len)


# Keys rl_games 1.6.5 reads from `train.params.config` (from its source), plus ours: `num_minibatches`,
# `sync_free_rollout`.
RL_GAMES_CONFIG_KEYS = frozenset(
    """adv_rms_momentum balance_env_rewards bound_loss_type bounds_loss_coef bptt_length central_value_config
    clip_actions clip_value critic_coef device device_name e_clip entropy_coef env_config env_name
    epochs_between_resets freeze_critic full_experiment_name games_to_track gamma grad_norm horizon_length
    kl_threshold learning_rate lr_schedule max_epochs max_frames mini_epochs minibatch_size minibatch_size_per_env
    mixed_precision multi_gpu name normalize_advantage normalize_input normalize_rms_advantage normalize_value
    num_actors player ppo print_stats reward_shaper save_best_after save_frequency schedule_entropy schedule_type
    score_to_win seq_length tau torch_compile train_dir truncate_grads use_diagnostics use_smooth_clamp
    value_bootstrap weight_decay zero_rnn_on_done num_minibatches sync_free_rollout""".split()
)
RL_GAMES_PARAMS_KEYS = frozenset("seed algo model network config torch_threads".split())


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


def check_train_config(train: DictConfig, task_name: str) -> None:
    """Reject misspelled keys in `train.params` and `train.params.config` (rl_games ignores unknown ones)."""
    source = f"cfg/train/{task_name}PPO.yaml"
    params = train.get("params")
    if params is None or params.get("config") is None:
        raise ConfigError(f"The train config ({source}) needs a 'params.config' section")
    for keys, allowed, prefix in (
        (params.keys(), RL_GAMES_PARAMS_KEYS, "train.params"),
        (params.config.keys(), RL_GAMES_CONFIG_KEYS, "train.params.config"),
    ):
        for key in keys:
            if key not in allowed:
                hint = difflib.get_close_matches(str(key), allowed, n=1)
                suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
                raise ConfigError(f"Unknown config key '{prefix}.{key}' ({source}).{suggestion}")


@dataclass
class ValidatedConfig:
    """The run's config after validation: typed top level, typed task, raw (but key-checked) train dict."""

    top: TopLevelConfig
    task: TaskConfig
    train: dict


def validate_config(cfg: DictConfig) -> ValidatedConfig:
    """Validate the composed config; raises ConfigError with a one-line message on the first problem."""
    from isaacgym_envs.tasks import task_class  # local: the registry imports every task's schema lazily

    if cfg.get("task") is None or cfg.task.get("name") is None:
        raise ConfigError("No task selected: pass task=<name>")
    task_name = str(cfg.task.name)
    cls = task_class(task_name)
    top_values = {k: v for k, v in cfg.items() if k not in ("task", "train")}
    top = merge_into_schema(TopLevelConfig, top_values, "", "command line or cfg/config.yaml")
    task_values = OmegaConf.to_container(cfg.task, resolve=True)
    if top.num_envs is not None:
        task_values.setdefault("env", {})["numEnvs"] = top.num_envs
    if top.randomize is not None:
        task_values["randomize"] = top.randomize
    task = merge_into_schema(cls.config_class, task_values, "task", f"cfg/task/{task_name}.yaml")
    check_train_config(cfg.train, task_name)
    train = OmegaConf.to_container(cfg.train, resolve=True)
    return ValidatedConfig(top=top, task=task, train=train)
