"""`task.randomization`'s schemas: physics parameters, pushes, noise, latency, camera and visual jitter, slopes.

Schemas only: isaacgym_envs/randomization.py applies them; docs/randomization.md documents them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Literal, get_args

from isaacgym_envs.config.values import require_positive
from isaacgym_envs.utils.errors import ConfigError

Distribution = Literal["uniform", "loguniform", "gaussian"]
DISTRIBUTIONS: tuple[Distribution, ...] = get_args(Distribution)
Operation = Literal["scaling", "additive", "absolute"]  # how a sample combines with the nominal value
OPERATIONS: tuple[Operation, ...] = get_args(Operation)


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


def default_physics() -> dict[str, RandomParamConfig]:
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
    physics: Dict[str, RandomParamConfig] = field(default_factory=default_physics)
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
        require_positive(f"{key}.push", interval=push.interval, duration=push.duration)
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
