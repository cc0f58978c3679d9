"""What a training run achieved and how it ends on the console, the same for every library's runner (rl_games'
in `isaacgym_envs.launch`, rsl_rl's and skrl's in `isaacgym_envs.rl.libraries`): seeding, the TrainResult with
metrics.csv, and the end-of-run lines."""

from __future__ import annotations

import csv
import io
import math
import os
import random
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from isaacgym_envs.run_dirs import write_text_atomic


def seed_everything(seed: int, torch_deterministic: bool) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    if torch_deterministic:
        os.environ["CUBLAS_WORKSPACE_CONFIG"] = ":4096:8"
    # Set both ways: an earlier job of a multirun in this process must not leave its choice behind.
    torch.backends.cudnn.benchmark = not torch_deterministic
    torch.backends.cudnn.deterministic = torch_deterministic
    torch.use_deterministic_algorithms(torch_deterministic)


@dataclass
class TrainResult:
    """What a training job achieved; `history` has one row per epoch (also written to <run_dir>/metrics.csv)."""

    run_dir: str
    final_reward: float
    best_reward: float
    env_steps_per_s: float  # frames / training time, as rl_games' 'fps total'
    wall_time_s: float
    history: list[dict] = field(default_factory=list)


def summarize_training(run_dir: str, history: list[dict], wall_time_s: float) -> TrainResult:
    rewards = [row["episode/reward_mean"] for row in history if "episode/reward_mean" in row]
    last = history[-1] if history else {}
    fps = last.get("frame", 0) / last["time"] if last.get("time") else math.nan
    if history:
        keys = sorted({key for row in history for key in row}, key=lambda k: (k not in ("epoch", "frame", "time"), k))
        text = io.StringIO()
        writer = csv.DictWriter(text, fieldnames=keys)
        writer.writeheader()
        writer.writerows(history)
        write_text_atomic(os.path.join(run_dir, "metrics.csv"), text.getvalue())
    return TrainResult(run_dir=run_dir, final_reward=rewards[-1] if rewards else math.nan,
                       best_reward=max(rewards) if rewards else math.nan, env_steps_per_s=fps,
                       wall_time_s=wall_time_s, history=history)


def print_training_summary(result: TrainResult, observer: Any, interrupted: bool = False) -> None:
    """The end-of-run lines: epochs, env steps and time; the rewards (or, if no episode finished, the running
    returns, labelled so); the checkpoints written and the runs/<experiment> link."""
    last = result.history[-1] if result.history else {}
    done = (f"training {'stopped' if interrupted else 'finished'}: {last.get('epoch', 0)} epochs, "
            f"{observer.frames:,} env steps in {result.wall_time_s:.0f} s")
    if math.isfinite(result.final_reward):
        done += f"; mean episode reward {result.final_reward:.2f} "
        # "best" names the best checkpoint's reward only where one was saved (rl_games: after save_best_after epochs)
        done += (f"(best {result.best_reward:.2f})" if "best" in observer.checkpoints else
                 f"(highest epoch mean {result.best_reward:.2f}; no best checkpoint saved yet)")
    elif "episode/running_reward_mean" in last:
        done += (f"; no episode finished yet, so no episode reward: mean running reward "
                 f"{last['episode/running_reward_mean']:.2f} over {last['episode/running_length_mean']:.0f} steps "
                 f"(unfinished episodes)")
    print(done)
    saved = [f"{observer.checkpoints[kind]} ({kind})" for kind in ("best", "last", "interrupted")
             if kind in observer.checkpoints]
    if saved:
        print("checkpoints: " + ", ".join(saved))
    if observer.latest_link:
        print(f"latest run of experiment '{observer.experiment}': {observer.latest_link} -> "
              f"{os.path.basename(os.path.abspath(result.run_dir))}")
