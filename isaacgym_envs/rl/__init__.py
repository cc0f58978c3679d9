"""The RL libraries that train the tasks. Importing this package registers each library's train-config check
(`isaacgym_envs.registry`); the library itself loads only when a run uses it."""

from isaacgym_envs.registry import register_train_config_check

register_train_config_check("rl_games", "isaacgym_envs.rl.rlgames_config:check_train_config")
register_train_config_check("rsl_rl", "isaacgym_envs.rl.libraries:check_library_config")
register_train_config_check("skrl", "isaacgym_envs.rl.libraries:check_library_config")
