"""Go1: Unitree's Go1 walks to velocity commands, on flat ground or `task.terrain`'s (mjlab's Go1 velocity task).

The legged stack of AnymalTerrain (tasks/anymal_terrain.py) on assets/unitree_go1/go1.xml (mjlab 1.6.0's model, see
its PROVENANCE.md): the same observation recipe (base velocity, gravity, command, joints, 140-point height scan, last
actions; the scan reads the base height on flat ground), reward terms, pushes, noise, terrain curriculum and tracking
logs. What is the robot's own comes from mjlab's go1_constants.py: per-joint servo gains and action scales
(`control.stiffness` / `damping` / `actionScale` map joint-name patterns to values), the standing pose, 5 ms physics
steps with 4 per 50 Hz control step, and the command ranges of mjlab's velocity task.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Callable, ClassVar, Dict, List

from isaacgym_envs.tasks.anymal import BaseInitStateConfig
from isaacgym_envs.tasks.anymal_terrain import (
    AnymalTerrain,
    AnymalTerrainEnvConfig,
    AnymalTerrainTaskConfig,
    TerrainCommandRangesConfig,
    TerrainCommandsConfig,
    TerrainLearnConfig,
)
from isaacgym_envs.utils.errors import ConfigError

LEGS = ("FR", "FL", "RR", "RL")
JOINT_NAMES = [f"{leg}_{part}_joint" for leg in LEGS for part in ("hip", "thigh", "calf")]  # the MJCF's order


def match_joints(values: Dict[str, float], joint_names: List[str], key: str) -> List[float]:
    """Per joint of `joint_names`, the value of the first pattern of `values` (regex -> value) that matches its whole
    name; one line naming the joints no pattern matches."""
    out, unmatched = [], []
    for name in joint_names:
        hit = next((value for pattern, value in values.items() if re.fullmatch(pattern, name)), None)
        unmatched += [name] if hit is None else []
        out.append(hit)
    if unmatched:
        raise ConfigError(f"{key}: no pattern of {list(values)} matches joints {unmatched}")
    return out


def require_joint_map(path: str, values: Dict[str, float], requirement: str, valid: Callable[[float], bool]) -> None:
    """One line unless `values` (the config key `path`) maps joint-name patterns to values that are all `valid`."""
    if not values or not all(valid(v) for v in values.values()):
        raise ConfigError(f"{path}={dict(values)} is not allowed: it must map joint-name patterns to {requirement}")


@dataclass
class JointGroupControlConfig:
    """The joints' PD drive per group: each map is joint-name regex -> value (the first pattern that matches a whole
    name wins; every joint must match), as mjlab's actuator configs give them."""

    # N m/rad, the servos' kp: go1_constants.py STIFFNESS_HIP / STIFFNESS_KNEE (armature x (2 pi 10 Hz)^2)
    stiffness: Dict[str, float] = field(default_factory=lambda: {".*_calf_joint": 35.7643, ".*": 15.8952})
    # N m s/rad, kv: DAMPING_HIP / DAMPING_KNEE (2 x 2.0 x armature x 2 pi 10 Hz)
    damping: Dict[str, float] = field(default_factory=lambda: {".*_calf_joint": 2.27683, ".*": 1.01192})
    # rad per unit of action: GO1_ACTION_SCALE, 0.25 x effort limit / kp
    actionScale: Dict[str, float] = field(default_factory=lambda: {".*_calf_joint": 0.248502, ".*": 0.372753})
    decimation: int = 4  # physics steps per control step (mjlab's velocity task); controlFrequencyInv x sim.substeps
    controlFrequencyInv: int = 1  # follows decimation

    def __post_init__(self) -> None:
        for key in ("stiffness", "damping", "actionScale"):
            require_joint_map(f"task.env.control.{key}", getattr(self, key), "values > 0 (damping >= 0)",
                              (lambda v: v >= 0) if key == "damping" else (lambda v: v > 0))


def _go1_pose() -> Dict[str, float]:
    """go1_constants.py INIT_STATE: thighs 0.9, calves -1.8, right hips 0.1, left hips -0.1 (rad)."""
    hips = {"FR": 0.1, "FL": -0.1, "RR": 0.1, "RL": -0.1}
    return {f"{leg}_{part}_joint": {"hip": hips[leg], "thigh": 0.9, "calf": -1.8}[part]
            for leg in LEGS for part in ("hip", "thigh", "calf")}


@dataclass
class Go1CommandRangesConfig(TerrainCommandRangesConfig):
    """mjlab's velocity task: vx, vy in [-1, 1] m/s, yaw rate in [-0.5, 0.5] rad/s."""

    yaw: List[float] = field(default_factory=lambda: [-0.5, 0.5])  # rad/s (heading_command false)


@dataclass
class Go1CommandsConfig(TerrainCommandsConfig):
    resampling_time: float = 5.0  # s (mjlab draws 3-8 s)
    standing_fraction: float = 0.1  # mjlab's rel_standing_envs
    forward_fraction: float = 0.2  # mjlab's rel_forward_envs
    zero_below: float = 0.0
    heading_command: bool = False  # the third column is a yaw rate


@dataclass
class Go1LearnConfig(TerrainLearnConfig):
    torqueRewardScale: float = -0.0002  # per (N m)^2: Go1's torques are ~1/3 of ANYmal's
    # mjlab's Go1 sets its air-time weight to 0. IsaacGymEnvs' term pays (air time - 0.5 s) at each touchdown, and
    # Go1's natural swings are shorter than 0.5 s, so it charges every step: with 0.5 the policy stands
    # (lin_vel_error 0.70 after 100 CPU epochs, 0.69 after 598 GPU epochs); with 0 the same CPU run reaches 0.34.
    feetAirTimeRewardScale: float = 0.0
    episodeLength_s: float = 20.0


@dataclass
class Go1EnvConfig(AnymalTerrainEnvConfig):
    robot: ClassVar[str] = "Unitree Go1"
    robot_joints: ClassVar[tuple[str, ...]] = tuple(JOINT_NAMES)
    baseInitState: BaseInitStateConfig = field(
        default_factory=lambda: BaseInitStateConfig(pos=[0.0, 0.0, 0.278]))  # go1_constants.py INIT_STATE
    randomCommandVelocityRanges: Go1CommandRangesConfig = field(default_factory=Go1CommandRangesConfig)
    commands: Go1CommandsConfig = field(default_factory=Go1CommandsConfig)
    control: JointGroupControlConfig = field(default_factory=JointGroupControlConfig)
    defaultJointAngles: Dict[str, float] = field(default_factory=_go1_pose)
    learn: Go1LearnConfig = field(default_factory=Go1LearnConfig)

    def task_class(self) -> type:
        return Go1


@dataclass
class Go1TaskConfig(AnymalTerrainTaskConfig):
    name: str = "Go1"
    env: Go1EnvConfig = field(default_factory=Go1EnvConfig)
    # sim: AnymalTerrain's 50 Hz control in 5 ms physics steps, which is mjlab's (timestep 0.005, decimation 4)


class Go1(AnymalTerrain):
    """Track each world's velocity command with Unitree's Go1 (12 joints, FR, FL, RR, RL). Observations follow
    `obs_layout` (AnymalTerrain's 188 values); actions (12) are joint-position targets, per-joint action scale x action
    + defaultJointAngles, tracked by the MJCF's servos."""

    config_class = Go1TaskConfig
    model_path = "unitree_go1/go1.xml"
    root_joint = "floating_base_joint"
    joint_names = JOINT_NAMES
    termination_sensors = ["trunk_contact"]
    base_sensors = ["trunk_contact"]
    knee_sensors = [f"{leg}_thigh_contact" for leg in LEGS]
    foot_sensors = [f"{leg}_foot_contact" for leg in LEGS]
    hip_joints = [f"{leg}_hip_joint" for leg in LEGS]
    base_height_target = 0.278  # m, go1_constants.py INIT_STATE
    # joints reset to the standing pose exactly (mjlab's velocity task: reset_joints_by_offset, position_range (0, 0)).
    # IsaacGymEnvs' default x U(0.5, 1.5) puts Go1's calves anywhere in -0.9 to -2.7 rad, and at zero actions the
    # robot then tips over within about 3 s; from the pose itself it stands.
    reset_dof_pos_scale = (1.0, 1.0)

    @classmethod
    def joint_gains(cls, cfg: Go1TaskConfig) -> dict[str, list[float]]:
        """Per joint: `control.stiffness` / `damping` / `actionScale` resolved by pattern."""
        control, names = cfg.env.control, cls.joint_names
        return {"kp": match_joints(control.stiffness, names, "task.env.control.stiffness"),
                "kd": match_joints(control.damping, names, "task.env.control.damping"),
                "action_scale": match_joints(control.actionScale, names, "task.env.control.actionScale")}
