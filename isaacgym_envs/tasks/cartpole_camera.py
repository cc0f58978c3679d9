"""CartpoleCamera: Cartpole balanced from pixels (like Isaac Lab's Isaac-Cartpole-RGB-Camera-Direct).

The physics, reward, terminations and resets are Cartpole's (`assets/cartpole_camera.xml` has cartpole.xml's bodies
and motor, plus visual-only geoms and the camera "front"). What the policy sees is set by `task.env.observations`:

- default `[front/rgb]`: the camera's 64x64 RGB image alone, uint8 (N, 3 * frames, 64, 64), the last `frames` (2)
  images stacked along channels (oldest first), so velocities can be read from the difference;
- `[front/rgb, state]`: a dict {"front": image, "state": (N, 2)}, the state being the cart's position and
  velocity only (its motor encoder): the pole is still seen through the camera alone.

Rendering is MuJoCo Warp's batched ray tracer, on the GPU or on Warp's CPU device (isaacgym_envs/cameras.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List

import mujoco
import torch

from isaacgym_envs import ASSETS_DIR
from isaacgym_envs.config import CameraConfig, SimConfig
from isaacgym_envs.tasks.cartpole import Cartpole, CartpoleEnvConfig, CartpoleTaskConfig


def _front_camera() -> list[CameraConfig]:
    return [CameraConfig(name="front", width=64, height=64, modalities=["rgb"], dtype="uint8", frames=2)]


@dataclass
class CartpoleCameraEnvConfig(CartpoleEnvConfig):
    numEnvs: int = 1024
    cameras: List[CameraConfig] = field(default_factory=_front_camera)
    observations: List[str] = field(default_factory=lambda: ["front/rgb"])


@dataclass
class CartpoleCameraTaskConfig(CartpoleTaskConfig):
    name: str = "CartpoleCamera"
    env: CartpoleCameraEnvConfig = field(default_factory=CartpoleCameraEnvConfig)
    sim: SimConfig = field(default_factory=SimConfig)


class CartpoleCamera(Cartpole):
    """Observations: the camera image(s) of `task.env.observations`; "state" follows `obs_layout` (2 values)."""

    config_class = CartpoleCameraTaskConfig
    obs_layout: tuple[tuple[str, int], ...] = (
        ("cart_pos", 1),  # m along the rail
        ("cart_vel", 1),  # m/s
    )

    def create_model(self) -> mujoco.MjModel:
        return mujoco.MjModel.from_xml_path(str(ASSETS_DIR / "cartpole_camera.xml"))

    def compute_observations(self) -> None:
        torch.stack([self.cart_pos, self.cart_vel], dim=-1, out=self.obs_buf)
