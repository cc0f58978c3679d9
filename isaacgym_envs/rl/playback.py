"""Bounded, deterministic playback of a trained policy: `train.py test=True checkpoint=...`."""

from __future__ import annotations

from dataclasses import dataclass, field

import torch
from rl_games.torch_runner import Runner

from isaacgym_envs.rl.rlgames import RlGamesVecEnv


@dataclass
class PlaybackResult:
    episodes: int  # episodes that finished during playback
    mean_reward: float  # mean return of finished episodes (of all envs' partial returns if none finished)
    mean_length: float
    # The task's own measures over the playback (`tracking/*`, `successes/*` of `pop_log_scalars`), e.g. Humanoid's
    # `tracking/vx_abs_error`: episode reward alone does not say whether the policy does the task.
    task_scalars: dict[str, float] = field(default_factory=dict)


def play(runner: Runner, env: RlGamesVecEnv, checkpoint: str, steps: int) -> PlaybackResult:
    """Run the deterministic policy for `steps` control steps in every env and report episode statistics."""
    runner.params["config"]["env_info"] = env.get_env_info()
    runner.params["config"]["vec_env"] = env
    player = runner.create_player()
    player.restore(checkpoint)
    player.has_batch_dimension = True
    task = env.task
    returns = torch.zeros(task.num_envs, device=task.rl_device)
    lengths = torch.zeros(task.num_envs, device=task.rl_device)
    done_return_sum = torch.zeros((), device=task.rl_device)
    done_length_sum = torch.zeros((), device=task.rl_device)
    done_count = torch.zeros((), device=task.rl_device)
    obs = env.reset()
    task.pop_log_scalars()  # start the task's measures at the first playback step
    with torch.no_grad():
        for _ in range(steps):
            actions = player.get_action(obs["obs"], is_deterministic=True)
            obs, rewards, dones, _ = env.step(actions)
            returns += rewards
            lengths += 1
            done = dones.float()
            done_return_sum += (returns * done).sum()
            done_length_sum += (lengths * done).sum()
            done_count += done.sum()
            returns *= 1.0 - done
            lengths *= 1.0 - done
    scalars = {k: v for k, v in task.pop_log_scalars().items() if k.startswith(("tracking/", "successes/"))}
    count = int(done_count.item())
    if count == 0:
        return PlaybackResult(0, float(returns.mean()), float(lengths.mean()), scalars)
    return PlaybackResult(count, float(done_return_sum / count), float(done_length_sum / count), scalars)
