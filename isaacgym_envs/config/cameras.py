"""`task.env.cameras` and the camera entries of `task.env.observations` (isaacgym_envs/cameras.py renders them;
docs/cameras.md documents them)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List, Literal, get_args

from isaacgym_envs.utils.errors import ConfigError

Modality = Literal["rgb", "depth", "segmentation"]
MODALITIES: tuple[Modality, ...] = get_args(Modality)
ImageDtype = Literal["uint8", "float32"]  # of the rgb tensor
IMAGE_DTYPES: tuple[ImageDtype, ...] = get_args(ImageDtype)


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
