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

import warnings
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
from isaacgym_envs.sim import BufferSizes, Simulation, estimate_buffer_sizes, make_simulation, resolve_physics
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.model_names import object_id


class SimulationUnstable(ConfigError):
    """Too many worlds blew up or overflowed: the message names the task, the failure and the config knob."""


def layout_slices(layout: tuple[tuple[str, int], ...]) -> Mapping[str, slice]:
    """Read-only name -> columns of consecutive (name, size) blocks."""
    slices, start = {}, 0
    for name, size in layout:
        slices[name] = slice(start, start + size)
        start += size
    return MappingProxyType(slices)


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
        self.mj_model.opt.timestep = cfg.sim.dt / cfg.sim.substeps
        rough = cfg.terrain.type == "rough"
        if rough and mujoco.mj_name2id(self.mj_model, mujoco.mjtObj.mjOBJ_HFIELD, terrain.HFIELD_NAME) < 0:
            raise ConfigError(f"task.terrain.type='rough' is not allowed for {cfg.name}: its create_model does not "
                              f"load its MJCF with VecTask.load_model, which adds the heightfield; allowed: flat")
        if cfg.env.numActions != self.mj_model.nu:
            raise ConfigError(
                f"task.env.numActions={cfg.env.numActions} does not match the {self.mj_model.nu} actuators of the "
                f"{cfg.name} model; allowed: {self.mj_model.nu}"
            )
        self.num_actions = self.mj_model.nu
        sizes = BufferSizes(nconmax=cfg.sim.nconmax, njmax=cfg.sim.njmax)
        if sizes.nconmax is None or sizes.njmax is None:  # derive what the config leaves open
            derived = estimate_buffer_sizes(self.mj_model)
            sizes = BufferSizes(nconmax=sizes.nconmax or derived.nconmax, njmax=sizes.njmax or derived.njmax)
        warp_only = "randomized cameras (task.randomization.camera)" if randomization.camera_fields(
            cfg, self.mj_model) else None
        self.physics = resolve_physics(cfg.sim.physics, sim_device, warp_only)  # "warp" or "mujoco"
        sim_sizes = randomization.batch_sizes(cfg, self.mj_model, self.num_envs)
        # Render-only per-world fields (visual randomization): in the Warp model the ray tracer reads, never in MuJoCo
        # C's per-world MjModels (physics=mujoco renders from its own Warp mirror, built by CameraSensors).
        render_sizes = randomization.render_batch_sizes(cfg, self.mj_model, self.num_envs)
        if self.physics == "warp":
            sim_sizes.update(render_sizes)
        self.sim: Simulation = make_simulation(
            self.physics,
            self.mj_model,
            self.num_envs,
            sim_device,
            cfg.sim.substeps,
            buffer_sizes=sizes,
            use_graph=cfg.sim.use_graph,
            refresh=self.refresh_after_physics,
            batch_sizes=sim_sizes,
            deterministic=cfg.sim.deterministic,
            threads=cfg.sim.physics_threads,
        )
        n, dev = self.num_envs, self.device
        self.obs_buf = torch.zeros(n, self.num_obs, device=dev)
        self.states_buf = torch.zeros(n, max(self.num_states, 0), device=dev)
        self.rew_buf = torch.zeros(n, device=dev)
        self.reset_buf = torch.ones(n, dtype=torch.bool, device=dev)
        self.timeout_buf = torch.zeros(n, dtype=torch.bool, device=dev)
        self.progress_buf = torch.zeros(n, dtype=torch.long, device=dev)
        self.actions = torch.zeros(n, self.num_actions, device=dev)
        self.reward_terms: dict[str, torch.Tensor] = {}
        self.extras: dict[str, Any] = {}
        self._all_envs = torch.ones(n, dtype=torch.bool, device=dev)
        # Device-side sums of each reward term's batch mean (in `_term_names` order), read once per epoch.
        self._term_names: list[str] = []
        self._term_sums = torch.zeros(0, device=dev)
        self._term_steps = torch.zeros((), device=dev)
        # Worlds reset for non-finite state/reward/obs and for contact/constraint buffer overflow, since the last log.
        self._unstable_counts = torch.zeros(2, dtype=torch.long, device=dev)
        self.max_unstable_fraction = cfg.sim.max_unstable_fraction
        self.unstable_totals = [0, 0]  # [non-finite, overflowed] worlds reset over the task's life
        # Whole-step CUDA graph: captured after a few eager warm-up steps, replayed from `_actions_in`.
        self._capture_step = cfg.sim.capture_step and self.device.type == "cuda"
        self._step_graphs: list | None = None  # CUDA graphs (and callables) replayed in order by `step`
        self._warp_capture = None  # keeps Warp's allocations made inside the whole-step capture alive
        self.step_graph_mode = "eager"
        self._eager_steps = 0
        self._actions_in = torch.zeros(n, self.num_actions, device=dev)
        self._obs_out: dict[str, torch.Tensor] = {}
        if cfg.sim.compile_step:  # fuse the many small torch ops around the physics; the first step compiles
            self._pre_body = torch.compile(self._pre_body, dynamic=False)
            self._post_body = torch.compile(self._post_body, dynamic=False)
            # The resets are a Warp launch that dynamo must not trace. Marked here, not with a decorator, so that
            # tasks which never compile skip importing torch._dynamo (1-2 s of start-up).
            self.sim.reset_worlds = torch.compiler.disable(self.sim.reset_worlds)
        # Cameras (`task.env.cameras`): rendered after each step's resets; None without cameras (no extra work).
        self.cameras = None
        if cfg.env.cameras:
            from isaacgym_envs.cameras import CameraSensors  # only camera tasks load the renderer's kernels

            self.cameras = CameraSensors(self.sim, cfg.env.cameras, task_name=cfg.name,
                                         per_world_fovy=randomization.randomizes_fovy(cfg), use_graph=cfg.sim.use_graph,
                                         batch_sizes=render_sizes)
            print(f"cameras: {self.cameras.description}")
            if cfg.sim.compile_step:
                self.cameras.render = torch.compiler.disable(self.cameras.render)
        # Rough ground (`task.terrain`): each world's tile and level; None on flat ground (no extra work).
        self.terrain = terrain.Terrain(cfg.terrain, self.mj_model, self.sim.qpos, self.generator,
                                       cfg.name) if rough else None
        # Domain randomization (`task.randomize`): None when off, so the plain step does no extra work.
        push = cfg.randomization.push
        self.randomizer = randomization.Randomizer(
            cfg, self.sim, self.mj_model, self.num_envs, self.device, self.generator,
            obs_slices=self.observation_slices(), num_obs=self.num_obs, num_actions=self.num_actions,
            clip_actions=self.clip_actions, push_body=self.body_id(push.body) if push.enabled and push.body else None,
            cameras=self.cameras) if cfg.randomize else None
        self._gravity_w = self.sim.model_field("gravity").reshape(-1, 3)  # (1 or N, 3) m/s^2 view, see gravity_dir_w

        self.state_observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (self.num_obs,), np.float32)
        self.observation_space = self._observation_space()
        self.state_space = gymnasium.spaces.Box(-np.inf, np.inf, (self.num_states,), np.float32)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (self.num_actions,), np.float32)

    # -- hooks a task implements ---------------------------------------------------------------------------------
    def create_model(self) -> mujoco.MjModel:
        raise NotImplementedError

    def load_model(self, path: str | Path) -> mujoco.MjModel:
        """The MJCF at `path` compiled, with the rough ground of `task.terrain` in place of its floor plane when
        that is on (`terrain.add_to_spec`); tasks with a floor call this from `create_model`."""
        if self.cfg.terrain.type == "flat":
            return mujoco.MjModel.from_xml_path(str(path))
        spec = mujoco.MjSpec.from_file(str(path))
        terrain.add_to_spec(spec, self.cfg.terrain, self.cfg.name)
        return spec.compile()

    def compute_observations(self) -> None:
        raise NotImplementedError

    def compute_reward(self) -> None:
        raise NotImplementedError

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        raise NotImplementedError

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
        if self._step_graphs is None and self._capture_step and self._eager_steps >= 3:
            self._capture_step_graphs()
        if self._step_graphs is not None:
            for graph in self._step_graphs:
                graph.replay() if isinstance(graph, torch.cuda.CUDAGraph) else graph()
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

    # With cameras whose rendering cannot be captured in torch's graph: [pre, physics, post A, render, post B].
    def _post_body_until_render(self) -> None:
        self._post_physics_rewards_and_resets()

    def _post_body_after_render(self) -> None:
        self._post_physics_observations()
        self._publish_observations()

    def _step_body(self) -> None:
        self._pre_body()
        self._physics_body()
        self._post_body()

    def _new_graph(self) -> torch.cuda.CUDAGraph:
        graph = torch.cuda.CUDAGraph()
        # Each replay must draw fresh reset noise from the task's generator, not repeat the captured draw.
        graph.register_generator_state(self.generator)
        return graph

    def _capture_step_graphs(self) -> None:
        """Capture the step as torch CUDA graphs around the Warp physics graph (three launches per step).

        With `sim.whole_step_graph` it first tries one graph for the whole step, telling Warp about torch's capture
        (`capture_begin(external=True)`, on the very Stream object the physics then launches on: Warp finds the
        capture of its conditional solver loops by that object) so MuJoCo Warp's temporaries become graph
        allocations. It is opt-in: it captures and matches eager stepping on an H100
        (`python -m benchmarks steps variants=whole check_steps=30`); its speed is not measured yet.
        """
        import warp as wp

        if self.cfg.sim.whole_step_graph:
            try:
                whole = self._new_graph()
                with torch.cuda.graph(whole):
                    stream = wp.stream_from_torch(torch.cuda.current_stream(self.device))
                    wp.capture_begin(stream=stream, external=True)
                    self.sim.capture_stream = stream
                    try:
                        self._step_body()
                    finally:
                        self.sim.capture_stream = None
                        self._warp_capture = wp.capture_end(stream=stream)
                self._step_graphs = [whole]
                self.step_graph_mode = "whole step"
                return
            except Exception as error:
                warnings.warn(f"whole-step CUDA graph failed ({error}); capturing around the physics instead")
        try:
            pre = self._new_graph()
            with torch.cuda.graph(pre):
                self._pre_body()
            render_in_graph = self.cameras is None or self.cfg.sim.capture_render
            if render_in_graph:
                try:
                    post = self._new_graph()
                    with torch.cuda.graph(post):
                        self._post_body()
                    self._step_graphs = [pre, self._physics_body, post]
                    self.step_graph_mode = "torch graphs around the physics graph" + (
                        " (cameras rendered inside)" if self.cameras is not None else "")
                except Exception as error:
                    if self.cameras is None:
                        raise
                    warnings.warn(f"capturing the camera rendering in the step's CUDA graph failed ({error}); "
                                  f"rendering between graphs")
                    render_in_graph = False
            if not render_in_graph:
                before, after = self._new_graph(), self._new_graph()
                with torch.cuda.graph(before):
                    self._post_body_until_render()
                with torch.cuda.graph(after):
                    self._post_body_after_render()
                self._step_graphs = [pre, self._physics_body, before, self.cameras.render, after]
                self.step_graph_mode = "torch graphs around the physics graph and the camera rendering"
        except Exception as error:
            self._capture_step = False
            self.step_graph_mode = "eager"
            warnings.warn(f"CUDA graph capture of the step failed ({error}); stepping eagerly")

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
        overflowed = self.sim.buffer_overflow()  # read before resets clear the sticky bits
        self.compute_reward()
        # A sum is non-finite exactly when some element is (or, harmlessly, when finite values overflow float32).
        nonfinite = ~torch.isfinite(self.sim.qpos.sum(-1) + self.sim.qvel.sum(-1) + self.rew_buf)
        unstable = nonfinite | overflowed
        # Blown-up worlds end their episode as a truncation (the simulator's fault, not the policy's), reward 0.
        self.rew_buf.masked_fill_(unstable, 0.0)
        self.reset_buf &= ~unstable
        torch.logical_and(self.progress_buf >= self.max_episode_length, ~self.reset_buf, out=self.timeout_buf)
        if self.terrain is not None:  # a root at its level row's border ends the episode: it stays on its level
            self.timeout_buf |= self.terrain.off_patch() & ~self.reset_buf
        self.timeout_buf |= unstable
        self.reset_buf |= self.timeout_buf
        self._accumulate_reward_terms(unstable)
        self.reset_envs(self.reset_buf)
        self._step_unstable = (nonfinite, overflowed)

    def _post_physics_observations(self) -> None:
        if self.cameras is not None:
            self.cameras.update_stacks(self.reset_buf)
        self.compute_observations()
        obs_bad = ~torch.isfinite(self.obs_buf.sum(-1))
        torch.nan_to_num_(self.obs_buf, nan=0.0, posinf=0.0, neginf=0.0)
        nonfinite, overflowed = self._step_unstable
        self._unstable_counts += torch.stack([nonfinite | obs_bad, overflowed]).sum(-1)

    def reset_envs(self, env_ids: torch.Tensor) -> None:
        """Start new episodes in the given worlds (bool mask (N,) or indices) without touching the others."""
        mask = self._as_mask(env_ids)
        if self.terrain is not None:  # the curriculum reads where the episode ended, before the state is reset
            self.terrain.reset(mask, self.progress_buf > 0, self.reset_buf & ~self.timeout_buf)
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

    # -- helpers ---------------------------------------------------------------------------------------------------
    def _publish_observations(self) -> None:
        """`obs_buf` -> the returned obs dict: observation noise (when randomizing), clipping, the RL device."""
        if self.randomizer is not None:
            self.randomizer.noise_observations(self.obs_buf)
        self._obs_out = self._obs_dict()

    def _obs_dict(self) -> dict[str, torch.Tensor]:
        entries = self.cfg.env.observations
        if entries == ["state"]:
            obs = {"obs": torch.clamp(self.obs_buf, -self.clip_obs, self.clip_obs).to(self.rl_device)}
        else:
            parts = {key: self._observation_entry(entry) for key, entry in self._observation_keys().items()}
            obs = {"obs": next(iter(parts.values())) if len(parts) == 1 else parts}
        if self.num_states > 0:
            obs["states"] = torch.clamp(self.states_buf, -self.clip_obs, self.clip_obs).to(self.rl_device)
        return obs

    def _observation_keys(self) -> dict[str, str]:
        """obs-dict key -> `task.env.observations` entry."""
        from isaacgym_envs.cameras import observation_key

        entries = list(self.cfg.env.observations)
        return {observation_key(entry, entries): entry for entry in entries}

    def _observation_entry(self, entry: str) -> torch.Tensor:
        """One part of the policy's observation: the clipped state vector or a camera image (the renderer's own
        tensor, not a copy, on the simulation device; copied only when the RL device differs)."""
        if entry == "state":
            return torch.clamp(self.obs_buf, -self.clip_obs, self.clip_obs).to(self.rl_device)
        camera, _, modality = entry.partition("/")
        return self.cameras.observation(camera, modality).to(self.rl_device)

    def _observation_space(self) -> gymnasium.spaces.Space:
        """A Box for one observation entry, a Dict of them for several (rl_games reads both)."""
        if list(self.cfg.env.observations) == ["state"]:
            return self.state_observation_space
        spaces = {}
        for key, entry in self._observation_keys().items():
            if entry == "state":
                spaces[key] = self.state_observation_space
            else:
                spaces[key] = self.cameras.observation_space(*entry.partition("/")[::2])
        return next(iter(spaces.values())) if len(spaces) == 1 else gymnasium.spaces.Dict(spaces)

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
        return torch.rand(shape, device=self.device, generator=self.generator) * (high - low) + low

    def _accumulate_reward_terms(self, unstable: torch.Tensor) -> None:
        """Zero the terms of blown-up worlds (so they still sum to `rew_buf`) and add each term's batch mean."""
        if not self.reward_terms:
            self._term_steps += 1
            return
        names = list(self.reward_terms)
        terms = torch.stack(list(self.reward_terms.values())).float().masked_fill_(unstable, 0.0)  # (T, N)
        self.reward_terms = dict(zip(names, terms.unbind(0)))
        if names != self._term_names:  # allocated during the eager warm-up steps, before any capture
            self._term_names = names
            self._term_sums = torch.zeros(len(names), device=self.device)
        self._term_sums += terms.mean(-1)
        self._term_steps += 1

    def pop_log_scalars(self) -> dict[str, float]:
        """Per-step mean of each reward term and the `health/*` counts since the last call (call once per epoch).

        Raises SimulationUnstable when more than `sim.max_unstable_fraction` of world-steps blew up or overflowed.
        """
        scalars = self._pop_health()
        if self.randomizer is not None:
            scalars.update(self.randomizer.log_scalars())
        if self.terrain is not None:
            scalars.update(self.terrain.log_scalars())
        if not self._term_names:
            return scalars
        values = (self._term_sums / self._term_steps.clamp(min=1)).tolist()
        self._term_sums.zero_()  # zeroed in place: a captured step graph writes into these
        self._term_steps.zero_()
        return {**{f"reward_terms/{k}": v for k, v in zip(self._term_names, values)}, **scalars}

    def _pop_health(self) -> dict[str, float]:
        steps = max(float(self._term_steps), 1.0)
        nonfinite, overflowed = self._unstable_counts.tolist()
        self._unstable_counts.zero_()
        self.unstable_totals = [self.unstable_totals[0] + nonfinite, self.unstable_totals[1] + overflowed]
        world_steps = steps * self.num_envs
        name = self.cfg.name
        sizes = self.sim.buffer_sizes
        for count, kind, knob in (
            (overflowed, "contact/constraint buffer overflow",
             f"raise task.sim.nconmax / task.sim.njmax (now {sizes.nconmax} / {sizes.njmax} per world)"),
            (nonfinite, "non-finite state, reward or observation",
             "lower task.sim.dt or raise task.sim.substeps, or check the task's action scaling"),
        ):
            if count:
                print(f"warning: {name}: reset {count} worlds for {kind} since the last epoch")
            if count / world_steps > self.max_unstable_fraction:
                raise SimulationUnstable(
                    f"{name}: {kind} in {count / world_steps:.2%} of world-steps over the last epoch "
                    f"(limit task.sim.max_unstable_fraction={self.max_unstable_fraction}); {knob}"
                )
        return {"health/nonfinite_worlds": float(nonfinite), "health/overflow_worlds": float(overflowed)}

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

    def root_height(self) -> torch.Tensor:
        """(N,) m, the root's height above the ground under it: world z on flat ground, z minus the heightfield's
        height at the root's x, y on rough ground (`task.terrain`), so torso-height rewards and fall terminations
        mean the same on a hill. (Along world z; on a slope the ground is the plane z = 0.)"""
        if self.terrain is None:
            return self.root_pos_w[:, 2]
        return self.root_pos_w[:, 2] - self.terrain.ground_height()

    def joint_qpos_slice(self, joint_names: list[str]) -> slice:
        """The contiguous qpos columns of 1-DoF joints `joint_names`, in that order."""
        adr = [self.mj_model.jnt_qposadr[self._joint_id(name)] for name in joint_names]
        return self._contiguous(adr, "qpos", joint_names)

    def joint_qvel_slice(self, joint_names: list[str]) -> slice:
        adr = [self.mj_model.jnt_dofadr[self._joint_id(name)] for name in joint_names]
        return self._contiguous(adr, "qvel", joint_names)

    def bind_floating_base(self, root_joint: str, joint_names: list[str], start_height: float) -> None:
        """Named views of a robot on a free joint (Ant, Humanoid); N = num_envs, J = len(joint_names).

        Zero-copy views of the state: root_pos_w (N, 3) m, world frame; root_quat_w (N, 4) wxyz, body -> world;
        root_lin_vel_w (N, 3) m/s, world frame and root_ang_vel_b (N, 3) rad/s, body frame (MuJoCo's free-joint
        convention); dof_pos (N, J) rad and dof_vel (N, J) rad/s. Constants: dof_lower / dof_upper (J,) joint
        limits, default_dof_pos (J,) zero clamped into them, and the episode start pose start_pos_w (N, 3) /
        start_quat_w (N, 4) (upright, torso at `start_height`), used by `reset_floating_base`.
        """
        qpos, qvel, dev, n = self.sim.qpos, self.sim.qvel, self.device, self.num_envs
        root = self.mj_model.jnt_qposadr[self._joint_id(root_joint)]
        root_dof = self.mj_model.jnt_dofadr[self._joint_id(root_joint)]
        self.root_pos_w = qpos[:, root:root + 3]
        self.root_quat_w = qpos[:, root + 3:root + 7]
        self.root_lin_vel_w = qvel[:, root_dof:root_dof + 3]
        self.root_ang_vel_b = qvel[:, root_dof + 3:root_dof + 6]
        self.dof_pos = qpos[:, self.joint_qpos_slice(joint_names)]
        self.dof_vel = qvel[:, self.joint_qvel_slice(joint_names)]
        limits = torch.tensor(self.mj_model.jnt_range[[self._joint_id(name) for name in joint_names]],
                              dtype=torch.float32, device=dev)
        self.dof_lower, self.dof_upper = limits[:, 0], limits[:, 1]
        self.default_dof_pos = torch.zeros(len(joint_names), device=dev).clamp(self.dof_lower, self.dof_upper)
        self.start_pos_w = torch.tensor([0.0, 0.0, start_height], device=dev).expand(n, 3)
        if self.terrain is not None:  # each world's tile centre, `start_height` above its ground (updated on reset)
            self.terrain.set_start_height(start_height)
            self.start_pos_w = self.terrain.start_pos_w
        self.start_quat_w = torch.tensor([1.0, 0.0, 0.0, 0.0], device=dev).expand(n, 4)

    def reset_floating_base(self, env_mask: torch.Tensor, position_noise: float, velocity_noise: float) -> None:
        """In the worlds where `env_mask` (N,) is True: the root at the start pose and at rest, the joints at
        default_dof_pos + U(-position_noise, position_noise) (clamped to the limits) moving at
        U(-velocity_noise, velocity_noise). Masked writes, so the step never waits on the host."""
        n, dof = self.num_envs, self.dof_pos.shape[1]
        mask = env_mask.unsqueeze(-1)
        noise = self.uniform(-position_noise, position_noise, (n, dof))
        dof_pos = torch.clamp(self.default_dof_pos + noise, self.dof_lower, self.dof_upper)
        dof_vel = self.uniform(-velocity_noise, velocity_noise, (n, dof))
        self.root_pos_w.copy_(torch.where(mask, self.start_pos_w, self.root_pos_w))
        self.root_quat_w.copy_(torch.where(mask, self.start_quat_w, self.root_quat_w))
        self.root_lin_vel_w.masked_fill_(mask, 0.0)
        self.root_ang_vel_b.masked_fill_(mask, 0.0)
        self.dof_pos.copy_(torch.where(mask, dof_pos, self.dof_pos))
        self.dof_vel.copy_(torch.where(mask, dof_vel, self.dof_vel))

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
        return object_id(self.mj_model, "joint", name, f"{type(self).__name__} joint", self.cfg.name, ValueError)

    @staticmethod
    def _contiguous(adr: list[int], what: str, names: list[str]) -> slice:
        if list(adr) != list(range(adr[0], adr[0] + len(adr))):
            raise ValueError(f"joints {names} are not contiguous in {what}: {adr}")
        return slice(int(adr[0]), int(adr[0]) + len(adr))

    def close(self) -> None:
        """Release the simulation's device memory; the task is unusable afterwards."""
        if getattr(self, "cameras", None) is not None:
            self.cameras.close()
            self.cameras = None
        if getattr(self, "sim", None) is not None:
            self.sim.close()
            self.sim = None
