"""What rl_games 1.6.5 reads from a train config (`train.library: rl_games`, the default): the keys of
`train.params` and `train.params.config`, their types and ranges, checked when the config is validated
(`isaacgym_envs.rl` registers `check_train_config`). rl_games ignores unknown keys and converts values late, so a
typo would otherwise train with the default and `learning_rate=fast` fail as a traceback after the simulator loaded.
Importing this module imports neither rl_games nor torch."""

from __future__ import annotations

import difflib
from typing import Any

from isaacgym_envs import ige_compat
from isaacgym_envs.config import NUMBER, check_value_types
from isaacgym_envs.rl.sac_config import check_sac_config
from isaacgym_envs.utils.errors import ConfigError

# Keys rl_games 1.6.5 reads from `train.params.config` (from its source), plus ours: `num_minibatches`,
# `sync_free_rollout`, `fused_adam`, and IsaacGymEnvs' `seq_len` (renamed to `seq_length`: map_seq_len).
RL_GAMES_CONFIG_KEYS = frozenset(
    """adv_rms_momentum balance_env_rewards bound_loss_type bounds_loss_coef bptt_length central_value_config
    clip_actions clip_value critic_coef device device_name e_clip entropy_coef env_config env_name
    epochs_between_resets freeze_critic full_experiment_name games_to_track gamma grad_norm horizon_length
    kl_threshold learning_rate lr_schedule max_epochs max_frames mini_epochs minibatch_size minibatch_size_per_env
    mixed_precision multi_gpu name normalize_advantage normalize_input normalize_rms_advantage normalize_value
    num_actors player ppo print_stats reward_shaper save_best_after save_frequency schedule_entropy schedule_type
    score_to_win seq_length tau torch_compile train_dir truncate_grads use_diagnostics use_smooth_clamp
    value_bootstrap weight_decay zero_rnn_on_done num_minibatches sync_free_rollout fused_adam seq_len""".split()
)
RL_GAMES_PARAMS_KEYS = frozenset("seed algo model network config torch_threads".split())

RL_GAMES_CONFIG_TYPES: dict[str, Any] = {
    **dict.fromkeys("""adv_rms_momentum bounds_loss_coef critic_coef e_clip entropy_coef gamma grad_norm kl_threshold
        learning_rate score_to_win tau weight_decay""".split(), NUMBER),
    **dict.fromkeys("""bptt_length epochs_between_resets games_to_track horizon_length max_epochs max_frames mini_epochs
        minibatch_size_per_env num_actors num_minibatches save_best_after save_frequency seq_length seq_len""".split(),
                    int),
    **dict.fromkeys("""clip_actions clip_value freeze_critic mixed_precision multi_gpu normalize_advantage
        normalize_input normalize_rms_advantage normalize_value ppo print_stats schedule_entropy sync_free_rollout
        fused_adam torch_compile truncate_grads use_diagnostics use_smooth_clamp value_bootstrap
        zero_rnn_on_done""".split(), bool),
    **dict.fromkeys("name env_name device device_name train_dir full_experiment_name".split(), str),
    **dict.fromkeys("reward_shaper env_config player central_value_config".split(), dict),
    "minibatch_size": (int, "auto"),  # ours: auto = num_envs * horizon_length / num_minibatches
    "lr_schedule": (None, "adaptive", "linear", "constant", "None"),  # rl_games: other than the first two: constant
    "schedule_type": ("legacy", "standard"),
    "bound_loss_type": ("bound", "regularisation"),
}
# Keys whose value must be > 0 (rl_games divides by them, or a zero never trains); and ranges.
RL_GAMES_POSITIVE_KEYS = ("learning_rate", "horizon_length", "mini_epochs", "num_minibatches", "minibatch_size",
                          "e_clip", "max_epochs", "games_to_track")
RL_GAMES_UNIT_INTERVAL_KEYS = ("gamma", "tau")  # in [0, 1]


def check_train_config(train: dict, task_name: str, source: str | None = None) -> None:
    """One line for a misspelled key in `train.params` or `train.params.config`, or a value of the wrong type or
    range; `train.params.algo.name: sac` configs against rl_games' SAC keys. `train`: the resolved train config;
    `source`: the file `train=` chose (default: the task's shipped one).
    """
    params = train.get("params")
    sac = params is not None and (params.get("algo") or {}).get("name") == "sac"
    source = source or f"cfg/train/{task_name}{'SAC' if sac else 'PPO'}.yaml"
    if params is None or params.get("config") is None:
        raise ConfigError(f"The train config ({source}) needs a 'params.config' section")
    if sac:
        check_sac_config(params["config"], source)
    for keys, allowed, prefix in (
        (params.keys(), RL_GAMES_PARAMS_KEYS | ige_compat.TRAIN_PARAMS_KEYS, "train.params"),
        (() if sac else params["config"].keys(), RL_GAMES_CONFIG_KEYS, "train.params.config"),
    ):
        for key in keys:
            if key not in allowed:
                hint = difflib.get_close_matches(str(key), allowed, n=1)
                suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
                raise ConfigError(f"Unknown config key '{prefix}.{key}' ({source}).{suggestion}")
    if not sac:
        check_rl_games_values(params["config"], source)


def check_rl_games_values(config: dict, source: str) -> None:
    """Types and ranges of the `train.params.config` values rl_games' PPO reads (its a2c_common.py, 1.6.5)."""
    prefix = "train.params.config"
    check_value_types(config, RL_GAMES_CONFIG_TYPES, prefix, source)
    for key in RL_GAMES_POSITIVE_KEYS:
        value = config.get(key)
        if isinstance(value, (int, float)) and value <= 0 and not (key == "max_epochs" and value == -1):
            raise ConfigError(f"{prefix}.{key}={value} is not allowed: it must be > 0 ({source})")
    for key in RL_GAMES_UNIT_INTERVAL_KEYS:
        value = config.get(key)
        if isinstance(value, (int, float)) and not 0 <= value <= 1:
            raise ConfigError(f"{prefix}.{key}={value} is not allowed: it must be in [0, 1] ({source})")
