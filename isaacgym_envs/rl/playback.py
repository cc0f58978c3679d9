"""Bounded, deterministic playback of a trained policy: `train.py test=True checkpoint=...`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import torch
from rl_games.torch_runner import Runner

from isaacgym_envs.rl.checkpoints import weights_fit
from isaacgym_envs.rl.rlgames import RlGamesVecEnv, set_rl_games_output
from isaacgym_envs.tasks.base.vec_task import VecTask


@dataclass
class PlaybackResult:
    episodes: int  # episodes that finished during playback
    mean_reward: float  # mean return of finished episodes; with none finished, of all envs' running (partial) returns
    mean_length: float
    # The task's own measures over the playback (the `task.task_measures` keys of `pop_log_scalars`), e.g. Humanoid's
    # `tracking/vx_abs_error`: episode reward alone does not say whether the policy does the task.
    task_scalars: dict[str, float] = field(default_factory=dict)

    @property
    def running(self) -> bool:
        """No episode finished: `mean_reward`/`mean_length` are of the unfinished episodes."""
        return self.episodes == 0

    def summary_line(self, steps: int, num_envs: int) -> str:
        """`playback: 16 episodes finished in 1000 steps x 16 envs; mean episode reward ..., ...`."""
        head = f"playback: {self.episodes} episodes finished in {steps} steps x {num_envs} envs; "
        if self.running:
            body = (f"no episode finished, so these are running returns of unfinished episodes: mean running reward "
                    f"{self.mean_reward:.2f} over {self.mean_length:.0f} steps (raise test_steps for whole episodes)")
        else:
            body = f"mean episode reward {self.mean_reward:.2f}, mean episode length {self.mean_length:.1f}"
        return head + body + "".join(f"; {k} {v:.3f}" for k, v in self.task_scalars.items())


def play(runner: Runner, env: RlGamesVecEnv, checkpoint: str, steps: int, verbose: bool = False) -> PlaybackResult:
    """Run the deterministic policy for `steps` control steps in every env and report episode statistics."""
    set_rl_games_output(verbose)
    runner.params["config"]["env_info"] = env.get_env_info()
    runner.params["config"]["vec_env"] = env
    player = runner.create_player()
    with weights_fit(checkpoint):
        player.restore(checkpoint)
    player.has_batch_dimension = True
    if player.is_rnn:  # an LSTM/GRU policy (IsaacGymEnvs' ShadowHandPPOLSTM): its state per world, zeroed per episode
        env = RnnStateReset(env, player)
    return play_policy(env.task, lambda obs: player.get_action(obs["obs"], is_deterministic=True), steps, env=env)


class RnnStateReset:
    """Steps `env` for a recurrent rl_games player: zero states for every world at the reset, and after each step
    zero those of the worlds whose episode ended, as rl_games' own player loop does."""

    def __init__(self, env: RlGamesVecEnv, player) -> None:
        self.env, self.task, self.player = env, env.task, player

    def reset(self):
        self.player.batch_size = self.task.num_envs
        self.player.init_rnn()  # (layers, num_envs, units) zeros
        return self.env.reset()

    def step(self, actions: torch.Tensor):
        obs, rewards, dones, extras = self.env.step(actions)
        keep = (1.0 - dones.float()).view(1, -1, 1)
        for state in self.player.states:
            state.mul_(keep)
        return obs, rewards, dones, extras


def play_policy(task: VecTask, act: Callable[[dict], torch.Tensor], steps: int, env=None) -> PlaybackResult:
    """Run `act(obs_dict) -> actions` (a deterministic policy) for `steps` control steps in every env from a reset,
    stepping `env` (default: the task itself; rl_games' playback passes its vec env, which also feeds the video
    recorder) and counting the episodes that finish, with the task's own measures over the playback."""
    env = task if env is None else env
    returns = torch.zeros(task.num_envs, device=task.rl_device)
    lengths = torch.zeros(task.num_envs, device=task.rl_device)
    done_return_sum = torch.zeros((), device=task.rl_device)
    done_length_sum = torch.zeros((), device=task.rl_device)
    done_count = torch.zeros((), device=task.rl_device)
    obs = env.reset()
    task.pop_log_scalars()  # start the task's measures at the first playback step
    with torch.no_grad():
        for _ in range(steps):
            obs, rewards, dones, _ = env.step(act(obs))
            returns += rewards
            lengths += 1
            done = dones.float()
            done_return_sum += (returns * done).sum()
            done_length_sum += (lengths * done).sum()
            done_count += done.sum()
            returns *= 1.0 - done
            lengths *= 1.0 - done
    scalars = {k: v for k, v in task.pop_log_scalars().items() if k.startswith(task.task_measures)}
    count = int(done_count.item())
    if count == 0:
        return PlaybackResult(0, float(returns.mean()), float(lengths.mean()), scalars)
    return PlaybackResult(count, float(done_return_sum / count), float(done_length_sum / count), scalars)
