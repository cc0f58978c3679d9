"""Domain randomization on the device, per world: physics parameters, pushes, observation and action noise, latency.

`batch_sizes(cfg, mj_model, num_worlds)` names the MuJoCo Warp Model fields to hold per world (only those the config
randomizes, so an unrandomized field costs nothing); `Randomizer` then draws per-world values into those arrays in
place (`torch.where(mask, sample, current)`) at fixed points of `VecTask`:

    reset_envs -> `reset(mask)`        physics parameters drawn on reset, push timers, latency buffers of those worlds
    _pre_body  -> `pre_step(actions)`  interval resampling, pushes, action latency and noise; returns applied actions
    _post_body -> `noise_observations(obs_buf)`  additive gaussian noise on the returned observations only
    pop_log_scalars -> `log_scalars()`  `randomization/<param>_mean|min|max` of the drawn factors / offsets

Everything in the step is tensor work on the task's seeded generator (no host sync, CUDA-graph safe).

`mjw.set_const` is not called: mass and inertia are scaled by the same factor (inertia is sum m r^2), and MuJoCo
Warp's kernels read body_mass, body_inertia, body_ipos and dof_armature directly each step. The derived
`body_invweight0` / `dof_invweight0` (used only to scale constraint softness) stay at their nominal values, as in
IsaacGym's and mjlab's mass randomization without set_const.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import torch

from isaacgym_envs.config import RandomizationConfig, RandomParamConfig, TaskConfig
from isaacgym_envs.simulation import (
    mjw,  # MuJoCo Warp, imported after Warp's quiet initialisation
)
from isaacgym_envs.utils.errors import ConfigError

if TYPE_CHECKING:
    from isaacgym_envs.tasks.base.vec_task import VecTask

# Named parameter -> the Model fields it batches. "gravity" is `opt.gravity` (see Simulation.model_field).
NAMED_PARAMS: dict[str, tuple[str, ...]] = {
    "friction": ("geom_friction",),
    "mass": ("body_mass", "body_inertia"),
    "com": ("body_ipos",),
    "damping": ("dof_damping",),
    "armature": ("dof_armature",),
    "actuator_gain": ("actuator_gainprm", "actuator_biasprm"),
    "gravity": ("gravity",),
}
_ADDITIVE_ONLY = ("com", "gravity")  # an offset in metres or m/s^2; scaling a zero nominal would do nothing
_POSITIVE = ("friction", "mass")  # must stay > 0 everywhere
_NON_NEGATIVE = ("damping", "armature")  # must stay >= 0 everywhere


def _model_specs() -> dict[str, tuple]:
    """Model field name -> its array spec shape (the first entry '*' means batchable)."""
    return {f.name: tuple(getattr(f.type, "shape", ())) for f in dataclasses.fields(mjw.Model)}


def _key(name: str) -> str:
    return f"task.randomization.physics.{name}"


def batch_sizes(cfg: TaskConfig, mj_model: mujoco.MjModel, num_worlds: int) -> dict[str, int]:
    """The Model fields to batch for `cfg.randomization` (empty when randomization is off); validates the names
    and the ranges against the model, raising ConfigError with one line naming the parameter."""
    if not cfg.randomize:
        return {}
    specs = _model_specs()
    sizes: dict[str, int] = {}
    for name, param in active_physics(cfg.randomization).items():
        if name in NAMED_PARAMS:
            fields = NAMED_PARAMS[name]
            if name == "actuator_gain" and not mj_model.actuator_biasprm[:, 1].any():
                fields = fields[:1]  # no position servos: the bias stays shared
            _check_named(name, param, mj_model)
        elif name in specs:
            if not specs[name] or specs[name][0] != "*":
                raise ConfigError(f"{_key(name)}: Model field {name!r} cannot be batched per world (its MuJoCo "
                                  f"Warp spec {specs[name]} has no leading '*')")
            fields = (name,)
        else:
            batchable = [k for k, spec in specs.items() if spec and spec[0] == "*"]
            hint = difflib.get_close_matches(name, [*NAMED_PARAMS, *batchable], n=1)
            suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
            raise ConfigError(f"{_key(name)}: unknown parameter.{suggestion} Allowed: {', '.join(NAMED_PARAMS)}, "
                              f"or a batchable MuJoCo Warp Model field")
        sizes.update({field: num_worlds for field in fields})
    return sizes


def active_physics(cfg: RandomizationConfig) -> dict[str, RandomParamConfig]:
    """The physics parameters with `enabled: true`, in config order."""
    return {name: param for name, param in cfg.physics.items() if param.enabled}


def _check_named(name: str, param: RandomParamConfig, mj_model: mujoco.MjModel) -> None:
    low = param.range[0]
    if name in _ADDITIVE_ONLY and param.operation != "additive":
        raise ConfigError(f"{_key(name)}.operation={param.operation!r} is not allowed: {name} is an offset, "
                          f"use additive")
    if name not in _POSITIVE + _NON_NEGATIVE:
        return
    nominal = {"friction": mj_model.geom_friction[:, 0], "mass": mj_model.body_mass[1:],
               "damping": mj_model.dof_damping, "armature": mj_model.dof_armature}[name]
    if nominal.size == 0:
        return
    if param.operation == "scaling":  # the smallest value the range can produce over the model's elements
        worst = low * (nominal.min() if low >= 0 else nominal.max())
    else:
        worst = nominal.min() + low
    strict = name in _POSITIVE
    if (strict and worst <= 0) or (not strict and worst < 0):
        bound = "> 0" if strict else ">= 0"
        raise ConfigError(f"{_key(name)}.range={param.range} ({param.operation}) is not allowed: it makes {name} "
                          f"{worst:.4g} for some element; every value must stay {bound}")


@dataclass
class _Physics:
    """One randomized physics parameter: the per-world target view, its nominal value and the drawn values."""

    name: str
    cfg: RandomParamConfig
    target: torch.Tensor  # (N, *shape) view into the batched Model array
    nominal: torch.Tensor  # (*shape,) the model's value
    elements: torch.Tensor  # (*shape,) bool: which entries are randomized (others keep the nominal value)
    drawn: torch.Tensor  # (N, *shape) the last drawn factor (scaling) or offset (additive), for logging
    every_element: bool  # elements is all True: no per-element masking needed

    def value(self, sample: torch.Tensor) -> torch.Tensor:
        new = self.nominal * sample if self.cfg.operation == "scaling" else self.nominal + sample
        return new if self.every_element else torch.where(self.elements, new, self.nominal)

    def ratio_to_nominal(self, sample: torch.Tensor, value: torch.Tensor) -> torch.Tensor:
        """value / nominal (1 where the nominal is 0 or the element is not randomized); for scaling: the sample."""
        if self.cfg.operation == "scaling":
            return torch.where(self.elements & (self.nominal != 0), sample, 1.0)
        nonzero = self.nominal != 0
        return torch.where(nonzero, value / torch.where(nonzero, self.nominal, 1.0), 1.0)


class Randomizer:
    """Applies `task.cfg.randomization` to `task` (built after its `Simulation`, whose model was batched with
    `batch_sizes`). State tensors (N = num_envs): push_force (N, 3) N, push_left / push_since (N,) control steps,
    action_history (latency + 1, N, num_actions), step_count () control steps since construction."""

    def __init__(self, task: VecTask) -> None:
        self.cfg: RandomizationConfig = task.cfg.randomization
        self.task = task
        sim, m, n, dev = task.sim, task.mj_model, task.num_envs, task.device
        self.num_envs, self.device, self.generator = n, dev, task.generator
        self.step_count = torch.zeros((), dtype=torch.long, device=dev)
        self.physics: list[_Physics] = []
        self._mass_inertia: tuple[torch.Tensor, torch.Tensor] | None = None  # (target, nominal) scaled with mass
        self._servo_bias: tuple[torch.Tensor, torch.Tensor] | None = None  # (target, nominal) of biasprm[:, 1]
        for name, param in active_physics(self.cfg).items():
            self.physics.append(self._physics_param(name, param, sim, m, n, dev))

        push = self.cfg.push
        self.push_body = (task.body_id(push.body) if push.body else 1) if push.enabled else -1
        self._push_force_w = sim.xfrc_applied[:, max(self.push_body, 0), :3]  # (N, 3) view, N, world frame
        self.push_force = torch.zeros(n, 3, device=dev)
        self.push_left = torch.zeros(n, dtype=torch.long, device=dev)
        self.push_since = torch.zeros(n, dtype=torch.long, device=dev)
        self.push_count = torch.zeros((), dtype=torch.long, device=dev)  # pushes started since the last log

        k = self.cfg.action_latency
        self.action_history = torch.zeros(k + 1, n, task.num_actions, device=dev)
        self.obs_std = self._observation_std(task)  # (num_obs,) or None when there is no noise

    # -- construction ------------------------------------------------------------------------------------------------
    def _physics_param(self, name: str, param: RandomParamConfig, sim, m: mujoco.MjModel, n: int,
                       dev: torch.device) -> _Physics:
        if name == "friction":
            target = sim.model_field("geom_friction")[..., 0]
        elif name == "actuator_gain":
            target = sim.model_field("actuator_gainprm")[..., 0]
            if m.actuator_biasprm[:, 1].any():  # position servos: bias -kp x length scales with the gain kp
                bias = sim.model_field("actuator_biasprm")[..., 1]
                self._servo_bias = (bias, bias[0].clone())
        elif name in NAMED_PARAMS:
            target = sim.model_field(NAMED_PARAMS[name][0])
        else:
            target = sim.model_field(name)
        if target.shape[0] != n:
            raise ConfigError(f"{_key(name)}: the model field was not batched per world (shape {tuple(target.shape)})")
        nominal = target[0].clone()
        elements = torch.ones(nominal.shape, dtype=torch.bool, device=dev)
        if name in ("mass", "com"):
            elements[0] = False  # the world body
        elif name in ("damping", "armature"):
            joint_type = m.jnt_type[m.dof_jntid]
            hinge_or_slide = [int(t) in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE) for t in joint_type]
            elements.copy_(torch.as_tensor(hinge_or_slide, device=dev))
        if name == "mass":
            inertia = sim.model_field("body_inertia")
            self._mass_inertia = (inertia, inertia[0].clone())
        identity = 1.0 if param.operation == "scaling" else 0.0
        drawn = torch.full((n, *nominal.shape), identity, device=dev)
        return _Physics(name, param, target, nominal, elements, drawn, bool(elements.all()))

    @staticmethod
    def _observation_std(task: VecTask) -> torch.Tensor | None:
        noise = task.cfg.randomization.observation_noise
        std = torch.full((task.num_obs,), float(noise.std), device=task.device)
        slices = task.observation_slices()
        for term, value in noise.terms.items():
            if term not in slices:
                allowed = ", ".join(slices) if slices else "none (this task has no named observation terms: use "
                allowed += "" if slices else "observation_noise.std or observation_noise.ranges)"
                raise ConfigError(f"task.randomization.observation_noise.terms.{term}: unknown observation term; "
                                  f"allowed: {allowed}")
            std[slices[term]] += value
        for start, stop, value in noise.ranges:
            if stop > task.num_obs:
                raise ConfigError(f"task.randomization.observation_noise.ranges entry {[start, stop, value]}: stop "
                                  f"must be <= {task.num_obs} (the observation size)")
            std[int(start):int(stop)] += value
        return std if bool((std > 0).any()) else None

    # -- drawing -----------------------------------------------------------------------------------------------------
    def _range(self, param: RandomParamConfig) -> tuple[float | torch.Tensor, float | torch.Tensor]:
        """The current [low, high]: the full range, or during `schedule_steps` a linear widening from nominal."""
        low, high = param.range
        if param.schedule_steps <= 0:
            return low, high
        identity = 1.0 if param.operation == "scaling" else 0.0
        progress = (self.step_count.float() / param.schedule_steps).clamp(max=1.0)
        return identity + progress * (low - identity), identity + progress * (high - identity)

    def _draw(self, param: RandomParamConfig, shape: tuple[int, ...]) -> torch.Tensor:
        low, high = self._range(param)
        if param.distribution == "uniform" and isinstance(low, float):  # one kernel (this runs every step)
            return torch.empty(shape, device=self.device).uniform_(low, high, generator=self.generator)
        u = torch.rand(shape, device=self.device, generator=self.generator)
        if param.distribution == "uniform":
            return low + u * (high - low)
        if param.distribution == "loguniform":
            log_low = math.log(low) if isinstance(low, float) else torch.log(low)
            log_high = math.log(high) if isinstance(high, float) else torch.log(high)
            return torch.exp(log_low + u * (log_high - log_low))
        gauss = torch.randn(shape, device=self.device, generator=self.generator)
        return ((low + high) / 2 + gauss * (high - low) / 4).clamp(low, high)

    def _resample(self, p: _Physics, mask: torch.Tensor) -> None:
        """Draw new values of `p` for the worlds where `mask` (N,) is True; the others keep theirs.

        Runs every control step for on-reset parameters (masked, so the step never waits on the host): the
        `where(..., out=x)` writes in place, saving a copy kernel each.
        """
        sample = self._draw(p.cfg, tuple(p.drawn.shape))
        world = mask.view(-1, *([1] * (p.drawn.dim() - 1)))
        torch.where(world, sample, p.drawn, out=p.drawn)
        value = p.value(sample)
        if self._servo_bias is not None and p.name == "actuator_gain":
            bias, bias_nominal = self._servo_bias
            torch.where(world, bias_nominal * p.ratio_to_nominal(sample, value), bias, out=bias)
        if p.name == "mass":
            inertia, inertia_nominal = self._mass_inertia
            ratio = p.ratio_to_nominal(sample, value).unsqueeze(-1)
            torch.where(world.unsqueeze(-1), inertia_nominal * ratio, inertia, out=inertia)
        torch.where(world, value, p.target, out=p.target)

    # -- hooks called by VecTask -------------------------------------------------------------------------------------
    def reset(self, mask: torch.Tensor) -> None:
        """New episodes in the worlds where `mask` (N,) is True: redraw on-reset parameters, clear pushes and the
        action history (the first `action_latency` applied actions of an episode are zero)."""
        for p in self.physics:
            if p.cfg.resample_interval == 0:
                self._resample(p, mask)
        self.push_left.masked_fill_(mask, 0)
        self.push_since.masked_fill_(mask, 0)
        self.action_history.masked_fill_(mask.view(1, -1, 1), 0.0)

    def pre_step(self, actions: torch.Tensor) -> torch.Tensor:
        """Before the physics: interval resampling and pushes; returns the actions to apply (N, num_actions):
        the policy's actions of `action_latency` steps ago, plus noise, clipped again."""
        self.step_count += 1
        for p in self.physics:
            if p.cfg.resample_interval > 0:
                due = (self.step_count % p.cfg.resample_interval == 0).expand(self.num_envs)
                self._resample(p, due)
        if self.push_body >= 0:
            self._push()
        if self.cfg.action_latency > 0:
            self.action_history.copy_(torch.roll(self.action_history, 1, dims=0))
            self.action_history[0].copy_(actions)
            actions = self.action_history[-1]
        if self.cfg.action_noise_std > 0:
            noise = torch.randn(actions.shape, device=self.device, generator=self.generator)
            clip = self.task.clip_actions
            actions = torch.clamp(actions + self.cfg.action_noise_std * noise, -clip, clip)
        return actions

    def start_push(self, mask: torch.Tensor) -> None:
        """Start a push of random horizontal direction and magnitude in the worlds where `mask` (N,) is True."""
        low, high = self.cfg.push.force_range
        n = self.num_envs
        magnitude = torch.empty(n, device=self.device).uniform_(low, high, generator=self.generator)
        angle = torch.empty(n, device=self.device).uniform_(0.0, 2 * math.pi, generator=self.generator)
        force = torch.stack([magnitude * torch.cos(angle), magnitude * torch.sin(angle), torch.zeros_like(angle)], -1)
        torch.where(mask.unsqueeze(-1), force, self.push_force, out=self.push_force)
        self.push_left.masked_fill_(mask, self.cfg.push.duration)
        self.push_since.masked_fill_(mask, 0)
        self.push_count += mask.sum()

    def _push(self) -> None:
        due = (self.push_left == 0) & (self.push_since >= self.cfg.push.interval)
        self.start_push(due)
        active = self.push_left > 0
        self._push_force_w.copy_(torch.where(active.unsqueeze(-1), self.push_force, 0.0))
        self.push_left -= active.long()
        self.push_since += (~active).long()

    def noise_observations(self, obs: torch.Tensor) -> None:
        """Add N(0, std) per column to `obs` (N, num_obs) in place; the simulator state is untouched."""
        if self.obs_std is not None:
            noise = torch.randn(obs.shape, device=self.device, generator=self.generator)
            obs.addcmul_(noise, self.obs_std)

    def log_scalars(self) -> dict[str, float]:
        """`randomization/<param>_mean|min|max` of the drawn factors (scaling) or offsets (additive) over worlds and
        randomized elements, and `randomization/pushes` started since the last call (host sync: once per epoch)."""
        stats = []
        for p in self.physics:
            values = p.drawn[:, p.elements]
            stats.append(torch.stack([values.mean(), values.min(), values.max()]))
        scalars: dict[str, float] = {}
        if stats:
            table = torch.stack(stats).tolist()
            for p, (mean, low, high) in zip(self.physics, table):
                scalars.update({f"randomization/{p.name}_mean": mean, f"randomization/{p.name}_min": low,
                                f"randomization/{p.name}_max": high})
        if self.push_body >= 0:
            scalars["randomization/pushes"] = float(self.push_count)
            self.push_count.zero_()
        return scalars

