"""The physics-engine choices, declared once for the config schemas (torch-free) and `isaacgym_envs.sim` (torch).

Here, below both, so that validating a config never imports torch or the simulator to learn what `physics=` allows.
"""

from __future__ import annotations

from typing import Literal, get_args

# `physics=`: which engine steps the worlds. auto: MuJoCo Warp when the simulation device is CUDA, MuJoCo C on the CPU.
PhysicsChoice = Literal["auto", "warp", "mujoco"]
PHYSICS_ENGINES: tuple[PhysicsChoice, ...] = get_args(PhysicsChoice)

Engine = Literal["warp", "mujoco"]  # what `resolve_physics` turns a choice into: MuJoCo Warp or MuJoCo C
ENGINES: tuple[Engine, ...] = get_args(Engine)

# `mujoco_engine=`: how physics=mujoco steps its worlds. batch: `mujoco.batch.Batch` (sim/mujoco_batch.py); rollout:
# `mujoco.rollout` (sim/mujoco_c.py). benchmarks/RESULTS.md "MuJoCo C engines" has the measurements behind the default.
MujocoEngine = Literal["batch", "rollout"]
MUJOCO_ENGINES: tuple[MujocoEngine, ...] = get_args(MujocoEngine)

# What `Simulation.step` recomputes after the substeps, since a MuJoCo step leaves derived quantities describing the
# state before the last integration: "none"; "kinematics": body/site poses (xpos, xquat, site_xpos, ...), cvel and
# the position/velocity-stage sensors of frames, joints and subtree quantities (on MuJoCo Warp, sensors that need
# collision, transmission, tendon velocities or accelerations, e.g. touch, keep the last substep's values; MuJoCo C
# runs a full forward pass for both modes); "forward": all of it, through a full forward pass.
RefreshMode = Literal["none", "kinematics", "forward"]
REFRESH_MODES: tuple[RefreshMode, ...] = get_args(RefreshMode)
