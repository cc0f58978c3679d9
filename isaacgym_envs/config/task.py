"""`task`: the schema every task's config extends, with the shared `task.env` (each task's own keys: its file)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, List

from isaacgym_envs.config.cameras import CameraConfig, check_cameras
from isaacgym_envs.config.randomization import RandomizationConfig
from isaacgym_envs.config.sim import SimConfig
from isaacgym_envs.config.terrain import TerrainConfig
from isaacgym_envs.config.values import require_positive
from isaacgym_envs.ige_compat import IsaacGymEnvsTranslation
from isaacgym_envs.utils.errors import ConfigError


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
        self.check_shared_keys()

    def check_shared_keys(self) -> None:
        require_positive("task.env", numEnvs=self.numEnvs, numActions=self.numActions, episodeLength=self.episodeLength,
                         controlFrequencyInv=self.controlFrequencyInv, clipObservations=self.clipObservations,
                         clipActions=self.clipActions)
        check_cameras(self.cameras, self.observations)

    def __init_subclass__(cls, **kwargs) -> None:
        """A task's own `__post_init__` (its range checks) runs after these shared checks whether or not it calls
        `super().__post_init__()`: forgetting it must not let `task.env.episodeLength=0` train."""
        super().__init_subclass__(**kwargs)
        own = cls.__dict__.get("__post_init__")
        if own is None or getattr(own, "runs_shared_checks", False):
            return

        def post_init(self) -> None:
            EnvConfig.check_shared_keys(self)
            own(self)

        post_init.runs_shared_checks = True
        post_init.__doc__ = own.__doc__
        cls.__post_init__ = post_init


@dataclass
class TaskConfig:
    name: str = ""
    env: EnvConfig = field(default_factory=EnvConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    randomize: bool = False  # domain randomization on/off; what it varies is `randomization`
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)  # the ground: flat (default) or rough
    # What an IsaacGymEnvs YAML of this task holds beyond the shared keys (ige_compat.translate_task reads it);
    # a task whose IsaacGymEnvs version has keys of its own sets its own.
    isaacgymenvs: ClassVar[IsaacGymEnvsTranslation] = IsaacGymEnvsTranslation()
    # Whether the task's MJCF has a floor plane that `task.terrain` may replace (its create_model loads it with
    # VecTask.load_model); a task without one is flat only, and says so before anything is built.
    has_floor: ClassVar[bool] = False

    def __post_init__(self) -> None:
        if self.terrain.type != "flat" and not self.has_floor:
            raise ConfigError(f"task.terrain.type={self.terrain.type!r} is not allowed for {self.name}: its model has "
                              f"no floor for the ground to replace; allowed: flat")
