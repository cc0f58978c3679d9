"""Train or play back a policy: `python train.py task=Ant num_envs=4096 headless=True`.

Compose and validate (before Hydra makes a run dir, and before torch and the simulator load) -> Hydra's job: build
the task -> register it with rl_games -> train or resume. A playback (`test=True`) runs without a Hydra job, so it
writes only what it produces (videos).
Sweeps: `python train.py -m task=Ant train.params.config.learning_rate=3e-4,1e-3 seed=1,2,3` (README "Sweeps").
A task of your own: `python train.py -cd my_project/cfg task=MyTask` (docs/writing-your-own-task.md).
"""

from __future__ import annotations

import sys

import hydra
from omegaconf import DictConfig

from isaacgym_envs import sweep
from isaacgym_envs.api import compose_with_run_dir
from isaacgym_envs.checkpoints import expected_num_obs
from isaacgym_envs.config import ValidatedConfig
from isaacgym_envs.run_dirs import remove_unused_run_dir
from isaacgym_envs.utils.errors import ConfigError


def preflight(argv: list[str]) -> tuple[ValidatedConfig, str] | None:
    """Validate a single run's command line as the job will see it; a mistake raises a one-line ConfigError.
    Returns the validated config and its run dir (not made yet).

    Hydra's own flags (`--help`, `--cfg`, ...) and sweeps are left to Hydra (None): a sweep's jobs record their
    errors.
    """
    config_dirs, overrides, args = [], [], iter(argv)
    for arg in args:
        if arg in ("-cd", "--config-dir"):
            config_dirs.append(next(args, ""))
        elif arg.startswith("--config-dir="):
            config_dirs.append(arg.partition("=")[2])
        elif arg.startswith("-"):
            return None
        else:
            overrides.append(arg)
    config, run_dir = compose_with_run_dir(overrides, config_dirs)
    check_before_build(config)
    return config, run_dir


def check_before_build(config: ValidatedConfig) -> None:
    """Before the simulator loads: a checkpoint made for another observation/action size, and more worlds than the
    GPU's free memory holds (the CPU's RAM was checked before the task module loaded), one line each."""
    from isaacgym_envs.memory import check_gpu_worlds_fit  # torch: loaded by now, with the task module
    from isaacgym_envs.rl.checkpoints import preflight_checkpoint

    top = config.top
    if not top.multi_gpu:
        device = top.sim_device if top.sim_device != "auto" else "cuda:0"
        check_gpu_worlds_fit(config.task.name, config.task.env.numEnvs, device)
    if top.checkpoint not in ("", "auto"):
        preflight_checkpoint(top.checkpoint, config.task.name, expected_num_obs(config.task_class, config.task),
                             config.task.env.numActions)


def play_back(config: ValidatedConfig, run_dir: str) -> int:
    """`test=True` outside a Hydra job: no run dir with Hydra's logs, only what the playback produces."""
    from isaacgym_envs.launch import run

    try:
        run(config, run_dir)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


@hydra.main(version_base="1.3", config_path="cfg", config_name="config")
def main(cfg: DictConfig) -> float | None:
    from isaacgym_envs.launch import run_dir_of_job, run_from_config  # torch, the simulator, rl_games: after preflight

    if sweep.is_multirun():
        # One job of a sweep: never raises, records its outcome in its run dir; returns Optuna's objective.
        return sweep.run_job(cfg, run_from_config)
    try:
        run_from_config(cfg)
    except ConfigError as error:  # found once the job began (too many worlds for the model, ...): no run dir left
        remove_unused_run_dir(run_dir_of_job())  # where it holds only Hydra's files and config.yaml
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    return None


if __name__ == "__main__":
    try:
        checked = preflight(sys.argv[1:])
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    if checked is not None and checked[0].top.test:
        sys.exit(play_back(*checked))
    sys.argv[1:] = sweep.name_jobs_by_what_varies(sys.argv[1:])  # a sweep's job dirs: named by what varies
    try:
        main()
    finally:
        sweep.summarize_if_cut_short()  # a multirun that raised or was interrupted still gets its summary
    sys.exit(sweep.exit_status())  # after a multirun: 1 if any job failed (SweepSummary read the job records)
