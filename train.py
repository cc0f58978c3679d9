"""Train or play back a policy: `python train.py task=Ant num_envs=4096 headless=True`.

Compose and validate (before Hydra makes a run dir, and before torch and the simulator load) -> Hydra's job: build
the task -> register it with rl_games -> train or resume. A playback (`test=True`) runs without a Hydra job, so it
writes only what it produces (videos).
Sweeps: `python train.py -m task=Ant train.params.config.learning_rate=3e-4,1e-3 seed=1,2,3` (README "Sweeps").
A task of your own: `python train.py -cd my_project/cfg task=MyTask` (docs/writing-your-own-task.md).
"""

from __future__ import annotations

import os
import sys

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from isaacgym_envs import sweep
from isaacgym_envs.api import compose_with_run_dir
from isaacgym_envs.checkpoints import Checkpoint, TrainingFinished, epoch_limit, expected_num_obs
from isaacgym_envs.config import ValidatedConfig
from isaacgym_envs.run_dirs import remove_unused_run_dir
from isaacgym_envs.sweep_points import sweep_points
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.interrupts import exit_aborted


def preflight(argv: list[str]) -> tuple[ValidatedConfig, str] | None:
    """Validate the command line as the job will see it; a mistake raises a one-line ConfigError. Returns a single
    run's validated config and its run dir (not made yet); None for a sweep (`-m`: each of its jobs is validated
    here all the same) and where Hydra's own flags (`--help`, `--cfg`, ...) leave it to Hydra.
    """
    parsed = split_command_line(argv)
    if parsed is None:
        return None
    config_dirs, overrides, multirun = parsed
    if multirun:
        check_sweep(overrides, config_dirs)
        return None
    config, run_dir = compose_with_run_dir(overrides, config_dirs)
    check_before_build(config)
    if config.top.checkpoint and not config.top.test and not config.pbt.enabled:  # resuming a finished run?
        found = Checkpoint.resolve(config.top.checkpoint, run_dir=run_dir, experiment=config.top.experiment,
                                   test=False, quiet=True)
        if found is not None:
            found.check_unfinished(epoch_limit(config.top.max_iterations, config.train))
    return config, run_dir


def split_command_line(argv: list[str]) -> tuple[list[str], list[str], bool] | None:
    """(the -cd folders, each checked to exist; the overrides; whether -m was given), or None where another of
    Hydra's flags is given."""
    config_dirs, overrides, multirun, args = [], [], False, iter(argv)
    for arg in args:
        if arg in ("-cd", "--config-dir"):
            config_dirs.append(next(args, ""))
        elif arg.startswith("--config-dir="):
            config_dirs.append(arg.partition("=")[2])
        elif arg in ("-m", "--multirun"):
            multirun = True
        elif arg.startswith("-"):
            return None
        else:
            overrides.append(arg)
    for folder in config_dirs:  # Hydra would warn in 5 lines, then fail
        if not os.path.isdir(folder):
            raise ConfigError(f"config dir {folder!r} (-cd) " + (
                "is a file, not a directory" if os.path.exists(folder) else "not found"))
    return config_dirs, overrides, multirun


def check_sweep(overrides: list[str], config_dirs: list[str]) -> None:
    """Every job of a `-m` sweep validated as a single run is, before the first starts and before Hydra makes the
    sweep dir; the first mistake is the line that run would print. Notes are printed once for the whole sweep."""
    notes: list[str] = []
    for point in sweep_points(overrides):
        check_before_build(compose_with_run_dir(point, config_dirs, notes)[0])
    for note in dict.fromkeys(notes):
        print(note, file=sys.stderr)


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
    try:
        from isaacgym_envs.launch import run

        run(config, run_dir)
    except KeyboardInterrupt:  # while torch, the simulator and rl_games are imported
        exit_aborted(playback=True)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


@hydra.main(version_base="1.3", config_path="cfg", config_name="config")
def main(cfg: DictConfig) -> float | None:
    if sweep.is_multirun():
        from isaacgym_envs.launch import run_from_config

        # One job of a sweep: never raises, records its outcome in its run dir; returns Optuna's objective.
        return sweep.run_job(cfg, run_from_config)
    try:
        from isaacgym_envs.launch import run_from_config  # torch, the simulator, rl_games: after preflight

        run_from_config(cfg)
    except TrainingFinished as finished:  # resuming a finished run (found once torch loaded it)
        remove_unused_run_dir(run_dir_of_job())
        print(finished)
    except ConfigError as error:  # found once the job began (too many worlds for the model, ...): no run dir left
        remove_unused_run_dir(run_dir_of_job())  # where it holds only Hydra's files and config.yaml
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:  # during the imports above: a job would have said it (exit_aborted)
        remove_unused_run_dir(run_dir_of_job())
        exit_aborted()
    except SystemExit:  # a Ctrl-C during start-up (exit_aborted): Hydra's files and config.yaml do not stay
        remove_unused_run_dir(run_dir_of_job())
        raise
    return None


def run_dir_of_job() -> str:
    """This job's run dir (Hydra's), as `launch.run_dir_of_job` gives it, without importing launch (torch)."""
    return HydraConfig.get().runtime.output_dir


if __name__ == "__main__":
    try:
        checked = preflight(sys.argv[1:])
    except TrainingFinished as finished:  # nothing to do: no run dir, the runs/<experiment> link left as it was
        print(finished)
        sys.exit(0)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        exit_aborted()
    if checked is not None and checked[0].top.test:
        sys.exit(play_back(*checked))
    sys.argv[1:] = sweep.name_jobs_by_what_varies(sys.argv[1:])  # a sweep's job dirs: named by what varies
    try:
        main()
    finally:
        sweep.summarize_if_cut_short()  # a multirun that raised or was interrupted still gets its summary
    sys.exit(sweep.exit_status())  # after a multirun: 1 if any job failed (SweepSummary read the job records)
