"""Domain randomization on the device, per world (`task.randomization`, active with `task.randomize`).

One file per concern, each taking the tensors and config it needs, never the task:
    sampler.py        the draws of one entry (range, distribution, schedule) on the task's seeded generator
    physics.py        per-world physics parameters, and `batch_sizes`: the Model fields to batch per world
    restitution.py    the coefficient of restitution: a bounce table measured with MuJoCo C, and its interpolation
    visual.py         camera jitter and visual jitter (colours, lights, textures), and `render_batch_sizes`
    perturbations.py  pushes, observation noise, action latency and noise
    slopes.py         ground slopes as a per-world tilt of gravity
    randomizer.py     `Randomizer`, the plan that builds the parts a config turns on and runs them for `VecTask`

Everything in the step is tensor work (no host sync, CUDA-graph safe).
"""

from isaacgym_envs.randomization.physics import NAMED_PARAMS, active_physics, batch_sizes
from isaacgym_envs.randomization.randomizer import Randomizer
from isaacgym_envs.randomization.restitution import interpolate, restitution_table
from isaacgym_envs.randomization.slopes import has_slopes, slope_gravity
from isaacgym_envs.randomization.visual import (
    CAMERA_POSE_FIELDS,
    VISUAL_FIELDS,
    camera_fields,
    jittered_cameras,
    randomizes_fovy,
    randomizes_visuals,
    render_batch_sizes,
)

__all__ = [
    "CAMERA_POSE_FIELDS",
    "NAMED_PARAMS",
    "VISUAL_FIELDS",
    "Randomizer",
    "active_physics",
    "batch_sizes",
    "camera_fields",
    "has_slopes",
    "interpolate",
    "jittered_cameras",
    "randomizes_fovy",
    "randomizes_visuals",
    "render_batch_sizes",
    "restitution_table",
    "slope_gravity",
]
