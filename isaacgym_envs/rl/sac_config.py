"""What rl_games' SAC reads from `train.params.config`, checked when the config is validated: its keys, the
required ones, their types and ranges. Apart from `rl/sac.py` (which imports rl_games and torch), so that a SAC
config mistake is one line before they load."""

from __future__ import annotations

import difflib

from isaacgym_envs.config import NUMBER, check_value_types
from isaacgym_envs.utils.errors import ConfigError

# Keys rl_games 1.6.5's SAC agent, its player and its runner read from `train.params.config` (from their source).
SAC_CONFIG_KEYS = frozenset(
    """actor_betas actor_lr alpha_lr alphas_betas batch_size critic_betas critic_grad_clip critic_lr critic_tau
    device device_name env_config env_name full_experiment_name gamma games_to_track init_alpha learnable_temperature
    max_epochs max_frames mixed_precision multi_gpu name normalize_input num_actors num_steps_per_episode
    num_updates_per_step num_warmup_frames num_warmup_steps player policy_frequency print_stats replay_buffer_size
    reward_shaper save_best_after save_frequency score_to_win target_entropy_coef torch_compile train_dir
    value_bootstrap""".split()
)
SAC_REQUIRED_KEYS = ("actor_lr", "critic_lr", "alpha_lr", "batch_size", "init_alpha", "learnable_temperature",
                     "replay_buffer_size", "reward_shaper")
SAC_CONFIG_TYPES = {  # what rl_games' SAC agent does with each value (its sac_agent.py)
    **dict.fromkeys("""actor_lr alpha_lr critic_grad_clip critic_lr critic_tau gamma init_alpha score_to_win
        target_entropy_coef""".split(), NUMBER),
    **dict.fromkeys("""batch_size games_to_track max_epochs max_frames num_actors num_steps_per_episode
        num_updates_per_step num_warmup_frames num_warmup_steps policy_frequency replay_buffer_size save_best_after
        save_frequency""".split(), int),
    **dict.fromkeys("""learnable_temperature mixed_precision multi_gpu normalize_input print_stats torch_compile
        value_bootstrap""".split(), bool),
    **dict.fromkeys("actor_betas alphas_betas critic_betas".split(), list),
    **dict.fromkeys("reward_shaper env_config player".split(), dict),
    **dict.fromkeys("name env_name device device_name train_dir full_experiment_name".split(), str),
}
SAC_POSITIVE_KEYS = ("actor_lr", "critic_lr", "alpha_lr", "batch_size", "init_alpha", "replay_buffer_size",
                     "num_steps_per_episode", "num_updates_per_step", "policy_frequency")


def check_sac_config(config: dict, source: str) -> None:
    """One-line errors for missing, misspelled or non-positive SAC keys (rl_games ignores unknown ones)."""
    for key in config:
        if key not in SAC_CONFIG_KEYS:
            hint = difflib.get_close_matches(str(key), SAC_CONFIG_KEYS, n=1)
            suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
            raise ConfigError(f"Unknown config key 'train.params.config.{key}' ({source}).{suggestion}")
    for key in SAC_REQUIRED_KEYS:
        if key not in config:
            raise ConfigError(f"train.params.config.{key} is missing ({source}); rl_games' SAC needs it")
    check_value_types(config, SAC_CONFIG_TYPES, "train.params.config", source)
    for key in SAC_POSITIVE_KEYS:
        value = config.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0):
            raise ConfigError(f"train.params.config.{key}={value} is not allowed: it must be a number > 0")
