"""Hydra launcher plugins of isaacgym_envs (Hydra finds launchers only in the `hydra_plugins` namespace package)."""
