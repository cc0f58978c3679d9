"""Anymal: ANYmal C walks to per-world velocity commands on flat ground (IsaacGymEnvs' `Anymal`).

The model is assets/anymal_c/anymal_c.xml (MuJoCo Menagerie's ANYmal C with simple colliders, see its PROVENANCE.md).
Actions (12, `JOINT_NAMES` order) are joint-position targets around the default pose, target = actionScale x action +
defaultJointAngles, which the MJCF's position servos track in every physics step: torque = stiffness x (target - q) -
damping x dq, limited to +-80 N m. That is IsaacGym's PD drive, which IsaacGymEnvs' Anymal uses (DOF_MODE_POS), at no
cost in Python; with `implicitfast` the damping is integrated implicitly, as PhysX's drive is.

Faithful to IsaacGymEnvs' anymal.py (compute_anymal_observations / compute_anymal_reward; tests/test_anymal.py writes
both out), with these differences, each deliberate:
- `projected_gravity_b` is the gravity direction in the base frame (quat_rotate_inverse, as AnymalTerrain, legged_gym
  and any robot's IMU have it). Anymal's `quat_rotate(base_quat, gravity)` rotates gravity the other way: the x and y
  components of a pitch or roll change sign.
- The reward's terms sum to the reward: `clip` (>= 0) is what IsaacGymEnvs' clip of the total at 0 adds.
- An episode times out after episodeLength control steps (IsaacGymEnvs: one step later, `progress > max`), and a
  time-out is reported as one, so PPO bootstraps its value (IsaacGymEnvs' Anymal reports none).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Dict, List

import mujoco
import torch

from isaacgym_envs import ASSETS_DIR
from isaacgym_envs.config import EnvConfig, IsaacGymEnvsTranslation, SimConfig, TaskConfig
from isaacgym_envs.tasks.base.commands import CommandsConfig, VelocityCommands, check_ranges
from isaacgym_envs.tasks.base.contacts import ContactSensors
from isaacgym_envs.tasks.base.vec_task import VecTask
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.rotations import quat_rotate_inverse

# IsaacGym's dof order for ANYmal C (legs LF, LH, RF, RH; each hip abduction, hip flexion, knee); the MJCF's too.
JOINT_NAMES = ["LF_HAA", "LF_HFE", "LF_KFE", "LH_HAA", "LH_HFE", "LH_KFE",
               "RF_HAA", "RF_HFE", "RF_KFE", "RH_HAA", "RH_HFE", "RH_KFE"]
# Contacts that end an episode: the base and the thighs (IsaacGymEnvs' `knee_indices` are the THIGH bodies).
TERMINATION_SENSORS = ["base_contact", "LF_THIGH_contact", "LH_THIGH_contact", "RF_THIGH_contact", "RH_THIGH_contact"]
CONTACT_FORCE_THRESHOLD = 1.0  # N, net contact force (IsaacGymEnvs: `norm(contact_forces) > 1.`)
TRACKING_SIGMA = 0.25  # (m/s)^2 and (rad/s)^2: the tracking rewards are exp(-error^2 / TRACKING_SIGMA)
RESET_DOF_POS_SCALE = (0.5, 1.5)  # joint positions at reset: default x U(0.5, 1.5) (IsaacGymEnvs)
RESET_DOF_VEL = 0.1  # rad/s: joint velocities at reset: U(-0.1, 0.1) (IsaacGymEnvs)


def _default_joint_angles() -> Dict[str, float]:
    """IsaacGymEnvs Anymal.yaml's standing pose (rad), the targets when the action is 0."""
    return {"LF_HAA": 0.03, "LH_HAA": 0.03, "RF_HAA": -0.03, "RH_HAA": -0.03,
            "LF_HFE": 0.4, "LH_HFE": -0.4, "RF_HFE": 0.4, "RH_HFE": -0.4,
            "LF_KFE": -0.8, "LH_KFE": 0.8, "RF_KFE": -0.8, "RH_KFE": 0.8}


@dataclass
class BaseInitStateConfig:
    """The base's pose at the start of each episode (IsaacGymEnvs' keys). On rough ground (`task.terrain`) x and y
    are each world's tile centre and z is the height above the ground there."""

    pos: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.62])  # m, world frame
    rot: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 1.0])  # quaternion x, y, z, w (IsaacGym order)
    vLinear: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # m/s: episodes start at rest, only zeros
    vAngular: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # rad/s: only zeros

    def __post_init__(self) -> None:
        key = "task.env.baseInitState"
        if len(self.pos) != 3 or len(self.rot) != 4 or math.hypot(*self.rot) < 1e-6:
            raise ConfigError(f"{key}: pos={list(self.pos)} must be [x, y, z] m and rot={list(self.rot)} a nonzero "
                              f"quaternion [x, y, z, w]")
        for name in ("vLinear", "vAngular"):
            if list(getattr(self, name)) != [0.0, 0.0, 0.0]:
                raise ConfigError(f"{key}.{name}={list(getattr(self, name))} is not supported: episodes start at "
                                  f"rest; allowed: [0.0, 0.0, 0.0]")


@dataclass
class CommandRangesConfig:
    """Each world's command is drawn uniformly from these [low, high] ranges (IsaacGymEnvs' keys)."""

    linear_x: List[float] = field(default_factory=lambda: [-2.0, 2.0])  # m/s, forward (base frame)
    linear_y: List[float] = field(default_factory=lambda: [-1.0, 1.0])  # m/s, to the left
    yaw: List[float] = field(default_factory=lambda: [-1.0, 1.0])  # rad/s, counter-clockwise

    def __post_init__(self) -> None:
        check_ranges({"linear_x": self.linear_x, "linear_y": self.linear_y, "yaw": self.yaw},
                     "task.env.randomCommandVelocityRanges")


@dataclass
class ControlConfig:
    """The joint PD drive (IsaacGymEnvs' keys): the MJCF position servos get these gains."""

    stiffness: float = 85.0  # N m/rad (the servos' kp)
    damping: float = 2.0  # N m s/rad (the servos' kv)
    actionScale: float = 0.5  # rad of target per unit of action
    # IsaacGymEnvs Anymal's key for env.controlFrequencyInv (which it never reads); either may be set here
    controlFrequencyInv: int = 1

    def __post_init__(self) -> None:
        if self.stiffness <= 0 or self.damping < 0 or self.actionScale <= 0 or self.controlFrequencyInv <= 0:
            raise ConfigError(f"task.env.control: stiffness={self.stiffness}, actionScale={self.actionScale} and "
                              f"controlFrequencyInv={self.controlFrequencyInv} must be > 0, damping={self.damping} "
                              f">= 0")


@dataclass
class LearnConfig:
    """Reward scales (each multiplied by the control period, as IsaacGymEnvs does), observation scales and the
    episode length (IsaacGymEnvs' keys)."""

    linearVelocityXYRewardScale: float = 1.0
    angularVelocityZRewardScale: float = 0.5
    torqueRewardScale: float = -0.000025  # per (N m)^2 summed over the joints
    linearVelocityScale: float = 2.0  # observation scale of the base velocity and the xy command
    angularVelocityScale: float = 0.25  # of the base angular velocity and the yaw-rate command
    dofPositionScale: float = 1.0
    dofVelocityScale: float = 0.05
    episodeLength_s: float = 50.0  # s; task.env.episodeLength (control steps) follows from it unless given

    def __post_init__(self) -> None:
        if self.episodeLength_s <= 0:
            raise ConfigError(f"task.env.learn.episodeLength_s={self.episodeLength_s} is not allowed: it must be > 0")


@dataclass
class AnymalEnvConfig(EnvConfig):
    numEnvs: int = 4096
    numActions: int = 12
    # control steps; follows learn.episodeLength_s (50 s: 2500 at 50 Hz) unless given a value other than this one
    episodeLength: int = 2500
    clipObservations: float = 5.0
    clipActions: float = 1.0
    baseInitState: BaseInitStateConfig = field(default_factory=BaseInitStateConfig)
    randomCommandVelocityRanges: CommandRangesConfig = field(default_factory=CommandRangesConfig)
    commands: CommandsConfig = field(default_factory=CommandsConfig)  # when and how commands are drawn; playback
    control: ControlConfig = field(default_factory=ControlConfig)
    defaultJointAngles: Dict[str, float] = field(default_factory=_default_joint_angles)  # rad, every joint
    learn: LearnConfig = field(default_factory=LearnConfig)

    robot: ClassVar[str] = "ANYmal C"  # for messages
    robot_joints: ClassVar[tuple[str, ...]] = tuple(JOINT_NAMES)  # what defaultJointAngles must name

    def __post_init__(self) -> None:
        missing = [name for name in self.robot_joints if name not in self.defaultJointAngles]
        unknown = [name for name in self.defaultJointAngles if name not in self.robot_joints]
        if missing or unknown:
            raise ConfigError(f"task.env.defaultJointAngles must give every joint of {self.robot} "
                              f"({', '.join(self.robot_joints)}); missing: {missing}, unknown: {unknown}")
        inv, control_inv = self.controlFrequencyInv, self.control.controlFrequencyInv
        if inv != control_inv:
            if inv != 1 and control_inv != 1:
                raise ConfigError(f"task.env.controlFrequencyInv={inv} and task.env.control.controlFrequencyInv="
                                  f"{control_inv} disagree; set one of them")
            self.controlFrequencyInv = self.control.controlFrequencyInv = max(inv, control_inv)


@dataclass
class AnymalSimConfig(SimConfig):
    dt: float = 0.02  # s per sim.step(): 50 Hz control (IsaacGymEnvs' value)
    substeps: int = 2  # 100 Hz physics


@dataclass
class AnymalTaskConfig(TaskConfig):
    name: str = "Anymal"
    env: AnymalEnvConfig = field(default_factory=AnymalEnvConfig)
    sim: AnymalSimConfig = field(default_factory=AnymalSimConfig)
    has_floor: ClassVar[bool] = True  # anymal_c.xml's floor: task.terrain may replace it
    isaacgymenvs = IsaacGymEnvsTranslation(
        dropped_env_keys=("urdfAsset", "viewer"),
        dropped_why="IsaacGym's URDF import options and viewer camera; the model is assets/anymal_c/anymal_c.xml, "
                    "its joints driven by the MJCF's position servos",
        stiffness_is_servo_gain=True)  # its dof stiffness is the servos' kp

    def __post_init__(self) -> None:
        """The episode length in control steps: IsaacGymEnvs' int(episodeLength_s / dt + 0.5), unless
        task.env.episodeLength was given a value other than its default (then episodeLength_s must be left)."""
        super().__post_init__()
        env, default = self.env, type(self.env).episodeLength  # the schema's defaults (AnymalTerrain has its own)
        derived = max(1, int(env.learn.episodeLength_s / (self.sim.dt * env.controlFrequencyInv) + 0.5))
        if env.episodeLength == default:
            env.episodeLength = derived
        elif env.learn.episodeLength_s != type(env.learn).episodeLength_s and env.episodeLength != derived:
            raise ConfigError(f"task.env.episodeLength={env.episodeLength} and task.env.learn.episodeLength_s="
                              f"{env.learn.episodeLength_s} ({derived} steps) disagree; set one of them")


def one_or_all(values: list[float]) -> float | list[float]:
    """One number where every joint has the same value (the deployment JSON's scalar), else the per-joint list."""
    return values[0] if all(v == values[0] for v in values) else list(values)


def anymal_reward(lin_vel_b: torch.Tensor, ang_vel_b: torch.Tensor, commands: torch.Tensor, torques: torch.Tensor, *,
                  lin_vel_xy_scale: float, ang_vel_z_scale: float, torque_scale: float) -> dict[str, torch.Tensor]:
    """IsaacGymEnvs' Anymal reward as named (N,) terms that sum to it.

    lin_vel_b, ang_vel_b: (N, 3) base velocity (m/s) and angular velocity (rad/s), base frame; commands: (N, 3)
    [vx, vy, yaw rate]; torques: (N, 12) N m applied. The scales already include the control period (IsaacGymEnvs
    multiplies its YAML scales by dt). `clip` lifts a negative total to 0, as IsaacGymEnvs clips it.
    """
    lin_vel_error = (commands[:, :2] - lin_vel_b[:, :2]).square().sum(-1)
    ang_vel_error = (commands[:, 2] - ang_vel_b[:, 2]).square()
    terms = {
        "lin_vel_xy": torch.exp(-lin_vel_error / TRACKING_SIGMA) * lin_vel_xy_scale,
        "ang_vel_z": torch.exp(-ang_vel_error / TRACKING_SIGMA) * ang_vel_z_scale,
        "torque": torques.square().sum(-1) * torque_scale,
    }
    total = torch.stack(list(terms.values())).sum(0)
    terms["clip"] = total.clamp(min=0.0) - total
    return terms


def tracking_errors(lin_vel_b: torch.Tensor, ang_vel_b: torch.Tensor, commands: torch.Tensor) -> torch.Tensor:
    """(2, N): |v_xy - command_xy| (m/s) and |yaw rate - command| (rad/s), base frame; velocities, commands (N, 3)."""
    return torch.stack([torch.linalg.vector_norm(lin_vel_b[:, :2] - commands[:, :2], dim=-1),
                        (ang_vel_b[:, 2] - commands[:, 2]).abs()])


class Anymal(VecTask):
    """Track each world's velocity command (`self.commands.command`). Observations follow `obs_layout` (48 values,
    IsaacGymEnvs' order); actions (12) are joint-position targets, see the module docstring.
    """

    config_class = AnymalTaskConfig
    refresh_after_physics = "none"  # qpos, qvel, actuator forces and the step's contact sensors suffice
    # The robot, for subclasses on other legged robots (tasks/go1.py): the MJCF (relative to ASSETS_DIR), its free
    # joint, its actuated joints in actuator order, and the contact sensors whose touch ends an episode.
    model_path: ClassVar[str] = "anymal_c/anymal_c.xml"
    root_joint: ClassVar[str] = "root"
    joint_names = JOINT_NAMES
    termination_sensors: ClassVar[list[str]] = TERMINATION_SENSORS
    # joints at reset: default x U(low, high). IsaacGymEnvs' (0.5, 1.5) suits ANYmal's small default angles; robots
    # whose defaults are large (Go1's calves at -1.8 rad) override it with their reference's
    reset_dof_pos_scale: ClassVar[tuple[float, float]] = RESET_DOF_POS_SCALE
    # (name, size) in observation order (VecTask.obs_layout): per-term noise and export names use these names.
    obs_layout: tuple[tuple[str, int], ...] = (
        ("root_lin_vel_b", 3),  # m/s, base frame, x linearVelocityScale
        ("root_ang_vel_b", 3),  # rad/s, base frame, x angularVelocityScale
        ("projected_gravity_b", 3),  # unit gravity direction in the base frame ((0, 0, -1) standing level)
        ("commands", 3),  # [vx, vy] x linearVelocityScale, yaw rate x angularVelocityScale
        ("dof_pos", 12),  # rad, joint position - defaultJointAngles, x dofPositionScale, `joint_names` order
        ("dof_vel", 12),  # rad/s x dofVelocityScale
        ("prev_actions", 12),  # the clipped actions of the last step (0 after a reset)
    )

    def __init__(self, cfg: AnymalTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        super().__init__(cfg, sim_device, rl_device, seed)
        self.env_cfg: AnymalEnvConfig = cfg.env
        if self.actuated_joint_names() != self.joint_names:
            raise ValueError(f"{self.model_path} actuators drive {self.actuated_joint_names()}, expected "
                             f"{self.joint_names}")
        env, dev = cfg.env, self.device
        init = env.baseInitState
        self.bind_floating_base(self.root_joint, self.joint_names, init.pos[2])  # self.robot
        x, y, z, w = init.rot
        start_quat = torch.nn.functional.normalize(torch.tensor([w, x, y, z], device=dev), dim=0)
        self.robot.start_quat_w = start_quat.expand(self.num_envs, 4)
        if self.terrain is None:
            self.robot.start_pos_w = torch.tensor(init.pos, device=dev).expand(self.num_envs, 3)
        self.default_dof_pos = torch.tensor([env.defaultJointAngles[name] for name in self.joint_names], device=dev)
        self.robot.default_dof_pos = self.default_dof_pos
        self.action_scale = torch.tensor(self.joint_gains(cfg)["action_scale"], device=dev)  # (J,) rad per unit
        ranges = env.randomCommandVelocityRanges
        self.commands = VelocityCommands(env.commands, [ranges.linear_x, ranges.linear_y, ranges.yaw],
                                         self.num_envs, self.generator, self.dt)
        learn = env.learn
        self._command_scale = torch.tensor([learn.linearVelocityScale, learn.linearVelocityScale,
                                            learn.angularVelocityScale], device=dev)
        self._reward_scales = {"lin_vel_xy_scale": learn.linearVelocityXYRewardScale * self.dt,
                               "ang_vel_z_scale": learn.angularVelocityZRewardScale * self.dt,
                               "torque_scale": learn.torqueRewardScale * self.dt}
        self.termination_contacts = ContactSensors(self.mj_model, self.sim.sensordata, self.termination_sensors,
                                                   type(self).__name__)
        # Sums over steps of the batch-mean |v_xy - command_xy| and |yaw rate - command|, and the step count.
        self._tracking_sums = torch.zeros(2, device=dev)
        self._tracking_steps = torch.zeros((), device=dev)
        self._episode_ends = torch.zeros(2, device=dev)  # [episodes ended, of them by a fall] since the last log

    @classmethod
    def observation_spec(cls, cfg: AnymalTaskConfig) -> dict[str, dict]:
        """Each observation term's recipe for a robot's controller: obs = clip(raw - offset, clip) x scale, with
        `raw` the quantity named by `source` (the export writes these into its JSON, in `obs_layout` order)."""
        env, learn = cfg.env, cfg.env.learn
        lin, ang = learn.linearVelocityScale, learn.angularVelocityScale
        return {
            "root_lin_vel_b": {"source": "base linear velocity, m/s, base frame", "scale": lin},
            "root_ang_vel_b": {"source": "base angular velocity, rad/s, base frame", "scale": ang},
            "projected_gravity_b": {"source": "unit gravity direction in the base frame ((0, 0, -1) level)",
                                    "scale": 1.0},
            "commands": {"source": "velocity command [vx m/s, vy m/s, yaw rate rad/s], base frame",
                         "scale": [lin, lin, ang]},
            "dof_pos": {"source": "joint positions, rad, in joint_names order",
                        "offset": [env.defaultJointAngles[name] for name in cls.joint_names],
                        "scale": learn.dofPositionScale},
            "dof_vel": {"source": "joint velocities, rad/s, in joint_names order", "scale": learn.dofVelocityScale},
            "prev_actions": {"source": "the policy's previous actions, clipped (0 at an episode's start)",
                             "scale": 1.0},
        }

    @classmethod
    def joint_gains(cls, cfg: AnymalTaskConfig) -> dict[str, list[float]]:
        """Per joint, in `joint_names` order: the servos' "kp" (N m/rad) and "kd" (N m s/rad) and the "action_scale"
        (rad per unit of action); here `task.env.control`'s one value for every joint."""
        control, n = cfg.env.control, len(cls.joint_names)
        return {"kp": [control.stiffness] * n, "kd": [control.damping] * n, "action_scale": [control.actionScale] * n}

    @classmethod
    def deployment(cls, cfg: AnymalTaskConfig) -> dict:
        """What a robot's controller needs besides the network (export.py writes it into the JSON): the
        observation recipe, the joints and default pose, the PD drive with the MJCF's torque limits, the control
        period and the physics steps per control step."""
        env, sim = cfg.env, cfg.sim
        model = cls.model_path
        gains = {key: one_or_all(values) for key, values in cls.joint_gains(cfg).items()}
        mj_model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / model))
        limits = [float(mj_model.actuator_forcerange[i, 1]) for i in range(mj_model.nu)]
        layout = cls.obs_slices
        spec = cls.observation_spec(cfg)
        return {
            "model": model,  # relative to isaacgym_envs.ASSETS_DIR
            "observation": [{"name": name, "start": layout[name].start, "stop": layout[name].stop, **spec[name]}
                            for name, _ in cls.obs_layout],
            "joint_names": list(cls.joint_names),
            "default_joint_angles": [env.defaultJointAngles[name] for name in cls.joint_names],
            "action_scale": gains["action_scale"],
            "action_clip": env.clipActions,
            "pd": {"kp": gains["kp"], "kd": gains["kd"], "torque_limit": limits,
                   "law": "torque = clip(kp (default + action_scale x action - q) - kd dq, +-torque_limit), "
                          "every physics step"},
            "control_dt_s": sim.dt * env.controlFrequencyInv,
            "physics_dt_s": sim.dt / sim.substeps,
            "decimation": env.controlFrequencyInv * sim.substeps,
            "base_init_height_m": env.baseInitState.pos[2],
            "termination_sensors": list(cls.termination_sensors),
            "command_ranges": cls.command_ranges(env),
        }

    @staticmethod
    def command_ranges(env) -> dict[str, list[float]]:
        """The [low, high] commands training drew (vx, vy m/s; yaw rate rad/s: a heading command's rate is clipped
        to +-1), so sim-to-sim's default commands stay inside what the policy learned."""
        ranges = env.randomCommandVelocityRanges
        heading = getattr(env.commands, "heading_command", False)  # HeadingCommandsConfig's (AnymalTerrain, Go1)
        return {"linear_x": list(ranges.linear_x), "linear_y": list(ranges.linear_y),
                "yaw_rate": [-1.0, 1.0] if heading else list(ranges.yaw)}

    def create_model(self) -> mujoco.MjModel:
        """The MJCF with task.terrain's ground, its servos given `joint_gains` (`task.env.control`) and, as control
        range, the targets the clipped actions reach (default +- action scale x clipActions): clamping never binds in
        training, and the buffer-size rollout (`estimate_buffer_sizes`) draws targets a policy can give."""
        mj_model = self.load_model(ASSETS_DIR / self.model_path)
        env, gains = self.cfg.env, self.joint_gains(self.cfg)
        for i in range(mj_model.nu):
            joint = mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_JOINT, mj_model.actuator_trnid[i, 0])
            j = self.joint_names.index(joint) if joint in self.joint_names else None
            if j is None:
                raise ValueError(f"{self.model_path}: actuator {i} drives {joint!r}, not one of {self.joint_names}")
            kp, reach = gains["kp"][j], gains["action_scale"][j] * env.clipActions
            mj_model.actuator_gainprm[i, 0], mj_model.actuator_biasprm[i, 1:3] = kp, [-kp, -gains["kd"][j]]
            default = env.defaultJointAngles[joint]
            mj_model.actuator_ctrlrange[i] = [default - reach, default + reach]
        mj_model.actuator_ctrllimited[:] = 1
        return mj_model

    # -- named quantities ------------------------------------------------------------------------------------------
    def base_lin_vel_b(self) -> torch.Tensor:
        """(N, 3) m/s, the base's linear velocity in the base frame."""
        return quat_rotate_inverse(self.robot.root_quat_w, self.robot.root_lin_vel_w)

    def commanded_distance(self) -> torch.Tensor:
        """(N,) m, |command_xy| x the episode length in s: the terrain curriculum's yardstick (IsaacGymEnvs'
        AnymalTerrain demotes a world that walked less than a quarter of it)."""
        return torch.linalg.vector_norm(self.commands.command[:, :2], dim=-1) * (self.max_episode_length * self.dt)

    def render_arrows(self, world: int) -> list[tuple[list[float], list[float], tuple[float, ...]]]:
        """Arrows for a video frame of `world` (render.py, OpenGL clips), m, world frame, from 0.3 m above the
        base: the commanded xy velocity (green) and the base's own (blue), 1 m per m/s (one host read per frame)."""
        quat, pos = self.robot.root_quat_w[world].tolist(), self.robot.root_pos_w[world].tolist()
        w, x, y, z = quat
        yaw = math.atan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))
        vx, vy = self.commands.command[world, :2].tolist()
        start = [pos[0], pos[1], pos[2] + 0.3]
        commanded = [start[0] + math.cos(yaw) * vx - math.sin(yaw) * vy,
                     start[1] + math.sin(yaw) * vx + math.cos(yaw) * vy, start[2]]
        actual = [start[0] + float(self.robot.root_lin_vel_w[world, 0]),
                  start[1] + float(self.robot.root_lin_vel_w[world, 1]), start[2]]
        return [(start, commanded, (0.1, 0.8, 0.1, 1.0)), (start, actual, (0.1, 0.3, 0.9, 1.0))]

    def joint_torques(self) -> torch.Tensor:
        """(N, J) N m: the servos' torques of the last physics step (unit gear, so actuator force is torque)."""
        return self.sim.actuator_force

    def observation_terms(self) -> dict[str, torch.Tensor]:
        """The observation's named parts, each (N, size) as in `obs_layout`."""
        learn, robot = self.env_cfg.learn, self.robot
        return {
            "root_lin_vel_b": self.base_lin_vel_b() * learn.linearVelocityScale,
            "root_ang_vel_b": robot.root_ang_vel_b * learn.angularVelocityScale,
            "projected_gravity_b": quat_rotate_inverse(robot.root_quat_w, self.gravity_dir_w()),
            "commands": self.commands.command * self._command_scale,
            "dof_pos": (robot.dof_pos - self.default_dof_pos) * learn.dofPositionScale,
            "dof_vel": robot.dof_vel * learn.dofVelocityScale,
            "prev_actions": self.actions,
        }

    # -- hooks -------------------------------------------------------------------------------------------------------
    def pre_physics_step(self, actions: torch.Tensor) -> None:
        """Joint-position targets (rad) for the servos: action scale x action + the default pose."""
        self.sim.ctrl.copy_(torch.addcmul(self.default_dof_pos, actions, self.action_scale))

    def compute_observations(self) -> None:
        self.write_observations(self.observation_terms())

    def compute_reward(self) -> None:
        """The reward terms, base/thigh-contact terminations and the tracking errors of the command the policy was
        given; then the commands whose resampling time is up are drawn again (observed next)."""
        lin_vel_b, ang_vel_b, command = self.base_lin_vel_b(), self.robot.root_ang_vel_b, self.commands.command
        self.reward_terms = anymal_reward(lin_vel_b, ang_vel_b, command, self.joint_torques(), **self._reward_scales)
        torch.sum(torch.stack(list(self.reward_terms.values())), 0, out=self.rew_buf)
        self.reset_buf.copy_(self.termination_contacts.any_above(CONTACT_FORCE_THRESHOLD))
        self._step_errors = tracking_errors(lin_vel_b, ang_vel_b, command)
        self.commands.step(self.progress_buf)

    def _post_physics_rewards_and_resets(self) -> None:
        super()._post_physics_rewards_and_resets()
        self.add_tracking(~self.unstable_buf)

    def add_tracking(self, kept: torch.Tensor) -> None:
        """Add this step's tracking errors (compute_reward's, (2, N)) over the worlds `kept` (N,) bool: not those the
        health guard ended, whose speeds are the engine's blow-up, not the policy's tracking."""
        weight = kept.float()
        self._tracking_sums += (self._step_errors * weight).sum(-1) / weight.sum().clamp(min=1.0)
        self._tracking_steps += 1

    def reset_envs(self, env_ids: torch.Tensor) -> None:
        """Counts the episodes that end here and those ended by a fall (a termination: a base or, where they end
        it, thigh contact; not a time-out, an off-patch or a blown-up world), then resets them."""
        mask = self._as_mask(env_ids)
        ended = mask & (self.progress_buf > 0)  # the first reset() ends no episode
        self._episode_ends += torch.stack([ended.sum(), (ended & ~self.timeout_buf).sum()]).float()
        super().reset_envs(mask)

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        """The base at its start pose at rest, joints at default x U(`reset_dof_pos_scale`: IsaacGymEnvs' 0.5, 1.5)
        moving at U(-0.1, 0.1) rad/s (clamped to the limits), and a new command, in the worlds where `env_mask` is
        True (IsaacGymEnvs' reset)."""
        robot = self.robot
        robot.reset(env_mask, 0.0, RESET_DOF_VEL, self.generator)
        scale = self.uniform(*self.reset_dof_pos_scale, (self.num_envs, len(self.joint_names)))
        dof_pos = torch.clamp(self.default_dof_pos * scale, robot.dof_lower, robot.dof_upper)
        robot.dof_pos.copy_(torch.where(env_mask.unsqueeze(-1), dof_pos, robot.dof_pos))
        self.commands.resample(env_mask)

    def pop_log_scalars(self) -> dict[str, float]:
        """The base's scalars, `commands/*`, and `tracking/lin_vel_error` (mean |v_xy - command_xy|, m/s, base frame)
        and `tracking/yaw_rate_error` (mean |yaw rate - command|, rad/s) over the world-steps since the last call, and
        `tracking/fall_fraction`, of the episodes that ended since then those that ended in a fall."""
        scalars = super().pop_log_scalars()
        scalars.update(self.commands.log_scalars())
        lin, yaw, ended, fell = torch.cat([self._tracking_sums / self._tracking_steps.clamp(min=1),
                                           self._episode_ends]).tolist()
        self._tracking_sums.zero_()
        self._tracking_steps.zero_()
        self._episode_ends.zero_()
        scalars["tracking/lin_vel_error"] = lin
        scalars["tracking/yaw_rate_error"] = yaw
        if ended:
            scalars["tracking/fall_fraction"] = fell / ended
        return scalars

