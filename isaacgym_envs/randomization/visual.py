"""What the cameras see, per world: camera jitter (`task.randomization.camera`: pose and field of view, in the
simulation's Model) and visual jitter (`task.randomization.visual`: geom colours, lights and textures, in the
batched renderer's model).

`render_batch_sizes` names the render fields visual jitter batches, in the MuJoCo Warp model the ray tracer reads
(the simulation's own on physics=warp; on physics=mujoco the render mirror's, so MuJoCo C's per-world MjModels are
never copied for it). The camera fields are batched with the physics ones (`physics.batch_sizes`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import torch

from isaacgym_envs.config import CameraRandomizationConfig, TaskConfig, VisualRandomizationConfig
from isaacgym_envs.randomization.sampler import Sampler, due_worlds, redraw
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.model_names import object_id
from isaacgym_envs.utils.rotations import quat_from_rotvec, quat_mul, quat_to_mat

if TYPE_CHECKING:
    from isaacgym_envs.cameras import CameraSensors
    from isaacgym_envs.sim import Simulation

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
    """The simulation Model fields camera jitter batches per world (empty when it is off)."""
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


class CameraJitter:
    """Per-world offsets of the jittered cameras' position (m), orientation (rad, a rotation vector in the
    camera's frame) and field of view (degrees), written into the batched Model's camera fields."""

    def __init__(self, cfg: CameraRandomizationConfig, sim: Simulation, ids: list[int], num_envs: int,
                 sampler: Sampler) -> None:
        self.sampler = sampler
        self.cfg = cfg
        n, dev = num_envs, sampler.device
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
        if redraw(self.sampler, self, self.cfg, ("position", "rotation", "fovy"), mask, which):
            self._write(mask)

    def due(self) -> torch.Tensor | None:
        """(N,) worlds whose interval-resampled parameters are due this step, or None if none resample so."""
        return due_worlds([getattr(self.cfg, name) for name in ("position", "rotation", "fovy")],
                          self.sampler.step_count, self.position)

    def _write(self, mask: torch.Tensor) -> None:
        world = mask.view(-1, 1, 1)
        ids = self.ids
        if "cam_pos" in self.targets:
            rot = quat_from_rotvec(torch.deg2rad(self.rotation))  # (N, k, 4) in the camera's own frame
            for name in ("cam_pos", "cam_pos0", "cam_poscom0"):
                value = self.nominal[name] + self.position
                target = self.targets[name]
                target[:, ids] = torch.where(world, value, target[:, ids])
            quat = quat_mul(self.nominal["cam_quat"].expand_as(rot), rot)
            target = self.targets["cam_quat"]
            target[:, ids] = torch.where(world, quat, target[:, ids])
            mat = self.nominal["cam_mat0"] @ quat_to_mat(rot)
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


class VisualJitter:
    """Per-world appearance written into the render model's batched fields (`VISUAL_FIELDS`): geom colours (N, G, 3)
    and light intensity factors (N, L), direction rotations (N, L, 3) degrees and position offsets (N, L, 3) m,
    and the texture index each textured material draws (N, T)."""

    _PARAMS = ("color", "light_intensity", "light_direction", "light_position")

    def __init__(self, cfg: TaskConfig, mj_model: mujoco.MjModel, cameras: CameraSensors, num_envs: int,
                 sampler: Sampler) -> None:
        self.sampler = sampler
        self.cfg: VisualRandomizationConfig = cfg.randomization.visual
        m, n, dev = mj_model, num_envs, sampler.device
        self.targets: dict[str, torch.Tensor] = {}
        self.nominal: dict[str, torch.Tensor] = {}
        for name in (f for entry in _visual_entries(self.cfg) for f in VISUAL_FIELDS[entry]):
            target = cameras.model_field(name)  # (N, ...): CameraSensors checked it is batched per world
            self.targets[name] = target
            self.nominal[name] = target[0].clone()
        self.geoms = torch.as_tensor(visual_geoms(cfg, m), device=dev, dtype=torch.long)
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
            choices = texture_choices(cfg, m)
            self.texture_mats = torch.as_tensor(list(choices), dtype=torch.long, device=dev)
            width = max(len(pool) for pool in choices.values())
            self.texture_table = torch.as_tensor([pool + pool[:1] * (width - len(pool)) for pool in choices.values()],
                                                 dtype=torch.int32, device=dev)  # (T, width) padded
            self.texture_count = torch.as_tensor([len(pool) for pool in choices.values()], device=dev)
        self.texture = torch.zeros(n, len(self.texture_mats), dtype=torch.long, device=dev)  # index into the pool

    def resample(self, mask: torch.Tensor, which: str) -> None:
        """Draw the `which` ("reset" or "interval") entries anew in the worlds where `mask` (N,) is True."""
        changed = redraw(self.sampler, self, self.cfg, self._PARAMS, mask, which)
        if which == "reset" and len(self.texture_mats):
            u = torch.rand(self.texture.shape, device=self.texture.device, generator=self.sampler.generator)
            index = (u * self.texture_count).long().clamp(max=self.texture_count - 1)
            torch.where(mask.unsqueeze(-1), index, self.texture, out=self.texture)
            changed = True
        if changed:
            self._write(mask)

    def due(self) -> torch.Tensor | None:
        """(N,) worlds whose interval-resampled entries are due this step, or None if none resample so."""
        return due_worlds([getattr(self.cfg, name) for name in self._PARAMS], self.sampler.step_count, self.color)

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
            rot = quat_to_mat(quat_from_rotvec(torch.deg2rad(self.light_direction)))  # (N, L, 3, 3)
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
