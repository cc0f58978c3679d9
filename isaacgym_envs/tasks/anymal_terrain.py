"""AnymalTerrain: ANYmal C walks to velocity commands over slopes, stairs and obstacles (IsaacGymEnvs' `AnymalTerrain`).

Anymal (tasks/anymal.py) plus what IsaacGymEnvs' anymal_terrain.py (1.5.1) adds: a 140-point height scan in the
observation, heading commands, a 5 ms physics step with the PD law applied in each of the 4 physics steps of a
control step (`control.decimation`), pushes, uniform observation noise and its 13 reward terms, on the mixed map of
`task.terrain` (isaacgym_envs/terrain/) with the curriculum by commanded distance. The joints are driven by the MJCF's
position servos with `control.stiffness` / `control.damping` as kp / kv and +-80 N m limits: the same law as
IsaacGymEnvs' Python loop `clip(Kp (target - q) - Kd dq, -80, 80)` before each `gym.simulate`, evaluated in every
physics step (damping integrated implicitly by `implicitfast`).

Deliberate differences, each for a reason:
- `dof_pos` is observed relative to `defaultJointAngles`, as in Anymal and legged_gym (IsaacGymEnvs' AnymalTerrain
  observes the raw angle), so both tasks share one observation recipe.
- Actions are clipped to +-`clipActions` (1.0, as Anymal): IsaacGymEnvs trains AnymalTerrain unclipped while its
  player clamps to +-1; here training, playback and the exported actor see the same actions.
- `base_height` is the height above the ground under the base (IsaacGymEnvs: world z - 0.52, wrong on a hill).
- `stumble` counts feet whose horizontal contact force exceeds 5x the vertical one (legged_gym; IsaacGymEnvs 1.5.1:
  horizontal > 5 N while vertical < 1 N).
- Pushes are the randomization's push entry (a horizontal force for `push.duration` steps every
  `learn.pushInterval_s`, per world from its reset), not IsaacGymEnvs' base-velocity kick to all worlds at once; they,
  and `learn.randomizeFriction`, apply with `randomize` on (IsaacGymEnvs applies them always).
- The reward's `clip` term makes the terms sum to the reward; a time-out is reported as one (as Anymal).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional

import torch

from isaacgym_envs.config import PushConfig, RandomParamConfig, SimConfig, default_physics
from isaacgym_envs.tasks.anymal import (
    TRACKING_SIGMA,
    Anymal,
    AnymalEnvConfig,
    AnymalTaskConfig,
    CommandRangesConfig,
    ControlConfig,
    LearnConfig,
    tracking_errors,
)
from isaacgym_envs.tasks.base.commands import HeadingCommands, HeadingCommandsConfig, wrap_to_pi  # noqa: F401 (tests)
from isaacgym_envs.tasks.base.contacts import ContactSensors, FeetAirTime
from isaacgym_envs.terrain import MEASURED_POINTS_X, MEASURED_POINTS_Y, TYPE_NAMES
from isaacgym_envs.utils.errors import ConfigError
from isaacgym_envs.utils.rotations import quat_rotate_inverse

FOOT_SENSORS = ["LF_FOOT_contact", "LH_FOOT_contact", "RF_FOOT_contact", "RH_FOOT_contact"]
THIGH_SENSORS = ["LF_THIGH_contact", "LH_THIGH_contact", "RF_THIGH_contact", "RH_THIGH_contact"]
HIP_JOINTS = ["LF_HAA", "LH_HAA", "RF_HAA", "RH_HAA"]  # the `hip` term's joints (IsaacGymEnvs' dofs 0, 3, 6, 9)
CONTACT_FORCE_THRESHOLD = 1.0  # N: a base or thigh touches, a foot is on the ground (vertical force)
HEIGHT_SCAN_OFFSET = 0.5  # m, subtracted from the scan before clip(-1, 1) x heightMeasurementScale (IsaacGymEnvs)
BASE_HEIGHT_TARGET = 0.52  # m above the ground (IsaacGymEnvs' constant)
FEET_AIR_TIME_TARGET = 0.5  # s: a swing longer than this earns, shorter costs (IsaacGymEnvs)
AIR_TIME_MIN_COMMAND = 0.1  # m/s: no air-time reward for a slower xy command
NUM_SCAN_POINTS = len(MEASURED_POINTS_X) * len(MEASURED_POINTS_Y)  # 140
STUMBLE_RATIO = 5.0  # a foot stumbles when |F_xy| > this x |F_z|
REWARD_TERMS = ("lin_vel_xy", "ang_vel_z", "lin_vel_z", "ang_vel_xy", "orientation", "torque", "joint_acc",
                "base_height", "feet_air_time", "collision", "stumble", "action_rate", "hip")


# -- config (IsaacGymEnvs' AnymalTerrain.yaml keys and values) ------------------------------------------------------
@dataclass
class TerrainCommandRangesConfig(CommandRangesConfig):
    linear_x: List[float] = field(default_factory=lambda: [-1.0, 1.0])  # m/s
    linear_y: List[float] = field(default_factory=lambda: [-1.0, 1.0])  # m/s
    yaw: List[float] = field(default_factory=lambda: [-3.14, 3.14])  # rad: the heading drawn (heading_command)


@dataclass
class TerrainCommandsConfig(HeadingCommandsConfig):
    zero_below: float = 0.25  # m/s (IsaacGymEnvs: commands with |xy| <= 0.25 become 0)


@dataclass
class TerrainControlConfig(ControlConfig):
    stiffness: float = 80.0  # N m/rad
    # physics steps per control step, the PD law applied in each; must be controlFrequencyInv x sim.substeps (sets
    # controlFrequencyInv when that is left at 1)
    decimation: int = 4


@dataclass
class TerrainLearnConfig(LearnConfig):
    allowKneeContacts: bool = True  # false: a thigh touching also ends the episode
    # reward scales, each x the control period
    terminalReward: float = 0.0  # on a termination (not a time-out), added after the clip at 0
    linearVelocityZRewardScale: float = -4.0
    angularVelocityXYRewardScale: float = -0.05
    orientationRewardScale: float = 0.0
    torqueRewardScale: float = -0.00002
    jointAccRewardScale: float = -0.0005
    baseHeightRewardScale: float = 0.0
    feetAirTimeRewardScale: float = 1.0
    kneeCollisionRewardScale: float = -0.25
    feetStumbleRewardScale: float = 0.0
    actionRateRewardScale: float = -0.01
    hipRewardScale: float = 0.0
    heightMeasurementScale: float = 5.0  # observation scale of the clipped height scan
    # uniform observation noise U(-1, 1) x value x noiseLevel x the term's observation scale
    addNoise: bool = True
    noiseLevel: float = 1.0
    dofPositionNoise: float = 0.01
    dofVelocityNoise: float = 1.5
    linearVelocityNoise: float = 0.1
    angularVelocityNoise: float = 0.2
    gravityNoise: float = 0.05
    heightMeasurementNoise: float = 0.06
    # with randomize on: task.randomization.physics.friction and task.randomization.push follow these
    randomizeFriction: bool = True
    frictionRange: List[float] = field(default_factory=lambda: [0.5, 1.25])  # x the geoms' friction
    pushRobots: bool = True
    pushInterval_s: float = 15.0  # s between pushes (push.interval in control steps)
    episodeLength_s: float = 20.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if len(self.frictionRange) != 2 or not 0 < self.frictionRange[0] <= self.frictionRange[1]:
            raise ConfigError(f"task.env.learn.frictionRange={list(self.frictionRange)} is not allowed: it must be "
                              f"[low, high] with 0 < low <= high")
        if self.pushInterval_s <= 0 or self.noiseLevel < 0:
            raise ConfigError(f"task.env.learn: pushInterval_s={self.pushInterval_s} must be > 0 and noiseLevel="
                              f"{self.noiseLevel} >= 0")


@dataclass
class AnymalTerrainEnvConfig(AnymalEnvConfig):
    numObservations: int = 188  # IsaacGymEnvs' key; only 188 (48 + 140 height points)
    episodeLength: int = 1000  # control steps; follows learn.episodeLength_s (20 s) unless given another value
    randomCommandVelocityRanges: TerrainCommandRangesConfig = field(default_factory=TerrainCommandRangesConfig)
    commands: TerrainCommandsConfig = field(default_factory=TerrainCommandsConfig)
    control: TerrainControlConfig = field(default_factory=TerrainControlConfig)
    learn: TerrainLearnConfig = field(default_factory=TerrainLearnConfig)

    def __post_init__(self) -> None:
        super().__post_init__()
        task = self.task_class()
        if self.numObservations != task.num_obs:
            raise ConfigError(f"task.env.numObservations={self.numObservations} is not allowed: {task.__name__} "
                              f"observes {task.num_obs} values (its obs_layout, with {NUM_SCAN_POINTS} height points)")

    def task_class(self) -> type:
        """The task whose `obs_layout` numObservations must match."""
        return AnymalTerrain


@dataclass
class AnymalTerrainSimConfig(SimConfig):
    dt: float = 0.02  # s per sim.step(): 50 Hz control
    substeps: int = 4  # 5 ms physics steps (IsaacGymEnvs: dt 0.005, decimation 4)
    # Fixed for the rough and mixed maps: the rollout that sizes them when None starts on the spawn tile and found 148
    # rows for ANYmal, while random actions over the mixed map peak at 230 (python -m isaacgym_envs.check, 64 worlds,
    # physics=warp); rows past njmax are dropped and the worlds blow up. Go1 and G1 inherit them.
    nconmax: Optional[int] = 64
    njmax: Optional[int] = 400


@dataclass
class AnymalTerrainTaskConfig(AnymalTaskConfig):
    name: str = "AnymalTerrain"
    env: AnymalTerrainEnvConfig = field(default_factory=AnymalTerrainEnvConfig)
    sim: AnymalTerrainSimConfig = field(default_factory=AnymalTerrainSimConfig)

    def __post_init__(self) -> None:
        """controlFrequencyInv from control.decimation; then the episode length (Anymal's rule); then pushes and
        friction from the learn keys."""
        env, substeps = self.env, self.sim.substeps
        decimation = env.control.decimation
        if decimation <= 0 or decimation % substeps:
            raise ConfigError(f"task.env.control.decimation={decimation} is not allowed: it must be a positive "
                              f"multiple of task.sim.substeps={substeps} (physics steps per sim.step())")
        inv = decimation // substeps
        if env.controlFrequencyInv not in (1, inv):
            raise ConfigError(f"task.env.controlFrequencyInv={env.controlFrequencyInv} and task.env.control."
                              f"decimation={decimation} (with task.sim.substeps={substeps}) disagree; set one of them")
        env.controlFrequencyInv = env.control.controlFrequencyInv = inv
        super().__post_init__()
        self._learn_randomization(self.sim.dt * inv)

    def _learn_randomization(self, control_dt: float) -> None:
        """learn.pushRobots / pushInterval_s -> randomization.push; learn.randomizeFriction / frictionRange ->
        randomization.physics.friction (IsaacGymEnvs' keys for them; one line where both are set differently)."""
        learn, rand = self.env.learn, self.randomization
        interval = max(1, int(learn.pushInterval_s / control_dt + 0.5))
        if rand.push.interval not in (PushConfig.interval, interval):
            raise ConfigError(f"task.randomization.push.interval={rand.push.interval} and task.env.learn."
                              f"pushInterval_s={learn.pushInterval_s} ({interval} steps) disagree; set one of them")
        rand.push.enabled, rand.push.interval = learn.pushRobots, interval
        friction = rand.physics.setdefault("friction", RandomParamConfig(range=list(learn.frictionRange)))
        if list(friction.range) not in (default_physics()["friction"].range, list(learn.frictionRange)):
            raise ConfigError(f"task.randomization.physics.friction.range={list(friction.range)} and task.env.learn."
                              f"frictionRange={list(learn.frictionRange)} disagree; set one of them")
        friction.enabled, friction.range, friction.operation = learn.randomizeFriction, list(learn.frictionRange), \
            "scaling"


# -- reward terms: pure functions of named tensors (N worlds) ---------------------------------------------------------
def lin_vel_xy_tracking(lin_vel_b: torch.Tensor, commands: torch.Tensor) -> torch.Tensor:
    """(N,) exp(-|command_xy - v_xy|^2 / 0.25); lin_vel_b (N, 3) m/s base frame, commands (N, 3)."""
    return torch.exp(-(commands[:, :2] - lin_vel_b[:, :2]).square().sum(-1) / TRACKING_SIGMA)


def ang_vel_z_tracking(ang_vel_b: torch.Tensor, commands: torch.Tensor) -> torch.Tensor:
    """(N,) exp(-(command_yaw - yaw rate)^2 / 0.25); ang_vel_b (N, 3) rad/s base frame."""
    return torch.exp(-(commands[:, 2] - ang_vel_b[:, 2]).square() / TRACKING_SIGMA)


def lin_vel_z(lin_vel_b: torch.Tensor) -> torch.Tensor:
    """(N,) (m/s)^2, the base's vertical velocity squared."""
    return lin_vel_b[:, 2].square()


def ang_vel_xy(ang_vel_b: torch.Tensor) -> torch.Tensor:
    """(N,) (rad/s)^2, roll and pitch rates squared, summed."""
    return ang_vel_b[:, :2].square().sum(-1)


def orientation(projected_gravity_b: torch.Tensor) -> torch.Tensor:
    """(N,) the tilt: the xy part of the gravity direction in the base frame, squared (0 level)."""
    return projected_gravity_b[:, :2].square().sum(-1)


def torque(torques: torch.Tensor) -> torch.Tensor:
    """(N,) (N m)^2, squared joint torques summed; torques (N, J)."""
    return torques.square().sum(-1)


def joint_acc(dof_vel: torch.Tensor, last_dof_vel: torch.Tensor) -> torch.Tensor:
    """(N,) (rad/s)^2, the squared change of joint velocity over one control step (IsaacGymEnvs: not / dt)."""
    return (last_dof_vel - dof_vel).square().sum(-1)


def base_height(height: torch.Tensor, target: float = BASE_HEIGHT_TARGET) -> torch.Tensor:
    """(N,) m^2, the squared distance of the base's height above the ground (N,) m from `target` (0.52 m)."""
    return (height - target).square()


def feet_air_time(first_contact: torch.Tensor, swing_time: torch.Tensor, commands: torch.Tensor) -> torch.Tensor:
    """(N,) s: sum over the feet landing this step (first_contact (N, F) bool) of their swing time (N, F) s - 0.5 s,
    0 where the xy command is below 0.1 m/s (IsaacGymEnvs)."""
    earned = ((swing_time - FEET_AIR_TIME_TARGET) * first_contact).sum(-1)
    return earned * (torch.linalg.vector_norm(commands[:, :2], dim=-1) > AIR_TIME_MIN_COMMAND)


def collision(thigh_force_norm: torch.Tensor) -> torch.Tensor:
    """(N,) the number of thighs (IsaacGymEnvs' "knees") touching with more than 1 N; thigh_force_norm (N, K) N."""
    return (thigh_force_norm > CONTACT_FORCE_THRESHOLD).sum(-1).float()


def stumble(foot_force_w: torch.Tensor) -> torch.Tensor:
    """(N,) the number of feet whose horizontal contact force exceeds 5x the vertical one; foot_force_w (N, F, 3) N."""
    horizontal = torch.linalg.vector_norm(foot_force_w[..., :2], dim=-1)
    return (horizontal > STUMBLE_RATIO * foot_force_w[..., 2].abs()).sum(-1).float()


def action_rate(actions: torch.Tensor, last_actions: torch.Tensor) -> torch.Tensor:
    """(N,) the squared change of the (clipped) actions since the last step, summed."""
    return (last_actions - actions).square().sum(-1)


def hip(hip_pos: torch.Tensor, default_hip_pos: torch.Tensor) -> torch.Tensor:
    """(N,) rad, the hip abduction joints' (N, 4) distance from their default angles, summed (a cosmetic term)."""
    return (hip_pos - default_hip_pos).abs().sum(-1)


def anymal_terrain_reward(quantities: dict[str, torch.Tensor], terminated: torch.Tensor,
                          scales: dict[str, float]) -> dict[str, torch.Tensor]:
    """IsaacGymEnvs' AnymalTerrain reward as named (N,) terms that sum to it: each of REWARD_TERMS is its function
    above of the named `quantities` times `scales[name]` (the YAML scale x the control period), then `clip` (what
    lifts a negative total to 0) and `termination` (scales["termination"] where `terminated` (N,) bool)."""
    return clipped_reward(legged_terms(quantities, scales), terminated, scales["termination"])


def clipped_reward(terms: dict[str, torch.Tensor], terminated: torch.Tensor,
                   termination_scale: float) -> dict[str, torch.Tensor]:
    """`terms` (name -> (N,)) and two more: `clip`, what lifts a negative total to 0 (IsaacGymEnvs), and
    `termination`, `termination_scale` where `terminated` (N,) bool, added after the clip."""
    total = torch.stack(list(terms.values())).sum(0)
    terms["clip"] = total.clamp(min=0.0) - total
    terms["termination"] = terminated.float() * termination_scale
    return terms


def legged_terms(quantities: dict[str, torch.Tensor], scales: dict[str, float]) -> dict[str, torch.Tensor]:
    """The REWARD_TERMS, each its function above of the named `quantities` x `scales[name]`."""
    q = quantities
    raw = {
        "lin_vel_xy": lin_vel_xy_tracking(q["lin_vel_b"], q["commands"]),
        "ang_vel_z": ang_vel_z_tracking(q["ang_vel_b"], q["commands"]),
        "lin_vel_z": lin_vel_z(q["lin_vel_b"]),
        "ang_vel_xy": ang_vel_xy(q["ang_vel_b"]),
        "orientation": orientation(q["projected_gravity_b"]),
        "torque": torque(q["torques"]),
        "joint_acc": joint_acc(q["dof_vel"], q["last_dof_vel"]),
        "base_height": base_height(q["base_height"], q.get("base_height_target", BASE_HEIGHT_TARGET)),
        "feet_air_time": feet_air_time(q["first_contact"], q["swing_time"], q["commands"]),
        "collision": collision(q["thigh_force_norm"]),
        "stumble": stumble(q["foot_force_w"]),
        "action_rate": action_rate(q["actions"], q["last_actions"]),
        "hip": hip(q["hip_pos"], q["default_hip_pos"]),
    }
    return {name: raw[name] * scales[name] for name in REWARD_TERMS}


class AnymalTerrain(Anymal):
    """Track each world's velocity command over rough ground. Observations follow `obs_layout` (188 values,
    IsaacGymEnvs' order); actions (12) are joint-position targets as in Anymal (the module docstring has the rest).
    """

    config_class = AnymalTerrainTaskConfig
    # The robot's contact sensors (base: its touch ends an episode; knees: the `collision` term, and an end unless
    # allowKneeContacts; feet: air time and stumbles), the `hip` term's joints and the `base_height` target (m).
    base_sensors = ["base_contact"]
    knee_sensors = THIGH_SENSORS
    foot_sensors = FOOT_SENSORS
    hip_joints = HIP_JOINTS
    base_height_target = BASE_HEIGHT_TARGET
    obs_layout: tuple[tuple[str, int], ...] = (
        ("root_lin_vel_b", 3),  # m/s, base frame, x linearVelocityScale
        ("root_ang_vel_b", 3),  # rad/s, base frame, x angularVelocityScale
        ("projected_gravity_b", 3),  # unit gravity direction in the base frame
        ("commands", 3),  # [vx, vy] x linearVelocityScale, yaw rate x angularVelocityScale
        ("dof_pos", 12),  # rad, joint position - defaultJointAngles, x dofPositionScale
        ("dof_vel", 12),  # rad/s x dofVelocityScale
        ("height_scan", NUM_SCAN_POINTS),  # m, clip(base z - ground z - 0.5, -1, 1) x heightMeasurementScale
        ("prev_actions", 12),  # the clipped actions of the last step (0 after a reset)
    )

    def __init__(self, cfg: AnymalTerrainTaskConfig, sim_device: str, rl_device: str, seed: int = 0) -> None:
        super().__init__(cfg, sim_device, rl_device, seed)
        env, dev, n, owner = cfg.env, self.device, self.num_envs, type(self).__name__
        ranges = env.randomCommandVelocityRanges
        self.commands = HeadingCommands(env.commands, [ranges.linear_x, ranges.linear_y, ranges.yaw], n,
                                        self.generator, self.dt, self.robot.root_quat_w)
        learn = env.learn
        self.base_contact = ContactSensors(self.mj_model, self.sim.sensordata, self.base_sensors, owner)
        self.thigh_contacts = ContactSensors(self.mj_model, self.sim.sensordata, self.knee_sensors, owner)
        self.foot_contacts = ContactSensors(self.mj_model, self.sim.sensordata, self.foot_sensors, owner)
        self.feet_air_time = FeetAirTime(n, len(self.foot_sensors), dev)
        self.last_actions = torch.zeros(n, self.num_actions, device=dev)
        self.last_dof_vel = torch.zeros(n, len(self.joint_names), device=dev)
        self.hip_ids = torch.tensor([self.joint_names.index(name) for name in self.hip_joints], device=dev)
        self._base_height_target = torch.tensor(self.base_height_target, device=dev)
        self.height_scale = learn.heightMeasurementScale
        scale_keys = {"lin_vel_xy": "linearVelocityXYRewardScale", "ang_vel_z": "angularVelocityZRewardScale",
                      "lin_vel_z": "linearVelocityZRewardScale", "ang_vel_xy": "angularVelocityXYRewardScale",
                      "orientation": "orientationRewardScale", "torque": "torqueRewardScale",
                      "joint_acc": "jointAccRewardScale", "base_height": "baseHeightRewardScale",
                      "feet_air_time": "feetAirTimeRewardScale", "collision": "kneeCollisionRewardScale",
                      "stumble": "feetStumbleRewardScale", "action_rate": "actionRateRewardScale",
                      "hip": "hipRewardScale", "termination": "terminalReward"}
        self.reward_scales = {name: getattr(learn, key) * self.dt for name, key in scale_keys.items()}
        noise = self.observation_noise(cfg)
        self._noise_halfwidth = torch.tensor(noise, device=dev) if any(noise) else None
        # Per terrain type (mixed map): sums of |v_xy - command_xy|, |yaw rate - command| and world-steps.
        self._by_type = self.terrain is not None and self.terrain.layout.keep_tile
        self._type_sums = torch.zeros(len(TYPE_NAMES), 3, device=dev)

    @classmethod
    def observation_noise(cls, cfg: AnymalTerrainTaskConfig) -> list[float]:
        """(num_obs,) half-widths of the uniform observation noise (IsaacGymEnvs' noise_scale_vec; 0 without addNoise),
        in observation units."""
        learn = cfg.env.learn
        if not learn.addNoise:
            return [0.0] * cls.num_obs
        level = learn.noiseLevel
        per_term = {"root_lin_vel_b": learn.linearVelocityNoise * learn.linearVelocityScale,
                    "root_ang_vel_b": learn.angularVelocityNoise * learn.angularVelocityScale,
                    "projected_gravity_b": learn.gravityNoise, "commands": 0.0,
                    "dof_pos": learn.dofPositionNoise * learn.dofPositionScale,
                    "dof_vel": learn.dofVelocityNoise * learn.dofVelocityScale,
                    "height_scan": learn.heightMeasurementNoise * learn.heightMeasurementScale, "prev_actions": 0.0}
        return [per_term[name] * level for name, size in cls.obs_layout for _ in range(size)]

    @classmethod
    def observation_spec(cls, cfg: AnymalTerrainTaskConfig) -> dict[str, dict]:
        spec = super().observation_spec(cfg)
        spec["height_scan"] = {
            "source": "base z minus ground z (m) at each point of height_scan (the points_x x points_y grid, x-major, "
                      "turned by 2 atan2(qz, qw) of the base quaternion and moved to the base's x, y)",
            "offset": HEIGHT_SCAN_OFFSET, "clip": [-1.0, 1.0], "scale": cfg.env.learn.heightMeasurementScale}
        return spec

    @classmethod
    def deployment(cls, cfg: AnymalTerrainTaskConfig) -> dict:
        spec = super().deployment(cfg)
        learn = cfg.env.learn
        spec["height_scan"] = {"points_x": list(MEASURED_POINTS_X), "points_y": list(MEASURED_POINTS_Y)}
        spec["termination_sensors"] = list(cls.base_sensors) + ([] if learn.allowKneeContacts else cls.knee_sensors)
        return spec

    # -- named quantities ------------------------------------------------------------------------------------------
    def height_scan(self) -> torch.Tensor:
        """(N, 140) m, the base's height above the ground at the scan points (base z on the flat floor at z = 0)."""
        robot = self.robot
        if self.terrain is None:
            return robot.root_pos_w[:, 2:3].expand(self.num_envs, NUM_SCAN_POINTS)
        return self.terrain.height_scan(robot.root_pos_w, robot.root_quat_w, MEASURED_POINTS_X, MEASURED_POINTS_Y)

    def observation_terms(self) -> dict[str, torch.Tensor]:
        terms = super().observation_terms()
        terms["height_scan"] = torch.clamp(self.height_scan() - HEIGHT_SCAN_OFFSET, -1.0, 1.0) * self.height_scale
        return terms

    # -- hooks -------------------------------------------------------------------------------------------------------
    def compute_observations(self) -> None:
        """The observation with IsaacGymEnvs' uniform noise; then this step's actions and joint velocities become
        the `last_*` of the next step's reward."""
        self.write_observations(self.observation_terms())
        if self._noise_halfwidth is not None:
            draw = torch.rand(self.obs_buf.shape, device=self.device, generator=self.generator)
            self.obs_buf.addcmul_(draw * 2.0 - 1.0, self._noise_halfwidth)
        self.last_actions.copy_(self.actions)
        self.last_dof_vel.copy_(self.robot.dof_vel)

    def reward_quantities(self) -> dict[str, torch.Tensor]:
        """The named tensors the reward terms and terminations read (each foot's air time advances a step here)."""
        robot = self.robot
        foot_force_w = self.foot_contacts.force_on_w()
        first_contact, swing_time = self.feet_air_time.update(foot_force_w[..., 2] > CONTACT_FORCE_THRESHOLD, self.dt)
        return {
            "lin_vel_b": self.base_lin_vel_b(), "ang_vel_b": robot.root_ang_vel_b, "commands": self.commands.command,
            "projected_gravity_b": quat_rotate_inverse(robot.root_quat_w, self.gravity_dir_w()),
            "torques": self.joint_torques(), "dof_vel": robot.dof_vel, "last_dof_vel": self.last_dof_vel,
            "base_height": robot.height(), "base_height_target": self._base_height_target,
            "first_contact": first_contact, "swing_time": swing_time,
            "thigh_force_norm": self.thigh_contacts.force_norm(), "foot_force_w": foot_force_w,
            "actions": self.actions, "last_actions": self.last_actions, "hip_pos": robot.dof_pos[:, self.hip_ids],
            "default_hip_pos": self.default_dof_pos[self.hip_ids],
        }

    def terminations(self, quantities: dict[str, torch.Tensor]) -> torch.Tensor:
        """(N,) bool: the base touches something (and, unless allowKneeContacts, a knee does)."""
        terminated = self.base_contact.any_above(CONTACT_FORCE_THRESHOLD)
        if not self.env_cfg.learn.allowKneeContacts:
            terminated |= (quantities["thigh_force_norm"] > CONTACT_FORCE_THRESHOLD).any(-1)
        return terminated

    def reward(self, quantities: dict[str, torch.Tensor], terminated: torch.Tensor) -> dict[str, torch.Tensor]:
        """The named reward terms (N,) each, which sum to the reward."""
        return anymal_terrain_reward(quantities, terminated, self.reward_scales)

    def compute_reward(self) -> None:
        """The yaw-rate commands from the headings, the reward terms, the terminations and the tracking errors (also
        per terrain type); then commands due are drawn again."""
        self.commands.follow_heading()
        q = self.reward_quantities()
        terminated = self.terminations(q)
        self.reward_terms = self.reward(q, terminated)
        torch.sum(torch.stack(list(self.reward_terms.values())), 0, out=self.rew_buf)
        self.reset_buf.copy_(terminated)
        self._step_errors = tracking_errors(q["lin_vel_b"], q["ang_vel_b"], q["commands"])
        if self._by_type:
            self._step_types = self.terrain.terrain_type()  # before a reset moves a world to another level
        self.commands.step(self.progress_buf)

    def add_tracking(self, kept: torch.Tensor) -> None:
        """Anymal's, and per terrain type on the mixed map."""
        super().add_tracking(kept)
        if self._by_type:
            errors = self._step_errors
            counted = torch.cat([errors.T, torch.ones_like(errors[:1]).T], -1) * kept.unsqueeze(-1)  # (N, 3)
            self._type_sums.index_add_(0, self._step_types, counted)

    def reset_idx(self, env_mask: torch.Tensor) -> None:
        """Anymal's reset, and every foot on the ground (air time 0)."""
        super().reset_idx(env_mask)
        self.feet_air_time.reset(env_mask)

    def pop_log_scalars(self) -> dict[str, float]:
        """Anymal's scalars and, on the mixed map, `tracking/lin_vel_error/<type>` and `tracking/yaw_rate_error/<type>`
        (the same means over the world-steps on each terrain type) since the last call."""
        scalars = super().pop_log_scalars()
        if self._by_type:
            sums = self._type_sums.tolist()
            self._type_sums.zero_()
            for name, (lin, yaw, count) in zip(TYPE_NAMES, sums):
                if count:
                    scalars[f"tracking/lin_vel_error/{name}"] = lin / count
                    scalars[f"tracking/yaw_rate_error/{name}"] = yaw / count
        return scalars
