"""Train or play back a policy: `python train.py task=Ant num_envs=4096 headless=True`.

Compose (Hydra) -> validate -> build the task -> register it with rl_games -> train, resume or play.
"""

from __future__ import annotations

import sys

import hydra
from omegaconf import DictConfig

from isaacgym_envs.launch import run_from_config
from isaacgym_envs.utils.errors import ConfigError


@hydra.main(version_base="1.3", config_path="cfg", config_name="config")
def main(cfg: DictConfig) -> None:
    try:
        run_from_config(cfg)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
