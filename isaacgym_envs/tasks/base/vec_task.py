"""The task API: `VecTask` owns one batched simulation and the RL buffers; a task fills four hooks.

A task subclass implements:
    create_model() -> mujoco.MjModel        its MJCF asset (the timestep is set here from `sim.dt / sim.substeps`)
    compute_observations() -> None           fill `self.obs_buf` (and `self.states_buf` for an asymmetric critic)
    compute_reward() -> None                 fill `self.rew_buf`, `self.reset_buf` (terminations) in place and set
                                             `self.reward_terms` (name -> (N,) term, logged per epoch)
    reset_idx(env_mask) -> None              rewrite qpos/qvel (and task state) of the worlds where `env_mask` is True

`step(actions)` is the template: clip -> `pre_physics_step` -> `controlFrequencyInv` x `sim.step()` (each `sim.substeps`
physics steps, graph-captured) -> `post_physics_step` (progress, reward, time-outs, masked resets, observations).
Resets take a boolean mask rather than indices so the step never waits on the host (`nonzero()` would).

On CUDA the torch work before and after the physics is captured in CUDA graphs around the Warp physics graph
(`sim.capture_step`), so a control step costs three launches (one with the opt-in `sim.whole_step_graph`).
For that, hooks must update task state in place (`buf.copy_(...)`, `out=`), never by rebinding an attribute that a
later step reads.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import gymnasium
import mujoco
import numpy as np
import torch

from isaacgym_envs import randomization, terrain
from isaacgym_envs.config import TaskConfig
from isaacgym_envs.tasks.base import floating_base, setup
from isaacgym_envs.tasks.base.floating_base import FloatingBase
from isaacgym_envs.tasks.base.health import HealthGuard, SimulationUnstable
from isaacgym_envs.tasks.base.observations import ObservationAssembler, layout_slices
from isaacgym_envs.tasks.base.reward_terms import RewardTermLog
from isaacgym_envs.tasks.base.step_graphs import StepGraphs, StepParts
from isaacgym_envs.utils.model_names import object_id

__all__ = ["VecTask", "SimulationUnstable", "layout_slices"]


class VecTask:
    """Batched MuJoCo task (MuJoCo Warp or MuJoCo C, `task.sim.physics`) with the IsaacGymEnvs `VecTask` contract,
    all buffers on `device`.

    Attributes (N = num_envs):
        obs_buf: (N, num_obs) float, observations returned by `step`/`reset` (clipped).
        states_buf: (N, num_states) float, critic observations when `num_states > 0`.
        rew_buf: (N,) float, reward of the last control step.
        reset_buf: (N,) bool, episode ended at the last step (termination or time-out).
        timeout_buf: (N,) bool, episode ended by the time limit only (for value bootstrapping).
        progress_buf: (N,) long, control steps since the episode began.
        actions: (N, num_actions) float, the clipped actions of the last step.
        reward_terms: name -> (N,) float, the reward's named terms of the last step (logged as `reward_terms/<name>`).
        robot: the FloatingBase views of a robot on a free joint, after `bind_floating_base` (None before).
        health: the HealthGuard that ends blown-up or overflowed worlds and stops a run where too many do.
    """

    # The observation's named terms in order, (name, size) each; `num_obs` and `obs_slices` (name -> columns of
    # `obs_buf`) follow from it. Per-term observation noise and the exported policy's input names use it. A task sets
    # it on the class, or in `__init__` before `VecTask.__init__` where it depends on the config (ShadowHand).
    obs_layout: tuple[tuple[str, int], ...] = ()
    obs_slices: Mapping[str, slice] = MappingProxyType({})
    num_obs: int
    num_actions: int
    num_states: int = 0
    # Tasks whose observations need poses, velocities or sensors of the *current* state (not only qpos/qvel) set
    # this to "kinematics" or "forward" (`sim.REFRESH_MODES`); it runs inside the captured graph.
    refresh_after_physics: str = "none"
    # The task.env keys that decide what the observation is (which images and/or state; ShadowHand adds its
    # observationType). Checkpoints record their values, so playing one back with other values is one line before
    # the task module loads, naming the key.
    obs_config_keys: tuple[str, ...] = ("observations",)
    # Prefixes of `pop_log_scalars` keys that say whether the policy does the task (tracking errors, success rates):
    # playback prints them beside the episode reward, which alone does not say it.
    task_measures: tuple[str, ...] = ("tracking/", "successes/")
    robot: FloatingBase | None = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "obs_layout" in cls.__dict__:  # class-level sizes, for code that has the class only (the export)
            cls.num_obs = sum(size for _, size in cls.obs_layout)
            cls.obs_slices = layout_slices(cls.obs_layout)

    def __init__(self, cfg: TaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        if self.obs_layout:
            self.num_obs = sum(size for _, size in self.obs_layout)
            self.obs_slices = layout_slices(self.obs_layout)
        self.cfg = cfg
        self.device = torch.device(sim_device)
        self.rl_device = torch.device(rl_device)
        self.num_envs = cfg.env.numEnvs
        self.max_episode_length = cfg.env.episodeLength
        self.control_freq_inv = cfg.env.controlFrequencyInv
        self.clip_obs = cfg.env.clipObservations
        self.clip_actions = cfg.env.clipActions
        self.dt = cfg.sim.dt * self.control_freq_inv  # seconds per control step
        self.generator = torch.Generator(device=self.device)
        self.generator.manual_seed(seed)

        self.mj_model = self.create_model()
        self.num_actions = self.action_size()
        setup.fit_model_to_config(self.mj_model, cfg, self.num_actions)
        self.physics, self.sim, render_sizes = setup.make_simulation_for(cfg, self.mj_model, sim_device,
                                                                         self.refresh_after_physics)
        self._allocate_buffers()
        self.health = HealthGuard(cfg.name, self.num_envs, cfg.sim.max_unstable_fraction, cfg.sim.max_qvel,
                                  self.device)
        # The step as CUDA graphs, captured after a few eager warm-up steps and replayed from `_actions_in`.
        self._capture_step = cfg.sim.capture_step and self.device.type == "cuda"
        self._eager_steps = 0
        if cfg.sim.compile_step:  # fuse the many small torch ops around the physics; the first step compiles
            self._pre_body = torch.compile(self._pre_body, dynamic=False)
            self._post_body = torch.compile(self._post_body, dynamic=False)
            # The resets are a Warp launch that dynamo must not trace. Marked here, not with a decorator, so that
            # tasks which never compile skip importing torch._dynamo (1-2 s of start-up).
            self.sim.reset_worlds = torch.compiler.disable(self.sim.reset_worlds)
        self.cameras = setup.make_cameras(cfg, self.sim, render_sizes)
        self.step_graphs = StepGraphs(self._step_parts(), self.generator, self.sim,
                                      whole_step_graph=cfg.sim.whole_step_graph,
                                      capture_render=cfg.sim.capture_render)
        # Rough or mixed ground (`task.terrain`): each world's tile and level; None on flat ground (no extra work).
        self.terrain = terrain.Terrain(cfg.terrain, self.mj_model, self.sim.qpos, self.generator,
                                       cfg.name) if cfg.terrain.type != "flat" else None
        # Domain randomization (`task.randomize`): None when off, so the plain step does no extra work.
        push = cfg.randomization.push
        self.randomizer = randomization.Randomizer(
            cfg, self.sim, self.mj_model, self.num_envs, self.device, self.generator,
            obs_slices=self.observation_slices(), num_obs=self.num_obs, num_actions=self.num_actions,
            clip_actions=self.clip_actions, push_body=self.body_id(push.body) if push.enabled and push.body else None,
            cameras=self.cameras) if cfg.randomize else None
        self._gravity_w = self.sim.model_field("gravity").reshape(-1, 3)  # (1 or N, 3) m/s^2 view, see gravity_dir_w
        self.observations = ObservationAssembler(cfg.env.observations, self.num_obs, self.num_states, self.clip_obs,
                                                 self.cameras, self.rl_device)
        self.state_observation_space = self.observations.state_observation_space
        self.observation_space = self.observations.observation_space
        self.state_space = self.observations.state_space
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (self.num_actions,), np.float32)

    def _allocate_buffers(self) -> None:
        n, dev = self.num_envs, self.device
        self.obs_buf = torch.zeros(n, self.num_obs, device=dev)
        self.states_buf = torch.zeros(n, max(self.num_states, 0), device=dev)
        self.rew_buf = torch.zeros(n, device=dev)
        self.reset_buf = torch.ones(n, dtype=torch.bool, device=dev)
        self.timeout_buf = torch.zeros(n, dtype=torch.bool, device=dev)
        self.unstable_buf = torch.zeros(n, dtype=torch.bool, device=dev)  # worlds the health guard ended this step
        self.progress_buf = torch.zeros(n, dtype=torch.long, device=dev)
        self.actions = torch.zeros(n, self.num_actions, device=dev)
        self.reward_terms: dict[str, torch.Tensor] = {}
        self.extras: dict[str, Any] = {}
        self._all_envs = torch.ones(n, dtype=torch.bool, device=dev)
        self.reward_log = RewardTermLog(dev)
        self._actions_in = torch.zeros(n, self.num_actions, device=dev)
        self._obs_out: dict[str, torch.Tensor] = {}

    def _step_parts(self) -> StepParts:
        split = self.cameras is not None
        return StepParts(pre=self._pre_body, physics=self._physics_body, post=self._post_body, whole=self._step_body,
                         render=self.cameras.render if split else None,
                         post_until_render=self._post_physics_rewards_and_resets if split else None,
                         post_after_render=self._post_body_after_render if split else None)

    # -- hooks a task implements ---------------------------------------------------------------------------------
    def create_model(self) -> mujoco.MjModel:
        raise NotImplementedError

    def action_size(self) -> int:
        """The policy's action count: the model's actuators, unless the task computes their controls from fewer
        actions (an end-effector controller: FrankaCubeStack's osc)."""
        return self.mj_model.nu

    def load_model(self, path: str | Path) -> mujoco.MjModel:
        """The MJCF at `path` compiled, with the rough ground of `task.terrain` in place of its floor plane when
        that is on (`terrain.add_to_spec`); tasks with a floor call this from `create_model`."""
        return setup.load_model(path, self.cfg)

    def compute_observations(self) -> None:
        raise NotImplementedError

    def compute_reward(self) -> None:
        raise NotImplementedError

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        raise NotImplementedError

    def commanded_distance(self) -> torch.Tensor | None:
        """(N,) m, what each world's command asked it to walk in its episode (legged tasks: |command_xy| x the
        episode length in s), read by the terrain curriculum on reset; None (default): tasks without commands."""
        return None

    def pre_physics_step(self, actions: torch.Tensor) -> None:
        """Default: actions in [-1, 1] are the actuator controls (gear and ctrlrange live in the MJCF)."""
        self.sim.ctrl.copy_(actions)

    # -- the template ----------------------------------------------------------------------------------------------
    def step(self, actions: torch.Tensor) -> tuple[dict[str, torch.Tensor], torch.Tensor, torch.Tensor, dict]:
        """Advance every env one control step; returns (obs_dict, rewards (N,), dones (N,), extras).

        As in IsaacGymEnvs, the observation tensors are new each step (a learner may keep the last ones while it
        steps: skrl and rsl_rl do), while rewards, dones and `extras["time_outs"]` are rewritten by the next step.
        """
        self._actions_in.copy_(actions)
        if self._capture_step and not self.step_graphs.captured and self._eager_steps >= 3:
            self._capture_step = self.step_graphs.capture()  # False: it failed and warned; eager from now on
        if self.step_graphs.captured:
            self.step_graphs.replay()
            obs = {key: value.clone() for key, value in self._obs_out.items()}  # a replay rewrites its outputs
        elif self.physics == "mujoco":
            # The physics runs on every core (MuJoCo C's pool); the step's small torch ops run on one thread, as
            # torch's intra-op threads cost more than they save on them (docs/performance.md, "Which physics engine").
            threads = torch.get_num_threads()
            torch.set_num_threads(1)
            try:
                self._step_body()
            finally:
                torch.set_num_threads(threads)
            self._eager_steps += 1
            obs = self._obs_out
        else:
            self._step_body()
            self._eager_steps += 1
            obs = self._obs_out  # `_publish_observations` made new tensors
        out = self.rl_device
        self.extras["time_outs"] = self.timeout_buf.to(out)
        return obs, self.rew_buf.to(out), self.reset_buf.to(out), self.extras

    @property
    def step_graph_mode(self) -> str:
        """How `step` runs: "eager" or which CUDA graphs it replays (benchmarks and `check` print it)."""
        return self.step_graphs.mode

    def _pre_body(self) -> None:
        torch.clamp(self._actions_in, -self.clip_actions, self.clip_actions, out=self.actions)
        if self.randomizer is not None:  # pushes, action latency and noise (self.actions stays the policy's)
            self.pre_physics_step(self.randomizer.pre_step(self.actions))
        else:
            self.pre_physics_step(self.actions)

    def _physics_body(self) -> None:
        for _ in range(self.control_freq_inv):
            self.sim.step()

    def _post_body(self) -> None:
        self.post_physics_step()
        self._publish_observations()

    def _post_body_after_render(self) -> None:  # with cameras rendered between graphs: [pre, physics, A, render, B]
        self._post_physics_observations()
        self._publish_observations()

    def _step_body(self) -> None:
        self._pre_body()
        self._physics_body()
        self._post_body()

    def post_physics_step(self) -> None:
        """Progress, reward, time-outs, masked resets; then the cameras render that state; then the observations."""
        self._post_physics_rewards_and_resets()
        if self.cameras is not None:
            self.cameras.render()
        self._post_physics_observations()

    def _post_physics_rewards_and_resets(self) -> None:
        # Written for few kernels: each small op is a ~2 us launch even inside a CUDA graph, which at 4096 worlds
        # is what separates a step from the raw simulator's rate.
        self.progress_buf += 1
        overflowed, diverged = self.sim.buffer_overflow(), self.sim.diverged()  # before resets clear the bits
        self.compute_reward()
        unstable = self.health.check(self.sim.qpos, self.sim.qvel, self.rew_buf, overflowed, diverged)
        self.unstable_buf.copy_(unstable)
        # Blown-up worlds end their episode as a truncation (the simulator's fault, not the policy's), reward 0.
        self.rew_buf.masked_fill_(unstable, 0.0)
        self.reset_buf &= ~unstable
        torch.logical_and(self.progress_buf >= self.max_episode_length, ~self.reset_buf, out=self.timeout_buf)
        if self.terrain is not None:  # a root at its level row's border ends the episode: it stays on its level
            self.timeout_buf |= self.terrain.off_patch() & ~self.reset_buf
        self.timeout_buf |= unstable
        self.reset_buf |= self.timeout_buf
        self.reward_terms = self.reward_log.add(self.reward_terms, unstable)
        self.reset_envs(self.reset_buf)

    def _post_physics_observations(self) -> None:
        if self.cameras is not None:
            self.cameras.update_stacks(self.reset_buf)
        self.compute_observations()
        self.health.count(self.obs_buf)

    def reset_envs(self, env_ids: torch.Tensor) -> None:
        """Start new episodes in the given worlds (bool mask (N,) or indices) without touching the others."""
        mask = self._as_mask(env_ids)
        if self.terrain is not None:  # the curriculum reads where the episode ended, before the state is reset
            self.terrain.reset(mask, self.progress_buf > 0, self.reset_buf & ~self.timeout_buf,
                               self.commanded_distance())
        self.sim.reset_worlds(mask)
        if self.randomizer is not None:  # physics drawn on reset, push timers, action history
            self.randomizer.reset(mask)
        self.reset_idx(mask)
        self.progress_buf.masked_fill_(mask, 0)
        self.actions.masked_fill_(mask.unsqueeze(-1), 0.0)

    def reset(self) -> dict[str, torch.Tensor]:
        """Reset every env; returns the first observations."""
        self.reset_envs(self._all_envs)
        self.reset_buf.zero_()
        if self.cameras is not None:
            self.cameras.render()
            self.cameras.update_stacks(self._all_envs)
        self.compute_observations()
        self._publish_observations()
        return self._obs_out

    def get_env_state(self) -> dict[str, dict[str, torch.Tensor]]:
        """What a resumed run carries on from, saved in its checkpoint (rl_games' `env_state`): the terrain
        curriculum's levels and tiles and the randomization's step count (its schedules and intervals). Without
        them a resumed AnymalTerrain run starts every world at level 0 again and widens the schedules from nominal."""
        state = {}
        if self.terrain is not None:
            state["terrain"] = self.terrain.state()
        if self.randomizer is not None:
            state["randomization"] = self.randomizer.state()
        return state

    def set_env_state(self, state: Mapping[str, Mapping[str, torch.Tensor]] | None) -> None:
        """Restore `get_env_state()` from a checkpoint (rl_games' agent calls it on resume, as does rsl_rl's
        TaskRunner); the parts this task has no use for (a checkpoint of rough ground resumed on flat ground) are
        skipped with a note. Levels apply from each world's next reset."""
        if not state:  # None: a checkpoint from before env states were saved
            return
        parts = {"terrain": self.terrain, "randomization": self.randomizer}
        for name, part_state in state.items():
            part = parts.get(name)
            if part is None:
                print(f"note: the checkpoint's {name} state is not used: this {self.cfg.name} run has no {name}")
                continue
            part.load_state(part_state)
        if self.terrain is not None and "terrain" in state:
            level = self.terrain.level.float().mean().item()
            print(f"resumed the terrain curriculum from the checkpoint: level mean {level:.2f} over "
                  f"{self.num_envs} worlds")

    # -- helpers ---------------------------------------------------------------------------------------------------
    def _publish_observations(self) -> None:
        """`obs_buf` -> the returned obs dict: observation noise (when randomizing), clipping, the RL device."""
        if self.randomizer is not None:
            self.randomizer.noise_observations(self.obs_buf)
        self._obs_out = self.observations.obs_dict(self.obs_buf, self.states_buf)

    def _as_mask(self, env_ids: torch.Tensor) -> torch.Tensor:
        if not isinstance(env_ids, torch.Tensor):
            env_ids = torch.as_tensor(env_ids, device=self.device)
        if env_ids.dtype == torch.bool:
            return env_ids
        mask = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
        mask[env_ids.long()] = True
        return mask

    def uniform(self, low: float, high: float, shape: tuple[int, ...]) -> torch.Tensor:
        """Uniform samples in [low, high) from the task's seeded generator."""
        return floating_base.uniform(self.generator, low, high, shape)

    def pop_log_scalars(self) -> dict[str, float]:
        """Per-step mean of each reward term and the `health/*` counts since the last call (call once per epoch).

        Raises SimulationUnstable when more than `sim.max_unstable_fraction` of world-steps blew up or overflowed.
        """
        scalars = self.health.pop(float(self.reward_log.steps), self.sim.buffer_sizes)
        if self.randomizer is not None:
            scalars.update(self.randomizer.log_scalars())
        if self.terrain is not None:
            scalars.update(self.terrain.log_scalars())
        return {**self.reward_log.pop(), **scalars}

    @property
    def unstable_totals(self) -> list[int]:
        """[non-finite, overflowed] worlds reset over the task's life."""
        return self.health.totals

    def observation_slices(self) -> Mapping[str, slice]:
        """Named columns of `obs_buf` (for per-term observation noise), from `obs_layout`."""
        return self.obs_slices

    def write_observations(self, terms: Mapping[str, torch.Tensor]) -> None:
        """`obs_buf` = the terms (each (N, size)) concatenated in `obs_layout` order, in place (one kernel)."""
        torch.cat([terms[name] for name, _ in self.obs_layout], dim=-1, out=self.obs_buf)

    # -- named views of the state, resolved once by name ------------------------------------------------------------
    def gravity_dir_w(self) -> torch.Tensor:
        """(N, 3) unit direction of each world's gravity, world frame: (0, 0, -1) on flat ground, tilted on slopes
        (`task.randomization.terrain`) and by gravity randomization. "Up" terms (uprightness, projected gravity) use
        it, so they mean the same on a slope; heights stay along the ground's normal (world z)."""
        return torch.nn.functional.normalize(self._gravity_w, dim=-1).expand(self.num_envs, 3)

    def joint_qpos_slice(self, joint_names: list[str]) -> slice:
        """The contiguous qpos columns of 1-DoF joints `joint_names`, in that order."""
        return floating_base.joint_qpos_slice(self.mj_model, joint_names, type(self).__name__, self.cfg.name)

    def joint_qvel_slice(self, joint_names: list[str]) -> slice:
        return floating_base.joint_qvel_slice(self.mj_model, joint_names, type(self).__name__, self.cfg.name)

    def bind_floating_base(self, root_joint: str, joint_names: list[str], start_height: float) -> FloatingBase:
        """`self.robot`: the FloatingBase views of the robot on free joint `root_joint` with joints `joint_names`,
        starting upright with its root at `start_height` (on rough ground above each world's tile)."""
        self.robot = FloatingBase(self.mj_model, self.sim.qpos, self.sim.qvel, root_joint, joint_names, start_height,
                                  terrain=self.terrain, owner=type(self).__name__, task_name=self.cfg.name)
        return self.robot

    def actuated_joint_names(self) -> list[str]:
        """Names of the joints driven by the actuators, in actuator order."""
        names = []
        for i in range(self.mj_model.nu):
            joint_id = self.mj_model.actuator_trnid[i, 0]
            names.append(mujoco.mj_id2name(self.mj_model, mujoco.mjtObj.mjOBJ_JOINT, joint_id))
        return names

    def body_id(self, name: str) -> int:
        return object_id(self.mj_model, "body", name, f"{type(self).__name__}.body_id", self.cfg.name, ValueError)

    def _joint_id(self, name: str) -> int:
        return floating_base.joint_id(self.mj_model, name, type(self).__name__, self.cfg.name)

    def close(self) -> None:
        """Release the simulation's device memory; the task is unusable afterwards."""
        if getattr(self, "cameras", None) is not None:
            self.cameras.close()
            self.cameras = None
        if getattr(self, "sim", None) is not None:
            self.sim.close()
            self.sim = None
