"""G1: Unitree's G1 humanoid (29 joints) walks to velocity commands, on flat ground or `task.terrain`'s.

Go1's legged stack (tasks/go1.py, itself AnymalTerrain's) on assets/unitree_g1/g1.xml (mjlab 1.6.0's model, see its
PROVENANCE.md), with mjlab's g1_constants.py gains, action scales and knees-bent pose, plus the humanoid's terms, each
logged as `reward_terms/<name>`:
- `feet_slide`: sum over feet on the ground of |v_xy| of the foot (m/s), legged_gym's feet_slide;
- `feet_clearance`: sum over feet of (height above ground - target)^2 x |v_xy| while the xy command is above 0.05 m/s
  (mjlab's feet_clearance: a swinging foot should be at `feetClearanceTarget`);
- `upright`: exp(-|torso up axis_xy|^2 / 0.2), 1 upright (mjlab's upright on the torso);
- `joint_limits`: rad past the soft joint limits (the middle 90% of each range, mjlab's soft_joint_pos_limit_factor);
- `arm_pose`: squared distance of the 14 arm joints from the default pose (rad^2);
- `self_collision`: the number of contacts between the robot's own geoms;
- `pose`: exp(-mean over the 29 joints of ((angle - default) / std)^2), the std per joint tighter when the command
  asks for standing than for walking or running (mjlab's variable_posture, its G1 stds);
- `angular_momentum`: |whole-body angular momentum about the pelvis' subtree com|^2 (mjlab's angular_momentum_penalty).
An episode ends when the pelvis, torso or a knee touches the ground, or the torso tilts past 70 degrees (mjlab's
fell_over). Foot positions and velocities come from the MJCF's frame sensors (computed in the physics step, as the
contact sensors are).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Dict

import torch

from isaacgym_envs.tasks.anymal import BaseInitStateConfig
from isaacgym_envs.tasks.anymal_terrain import NUM_SCAN_POINTS, clipped_reward, legged_terms
from isaacgym_envs.tasks.base.contacts import ContactSensors, sensor_view
from isaacgym_envs.tasks.go1 import (
    Go1,
    Go1EnvConfig,
    Go1LearnConfig,
    Go1TaskConfig,
    JointGroupControlConfig,
    match_joints,
    require_joint_map,
)
from isaacgym_envs.utils.errors import ConfigError

SIDES = ("left", "right")
LEG_JOINTS = [f"{side}_{j}_joint" for side in SIDES
              for j in ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")]
WAIST_JOINTS = ["waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint"]
ARM_JOINTS = [f"{side}_{j}_joint" for side in SIDES
              for j in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch",
                        "wrist_yaw")]
JOINT_NAMES = LEG_JOINTS + WAIST_JOINTS + ARM_JOINTS  # the MJCF's order
UPRIGHT_STD2 = 0.2  # mjlab's upright std^2
FELL_OVER_COS = math.cos(math.radians(70.0))  # the torso's up axis z below this: fallen (mjlab's bad_orientation)
SOFT_LIMIT_FACTOR = 0.9  # mjlab's soft_joint_pos_limit_factor
CLEARANCE_MIN_COMMAND = 0.05  # m/s (mjlab's command_threshold)
FOOT_CONTACT_FORCE = 1.0  # N: a foot is on the ground
HUMANOID_TERMS = ("feet_slide", "feet_clearance", "upright", "joint_limits", "arm_pose", "self_collision", "pose",
                  "angular_momentum")

# g1_constants.py: armature classes by joint pattern (first match wins), their kp (armature x (2 pi 10 Hz)^2), kv
# (2 x 2.0 x armature x 2 pi 10 Hz) and action scale (0.25 x effort / kp)
_GROUPS = [(".*wrist_(pitch|yaw).*", 16.7783, 1.06814, 0.0745009),  # 4010
           ("(waist_(pitch|roll)|.*ankle_(pitch|roll)).*", 28.5012, 1.81445, 0.438577),  # 2 x 5020
           ("(.*hip_(pitch|yaw)|waist_yaw).*", 40.1792, 2.55789, 0.547546),  # 7520-14
           (".*(hip_roll|knee).*", 99.0984, 6.3088, 0.350661),  # 7520-22
           (".*", 14.2506, 0.907223, 0.438577)]  # 5020: shoulders, elbows, wrist roll


# mjlab's G1 velocity task (config/g1/env_cfgs.py): the pose term's std (rad) per joint pattern and speed regime
POSE_STD_STANDING = {".*": 0.05}
POSE_STD_WALKING = {".*hip_pitch.*": 0.3, ".*hip_roll.*": 0.15, ".*hip_yaw.*": 0.15, ".*knee.*": 0.35,
                    ".*ankle_pitch.*": 0.25, ".*ankle_roll.*": 0.1, ".*waist_yaw.*": 0.2, ".*waist_roll.*": 0.08,
                    ".*waist_pitch.*": 0.1, ".*shoulder_pitch.*": 0.15, ".*shoulder_roll.*": 0.15,
                    ".*shoulder_yaw.*": 0.1, ".*elbow.*": 0.15, ".*wrist.*": 0.3}
POSE_STD_RUNNING = {".*hip_pitch.*": 0.5, ".*hip_roll.*": 0.2, ".*hip_yaw.*": 0.2, ".*knee.*": 0.6,
                    ".*ankle_pitch.*": 0.35, ".*ankle_roll.*": 0.15, ".*waist_yaw.*": 0.3, ".*waist_roll.*": 0.08,
                    ".*waist_pitch.*": 0.2, ".*shoulder_pitch.*": 0.5, ".*shoulder_roll.*": 0.2,
                    ".*shoulder_yaw.*": 0.15, ".*elbow.*": 0.35, ".*wrist.*": 0.3}


def _gains(column: int) -> Dict[str, float]:
    return {group[0]: group[column] for group in _GROUPS}


def _g1_pose() -> Dict[str, float]:
    """g1_constants.py KNEES_BENT_KEYFRAME (rad); every other joint 0."""
    pose = {name: 0.0 for name in JOINT_NAMES}
    for side in SIDES:
        pose.update({f"{side}_hip_pitch_joint": -0.312, f"{side}_knee_joint": 0.669,
                     f"{side}_ankle_pitch_joint": -0.363, f"{side}_elbow_joint": 0.6,
                     f"{side}_shoulder_pitch_joint": 0.2})
    pose.update({"left_shoulder_roll_joint": 0.2, "right_shoulder_roll_joint": -0.2})
    return pose


@dataclass
class G1ControlConfig(JointGroupControlConfig):
    stiffness: Dict[str, float] = field(default_factory=lambda: _gains(1))  # N m/rad
    damping: Dict[str, float] = field(default_factory=lambda: _gains(2))  # N m s/rad
    actionScale: Dict[str, float] = field(default_factory=lambda: _gains(3))  # G1_ACTION_SCALE


@dataclass
class G1LearnConfig(Go1LearnConfig):
    allowKneeContacts: bool = False  # a knee on the ground ends the episode
    # AnymalTerrain's terms, mjlab's weights where it has the term (each x the control period)
    linearVelocityXYRewardScale: float = 2.0  # mjlab track_linear_velocity
    angularVelocityZRewardScale: float = 2.0  # mjlab track_angular_velocity
    linearVelocityZRewardScale: float = -2.0
    angularVelocityXYRewardScale: float = -0.05  # mjlab body_ang_vel
    torqueRewardScale: float = -0.00001
    actionRateRewardScale: float = -0.1  # mjlab action_rate_l2
    feetAirTimeRewardScale: float = 0.0  # mjlab's G1: 0; (air time - 0.5 s) charges every shorter step
    kneeCollisionRewardScale: float = 0.0
    # the humanoid's terms
    feetSlideRewardScale: float = -0.1  # mjlab foot_slip
    feetClearanceRewardScale: float = -2.0  # mjlab foot_clearance
    feetClearanceTarget: float = 0.1  # m (mjlab's target_height)
    uprightRewardScale: float = 1.0  # mjlab upright
    jointLimitRewardScale: float = -1.0  # mjlab dof_pos_limits
    armPoseRewardScale: float = -0.1
    selfCollisionRewardScale: float = -1.0  # mjlab self_collisions
    poseRewardScale: float = 1.0  # mjlab pose (variable_posture)
    poseStdStanding: Dict[str, float] = field(default_factory=lambda: dict(POSE_STD_STANDING))  # rad
    poseStdWalking: Dict[str, float] = field(default_factory=lambda: dict(POSE_STD_WALKING))  # rad
    poseStdRunning: Dict[str, float] = field(default_factory=lambda: dict(POSE_STD_RUNNING))  # rad
    poseWalkingSpeed: float = 0.05  # |command_xy| + |yaw rate| from which the walking stds apply (mjlab's)
    poseRunningSpeed: float = 1.5  # and the running stds
    angularMomentumRewardScale: float = -0.02  # mjlab angular_momentum

    def __post_init__(self) -> None:
        super().__post_init__()
        for key in ("poseStdStanding", "poseStdWalking", "poseStdRunning"):
            require_joint_map(f"task.env.learn.{key}", getattr(self, key), "stds > 0 (rad)", lambda v: v > 0)
        if not 0 <= self.poseWalkingSpeed <= self.poseRunningSpeed:
            raise ConfigError(f"task.env.learn.poseWalkingSpeed={self.poseWalkingSpeed}, poseRunningSpeed="
                              f"{self.poseRunningSpeed} are not allowed: they need 0 <= walking <= running")


@dataclass
class G1EnvConfig(Go1EnvConfig):
    robot: ClassVar[str] = "Unitree G1"
    robot_joints: ClassVar[tuple[str, ...]] = tuple(JOINT_NAMES)
    numObservations: int = 12 + 3 * len(JOINT_NAMES) + NUM_SCAN_POINTS  # 239
    numActions: int = len(JOINT_NAMES)
    baseInitState: BaseInitStateConfig = field(
        default_factory=lambda: BaseInitStateConfig(pos=[0.0, 0.0, 0.76]))  # KNEES_BENT_KEYFRAME
    control: G1ControlConfig = field(default_factory=G1ControlConfig)
    defaultJointAngles: Dict[str, float] = field(default_factory=_g1_pose)
    learn: G1LearnConfig = field(default_factory=G1LearnConfig)

    def task_class(self) -> type:
        return G1


@dataclass
class G1TaskConfig(Go1TaskConfig):
    name: str = "G1"
    env: G1EnvConfig = field(default_factory=G1EnvConfig)


# -- the humanoid's reward terms: pure functions of named tensors (N worlds, F feet) --------------------------------
def feet_slide(foot_vel_w: torch.Tensor, foot_contact: torch.Tensor) -> torch.Tensor:
    """(N,) m/s: sum over the feet on the ground (foot_contact (N, F) bool) of their horizontal speed; foot_vel_w
    (N, F, 3) m/s, world frame."""
    return (torch.linalg.vector_norm(foot_vel_w[..., :2], dim=-1) * foot_contact).sum(-1)


def feet_clearance(foot_height: torch.Tensor, foot_vel_w: torch.Tensor, commands: torch.Tensor,
                   target: float) -> torch.Tensor:
    """(N,) m^2 m/s: sum over the feet of (height above the ground (N, F) m - target)^2 x horizontal speed, where the
    xy command (N, 3) exceeds 0.05 m/s (0 elsewhere)."""
    cost = ((foot_height - target).square() * torch.linalg.vector_norm(foot_vel_w[..., :2], dim=-1)).sum(-1)
    return cost * (torch.linalg.vector_norm(commands[:, :2], dim=-1) > CLEARANCE_MIN_COMMAND)


def upright(torso_up_w: torch.Tensor) -> torch.Tensor:
    """(N,) in (0, 1]: exp(-|xy of the torso's up axis (N, 3), world frame|^2 / 0.2), 1 upright."""
    return torch.exp(-torso_up_w[:, :2].square().sum(-1) / UPRIGHT_STD2)


def joint_limits(dof_pos: torch.Tensor, soft_lower: torch.Tensor, soft_upper: torch.Tensor) -> torch.Tensor:
    """(N,) rad: how far the joints (N, J) are past their soft limits (J,), summed."""
    return ((soft_lower - dof_pos).clamp(min=0.0) + (dof_pos - soft_upper).clamp(min=0.0)).sum(-1)


def arm_pose(arm_pos: torch.Tensor, default_arm_pos: torch.Tensor) -> torch.Tensor:
    """(N,) rad^2: the squared distance of the arm joints (N, A) from their default angles (A,), summed."""
    return (arm_pos - default_arm_pos).square().sum(-1)


def self_collision(self_contacts: torch.Tensor) -> torch.Tensor:
    """(N,) the number of contacts between the robot's own geoms; self_contacts (N, 1), the sensor's count."""
    return self_contacts.sum(-1)


def pose_std(commands: torch.Tensor, stds: torch.Tensor, walking_speed: float, running_speed: float) -> torch.Tensor:
    """(N, J) rad: each world's per-joint std, the row of stds (3, J: standing, walking, running) its command (N, 3)
    selects by speed |command_xy| + |yaw rate|."""
    speed = torch.linalg.vector_norm(commands[:, :2], dim=-1) + commands[:, 2].abs()
    regime = (speed >= walking_speed).long() + (speed >= running_speed).long()
    return stds[regime]


def pose(dof_pos: torch.Tensor, default_dof_pos: torch.Tensor, std: torch.Tensor) -> torch.Tensor:
    """(N,) in (0, 1]: exp(-mean over the joints of ((angle (N, J) - default (J,)) / std (N, J))^2), 1 at the pose."""
    return torch.exp(-((dof_pos - default_dof_pos) / std).square().mean(-1))


def angular_momentum(angmom: torch.Tensor) -> torch.Tensor:
    """(N,) (kg m^2/s)^2: the squared norm of the whole-body angular momentum (N, 3)."""
    return angmom.square().sum(-1)


def humanoid_terms(q: dict[str, torch.Tensor], scales: dict[str, float],
                   clearance_target: float) -> dict[str, torch.Tensor]:
    """The HUMANOID_TERMS of the named quantities `q`, each x `scales[name]`."""
    raw = {
        "feet_slide": feet_slide(q["foot_vel_w"], q["foot_contact"]),
        "feet_clearance": feet_clearance(q["foot_height"], q["foot_vel_w"], q["commands"], clearance_target),
        "upright": upright(q["torso_up_w"]),
        "joint_limits": joint_limits(q["dof_pos"], q["soft_lower"], q["soft_upper"]),
        "arm_pose": arm_pose(q["arm_pos"], q["default_arm_pos"]),
        "self_collision": self_collision(q["self_contacts"]),
        "pose": pose(q["dof_pos"], q["default_dof_pos"], q["pose_std"]),
        "angular_momentum": angular_momentum(q["angmom"]),
    }
    return {name: raw[name] * scales[name] for name in HUMANOID_TERMS}


class G1(Go1):
    """Track each world's velocity command with Unitree's G1 (29 joints: legs, waist, arms). Observations follow
    `obs_layout` (239 values: AnymalTerrain's recipe with 29 joints); actions (29) are joint-position targets."""

    config_class = G1TaskConfig
    model_path = "unitree_g1/g1.xml"
    joint_names = JOINT_NAMES
    termination_sensors = ["pelvis_contact", "torso_link_contact"]
    base_sensors = ["pelvis_contact", "torso_link_contact"]
    knee_sensors = [f"{side}_knee_contact" for side in SIDES]
    foot_sensors = [f"{side}_foot_contact" for side in SIDES]
    hip_joints = [f"{side}_hip_{j}_joint" for side in SIDES for j in ("roll", "yaw")]
    base_height_target = 0.76  # m, KNEES_BENT_KEYFRAME
    obs_layout: tuple[tuple[str, int], ...] = (
        ("root_lin_vel_b", 3), ("root_ang_vel_b", 3), ("projected_gravity_b", 3), ("commands", 3),
        ("dof_pos", len(JOINT_NAMES)), ("dof_vel", len(JOINT_NAMES)), ("height_scan", NUM_SCAN_POINTS),
        ("prev_actions", len(JOINT_NAMES)),
    )  # as AnymalTerrain's (its comments give units and scales)

    def __init__(self, cfg: G1TaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        super().__init__(cfg, sim_device, rl_device, seed)
        m, data, dev, learn = self.mj_model, self.sim.sensordata, self.device, cfg.env.learn
        self.self_contacts = ContactSensors(m, data, ["self_collision"], type(self).__name__)
        self.foot_pos_w = [sensor_view(m, data, f"{side}_foot_pos") for side in SIDES]  # (N, 3) m each
        self.foot_vel_w = [sensor_view(m, data, f"{side}_foot_vel") for side in SIDES]  # (N, 3) m/s each
        self.torso_up_w = sensor_view(m, data, "torso_up")  # (N, 3) the torso's z axis, world frame
        self.angmom = sensor_view(m, data, "root_angmom")  # (N, 3) kg m^2/s about the pelvis' subtree com
        self.pose_stds = torch.tensor([match_joints(getattr(learn, key), self.joint_names, f"task.env.learn.{key}")
                                       for key in ("poseStdStanding", "poseStdWalking", "poseStdRunning")],
                                      dtype=torch.float32, device=dev)  # (3, J)
        robot = self.robot
        middle, half = (robot.dof_lower + robot.dof_upper) / 2, (robot.dof_upper - robot.dof_lower) / 2
        self.soft_lower, self.soft_upper = middle - SOFT_LIMIT_FACTOR * half, middle + SOFT_LIMIT_FACTOR * half
        self.arm_ids = torch.tensor([self.joint_names.index(name) for name in ARM_JOINTS], device=dev)
        keys = {"feet_slide": "feetSlideRewardScale", "feet_clearance": "feetClearanceRewardScale",
                "upright": "uprightRewardScale", "joint_limits": "jointLimitRewardScale",
                "arm_pose": "armPoseRewardScale", "self_collision": "selfCollisionRewardScale",
                "pose": "poseRewardScale", "angular_momentum": "angularMomentumRewardScale"}
        self.reward_scales.update({name: getattr(learn, key) * self.dt for name, key in keys.items()})

    def foot_height(self, foot_pos_w: torch.Tensor) -> torch.Tensor:
        """(N, F) m, each foot site's height above the ground under it; foot_pos_w (N, F, 3)."""
        if self.terrain is None:
            return foot_pos_w[..., 2]
        return foot_pos_w[..., 2] - self.terrain.grid.height_at(foot_pos_w[..., :2])

    def reward_quantities(self) -> dict[str, torch.Tensor]:
        q, learn = super().reward_quantities(), self.env_cfg.learn
        foot_pos_w = torch.stack(self.foot_pos_w, 1)
        q.update({"foot_vel_w": torch.stack(self.foot_vel_w, 1), "foot_height": self.foot_height(foot_pos_w),
                  "foot_contact": q["foot_force_w"][..., 2] > FOOT_CONTACT_FORCE, "torso_up_w": self.torso_up_w,
                  "dof_pos": self.robot.dof_pos, "soft_lower": self.soft_lower, "soft_upper": self.soft_upper,
                  "arm_pos": self.robot.dof_pos[:, self.arm_ids],
                  "default_arm_pos": self.default_dof_pos[self.arm_ids], "self_contacts": self.self_contacts.found,
                  "default_dof_pos": self.default_dof_pos, "angmom": self.angmom,
                  "pose_std": pose_std(q["commands"], self.pose_stds, learn.poseWalkingSpeed, learn.poseRunningSpeed)})
        return q

    def terminations(self, quantities: dict[str, torch.Tensor]) -> torch.Tensor:
        """Go1's (pelvis or torso, and knees, on the ground) or the torso tilted past 70 degrees."""
        return super().terminations(quantities) | (quantities["torso_up_w"][:, 2] < FELL_OVER_COS)

    def reward(self, quantities: dict[str, torch.Tensor], terminated: torch.Tensor) -> dict[str, torch.Tensor]:
        """AnymalTerrain's terms and the humanoid's, then the clip at 0 and the termination term."""
        terms = legged_terms(quantities, self.reward_scales)
        terms.update(humanoid_terms(quantities, self.reward_scales, self.env_cfg.learn.feetClearanceTarget))
        return clipped_reward(terms, terminated, self.reward_scales["termination"])

