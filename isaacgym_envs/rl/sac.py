"""rl_games' own SAC agent (`train.params.algo.name: sac`) on our batched torch tasks.

rl_games 1.6.5's `SACAgent` trains on a VecTask as it is, except for what this subclass fixes:
- `train()` only checks `max_epochs` / `max_frames` once some episode has finished, so a run whose episodes outlast
  it never stops; here the limits are checked every epoch. The loop is otherwise rl_games' (same scalars, same
  best / periodic / final checkpoints, same console line).
- Checkpoints are written with `torch.save` in place; here atomically, with the task's identity (as PPO's) and the
  best mean reward, which rl_games' `get_full_state_weights` leaves out although `set_full_state_weights` reads it.
- A resumed run starts with an empty replay buffer (it is not in the checkpoint: 1M transitions would make each
  file hundreds of MB) and past the warm-up epochs, so it would learn from a buffer of one epoch; here the
  random-action warm-up is repeated after a restore.
- Its reward meter returns a 0-d mean and it has no `curr_frames`, both of which our `TaskObserver` reads (PPO's
  mean has shape (1,)): kept as PPO's so one observer logs both.
IsaacGymEnvs' `train=AntSAC` crash (its issue #208) came from an older rl_games `play_steps` on IsaacGym's tensors;
1.6.5 rewrote that loop and steps our tasks unchanged.
"""

from __future__ import annotations

import math
import os

import numpy as np
from rl_games.algos_torch import sac_agent, torch_ext
from rl_games.common.a2c_common import print_statistics

from isaacgym_envs.checkpoints import SAC, task_identity
from isaacgym_envs.rl.checkpoints import atomic_torch_save, weights_fit


class _EpisodeMeter(torch_ext.AverageMeter):
    """rl_games' meter with the mean shape (1,) of PPO's reward meter (SAC's episode sums are (N,), PPO's (N, 1))."""

    def get_mean(self):
        return np.atleast_1d(super().get_mean())


class SACAgent(sac_agent.SACAgent):
    """rl_games 1.6.5's SAC with the fixes listed in this module's docstring."""

    def __init__(self, base_name: str, params: dict) -> None:
        super().__init__(base_name, params)
        self.game_rewards = _EpisodeMeter(1, self.games_to_track).to(self._device)
        self.curr_frames = self.num_frames_per_epoch  # read by the progress display, as PPO's
        self.warmup_end_epoch = self.num_warmup_steps  # epochs up to this one act randomly (moved by `restore`)

    def save(self, fn: str) -> None:
        state = self.get_full_state_weights()
        state["last_mean_rewards"] = self.last_mean_rewards
        task = self.vec_env.task
        state["task_info"] = task_identity(task, algo=SAC)  # a PPO job refuses it (`Checkpoint.check_algo`)
        atomic_torch_save(state, fn + ".pth")
        notify = getattr(self.algo_observer, "checkpoint_saved", None)  # the end-of-run `checkpoints:` line, as PPO's
        if notify is not None:
            notify(fn + ".pth")

    def _say(self, text: str) -> None:
        """rl_games' own progress messages, shown with verbose=True only (as rl_games PPO's are)."""
        if getattr(self.algo_observer, "verbose", True):
            print(text)

    def restore(self, fn: str, set_epoch: bool = True) -> None:
        with weights_fit(fn):
            super().restore(fn, set_epoch=set_epoch)
        self.warmup_end_epoch = self.epoch_num + self.num_warmup_steps  # refill the (empty) replay buffer first

    def _checkpoint(self, prefix: str, mean_reward: float) -> None:
        self.save(os.path.join(self.nn_dir, f"{prefix}{self.config['name']}_ep_{self.epoch_num}_rew_{mean_reward}"))

    def train(self):
        """rl_games' SAC loop; the epoch and frame limits apply whether or not an episode has finished."""
        self.init_tensors()
        self.algo_observer.after_init(self)
        total_time = 0.0
        self.obs = self.env_reset()
        while True:
            self.epoch_num += 1
            (step_time, play_time, update_time, epoch_time, actor_losses, entropies, alphas, alpha_losses,
             critic1_losses, critic2_losses) = self.play_steps(self.epoch_num <= self.warmup_end_epoch)
            total_time += epoch_time
            frames = self.num_frames_per_epoch
            self.frame += frames
            print_statistics(self.print_stats, frames, step_time, play_time, epoch_time, self.epoch_num,
                             self.max_epochs, self.frame, self.max_frames)
            writer = self.writer
            writer.add_scalar("performance/step_inference_rl_update_fps", frames / epoch_time, self.frame)
            writer.add_scalar("performance/step_inference_fps", frames / play_time, self.frame)
            writer.add_scalar("performance/step_fps", frames / max(step_time, 1e-9), self.frame)
            writer.add_scalar("performance/rl_update_time", update_time, self.frame)
            writer.add_scalar("performance/step_inference_time", play_time, self.frame)
            writer.add_scalar("performance/step_time", step_time, self.frame)
            if actor_losses:  # no updates during the random warm-up
                writer.add_scalar("losses/a_loss", torch_ext.mean_list(actor_losses).item(), self.frame)
                writer.add_scalar("losses/c1_loss", torch_ext.mean_list(critic1_losses).item(), self.frame)
                writer.add_scalar("losses/c2_loss", torch_ext.mean_list(critic2_losses).item(), self.frame)
                writer.add_scalar("losses/entropy", torch_ext.mean_list(entropies).item(), self.frame)
                if alpha_losses[0] is not None:
                    writer.add_scalar("losses/alpha_loss", torch_ext.mean_list(alpha_losses).item(), self.frame)
                writer.add_scalar("info/alpha", torch_ext.mean_list(alphas).item(), self.frame)
            writer.add_scalar("info/epochs", self.epoch_num, self.frame)
            self.algo_observer.after_print_stats(self.frame, self.epoch_num, total_time)

            mean_reward = math.nan
            should_exit = False
            if self.game_rewards.current_size > 0:
                mean_reward = float(self.game_rewards.get_mean()[0])
                mean_length = float(self.game_lengths.get_mean())
                writer.add_scalar("rewards/step", mean_reward, self.frame)
                writer.add_scalar("rewards/time", mean_reward, total_time)
                writer.add_scalar("episode_lengths/step", mean_length, self.frame)
                writer.add_scalar("episode_lengths/time", mean_length, total_time)
                if self.save_freq > 0 and self.epoch_num % self.save_freq == 0:
                    self._checkpoint("last_", mean_reward)
                if mean_reward > self.last_mean_rewards and self.epoch_num >= self.save_best_after:
                    self._say(f"saving next best rewards: {mean_reward}")
                    self.last_mean_rewards = mean_reward
                    self.save(os.path.join(self.nn_dir, self.config["name"]))
                    if self.last_mean_rewards > self.config.get("score_to_win", math.inf):
                        self._say("Maximum reward achieved. Network won!")
                        self._checkpoint("", mean_reward)
                        should_exit = True
            if self.max_epochs != -1 and self.epoch_num >= self.max_epochs:
                self._say("MAX EPOCHS NUM!")
                should_exit = True
            if self.max_frames != -1 and self.frame >= self.max_frames:
                self._say("MAX FRAMES NUM!")
                should_exit = True
            if should_exit:
                self._checkpoint("last_", mean_reward)
                return self.last_mean_rewards, self.epoch_num

