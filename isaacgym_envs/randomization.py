"""Domain randomization on the device, per world: physics parameters, pushes, observation and action noise, latency.

`batch_sizes(cfg, mj_model, num_worlds)` names the MuJoCo Warp Model fields to hold per world (only those the config
randomizes, so an unrandomized field costs nothing); `Randomizer` then draws per-world values into those arrays in
place (`torch.where(mask, sample, current)`) at fixed points of `VecTask`:

    reset_envs -> `reset(mask)`        physics parameters drawn on reset, push timers, latency buffers of those worlds
    _pre_body  -> `pre_step(actions)`  interval resampling, pushes, action latency and noise; returns applied actions
    _post_body -> `noise_observations(obs_buf)`  additive gaussian noise on the returned observations only
    pop_log_scalars -> `log_scalars()`  `randomization/<param>_mean|min|max` of the drawn factors / offsets

Everything in the step is tensor work on the task's seeded generator (no host sync, CUDA-graph safe).

Visual randomization (`task.randomization.visual`, camera tasks) writes into the batched renderer's model instead:
`render_batch_sizes` names its fields, batched in the MuJoCo Warp model the ray tracer reads (the simulation's own
on physics=warp; on physics=mujoco the render mirror's, so MuJoCo C's per-world MjModels are never copied for it).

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

from isaacgym_envs.config import RandomizationConfig, RandomParamConfig, TaskConfig, VisualRandomizationConfig
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.model_names import object_id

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
    "restitution": ("geom_solref",),
}
_ADDITIVE_ONLY = ("com", "gravity")  # an offset in metres or m/s^2; scaling a zero nominal would do nothing
_POSITIVE = ("friction", "mass")  # must stay > 0 everywhere
_NON_NEGATIVE = ("damping", "armature")  # must stay >= 0 everywhere


_BOUNCE_XML = """<mujoco><option timestep="{timestep}"/><worldbody>
<geom type="plane" size="1 1 0.1" solref="{timeconst} {ratio}" solimp="{solimp}"/>
<body pos="0 0 {start}"><freejoint/><geom type="sphere" size="0.05" mass="1" solref="{timeconst} {ratio}"
 solimp="{solimp}"/></body></worldbody></mujoco>"""


def _bounce(timestep: float, timeconst: float, solimp: str, ratio: float, drop: float = 0.3) -> float:
    """sqrt(apex after the first bounce / drop height) of a sphere dropped on a plane: the restitution MuJoCo gives."""
    model = mujoco.MjModel.from_xml_string(_BOUNCE_XML.format(timestep=timestep, timeconst=timeconst, ratio=ratio,
                                                              solimp=solimp, start=drop + 0.05))
    data = mujoco.MjData(model)
    touched, apex = False, 0.0
    for _ in range(int(4.0 / timestep)):
        mujoco.mj_step(model, data)
        touched |= data.ncon > 0
        if touched and data.ncon == 0:
            apex = max(apex, float(data.qpos[2]) - 0.05)
            if data.qvel[2] < 0:
                break
    return math.sqrt(max(apex, 0.0) / drop)


def restitution_table(timestep: float, timeconst: float, solimp: tuple[float, ...]) -> tuple[list[float],
                                                                                                list[float]]:
    """(restitutions ascending, damping ratios) that MuJoCo's contact gives at this timestep and solref time
    constant, measured by dropping a sphere (MuJoCo C, ~0.1 s once per task).

    A contact is a damped spring in the constraint's reference acceleration (solref = (timeconst, dampratio)); it
    leaves the surface once its force would pull, so the bounce is not the textbook exp(-zeta pi / sqrt(1 - zeta^2))
    and is measured instead. Damping ratios go down from 1 (critical: no bounce) only while the bounce rises
    smoothly and stays below 1: lower ratios make the contact too stiff for the timestep and it gains energy.
    """
    solimp_text = " ".join(f"{v:g}" for v in solimp)
    restitutions, ratios = [0.0], [1.0]
    for ratio in [1.0 - 0.025 * k for k in range(1, 40)]:
        e = _bounce(timestep, timeconst, solimp_text, ratio)
        if e == 0.0:  # still no bounce near critical damping
            continue
        rise = e - restitutions[-1]
        if rise <= 0.0 or e >= 0.98 or (len(restitutions) > 3 and rise > 3.0 * (restitutions[-1] - restitutions[-2])):
            break  # no longer smooth: the contact starts to gain energy
        restitutions.append(e)
        ratios.append(ratio)
    return restitutions, ratios


def interpolate(x: torch.Tensor, xs: torch.Tensor, ys: torch.Tensor) -> torch.Tensor:
    """Piecewise-linear y(x) through the points (xs ascending, ys), clamped at the ends."""
    i = torch.searchsorted(xs, x.contiguous()).clamp(1, xs.numel() - 1)
    x0, x1, y0, y1 = xs[i - 1], xs[i], ys[i - 1], ys[i]
    t = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0)
    return y0 + t * (y1 - y0)


def due_worlds(params: list[RandomParamConfig], step_count: torch.Tensor, like: torch.Tensor) -> torch.Tensor | None:
    """(N,) worlds (N = len(like)) whose interval-resampled `params` are due at `step_count`, or None if none of
    them resample on an interval."""
    intervals = [p.resample_interval for p in params if p.enabled and p.resample_interval > 0]
    if not intervals:
        return None
    due = torch.zeros((), dtype=torch.bool, device=like.device)
    for interval in intervals:
        due = due | (step_count % interval == 0)
    return due.expand(like.shape[0])


def redraw(randomizer: Randomizer, owner: object, cfg: object, names: tuple[str, ...], mask: torch.Tensor,
           which: str) -> bool:
    """Draw the `which` ("reset" or "interval") entries `names` of `cfg` anew into `owner`'s tensors of the same
    names, (N, ...), in the worlds where `mask` (N,) is True; whether any entry was drawn."""
    changed = False
    for name in names:
        param = getattr(cfg, name)
        if not param.enabled or (param.resample_interval > 0) != (which == "interval"):
            continue
        drawn = getattr(owner, name)
        sample = randomizer._draw(param, tuple(drawn.shape))
        torch.where(mask.view(-1, *([1] * (drawn.dim() - 1))), sample, drawn, out=drawn)
        changed = True
    return changed


def slope_gravity(gravity: torch.Tensor, slope: torch.Tensor, azimuth: torch.Tensor) -> torch.Tensor:
    """(N, 3) gravity of worlds on a slope of `slope` (N,) rad falling toward `azimuth` (N,) rad in the ground plane:
    the nominal `gravity` (3,) magnitude, tilted from -z by the slope angle toward the downhill direction."""
    magnitude = torch.linalg.vector_norm(gravity)
    sin = torch.sin(slope) * magnitude
    return torch.stack([sin * torch.cos(azimuth), sin * torch.sin(azimuth), -torch.cos(slope) * magnitude], -1)


def has_slopes(cfg: RandomizationConfig) -> bool:
    return cfg.terrain.slope_deg[1] > 0.0


def _model_specs() -> dict[str, tuple]:
    """Model field name -> its array spec shape (the first entry '*' means batchable)."""
    from isaacgym_envs.sim.warp import mjw  # MuJoCo Warp's Model schema; a MuJoCo C run that never asks skips Warp

    return {f.name: tuple(getattr(f.type, "shape", ())) for f in dataclasses.fields(mjw.Model)}


def _key(name: str) -> str:
    return f"task.randomization.physics.{name}"


def batch_sizes(cfg: TaskConfig, mj_model: mujoco.MjModel, num_worlds: int) -> dict[str, int]:
    """The Model fields to batch for `cfg.randomization` (empty when randomization is off); validates the names
    and the ranges against the model, raising ConfigError with one line naming the parameter."""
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


# Camera fields batched for camera jitter: pose relative to the parent body (fixed / targeting cameras) and the
# qpos0 offsets tracking cameras use instead, and the field of view.
CAMERA_POSE_FIELDS = ("cam_pos", "cam_quat", "cam_pos0", "cam_poscom0", "cam_mat0")


def jittered_cameras(cfg: TaskConfig, mj_model: mujoco.MjModel) -> list[int]:
    """Model ids of the cameras `task.randomization.camera` jitters (empty when it is off); validates the names."""
    camera_cfg = cfg.randomization.camera
    if not (cfg.randomize and camera_cfg.enabled):
        return []
    configured = [cam.name for cam in cfg.env.cameras]
    if not configured:
        raise ConfigError("task.randomization.camera.enabled=true but task.env.cameras is empty: nothing to jitter")
    for name in camera_cfg.cameras:
        if name not in configured:
            raise ConfigError(f"task.randomization.camera.cameras: {name!r} is not in task.env.cameras; allowed: "
                              f"{', '.join(configured)}")
    names = list(camera_cfg.cameras) or configured
    return [object_id(mj_model, "camera", name, "task.randomization.camera.cameras", cfg.name) for name in names]


def camera_fields(cfg: TaskConfig, mj_model: mujoco.MjModel) -> tuple[str, ...]:
    if not jittered_cameras(cfg, mj_model):
        return ()
    camera_cfg = cfg.randomization.camera
    fields: tuple[str, ...] = ()
    if camera_cfg.position.enabled or camera_cfg.rotation.enabled:
        fields += CAMERA_POSE_FIELDS
    if camera_cfg.fovy.enabled:
        fields += ("cam_fovy",)
    return fields


def randomizes_fovy(cfg: TaskConfig) -> bool:
    """Whether each world gets its own field of view (the renderer then computes its rays per world)."""
    camera_cfg = cfg.randomization.camera
    return bool(cfg.randomize and camera_cfg.enabled and camera_cfg.fovy.enabled and cfg.env.cameras)


def _quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product of wxyz quaternions (..., 4)."""
    aw, ax, ay, az = a.unbind(-1)
    bw, bx, by, bz = b.unbind(-1)
    return torch.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                        aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], -1)


def _quat_from_rotvec(rotvec: torch.Tensor) -> torch.Tensor:
    """wxyz quaternion (..., 4) of the rotation vector (..., 3) (radians)."""
    angle = torch.linalg.vector_norm(rotvec, dim=-1, keepdim=True)
    half = 0.5 * angle
    scale = torch.where(angle > 1e-9, torch.sin(half) / angle.clamp(min=1e-9), 0.5)
    return torch.cat([torch.cos(half), rotvec * scale], -1)


def _quat_to_mat(q: torch.Tensor) -> torch.Tensor:
    w, x, y, z = q.unbind(-1)
    return torch.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1).unflatten(-1, (3, 3))


class _CameraJitter:
    """Per-world offsets of the jittered cameras' position (m), orientation (rad, a rotation vector in the
    camera's frame) and field of view (degrees), written into the batched Model's camera fields."""

    def __init__(self, randomizer: Randomizer, task: VecTask, ids: list[int]) -> None:
        self.r = randomizer
        self.cfg = task.cfg.randomization.camera
        sim, n, dev = task.sim, task.num_envs, task.device
        self.ids = torch.as_tensor(ids, device=dev)
        k = len(ids)
        self.targets: dict[str, torch.Tensor] = {}
        self.nominal: dict[str, torch.Tensor] = {}
        fields = CAMERA_POSE_FIELDS if (self.cfg.position.enabled or self.cfg.rotation.enabled) else ()
        if self.cfg.fovy.enabled:
            fields += ("cam_fovy",)
        for name in fields:
            target = sim.model_field(name)
            if target.shape[0] != n:
                raise ConfigError(f"task.randomization.camera: the model field {name} was not batched per world")
            self.targets[name] = target
            self.nominal[name] = target[0, self.ids].clone()
        self.position = torch.zeros(n, k, 3, device=dev)  # drawn offsets, for logging
        self.rotation = torch.zeros(n, k, 3, device=dev)
        self.fovy = torch.zeros(n, k, device=dev)

    def resample(self, mask: torch.Tensor, which: str) -> None:
        """Draw the `which` ("reset" or "interval") parameters anew in the worlds where `mask` (N,) is True."""
        if redraw(self.r, self, self.cfg, ("position", "rotation", "fovy"), mask, which):
            self._write(mask)

    def due(self) -> torch.Tensor | None:
        """(N,) worlds whose interval-resampled parameters are due this step, or None if none resample so."""
        return due_worlds([getattr(self.cfg, name) for name in ("position", "rotation", "fovy")],
                          self.r.step_count, self.position)

    def _write(self, mask: torch.Tensor) -> None:
        world = mask.view(-1, 1, 1)
        ids = self.ids
        if "cam_pos" in self.targets:
            rot = _quat_from_rotvec(torch.deg2rad(self.rotation))  # (N, k, 4) in the camera's own frame
            for name in ("cam_pos", "cam_pos0", "cam_poscom0"):
                value = self.nominal[name] + self.position
                target = self.targets[name]
                target[:, ids] = torch.where(world, value, target[:, ids])
            quat = _quat_mul(self.nominal["cam_quat"].expand_as(rot), rot)
            target = self.targets["cam_quat"]
            target[:, ids] = torch.where(world, quat, target[:, ids])
            mat = self.nominal["cam_mat0"] @ _quat_to_mat(rot)
            target = self.targets["cam_mat0"]
            target[:, ids] = torch.where(world.unsqueeze(-1), mat, target[:, ids])
        if "cam_fovy" in self.targets:
            value = (self.nominal["cam_fovy"] + self.fovy).clamp(1.0, 179.0)
            target = self.targets["cam_fovy"]
            target[:, ids] = torch.where(mask.view(-1, 1), value, target[:, ids])

    def log_stats(self) -> list[tuple[str, torch.Tensor]]:
        out = []
        for name in ("position", "rotation", "fovy"):
            if getattr(self.cfg, name).enabled:
                values = getattr(self, name)
                out.append((f"camera_{name}", torch.stack([values.mean(), values.min(), values.max()])))
        return out


# Visual entry -> the render-model fields it batches: what MuJoCo Warp's ray tracer (`mjw.render`, colours and light
# colours) and `mjw.camlight` (light poses: fixed lights read light_pos/dir, tracking ones light_pos0/poscom0/dir0)
# read per world as field[world % batch].
VISUAL_FIELDS: dict[str, tuple[str, ...]] = {
    "color": ("geom_rgba",),
    "light_intensity": ("light_diffuse", "light_ambient", "light_specular"),
    "light_direction": ("light_dir", "light_dir0"),
    "light_position": ("light_pos", "light_pos0", "light_poscom0"),
    "textures": ("mat_texid",),
}
_LIGHT_ENTRIES = ("light_intensity", "light_direction", "light_position")
_TEXROLE_RGB = int(mujoco.mjtTextureRole.mjTEXROLE_RGB)  # the role the ray tracer samples (mat_texid[:, mat, 1])


def randomizes_visuals(cfg: TaskConfig) -> bool:
    return bool(cfg.randomize and cfg.randomization.visual.enabled)


def _visual_entries(cfg: VisualRandomizationConfig) -> list[str]:
    """The enabled entries of `task.randomization.visual`, in VISUAL_FIELDS order."""
    return [name for name in VISUAL_FIELDS if getattr(cfg, name).enabled]


def visual_geoms(cfg: TaskConfig, mj_model: mujoco.MjModel) -> list[int]:
    """Model ids of the geoms whose colour varies (`visual.geoms`, empty: all); a one-line error for a bad name."""
    names = cfg.randomization.visual.geoms
    if not names:
        return list(range(mj_model.ngeom))
    return [object_id(mj_model, "geom", name, "task.randomization.visual.geoms", cfg.name) for name in names]


def texture_choices(cfg: TaskConfig, mj_model: mujoco.MjModel) -> dict[int, list[int]]:
    """Textured material id -> the texture ids it may draw (its own kind: 2D or cube); one-line errors."""
    names = cfg.randomization.visual.textures.textures
    where = "task.randomization.visual.textures"
    allowed = [object_id(mj_model, "texture", name, f"{where}.textures", cfg.name) for name in names] if names \
        else None
    choices = {}
    for mat in range(mj_model.nmat):
        own = int(mj_model.mat_texid[mat, _TEXROLE_RGB])
        if own < 0:
            continue
        kind = mj_model.tex_type[own]
        pool = [t for t in (allowed if allowed is not None else range(mj_model.ntex)) if mj_model.tex_type[t] == kind]
        if pool:
            choices[mat] = pool
    if not choices:
        raise ConfigError(f"{where}.enabled=true but the {cfg.name} model has no material with a texture"
                          + (f" of the kind of {', '.join(names)}" if names else "")
                          + "; allowed: a model with <material texture=...>, or textures.enabled=false")
    return choices


def render_batch_sizes(cfg: TaskConfig, mj_model: mujoco.MjModel, num_worlds: int) -> dict[str, int]:
    """The render-model fields `task.randomization.visual` batches per world (empty when it is off); validates the
    config against the model with one-line ConfigErrors."""
    if not randomizes_visuals(cfg):
        return {}
    if not cfg.env.cameras:
        raise ConfigError("task.randomization.visual.enabled=true but task.env.cameras is empty: visual "
                          "randomization varies what cameras see; allowed: a camera task (e.g. CartpoleCamera)")
    visual = cfg.randomization.visual
    entries = _visual_entries(visual)
    if not entries:
        raise ConfigError("task.randomization.visual.enabled=true but every entry (color, light_intensity, "
                          "light_direction, light_position, textures) is disabled")
    lights = [name for name in entries if name in _LIGHT_ENTRIES]
    if lights and mj_model.nlight == 0:
        raise ConfigError(f"task.randomization.visual.{lights[0]}: the {cfg.name} model has no <light> (its headlight "
                          f"is shared by all worlds); allowed: add a <light> to its MJCF, or "
                          f"{', '.join(f'{name}.enabled=false' for name in lights)}")
    if "color" in entries:
        visual_geoms(cfg, mj_model)
    if "textures" in entries:
        texture_choices(cfg, mj_model)
    return {field: num_worlds for name in entries for field in VISUAL_FIELDS[name]}


class _VisualJitter:
    """Per-world appearance written into the render model's batched fields (`VISUAL_FIELDS`): geom colours (N, G, 3)
    and light intensity factors (N, L), direction rotations (N, L, 3) degrees and position offsets (N, L, 3) m,
    and the texture index each textured material draws (N, T)."""

    _PARAMS = ("color", "light_intensity", "light_direction", "light_position")

    def __init__(self, randomizer: Randomizer, task: VecTask) -> None:
        self.r = randomizer
        self.cfg: VisualRandomizationConfig = task.cfg.randomization.visual
        m, n, dev = task.mj_model, task.num_envs, task.device
        self.targets: dict[str, torch.Tensor] = {}
        self.nominal: dict[str, torch.Tensor] = {}
        for name in (f for entry in _visual_entries(self.cfg) for f in VISUAL_FIELDS[entry]):
            target = task.cameras.model_field(name)  # (N, ...): CameraSensors checked it is batched per world
            self.targets[name] = target
            self.nominal[name] = target[0].clone()
        self.geoms = torch.as_tensor(visual_geoms(task.cfg, m), device=dev, dtype=torch.long)
        if "geom_rgba" in self.targets:
            # The colour a geom renders with: its material's when it has one and keeps MuJoCo's default geom rgba
            # (the ray tracer's rule); the drawn colour is written to geom_rgba, which then takes precedence.
            rgba = torch.as_tensor(m.geom_rgba, dtype=torch.float32)
            mat = torch.as_tensor(m.geom_matid, dtype=torch.long)
            uses_mat = (mat >= 0) & (rgba == torch.tensor([0.5, 0.5, 0.5, 1.0])).all(-1)
            mat_rgba = torch.as_tensor(m.mat_rgba, dtype=torch.float32).reshape(-1, 4)
            if uses_mat.any():
                rgba[uses_mat] = mat_rgba[mat[uses_mat]]
            self.nominal["geom_rgba"] = rgba.to(dev)
        k, lights = len(self.geoms), m.nlight
        self.color = torch.zeros(n, k, 3, device=dev)  # drawn values, for logging and the writes
        self.light_intensity = torch.ones(n, lights, device=dev)
        self.light_direction = torch.zeros(n, lights, 3, device=dev)
        self.light_position = torch.zeros(n, lights, 3, device=dev)
        self.texture_mats = torch.zeros(0, dtype=torch.long, device=dev)
        if "mat_texid" in self.targets:
            choices = texture_choices(task.cfg, m)
            self.texture_mats = torch.as_tensor(list(choices), dtype=torch.long, device=dev)
            width = max(len(pool) for pool in choices.values())
            self.texture_table = torch.as_tensor([pool + pool[:1] * (width - len(pool)) for pool in choices.values()],
                                                 dtype=torch.int32, device=dev)  # (T, width) padded
            self.texture_count = torch.as_tensor([len(pool) for pool in choices.values()], device=dev)
        self.texture = torch.zeros(n, len(self.texture_mats), dtype=torch.long, device=dev)  # index into the pool

    def resample(self, mask: torch.Tensor, which: str) -> None:
        """Draw the `which` ("reset" or "interval") entries anew in the worlds where `mask` (N,) is True."""
        changed = redraw(self.r, self, self.cfg, self._PARAMS, mask, which)
        if which == "reset" and len(self.texture_mats):
            u = torch.rand(self.texture.shape, device=self.texture.device, generator=self.r.generator)
            index = (u * self.texture_count).long().clamp(max=self.texture_count - 1)
            torch.where(mask.unsqueeze(-1), index, self.texture, out=self.texture)
            changed = True
        if changed:
            self._write(mask)

    def due(self) -> torch.Tensor | None:
        """(N,) worlds whose interval-resampled entries are due this step, or None if none resample so."""
        return due_worlds([getattr(self.cfg, name) for name in self._PARAMS], self.r.step_count, self.color)

    def _put(self, name: str, value: torch.Tensor, mask: torch.Tensor, index: torch.Tensor | None = None) -> None:
        target = self.targets[name]
        world = mask.view(-1, *([1] * (value.dim() - 1)))
        if index is None:
            torch.where(world, value, target, out=target)
        else:
            target[:, index] = torch.where(world, value, target[:, index])

    def _write(self, mask: torch.Tensor) -> None:
        if "geom_rgba" in self.targets:
            nominal = self.nominal["geom_rgba"][self.geoms]  # (G, 4)
            op, drawn = self.cfg.color.operation, self.color
            rgb = drawn if op == "absolute" else nominal[:, :3] * drawn if op == "scaling" else nominal[:, :3] + drawn
            rgba = torch.cat([rgb.clamp(0.0, 1.0), nominal[:, 3:].expand(*rgb.shape[:2], 1)], -1)
            self._put("geom_rgba", rgba, mask, self.geoms)
        if "light_diffuse" in self.targets:
            factor = self.light_intensity  # (N, L); absolute: the brightest diffuse channel, the light's hue kept
            if self.cfg.light_intensity.operation == "absolute":
                factor = factor / self.nominal["light_diffuse"].amax(-1).clamp(min=1e-6)
            for name in VISUAL_FIELDS["light_intensity"]:
                self._put(name, self.nominal[name] * factor.unsqueeze(-1), mask)
        if "light_dir" in self.targets:
            rot = _quat_to_mat(_quat_from_rotvec(torch.deg2rad(self.light_direction)))  # (N, L, 3, 3)
            for name in VISUAL_FIELDS["light_direction"]:
                self._put(name, (rot @ self.nominal[name].unsqueeze(-1)).squeeze(-1), mask)
        if "light_pos" in self.targets:
            for name in VISUAL_FIELDS["light_position"]:
                self._put(name, self.nominal[name] + self.light_position, mask)
        if "mat_texid" in self.targets:
            texid = torch.gather(self.texture_table.expand(self.texture.shape[0], -1, -1), 2,
                                 self.texture.unsqueeze(-1)).squeeze(-1)  # (N, T)
            target = self.targets["mat_texid"]
            rows = target[:, self.texture_mats, _TEXROLE_RGB]
            target[:, self.texture_mats, _TEXROLE_RGB] = torch.where(mask.unsqueeze(-1), texid, rows)

    def log_stats(self) -> list[tuple[str, torch.Tensor]]:
        out = []
        for name in self._PARAMS:
            if getattr(self.cfg, name).enabled:
                values = getattr(self, name)
                if values.numel():
                    out.append((f"visual_{name}", torch.stack([values.mean(), values.min(), values.max()])))
        return out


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
class _Physics:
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

        self.slope: torch.Tensor | None = None  # (N,) rad, each world's ground slope (None: flat ground)
        if has_slopes(self.cfg):
            self._gravity = sim.model_field("gravity")  # (N, 3) view, batched by `batch_sizes`
            self._gravity_nominal = self._gravity[0].clone()
            self.slope = torch.zeros(n, device=dev)
            self.slope_azimuth = torch.zeros(n, device=dev)  # rad, the downhill direction in the ground plane
            self._gravity_param = next((p for p in self.physics if p.name == "gravity"), None)
            if self._gravity_param is not None:  # its offsets add to each world's tilted gravity
                self._gravity_param.nominal = self._gravity_nominal.expand(n, 3).clone()
                self._gravity_param.every_element = True

        k = self.cfg.action_latency
        self.action_history = torch.zeros(k + 1, n, task.num_actions, device=dev)
        self.obs_std = self._observation_std(task)  # (num_obs,) or None when there is no noise
        ids = jittered_cameras(task.cfg, m)
        self.camera = _CameraJitter(self, task, ids) if ids and camera_fields(task.cfg, m) else None
        self.visual = _VisualJitter(self, task) if randomizes_visuals(task.cfg) else None

    # -- construction ------------------------------------------------------------------------------------------------
    def _physics_param(self, name: str, param: RandomParamConfig, sim, m: mujoco.MjModel, n: int,
                       dev: torch.device) -> _Physics:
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
            if (m.geom_solref <= 0).any():
                raise ConfigError(f"{_key(name)}: the model sets a direct (negative) geom solref; restitution needs "
                                  f"solref = (timeconst, dampratio) > 0 on every geom")
            restitutions, ratios = restitution_table(float(m.opt.timestep), float(m.geom_solref[:, 0].max()),
                                                     tuple(m.geom_solimp[0]))
            if param.range[1] > restitutions[-1]:
                raise ConfigError(f"{_key(name)}.range={param.range} is not allowed: at this timestep "
                                  f"({m.opt.timestep:.4g} s) MuJoCo's contacts bounce with restitution up to "
                                  f"{restitutions[-1]:.2f}; more needs a smaller task.sim.dt or more substeps")
            table = (torch.tensor(restitutions, device=dev), torch.tensor(ratios, device=dev))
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
        return _Physics(name, param, target, nominal, elements, drawn, bool(elements.all()), table)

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
        identity = {"scaling": 1.0, "additive": 0.0}.get(param.operation, low)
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
        if self.slope is not None:
            self._draw_slopes(mask)
        for p in self.physics:
            if p.cfg.resample_interval == 0:
                self._resample(p, mask)
        if self.camera is not None:
            self.camera.resample(mask, "reset")
        if self.visual is not None:
            self.visual.resample(mask, "reset")
        self.push_left.masked_fill_(mask, 0)
        self.push_since.masked_fill_(mask, 0)
        self.action_history.masked_fill_(mask.view(1, -1, 1), 0.0)

    def _draw_slopes(self, mask: torch.Tensor) -> None:
        """New slopes for the worlds where `mask` (N,) is True: gravity tilted by U(slope_deg) toward U(0, 2 pi)."""
        low, high = (math.radians(v) for v in self.cfg.terrain.slope_deg)
        n = self.num_envs
        slope = torch.empty(n, device=self.device).uniform_(low, high, generator=self.generator)
        azimuth = torch.empty(n, device=self.device).uniform_(0.0, 2 * math.pi, generator=self.generator)
        torch.where(mask, slope, self.slope, out=self.slope)
        torch.where(mask, azimuth, self.slope_azimuth, out=self.slope_azimuth)
        tilted = slope_gravity(self._gravity_nominal, self.slope, self.slope_azimuth)
        world = mask.unsqueeze(-1)
        p = self._gravity_param
        if p is None:
            torch.where(world, tilted, self._gravity, out=self._gravity)
            return
        p.nominal.copy_(torch.where(world, tilted, p.nominal))
        # Interval-drawn offsets keep theirs; on-reset ones are redrawn next by `reset`.
        torch.where(world, p.nominal + p.drawn, self._gravity, out=self._gravity)

    def pre_step(self, actions: torch.Tensor) -> torch.Tensor:
        """Before the physics: interval resampling and pushes; returns the actions to apply (N, num_actions):
        the policy's actions of `action_latency` steps ago, plus noise, clipped again."""
        self.step_count += 1
        for p in self.physics:
            if p.cfg.resample_interval > 0:
                due = (self.step_count % p.cfg.resample_interval == 0).expand(self.num_envs)
                self._resample(p, due)
        if self.camera is not None:
            due = self.camera.due()
            if due is not None:
                self.camera.resample(due, "interval")
        if self.visual is not None:
            due = self.visual.due()
            if due is not None:
                self.visual.resample(due, "interval")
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
        named = []
        for p in self.physics:
            values = p.drawn[:, p.elements]
            named.append((p.name, torch.stack([values.mean(), values.min(), values.max()])))
        if self.camera is not None:
            named += self.camera.log_stats()
        if self.visual is not None:
            named += self.visual.log_stats()
        if self.slope is not None:
            slope_deg = torch.rad2deg(self.slope)
            named.append(("slope_deg", torch.stack([slope_deg.mean(), slope_deg.min(), slope_deg.max()])))
        scalars: dict[str, float] = {}
        if named:
            table = torch.stack([stat for _, stat in named]).tolist()
            for (name, _), (mean, low, high) in zip(named, table):
                scalars.update({f"randomization/{name}_mean": mean, f"randomization/{name}_min": low,
                                f"randomization/{name}_max": high})
        if self.push_body >= 0:
            scalars["randomization/pushes"] = float(self.push_count)
            self.push_count.zero_()
        return scalars

