"""Train or play back a policy: `python train.py task=Ant num_envs=4096 headless=True`.

Compose (Hydra) -> validate -> build the task -> register it with rl_games -> train, resume or play.
Sweeps: `python train.py -m task=Ant train.params.config.learning_rate=3e-4,1e-3 seed=1,2,3` (README "Sweeps").
"""

from __future__ import annotations

import sys

import hydra
from omegaconf import DictConfig

from isaacgym_envs import sweep
from isaacgym_envs.launch import run_from_config
from isaacgym_envs.tasks import task_class
from isaacgym_envs.utils.errors import ConfigError


def check_task_arguments(argv: list[str]) -> None:
    """Reject an unknown `task=` before Hydra does (its message spans many lines and lists search paths)."""
    for arg in argv:
        key, _, value = arg.partition("=")
        if key in ("task", "+task") and "(" not in value:  # plain names or a comma list, not a sweeper expression
            for name in value.split(","):
                task_class(name)


@hydra.main(version_base="1.3", config_path="cfg", config_name="config")
def main(cfg: DictConfig) -> float | None:
    if sweep.is_multirun():
        # One job of a sweep: never raises, records its outcome in its run dir; returns Optuna's objective.
        return sweep.run_job(cfg, run_from_config)
    try:
        run_from_config(cfg)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    return None


if __name__ == "__main__":
    try:
        check_task_arguments(sys.argv[1:])
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    try:
        main()
    finally:
        sweep.summarize_if_cut_short()  # a multirun that raised or was interrupted still gets its summary
    sys.exit(sweep.exit_status())  # after a multirun: 1 if any job failed (SweepSummary read the job records)
