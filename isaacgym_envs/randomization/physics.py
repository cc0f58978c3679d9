"""Per-world physics parameters (`task.randomization.physics`): which Model fields to batch, and the draws into them.

`batch_sizes(cfg, mj_model, num_worlds)` names the MuJoCo Warp Model fields to hold per world (only those the config
randomizes, so an unrandomized field costs nothing); `PhysicsRandomization` then draws per-world values into those
arrays in place (`torch.where(mask, sample, current)`).

`mjw.set_const` is not called: mass and inertia are scaled by the same factor (inertia is sum m r^2), and MuJoCo
Warp's kernels read body_mass, body_inertia, body_ipos and dof_armature directly each step. The derived
`body_invweight0` / `dof_invweight0` (used only to scale constraint softness) stay at their nominal values, as in
IsaacGym's and mjlab's mass randomization without set_const.
"""

from __future__ import annotations

import dataclasses
import difflib
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import torch

from isaacgym_envs.config import RandomizationConfig, RandomParamConfig, TaskConfig
from isaacgym_envs.randomization.restitution import interpolate, restitution_curve
from isaacgym_envs.randomization.sampler import Sampler
from isaacgym_envs.randomization.slopes import has_slopes
from isaacgym_envs.randomization.visual import camera_fields
from isaacgym_envs.utils.errors import ConfigError

if TYPE_CHECKING:
    from isaacgym_envs.sim import Simulation

# Named parameter -> the Model fields it batches. "gravity" is `opt.gravity` (see Simulation.model_field).
NAMED_PARAMS: dict[str, tuple[str, ...]] = {
    "friction": ("geom_friction",),
    "mass": ("body_mass", "body_inertia"),
    "com": ("body_ipos",),
    "damping": ("dof_damping",),
    "armature": ("dof_armature",),
    "actuator_gain": ("actuator_gainprm", "actuator_biasprm"),
    "gravity": ("gravity",),
    "restitution": ("geom_solref",),
}
_ADDITIVE_ONLY = ("com", "gravity")  # an offset in metres or m/s^2; scaling a zero nominal would do nothing
_POSITIVE = ("friction", "mass")  # must stay > 0 everywhere
_NON_NEGATIVE = ("damping", "armature")  # must stay >= 0 everywhere


def _model_specs() -> dict[str, tuple]:
    """Model field name -> its array spec shape (the first entry '*' means batchable)."""
    from isaacgym_envs.sim.warp import mjw  # MuJoCo Warp's Model schema; a MuJoCo C run that never asks skips Warp

    return {f.name: tuple(getattr(f.type, "shape", ())) for f in dataclasses.fields(mjw.Model)}


def _key(name: str) -> str:
    return f"task.randomization.physics.{name}"


def batch_sizes(cfg: TaskConfig, mj_model: mujoco.MjModel, num_worlds: int) -> dict[str, int]:
    """The Model fields to batch for `cfg.randomization` (empty when randomization is off): the physics parameters',
    the jittered cameras' (`visual.camera_fields`) and gravity for slopes. Validates the names and the ranges
    against the model, raising ConfigError with one line naming the parameter."""
    if not cfg.randomize:
        return {}
    specs = _model_specs()
    sizes: dict[str, int] = {field: num_worlds for field in camera_fields(cfg, mj_model)}
    if has_slopes(cfg.randomization):
        sizes["gravity"] = num_worlds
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
    if name == "restitution":
        return  # its range was checked with the config (a coefficient in [0, 1))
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
        if name in _POSITIVE:  # a massless body (ShadowHand's static floor0) stays 0 whatever the factor: harmless
            nominal = nominal[nominal > 0]
            if nominal.size == 0:
                return
        worst = low * (nominal.min() if low >= 0 else nominal.max())
    elif param.operation == "absolute":
        worst = low
    else:
        worst = nominal.min() + low
    strict = name in _POSITIVE
    if (strict and worst <= 0) or (not strict and worst < 0):
        bound = "> 0" if strict else ">= 0"
        raise ConfigError(f"{_key(name)}.range={param.range} ({param.operation}) is not allowed: it makes {name} "
                          f"{worst:.4g} for some element; every value must stay {bound}")


@dataclass
class PhysicsParam:
    """One randomized physics parameter: the per-world target view, its nominal value and the drawn values."""

    name: str
    cfg: RandomParamConfig
    target: torch.Tensor  # (N, *shape) view into the batched Model array
    nominal: torch.Tensor  # (*shape,) the model's value
    elements: torch.Tensor  # (*shape,) bool: which entries are randomized (others keep the nominal value)
    drawn: torch.Tensor  # (N, *shape) the last drawn factor (scaling) or offset (additive), for logging
    every_element: bool  # elements is all True: no per-element masking needed

    table: tuple[torch.Tensor, torch.Tensor] | None = None  # restitution: (restitutions, damping ratios)

    def value(self, sample: torch.Tensor) -> torch.Tensor:
        if self.table is not None:
            return interpolate(sample, *self.table)
        if self.cfg.operation == "absolute":
            new = sample
        else:
            new = self.nominal * sample if self.cfg.operation == "scaling" else self.nominal + sample
        return new if self.every_element else torch.where(self.elements, new, self.nominal)

    def ratio_to_nominal(self, sample: torch.Tensor, value: torch.Tensor) -> torch.Tensor:
        """value / nominal (1 where the nominal is 0 or the element is not randomized); for scaling: the sample."""
        if self.cfg.operation == "scaling":
            return torch.where(self.elements & (self.nominal != 0), sample, 1.0)
        nonzero = self.nominal != 0
        return torch.where(nonzero, value / torch.where(nonzero, self.nominal, 1.0), 1.0)


class PhysicsRandomization:
    """The enabled `physics` entries of `cfg`, drawn into `sim`'s batched Model fields (built with `batch_sizes`):
    on each world's reset, or for every world every `resample_interval` control steps. `params` in config order."""

    def __init__(self, cfg: RandomizationConfig, sim: Simulation, mj_model: mujoco.MjModel, num_envs: int,
                 sampler: Sampler) -> None:
        self.sampler = sampler
        self.num_envs = num_envs
        self._mass_inertia: tuple[torch.Tensor, torch.Tensor] | None = None  # (target, nominal) scaled with mass
        self._servo_bias: tuple[torch.Tensor, torch.Tensor] | None = None  # (target, nominal) of biasprm[:, 1]
        self.params: list[PhysicsParam] = []
        for name, param in active_physics(cfg).items():
            self.params.append(self._param(name, param, sim, mj_model, num_envs, sampler.device))

    def _param(self, name: str, param: RandomParamConfig, sim: Simulation, m: mujoco.MjModel, n: int,
               dev: torch.device) -> PhysicsParam:
        table = None
        if name == "friction":
            target = sim.model_field("geom_friction")[..., 0]
        elif name == "actuator_gain":
            target = sim.model_field("actuator_gainprm")[..., 0]
            if m.actuator_biasprm[:, 1].any():  # position servos: bias -kp x length scales with the gain kp
                bias = sim.model_field("actuator_biasprm")[..., 1]
                self._servo_bias = (bias, bias[0].clone())
        elif name == "restitution":
            target = sim.model_field("geom_solref")[..., 1]  # damping ratio (positive: time constant, ratio)
            table = restitution_curve(param, m, dev)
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
        identity = {"scaling": 1.0, "additive": 0.0}.get(param.operation, param.range[0])
        drawn = torch.full((n, *nominal.shape), identity, device=dev)
        return PhysicsParam(name, param, target, nominal, elements, drawn, bool(elements.all()), table)

    def param(self, name: str) -> PhysicsParam | None:
        """The enabled parameter `name`, or None."""
        return next((p for p in self.params if p.name == name), None)

    def resample(self, p: PhysicsParam, mask: torch.Tensor) -> None:
        """Draw new values of `p` for the worlds where `mask` (N,) is True; the others keep theirs.

        Runs every control step for on-reset parameters (masked, so the step never waits on the host): the
        `where(..., out=x)` writes in place, saving a copy kernel each.
        """
        sample = self.sampler.draw(p.cfg, tuple(p.drawn.shape))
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

    def reset(self, mask: torch.Tensor) -> None:
        """Redraw the on-reset parameters in the worlds where `mask` (N,) is True."""
        for p in self.params:
            if p.cfg.resample_interval == 0:
                self.resample(p, mask)

    def step(self) -> None:
        """Redraw, in every world, the interval parameters due at the sampler's step count."""
        for p in self.params:
            if p.cfg.resample_interval > 0:
                due = (self.sampler.step_count % p.cfg.resample_interval == 0).expand(self.num_envs)
                self.resample(p, due)

    def log_stats(self) -> list[tuple[str, torch.Tensor]]:
        """(name, [mean, min, max]) of each parameter's drawn factors or offsets over worlds and randomized
        elements."""
        out = []
        for p in self.params:
            values = p.drawn[:, p.elements]
            out.append((p.name, torch.stack([values.mean(), values.min(), values.max()])))
        return out
