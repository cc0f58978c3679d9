"""Config schemas and start-up validation.

Hydra composes plain YAML; `validate_config` then merges each part into its dataclass schema, so a misspelled key,
a wrong type or an out-of-range value stops the run before any work with one line naming the value and what is
allowed (Hydra's own messages for schema errors span several lines and end in a stack-trace hint).
Each task's schema lives beside the task, in `isaacgym_envs/tasks/<task>.py`. This module imports no task and no RL
library: it finds the task class and each library's train-config check in `isaacgym_envs.registry`, which the
tasks and `isaacgym_envs.rl` fill (`isaacgym_envs.api` imports both).
"""

from __future__ import annotations

import difflib
import random
import re
from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any, Dict, List, Optional

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigKeyError, OmegaConfBaseException, ValidationError

from isaacgym_envs import ige_compat, registry  # registers IsaacGymEnvs' resolvers (eq, contains, if, resolve_default)
from isaacgym_envs.utils.errors import ConfigError


def _positive(owner: str, **values: float) -> None:
    for name, value in values.items():
        if value is None or value <= 0:
            key = f"{owner}.{name}" if owner else name
            raise ConfigError(f"{key}={value} is not allowed: it must be > 0")


@dataclass
class SimConfig:
    dt: float = 0.0166  # seconds simulated per `sim.step()` (IsaacGymEnvs' value); the MuJoCo timestep is dt / substeps
    substeps: int = 2  # physics steps per `sim.step()`, replayed as one graph
    use_graph: bool = True  # capture the substeps in a Warp graph (CUDA and CPU)
    capture_step: bool = True  # on CUDA, capture the torch work around the physics graph in CUDA graphs
    whole_step_graph: bool = False  # opt-in: one CUDA graph for the whole step (captures on an H100; speed unmeasured)
    deterministic: bool = False  # MuJoCo Warp's bit-reproducible GPU mode (m.opt.deterministic): sorted contacts,
    #                              canonical constraint rows, ordered atomics; costs speed (README "Reproducibility")
    compile_step: bool = False  # torch.compile the torch work before/after the physics (fused kernels; compiles once)
    capture_render: bool = True  # cameras: render inside the captured step (CUDA graph); false: between graphs
    nconmax: Optional[int] = None  # contacts per world; None: derived from a rollout of the model
    njmax: Optional[int] = None  # constraint rows per world (strict); None: derived from a rollout
    max_unstable_fraction: float = 0.01  # stop when more world-steps than this blow up (NaN) or overflow per epoch
    # The engine (the top-level `physics` and `physics_threads` set these): auto: MuJoCo Warp on CUDA, MuJoCo C on the
    # CPU; warp; mujoco (MuJoCo C, CPU only). docs/performance.md "Which physics engine".
    physics: str = "auto"
    physics_threads: Optional[int] = None  # MuJoCo C's thread pool; null: every core this process may use

    def __post_init__(self) -> None:
        _positive("task.sim", dt=self.dt, substeps=self.substeps)
        check_physics(self.physics, self.physics_threads, "task.sim.")
        for name in ("nconmax", "njmax"):
            value = getattr(self, name)
            if value is not None and value <= 0:
                raise ConfigError(f"task.sim.{name}={value} is not allowed: it must be > 0 or null (derived)")


PHYSICS_CHOICES = ("auto", "warp", "mujoco")  # isaacgym_envs.sim.PHYSICS_ENGINES


def check_physics(physics: str | None, threads: int | None, prefix: str = "") -> None:
    """One-line errors for a bad `physics` / `physics_threads` (None: not given)."""
    if physics is not None and physics not in PHYSICS_CHOICES:
        raise ConfigError(f"{prefix}physics={physics!r} is not allowed; allowed: {', '.join(PHYSICS_CHOICES)}")
    if threads is not None and (isinstance(threads, bool) or threads <= 0):
        raise ConfigError(f"{prefix}physics_threads={threads} is not allowed: it must be a positive integer, or "
                          f"null for every core")


# -- cameras (isaacgym_envs/cameras.py renders them; docs/cameras.md documents them)
MODALITIES = ("rgb", "depth", "segmentation")
IMAGE_DTYPES = ("uint8", "float32")


@dataclass
class CameraConfig:
    """One MJCF camera rendered for every world after each control step (MuJoCo Warp's batched ray tracer).

    Tensors, (N, C, H, W) on the simulation device: rgb (C=3) uint8 0..255 or float32 0..1 (`dtype`); depth (C=1)
    float32 metres along the optical axis, 0 where no geom is hit; segmentation (C=1) int32 geom id, -1 background.
    """

    name: str = ""  # the MJCF <camera name=...>
    width: int = 64  # pixels
    height: int = 64
    modalities: List[str] = field(default_factory=lambda: ["rgb"])  # any of rgb, depth, segmentation
    dtype: str = "uint8"  # of the rgb tensor: uint8 (0..255, what rl_games divides by 255) or float32 (0..1)
    frames: int = 1  # > 1: the camera's observations stack the last `frames` images along channels (oldest first)

    def tensor_bytes(self) -> int:
        """Bytes per world of the tensors this camera keeps: each modality's image, and the stack of the last
        `frames` images the policy sees (segmentation is never stacked)."""
        total = 0
        for modality in self.modalities:
            size = 1 if modality == "rgb" and self.dtype == "uint8" else 4
            frames = 1 + (self.frames if self.frames > 1 and modality != "segmentation" else 0)
            total += frames * CAMERA_CHANNELS.get(modality, 1) * self.height * self.width * size
        return total


CAMERA_CHANNELS = {"rgb": 3, "depth": 1, "segmentation": 1}  # C of each modality's (N, C, H, W) tensor


def camera_tensor_bytes(cameras: Any) -> int | None:
    """Bytes per world of the camera tensors of a composed config's `task.env.cameras` (plain dicts), for the
    memory pre-flight before the task's schema is read; None where they do not parse (the schema says why later)."""
    try:
        return sum(CameraConfig(**dict(camera)).tensor_bytes() for camera in cameras or [])
    except (TypeError, ValueError, AttributeError):
        return None


@dataclass
class EnvConfig:
    numEnvs: int = 4096  # parallel worlds; the top-level `num_envs` overrides it
    numActions: int = 1  # must equal the model's actuator count
    episodeLength: int = 1000  # control steps before a time-out
    controlFrequencyInv: int = 1  # `sim.step()` calls per control step
    clipObservations: float = 5.0
    clipActions: float = 1.0
    cameras: List[CameraConfig] = field(default_factory=list)  # rendered after each step (docs/cameras.md)
    # What the policy sees: "state" (the task's observation vector) and/or "<camera>/<modality>" images. One entry:
    # that tensor alone; several: a dict keyed "state" and by camera name (<camera>_<modality> if it gives several).
    observations: List[str] = field(default_factory=lambda: ["state"])

    def __post_init__(self) -> None:
        _positive("task.env", numEnvs=self.numEnvs, numActions=self.numActions, episodeLength=self.episodeLength,
                  controlFrequencyInv=self.controlFrequencyInv, clipObservations=self.clipObservations,
                  clipActions=self.clipActions)
        check_cameras(self.cameras, self.observations)


def check_cameras(cameras: List[CameraConfig], observations: List[str]) -> None:
    """One-line errors for a bad `task.env.cameras` entry or `task.env.observations` (model names: cameras.py)."""
    seen: set[str] = set()
    for index, cam in enumerate(cameras):
        where = f"task.env.cameras[{index}]"
        if not cam.name:
            raise ConfigError(f"{where}.name is empty: name an MJCF camera of the task's model")
        if cam.name in seen:
            raise ConfigError(f"{where}.name={cam.name!r} is listed twice; each camera may appear once")
        seen.add(cam.name)
        where = f"task.env.cameras[{index}] ({cam.name})"
        for key in ("width", "height", "frames"):
            value = getattr(cam, key)
            if not isinstance(value, int) or value <= 0:
                raise ConfigError(f"{where}.{key}={value} is not allowed: it must be a positive integer")
        if not cam.modalities:
            raise ConfigError(f"{where}.modalities is empty; allowed: {', '.join(MODALITIES)}")
        for modality in cam.modalities:
            if modality not in MODALITIES:
                raise ConfigError(f"{where}.modalities: {modality!r} is not supported; allowed: "
                                  f"{', '.join(MODALITIES)}")
        if len(set(cam.modalities)) != len(cam.modalities):
            raise ConfigError(f"{where}.modalities={list(cam.modalities)} lists a modality twice")
        if cam.dtype not in IMAGE_DTYPES:
            raise ConfigError(f"{where}.dtype={cam.dtype!r} is not allowed; allowed: {', '.join(IMAGE_DTYPES)}")
    if not observations:
        raise ConfigError("task.env.observations is empty; allowed: state and <camera>/<modality> entries")
    by_name = {cam.name: cam for cam in cameras}
    for entry in observations:
        if entry == "state":
            continue
        name, _, modality = entry.partition("/")
        if name not in by_name:
            listed = ", ".join(f"{c.name}/{m}" for c in cameras for m in c.modalities if m != "segmentation")
            raise ConfigError(f"task.env.observations: {entry!r} is not a configured camera output; allowed: state"
                              + (f", {listed}" if listed else " (task.env.cameras is empty)"))
        if modality not in by_name[name].modalities:
            raise ConfigError(f"task.env.observations: {entry!r}: camera {name!r} renders "
                              f"{', '.join(by_name[name].modalities)}, not {modality!r}")
        if modality == "segmentation":
            raise ConfigError(f"task.env.observations: {entry!r}: segmentation ids are not a policy input "
                              f"(use them in the task's code); allowed: rgb, depth")
    if len(set(observations)) != len(observations):
        raise ConfigError(f"task.env.observations={list(observations)} lists an entry twice")


# -- domain randomization (isaacgym_envs/randomization.py applies it; README "Domain randomization" documents it)
DISTRIBUTIONS = ("uniform", "loguniform", "gaussian")
OPERATIONS = ("scaling", "additive", "absolute")


@dataclass
class RandomParamConfig:
    """One randomized quantity: its range, how it is drawn, how it combines with the nominal value, and when."""

    enabled: bool = True  # false: not randomized and not batched (entries merge into the defaults, so switch off)
    range: List[float] = field(default_factory=lambda: [1.0, 1.0])  # [low, high] of the factor or the offset
    # uniform: U(low, high); loguniform: exp U(log low, log high) (low > 0); gaussian: mean (low + high) / 2,
    # std (high - low) / 4, clipped to [low, high]
    distribution: str = "uniform"
    operation: str = "scaling"  # scaling: nominal x sample; additive: nominal + sample; absolute: the sample
    resample_interval: int = 0  # 0: draw on that world's reset; N > 0: redraw every world every N control steps
    schedule_steps: int = 0  # > 0: widen linearly from the nominal value (zero width) to `range` over N steps

    def check(self, where: str, operations: tuple[str, ...] = OPERATIONS,
              distributions: tuple[str, ...] = DISTRIBUTIONS) -> tuple[float, float]:
        """One line for an entry at `where` whose range, distribution, operation or intervals are malformed (what
        every randomized quantity shares; its owner checks its own bounds); returns (low, high)."""
        if len(self.range) != 2 or self.range[0] > self.range[1]:
            raise ConfigError(f"{where}.range={self.range} is not allowed: it must be [low, high], low <= high")
        for name, value, allowed in (("distribution", self.distribution, distributions),
                                     ("operation", self.operation, operations)):
            if value not in allowed:
                raise ConfigError(f"{where}.{name}={value!r} is not allowed; allowed: {', '.join(allowed)}")
        low, high = self.range
        if self.distribution == "loguniform" and low <= 0:
            raise ConfigError(f"{where}.range={self.range} is not allowed with distribution loguniform: "
                              f"low must be > 0")
        if self.resample_interval < 0 or self.schedule_steps < 0:
            raise ConfigError(f"{where}: resample_interval={self.resample_interval} and schedule_steps="
                              f"{self.schedule_steps} must be >= 0")
        return low, high


@dataclass
class PushConfig:
    """Random horizontal pushes through `xfrc_applied` (a world-frame force at the body's centre of mass)."""

    enabled: bool = True
    body: str = ""  # the pushed body; empty: the first body below the world (the torso / root)
    force_range: List[float] = field(default_factory=lambda: [0.0, 50.0])  # N, magnitude ~ U(low, high)
    interval: int = 200  # control steps between the end of one push and the next (per world, from its reset)
    duration: int = 5  # control steps each push lasts


@dataclass
class ObservationNoiseConfig:
    """Additive gaussian noise on the returned observations (never on the simulator state or the critic's states)."""

    std: float = 0.0  # on every observation column
    terms: Dict[str, float] = field(default_factory=dict)  # named term -> std, added to `std` (task's obs slices)
    ranges: List[Any] = field(default_factory=list)  # [[start, stop, std], ...] column ranges, added too


def _default_physics() -> dict[str, RandomParamConfig]:
    """The issue's defaults: friction x U(0.5, 1.5), mass x U(0.8, 1.2), and moderate ranges for the rest."""
    return {
        "friction": RandomParamConfig(range=[0.5, 1.5]),
        "mass": RandomParamConfig(range=[0.8, 1.2]),
        "com": RandomParamConfig(range=[-0.01, 0.01], operation="additive"),
        "damping": RandomParamConfig(range=[0.8, 1.2], distribution="loguniform"),
        "armature": RandomParamConfig(range=[0.8, 1.2]),
        "actuator_gain": RandomParamConfig(range=[0.9, 1.1], distribution="gaussian"),
        "gravity": RandomParamConfig(range=[-0.3, 0.3], operation="additive", resample_interval=500),
        # off unless enabled: the coefficient of restitution of every contact (its range is the coefficient itself)
        "restitution": RandomParamConfig(enabled=False, range=[0.0, 0.0], operation="absolute"),
    }


def _camera_param(low: float, high: float) -> RandomParamConfig:
    return RandomParamConfig(range=[low, high], operation="additive")


@dataclass
class CameraRandomizationConfig:
    """Per-world jitter of the cameras in `task.env.cameras` (pose and field of view), drawn like the physics
    parameters (`resample_interval` 0: on each world's reset). Every entry is an additive offset."""

    enabled: bool = False
    cameras: List[str] = field(default_factory=list)  # which of task.env.cameras; empty: all of them
    position: RandomParamConfig = field(default_factory=lambda: _camera_param(-0.05, 0.05))  # m, each axis
    rotation: RandomParamConfig = field(default_factory=lambda: _camera_param(-2.0, 2.0))  # degrees, each axis
    fovy: RandomParamConfig = field(default_factory=lambda: _camera_param(-3.0, 3.0))  # degrees


def _visual_param(low: float, high: float, operation: str = "additive", enabled: bool = True) -> RandomParamConfig:
    return RandomParamConfig(enabled=enabled, range=[low, high], operation=operation)


@dataclass
class TextureRandomizationConfig:
    """Per-world texture of every textured material: one of `textures` (or of the model's textures of the same kind)
    drawn on each world's reset, through the batched `mat_texid` (the renderer's texture of each material)."""

    enabled: bool = False
    textures: List[str] = field(default_factory=list)  # MJCF <texture name=...> to draw from; empty: all of that kind


@dataclass
class VisualRandomizationConfig:
    """Per-world appearance for camera tasks, in the batched renderer's model (isaacgym_envs/cameras.py): each geom's
    colour, each MJCF <light>'s intensity, direction and position, and textures. Drawn like the physics parameters
    (`resample_interval` 0: on each world's reset). MuJoCo's headlight (`<visual><headlight>`) is compiled into the
    render kernel, shared by all worlds: it does not vary."""

    enabled: bool = False
    geoms: List[str] = field(default_factory=list)  # geoms whose colour varies; empty: every geom
    # each RGB channel of each geom (alpha stays), clamped to [0, 1]: additive offset, scaling factor, or absolute
    color: RandomParamConfig = field(default_factory=lambda: _visual_param(-0.2, 0.2))
    # one factor per light on its diffuse, ambient and specular colour (scaling) or those values themselves (absolute)
    light_intensity: RandomParamConfig = field(default_factory=lambda: _visual_param(0.5, 1.5, "scaling"))
    # degrees, each axis of a rotation vector (parent frame) applied to each light's direction; additive
    light_direction: RandomParamConfig = field(default_factory=lambda: _visual_param(-20.0, 20.0))
    # m, each axis of each light's position (parent frame); additive
    light_position: RandomParamConfig = field(default_factory=lambda: _visual_param(-0.5, 0.5))
    textures: TextureRandomizationConfig = field(default_factory=TextureRandomizationConfig)

    def __post_init__(self) -> None:
        key = "task.randomization.visual"
        allowed = {"color": ("additive", "scaling", "absolute"), "light_intensity": ("scaling", "absolute"),
                   "light_direction": ("additive",), "light_position": ("additive",)}
        for name, operations in allowed.items():
            param = getattr(self, name)
            where = f"{key}.{name}"
            low, high = param.check(where, operations)
            if name == "color" and param.operation == "absolute" and not 0.0 <= low <= high <= 1.0:
                raise ConfigError(f"{where}.range={param.range} is not allowed with operation absolute: a colour "
                                  f"channel must be in [0, 1]")
            if name in ("color", "light_intensity") and param.operation == "scaling" and low < 0:
                raise ConfigError(f"{where}.range={param.range} is not allowed: a scaling factor must be >= 0")
            if name == "light_intensity" and low < 0:
                raise ConfigError(f"{where}.range={param.range} is not allowed: a light intensity must be >= 0")
            if name == "light_direction" and not -180.0 <= low <= high <= 180.0:
                raise ConfigError(f"{where}.range={param.range} is not allowed: degrees in [-180, 180]")


@dataclass
class TerrainRandomizationConfig:
    """Ground slopes, one per world, drawn on each world's reset. The slope is a tilt of that world's gravity by the
    slope angle toward a random downhill direction: the exact physics of an infinite inclined plane. The ground stays
    the plane z = 0, so heights are measured along the slope's normal, and "up" terms use -gravity."""

    slope_deg: List[float] = field(default_factory=lambda: [0.0, 0.0])  # [low, high] degrees, U(low, high); 0: flat


@dataclass
class RandomizationConfig:
    """Active only when the task's `randomize` is true. Only the physics fields named here are batched per world."""

    # Name -> parameter. Named parameters: friction (geom sliding friction), mass (body mass, inertia scaled with
    # it), com (body centre-of-mass offset, m), damping / armature (hinge and slide dofs), actuator_gain (gain and
    # the matching position-servo bias), gravity (m/s^2, per axis, per world), restitution (the coefficient of
    # restitution of contacts, through geom_solref's damping ratio; off by default). Any other batchable MuJoCo Warp
    # Model field (spec starting with '*') may be named directly, randomized element-wise. YAML entries merge into
    # these defaults: switch one off with `task.randomization.physics.<name>.enabled=false`.
    physics: Dict[str, RandomParamConfig] = field(default_factory=_default_physics)
    push: PushConfig = field(default_factory=PushConfig)
    observation_noise: ObservationNoiseConfig = field(default_factory=ObservationNoiseConfig)
    action_noise_std: float = 0.01  # additive gaussian on the applied actions (after latency), then re-clipped
    action_latency: int = 1  # control steps between the policy's action and its application (0: none)
    camera: CameraRandomizationConfig = field(default_factory=CameraRandomizationConfig)
    terrain: TerrainRandomizationConfig = field(default_factory=TerrainRandomizationConfig)
    visual: VisualRandomizationConfig = field(default_factory=VisualRandomizationConfig)  # camera tasks' appearance

    def __post_init__(self) -> None:
        key = "task.randomization"
        slope = self.terrain.slope_deg
        if len(slope) != 2 or not 0.0 <= slope[0] <= slope[1] < 90.0:
            raise ConfigError(f"{key}.terrain.slope_deg={slope} is not allowed: it must be [low, high] degrees with "
                              f"0 <= low <= high < 90")
        for name in ("position", "rotation", "fovy"):
            param = getattr(self.camera, name)
            where = f"{key}.camera.{name}"
            param.check(where, ("additive",), ("uniform", "gaussian"))  # a camera jitter is an offset
        for name, param in self.physics.items():
            where = f"{key}.physics.{name}"
            low, high = param.check(where)
            if name == "restitution" and param.enabled and (param.operation != "absolute"
                                                            or not 0.0 <= low <= high < 1.0):
                raise ConfigError(f"{where}: range={param.range}, operation={param.operation!r} is not allowed: "
                                  f"restitution is the coefficient itself, operation: absolute, 0 <= low <= high < 1")
            if name in ("friction", "mass") and param.operation == "scaling" and low <= 0:
                raise ConfigError(f"{where}.range={param.range} is not allowed: a scaling range for {name} must "
                                  f"have low > 0 ({name} must stay positive)")
        push = self.push
        if len(push.force_range) != 2 or not 0 <= push.force_range[0] <= push.force_range[1]:
            raise ConfigError(f"{key}.push.force_range={push.force_range} is not allowed: it must be [low, high] "
                              f"with 0 <= low <= high (N)")
        _positive(f"{key}.push", interval=push.interval, duration=push.duration)
        noise = self.observation_noise
        if noise.std < 0 or any(std < 0 for std in noise.terms.values()):
            raise ConfigError(f"{key}.observation_noise: std values must be >= 0, got std={noise.std}, "
                              f"terms={dict(noise.terms)}")
        for entry in noise.ranges:
            numbers = isinstance(entry, (list, tuple)) and all(isinstance(v, (int, float)) for v in entry)
            if not numbers or len(entry) != 3 or entry[0] < 0 or entry[1] <= entry[0] or entry[2] < 0:
                raise ConfigError(f"{key}.observation_noise.ranges entry {entry} is not allowed: it must be "
                                  f"[start, stop, std] with 0 <= start < stop and std >= 0")
        if self.action_noise_std < 0 or self.action_latency < 0:
            raise ConfigError(f"{key}: action_noise_std={self.action_noise_std} and action_latency="
                              f"{self.action_latency} must be >= 0")


TERRAIN_TYPES = ("flat", "rough")


@dataclass
class TerrainConfig:
    """The ground (isaacgym_envs/terrain.py builds it; docs/terrain.md documents it). rough: one heightfield of
    `levels` x `tiles` tiles replaces the task's floor plane; a level's bumps are `max_height` x its difficulty high.
    Each world spawns at the centre of a tile of its level and may walk across that level's row of tiles; its episode
    ends (as a time-out) when its root comes within `border` of the row's edge, so it never leaves its level or the
    map. Ground slopes are `randomization.terrain.slope_deg`."""

    type: str = "flat"  # flat: the task's floor plane; rough: the tiled heightfield
    levels: int = 10  # rows of tiles (along y), difficulty rising linearly from difficulty[0] to difficulty[1]
    tiles: int = 4  # tiles per level (along x), each with its own random ground
    tile_size: List[float] = field(default_factory=lambda: [8.0, 8.0])  # m, [x, y]
    difficulty: List[float] = field(default_factory=lambda: [0.0, 1.0])  # of the first and the last level, in [0, 1]
    max_height: float = 0.1  # m, the bumps' height at difficulty 1 (heights are U(0, difficulty x max_height))
    bump_size: float = 0.4  # m between the random heights (bilinear in between)
    resolution: float = 0.1  # m per heightfield cell
    border: float = 1.0  # m: an episode ends (time-out) when the root comes this close to its level row's edge
    # true: a world moves up a level after an episode whose root got `promote_distance` from its spawn point, down
    # after one that ended in a fall short of it (legged_gym's terrain curriculum); past the last level it goes to a
    # random one. false: every reset draws a level at random.
    curriculum: bool = True
    start_level: int = 0  # curriculum: each world starts at a level drawn from 0..start_level
    promote_distance: float = 3.0  # m
    seed: int = 0  # the heightfield's random heights (the same ground for every run of one config)

    def __post_init__(self) -> None:
        key = "task.terrain"
        if self.type not in TERRAIN_TYPES:
            raise ConfigError(f"{key}.type={self.type!r} is not allowed; allowed: {', '.join(TERRAIN_TYPES)} (slopes: "
                              f"task.randomization.terrain.slope_deg)")
        _positive(key, levels=self.levels, tiles=self.tiles, bump_size=self.bump_size, resolution=self.resolution,
                  promote_distance=self.promote_distance)
        if len(self.tile_size) != 2 or min(self.tile_size) <= 2 * self.border:
            raise ConfigError(f"{key}.tile_size={self.tile_size} is not allowed: it must be [x, y] m, each more than "
                              f"2 x border={self.border}")
        low_high = self.difficulty
        if len(low_high) != 2 or not 0.0 <= low_high[0] <= low_high[1] <= 1.0:
            raise ConfigError(f"{key}.difficulty={low_high} is not allowed: it must be [first, last] with "
                              f"0 <= first <= last <= 1")
        if self.max_height < 0 or self.border < 0:
            raise ConfigError(f"{key}: max_height={self.max_height} and border={self.border} must be >= 0 (m)")
        if not 0 <= self.start_level < self.levels:
            raise ConfigError(f"{key}.start_level={self.start_level} is not allowed: it must be in 0..{self.levels - 1}"
                              f" (levels={self.levels})")
        reach = (self.tiles - 0.5) * self.tile_size[0] - self.border  # from the first tile's centre along the row
        if self.promote_distance > reach:
            raise ConfigError(f"{key}.promote_distance={self.promote_distance} is not allowed: it must be at most "
                              f"{reach:g} m (from the centre of a level's first tile to the border at the row's "
                              f"end), or no world could reach it")


@dataclass
class TaskConfig:
    name: str = ""
    env: EnvConfig = field(default_factory=EnvConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    randomize: bool = False  # domain randomization on/off; what it varies is `randomization`
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)  # the ground: flat (default) or rough


DEVICE_HELP = "auto, cpu, cuda, cuda:N"

# IsaacGymEnvs top-level keys that only configure Isaac Gym (PhysX, its viewer and its GPU pipeline): accepted so that
# IsaacGymEnvs command lines run, and each one, when given, prints what it does here (nothing).
IGNORED_ISAACGYM_KEYS = {
    "pipeline": "the whole step (physics, observations, rewards) runs on sim_device",
    "physics_engine": "the simulator is MuJoCo; choose MuJoCo Warp or MuJoCo C with physics=auto|warp|mujoco",
    "force_render": "rendering follows headless and capture_video",
    "graphics_device_id": "the viewer and video capture render with MuJoCo on the host",
    "num_threads": "it sets PhysX's CPU threads; MuJoCo C's are physics_threads",
    "solver_type": "it picks PhysX's solver; MuJoCo's solver is set in the task's MJCF",
    "num_subscenes": "it splits PhysX scenes; all worlds are one MuJoCo Warp batch",
}


@dataclass
class TopLevelConfig:
    """The IsaacGymEnvs top-level names users already type."""

    experiment: str = ""  # run name; empty: the task name
    num_envs: Optional[int] = None  # overrides task.env.numEnvs
    seed: int = 42  # -1: pick a random seed (printed, and recorded in the run's config.yaml)
    torch_deterministic: bool = False
    max_iterations: Optional[int] = None  # overrides train.params.config.max_epochs
    sim_device: str = "auto"  # auto: cuda:0 when CUDA is available, else cpu
    rl_device: str = "auto"
    headless: bool = False
    test: bool = False  # play `checkpoint` back instead of training
    checkpoint: str = ""  # with test: the policy to play; without: resume training from it
    test_steps: int = 1000  # control steps of a `test=True` playback
    sigma: Optional[float] = None  # training: the fixed action std the policy starts from (fixed_sigma networks)
    wandb_activate: bool = False
    wandb_project: str = "isaacgym_envs"
    wandb_entity: str = ""
    wandb_group: str = ""
    wandb_name: str = ""
    wandb_tags: List[str] = field(default_factory=list)  # tags of the wandb run
    wandb_logcode_dir: str = ""  # non-empty: upload the code under this folder to the wandb run
    capture_video: bool = False
    capture_video_freq: int = 1464
    capture_video_len: int = 100
    # auto: OpenGL (EGL/OSMesa) when it works here, else MuJoCo Warp's batched renderer; gl; batched (no GL needed)
    capture_video_renderer: str = "auto"
    capture_video_grid: int = 1  # > 1: each frame tiles worlds 0..K-1 side by side (a policy's spread at a glance)
    capture_video_camera: str = ""  # an MJCF camera; empty: the free camera (gl) or the model's first camera (batched)
    multi_gpu: bool = False
    randomize: Optional[bool] = None  # alias of task.randomize (null: keep the task YAML's value)
    physics: Optional[str] = None  # auto | warp | mujoco (MuJoCo C); null keeps task.sim.physics (auto)
    physics_threads: Optional[int] = None  # MuJoCo C's threads; null keeps task.sim.physics_threads (every core)
    verbose: bool = False  # also print rl_games' own output (fps lines, checkpoint saves, start-up details)
    # Isaac Gym only (IGNORED_ISAACGYM_KEYS): null unless given; a given one prints that it is ignored.
    pipeline: Optional[str] = None
    physics_engine: Optional[str] = None
    force_render: Optional[bool] = None
    graphics_device_id: Optional[int] = None
    num_threads: Optional[int] = None
    solver_type: Optional[int] = None
    num_subscenes: Optional[int] = None
    task: Any = None
    train: Any = None

    def __post_init__(self) -> None:
        if self.num_envs is not None:
            _positive("", num_envs=self.num_envs)
        if self.max_iterations is not None:
            _positive("", max_iterations=self.max_iterations)
        _positive("", test_steps=self.test_steps, capture_video_freq=self.capture_video_freq,
                  capture_video_len=self.capture_video_len, capture_video_grid=self.capture_video_grid)
        if self.capture_video_renderer not in VIDEO_RENDERERS:
            raise ConfigError(f"capture_video_renderer={self.capture_video_renderer!r} is not allowed; allowed: "
                              f"{', '.join(VIDEO_RENDERERS)}")
        if self.seed < -1:
            raise ConfigError(f"seed={self.seed} is not allowed: it must be >= 0, or -1 for a random seed")
        for name in ("sim_device", "rl_device"):
            value = getattr(self, name)
            if not re.fullmatch(r"auto|cpu|cuda(:\d+)?", value):
                raise ConfigError(f"{name}={value!r} is not a device; allowed: {DEVICE_HELP}")
        if self.test and not self.checkpoint:
            raise ConfigError("test=True needs checkpoint=PATH (a .pth under runs/<run>/nn/)")
        if self.sigma is not None:
            _positive("", sigma=self.sigma)
        check_physics(self.physics, self.physics_threads)

    def notes(self) -> list[str]:
        """One line for each given key that does something other than in IsaacGymEnvs (printed at start-up)."""
        lines = [f"note: {key}={getattr(self, key)} is ignored here: {why}"
                 for key, why in IGNORED_ISAACGYM_KEYS.items() if getattr(self, key) is not None]
        if self.sigma is not None and self.test:
            lines.append(f"note: sigma={self.sigma} is ignored by test=True: playback uses the policy's mean action")
        return lines


def pick_seed(seed: int) -> int:
    """`seed`, or for -1 (IsaacGymEnvs: random) a fresh random seed, printed so that the run can be repeated."""
    if seed != -1:
        return seed
    picked = random.SystemRandom().randrange(2**31)
    print(f"seed=-1: picked seed {picked} (pass seed={picked} to repeat this run)")
    return picked


VIDEO_RENDERERS = ("auto", "gl", "batched")


def _strip_dotted(key: str) -> str:
    return key.lstrip(".")


def _schema_error(error: Exception, prefix: str, source: str) -> ConfigError:
    """Turn an OmegaConf merge error into one line naming the key and what is allowed."""
    key = _strip_dotted(f"{prefix}.{error.full_key}" if getattr(error, "full_key", None) else prefix)
    if isinstance(error, ConfigKeyError):
        allowed = _allowed_keys(error)
        hint = difflib.get_close_matches(str(error.key), allowed, n=1)
        suggestion = f" Did you mean '{hint[0]}'?" if hint else ""
        return ConfigError(
            f"Unknown config key '{key}' ({source}).{suggestion} Allowed here: {', '.join(sorted(allowed))}"
        )
    message = str(error).splitlines()[0]
    return ConfigError(f"Bad value for '{key}' ({source}): {message}")


def _allowed_keys(error: ConfigKeyError) -> list[str]:
    obj_type = getattr(error, "object_type", None)
    if obj_type is not None and is_dataclass(obj_type):
        return [f.name for f in fields(obj_type)]
    return []


def merge_into_schema(schema: type, values: DictConfig | dict, prefix: str, source: str) -> Any:
    """Merge `values` into dataclass `schema` and instantiate it (running its range checks)."""
    try:
        merged = OmegaConf.merge(OmegaConf.structured(schema), values)
        return OmegaConf.to_object(merged)
    except (ConfigKeyError, ValidationError) as error:
        raise _schema_error(error, prefix, source) from None
    except ConfigError as error:  # a range check of the schema: say which file the task's values came from
        if prefix != "task" or source in str(error):
            raise
        raise ConfigError(f"{error} ({source})") from None


def check_train_config(train: dict, task_name: str, source: str | None = None) -> None:
    """Reject misspelled keys and mistyped values in the resolved train config (the libraries ignore unknown keys
    and convert values late), with the check its `train.library` (default rl_games) registered. `source`: the file
    `train=` chose (default: the task's shipped one)."""
    registry.train_config_check(str(train.get("library", "rl_games")))(train, task_name, source)


def map_seq_len(config: dict) -> None:
    """IsaacGymEnvs' YAMLs say `seq_len`; rl_games 1.6.5 reads `seq_length` (and only warns about `seq_len`).
    A given `seq_len` becomes `seq_length` (the RNN's BPTT length; unused by the MLP policies shipped here)."""
    if "seq_len" in config:
        config["seq_length"] = config.pop("seq_len")


# -- population-based training (isaacgym_envs/pbt/ runs it; docs/pbt.md documents it)
# The functions a `pbt.mutation` entry may name (isaacgym_envs/pbt/mutation.py defines them, IsaacGymEnvs' set).
MUTATION_FUNCTIONS = ("mutate_float", "mutate_float_min_1", "mutate_eps_clip", "mutate_mini_epochs", "mutate_discount")


@dataclass
class PbtConfig:
    """IsaacGymEnvs' `pbt` group (cfg/pbt/pbt_default.yaml explains each key); `enabled: false` turns PBT off."""

    enabled: bool = False
    policy_idx: int = 0  # this learner's index, 0..num_policies-1
    num_policies: int = 8
    workspace: str = "pbt_workspace"  # relative: inside the run dir's parent; absolute: as given
    dbg_mode: bool = False
    interval_steps: int = 10_000_000  # env steps between PBT iterations
    start_after: int = 10_000_000  # env steps after a (re)start before a replacement
    initial_delay: int = 20_000_000  # env steps from the very start before a replacement
    replace_fraction_worst: float = 0.125
    replace_fraction_best: float = 0.3
    replace_threshold_frac_std: float = 0.5
    replace_threshold_frac_absolute: float = 0.05
    mutation_rate: float = 0.15
    change_min: float = 1.1
    change_max: float = 1.5
    mutation: Dict[str, str] = field(default_factory=dict)  # config path -> one of MUTATION_FUNCTIONS

    def __post_init__(self) -> None:
        _positive("pbt", num_policies=self.num_policies, interval_steps=self.interval_steps)
        if not 0 <= self.policy_idx < self.num_policies:
            raise ConfigError(f"pbt.policy_idx={self.policy_idx} is not allowed: it must be in "
                              f"0..{self.num_policies - 1} (pbt.num_policies={self.num_policies})")
        for name in ("start_after", "initial_delay", "replace_threshold_frac_std", "replace_threshold_frac_absolute"):
            if getattr(self, name) < 0:
                raise ConfigError(f"pbt.{name}={getattr(self, name)} is not allowed: it must be >= 0")
        for name in ("replace_fraction_worst", "replace_fraction_best"):
            if not 0 < getattr(self, name) <= 1:
                raise ConfigError(f"pbt.{name}={getattr(self, name)} is not allowed: it must be in (0, 1]")
        if not 0 <= self.mutation_rate <= 1:
            raise ConfigError(f"pbt.mutation_rate={self.mutation_rate} is not allowed: it must be in [0, 1]")
        if not 1 <= self.change_min <= self.change_max:
            raise ConfigError(f"pbt.change_min={self.change_min}, pbt.change_max={self.change_max} are not allowed: "
                              f"they must satisfy 1 <= change_min <= change_max")
        if not self.workspace:
            raise ConfigError("pbt.workspace is empty: name the folder the learners share")
        for key, name in self.mutation.items():
            if name not in MUTATION_FUNCTIONS:
                raise ConfigError(f"pbt.mutation: {key}: {name!r} is not a mutation function; allowed: "
                                  f"{', '.join(MUTATION_FUNCTIONS)}")
            if not key.startswith(("task.", "train.")):
                raise ConfigError(f"pbt.mutation: {key!r} is not allowed: PBT mutates task.* and train.* values")


@dataclass
class ValidatedConfig:
    """The run's config after validation: typed top level, typed task, raw (but key-checked) train dict, the task's
    class, and the whole config resolved to plain values (what a run writes to its config.yaml)."""

    top: TopLevelConfig
    task: TaskConfig
    train: dict
    task_class: type
    resolved: dict
    files: Dict[str, str] = field(default_factory=dict)  # config group -> the file it came from (config_files.py)
    notes: List[str] = field(default_factory=list)  # IsaacGymEnvs keys that do nothing here, printed at start-up
    pbt: PbtConfig = field(default_factory=PbtConfig)  # population-based training (`pbt` group; off by default)


def _resolved(node: DictConfig, group: str, source: str) -> Any:
    """`node` resolved to plain values; a failing interpolation (an unknown resolver, a missing key) is one line
    naming the key and the file it is in."""
    try:
        return OmegaConf.to_container(node, resolve=True)
    except OmegaConfBaseException as error:
        key = getattr(error, "full_key", None) or group
        key = key if not group or key.startswith(group) else f"{group}.{key}"
        message = str(error).strip().splitlines()[0]
        raise ConfigError(f"Bad value for '{key}' ({source}): {message}") from None


def validate_config(cfg: DictConfig, files: Dict[str, str] | None = None) -> ValidatedConfig:
    """Validate the composed config; raises ConfigError with a one-line message on the first problem.

    The top level and the train keys are checked first: they need no task module, so their mistakes are reported
    before the task's (and with it torch's and the simulator's) import. `files` maps each config group to the file
    Hydra took it from (`config_files.chosen_files`), so messages name that file; without it, the shipped names.
    """
    if cfg.get("task") is None or cfg.task.get("name") is None:
        raise ConfigError("No task selected: pass task=<name>")
    files = dict(files or {})
    task_name = str(cfg.task.name)
    task_source = files.get("task", f"cfg/task/{task_name}.yaml")
    train_source = files.get("train")
    top_values = {k: v for k, v in cfg.items() if k not in ("task", "train", "pbt")}
    top_source = "command line or " + files.get("", "cfg/config.yaml")
    top = merge_into_schema(TopLevelConfig, top_values, "", top_source)
    pbt = merge_into_schema(PbtConfig, cfg.get("pbt") or {}, "pbt", files.get("pbt", "cfg/pbt or the command line"))
    train = _resolved(cfg.train, "train", train_source or f"cfg/train/{task_name}PPO.yaml")
    check_train_config(train, task_name, train_source)
    train_source = train_source or f"cfg/train/{task_name}PPO.yaml"
    for group in cfg:
        if group not in ("task", "train") and isinstance(cfg[group], DictConfig):  # pbt, ...: a group's own file
            _resolved(cfg[group], str(group), files.get(str(group), top_source))
    library = train.get("library", "rl_games")
    algo = (train.get("params") or {}).get("algo", {}).get("name") if library == "rl_games" else library
    if pbt.enabled and algo != "a2c_continuous":
        raise ConfigError(f"pbt=pbt_default trains rl_games' PPO (train=<Task>PPO), not {algo}; or pass pbt=no_pbt")
    task_values = _resolved(cfg.task, "task", task_source)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    notes = ige_compat.train_notes(train, top.checkpoint, train_source, top.test)
    if "params" in train:  # rl_games; the other libraries' configs hold their own `runner:` section
        map_seq_len(train["params"]["config"])
        map_seq_len(resolved["train"]["params"]["config"])
    class_path = task_values.pop("class", None)
    if class_path is None and task_name not in registry.TASKS:
        raise ConfigError(f"{task_source} names no task class: add class: 'pkg.module:Class' (the "
                          f"registered tasks are {', '.join(sorted(registry.TASKS))})")
    cls = registry.task_class(task_name, class_path)
    env_keys = set(OmegaConf.structured(cls.config_class).env.keys())
    task_values, task_notes = ige_compat.translate_task(task_values, task_name, task_source, env_keys,
                                                        set(_default_physics()))
    if top.num_envs is not None:
        task_values.setdefault("env", {})["numEnvs"] = top.num_envs
    if top.randomize is not None:
        task_values["randomize"] = top.randomize
    for key in ("physics", "physics_threads"):
        if getattr(top, key) is not None:
            task_values.setdefault("sim", {})[key] = getattr(top, key)
    task = merge_into_schema(cls.config_class, task_values, "task", task_source)
    return ValidatedConfig(top=top, task=task, train=train, task_class=cls, resolved=resolved, files=files,
                           notes=[*task_notes, *notes], pbt=pbt)


# -- value types of the train config: rl_games (and SAC, rsl_rl, skrl) read these values without checking them, so a
# `learning_rate=fast` would fail as a traceback after the simulator loaded. Checked with the keys, before any work.
NUMBER = float  # an int or a float (never a bool)
_TYPE_WORDS = {NUMBER: "a number", int: "an integer", bool: "true or false", str: "a string",
               dict: "a mapping (key: value)", list: "a list"}


def type_problem(value: Any, expected: Any) -> str | None:
    """What `value` should be instead ('a number', 'an integer', ...), or None if it is a value of type `expected`.

    `expected`: NUMBER (int or float), int, bool, str, dict, list, or a tuple of allowed types and literal values
    (None among them allows null). bool is never a number, and a number is never a bool.
    """
    choices = expected if isinstance(expected, tuple) else (expected,)
    for choice in choices:
        if isinstance(choice, type):
            if choice is bool and isinstance(value, bool):
                return None
            if choice in (NUMBER, int) and isinstance(value, bool):
                continue
            if isinstance(value, (int, float) if choice is NUMBER else choice):
                return None
            if choice in (dict, list) and value is None:  # an empty YAML section
                return None
        elif value == choice and type(value) is type(choice):
            return None
    words = [_TYPE_WORDS.get(c, getattr(c, "__name__", str(c))) if isinstance(c, type) else
             ("null" if c is None else repr(c)) for c in choices]
    return " or ".join(words)


def check_value_types(values: dict, types: dict[str, Any], prefix: str, source: str) -> None:
    """One line for the first value of `values` whose type is not its entry in `types` (keys not in it: unchecked)."""
    for key, value in values.items():
        if key in types:
            wanted = type_problem(value, types[key])
            if wanted is not None:
                raise ConfigError(f"{prefix}.{key}={value!r} is not allowed: it must be {wanted} ({source})")


_ANNOTATION_TYPES = {"float": NUMBER, "int": int, "bool": bool, "str": str, "dict": dict, "list": list, "tuple": list,
                     "None": None}


def annotation_type(annotation: Any) -> Any:
    """The `type_problem` spec of a simple annotation ('float', 'dict | None', int, ...), for libraries whose
    signatures or config dataclasses carry the types (rsl_rl, skrl); None for anything else (left unchecked)."""
    text = annotation if isinstance(annotation, str) else getattr(annotation, "__name__", str(annotation))
    parts = []
    for part in text.replace("Optional[", "None | ").replace("]", "").split("|"):
        name = part.strip().split("[", 1)[0]
        if name not in _ANNOTATION_TYPES:
            return None
        parts.append(_ANNOTATION_TYPES[name])
    return tuple(parts) if len(parts) > 1 else parts[0]


def task_value_problem(key: str, value: Any, yaml_value: Any, source: str) -> None:
    """One line if a command-line `task.KEY=value` is not of the kind of the task YAML's value there (a number stays
    a number, true/false stays a bool, a list a list, a mapping a mapping); strings and nulls in the YAML are left to
    the task's schema, which checks every value again once the task module is imported."""
    if isinstance(yaml_value, bool):
        spec: Any = bool
    elif isinstance(yaml_value, (int, float)):
        spec = NUMBER
    elif isinstance(yaml_value, (list, dict)):
        spec = type(yaml_value)
    else:
        return
    wanted = type_problem(value, spec)
    if spec is bool and type(value) is int and value in (0, 1):  # the schema's bool takes 0 and 1 as well
        return
    if wanted is not None and not (spec in (list, dict) and value is None):
        raise ConfigError(f"{key}={value!r} is not allowed: it must be {wanted}, as in {source} ({yaml_value!r})")
