"""rl_games wiring: the vec-env adapter, an observer for our scalars, atomic checkpoints and the run config."""

from __future__ import annotations

import builtins
import copy
import json
import math
import os
import re
import sys
import time
from collections.abc import Callable
from typing import Any

import torch
from rl_games.algos_torch import a2c_continuous
from rl_games.common import a2c_common, env_configurations, vecenv
from rl_games.common.algo_observer import AlgoObserver
from rl_games.torch_runner import Runner

from isaacgym_envs.checkpoints import task_identity
from isaacgym_envs.rl import networks  # noqa: F401  (registers network actor_critic_dict for dict observations)
from isaacgym_envs.rl.checkpoints import atomic_torch_save, install_cpu_loading, weights_fit
from isaacgym_envs.rl.progress import CpuRun, TrainingProgress
from isaacgym_envs.rl.sac import SACAgent
from isaacgym_envs.rl.wandb_logger import ScalarTee, WandbLogger
from isaacgym_envs.run_dirs import append_line, update_latest_link
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.utils.errors import ConfigError

ENV_NAME = "mjwarp"
install_cpu_loading()  # GPU-trained checkpoints load on CPU-only machines


def _quiet_print(*args: Any, **kwargs: Any) -> None:
    """rl_games' `print` without `verbose=True`: its per-epoch fps lines, 'saving next best rewards', 'self.seed =
    42', 'seq_length: 4', 'build mlp' and the like are dropped (our progress line and end-of-run lines say what
    matters); what it writes to stderr still shows."""
    if kwargs.get("file") not in (None, sys.stdout):
        builtins.print(*args, **kwargs)


def set_rl_games_output(verbose: bool) -> None:
    """Show rl_games' own console output (`verbose=True`) or drop it, for every rl_games module loaded so far.

    Replaces the name `print` in those modules' globals only (our own prints and everyone else's are untouched).
    Call it again after rl_games imports more modules (its player is created lazily).
    """
    for name, module in list(sys.modules.items()):
        if module is None or not (name == "rl_games" or name.startswith("rl_games.")):
            continue
        if verbose:
            module.__dict__.pop("print", None)
        else:
            module.__dict__["print"] = _quiet_print


class RlGamesVecEnv(vecenv.IVecEnv):
    """Presents a VecTask to rl_games; tensors stay on the device.

    `on_step`, if given, runs after every control step (video capture, viewer sync); None costs nothing.
    """

    def __init__(self, task: VecTask, on_step: Callable[[], None] | None = None) -> None:
        self.task = task
        self.on_step = on_step
        self.true_objective: TrueObjective | None = None  # made at the first step whose extras have one

    def step(self, actions: torch.Tensor):
        result = self.task.step(actions)
        if self.on_step is not None:
            self.on_step()
        if "true_objective" in result[3]:
            if self.true_objective is None:
                self.true_objective = TrueObjective(self.task.num_envs, result[2].device)
            self.true_objective.update(result[3]["true_objective"], result[2])
        return result

    def reset(self):
        return self.task.reset()

    def get_env_state(self) -> dict:
        return self.task.get_env_state()

    def set_env_state(self, env_state: dict | None) -> None:
        self.task.set_env_state(env_state)

    def get_number_of_agents(self) -> int:
        return 1

    def get_env_info(self) -> dict[str, Any]:
        info = {"action_space": self.task.action_space, "observation_space": self.task.observation_space,
                "agents": 1, "value_size": 1}
        if self.task.num_states > 0:
            info["state_space"] = self.task.state_space
        return info


class TrueObjective:
    """A task's `extras["true_objective"]` (N,) as IsaacGymEnvs' PBT reads it: each env's value at the end of its
    latest episode; the objective is their mean once every env has finished an episode. Kept on the device (no
    host sync per step); `mean` syncs once."""

    def __init__(self, num_envs: int, device: torch.device) -> None:
        self.last = torch.zeros(num_envs, device=device)
        self.finished = torch.zeros(num_envs, dtype=torch.bool, device=device)

    def update(self, values: torch.Tensor, dones: torch.Tensor) -> None:
        done = dones.bool()
        self.last.copy_(torch.where(done, values.to(self.last), self.last))
        self.finished |= done

    def mean(self) -> float | None:
        """The mean over envs, or None while some env has not finished an episode."""
        known, mean = torch.stack([self.finished.all().float(), self.last.mean()]).tolist()
        return mean if known else None


def register_task(task: VecTask, on_step: Callable[[], None] | None = None) -> None:
    """Point rl_games' env registry at this run's task (rl_games' registries are global dicts: overwrite them)."""
    env_configurations.register(ENV_NAME, {"vecenv_type": "MJWARP", "env_creator": lambda **kwargs: task})
    vecenv.register("MJWARP", lambda config_name, num_actors, **kwargs: RlGamesVecEnv(task, on_step))


class TrainingInterrupted(Exception):
    """Raised at an epoch boundary after Ctrl-C; `checkpoint` is the file saved just before."""

    def __init__(self, checkpoint: str) -> None:
        super().__init__(checkpoint)
        self.checkpoint = checkpoint


class TaskObserver(AlgoObserver):
    """Logs the task's per-term reward breakdown and episode means to rl_games' tensorboard writer each epoch.

    With `progress`, also drives the progress display; with `wandb`, every tensorboard scalar also goes to wandb.
    """

    def __init__(self, progress: bool = False, wandb: WandbLogger | None = None, *, verbose: bool = False,
                 experiment: str = "", cpu: bool = False) -> None:
        super().__init__()
        self.algo = None
        self.history: list[dict[str, float]] = []  # one row per epoch, for summaries and tests
        self.time_offset = 0.0  # s added to rl_games' clock in the rows (a PBT learner's time before its restart)
        self.show_progress = progress
        self.progress: TrainingProgress | None = None
        self.wandb = wandb
        self.stop_requested = False  # set by the Ctrl-C handler: save and stop at the end of this epoch
        self.verbose = verbose  # print each checkpoint saved (rl_games' own output is `set_rl_games_output`'s)
        self.experiment = experiment  # the first checkpoint points runs/<experiment> at this run
        self.cpu = cpu  # training on the CPU: a note if the run would take long
        self.checkpoints: dict[str, str] = {}  # "best" / "last" / "interrupted" -> path of the latest such save
        self.latest_link: str | None = None
        self.frames = 0  # env steps so far (all envs), counting those of a resumed checkpoint
        self.pbt = None  # a PBT learner (isaacgym_envs.pbt.learner.Learner): its step runs at each epoch's end

    def after_init(self, algo) -> None:
        self.algo = algo
        # A PBT restart builds a new agent whose clock starts at 0: its rows carry on from the learner's last time.
        self.time_offset = float(self.history[-1]["time"]) if self.pbt is not None and self.history else 0.0
        if self.wandb is not None and algo.writer is not None:
            algo.writer = ScalarTee(algo.writer, self.wandb)
            self.wandb.frame_counter = lambda: algo.frame  # during a rollout: the step its epoch's scalars get
        if self.show_progress and algo.writer is not None:  # rank 0 only (the others have no writer)
            # env steps per env per epoch: PPO's horizon, SAC's num_steps_per_episode
            horizon = getattr(algo, "horizon_length", None) or getattr(algo, "num_steps_per_episode", 1)
            cpu = CpuRun(algo.num_actors, horizon) if self.cpu else None
            self.progress = TrainingProgress(algo.max_epochs, algo.max_frames, cpu=cpu)
            self.progress.start()

    def checkpoint_saved(self, path: str) -> None:
        """Called by the agent after each checkpoint it wrote."""
        name = os.path.basename(path)
        best = self.algo is not None and name == f"{self.algo.config['name']}.pth"
        kind = "best" if best else "interrupted" if "_interrupted_ep_" in name else "last"
        self.checkpoints[kind] = path
        if self.verbose:
            print(f"=> saved checkpoint '{path}'")
        if self.latest_link is None and self.experiment:
            self.latest_link = update_latest_link(os.path.dirname(os.path.dirname(path)), self.experiment) or ""

    def after_print_stats(self, frame: int, epoch_num: int, total_time: float) -> None:
        task = self.algo.vec_env.task
        self.frames = self.algo.frame  # `frame` is the count before this epoch (rl_games' x axis)
        scalars = task.pop_log_scalars()
        running = self.algo.game_rewards.current_size == 0
        if not running:
            scalars["episode/reward_mean"] = float(self.algo.game_rewards.get_mean()[0])
            scalars["episode/length_mean"] = float(self.algo.game_lengths.get_mean())
        else:  # no episode has finished yet: the returns and lengths so far of the unfinished ones, labelled so
            scalars["episode/running_reward_mean"] = float(self.algo.current_rewards.mean())
            scalars["episode/running_length_mean"] = float(self.algo.current_lengths.float().mean())
        scalars.update(gpu_memory_scalars(task.device))
        if self.pbt is not None:
            scalars.update(self.pbt.epoch_scalars(self.algo))  # pbt/objective
        for key, value in scalars.items():
            self.algo.writer.add_scalar(key, value, frame)
        if self.progress is not None:
            prefix = "episode/running_" if running else "episode/"
            self.progress.update(epoch_num, self.algo.frame, self.algo.curr_frames, total_time,
                                 scalars[prefix + "reward_mean"], scalars[prefix + "length_mean"], running=running)
        row = {"epoch": epoch_num, "frame": frame, "time": total_time + self.time_offset, **scalars}
        self.history.append(row)
        # Appended every epoch, so a killed or pre-empted run keeps its learning curve (never half a line).
        append_line(os.path.join(self.algo.experiment_dir, "metrics.jsonl"), json.dumps(row))
        if self.stop_requested:
            path = os.path.join(self.algo.nn_dir, f"{self.algo.config['name']}_interrupted_ep_{epoch_num}")
            self.algo.save(path)
            raise TrainingInterrupted(path + ".pth")
        if self.pbt is not None:
            self.pbt.after_epoch(self.algo)  # may raise PbtRestart: launch.py builds the next segment

    def close(self) -> None:
        """End of the run: stop the live progress bar (wandb is finished by its owner)."""
        if self.progress is not None:
            self.progress.close()
        if self.wandb is not None:
            self.wandb.frame_counter = None  # drop the agent reference


def gpu_memory_scalars(device: torch.device) -> dict[str, float]:
    """Device memory in use (MiB) for leak watching: all of the card's (Warp allocates outside torch) and torch's."""
    if device.type != "cuda":
        return {}
    free, total = torch.cuda.mem_get_info(device)
    return {"gpu/device_used_mib": (total - free) / 2**20,
            "gpu/torch_reserved_mib": torch.cuda.memory_reserved(device) / 2**20}


class A2CAgent(a2c_continuous.A2CAgent):
    """rl_games' PPO agent with atomic checkpoint writes, the task's identity stored beside the weights, and a
    rollout without a host sync per step."""

    def __init__(self, base_name, params) -> None:
        super().__init__(base_name, params)
        if self.config.get("fused_adam", True) and self.ppo_device != "cpu":
            # rl_games builds a for-each Adam; the fused one updates every parameter in one kernel (Ant PPO +17.5% on
            # an H200, benchmarks/RESULTS.md). Same optimizer state layout, so checkpoints resume either way.
            group = self.optimizer.param_groups[0]
            self.optimizer = torch.optim.Adam(self.model.parameters(), group["lr"], eps=group["eps"],
                                              weight_decay=group["weight_decay"], fused=True)

    def restore(self, fn: str, set_epoch: bool = True) -> None:
        with weights_fit(fn):
            super().restore(fn, set_epoch=set_epoch)

    def save(self, fn: str) -> None:
        state = self.get_full_state_weights()
        task = self.vec_env.task
        state["task_info"] = task_identity(task)
        path = checkpoint_file_name(fn) + ".pth"
        atomic_torch_save(state, path)
        notify = getattr(self.algo_observer, "checkpoint_saved", None)
        if notify is not None:
            notify(path)

    def play_steps(self):
        """rl_games 1.6.5's `play_steps`, except for the episode statistics.

        The original calls `dones.nonzero()` every step to update the finished-episode means. That is a host sync,
        so the CPU waits for the GPU at every step instead of queueing the next policy inference while the
        simulator runs. Here each step only copies the running returns, lengths and dones into a (horizon, N)
        record on the device. `_update_episode_means` replays the record into the same meters, step by step, once
        per rollout. The meters end up exactly as the original leaves them (tested).

        Falls back to the original with `train.params.config.sync_free_rollout=false`, and where the shortcut does
        not apply: action masks, several agents per env, or an observer that reads `process_infos` (ours do not).
        """
        if (not self.config.get("sync_free_rollout", True) or self.use_action_masks or self.num_agents != 1
                or _reads_process_infos(self.algo_observer)):
            return super().play_steps()
        record = self._episode_record()
        step_time = 0.0
        for n in range(self.horizon_length):
            res_dict = self.get_action_values(self.obs)
            self.experience_buffer.update_data("obses", n, self.obs["obs"])
            self.experience_buffer.update_data("dones", n, self.dones)
            for k in self.update_list:
                self.experience_buffer.update_data(k, n, res_dict[k])
            if self.has_central_value:
                self.experience_buffer.update_data("states", n, self.obs["states"])

            step_time_start = time.perf_counter()
            self.obs, rewards, self.dones, infos = self.env_step(res_dict["actions"])
            step_time += time.perf_counter() - step_time_start

            shaped_rewards = self.rewards_shaper(rewards)
            if self.value_bootstrap and "time_outs" in infos:
                time_outs = self.cast_obs(infos["time_outs"]).unsqueeze(1).float()
                shaped_rewards.add_(self.gamma * res_dict["values"] * time_outs)
            self.experience_buffer.update_data("rewards", n, shaped_rewards)

            self.current_rewards.add_(rewards)
            self.current_shaped_rewards.add_(shaped_rewards)
            self.current_lengths.add_(1)
            for buffer, values in zip(record, (self.dones, self.current_rewards, self.current_shaped_rewards,
                                               self.current_lengths)):
                buffer[n].copy_(values)

            not_dones_unsq = (1.0 - self.dones.float()).unsqueeze(1)
            self.current_rewards.mul_(not_dones_unsq)
            self.current_shaped_rewards.mul_(not_dones_unsq)
            self.current_lengths.mul_(not_dones_unsq.squeeze(1))
        self._update_episode_means(record)

        last_values = self.get_values(self.obs)
        fdones = self.dones.float()
        mb_fdones = self.experience_buffer.tensor_dict["dones"].float()
        mb_values = self.experience_buffer.tensor_dict["values"]
        mb_rewards = self.experience_buffer.tensor_dict["rewards"]
        mb_advs = self.discount_values(fdones, last_values, mb_fdones, mb_values, mb_rewards)
        mb_returns = mb_advs + mb_values

        batch_dict = self.experience_buffer.get_transformed_list(a2c_common.swap_and_flatten01, self.tensor_list)
        batch_dict["returns"] = a2c_common.swap_and_flatten01(mb_returns)
        batch_dict["played_frames"] = self.batch_size
        batch_dict["step_time"] = step_time
        return batch_dict

    def _episode_record(self) -> tuple[torch.Tensor, ...]:
        """(horizon, N) dones, returns, shaped returns and lengths of every step, allocated once."""
        if getattr(self, "_record", None) is None:
            horizon, dev = self.horizon_length, self.ppo_device
            self._record = (torch.zeros(horizon, self.num_actors, dtype=torch.bool, device=dev),
                            *(torch.zeros(horizon, *t.shape, dtype=t.dtype, device=dev) for t in (
                                self.current_rewards, self.current_shaped_rewards, self.current_lengths)))
        return self._record

    def _update_episode_means(self, record: tuple[torch.Tensor, ...]) -> None:
        """Feed the episodes that ended during the rollout to rl_games' meters, one step's batch at a time in step
        order, shaped as the original's `current_rewards[dones.nonzero()]`. Two host syncs per rollout."""
        dones, returns, shaped, lengths = record
        per_step = dones.sum(1).tolist()
        if not any(per_step):
            return
        index = dones.flatten().nonzero().squeeze(1)
        for meter, values in ((self.game_rewards, returns), (self.game_shaped_rewards, shaped),
                              (self.game_lengths, lengths)):
            ended = values.flatten(0, 1).index_select(0, index).unsqueeze(1)
            for chunk in ended.split(per_step):
                meter.update(chunk)


_FINAL_REWARD = re.compile(r"_rew__\s*(\S+?)[\s_]*$")  # rl_games' final name: str(np.array([r])), brackets as _
_NO_REWARD = re.compile(r"_rew_-?inf$")  # no episode had finished: rl_games names the reward -inf


def checkpoint_file_name(fn: str) -> str:
    """rl_games' checkpoint name, tidied: the final checkpoint gets the same name as the periodic one of its epoch
    (`last_X_ep_100_rew__491.6_` -> `last_X_ep_100_rew_491.6`, so it replaces that file instead of doubling it), and
    a run where no episode finished gets no reward in the name (`last_X_ep_5_rew_-inf` -> `last_X_ep_5`)."""
    folder, name = os.path.split(fn)
    name = _FINAL_REWARD.sub(r"_rew_\1", name)
    match = re.search(r"_rew_(\S+)$", name)
    if _NO_REWARD.search(name) or (match and not _is_finite_number(match.group(1))):
        name = name[:name.rindex("_rew_")]
    return os.path.join(folder, name)


def _is_finite_number(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def _reads_process_infos(observer: AlgoObserver) -> bool:
    """Whether `observer` overrides AlgoObserver.process_infos (which needs each step's done indices)."""
    return type(observer).process_infos is not AlgoObserver.process_infos


def derive_minibatch_size(num_envs: int, horizon_length: int, minibatch_size: Any, num_minibatches: int) -> int:
    """minibatch_size for rl_games: explicit values must divide the batch; 'auto' splits it into num_minibatches.

    'auto' picks the divisor of num_envs * horizon_length nearest to batch / num_minibatches, so any num_envs works.
    """
    batch = num_envs * horizon_length
    if minibatch_size in (None, "auto"):
        if num_minibatches <= 0:
            raise ConfigError(f"train.params.config.num_minibatches={num_minibatches} is not allowed: it must be > 0")
        target = max(1, batch // num_minibatches)
        divisors = [d for d in range(1, int(batch**0.5) + 1) if batch % d == 0]
        divisors += [batch // d for d in divisors]
        return min(divisors, key=lambda d: (abs(d - target), -d))
    if not isinstance(minibatch_size, int) or minibatch_size <= 0 or batch % minibatch_size != 0:
        raise ConfigError(
            f"train.params.config.minibatch_size={minibatch_size} must divide num_envs * horizon_length = {batch}; "
            f"use minibatch_size=auto (with num_minibatches) to derive it"
        )
    return minibatch_size


def build_sac_params(train: dict, *, task_name: str, num_envs: int, rl_device: str, seed: int, run_dir: str,
                     max_epochs: int | None, multi_gpu: bool) -> dict:
    """The dict for `Runner.load`: the SAC train YAML with the run's names, sizes and device filled in."""
    if multi_gpu:
        raise ConfigError("multi_gpu=True is not supported with rl_games' SAC (its agent has no multi-GPU path)")
    train = copy.deepcopy(train)
    params = train["params"]
    config = params["config"]
    params["seed"] = seed
    config.update(name=task_name, env_name=ENV_NAME, num_actors=num_envs, device=rl_device, device_name=rl_device,
                  train_dir=os.path.dirname(run_dir), full_experiment_name=os.path.basename(run_dir))
    config.setdefault("torch_compile", False)
    if max_epochs is not None:
        config["max_epochs"] = max_epochs
    return {"params": params}


def build_rlgames_params(train: dict, *, task_name: str, num_envs: int, rl_device: str, seed: int,
                         run_dir: str, max_epochs: int | None, multi_gpu: bool) -> dict:
    """The dict for `Runner.load`: our train YAML with the run's names, sizes and device filled in."""
    train = copy.deepcopy(train)
    params = train["params"]
    config = params["config"]
    params["seed"] = seed
    num_minibatches = config.pop("num_minibatches", 4)
    config["minibatch_size"] = derive_minibatch_size(num_envs, config["horizon_length"],
                                                     config.get("minibatch_size", "auto"), num_minibatches)
    config.update(
        name=task_name,
        env_name=ENV_NAME,
        num_actors=num_envs,
        device=rl_device,
        device_name=rl_device,
        multi_gpu=multi_gpu,
        train_dir=os.path.dirname(run_dir),
        full_experiment_name=os.path.basename(run_dir),
    )
    config.setdefault("torch_compile", False)
    if max_epochs is not None:
        config["max_epochs"] = max_epochs
    return {"params": params}


def make_runner(params: dict, observer: AlgoObserver, verbose: bool = False) -> Runner:
    set_rl_games_output(verbose)
    runner = Runner(algo_observer=observer)
    runner.algo_factory.register_builder("a2c_continuous", lambda **kwargs: A2CAgent(**kwargs))
    runner.algo_factory.register_builder("sac", lambda **kwargs: SACAgent(**kwargs))  # train=<Task>SAC
    runner.load(params)
    return runner
