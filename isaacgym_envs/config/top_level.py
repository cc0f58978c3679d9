"""The top level: the IsaacGymEnvs names users already type (`num_envs`, `seed`, `headless`, ...), and the Isaac
Gym-only ones, accepted with a note."""

from __future__ import annotations

import random
import re
from dataclasses import dataclass, field
from typing import Any, List, Literal, Optional, get_args

from isaacgym_envs.config.sim import check_physics
from isaacgym_envs.config.values import require_positive
from isaacgym_envs.config.viewer import ViewerConfig
from isaacgym_envs.utils.engines import PHYSICS_ENGINES
from isaacgym_envs.utils.errors import ConfigError

DEVICE_HELP = "auto, cpu, cuda, cuda:N"
VideoRenderer = Literal["auto", "gl", "batched"]  # capture_video_renderer (TopLevelConfig says what each is)
VIDEO_RENDERERS: tuple[VideoRenderer, ...] = get_args(VideoRenderer)

# IsaacGymEnvs top-level keys that only configure Isaac Gym (PhysX, its viewer and its GPU pipeline): accepted so that
# IsaacGymEnvs command lines run, and each one, when given, prints what it does here (nothing).
IGNORED_ISAACGYM_KEYS = {
    "pipeline": "the whole step (physics, observations, rewards) runs on sim_device",
    "physics_engine": "the simulator is MuJoCo; choose MuJoCo Warp or MuJoCo C with physics="
                      + "|".join(PHYSICS_ENGINES),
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
    viewer: ViewerConfig = field(default_factory=ViewerConfig)  # `viewer` group: gl (window) or web (browser)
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
    mujoco_engine: Optional[str] = None  # batch | rollout: how MuJoCo C steps; null keeps task.sim.mujoco_engine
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
            require_positive("", num_envs=self.num_envs)
        if self.max_iterations is not None:
            require_positive("", max_iterations=self.max_iterations)
        require_positive("", test_steps=self.test_steps, capture_video_freq=self.capture_video_freq,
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
            require_positive("", sigma=self.sigma)
        check_physics(self.physics, self.physics_threads, mujoco_engine=self.mujoco_engine)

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
