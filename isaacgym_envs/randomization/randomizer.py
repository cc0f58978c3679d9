"""The plan: the randomizations `task.randomization` turns on, built once per task and run at fixed points of
`VecTask`:

    reset_envs -> `reset(mask)`        slopes and physics drawn on reset, camera and visual jitter, push timers, the
                                       action history of those worlds
    _pre_body  -> `pre_step(actions)`  interval resampling, pushes, action latency and noise; returns applied actions
    _post_body -> `noise_observations(obs_buf)`  additive gaussian noise on the returned observations only
    pop_log_scalars -> `log_scalars()`  `randomization/<param>_mean|min|max` of the drawn factors / offsets

All draws come from one `Sampler` on the task's seeded generator, in the order of the calls below: reordering them
changes every same-seed run.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import mujoco
import torch

from isaacgym_envs.config import RandomizationConfig, TaskConfig
from isaacgym_envs.randomization.perturbations import ActionPerturbation, ObservationNoise, Pushes
from isaacgym_envs.randomization.physics import PhysicsRandomization
from isaacgym_envs.randomization.sampler import Sampler
from isaacgym_envs.randomization.slopes import Slopes, has_slopes
from isaacgym_envs.randomization.visual import (
    CameraJitter,
    VisualJitter,
    camera_fields,
    jittered_cameras,
    randomizes_visuals,
)

if TYPE_CHECKING:
    from isaacgym_envs.cameras import CameraSensors
    from isaacgym_envs.sim import Simulation


class Randomizer:
    """Applies `cfg.randomization` to one batched simulation, built after `sim` (whose model was batched with
    `physics.batch_sizes`) and `cameras` (None without cameras; its render model batched with
    `visual.render_batch_sizes`).

    obs_slices / num_obs: the named columns and width of the observations (observation noise); num_actions and
    clip_actions: the action spec (latency, noise); push_body: the id of `push.body` (None: it is empty, push the
    first body below the world). Parts that are off are None: slopes, pushes, camera, visual.
    """

    def __init__(self, cfg: TaskConfig, sim: Simulation, mj_model: mujoco.MjModel, num_envs: int,
                 device: torch.device, generator: torch.Generator, *, obs_slices: Mapping[str, slice], num_obs: int,
                 num_actions: int, clip_actions: float, push_body: int | None = None,
                 cameras: CameraSensors | None = None) -> None:
        self.cfg: RandomizationConfig = cfg.randomization
        self.sampler = Sampler(generator, device)
        self.physics = PhysicsRandomization(self.cfg, sim, mj_model, num_envs, self.sampler)
        push = self.cfg.push
        self.pushes = Pushes(push, sim.xfrc_applied, 1 if push_body is None else push_body, num_envs,
                             self.sampler) if push.enabled else None
        self.slopes: Slopes | None = None  # flat ground
        if has_slopes(self.cfg):
            gravity = self.physics.param("gravity")
            self.slopes = Slopes(self.cfg.terrain, sim.model_field("gravity"), num_envs, self.sampler,
                                 None if gravity is None else gravity.drawn)
            if gravity is not None:  # its offsets add to each world's tilted gravity
                gravity.nominal = self.slopes.nominal
                gravity.every_element = True
        self.actions = ActionPerturbation(self.cfg.action_latency, self.cfg.action_noise_std, num_envs, num_actions,
                                          clip_actions, self.sampler)
        self.observation_noise = ObservationNoise(self.cfg.observation_noise, obs_slices, num_obs, self.sampler)
        ids = jittered_cameras(cfg, mj_model)
        self.camera = CameraJitter(self.cfg.camera, sim, ids, num_envs, self.sampler) \
            if ids and camera_fields(cfg, mj_model) else None
        self.visual = VisualJitter(cfg, mj_model, cameras, num_envs, self.sampler) if randomizes_visuals(cfg) else None

    def reset(self, mask: torch.Tensor) -> None:
        """New episodes in the worlds where `mask` (N,) is True: redraw on-reset parameters, clear pushes and the
        action history (the first `action_latency` applied actions of an episode are zero)."""
        if self.slopes is not None:
            self.slopes.reset(mask)
        self.physics.reset(mask)
        if self.camera is not None:
            self.camera.resample(mask, "reset")
        if self.visual is not None:
            self.visual.resample(mask, "reset")
        if self.pushes is not None:
            self.pushes.reset(mask)
        self.actions.reset(mask)

    def pre_step(self, actions: torch.Tensor) -> torch.Tensor:
        """Before the physics: interval resampling and pushes; returns the actions to apply (N, num_actions):
        the policy's actions of `action_latency` steps ago, plus noise, clipped again."""
        self.sampler.step_count += 1
        self.physics.step()
        for jitter in (self.camera, self.visual):
            if jitter is not None:
                due = jitter.due()
                if due is not None:
                    jitter.resample(due, "interval")
        if self.pushes is not None:
            self.pushes.step()
        return self.actions.apply(actions)

    def state(self) -> dict[str, torch.Tensor]:
        """For a checkpoint: the control steps so far, which set the schedules' widening and the interval draws."""
        return {"step_count": self.sampler.step_count.clone()}

    def load_state(self, state: dict[str, torch.Tensor]) -> None:
        self.sampler.step_count.copy_(state["step_count"].to(self.sampler.step_count))

    def noise_observations(self, obs: torch.Tensor) -> None:
        """Add N(0, std) per column to `obs` (N, num_obs) in place; the simulator state is untouched."""
        self.observation_noise.apply(obs)

    def log_scalars(self) -> dict[str, float]:
        """`randomization/<param>_mean|min|max` of the drawn factors (scaling) or offsets (additive) over worlds and
        randomized elements, and `randomization/pushes` started since the last call (host sync: once per epoch)."""
        named = self.physics.log_stats()
        for part in (self.camera, self.visual, self.slopes):
            if part is not None:
                named += part.log_stats()
        scalars: dict[str, float] = {}
        if named:
            table = torch.stack([stat for _, stat in named]).tolist()
            for (name, _), (mean, low, high) in zip(named, table):
                scalars.update({f"randomization/{name}_mean": mean, f"randomization/{name}_min": low,
                                f"randomization/{name}_max": high})
        if self.pushes is not None:
            scalars["randomization/pushes"] = self.pushes.pop_count()
        return scalars
